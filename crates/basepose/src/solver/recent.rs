//! What an attempt's last iterations did, for the diagnosis of a solve that did not converge.

use super::{Status, RECENT_ITERATIONS};

/// What happened in an attempt's last [`RECENT_ITERATIONS`] iterations, one bit per iteration
/// (the newest lowest), for the diagnosis of a solve that did not converge.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Recent {
    /// The costmap truncated the base step.
    truncated: u32,
    /// A collision damper or the collision truncation held the step back.
    held: u32,
    /// A bounded joint sat at a limit after the step.
    at_limit: u32,
    /// Iterations recorded, up to [`RECENT_ITERATIONS`].
    count: usize,
}

impl Recent {
    const MASK: u32 = (1 << RECENT_ITERATIONS) - 1;

    pub(super) fn push(&mut self, truncated: bool, held: bool, at_limit: bool) {
        let shift = |bits: u32, flag: bool| ((bits << 1) | u32::from(flag)) & Self::MASK;
        self.truncated = shift(self.truncated, truncated);
        self.held = shift(self.held, held);
        self.at_limit = shift(self.at_limit, at_limit);
        self.count = (self.count + 1).min(RECENT_ITERATIONS);
    }

    /// Why an attempt ended short of the tolerance.
    pub(super) fn diagnose(&self, improving: bool) -> Status {
        let most = |bits: u32| self.count > 0 && 2 * bits.count_ones() as usize >= self.count;
        if improving {
            Status::MaxIterations
        } else if most(self.truncated) {
            Status::BaseBlocked
        } else if most(self.held) {
            Status::CollisionBlocked
        } else if most(self.at_limit) {
            Status::JointLimits
        } else {
            Status::Stalled
        }
    }
}
