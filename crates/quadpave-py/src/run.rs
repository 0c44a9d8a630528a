//! Running long Rust work without the GIL, interruptible by Ctrl-C.
//!
//! The work runs on its own thread; the calling thread waits without the GIL (so other
//! Python threads run, and several meshes can be made in parallel) and wakes up every
//! [`POLL`] to let Python handle signals. On `KeyboardInterrupt` the cancel flag is set (the
//! mesher stops at its next checkpoint) and the exception is raised at once.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::thread;
use std::time::{Duration, Instant};

use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;

use crate::errors;

/// How often the waiting thread checks for signals.
const POLL: Duration = Duration::from_millis(50);
/// Stack of the worker thread: paving recursion on big domains can be deep, and a spawned
/// thread's default 2 MiB is far less than a main thread's. Only touched pages cost memory.
const STACK: usize = 64 << 20;
/// How long past its time-out a worker that ignores the cancel flag is waited for before
/// the call gives up on it.
const GRACE: Duration = Duration::from_secs(2);

type Outcome<T> = thread::Result<quadpave::Result<T>>;

/// Run `work(cancel)` on a worker thread and wait for it as described in the module docs.
/// `timeout` is also enforced here, in case the work does not poll the flag.
/// `cancel` may be shared with other calls (a [`CancelToken`]): setting it from any thread
/// stops them all.
pub fn interruptible<T, F>(
    py: Python<'_>,
    timeout: Option<Duration>,
    cancel: Option<Arc<AtomicBool>>,
    work: F,
) -> PyResult<T>
where
    T: Send + 'static,
    F: FnOnce(Arc<AtomicBool>) -> quadpave::Result<T> + Send + 'static,
{
    let cancel = cancel.unwrap_or_default();
    let (tx, rx) = mpsc::channel::<Outcome<T>>();
    let flag = cancel.clone();
    let spawned = thread::Builder::new()
        .name("quadpave".into())
        .stack_size(STACK)
        .spawn(move || {
            let r = catch_unwind(AssertUnwindSafe(|| work(flag)));
            let _ = tx.send(r);
        });
    let handle = match spawned {
        Ok(h) => h,
        Err(e) => {
            return Err(errors::exception(
                py,
                "MeshingError",
                format!("could not start the meshing thread: {e}"),
            ))
        }
    };
    let started = Instant::now();
    let mut rx = rx;
    loop {
        // The receiver is moved in and out: it is `Send` but not `Sync`.
        let (back, got) = py.detach(move || {
            let got = rx.recv_timeout(POLL);
            (rx, got)
        });
        rx = back;
        match got {
            Ok(outcome) => {
                let _ = handle.join();
                return match outcome {
                    Ok(Ok(v)) => Ok(v),
                    // The worker saw the cancel flag before this loop did: the same
                    // interruption as below, not a time-out.
                    Ok(Err(quadpave::Error::Cancelled(_))) if cancel.load(Ordering::Relaxed) => {
                        Err(PyKeyboardInterrupt::new_err("meshing cancelled"))
                    }
                    Ok(Err(e)) => Err(errors::to_py(py, e)),
                    Err(payload) => Err(errors::from_panic(py, payload)),
                };
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {
                if cancel.load(Ordering::Relaxed) {
                    // Cancelled from elsewhere (another thread's Ctrl-C): do not wait for
                    // the worker to reach a checkpoint.
                    return Err(PyKeyboardInterrupt::new_err("meshing cancelled"));
                }
                if let Err(e) = py.check_signals() {
                    cancel.store(true, Ordering::Relaxed);
                    return Err(e);
                }
                if let Some(t) = timeout {
                    if started.elapsed() > t + GRACE {
                        cancel.store(true, Ordering::Relaxed);
                        return Err(errors::exception(
                            py,
                            "MeshTimeoutError",
                            format!("cancelled: time-out after {:.3} s", t.as_secs_f64()),
                        ));
                    }
                }
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                let _ = handle.join();
                return Err(errors::exception(
                    py,
                    "MeshingError",
                    "internal error: the meshing thread ended without a result".into(),
                ));
            }
        }
    }
}

/// A cancel flag Python code can share between several meshing calls (e.g. the parts of a
/// MultiPolygon meshed on a thread pool) and set from any thread.
#[pyclass(module = "quadpave._quadpave", frozen)]
#[derive(Default)]
pub struct CancelToken(pub Arc<AtomicBool>);

#[pymethods]
impl CancelToken {
    #[new]
    fn new() -> Self {
        Self::default()
    }
    /// Ask every call using this token to stop.
    fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
    #[getter]
    fn cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}
