//! Long work that Ctrl-C stops: a solve checks for signals every few thousand iterations, a
//! batch between its tasks, and a progress callback that raises stops the batch too.
//!
//! Python runs signal handlers only on the main thread and only when asked, so Rust code that
//! holds no GIL for seconds must ask. A solve runs on the calling thread and asks through its
//! [`basepose::Interrupt`] (re-attaching to the interpreter for a moment); a batch runs on a
//! worker thread while the calling thread waits, asking for signals and reporting progress.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use pyo3::prelude::*;

use crate::errors::{raise, Class};

/// How often a waiting batch asks for signals.
const SIGNAL_POLL: Duration = Duration::from_millis(20);
/// How often a batch reports its progress.
const PROGRESS_PERIOD: Duration = Duration::from_millis(200);

/// The Python exception that stopped the work (a `KeyboardInterrupt`, or what a callback
/// raised), kept until the work has ended.
#[derive(Default)]
pub struct Pending(Mutex<Option<PyErr>>);

impl Pending {
    fn keep(&self, err: PyErr) {
        let mut slot = self.0.lock().unwrap_or_else(|e| e.into_inner());
        slot.get_or_insert(err);
    }

    /// The exception, if one stopped the work.
    pub fn take(&self) -> Option<PyErr> {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).take()
    }

    /// Whether Python has a signal pending, running its handler (which raises
    /// `KeyboardInterrupt` for Ctrl-C) and keeping what it raised.
    pub fn signalled(&self) -> bool {
        Python::attach(|py| match py.check_signals() {
            Ok(()) => false,
            Err(err) => {
                self.keep(err);
                true
            }
        })
    }
}

/// How a batch reports progress: a line on stderr, or a callable `f(done, total)`.
pub enum Progress {
    Print,
    Callback(Py<PyAny>),
}

impl Progress {
    /// `progress=` as Python gave it: None or False for none, True for a line on stderr, or a
    /// callable.
    pub fn from_argument(progress: Option<Bound<'_, PyAny>>) -> PyResult<Option<Self>> {
        let Some(progress) = progress else {
            return Ok(None);
        };
        if let Ok(flag) = progress.extract::<bool>() {
            return Ok(flag.then_some(Progress::Print));
        }
        if progress.is_callable() {
            return Ok(Some(Progress::Callback(progress.unbind())));
        }
        Err(raise(
            Class::InputError,
            format!(
                "progress must be True, False, None or a callable f(done, total), got {}",
                progress.get_type().name()?
            ),
        ))
    }

    fn report(&self, py: Python<'_>, done: usize, total: usize) -> PyResult<()> {
        match self {
            Progress::Print => {
                let end = if done == total { "\n" } else { "" };
                let line = format!("\rsolve_many: {done}/{total} solved{end}");
                py.import("sys")?
                    .getattr("stderr")?
                    .call_method1("write", (line,))?;
                Ok(())
            }
            Progress::Callback(callback) => callback.call1(py, (done, total)).map(|_| ()),
        }
    }
}

/// Runs `work(stop, done)` on a worker thread while this thread asks for signals every
/// [`SIGNAL_POLL`] and reports `done` of `total` to `progress` every [`PROGRESS_PERIOD`] (and at
/// the end). A signal, or a callback that raises, sets `stop` (the work must then end soon, as
/// `basepose::Solver::solve_many` does with it as its interrupt) and its exception is returned once
/// the work has ended; otherwise the work's result.
///
/// Must be called with the GIL released (inside `py.detach`).
pub fn run_batch<T: Send>(
    total: usize,
    progress: Option<&Progress>,
    work: impl FnOnce(&AtomicBool, &AtomicUsize) -> T + Send,
) -> PyResult<T> {
    let stop = AtomicBool::new(false);
    let done = AtomicUsize::new(0);
    let pending = Pending::default();
    let (finished, wait) = mpsc::channel::<()>();
    let result = std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let result = work(&stop, &done);
            let _ = finished.send(());
            result
        });
        let mut reported = None;
        let mut last_report = Instant::now();
        loop {
            let ended = !matches!(
                wait.recv_timeout(SIGNAL_POLL),
                Err(mpsc::RecvTimeoutError::Timeout)
            );
            if !stop.load(Ordering::Relaxed) && pending.signalled() {
                stop.store(true, Ordering::Relaxed);
            }
            if let Some(progress) = progress.filter(|_| !stop.load(Ordering::Relaxed)) {
                let now = done.load(Ordering::Relaxed);
                let due = ended || last_report.elapsed() >= PROGRESS_PERIOD;
                if due && reported != Some(now) {
                    reported = Some(now);
                    last_report = Instant::now();
                    if let Err(err) = Python::attach(|py| progress.report(py, now, total)) {
                        pending.keep(err);
                        stop.store(true, Ordering::Relaxed);
                    }
                }
            }
            if ended {
                break;
            }
        }
        worker.join()
    });
    if let Some(err) = pending.take() {
        return Err(err);
    }
    result.map_err(|_| {
        raise(
            Class::InternalError,
            "a solver thread panicked (please report it)".to_string(),
        )
    })
}

/// Reports progress for work done on the calling thread: `done` of `total`, every
/// [`PROGRESS_PERIOD`] and at the end.
pub struct InlineProgress<'a> {
    progress: Option<&'a Progress>,
    total: usize,
    last_report: Option<Instant>,
}

impl<'a> InlineProgress<'a> {
    pub fn new(progress: Option<&'a Progress>, total: usize) -> Self {
        InlineProgress {
            progress,
            total,
            last_report: None,
        }
    }

    /// Reports `done` when due; the callback's exception, if it raises.
    pub fn report(&mut self, done: usize) -> PyResult<()> {
        let Some(progress) = self.progress else {
            return Ok(());
        };
        let due = done == self.total || self.last_report.is_none_or(|t| t.elapsed() >= PROGRESS_PERIOD);
        if due {
            self.last_report = Some(Instant::now());
            Python::attach(|py| progress.report(py, done, self.total))?;
        }
        Ok(())
    }
}
