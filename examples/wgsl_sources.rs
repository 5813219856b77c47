//! Prints every WGSL kernel, its includes resolved, as one JSON object `{file: source}`: the input
//! of `scripts/check_wgsl_browser.py`, which compiles them all with the browser's own compiler.
//!
//!     cargo run --example wgsl_sources > dist/wgsl.json
fn main() -> anyhow::Result<()> {
    let mut all = serde_json::Map::new();
    for (file, _) in stylos::gpu::shader_files() {
        if file.ends_with(".part.wgsl") {
            continue;
        }
        let src = stylos::gpu::resolved_source(file)?;
        all.insert(file.to_string(), serde_json::Value::String(src));
    }
    println!("{}", serde_json::to_string(&all)?);
    Ok(())
}
