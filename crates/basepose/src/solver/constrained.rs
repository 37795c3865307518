//! The step with constraints of higher priority than the task: the collision velocity dampers.
//!
//! With `m` active constraints `C qdot = v` (one row per pair: the gradient of its distance and
//! the rate the damper allows), the step is the prioritised solution of three levels, each in
//! the nullspace of the ones before, all in the metric of `W`:
//!
//! 1. the constraints: `qdot_1 = W^-1 C^T A_1^-1 v`, `A_1 = C W^-1 C^T`;
//! 2. the task, with `M = W^-1 - W^-1 C^T A_1^-1 C W^-1` (the constraints' nullspace in the
//!    metric): `qdot_2 = M J^T A_2^-1 (K e - J qdot_1)`, `A_2 = J M J^T`;
//! 3. the nullspace pull `g` (joint limits and the collision cost, already scaled by `W^-1`):
//!    `u = M W g = g - W^-1 C^T A_1^-1 C g`, `qdot_3 = -(u - M J^T A_2^-1 J u)`.
//!
//! so that `C qdot = v` exactly and `J qdot = K e` when both fit in the DoFs (`A_2` is
//! invertible); when they do not, the task gives way (damped least squares on level 2). All
//! buffers are allocated with the solve; a step allocates nothing.

// Dense linear algebra on the leading m x m block of fixed buffers reads best with indices.
#![allow(clippy::needless_range_loop)]

use nalgebra::{DMatrix, DVector, Matrix6, Matrix6xX, Vector6};

use super::linalg::solve_spd_floored;

/// The most constraints active in one step.
pub(super) const MAX_ACTIVE: usize = 8;

/// Regularisation of `A_1`, relative to its largest diagonal entry: two pairs with nearly the same
/// gradient (two shapes of one link near one obstacle) make it singular.
const REGULARISATION: f64 = 1e-12;

/// Below this pivot ratio the task system `A_2` counts as ill-conditioned: the constraints took
/// (nearly) all the DoFs some task direction needs.
const TASK_ILL_CONDITIONED: f64 = 1e-6;

/// The least damping of an ill-conditioned `A_2` (m^2 or rad^2 per unit weight).
const TASK_DAMPING_FLOOR: f64 = 1e-4;

/// The active constraints of a step and the buffers of [`Constraints::step`].
#[derive(Debug)]
pub(super) struct Constraints {
    /// How many rows are active.
    rows: usize,
    /// The active rows' indices into the caller's list of pairs.
    pub(super) pairs: [usize; MAX_ACTIVE],
    /// C: one row per active constraint.
    c: DMatrix<f64>,
    /// v: the rate each row must have.
    v: [f64; MAX_ACTIVE],
    /// The level-1 multipliers `A_1^-1 v`.
    pub(super) z: [f64; MAX_ACTIVE],
    /// `W^-1 C^T` (n x MAX_ACTIVE).
    y: DMatrix<f64>,
    /// `A_1^-1 Y^T` (MAX_ACTIVE x n).
    x: DMatrix<f64>,
    /// The Cholesky factor of `A_1`.
    factor: [[f64; MAX_ACTIVE]; MAX_ACTIVE],
    /// M (n x n).
    m: DMatrix<f64>,
    /// J M (6 x n).
    jm: Matrix6xX<f64>,
    u: DVector<f64>,
}

impl Constraints {
    /// No constraint, buffers for `n` DoFs.
    pub(super) fn new(n: usize) -> Self {
        Constraints {
            rows: 0,
            pairs: [0; MAX_ACTIVE],
            c: DMatrix::zeros(MAX_ACTIVE, n),
            v: [0.0; MAX_ACTIVE],
            z: [0.0; MAX_ACTIVE],
            y: DMatrix::zeros(n, MAX_ACTIVE),
            x: DMatrix::zeros(MAX_ACTIVE, n),
            factor: [[0.0; MAX_ACTIVE]; MAX_ACTIVE],
            m: DMatrix::zeros(n, n),
            jm: Matrix6xX::zeros(n),
            u: DVector::zeros(n),
        }
    }

    /// Whether no row is active.
    pub(super) fn is_empty(&self) -> bool {
        self.rows == 0
    }

    /// Whether row capacity is left.
    pub(super) fn is_full(&self) -> bool {
        self.rows == MAX_ACTIVE
    }

    /// Removes every row.
    pub(super) fn clear(&mut self) {
        self.rows = 0;
    }

    /// Whether pair `pair` is active.
    pub(super) fn contains(&self, pair: usize) -> bool {
        self.pairs[..self.rows].contains(&pair)
    }

    /// Adds the row `gradient . qdot = rate` for pair `pair`, its base columns rewritten for a
    /// base that translates `along` one direction only (the x column becomes the derivative
    /// along it, the y column drops out, as in the caller's Jacobian); false when full.
    pub(super) fn push(&mut self, pair: usize, gradient: &[f64], rate: f64, along: Option<[f64; 2]>) -> bool {
        if self.is_full() {
            return false;
        }
        let k = self.rows;
        for (i, g) in gradient.iter().enumerate() {
            self.c[(k, i)] = *g;
        }
        if let Some([dx, dy]) = along {
            self.c[(k, 0)] = gradient[0] * dx + gradient[1] * dy;
            self.c[(k, 1)] = 0.0;
        }
        self.v[k] = rate;
        self.pairs[k] = pair;
        self.rows += 1;
        true
    }

    /// The first-order rate row `k` would get from a joint `i` with inverse weight `w` if it
    /// moved with the level-1 multipliers: `w C_ki z_k` summed over the rows.
    #[inline]
    pub(super) fn joint_share(&self, i: usize, w: f64) -> f64 {
        (0..self.rows).map(|k| w * self.c[(k, i)] * self.z[k]).sum()
    }

    /// The prioritised step (see the module documentation) into `qdot`, with inverse weights
    /// `w` (0 for locked joints), the task's right-hand side `task` (`K e`), the pull `g`, and
    /// the constrained task rows. Returns the level-2 multipliers and whether a level had to be
    /// damped.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn step(
        &mut self,
        w: &DVector<f64>,
        jacobian: &Matrix6xX<f64>,
        task: &Vector6<f64>,
        constrained: [bool; 6],
        g: &DVector<f64>,
        qdot: &mut DVector<f64>,
    ) -> (Vector6<f64>, bool) {
        let n = w.len();
        let m = self.rows;
        // Y = W^-1 C^T, A_1 = C Y.
        for k in 0..m {
            for i in 0..n {
                self.y[(i, k)] = w[i] * self.c[(k, i)];
            }
        }
        let mut a1 = [[0.0; MAX_ACTIVE]; MAX_ACTIVE];
        for r in 0..m {
            for k in r..m {
                let value: f64 = (0..n).map(|i| self.c[(r, i)] * self.y[(i, k)]).sum();
                a1[r][k] = value;
                a1[k][r] = value;
            }
        }
        let largest = (0..m).map(|r| a1[r][r]).fold(0.0_f64, f64::max).max(1e-12);
        let mut damped = false;
        for (r, row) in a1.iter_mut().enumerate().take(m) {
            row[r] += REGULARISATION * largest;
        }
        if !self.factorise(&a1, m) {
            // Not positive definite even so (a row of zeros: a pair no free DoF moves).
            for (r, row) in a1.iter_mut().enumerate().take(m) {
                row[r] += 1e-2 * largest;
            }
            damped = true;
            if !self.factorise(&a1, m) {
                self.rows = 0;
                return (Vector6::zeros(), true);
            }
        }
        // z = A_1^-1 v; X = A_1^-1 Y^T.
        let mut z = self.v;
        self.solve(&mut z, m);
        self.z = z;
        for i in 0..n {
            let mut column = [0.0; MAX_ACTIVE];
            for k in 0..m {
                column[k] = self.y[(i, k)];
            }
            self.solve(&mut column, m);
            for k in 0..m {
                self.x[(k, i)] = column[k];
            }
        }
        // M = W^-1 - Y X (symmetric).
        for j in 0..n {
            for i in 0..n {
                let yx: f64 = (0..m).map(|k| self.y[(i, k)] * self.x[(k, j)]).sum();
                self.m[(i, j)] = if i == j { w[i] } else { 0.0 } - yx;
            }
        }
        // qdot_1 = Y z.
        for i in 0..n {
            qdot[i] = (0..m).map(|k| self.y[(i, k)] * z[k]).sum();
        }
        // J M and A_2 = J M J^T; free rows get 1 on the diagonal and a zero right-hand side.
        // (Written out: nalgebra's gemm hands large products to matrixmultiply, which allocates
        // its packing buffers.)
        for j in 0..n {
            for r in 0..6 {
                self.jm[(r, j)] = (0..n).map(|i| jacobian[(r, i)] * self.m[(i, j)]).sum();
            }
        }
        let mut a2 = Matrix6::zeros();
        for r in 0..6 {
            for k in r..6 {
                let value: f64 = (0..n).map(|i| self.jm[(r, i)] * jacobian[(k, i)]).sum();
                a2[(r, k)] = value;
                a2[(k, r)] = value;
            }
        }
        let mut rhs = task - jacobian * &*qdot;
        // u = g - X^T (C g).
        let mut cg = [0.0; MAX_ACTIVE];
        for (k, value) in cg.iter_mut().enumerate().take(m) {
            *value = (0..n).map(|i| self.c[(k, i)] * g[i]).sum();
        }
        for i in 0..n {
            self.u[i] = g[i] - (0..m).map(|k| self.x[(k, i)] * cg[k]).sum::<f64>();
        }
        let mut ju = jacobian * &self.u;
        for (row, constrained) in constrained.iter().enumerate() {
            if !constrained {
                a2[(row, row)] = 1.0;
                rhs[row] = 0.0;
                ju[row] = 0.0;
            }
        }
        let (z2, task_damped) = solve_spd_floored(a2, rhs, TASK_ILL_CONDITIONED, TASK_DAMPING_FLOOR);
        let (s, _) = solve_spd_floored(a2, ju, TASK_ILL_CONDITIONED, TASK_DAMPING_FLOOR);
        // qdot += M J^T z2 - (u - M J^T s) = (J M)^T (z2 + s) - u.
        let combined = z2 + s;
        for i in 0..n {
            let share: f64 = (0..6).map(|r| self.jm[(r, i)] * combined[r]).sum();
            qdot[i] += share - self.u[i];
        }
        (z2, damped || task_damped)
    }

    /// The Cholesky factor of the leading `m x m` block of `a` into `self.factor`; false when it
    /// is not positive definite.
    fn factorise(&mut self, a: &[[f64; MAX_ACTIVE]; MAX_ACTIVE], m: usize) -> bool {
        for j in 0..m {
            let mut d = a[j][j];
            for k in 0..j {
                d -= self.factor[j][k] * self.factor[j][k];
            }
            if d.is_nan() || d <= 0.0 || d.is_infinite() {
                return false;
            }
            let d = d.sqrt();
            self.factor[j][j] = d;
            for i in (j + 1)..m {
                let mut s = a[i][j];
                for k in 0..j {
                    s -= self.factor[i][k] * self.factor[j][k];
                }
                self.factor[i][j] = s / d;
            }
        }
        true
    }

    /// Solves `A_1 x = b` in place with the factor.
    fn solve(&self, b: &mut [f64; MAX_ACTIVE], m: usize) {
        let l = &self.factor;
        for i in 0..m {
            let mut s = b[i];
            for k in 0..i {
                s -= l[i][k] * b[k];
            }
            b[i] = s / l[i][i];
        }
        for i in (0..m).rev() {
            let mut s = b[i];
            for k in (i + 1)..m {
                s -= l[k][i] * b[k];
            }
            b[i] = s / l[i][i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random 6 x n Jacobian and m random constraint rows.
    fn problem(n: usize, m: usize, seed: u64) -> (Matrix6xX<f64>, Vec<Vec<f64>>) {
        let mut state = seed;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let jacobian = Matrix6xX::from_fn(n, |_, _| next());
        let rows = (0..m).map(|_| (0..n).map(|_| next()).collect()).collect();
        (jacobian, rows)
    }

    #[test]
    fn constraints_hold_exactly_and_the_task_in_their_nullspace() {
        for (n, m, seed) in [(11, 1, 1), (11, 3, 2), (14, 5, 3), (20, 8, 4)] {
            let (jacobian, rows) = problem(n, m, seed);
            let w = DVector::from_fn(n, |i, _| 0.5 + (i % 3) as f64 * 0.25);
            let mut constraints = Constraints::new(n);
            for (k, row) in rows.iter().enumerate() {
                assert!(constraints.push(k, row, 0.1 * (k as f64 + 1.0), None));
            }
            let task = Vector6::new(0.3, -0.2, 0.1, 0.05, 0.0, -0.1);
            let g = DVector::from_fn(n, |i, _| 0.01 * i as f64);
            let mut qdot = DVector::zeros(n);
            let (_, damped) = constraints.step(&w, &jacobian, &task, [true; 6], &g, &mut qdot);
            assert!(!damped);
            for (k, row) in rows.iter().enumerate() {
                let rate: f64 = row.iter().zip(qdot.iter()).map(|(c, q)| c * q).sum();
                assert!(
                    (rate - 0.1 * (k as f64 + 1.0)).abs() < 1e-8,
                    "n {n} m {m} row {k}: {rate}"
                );
            }
            let reached = &jacobian * &qdot;
            assert!((reached - task).norm() < 1e-6, "n {n} m {m}");
        }
    }

    #[test]
    fn without_rows_it_is_the_weighted_pseudo_inverse_step() {
        let (jacobian, _) = problem(9, 0, 7);
        let w = DVector::from_fn(9, |i, _| 1.0 + i as f64 * 0.1);
        let task = Vector6::new(0.1, 0.2, -0.1, 0.0, 0.3, 0.1);
        let g = DVector::zeros(9);
        let mut constraints = Constraints::new(9);
        let mut qdot = DVector::zeros(9);
        constraints.step(&w, &jacobian, &task, [true; 6], &g, &mut qdot);
        let winv = DMatrix::from_diagonal(&w);
        let a = &jacobian * &winv * jacobian.transpose();
        let expected = &winv * jacobian.transpose() * a.try_inverse().unwrap() * task;
        assert!((qdot - expected).norm() < 1e-10);
    }

    #[test]
    fn a_conflicting_task_gives_way_to_the_constraint() {
        // One DoF, one task row, one constraint on the same DoF: the constraint wins.
        let mut jacobian = Matrix6xX::zeros(1);
        jacobian[(0, 0)] = 1.0;
        let mut constraints = Constraints::new(1);
        constraints.push(0, &[1.0], -0.05, None);
        let mut qdot = DVector::zeros(1);
        let task = Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let mut constrained = [false; 6];
        constrained[0] = true;
        constraints.step(
            &DVector::from_element(1, 1.0),
            &jacobian,
            &task,
            constrained,
            &DVector::zeros(1),
            &mut qdot,
        );
        assert!((qdot[0] + 0.05).abs() < 1e-3, "{}", qdot[0]);
    }
}
