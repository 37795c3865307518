//! The step of a stacked task (several targets' rows over shared columns, see
//! [`SharedBase`](super::SharedBase)): the step of `step.rs` for any number of rows.
//!
//! The same weighted pseudo-inverse and nullspace term as the single-target step, and its error
//! clipping, fading and joint locking (`kernel.rs`), with `J W^-1 J^T` of size 6k x 6k solved by a general `L D L^T`
//! factorisation (falling back to damped least squares when ill-conditioned, as there), in
//! buffers allocated once per solve. The single-target path keeps its fixed-size 6x6 code.

use nalgebra::{DMatrix, DVector};

use crate::solver::kernel::{clipped_gain_error, null_space_scale, BaseMotion, Kernel, LockState};
use crate::solver::linalg::ILL_CONDITIONED;
use crate::solver::SolverOptions;

/// The per-DoF constants of the union of the chains' DoFs, gathered from each robot's solver.
#[derive(Clone, Debug)]
pub(in crate::solver) struct UnionDofs {
    pub(super) lower: Vec<f64>,
    pub(super) upper: Vec<f64>,
    pub(super) inverse_weights: DVector<f64>,
    pub(super) limit_gradient_scale: DVector<f64>,
    pub(super) null_space_metric: Option<DVector<f64>>,
    pub(super) limit_cost_scale: DVector<f64>,
    pub(super) centres: DVector<f64>,
}

impl UnionDofs {
    /// Clamps every bounded DoF of `q` to its limits (eq. 6).
    pub(super) fn clamp(&self, q: &mut DVector<f64>) {
        for (i, v) in q.iter_mut().enumerate() {
            *v = v.clamp(self.lower[i], self.upper[i]);
        }
    }

    pub(super) fn at_a_limit(&self, q: &DVector<f64>) -> bool {
        q.iter().enumerate().any(|(i, v)| {
            self.lower[i].is_finite()
                && self.upper[i].is_finite()
                && (*v <= self.lower[i] || *v >= self.upper[i])
        })
    }

    pub(super) fn within_limits(&self, q: &DVector<f64>) -> bool {
        q.iter()
            .enumerate()
            .all(|(i, v)| *v >= self.lower[i] && *v <= self.upper[i])
    }

    /// H of eq. (7) with k_i = 1 over every DoF of the union.
    pub(super) fn joint_limit_cost(&self, q: &DVector<f64>) -> f64 {
        (0..q.len())
            .map(|i| self.limit_cost_scale[i] * (q[i] - self.centres[i]).powi(2))
            .sum()
    }
}

/// Per-solve buffers of the stacked step (m rows, n DoFs).
pub(super) struct StackedScratch {
    pub(super) spring: f64,
    pub(super) active: DVector<f64>,
    locked: Vec<bool>,
    released: Vec<bool>,
    multipliers: DVector<f64>,
    null_multipliers: DVector<f64>,
    metric_used: bool,
    null_space_scale: f64,
    gradient: DVector<f64>,
    pub(super) qdot: DVector<f64>,
    pub(super) next: DVector<f64>,
    /// `J W^-1 J^T` and `J P W^-1 J^T` (m x m), their factors, and the right-hand sides.
    a: DMatrix<f64>,
    a_metric: DMatrix<f64>,
    factors: DMatrix<f64>,
    task: DVector<f64>,
    pull: DVector<f64>,
    rhs: DVector<f64>,
    rhs_metric: DVector<f64>,
}

impl StackedScratch {
    pub(super) fn new(rows: usize, n: usize) -> Self {
        StackedScratch {
            spring: 1.0,
            active: DVector::zeros(n),
            locked: vec![false; n],
            released: vec![false; n],
            multipliers: DVector::zeros(rows),
            null_multipliers: DVector::zeros(rows),
            metric_used: false,
            null_space_scale: 0.0,
            gradient: DVector::zeros(n),
            qdot: DVector::zeros(n),
            next: DVector::zeros(n),
            a: DMatrix::zeros(rows, rows),
            a_metric: DMatrix::zeros(rows, rows),
            factors: DMatrix::zeros(rows, rows),
            task: DVector::zeros(rows),
            pull: DVector::zeros(rows),
            rhs: DVector::zeros(rows),
            rhs_metric: DVector::zeros(rows),
        }
    }
}

/// `J diag(w) J^T` into `out`: the upper triangle by one rank-one update per weighted column,
/// then mirrored (the dynamic-size counterpart of `linalg::weighted_gram`).
fn weighted_gram(jacobian: &DMatrix<f64>, weight: impl Fn(usize) -> f64, out: &mut DMatrix<f64>) {
    let m = jacobian.nrows();
    let data = jacobian.as_slice();
    let gram = out.as_mut_slice();
    gram.fill(0.0);
    for i in 0..jacobian.ncols() {
        let w = weight(i);
        if w == 0.0 {
            continue;
        }
        let column = &data[i * m..(i + 1) * m];
        // Column k of the upper triangle, rows 0..=k (column-major storage).
        for (k, &ck) in column.iter().enumerate() {
            let wk = w * ck;
            if wk == 0.0 {
                continue;
            }
            let target = &mut gram[k * m..k * m + k + 1];
            for (g, &cr) in target.iter_mut().zip(column) {
                *g += wk * cr;
            }
        }
    }
    for k in 0..m {
        for r in 0..k {
            gram[r * m + k] = gram[k * m + r];
        }
    }
}

/// Factors the symmetric `a` as `L D L^T` into `factors` (L below the diagonal, D on it; both
/// column-major) and returns the smallest and largest pivot; `None` when a pivot is not
/// positive.
fn ldlt(a: &DMatrix<f64>, factors: &mut DMatrix<f64>) -> Option<(f64, f64)> {
    let m = a.nrows();
    let a = a.as_slice();
    let f = factors.as_mut_slice();
    let (mut min, mut max) = (f64::INFINITY, 0.0_f64);
    for j in 0..m {
        let mut pivot = a[j * m + j];
        for k in 0..j {
            let l = f[k * m + j];
            pivot -= l * l * f[k * m + k];
        }
        if pivot.is_nan() || pivot <= 0.0 {
            return None;
        }
        f[j * m + j] = pivot;
        min = min.min(pivot);
        max = max.max(pivot);
        for i in j + 1..m {
            let mut sum = a[j * m + i];
            for k in 0..j {
                sum -= f[k * m + i] * f[k * m + j] * f[k * m + k];
            }
            f[j * m + i] = sum / pivot;
        }
    }
    Some((min, max))
}

/// `z` with `L D L^T z = b`, from the factors of [`ldlt`].
fn ldlt_solve(factors: &DMatrix<f64>, b: &DVector<f64>, z: &mut DVector<f64>) {
    let m = b.len();
    let f = factors.as_slice();
    let z = z.as_mut_slice();
    for i in 0..m {
        let mut sum = b[i];
        for k in 0..i {
            sum -= f[k * m + i] * z[k];
        }
        z[i] = sum;
    }
    for i in 0..m {
        z[i] /= f[i * m + i];
    }
    for i in (0..m).rev() {
        let mut sum = z[i];
        for k in i + 1..m {
            sum -= f[i * m + k] * z[k];
        }
        z[i] = sum;
    }
}

/// Solves `a z = b` into `z` (`a` symmetric positive semi-definite) by [`ldlt`], falling back to
/// damped least squares when `a` is ill-conditioned (the pivot ratio test of the 6x6 solve);
/// returns whether it damped. `a` is left damped when it was.
fn solve_spd_into(
    a: &mut DMatrix<f64>,
    b: &DVector<f64>,
    factors: &mut DMatrix<f64>,
    z: &mut DVector<f64>,
) -> bool {
    if let Some((min, max)) = ldlt(a, factors) {
        if min / max > ILL_CONDITIONED {
            ldlt_solve(factors, b, z);
            return false;
        }
    }
    let m = a.nrows();
    let damping = 1e-2 * a.trace().max(1e-12) / m as f64;
    for j in 0..m {
        a[(j, j)] += damping;
    }
    match ldlt(a, factors) {
        Some(_) => ldlt_solve(factors, b, z),
        None => z.fill(0.0),
    }
    true
}

/// The stacked step for a union of DoFs under one set of options.
pub(super) struct Stacked<'s> {
    pub(super) dofs: &'s UnionDofs,
    pub(super) options: &'s SolverOptions,
}

impl Stacked<'_> {
    /// The update of eq. (4) for the stacked task: writes `scratch.qdot` and returns whether the
    /// step was damped. `error` has 6 rows per target, free rows zero (as in `jacobian`).
    pub(super) fn step(
        &self,
        q: &DVector<f64>,
        error: &DVector<f64>,
        jacobian: &DMatrix<f64>,
        constrained: &[bool],
        base: BaseMotion,
        scratch: &mut StackedScratch,
    ) -> bool {
        scratch.active.copy_from(&self.dofs.inverse_weights);
        base.restrict(&mut scratch.active);
        let mut task = std::mem::take(&mut scratch.task);
        for (rows, out) in error
            .as_slice()
            .chunks_exact(6)
            .zip(task.as_mut_slice().chunks_exact_mut(6))
        {
            clipped_gain_error(self.options, rows, out);
        }
        let fade = null_space_scale(self.options, error.norm()) * scratch.spring;
        let damped = self.step_with_locking(q, &task, fade, jacobian, constrained, scratch);
        scratch.task = task;
        base.expand(&mut scratch.qdot);
        damped
    }
}

impl LockState for StackedScratch {
    fn locks(&mut self) -> (&mut DVector<f64>, &mut [bool], &mut [bool]) {
        (&mut self.active, &mut self.locked, &mut self.released)
    }

    fn velocity(&self, i: usize) -> f64 {
        self.qdot[i]
    }
}

/// The stacked kernel: 6 rows per target over the union of the DoFs.
impl Kernel for Stacked<'_> {
    type Task = DVector<f64>;
    type Jacobian = DMatrix<f64>;
    type Constrained = [bool];
    type Scratch = StackedScratch;

    fn options(&self) -> &SolverOptions {
        self.options
    }

    fn bounds(&self, i: usize) -> (f64, f64) {
        (self.dofs.lower[i], self.dofs.upper[i])
    }

    fn inverse_weights(&self) -> &DVector<f64> {
        &self.dofs.inverse_weights
    }

    fn weighted_step(
        &self,
        q: &DVector<f64>,
        task: &DVector<f64>,
        null_space_scale: f64,
        jacobian: &DMatrix<f64>,
        constrained: &[bool],
        scratch: &mut StackedScratch,
    ) -> bool {
        let dofs = self.dofs;
        let mut pulling = false;
        for i in 0..q.len() {
            scratch.gradient[i] = null_space_scale
                * scratch.active[i]
                * dofs.limit_gradient_scale[i]
                * (q[i] - dofs.centres[i]);
            pulling |= scratch.gradient[i] != 0.0;
        }
        let metric = dofs.null_space_metric.as_ref().filter(|_| pulling);
        let active = &scratch.active;
        weighted_gram(jacobian, |i| active[i], &mut scratch.a);
        if let Some(p) = metric {
            weighted_gram(jacobian, |i| active[i] * p[i], &mut scratch.a_metric);
        }
        jacobian.mul_to(&scratch.gradient, &mut scratch.pull);
        // Literal: one solve, J# (K e + J g) - g. Metric: J# K e - g + P W^-1 J^T A'^-1 J g.
        scratch.rhs.copy_from(task);
        if metric.is_none() {
            scratch.rhs += &scratch.pull;
        }
        scratch.rhs_metric.copy_from(&scratch.pull);
        for (row, constrained) in constrained.iter().enumerate() {
            if !constrained {
                scratch.a[(row, row)] = 1.0;
                scratch.rhs[row] = 0.0;
                scratch.a_metric[(row, row)] = 1.0;
                scratch.rhs_metric[row] = 0.0;
            }
        }
        let mut damped = solve_spd_into(
            &mut scratch.a,
            &scratch.rhs,
            &mut scratch.factors,
            &mut scratch.multipliers,
        );
        scratch.null_multipliers.fill(0.0);
        if metric.is_some() {
            damped |= solve_spd_into(
                &mut scratch.a_metric,
                &scratch.rhs_metric,
                &mut scratch.factors,
                &mut scratch.null_multipliers,
            );
        }
        scratch.metric_used = metric.is_some();
        scratch.null_space_scale = null_space_scale;
        for i in 0..q.len() {
            scratch.qdot[i] = self.joint_velocity(i, scratch.active[i], q, jacobian, scratch);
        }
        damped
    }

    fn joint_velocity(
        &self,
        i: usize,
        w: f64,
        q: &DVector<f64>,
        jacobian: &DMatrix<f64>,
        scratch: &StackedScratch,
    ) -> f64 {
        let dofs = self.dofs;
        let column = jacobian.column(i);
        let pull = scratch.null_space_scale * w * dofs.limit_gradient_scale[i] * (q[i] - dofs.centres[i]);
        let projected = match (&dofs.null_space_metric, scratch.metric_used) {
            (Some(p), true) => w * p[i] * column.dot(&scratch.null_multipliers),
            _ => 0.0,
        };
        w * column.dot(&scratch.multipliers) - pull + projected
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_general_solve_matches_a_dense_solve_and_damps_singular_systems() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::SmallRng::seed_from_u64(5);
        for m in [1, 6, 12, 24] {
            let j = DMatrix::from_fn(m, m + 5, |_, _| rng.random_range(-1.0..1.0));
            let mut a = DMatrix::zeros(m, m);
            weighted_gram(&j, |_| 1.0, &mut a);
            assert!((&a - &j * j.transpose()).norm() < 1e-12);
            let b = DVector::from_fn(m, |_, _| rng.random_range(-1.0..1.0));
            let (mut factors, mut z) = (DMatrix::zeros(m, m), DVector::zeros(m));
            let mut work = a.clone();
            assert!(!solve_spd_into(&mut work, &b, &mut factors, &mut z));
            let expected = a.clone().cholesky().unwrap().solve(&b);
            assert!(
                (&z - &expected).norm() < 1e-9 * expected.norm().max(1.0),
                "m = {m}"
            );
        }
        let mut singular = DMatrix::identity(12, 12);
        singular[(7, 7)] = 0.0;
        let (mut factors, mut z) = (DMatrix::zeros(12, 12), DVector::zeros(12));
        let damped = solve_spd_into(
            &mut singular,
            &DVector::from_element(12, 1.0),
            &mut factors,
            &mut z,
        );
        assert!(damped && z.iter().all(|v| v.is_finite()));
    }
}
