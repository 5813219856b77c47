//! The run's stages: a spinner while each runs, its time printed and kept for `run.json`, and a
//! failure named by its stage (with what to try when the GPU ran out of room).
use std::time::Instant;

use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};

#[derive(Default)]
pub struct Stages {
    timings: Vec<(String, f64)>,
}

impl Stages {
    /// Runs `work` as the stage `name` (shown as `doing` while it runs).
    pub fn run<T>(
        &mut self,
        doing: &str,
        name: &str,
        work: impl FnOnce() -> Result<T>,
    ) -> Result<T> {
        let bar = ProgressBar::new_spinner();
        bar.set_style(
            ProgressStyle::with_template("{spinner} {msg} {elapsed}").expect("valid template"),
        );
        bar.set_message(doing.to_string());
        bar.enable_steady_tick(std::time::Duration::from_millis(120));
        let t = Instant::now();
        let result = work();
        bar.finish_and_clear();
        let value = result.map_err(|e| explain(name, e))?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        eprintln!("{name:<22} {ms:>9.1} ms");
        self.timings.push((name.to_string(), ms));
        Ok(value)
    }

    /// The time of the last stage that finished, in ms.
    pub fn last_ms(&self) -> f64 {
        self.timings.last().map_or(0.0, |t| t.1)
    }

    /// The stage times, in order, as a JSON map.
    pub fn to_json(&self) -> serde_json::Value {
        self.timings
            .iter()
            .map(|(k, v)| (k.clone(), serde_json::json!(v)))
            .collect::<serde_json::Map<_, _>>()
            .into()
    }
}

/// `error` as a failure of the stage `name`; a GPU that ran out of memory, lost its device or
/// refused a binding gets the advice to ask for less.
fn explain(name: &str, error: anyhow::Error) -> anyhow::Error {
    let text = format!("{error:#}");
    if stylos::gpu::GpuError::suggests_less_work(&text) {
        error.context(format!(
            "{name} failed on the GPU (try fewer --views or a smaller --size)"
        ))
    } else {
        error.context(format!("{name} failed"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use stylos::gpu::GpuError;

    #[test]
    fn a_failed_stage_is_named_and_a_full_gpu_gets_advice() {
        let oom = GpuError::Device("out of GPU memory: Out of Memory".into());
        let e = format!("{:#}", explain("stylize + fusion", oom.into()));
        assert!(
            e.starts_with(
                "stylize + fusion failed on the GPU (try fewer --views or a smaller --size): the GPU failed earlier"
            ),
            "{e}"
        );
        let other = anyhow::anyhow!("scene.glb: no scene");
        let e = format!("{:#}", explain("content views", other));
        assert_eq!(e, "content views failed: scene.glb: no scene");
        let mut stages = Stages::default();
        let err = stages
            .run("renders", "renders", || -> Result<()> {
                Err(GpuError::BindingTooLarge {
                    what: "tile lists".into(),
                    bytes: 1 << 31,
                    limit: 1 << 27,
                }
                .into())
            })
            .unwrap_err();
        assert!(format!("{err:#}").contains("renders failed on the GPU"));
        assert_eq!(stages.to_json(), serde_json::json!({}));
    }
}
