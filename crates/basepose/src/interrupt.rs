//! Stopping a long solve or batch from outside.

use std::sync::atomic::Ordering;

/// Asked now and then whether a long solve or batch should stop: every
/// [`INTERRUPT_CHECK_INTERVAL`] iterations of a solve and before each task of a batch. An
/// interrupted solve returns [`Error::Interrupted`](crate::Error::Interrupted); so does every task of a batch that had not
/// started. An `AtomicBool` set from another thread is one; any `Fn() -> bool` is another (the
/// Python bindings check for Ctrl-C in one).
pub trait Interrupt: Sync {
    /// Whether to stop now.
    fn interrupted(&self) -> bool;
}

impl Interrupt for std::sync::atomic::AtomicBool {
    fn interrupted(&self) -> bool {
        self.load(Ordering::Relaxed)
    }
}

impl<F: Fn() -> bool + Sync> Interrupt for F {
    fn interrupted(&self) -> bool {
        self()
    }
}

/// How many iterations a solve runs between two questions to its [`Interrupt`] (a few
/// milliseconds of solving).
pub const INTERRUPT_CHECK_INTERVAL: usize = 4096;
