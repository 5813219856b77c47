//! The side panels and the status bar.
use egui::{Color32, RichText, Sense};
use stylos::pipeline::Norm;

use super::{THUMB, ViewerApp};
use crate::content::Source;
use crate::engine::StyleSettings;

impl ViewerApp {
    pub(super) fn content_panel(&mut self, ui: &mut egui::Ui) {
        ui.heading("Content");
        ui.label(RichText::new(self.source.name()).strong());
        ui.horizontal(|ui| {
            if ui.button("Default scene").clicked() {
                self.open(Source::Default);
            }
            #[cfg(target_arch = "wasm32")]
            if ui.button("Open file…").clicked() {
                crate::web::pick_file(ui.ctx().clone(), crate::web::Pick::Content);
            }
        });
        #[cfg(not(target_arch = "wasm32"))]
        ui.horizontal(|ui| {
            ui.add(
                egui::TextEdit::singleline(&mut self.path_input)
                    .hint_text(".glb / .gltf / .ply / RGB-D folder")
                    .desired_width(150.0),
            );
            if ui.button("Open").clicked() && !self.path_input.trim().is_empty() {
                let p = std::path::PathBuf::from(self.path_input.trim());
                self.open(Source::Path(p));
            }
        });
        ui.small("or drop a file on the window");
        #[cfg(not(target_arch = "wasm32"))]
        self.network_panel(ui);
        ui.separator();
        let mut s = self.view_settings;
        ui.add(egui::Slider::new(&mut s.views, 1..=32).text("views"));
        ui.add(egui::Slider::new(&mut s.elevation_deg, -80.0..=80.0).text("ring height °"));
        egui::ComboBox::from_label("view size")
            .selected_text(format!("{0}×{0}", s.size))
            .show_ui(ui, |ui| {
                for size in [128, 192, 256, 384, 512] {
                    ui.selectable_value(&mut s.size, size, format!("{size}×{size}"));
                }
            });
        let changed = s != self.view_settings;
        self.view_settings = s;
        if ui
            .add_enabled(
                changed || self.content.is_some(),
                egui::Button::new("Make views"),
            )
            .on_hover_text("Render the content views again with these settings (glTF and PLY)")
            .clicked()
        {
            self.pending.content = true;
            self.pending.stylize = true;
        }
        ui.checkbox(&mut self.show_cameras, "show the cameras in 3D");
        ui.separator();
        let n = self.selected.len();
        ui.horizontal(|ui| {
            ui.label(format!(
                "{} of {n} views feed the stylizer",
                self.selected.iter().filter(|&&b| b).count()
            ));
        });
        let mut selection_changed = false;
        ui.horizontal(|ui| {
            if ui.small_button("all").clicked() {
                self.selected.iter_mut().for_each(|b| *b = true);
                selection_changed = true;
            }
            if ui.small_button("none").clicked() {
                self.selected.iter_mut().for_each(|b| *b = false);
                selection_changed = true;
            }
        });
        egui::ScrollArea::vertical()
            .id_salt("thumbs")
            .show(ui, |ui| {
                let cols = ((ui.available_width() + 6.0) / (THUMB + 6.0))
                    .floor()
                    .max(1.0) as usize;
                egui::Grid::new("thumb grid")
                    .spacing([6.0, 4.0])
                    .show(ui, |ui| {
                        for (i, t) in self.thumbs.iter().enumerate() {
                            ui.vertical(|ui| {
                                let r = ui.add(
                                    egui::Image::new((t.id(), egui::vec2(THUMB, THUMB)))
                                        .sense(Sense::click()),
                                );
                                if r.clicked() {
                                    self.selected[i] = !self.selected[i];
                                    selection_changed = true;
                                }
                                if ui
                                    .checkbox(&mut self.selected[i], format!("{}", i + 1))
                                    .changed()
                                {
                                    selection_changed = true;
                                }
                            });
                            if (i + 1) % cols == 0 {
                                ui.end_row();
                            }
                        }
                    });
            });
        if selection_changed {
            self.pending.stylize = true;
        }
    }

    pub(super) fn style_panel(&mut self, ui: &mut egui::Ui) {
        ui.heading("Style");
        let name = |i: usize| {
            self.styles
                .entries
                .get(i)
                .map_or("?".to_string(), |e| e.name.clone())
        };
        let mut s = self.settings;
        ui.horizontal(|ui| {
            ui.label(RichText::new(format!("A: {}", name(s.a))).strong());
            if let Some(b) = s.b {
                ui.label(RichText::new(format!("B: {}", name(b))).strong());
            }
        });
        let mut blend_on = s.b.is_some();
        if ui
            .checkbox(&mut blend_on, "blend with a second style (B)")
            .changed()
        {
            s.b = if blend_on {
                Some(if s.a == self.styles.first_image() {
                    0
                } else {
                    self.styles.first_image()
                })
            } else {
                None
            };
        }
        ui.add_enabled(
            s.b.is_some(),
            egui::Slider::new(&mut s.blend, 0.0..=1.0).text("blend A-B"),
        );
        ui.add(egui::Slider::new(&mut s.strength, 0.0..=1.0).text("strength"));
        egui::ComboBox::from_label("normalisation")
            .selected_text(match s.norm {
                Norm::Image => "image (per view)",
                Norm::Scene => "scene (all views)",
                Norm::Voxel => "voxel (each 3D point once)",
            })
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut s.norm, Norm::Image, "image (per view)");
                ui.selectable_value(&mut s.norm, Norm::Scene, "scene (all views)");
                ui.selectable_value(&mut s.norm, Norm::Voxel, "voxel (each 3D point once)");
            });
        #[cfg(not(target_arch = "wasm32"))]
        ui.horizontal(|ui| {
            ui.add(
                egui::TextEdit::singleline(&mut self.style_path_input)
                    .hint_text("style image .png / .jpg")
                    .desired_width(150.0),
            );
            if ui.button("Add").clicked() {
                let path = self.style_path_input.trim().to_string();
                match std::fs::read(&path) {
                    Ok(bytes) => self.add_style_image(&path, &bytes, &mut s),
                    Err(e) => self.report(format!("{path}: {e}")),
                }
            }
        });
        #[cfg(target_arch = "wasm32")]
        if ui.button("Add a style image…").clicked() {
            crate::web::pick_file(ui.ctx().clone(), crate::web::Pick::Style);
        }
        ui.small("click a swatch for A, right-click for B");
        ui.separator();
        egui::ScrollArea::vertical()
            .id_salt("gallery")
            .show(ui, |ui| {
                ui.horizontal_wrapped(|ui| {
                    for i in 0..self.styles.entries.len() {
                        let e = &self.styles.entries[i];
                        let size = egui::vec2(THUMB, THUMB);
                        let r = match self.swatch_textures.get(i).and_then(|t| t.as_ref()) {
                            Some(t) => {
                                ui.add(egui::Image::new((t.id(), size)).sense(Sense::click()))
                            }
                            None => ui.add_sized(size, egui::Button::new(&e.name)),
                        };
                        let r = r.on_hover_text(&e.name);
                        let stroke = if i == s.a {
                            Some(Color32::from_rgb(230, 120, 30))
                        } else if Some(i) == s.b {
                            Some(Color32::from_rgb(40, 140, 230))
                        } else {
                            None
                        };
                        if let Some(c) = stroke {
                            ui.painter().rect_stroke(
                                r.rect.expand(2.0),
                                2.0,
                                egui::Stroke::new(3.0, c),
                                egui::StrokeKind::Outside,
                            );
                        }
                        if r.clicked() {
                            s.a = i;
                        }
                        if r.secondary_clicked() {
                            s.b = Some(i);
                        }
                    }
                });
            });
        self.settings = s;
    }

    /// Adds a style image to the gallery and makes it style A.
    pub fn add_style_image(&mut self, name: &str, bytes: &[u8], s: &mut StyleSettings) {
        match self.styles.add_image(name, bytes) {
            Ok(i) => {
                self.swatch_textures.resize(i + 1, None);
                s.a = i;
                self.pending.swatches = true;
            }
            Err(e) => self.report(e),
        }
    }

    pub(super) fn export_panel(&mut self, ui: &mut egui::Ui) {
        ui.heading("Export");
        #[cfg(not(target_arch = "wasm32"))]
        ui.horizontal(|ui| {
            ui.label("folder");
            ui.text_edit_singleline(&mut self.export_dir);
        });
        let has_scene = self.scene.is_some();
        ui.horizontal(|ui| {
            if ui
                .add_enabled(has_scene, egui::Button::new("PLY"))
                .on_hover_text("The stylized Gaussians as a standard 3DGS .ply")
                .clicked()
            {
                self.export_ply();
            }
            if ui
                .add_enabled(has_scene, egui::Button::new("view PNG"))
                .on_hover_text("The 3D view as it is now")
                .clicked()
            {
                self.export_view_png();
            }
            if ui
                .add_enabled(
                    has_scene && self.running.is_none(),
                    egui::Button::new("orbit GIF"),
                )
                .on_hover_text("36 frames around the scene, as PNGs and a GIF (as the CLI writes)")
                .clicked()
            {
                self.export_orbit();
            }
        });
    }

    pub(super) fn status_bar(&mut self, ui: &mut egui::Ui) {
        let mut cancel = false;
        ui.horizontal(|ui| {
            if let Some(r) = &self.running {
                let (label, p) = r.label_and_progress();
                let (f, what) = p.get();
                ui.add(
                    egui::ProgressBar::new(f)
                        .desired_width(220.0)
                        .text(format!("{label}: {what}")),
                );
                cancel = ui.button("Cancel").clicked();
                ui.ctx()
                    .request_repaint_after(std::time::Duration::from_millis(100));
            } else {
                ui.label("ready");
            }
            ui.separator();
            ui.label(format!("Gaussians: {}", self.view.gaussians()));
            if let Some(ms) = *self.frame_ms.lock().unwrap_or_else(|e| e.into_inner()) {
                ui.separator();
                ui.label(format!(
                    "frame {:.1} ms at {}×{}",
                    ms, self.view_pixels.0, self.view_pixels.1
                ));
            }
            for (name, ms) in &self.timings {
                ui.separator();
                ui.label(format!("{name} {ms:.0} ms"));
            }
            ui.separator();
            ui.label(RichText::new(self.gpu.describe()).weak());
        });
        if cancel {
            self.cancel();
        }
        if let Some(e) = self.errors.last().cloned() {
            ui.horizontal(|ui| {
                ui.label(RichText::new(format!("⚠ {e}")).color(Color32::from_rgb(200, 40, 40)));
                if ui.small_button("dismiss").clicked() {
                    self.errors.clear();
                }
            });
        }
    }
}
