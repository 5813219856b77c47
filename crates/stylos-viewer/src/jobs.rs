//! Long work off the UI: natively a worker thread that drives the async job with `pollster`, in the
//! browser a task on the event loop (the GPU readbacks are where it yields). Each job reports its
//! progress and can be cancelled; a cancelled job stops at its next check and its result is
//! dropped.
use std::future::Future;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// Shared between a job and the UI.
#[derive(Clone, Default)]
pub struct Progress {
    state: Arc<Mutex<(f32, String)>>,
    cancelled: Arc<AtomicBool>,
    repaint: Option<egui::Context>,
}

/// The error a cancelled job stops with.
pub const CANCELLED: &str = "cancelled";

impl Progress {
    pub fn new(repaint: Option<egui::Context>) -> Self {
        Self {
            repaint,
            ..Self::default()
        }
    }

    /// Sets the fraction done and what is happening now.
    pub fn set(&self, fraction: f32, what: &str) {
        *self.state.lock().unwrap_or_else(|e| e.into_inner()) = (fraction, what.to_string());
        if let Some(c) = &self.repaint {
            c.request_repaint();
        }
    }

    pub fn get(&self) -> (f32, String) {
        self.state.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    pub fn cancel(&self) {
        self.cancelled.store(true, Ordering::Relaxed);
    }

    pub fn is_cancelled(&self) -> bool {
        self.cancelled.load(Ordering::Relaxed)
    }

    /// `Err(CANCELLED)` once the job was cancelled: `progress.check()?` between stages.
    pub fn check(&self) -> Result<(), String> {
        if self.is_cancelled() {
            Err(CANCELLED.to_string())
        } else {
            Ok(())
        }
    }
}

/// A running job whose output is `T`.
pub struct Job<T> {
    pub label: String,
    pub progress: Progress,
    result: Arc<Mutex<Option<Result<T, String>>>>,
}

impl<T> Job<T> {
    /// The result once the job has ended (taken once).
    pub fn take_result(&self) -> Option<Result<T, String>> {
        self.result.lock().unwrap_or_else(|e| e.into_inner()).take()
    }
}

/// Starts `work` off the UI thread (natively) or on the event loop (in the browser).
#[cfg(not(target_arch = "wasm32"))]
pub fn spawn<T, F>(label: &str, progress: Progress, work: F) -> Job<T>
where
    T: Send + 'static,
    F: Future<Output = Result<T, String>> + Send + 'static,
{
    let result = Arc::new(Mutex::new(None));
    let slot = result.clone();
    let p = progress.clone();
    let name = label.to_string();
    let spawned = std::thread::Builder::new()
        .name(format!("job: {label}"))
        .spawn(move || {
            let r = pollster::block_on(work);
            *slot.lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
            p.set(1.0, "done");
        });
    if let Err(e) = spawned {
        *result.lock().unwrap_or_else(|e| e.into_inner()) =
            Some(Err(format!("{name}: cannot start a worker thread: {e}")));
    }
    Job {
        label: label.to_string(),
        progress,
        result,
    }
}

/// Starts `work` off the UI thread (natively) or on the event loop (in the browser).
#[cfg(target_arch = "wasm32")]
pub fn spawn<T, F>(label: &str, progress: Progress, work: F) -> Job<T>
where
    T: 'static,
    F: Future<Output = Result<T, String>> + 'static,
{
    let result = Arc::new(Mutex::new(None));
    let slot = result.clone();
    let p = progress.clone();
    wasm_bindgen_futures::spawn_local(async move {
        let r = work.await;
        *slot.lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
        p.set(1.0, "done");
    });
    Job {
        label: label.to_string(),
        progress,
        result,
    }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;

    fn wait<T>(job: &Job<T>) -> Result<T, String> {
        loop {
            if let Some(r) = job.take_result() {
                return r;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
    }

    #[test]
    fn a_job_reports_its_result_and_progress() {
        let p = Progress::new(None);
        let job = spawn("sum", p.clone(), async { Ok(2 + 2) });
        assert_eq!(wait(&job), Ok(4));
        assert_eq!(job.progress.get().0, 1.0);
    }

    #[test]
    fn a_cancelled_job_stops_at_its_next_check() {
        let p = Progress::new(None);
        p.cancel();
        let q = p.clone();
        let job = spawn("stages", p, async move {
            q.check()?;
            Ok(1)
        });
        assert_eq!(wait(&job), Err(CANCELLED.to_string()));
    }
}
