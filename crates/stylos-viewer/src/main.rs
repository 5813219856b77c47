//! `stylos-viewer`: the desktop viewer. See the README for the panels and the mouse controls.
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Parser;
use stylos::size::Size;
use stylos_viewer::ViewerApp;
use stylos_viewer::content::Source;
use stylos_viewer::script::Script;

#[derive(Parser, Debug)]
#[command(
    name = "stylos-viewer",
    version,
    about = "Stylize a 3D scene and orbit it, live"
)]
struct Args {
    /// Content to open (.glb, .gltf, .ply or an RGB-D folder). Default: the shipped scene.
    content: Option<PathBuf>,
    /// A scripted session (JSON steps; see `stylos_viewer::script`), for tests and screenshots.
    #[arg(long)]
    script: Option<PathBuf>,
    /// Window size, WxH points (at least 320x240).
    #[arg(long, default_value = "1280x800", value_parser = parse_window)]
    window: Size,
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

fn parse_window(s: &str) -> Result<Size, String> {
    let size: Size = s.parse()?;
    if size.width < 320 || size.height < 240 || size.width > 16384 || size.height > 16384 {
        return Err(format!("{size}: between 320x240 and 16384x16384"));
    }
    Ok(size)
}

fn main() {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    stylos::fs::interrupt::install();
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
            .with_inner_size([args.window.width as f32, args.window.height as f32])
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
