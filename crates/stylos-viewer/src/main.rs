//! `stylos-viewer`: the desktop viewer. See the README for the panels and the mouse controls.
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Parser;
use stylos_viewer::ViewerApp;
use stylos_viewer::content::Source;
use stylos_viewer::script::Script;

#[derive(Parser, Debug)]
#[command(
    name = "stylos-viewer",
    about = "Stylize a 3D scene and orbit it, live"
)]
struct Args {
    /// Content to open (.glb, .gltf, .ply or an RGB-D folder). Default: the shipped scene.
    content: Option<PathBuf>,
    /// A scripted session (JSON steps; see `stylos_viewer::script`), for tests and screenshots.
    #[arg(long)]
    script: Option<PathBuf>,
    /// Window size, WxH points.
    #[arg(long, default_value = "1280x800")]
    window: String,
}

/// The viewer with an optional script driving it.
struct Native {
    app: ViewerApp,
    script: Option<Script>,
    failed: std::sync::Arc<std::sync::Mutex<Option<String>>>,
}

impl eframe::App for Native {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        self.app.frame(ui, frame);
        if let Some(s) = &mut self.script {
            s.advance(&mut self.app, ui.ctx());
            if let Some(e) = &s.failed {
                *self.failed.lock().unwrap_or_else(|e| e.into_inner()) = Some(e.clone());
            }
        }
    }
}

fn parse_window(s: &str) -> Result<[f32; 2]> {
    let (w, h) = s
        .split_once('x')
        .context("--window must be WxH, for example 1280x800")?;
    let w: f32 = w.trim().parse().context("--window width")?;
    let h: f32 = h.trim().parse().context("--window height")?;
    anyhow::ensure!(w >= 320.0 && h >= 240.0, "--window {s}: at least 320x240");
    Ok([w, h])
}

fn main() {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    if let Err(e) = run(Args::parse()) {
        eprintln!("error: {}", format!("{e:#}").replace('\n', " "));
        std::process::exit(1);
    }
}

fn run(args: Args) -> Result<()> {
    let script = match &args.script {
        Some(p) => {
            let text = std::fs::read_to_string(p).with_context(|| format!("{}", p.display()))?;
            Some(Script::from_json(&text).map_err(anyhow::Error::msg)?)
        }
        None => None,
    };
    let source = args.content.clone().map_or(Source::Default, Source::Path);
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size(parse_window(&args.window)?)
            .with_title("Stylos-rs viewer"),
        wgpu_options: stylos_viewer::wgpu_configuration(None),
        ..Default::default()
    };
    let failed = std::sync::Arc::new(std::sync::Mutex::new(None));
    let f = failed.clone();
    eframe::run_native(
        "Stylos-rs viewer",
        options,
        Box::new(move |cc| {
            let gpu = stylos_viewer::gpu_from_frame(cc)?;
            eprintln!("GPU: {}", gpu.describe());
            Ok(Box::new(Native {
                app: ViewerApp::new(gpu, source),
                script,
                failed: f,
            }))
        }),
    )
    .map_err(|e| anyhow::anyhow!("the window could not start: {e}"))?;
    if let Some(e) = failed.lock().unwrap_or_else(|e| e.into_inner()).take() {
        anyhow::bail!("scripted session failed: {e}");
    }
    Ok(())
}
