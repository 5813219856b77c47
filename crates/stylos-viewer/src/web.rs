//! The browser side: the entry point the page calls, the file picker, downloads, dropped files,
//! and the page's hook for the result of the first stylization (`window.stylosReport`).
use std::cell::RefCell;

use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;

/// What a picked or dropped file becomes.
#[derive(Clone, Copy, Debug)]
pub enum Pick {
    Content,
    Style,
}

thread_local! {
    static PICKED: RefCell<Vec<(Pick, String, Vec<u8>)>> = const { RefCell::new(Vec::new()) };
}

/// Files read since the last frame.
pub fn take_picked() -> Vec<(Pick, String, Vec<u8>)> {
    PICKED.with(|p| std::mem::take(&mut *p.borrow_mut()))
}

fn push(kind: Pick, name: String, bytes: Vec<u8>, ctx: &egui::Context) {
    PICKED.with(|p| p.borrow_mut().push((kind, name, bytes)));
    ctx.request_repaint();
}

/// Opens the browser's file picker; the file arrives through [`take_picked`].
pub fn pick_file(ctx: egui::Context, kind: Pick) {
    let Some(doc) = web_sys::window().and_then(|w| w.document()) else {
        return;
    };
    let Ok(input) = doc.create_element("input").and_then(|e| {
        e.dyn_into::<web_sys::HtmlInputElement>()
            .map_err(Into::into)
    }) else {
        return;
    };
    input.set_type("file");
    input.set_accept(match kind {
        Pick::Content => ".glb,.gltf,.ply",
        Pick::Style => "image/png,image/jpeg",
    });
    let el = input.clone();
    let on_change = Closure::<dyn FnMut()>::new(move || {
        let Some(file) = el.files().and_then(|f| f.get(0)) else {
            return;
        };
        let ctx = ctx.clone();
        wasm_bindgen_futures::spawn_local(async move {
            let name = file.name();
            match wasm_bindgen_futures::JsFuture::from(file.array_buffer()).await {
                Ok(buf) => push(kind, name, js_sys::Uint8Array::new(&buf).to_vec(), &ctx),
                Err(e) => log::error!("{name}: {e:?}"),
            }
        });
    });
    input.set_onchange(Some(on_change.as_ref().unchecked_ref()));
    on_change.forget();
    input.click();
}

/// Reads a file dropped on the canvas.
pub fn read_dropped(ctx: egui::Context, file: egui::DroppedFileHandle, image: bool) {
    wasm_bindgen_futures::spawn_local(async move {
        let name = file.path().display().to_string();
        match file.bytes_async().await {
            Ok(b) => push(
                if image { Pick::Style } else { Pick::Content },
                name,
                b,
                &ctx,
            ),
            Err(e) => log::error!("{name}: {e}"),
        }
    });
}

/// Offers `bytes` as a download named `name`.
pub fn download(name: &str, bytes: &[u8]) -> Result<(), String> {
    let fail = |e: JsValue| format!("download of {name}: {e:?}");
    let doc = web_sys::window()
        .and_then(|w| w.document())
        .ok_or("no document")?;
    let parts = js_sys::Array::of1(&js_sys::Uint8Array::from(bytes));
    let blob = web_sys::Blob::new_with_u8_array_sequence(&parts).map_err(fail)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(fail)?;
    let a: web_sys::HtmlAnchorElement = doc
        .create_element("a")
        .map_err(fail)?
        .dyn_into()
        .map_err(|_| "not an anchor".to_string())?;
    a.set_href(&url);
    a.set_download(name);
    a.click();
    web_sys::Url::revoke_object_url(&url).map_err(fail)?;
    Ok(())
}

/// Hands `json` to `window.stylosReport` when the page defines it (the browser test does).
pub fn report(json: &str) {
    let Some(w) = web_sys::window() else { return };
    if let Ok(f) = js_sys::Reflect::get(&w, &JsValue::from_str("stylosReport"))
        && let Some(f) = f.dyn_ref::<js_sys::Function>()
    {
        let _ = f.call1(&JsValue::NULL, &JsValue::from_str(json));
    }
}

/// Starts the viewer in the canvas with id `canvas_id` (called by `index.html`).
#[wasm_bindgen]
pub async fn start(canvas_id: String) -> Result<(), JsValue> {
    let _ = console_log();
    let doc = web_sys::window()
        .and_then(|w| w.document())
        .ok_or("no document")?;
    let canvas: web_sys::HtmlCanvasElement = doc
        .get_element_by_id(&canvas_id)
        .ok_or_else(|| format!("no element #{canvas_id}"))?
        .dyn_into()
        .map_err(|_| format!("#{canvas_id} is not a canvas"))?;
    let options = eframe::WebOptions {
        wgpu_options: crate::wgpu_configuration(Some(stylos::gpu::wgpu::Backends::BROWSER_WEBGPU)),
        ..Default::default()
    };
    eframe::WebRunner::new()
        .start(
            canvas,
            options,
            Box::new(|cc| {
                let gpu = crate::gpu_from_frame(cc)?;
                log::info!("GPU: {}", gpu.describe());
                Ok(Box::new(crate::ViewerApp::new(
                    gpu,
                    crate::content::Source::Default,
                )))
            }),
        )
        .await
}

/// Routes `log` to the browser console.
fn console_log() -> Result<(), log::SetLoggerError> {
    struct Console;
    impl log::Log for Console {
        fn enabled(&self, m: &log::Metadata) -> bool {
            m.level() <= log::Level::Info
        }
        fn log(&self, r: &log::Record) {
            if self.enabled(r.metadata()) {
                let line = format!("{}: {}", r.level(), r.args());
                web_sys::console::log_1(&JsValue::from_str(&line));
            }
        }
        fn flush(&self) {}
    }
    static LOGGER: Console = Console;
    log::set_logger(&LOGGER).map(|()| log::set_max_level(log::LevelFilter::Info))
}
