//! Scripted sessions: a JSON list of steps the viewer carries out as a person would (open, choose
//! styles, move the sliders, orbit), waiting after each until the work it started has finished,
//! with screenshots of the window and of the 3D view along the way. Used by the tests under Xvfb
//! and to make the README's pictures.
//!
//! ```json
//! [{"wait": "idle"}, {"style": 7}, {"blend_with": 27}, {"blend": 0.25}, {"orbit": [120, -30]},
//!  {"screenshot": "window.png"}, {"save_view": "view.png"}, {"report": "report.json"}, "quit"]
//! ```
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use serde::Deserialize;

use crate::app::ViewerApp;

/// One step.
#[derive(Clone, Debug, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Step {
    /// Waits until no job runs and none is waiting (`"idle"`), or for a number of frames.
    Wait(Wait),
    /// Style A (a gallery index).
    Style(usize),
    /// Style B (a gallery index), or `null` for A alone.
    BlendWith(Option<usize>),
    /// The A↔B slider.
    Blend(f32),
    /// The strength slider.
    Strength(f32),
    /// `image`, `scene` or `voxel`.
    Norm(String),
    /// Which content views feed the stylizer.
    Select(Vec<usize>),
    /// Orbits by a drag of (dx, dy) points.
    Orbit([f32; 2]),
    /// Zooms by a wheel movement of this many points.
    Zoom(f32),
    /// Opens a content file or folder.
    Open(PathBuf),
    /// Opens a folder of photos (for the Stylos network).
    OpenPhotos(PathBuf),
    /// Loads a Stylos checkpoint folder.
    LoadCheckpoint(PathBuf),
    /// The number of content views to make (then makes them).
    Views(usize),
    /// The side of the content views (then makes them).
    ViewSize(u32),
    /// A screenshot of the whole window (PNG).
    Screenshot(PathBuf),
    /// The 3D view's own pixels, complete (PNG).
    SaveView(PathBuf),
    /// Times `frames` redraws of the 3D view while orbiting, each waited for, into the report.
    TimeFrames(usize),
    /// Writes what happened so far (JSON).
    Report(PathBuf),
    /// Closes the window.
    Quit,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum Wait {
    Idle(String),
    Frames(u32),
}

/// Where a requested window screenshot arrives.
type ShotSlot = Arc<Mutex<Option<Arc<egui::ColorImage>>>>;

/// A script being carried out.
pub struct Script {
    steps: Vec<Step>,
    next: usize,
    frames_left: u32,
    /// A screenshot requested and not yet delivered.
    shot: Option<(PathBuf, ShotSlot)>,
    log: Vec<serde_json::Value>,
    pub failed: Option<String>,
}

impl Script {
    pub fn from_json(text: &str) -> Result<Self, String> {
        let steps: Vec<Step> = serde_json::from_str(text).map_err(|e| format!("script: {e}"))?;
        Ok(Self {
            steps,
            next: 0,
            frames_left: 0,
            shot: None,
            log: Vec::new(),
            failed: None,
        })
    }

    fn fail(&mut self, ctx: &egui::Context, message: String) {
        log::error!("script step {}: {message}", self.next);
        self.failed = Some(message);
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
    }

    /// Carries out steps until one has to wait; called once per frame, after the app's frame.
    pub fn advance(&mut self, app: &mut ViewerApp, ctx: &egui::Context) {
        ctx.request_repaint();
        if self.failed.is_some() {
            return;
        }
        if let Some(e) = app.errors.first().cloned() {
            return self.fail(ctx, format!("the viewer reported: {e}"));
        }
        if let Some((path, slot)) = &self.shot {
            let Some(image) = slot.lock().unwrap_or_else(|e| e.into_inner()).take() else {
                return;
            };
            let path = path.clone();
            self.shot = None;
            if let Err(e) = save_color_image(&path, &image) {
                return self.fail(ctx, e);
            }
            self.log
                .push(serde_json::json!({"screenshot": path, "size": image.size}));
        }
        if self.frames_left > 0 {
            self.frames_left -= 1;
            return;
        }
        while let Some(step) = self.steps.get(self.next).cloned() {
            if !app.is_idle() {
                return;
            }
            self.next += 1;
            if let Err(e) = self.run(step, app, ctx) {
                return self.fail(ctx, e);
            }
            if self.shot.is_some() || self.frames_left > 0 {
                return;
            }
        }
    }

    fn run(&mut self, step: Step, app: &mut ViewerApp, ctx: &egui::Context) -> Result<(), String> {
        log::info!("script: {step:?}");
        match step {
            Step::Wait(Wait::Idle(_)) => {}
            Step::Wait(Wait::Frames(n)) => self.frames_left = n,
            Step::Style(i) => app.settings.a = i,
            Step::BlendWith(b) => app.settings.b = b,
            Step::Blend(t) => app.settings.blend = t,
            Step::Strength(s) => app.settings.strength = s,
            Step::Norm(n) => app.settings.norm = n.parse()?,
            Step::Select(ids) => {
                let n = app.selected.len();
                app.selected = (0..n).map(|i| ids.contains(&i)).collect();
                app.request_stylize();
            }
            Step::Orbit([dx, dy]) => {
                let o = app.orbit.as_mut().ok_or("no scene to orbit yet")?;
                o.orbit(dx, dy);
                app.view.invalidate();
                // Two frames: one draws the new view, the next shows it.
                self.frames_left = 2;
            }
            Step::Zoom(z) => {
                app.orbit.as_mut().ok_or("no scene to zoom")?.zoom(z);
                app.view.invalidate();
                self.frames_left = 2;
            }
            Step::Open(p) => app.open(crate::content::Source::Path(p)),
            Step::OpenPhotos(p) => app.open(crate::content::Source::Photos(p)),
            Step::LoadCheckpoint(p) => app.load_checkpoint(p),
            Step::Views(n) => {
                app.view_settings.views = n;
                app.open(app.source.clone());
            }
            Step::ViewSize(n) => {
                app.view_settings.size = n;
                app.open(app.source.clone());
            }
            Step::Screenshot(path) => {
                let slot = Arc::new(Mutex::new(None));
                let s = slot.clone();
                ctx.request_screenshot(move |image| {
                    *s.lock().unwrap_or_else(|e| e.into_inner()) = Some(image);
                });
                self.shot = Some((path, slot));
            }
            Step::SaveView(path) => {
                let rgb = app.view_pixels_complete()?;
                let png = stylos::export::encode_png(&rgb).map_err(|e| e.to_string())?;
                stylos::export::write_atomic(&path, &png).map_err(|e| e.to_string())?;
                self.log.push(serde_json::json!({"save_view": path,
                    "size": [rgb.width, rgb.height], "settings": format!("{:?}", app.settings)}));
            }
            Step::TimeFrames(n) => {
                let ms = app.time_frames(n)?;
                let mut sorted = ms.clone();
                sorted.sort_by(f64::total_cmp);
                let median = sorted.get(sorted.len() / 2).copied().unwrap_or(f64::NAN);
                let (w, h) = app.view_size();
                self.log.push(serde_json::json!({"time_frames": n, "ms": ms,
                    "median_ms": median, "width": w, "height": h,
                    "capacity": app.view.capacity(),
                    "gaussians": app.view.gaussians()}));
            }
            Step::Report(path) => {
                let report = serde_json::json!({
                    "steps": self.log,
                    "adapter": app.gpu().describe(),
                    "gaussians": app.view.gaussians(),
                    "stylizations": app.stylizations,
                    "timings": app.timings(),
                });
                let text = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
                stylos::export::write_atomic(&path, text.as_bytes()).map_err(|e| e.to_string())?;
            }
            Step::Quit => ctx.send_viewport_cmd(egui::ViewportCommand::Close),
        }
        Ok(())
    }
}

fn save_color_image(path: &std::path::Path, image: &egui::ColorImage) -> Result<(), String> {
    let [w, h] = image.size;
    let data: Vec<u8> = image
        .pixels
        .iter()
        .flat_map(|c| [c.r(), c.g(), c.b()])
        .collect();
    let rgb = stylos::scene::Rgb8 {
        width: w as u32,
        height: h as u32,
        data,
    };
    let png = stylos::export::encode_png(&rgb).map_err(|e| e.to_string())?;
    stylos::export::write_atomic(path, &png).map_err(|e| format!("{}: {e}", path.display()))
}
