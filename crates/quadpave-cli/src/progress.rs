//! A spinner on stderr for long runs. It appears only after a delay (short runs stay
//! silent), and only when enabled (not `--quiet`, stderr is a terminal).

use std::sync::mpsc::{channel, RecvTimeoutError, Sender};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// How long a run goes before the spinner shows.
const SHOW_AFTER: Duration = Duration::from_secs(1);

/// Spinner handle; dropping it removes the spinner.
pub struct Spinner {
    stop: Option<Sender<()>>,
    thread: Option<JoinHandle<()>>,
}

impl Spinner {
    /// Start a (delayed) spinner with this message; a no-op when `enabled` is false.
    pub fn start(message: String, enabled: bool) -> Spinner {
        if !enabled {
            return Spinner {
                stop: None,
                thread: None,
            };
        }
        let (tx, rx) = channel::<()>();
        let started = Instant::now();
        let thread = std::thread::spawn(move || {
            // Disconnection (the handle dropped) before the delay: the run was short.
            if rx.recv_timeout(SHOW_AFTER) != Err(RecvTimeoutError::Timeout) {
                return;
            }
            // Elapsed time of the whole run, not of the spinner.
            let pb = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr())
                .with_elapsed(started.elapsed());
            pb.set_style(
                ProgressStyle::with_template("{spinner} {msg} ({elapsed})")
                    .unwrap_or_else(|_| ProgressStyle::default_spinner()),
            );
            pb.set_message(message);
            pb.enable_steady_tick(Duration::from_millis(120));
            let _ = rx.recv();
            pb.finish_and_clear();
        });
        Spinner {
            stop: Some(tx),
            thread: Some(thread),
        }
    }
}

impl Drop for Spinner {
    fn drop(&mut self) {
        drop(self.stop.take());
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_short_run_neither_waits_nor_shows() {
        let t = Instant::now();
        drop(Spinner::start("short".into(), true));
        assert!(
            t.elapsed() < SHOW_AFTER / 2,
            "dropping must not wait for the delay"
        );
    }

    #[test]
    fn a_long_run_stops_the_spinner_on_drop() {
        let s = Spinner::start("long".into(), true);
        std::thread::sleep(SHOW_AFTER + Duration::from_millis(300));
        let t = Instant::now();
        drop(s);
        assert!(t.elapsed() < Duration::from_millis(500));
    }
}
