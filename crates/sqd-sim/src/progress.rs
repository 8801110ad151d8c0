//! What a long run's progress callback returns: nothing (the run goes on) or
//! a [`ControlFlow`] that can stop it (an interrupt from the caller, such as
//! Ctrl-C in Python).

use std::ops::ControlFlow;

/// The return value of a progress callback of [`crate::walk::walk`] and
/// [`crate::robustness::robustness`]: `()` never stops the run,
/// `ControlFlow::Break(())` stops it with `WalkError::Interrupted`.
pub trait Progress {
    /// Whether the caller asked to stop.
    fn stop(&self) -> bool;
}

impl Progress for () {
    fn stop(&self) -> bool {
        false
    }
}

impl Progress for ControlFlow<()> {
    fn stop(&self) -> bool {
        self.is_break()
    }
}
