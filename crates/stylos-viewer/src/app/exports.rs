//! Exports: the stylized PLY, the 3D view as PNG, and an orbit as PNG frames and a GIF.
use stylos::scene::Rgb8;

use super::{Running, ViewerApp, pollster_or_async};
use crate::jobs::{Progress, spawn};

impl ViewerApp {
    pub(super) fn export_ply(&mut self) {
        let Some(scene) = &self.scene else { return };
        let bytes = match stylos::splat::ply::encode_ply(scene) {
            Ok(b) => b,
            Err(e) => return self.report(format!("PLY: {e}")),
        };
        if let Err(e) = crate::files::save(&self.export_dir, "scene.ply", &bytes) {
            self.report(e);
        }
    }

    pub(super) fn export_view_png(&mut self) {
        let Some(cam) = self.current_camera() else {
            return;
        };
        let pixels = pollster_or_async(self.view.render_complete(&self.gpu, &cam));
        match pixels {
            Some(Ok(rgb)) => match stylos::export::encode_png(&rgb) {
                Ok(png) => {
                    if let Err(e) = crate::files::save(&self.export_dir, "view.png", &png) {
                        self.report(e);
                    }
                }
                Err(e) => self.report(e.to_string()),
            },
            Some(Err(e)) => self.report(format!("view PNG: {e}")),
            None => self.report("the view PNG is exported by the desktop viewer".into()),
        }
    }

    pub(super) fn export_orbit(&mut self) {
        let (Some(scene), Some((_, prepared))) = (self.scene.clone(), &self.prepared) else {
            return;
        };
        let cams: Vec<_> = prepared.views().iter().filter_map(|v| v.camera).collect();
        let up = self.content.as_ref().map_or([0.0, 1.0, 0.0], |c| c.up);
        let size = self.view_settings.size;
        let (gpu, dir) = (self.gpu.clone(), self.export_dir.clone());
        let progress = Progress::new(self.egui_ctx.clone());
        let p = progress.clone();
        self.running = Some(Running::Export(spawn(
            "orbit export",
            progress,
            async move {
                let frames = 36;
                let orbit = stylos::export::orbit_cameras(&scene, &cams, frames, (size, size), up)
                    .map_err(|e| e.to_string())?;
                let g = stylos::splat::scene::GpuGaussians::upload(&gpu, &scene)
                    .map_err(|e| e.to_string())?;
                p.set(0.2, "rendering the orbit");
                let opts = stylos::scene::splat_views::SplatViewOptions::default();
                let views = stylos::scene::splat_views::render_async(&gpu, &g, &orbit, &opts)
                    .await
                    .map_err(|e| e.to_string())?;
                p.check()?;
                p.set(0.7, "encoding the GIF");
                let rgb: Vec<Rgb8> = views.into_iter().map(|v| v.rgb).collect();
                for (i, f) in rgb.iter().enumerate() {
                    let png = stylos::export::encode_png(f).map_err(|e| e.to_string())?;
                    crate::files::save(&dir, &format!("orbit/{i:04}.png"), &png)?;
                }
                let gif = stylos::export::encode_gif(&rgb).map_err(|e| e.to_string())?;
                crate::files::save(&dir, "orbit.gif", &gif)?;
                Ok(format!("wrote {frames} orbit frames and orbit.gif"))
            },
        )));
    }
}
