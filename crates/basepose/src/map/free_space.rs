//! Where the base centre may stand: the query the solver's costmap truncation (paper section
//! II-E) asks, the bisection of a blocked base step, a counter of queries, and the nearest free
//! point for a base that starts in an obstacle.

use std::sync::atomic::{AtomicUsize, Ordering};

/// Where the base centre may be: the solver keeps the base inside it. A costmap
/// inflated by the robot's radius is one.
pub trait FreeSpace: Sync {
    /// Whether the base centre may be at `(x, y)`.
    fn is_free(&self, x: f64, y: f64) -> bool;

    /// The largest fraction `s` in `[0, 1]` such that `from + s (to - from)` is free, found by
    /// bisection down to `tolerance` metres along the step; `from` must be free. It finds a
    /// boundary crossing, not necessarily the first one when the step jumps over an obstacle.
    fn free_fraction(&self, from: [f64; 2], to: [f64; 2], tolerance: f64) -> f64 {
        bisect_free_fraction(self, from, to, tolerance)
    }

    /// The unit direction away from the nearest obstacle at `(x, y)`, when the space knows it.
    /// A blocked base then slides along the obstacle instead of stopping dead; without it the
    /// base's x/y are locked for that step.
    fn outward_normal(&self, _x: f64, _y: f64) -> Option<[f64; 2]> {
        None
    }
}

/// The bisection of [`FreeSpace::free_fraction`], for implementations that override it.
pub fn bisect_free_fraction<F: FreeSpace + ?Sized>(
    space: &F,
    from: [f64; 2],
    to: [f64; 2],
    tolerance: f64,
) -> f64 {
    let point = |s: f64| [from[0] + s * (to[0] - from[0]), from[1] + s * (to[1] - from[1])];
    let end = point(1.0);
    if space.is_free(end[0], end[1]) {
        return 1.0;
    }
    let length = (to[0] - from[0]).hypot(to[1] - from[1]);
    if !(length.is_finite() && length > 0.0) {
        return 0.0;
    }
    // A non-positive or NaN tolerance bisects to the limit of f64: at most 64 halvings.
    let tolerance = if tolerance > 0.0 { tolerance } else { 0.0 };
    let (mut free, mut blocked) = (0.0_f64, 1.0_f64);
    for _ in 0..64 {
        if (blocked - free) * length <= tolerance {
            break;
        }
        let mid = 0.5 * (free + blocked);
        let p = point(mid);
        if space.is_free(p[0], p[1]) {
            free = mid;
        } else {
            blocked = mid;
        }
    }
    free
}

/// A [`FreeSpace`] that counts the queries made to another one, per instance (no global
/// counter). [`FreeSpace::is_free`] and [`FreeSpace::outward_normal`] are forwarded;
/// `free_fraction` is not: it is the default bisection over the counted `is_free`, so that every
/// point looked at is counted even when the wrapped space overrides it.
///
/// # Example
/// ```
/// use basepose::{CountingFreeSpace, FreeSpace};
///
/// struct HalfPlane;
/// impl FreeSpace for HalfPlane {
///     fn is_free(&self, x: f64, _y: f64) -> bool { x < 1.0 }
/// }
/// let counted = CountingFreeSpace::new(&HalfPlane);
/// assert!(counted.is_free(0.0, 0.0) && !counted.is_free(2.0, 0.0));
/// assert_eq!(counted.queries(), 2);
/// ```
pub struct CountingFreeSpace<'a> {
    inner: &'a dyn FreeSpace,
    queries: AtomicUsize,
}

impl std::fmt::Debug for CountingFreeSpace<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CountingFreeSpace")
            .field("queries", &self.queries())
            .finish_non_exhaustive()
    }
}

impl<'a> CountingFreeSpace<'a> {
    /// Counts the queries made to `inner`, from 0.
    pub fn new(inner: &'a dyn FreeSpace) -> Self {
        CountingFreeSpace {
            inner,
            queries: AtomicUsize::new(0),
        }
    }

    /// The number of `is_free` calls so far.
    pub fn queries(&self) -> usize {
        self.queries.load(Ordering::Relaxed)
    }
}

impl FreeSpace for CountingFreeSpace<'_> {
    fn is_free(&self, x: f64, y: f64) -> bool {
        self.queries.fetch_add(1, Ordering::Relaxed);
        self.inner.is_free(x, y)
    }

    /// Forwarded, counting as the four distance look-ups a costmap makes for it.
    fn outward_normal(&self, x: f64, y: f64) -> Option<[f64; 2]> {
        self.queries.fetch_add(4, Ordering::Relaxed);
        self.inner.outward_normal(x, y)
    }
}

/// How far [`SolverOptions::move_out_of_obstacle`] searches for a free base position (m).
pub(crate) const ESCAPE_RADIUS: f64 = 5.0;

/// The nearest free point on rings of growing radius around `from` (2 cm apart, 5 cm arcs).
pub(crate) fn nearest_free<F: FreeSpace + ?Sized>(space: &F, from: [f64; 2]) -> Option<[f64; 2]> {
    let ring_step = 0.02;
    let rings = (ESCAPE_RADIUS / ring_step) as usize;
    (1..=rings).find_map(|ring| {
        let radius = ring as f64 * ring_step;
        let samples = ((2.0 * std::f64::consts::PI * radius / 0.05).ceil() as usize).max(8);
        (0..samples).find_map(|i| {
            let angle = 2.0 * std::f64::consts::PI * i as f64 / samples as f64;
            let p = [from[0] + radius * angle.cos(), from[1] + radius * angle.sin()];
            space.is_free(p[0], p[1]).then_some(p)
        })
    })
}
