//! The viewer app: content panel (left), style panel (right), status bar (bottom) and the 3D view
//! (centre). This file holds the state and the state machine that drives the work (which job runs
//! next); the panels, the 3D view and the exports are in the files beside it, the work itself in
//! [`crate::engine`].
mod exports;
#[cfg(not(target_arch = "wasm32"))]
mod network_jobs;
mod panels;
mod view3d;

use std::sync::{Arc, Mutex};

use egui::{TextureHandle, TextureOptions};
use stylos::gpu::GpuContext;
use stylos::model::default_style::StyleEmbedding;
use stylos::pipeline::PreparedScene;
use stylos::scene::Rgb8;
use stylos::splat::bounds::SceneBounds;
use stylos::splat::scene::GaussianScene;

use crate::content::{Content, Source, ViewSettings};
use crate::engine::{self, Models, StyleInputs, StyleSettings, StylizedScene};
use crate::jobs::{CANCELLED, Job, Progress, spawn};
use crate::orbit::OrbitCamera;
use crate::scene_view::SceneView;
use crate::styles::{StyleEntry, StyleLibrary, StyleSource};

/// Side of a content thumbnail and a style swatch in the panels, points.
const THUMB: f32 = 72.0;

/// What a stylization job hands back.
pub struct StylizeOutput {
    /// A new preparation (when the selected views changed), with its time.
    prepared: Option<(Vec<usize>, Arc<PreparedScene>, f64)>,
    own: Option<StyleEmbedding>,
    embeddings: Vec<(usize, StyleEmbedding)>,
    result: StylizedScene,
    settings: StyleSettings,
}

type Swatches = Vec<(usize, Rgb8, Option<StyleEmbedding>)>;

/// The job in flight.
enum Running {
    Models(Job<Arc<Models>>),
    Content(Job<Content>),
    Stylize(Job<StylizeOutput>),
    Swatches(Job<Swatches>),
    Export(Job<String>),
    #[cfg(not(target_arch = "wasm32"))]
    Network(Job<Arc<stylos::pipeline::network::StylosNetwork>>),
    #[cfg(not(target_arch = "wasm32"))]
    NetworkStylize(Job<crate::network::NetworkRun>, StyleSettings),
}

impl Running {
    fn label_and_progress(&self) -> (&str, &Progress) {
        match self {
            Running::Models(j) => (&j.label, &j.progress),
            Running::Content(j) => (&j.label, &j.progress),
            Running::Stylize(j) => (&j.label, &j.progress),
            Running::Swatches(j) => (&j.label, &j.progress),
            Running::Export(j) => (&j.label, &j.progress),
            #[cfg(not(target_arch = "wasm32"))]
            Running::Network(j) => (&j.label, &j.progress),
            #[cfg(not(target_arch = "wasm32"))]
            Running::NetworkStylize(j, _) => (&j.label, &j.progress),
        }
    }
}

/// Work waiting for the current job to end (the newest request wins).
#[derive(Default)]
struct Pending {
    content: bool,
    stylize: bool,
    swatches: bool,
    /// A Stylos checkpoint folder to load.
    checkpoint: Option<std::path::PathBuf>,
}

/// The whole viewer state.
pub struct ViewerApp {
    gpu: Arc<GpuContext>,
    models: Option<Arc<Models>>,
    pub source: Source,
    pub view_settings: ViewSettings,
    content: Option<Content>,
    thumbs: Vec<TextureHandle>,
    pub selected: Vec<bool>,
    prepared: Option<(Vec<usize>, Arc<PreparedScene>)>,
    own_embedding: Option<StyleEmbedding>,
    pub styles: StyleLibrary,
    swatch_textures: Vec<Option<TextureHandle>>,
    pub settings: StyleSettings,
    /// The settings of the scene on screen.
    shown: Option<StyleSettings>,
    scene: Option<GaussianScene>,
    pub view: SceneView,
    texture: Option<egui::TextureId>,
    pub orbit: Option<OrbitCamera>,
    camera_moved: bool,
    show_cameras: bool,
    running: Option<Running>,
    pending: Pending,
    pub errors: Vec<String>,
    timings: Vec<(String, f64)>,
    /// GPU time of the last 3D-view frame (submit to done), ms.
    frame_ms: Arc<Mutex<Option<f64>>>,
    /// Physical size of the 3D view.
    view_pixels: (u32, u32),
    export_dir: String,
    #[cfg(not(target_arch = "wasm32"))]
    path_input: String,
    #[cfg(not(target_arch = "wasm32"))]
    style_path_input: String,
    /// Completed stylizations (for scripted sessions).
    pub stylizations: usize,
    egui_ctx: Option<egui::Context>,
    /// The paper's network, once a checkpoint is loaded (native only).
    #[cfg(not(target_arch = "wasm32"))]
    network: Option<Arc<stylos::pipeline::network::StylosNetwork>>,
    #[cfg(not(target_arch = "wasm32"))]
    checkpoint_input: String,
    #[cfg(not(target_arch = "wasm32"))]
    photos_input: String,
    /// When the viewer started (the web demo reports its time to the first stylization).
    started: web_time::Instant,
}

impl ViewerApp {
    /// A viewer on `gpu` that opens `source` and stylizes it with the default style.
    pub fn new(gpu: Arc<GpuContext>, source: Source) -> Self {
        let styles = StyleLibrary::default();
        let n = styles.entries.len();
        Self {
            gpu,
            models: None,
            source,
            view_settings: ViewSettings::for_this_platform(),
            content: None,
            thumbs: Vec::new(),
            selected: Vec::new(),
            prepared: None,
            own_embedding: None,
            styles,
            swatch_textures: vec![None; n],
            settings: StyleSettings::default(),
            shown: None,
            scene: None,
            view: SceneView::default(),
            texture: None,
            orbit: None,
            camera_moved: true,
            show_cameras: true,
            running: None,
            pending: Pending {
                content: true,
                stylize: true,
                swatches: true,
                checkpoint: None,
            },
            errors: Vec::new(),
            timings: Vec::new(),
            frame_ms: Arc::new(Mutex::new(None)),
            view_pixels: (0, 0),
            export_dir: "stylos-viewer-out".into(),
            #[cfg(not(target_arch = "wasm32"))]
            path_input: String::new(),
            #[cfg(not(target_arch = "wasm32"))]
            style_path_input: String::new(),
            stylizations: 0,
            egui_ctx: None,
            #[cfg(not(target_arch = "wasm32"))]
            network: None,
            #[cfg(not(target_arch = "wasm32"))]
            checkpoint_input: String::new(),
            #[cfg(not(target_arch = "wasm32"))]
            photos_input: String::new(),
            started: web_time::Instant::now(),
        }
    }

    pub fn gpu(&self) -> &Arc<GpuContext> {
        &self.gpu
    }

    fn pending_checkpoint(&self) -> Option<&std::path::Path> {
        self.pending.checkpoint.as_deref()
    }

    /// No job running and none waiting.
    pub fn is_idle(&self) -> bool {
        self.running.is_none()
            && !self.pending.content
            && !self.pending.stylize
            && !self.pending.swatches
            && self.pending.checkpoint.is_none()
            && self.shown == Some(self.settings)
    }

    /// The stylized scene on screen.
    pub fn scene(&self) -> Option<&GaussianScene> {
        self.scene.as_ref()
    }

    /// Opens another source (its views replace the current ones).
    pub fn open(&mut self, source: Source) {
        self.source = source;
        self.pending.content = true;
        self.pending.stylize = true;
    }

    /// Stylizes again with the current views and settings.
    pub fn request_stylize(&mut self) {
        self.pending.stylize = true;
    }

    /// Stage timings of the last stylization, ms.
    pub fn timings(&self) -> &[(String, f64)] {
        &self.timings
    }

    /// The 3D view's size in pixels.
    pub fn view_size(&self) -> (u32, u32) {
        self.view_pixels
    }

    /// The 3D view drawn completely (every intersection fitted) and read back (native only).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn view_pixels_complete(&mut self) -> Result<Rgb8, String> {
        let cam = self.current_camera().ok_or("no scene in the 3D view")?;
        pollster::block_on(self.view.render_complete(&self.gpu, &cam)).map_err(|e| e.to_string())
    }

    /// Draws the 3D view `n` times while orbiting 3° per frame, waiting for each; the GPU time of
    /// each frame, ms (native only; for the frame-time figures).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn time_frames(&mut self, n: usize) -> Result<Vec<f64>, String> {
        let mut times = Vec::with_capacity(n);
        // A complete frame first, so the intersection buffers have their size.
        self.view_pixels_complete()?;
        for _ in 0..n {
            if let Some(o) = &mut self.orbit {
                o.orbit(3.0 / 0.008f32.to_degrees(), 0.0);
            }
            let cam = self.current_camera().ok_or("no scene in the 3D view")?;
            let t = web_time::Instant::now();
            self.view
                .render(&self.gpu, &cam)
                .map_err(|e| e.to_string())?;
            self.gpu.wait_idle().map_err(|e| e.to_string())?;
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
        Ok(times)
    }

    /// Reports a failure in the status bar (and the log).
    pub fn report(&mut self, message: String) {
        log::error!("{message}");
        #[cfg(target_arch = "wasm32")]
        if self.stylizations == 0 {
            let r = serde_json::json!({"ok": false, "error": message});
            crate::web::report(&r.to_string());
        }
        self.errors.push(message);
    }

    // ---- the jobs -------------------------------------------------------------------------------

    /// Collects a finished job and starts the next one.
    fn drive_jobs(&mut self, ui_ctx: &egui::Context) {
        if let Some(r) = &self.running {
            let finished = match r {
                Running::Models(j) => j.take_result().map(|r| self.models_done(r)),
                Running::Content(j) => j.take_result().map(|r| self.content_done(ui_ctx, r)),
                Running::Stylize(j) => j.take_result().map(|r| self.stylize_done(r)),
                Running::Swatches(j) => j.take_result().map(|r| self.swatches_done(ui_ctx, r)),
                Running::Export(j) => j.take_result().map(|r| match r {
                    Ok(msg) => log::info!("{msg}"),
                    Err(e) => self.report(format!("export: {e}")),
                }),
                #[cfg(not(target_arch = "wasm32"))]
                Running::Network(j) => j.take_result().map(|r| self.network_loaded(r)),
                #[cfg(not(target_arch = "wasm32"))]
                Running::NetworkStylize(j, settings) => {
                    let settings = *settings;
                    j.take_result()
                        .map(|r| self.network_stylize_done(r, settings))
                }
            };
            if finished.is_some() {
                self.running = None;
            }
        }
        if self.running.is_some() {
            return;
        }
        if self.shown.is_some() && self.shown != Some(self.settings) {
            self.pending.stylize = true;
        }
        let progress = Progress::new(Some(ui_ctx.clone()));
        if self.models.is_none() {
            let gpu = self.gpu.clone();
            self.running = Some(Running::Models(spawn(
                "loading the style networks",
                progress,
                async move { Models::load(&gpu).map(Arc::new) },
            )));
        } else if self.pending.content {
            self.pending.content = false;
            let (gpu, source, s) = (self.gpu.clone(), self.source.clone(), self.view_settings);
            self.running = Some(Running::Content(spawn(
                "making the content views",
                progress,
                async move {
                    crate::content::load(&gpu, &source, s)
                        .await
                        .map_err(|e| e.to_string())
                },
            )));
        } else if self.pending_checkpoint().is_some() {
            #[cfg(not(target_arch = "wasm32"))]
            if let Some(dir) = self.pending.checkpoint.take() {
                self.start_network_load(progress, dir);
            }
        } else if self.pending.stylize && self.content.is_some() {
            self.pending.stylize = false;
            if self.source.is_photos() {
                #[cfg(not(target_arch = "wasm32"))]
                self.start_network_stylize(progress);
            } else {
                self.start_stylize(progress);
            }
        } else if self.pending.swatches {
            self.pending.swatches = false;
            self.start_swatches(progress);
        }
    }

    fn models_done(&mut self, r: Result<Arc<Models>, String>) {
        match r {
            Ok(m) => self.models = Some(m),
            Err(e) => {
                // Without the networks nothing else can run: say so once and stop asking.
                self.report(e);
                self.pending = Pending::default();
            }
        }
    }

    fn content_done(&mut self, ui_ctx: &egui::Context, r: Result<Content, String>) {
        match r {
            Ok(c) => {
                self.thumbs = c
                    .views
                    .iter()
                    .enumerate()
                    .map(|(i, v)| texture(ui_ctx, &format!("view {i}"), &v.rgb))
                    .collect();
                self.selected = vec![true; c.views.len()];
                self.prepared = None;
                self.own_embedding = None;
                self.orbit = None;
                self.content = Some(c);
                self.pending.stylize = true;
            }
            Err(e) => {
                self.report(format!("{}: {e}", self.source.name()));
                self.pending.stylize = false;
            }
        }
    }

    fn selected_indices(&self) -> Vec<usize> {
        (0..self.selected.len())
            .filter(|&i| self.selected[i])
            .collect()
    }

    fn start_stylize(&mut self, progress: Progress) {
        let (Some(models), Some(content)) = (self.models.clone(), &self.content) else {
            return;
        };
        let chosen = self.selected_indices();
        if chosen.is_empty() {
            self.report("choose at least one content view".into());
            self.shown = Some(self.settings);
            return;
        }
        let cached = self
            .prepared
            .as_ref()
            .filter(|(ids, _)| *ids == chosen)
            .map(|(_, p)| p.clone());
        let views: Vec<_> = chosen.iter().map(|&i| content.views[i].clone()).collect();
        let settings = self.settings;
        let entry = |i: usize| self.styles.entries.get(i).cloned();
        let Some(a) = entry(settings.a) else {
            self.report(format!("style {} does not exist", settings.a));
            return;
        };
        let b = settings.b.and_then(entry);
        let own = self.own_embedding.clone().filter(|_| cached.is_some());
        let gpu = self.gpu.clone();
        let p = progress.clone();
        let (ia, ib) = (settings.a, settings.b);
        self.running = Some(Running::Stylize(spawn("stylizing", progress, async move {
            let mut fresh = None;
            let prepared = match cached {
                Some(c) => c,
                None => {
                    p.set(0.05, "preparing the geometry (Gaussians and voxels)");
                    let (prep, ms) = engine::prepare(&gpu, views).await?;
                    fresh = Some((chosen, prep.clone(), ms));
                    prep
                }
            };
            p.check()?;
            let images = [Some(&a), b.as_ref()]
                .into_iter()
                .flatten()
                .any(|e| !e.is_builtin());
            let own = match own {
                Some(o) => Some(o),
                None if images && settings.strength < 1.0 => {
                    p.set(0.15, "embedding the content's own style");
                    let first = prepared.views().first().ok_or("no views")?;
                    Some(engine::own_embedding(&gpu, &models, first).await?)
                }
                None => None,
            };
            let mut embeddings = Vec::new();
            let mut fill = async |e: Option<StyleEntry>, i: Option<usize>| -> Result<_, String> {
                let Some(mut e) = e else { return Ok(None) };
                if let (StyleSource::Image(_), None, Some(i)) = (&e.source, &e.embedding, i) {
                    p.set(0.2, &format!("embedding {}", e.name));
                    let v = engine::embedding_of(&gpu, &models, &e).await?;
                    if let Some(v) = v {
                        embeddings.push((i, v.clone()));
                        e.embedding = Some(v);
                    }
                }
                Ok(Some(e))
            };
            let a = fill(Some(a), Some(ia)).await?.ok_or("style A")?;
            let b = fill(b, ib).await?;
            let inputs = StyleInputs { a, b, own };
            let result = engine::stylize(&gpu, &models, &prepared, &inputs, settings, &p).await?;
            Ok(StylizeOutput {
                prepared: fresh,
                own: inputs.own,
                embeddings,
                result,
                settings,
            })
        })));
    }

    fn stylize_done(&mut self, r: Result<StylizeOutput, String>) {
        match r {
            Ok(out) => {
                let mut timings = Vec::new();
                if let Some((ids, p, ms)) = out.prepared {
                    timings.push(("geometry + voxels".to_string(), ms));
                    self.prepared = Some((ids, p));
                }
                self.own_embedding = out.own.or(self.own_embedding.take());
                for (i, e) in out.embeddings {
                    if let Some(entry) = self.styles.entries.get_mut(i) {
                        entry.embedding = Some(e);
                    }
                }
                timings.extend(out.result.timings);
                self.timings = timings;
                if let Err(e) = self.view.set_scene(&self.gpu, &out.result.scene) {
                    self.report(format!("showing the scene: {e}"));
                }
                if self.orbit.is_none() {
                    self.orbit = self.home_camera(&out.result.scene);
                }
                self.scene = Some(out.result.scene);
                self.shown = Some(out.settings);
                self.stylizations += 1;
                if self.stylizations == 1 {
                    self.report_first_stylization();
                }
            }
            Err(e) if e == CANCELLED => {
                // Keep what is on screen; the settings stay as chosen until the next change.
                self.shown = Some(self.settings);
            }
            Err(e) => {
                self.report(format!("stylizing: {e}"));
                self.shown = Some(self.settings);
            }
        }
    }

    /// Logs (and in the browser hands to the page) the time to the first stylized scene.
    fn report_first_stylization(&self) {
        let r = serde_json::json!({
            "ok": true,
            "first_stylization_ms": self.started.elapsed().as_secs_f64() * 1e3,
            "gaussians": self.scene.as_ref().map_or(0, |s| s.len()),
            "views": self.prepared.as_ref().map_or(0, |(ids, _)| ids.len()),
            "view_size": self.view_settings.size,
            "adapter": self.gpu.describe(),
            "timings_ms": self.timings.iter().map(|(k, v)| (k.clone(), serde_json::json!(v)))
                .collect::<serde_json::Map<_, _>>(),
        });
        log::info!("first stylization: {r}");
        #[cfg(target_arch = "wasm32")]
        crate::web::report(&r.to_string());
    }

    fn start_swatches(&mut self, progress: Progress) {
        let Some(models) = self.models.clone() else {
            return;
        };
        let missing: Vec<_> = self
            .styles
            .missing_swatches()
            .into_iter()
            .map(|i| (i, self.styles.entries[i].clone()))
            .collect();
        if missing.is_empty() {
            return;
        }
        let gpu = self.gpu.clone();
        let p = progress.clone();
        self.running = Some(Running::Swatches(spawn(
            "style swatches",
            progress,
            async move { engine::swatches(&gpu, &models, &missing, &p).await },
        )));
    }

    fn swatches_done(&mut self, ui_ctx: &egui::Context, r: Result<Swatches, String>) {
        match r {
            Ok(list) => {
                for (i, swatch, emb) in list {
                    if let Some(e) = self.styles.entries.get_mut(i) {
                        if emb.is_some() {
                            e.embedding = emb;
                        }
                        self.swatch_textures.resize(i + 1, None);
                        self.swatch_textures[i] = Some(texture(ui_ctx, &e.name, &swatch));
                        e.swatch = Some(swatch);
                    }
                }
            }
            Err(e) if e == CANCELLED => {}
            Err(e) => self.report(format!("swatches: {e}")),
        }
    }

    fn cancel(&mut self) {
        if let Some(r) = &self.running {
            r.label_and_progress().1.cancel();
        }
    }

    /// The view that frames the scene from the first chosen content camera.
    fn home_camera(&self, scene: &GaussianScene) -> Option<OrbitCamera> {
        let bounds = SceneBounds::of_scene(scene)?;
        let up = self.content.as_ref().map_or([0.0, 1.0, 0.0], |c| c.up);
        let first = self
            .prepared
            .as_ref()
            .and_then(|(_, p)| p.views().first())
            .and_then(|v| v.camera);
        match first {
            Some(cam) => OrbitCamera::framing_from(&bounds, up, &cam),
            None => OrbitCamera::framing(&bounds, up, 0.0, 0.4),
        }
    }

    /// Files dropped on the window: scenes open as content, images become styles.
    fn handle_drops(&mut self, ctx: &egui::Context) {
        let dropped = ctx.input(|i| i.raw.dropped_files.clone());
        for f in dropped {
            let path = f.path().to_path_buf();
            let ext = path
                .extension()
                .and_then(|e| e.to_str())
                .unwrap_or("")
                .to_ascii_lowercase();
            let image = matches!(ext.as_str(), "png" | "jpg" | "jpeg");
            #[cfg(not(target_arch = "wasm32"))]
            {
                let name = path.display().to_string();
                if image {
                    match f.bytes() {
                        Ok(b) => {
                            let mut s = self.settings;
                            self.add_style_image(&name, &b, &mut s);
                            self.settings = s;
                        }
                        Err(e) => self.report(format!("{name}: {e}")),
                    }
                } else {
                    self.open(Source::Path(path));
                }
            }
            #[cfg(target_arch = "wasm32")]
            crate::web::read_dropped(ctx.clone(), f, image);
        }
    }

    /// One UI frame.
    pub fn frame(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        self.egui_ctx.get_or_insert_with(|| ctx.clone());
        // A GPU error outside any job (the 3D view's draws) is shown, not lost; a running job
        // collects its own with its readback.
        if self.running.is_none()
            && let Some(e) = self.gpu.take_uncaptured_error()
        {
            self.report(format!(
                "GPU error: {e} (try fewer views or a smaller view size)"
            ));
        }
        #[cfg(target_arch = "wasm32")]
        for picked in crate::web::take_picked() {
            match picked {
                (crate::web::Pick::Content, name, bytes) => {
                    self.open(Source::Bytes { name, bytes });
                }
                (crate::web::Pick::Style, name, bytes) => {
                    let mut s = self.settings;
                    self.add_style_image(&name, &bytes, &mut s);
                    self.settings = s;
                }
            }
        }
        self.handle_drops(&ctx);
        self.drive_jobs(&ctx);
        egui::Panel::top("top").show(ui, |ui| {
            ui.horizontal(|ui| {
                ui.heading("Stylos-rs");
                ui.label("multi-view 3D stylization with Gaussian splatting");
            });
        });
        egui::Panel::bottom("status").show(ui, |ui| self.status_bar(ui));
        egui::Panel::left("content")
            .resizable(true)
            .default_size(250.0)
            .size_range(180.0..=420.0)
            .show(ui, |ui| self.content_panel(ui));
        egui::Panel::right("style")
            .resizable(true)
            .default_size(270.0)
            .size_range(200.0..=420.0)
            .show(ui, |ui| {
                self.style_panel(ui);
                ui.separator();
                self.export_panel(ui);
            });
        egui::CentralPanel::default()
            .frame(egui::Frame::NONE)
            .show(ui, |ui| self.central_view(ui, frame));
        if self.running.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
    }
}

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        self.frame(ui, frame);
    }
}

/// A texture for egui from an RGB image (thumbnails and swatches: small CPU uploads).
fn texture(ctx: &egui::Context, name: &str, rgb: &Rgb8) -> TextureHandle {
    let img = egui::ColorImage::from_rgb([rgb.width as usize, rgb.height as usize], &rgb.data);
    ctx.load_texture(name, img, TextureOptions::LINEAR)
}

/// Runs a short future to completion natively; in the browser blocking is impossible (`None`).
fn pollster_or_async<F: std::future::Future>(f: F) -> Option<F::Output> {
    #[cfg(not(target_arch = "wasm32"))]
    {
        Some(pollster::block_on(f))
    }
    #[cfg(target_arch = "wasm32")]
    {
        drop(f);
        None
    }
}
