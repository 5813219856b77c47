//! The Stylos network in the viewer (native): loading a checkpoint, opening a photo folder, and
//! one forward pass per change of style (see [`crate::network`]).
use std::path::PathBuf;
use std::sync::Arc;

use egui::RichText;
use stylos::pipeline::network::StylosNetwork;

use super::{Running, ViewerApp};
use crate::content::Source;
use crate::engine::StyleSettings;
use crate::jobs::{CANCELLED, Progress, spawn};
use crate::network::NetworkRun;

impl ViewerApp {
    /// Loads the Stylos checkpoint in `dir` (config.json + model.safetensors) when the current
    /// job has ended.
    pub fn load_checkpoint(&mut self, dir: PathBuf) {
        self.pending.checkpoint = Some(dir);
    }

    pub(super) fn start_network_load(&mut self, progress: Progress, dir: PathBuf) {
        let gpu = self.gpu.clone();
        let p = progress.clone();
        self.running = Some(Running::Network(spawn(
            "loading the Stylos checkpoint",
            progress,
            async move {
                p.set(0.1, &format!("reading {}", dir.display()));
                StylosNetwork::open(&gpu, &dir)
                    .map(Arc::new)
                    .map_err(|e| format!("{}: {e}", dir.display()))
            },
        )));
    }

    pub(super) fn network_loaded(&mut self, r: Result<Arc<StylosNetwork>, String>) {
        match r {
            Ok(net) => {
                log::info!(
                    "Stylos network loaded ({:.2} GB of weights)",
                    net.weight_bytes as f64 / 1e9
                );
                self.network = Some(net);
                if self.source.is_photos() {
                    self.pending.stylize = true;
                }
            }
            Err(e) => self.report(e),
        }
    }

    pub(super) fn start_network_stylize(&mut self, progress: Progress) {
        let Some(net) = self.network.clone() else {
            self.report(
                "load a Stylos checkpoint to stylize photos (Content → Stylos network)".into(),
            );
            self.shown = Some(self.settings);
            return;
        };
        let Some(content) = &self.content else { return };
        let chosen = self.selected_indices();
        if chosen.is_empty() {
            self.report("choose at least one photo".into());
            self.shown = Some(self.settings);
            return;
        }
        let rgb: Vec<_> = chosen
            .iter()
            .map(|&i| content.views[i].rgb.clone())
            .collect();
        let settings = self.settings;
        let entry = |i: usize| self.styles.entries.get(i).cloned();
        let (Some(a), b) = (entry(settings.a), settings.b.and_then(entry)) else {
            return;
        };
        let gpu = self.gpu.clone();
        let p = progress.clone();
        let job = spawn("the Stylos network", progress, async move {
            p.set(0.1, "forward pass (tokens, cameras, heads, fusion)");
            crate::network::run(&gpu, &net, &rgb, &a, b.as_ref(), settings)
        });
        self.running = Some(Running::NetworkStylize(job, settings));
    }

    pub(super) fn network_stylize_done(
        &mut self,
        r: Result<NetworkRun, String>,
        settings: StyleSettings,
    ) {
        self.shown = Some(settings);
        match r {
            Ok(run) => {
                let chosen = self.selected_indices();
                if let Some(c) = &mut self.content {
                    // The network predicts the cameras of the photos: show them.
                    for (k, cam) in chosen.iter().zip(run.cameras) {
                        c.views[*k].camera = cam;
                    }
                }
                self.timings = run.stage_ms;
                if let Err(e) = self.view.set_scene(&self.gpu, &run.scene) {
                    self.report(format!("showing the scene: {e}"));
                }
                if self.orbit.is_none() {
                    self.orbit = self.home_camera(&run.scene);
                }
                self.scene = Some(run.scene);
                self.stylizations += 1;
            }
            Err(e) if e == CANCELLED => {}
            Err(e) => self.report(e),
        }
    }

    /// The Stylos-network part of the content panel.
    pub(super) fn network_panel(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Stylos network (photo folders)").show(ui, |ui| {
            match &self.network {
                Some(n) => ui.label(format!(
                    "checkpoint loaded: {:.2} GB of weights",
                    n.weight_bytes as f64 / 1e9
                )),
                None => ui.label(RichText::new("no checkpoint loaded").weak()),
            };
            ui.horizontal(|ui| {
                ui.add(
                    egui::TextEdit::singleline(&mut self.checkpoint_input)
                        .hint_text("checkpoint folder")
                        .desired_width(150.0),
                );
                if ui.button("Load").clicked() && !self.checkpoint_input.trim().is_empty() {
                    self.load_checkpoint(PathBuf::from(self.checkpoint_input.trim()));
                }
            });
            ui.horizontal(|ui| {
                ui.add(
                    egui::TextEdit::singleline(&mut self.photos_input)
                        .hint_text("folder of photos")
                        .desired_width(150.0),
                );
                if ui.button("Open").clicked() && !self.photos_input.trim().is_empty() {
                    self.open(Source::Photos(PathBuf::from(self.photos_input.trim())));
                }
            });
            ui.small(
                "photos are sized to the view size in 14-pixel patches; styles must be images",
            );
        });
    }
}
