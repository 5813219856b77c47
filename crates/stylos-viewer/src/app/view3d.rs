//! The central 3D view: input (orbit, pan, zoom), drawing into the registered texture, and the
//! content cameras drawn over it.
use egui::{Color32, RichText, Sense};

use super::ViewerApp;

impl ViewerApp {
    /// The orbit camera at the 3D view's size.
    pub(super) fn current_camera(&self) -> Option<stylos::splat::camera::Camera> {
        let (w, h) = self.view_pixels;
        self.orbit.as_ref()?.camera(w.max(1), h.max(1)).ok()
    }

    pub(super) fn central_view(&mut self, ui: &mut egui::Ui, frame: &eframe::Frame) {
        let size = ui.available_size();
        let ppp = ui.ctx().pixels_per_point();
        let (w, h) = (
            (size.x * ppp).round().max(1.0) as u32,
            (size.y * ppp).round().max(1.0) as u32,
        );
        let (rect, response) = ui.allocate_exact_size(size, Sense::click_and_drag());
        match self.view.resize(&self.gpu, w, h) {
            Ok(recreated) => {
                if recreated || self.texture.is_none() {
                    self.register_texture(frame);
                }
            }
            Err(e) => self.report(format!("3D view: {e}")),
        }
        self.view_pixels = (w, h);
        if let Some(o) = &mut self.orbit {
            let d = response.drag_delta();
            if response.dragged_by(egui::PointerButton::Primary) && d != egui::Vec2::ZERO {
                o.orbit(d.x, d.y);
                self.camera_moved = true;
            }
            if (response.dragged_by(egui::PointerButton::Secondary)
                || response.dragged_by(egui::PointerButton::Middle))
                && d != egui::Vec2::ZERO
            {
                o.pan(d.x, d.y, size.y);
                self.camera_moved = true;
            }
            if response.hovered() {
                let scroll = ui.input(|i| i.smooth_scroll_delta.y);
                if scroll != 0.0 {
                    o.zoom(scroll);
                    self.camera_moved = true;
                }
            }
            if response.double_clicked() {
                o.reset();
                self.camera_moved = true;
            }
            let dist = o.pose.distance;
            self.view.depth_range = (dist * 1e-3, dist * 1e3);
        }
        if let Some(cam) = self.current_camera() {
            let moved = std::mem::take(&mut self.camera_moved);
            let t = web_time::Instant::now();
            match self.view.render_if_needed(&self.gpu, &cam, moved) {
                Ok(true) => {
                    let slot = self.frame_ms.clone();
                    self.gpu.queue.on_submitted_work_done(move || {
                        *slot.lock().unwrap_or_else(|e| e.into_inner()) =
                            Some(t.elapsed().as_secs_f64() * 1e3);
                    });
                }
                Ok(false) => {}
                Err(e) => self.report(format!("3D view: {e}")),
            }
        }
        if let Some(id) = self.texture {
            ui.painter().image(
                id,
                rect,
                egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
                Color32::WHITE,
            );
        }
        if self.view.has_scene() && self.show_cameras {
            self.draw_cameras(ui, rect, ppp);
        }
        if !self.view.has_scene() {
            ui.painter().text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "the stylized scene appears here",
                egui::FontId::proportional(18.0),
                Color32::GRAY,
            );
        }
        // Overlay buttons.
        let mut overlay = ui.new_child(
            egui::UiBuilder::new()
                .max_rect(rect.shrink(8.0))
                .layout(egui::Layout::left_to_right(egui::Align::Min)),
        );
        if overlay.button("Reset view").clicked()
            && let Some(o) = &mut self.orbit
        {
            o.reset();
            self.camera_moved = true;
        }
        if overlay.button("Fit to scene").clicked()
            && let Some(scene) = &self.scene
        {
            self.orbit = self.home_camera(scene);
            self.camera_moved = true;
        }
        overlay.label(RichText::new("drag: orbit · right drag: pan · wheel: zoom").weak());
    }

    pub(super) fn register_texture(&mut self, frame: &eframe::Frame) {
        let (Some(rs), Some(target)) = (frame.wgpu_render_state(), self.view.target()) else {
            return;
        };
        let mut renderer = rs.renderer.write();
        match self.texture {
            Some(id) => renderer.update_egui_texture_from_wgpu_texture(
                &rs.device,
                &target.view,
                stylos::gpu::wgpu::FilterMode::Linear,
                id,
            ),
            None => {
                self.texture = Some(renderer.register_native_texture(
                    &rs.device,
                    &target.view,
                    stylos::gpu::wgpu::FilterMode::Linear,
                ))
            }
        }
    }

    /// The chosen content cameras as small frustums (orange) and the others (grey).
    pub(super) fn draw_cameras(&self, ui: &egui::Ui, rect: egui::Rect, ppp: f32) {
        let (Some(view_cam), Some(content), Some(o)) =
            (self.current_camera(), &self.content, &self.orbit)
        else {
            return;
        };
        let depth = 0.12 * o.home.distance;
        let painter = ui.painter_at(rect);
        for (i, v) in content.views.iter().enumerate() {
            let Some(cam) = v.camera else { continue };
            let k = cam.intrinsics;
            let r = cam.rotation();
            let c = cam.center();
            let world = |px: f32, py: f32| {
                let x = (px - k.cx) / k.fx * depth;
                let y = (py - k.cy) / k.fy * depth;
                [0, 1, 2].map(|j| c[j] + x * r[0][j] + y * r[1][j] + depth * r[2][j])
            };
            let (w, h) = (k.width as f32, k.height as f32);
            let corners = [world(0.0, 0.0), world(w, 0.0), world(w, h), world(0.0, h)];
            let to_screen = |p: [f32; 3]| {
                view_cam
                    .project(p)
                    .map(|q| rect.min + egui::vec2(q[0], q[1]) / ppp)
            };
            let colour = if self.selected.get(i).copied().unwrap_or(false) {
                Color32::from_rgb(230, 120, 30)
            } else {
                Color32::from_gray(140)
            };
            let stroke = egui::Stroke::new(1.5, colour);
            let Some(apex) = to_screen(c) else { continue };
            let pts: Vec<_> = corners.iter().filter_map(|&p| to_screen(p)).collect();
            if pts.len() != 4 {
                continue;
            }
            for j in 0..4 {
                painter.line_segment([apex, pts[j]], stroke);
                painter.line_segment([pts[j], pts[(j + 1) % 4]], stroke);
            }
        }
    }
}
