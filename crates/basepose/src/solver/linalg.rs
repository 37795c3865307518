//! The small dense linear algebra of a step: `J W^-1 J^T` and its `L D L^T` factorisation.

use nalgebra::{Matrix6, Matrix6xX, Vector6};

/// Below this ratio of the smallest to the largest entry of D in `A = L D L^T` (the inverse of the
/// condition number of `A`, cheaply estimated), the step falls back to damped least squares.
pub(super) const ILL_CONDITIONED: f64 = 1e-10;

/// `J diag(w) J^T`, filling the 21 entries of the upper triangle and mirroring them (half the
/// work of one rank-one update of the full matrix per column).
pub(super) fn weighted_gram(jacobian: &Matrix6xX<f64>, weight: impl Fn(usize) -> f64) -> Matrix6<f64> {
    let mut gram = Matrix6::zeros();
    for (i, column) in jacobian.column_iter().enumerate() {
        let w = weight(i);
        if w == 0.0 {
            continue;
        }
        let c: [f64; 6] = std::array::from_fn(|r| column[r]);
        for r in 0..6 {
            let wr = w * c[r];
            for k in r..6 {
                gram[(r, k)] += wr * c[k];
            }
        }
    }
    for r in 0..6 {
        for k in 0..r {
            gram[(r, k)] = gram[(k, r)];
        }
    }
    gram
}

/// Solves the symmetric positive (semi-)definite system `a z = b` by [`Ldlt6`], falling back to
/// damped least squares `(a + lambda^2 I) z = b` when `a` is ill-conditioned.
pub(super) fn solve_spd(a: Matrix6<f64>, b: Vector6<f64>) -> (Vector6<f64>, bool) {
    if let Some(factors) = Ldlt6::new(&a) {
        let (min, max) = factors.pivot_range();
        if min / max > ILL_CONDITIONED {
            return (factors.solve(&b), false);
        }
    }
    let scale = a.trace().max(1e-12) / 6.0;
    let damping = 1e-2 * scale;
    let damped = a + Matrix6::identity() * damping;
    match Ldlt6::new(&damped) {
        Some(factors) => (factors.solve(&b), true),
        None => (Vector6::zeros(), true),
    }
}

/// [`solve_spd`] for a system whose rows may have lost their DoFs to constraints of higher
/// priority (see `constrained.rs`): ill-conditioned already at a pivot ratio below
/// `ill_conditioned`, and then damped by at least `floor` (in the units of `a`'s entries), so that
/// a direction left with almost no DoF gets almost no motion instead of a huge one.
pub(super) fn solve_spd_floored(
    a: Matrix6<f64>,
    b: Vector6<f64>,
    ill_conditioned: f64,
    floor: f64,
) -> (Vector6<f64>, bool) {
    if let Some(factors) = Ldlt6::new(&a) {
        let (min, max) = factors.pivot_range();
        if min / max > ill_conditioned {
            return (factors.solve(&b), false);
        }
    }
    let damping = (1e-2 * a.trace().max(0.0) / 6.0).max(floor);
    match Ldlt6::new(&(a + Matrix6::identity() * damping)) {
        Some(factors) => (factors.solve(&b), true),
        None => (Vector6::zeros(), true),
    }
}

/// The factorisation `a = L D L^T` (L unit lower triangular, D diagonal) of a symmetric positive
/// definite 6x6 matrix, written out for the fixed size. It is the Cholesky factorisation without
/// its square roots: a factorisation is one chain of dependent operations, and a square root
/// followed by a division was the longest link in it (nalgebra's generic `cholesky` and its
/// triangular solves took a fifth of an iteration).
struct Ldlt6 {
    /// L below the diagonal; the diagonal holds 1 / D_jj.
    rows: [[f64; 6]; 6],
    /// D's diagonal.
    pivots: [f64; 6],
}

impl Ldlt6 {
    /// `None` when a pivot is not positive (or not a number): `a` is not positive definite.
    fn new(a: &Matrix6<f64>) -> Option<Self> {
        let mut rows = [[0.0; 6]; 6];
        let mut pivots = [0.0; 6];
        // scaled[i][k] = L_ik D_kk, kept to save a product in every inner sum.
        let mut scaled = [[0.0; 6]; 6];
        for j in 0..6 {
            let mut pivot = a[(j, j)];
            for k in 0..j {
                pivot -= scaled[j][k] * rows[j][k];
            }
            if pivot.is_nan() || pivot <= 0.0 {
                return None;
            }
            pivots[j] = pivot;
            let inverse = 1.0 / pivot;
            rows[j][j] = inverse;
            for i in j + 1..6 {
                let mut sum = a[(i, j)];
                for k in 0..j {
                    sum -= scaled[i][k] * rows[j][k];
                }
                scaled[i][j] = sum;
                rows[i][j] = sum * inverse;
            }
        }
        Some(Self { rows, pivots })
    }

    /// The smallest and largest entry of D.
    fn pivot_range(&self) -> (f64, f64) {
        self.pivots
            .iter()
            .fold((f64::INFINITY, 0.0), |(min, max), &p| (min.min(p), max.max(p)))
    }

    /// `z` with `L D L^T z = b`: forward substitution, division by D, backward substitution.
    fn solve(&self, b: &Vector6<f64>) -> Vector6<f64> {
        let l = &self.rows;
        let mut y = [0.0; 6];
        for i in 0..6 {
            let mut sum = b[i];
            for k in 0..i {
                sum -= l[i][k] * y[k];
            }
            y[i] = sum;
        }
        let mut z = Vector6::zeros();
        for i in (0..6).rev() {
            let mut sum = y[i] * l[i][i];
            for k in i + 1..6 {
                sum -= l[k][i] * z[k];
            }
            z[i] = sum;
        }
        z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random symmetric positive definite matrix with condition number up to about `spread`.
    fn random_spd(rng: &mut impl rand::Rng, spread: f64) -> Matrix6<f64> {
        let m = Matrix6::from_fn(|_, _| rng.random_range(-1.0..1.0));
        let q = m.qr().q();
        let d = Matrix6::from_diagonal(&Vector6::from_fn(|i, _| spread.powf(-(i as f64) / 5.0)));
        q * d * q.transpose()
    }

    #[test]
    fn ldlt_solves_what_nalgebras_cholesky_solves() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::SmallRng::seed_from_u64(3);
        for spread in [1.0, 1e3, 1e8] {
            for _ in 0..200 {
                let a = random_spd(&mut rng, spread);
                let b = Vector6::from_fn(|_, _| rng.random_range(-1.0..1.0));
                let expected = a.cholesky().unwrap().solve(&b);
                let z = Ldlt6::new(&a).unwrap().solve(&b);
                assert!((z - expected).norm() <= 1e-9 * spread * expected.norm().max(1.0));
                assert!((a * z - b).norm() <= 1e-9 * spread);
            }
        }
    }

    #[test]
    fn ldlt_pivots_bound_the_condition_and_refuse_indefinite_matrices() {
        let a = Matrix6::from_diagonal(&Vector6::new(4.0, 1.0, 9.0, 2.0, 0.5, 3.0));
        assert_eq!(Ldlt6::new(&a).unwrap().pivot_range(), (0.5, 9.0));
        let mut indefinite = Matrix6::identity();
        indefinite[(3, 3)] = -1.0;
        assert!(Ldlt6::new(&indefinite).is_none());
        let mut singular = Matrix6::identity();
        singular[(5, 5)] = 0.0;
        assert!(Ldlt6::new(&singular).is_none());
        let mut not_a_number = Matrix6::identity();
        not_a_number[(2, 2)] = f64::NAN;
        assert!(Ldlt6::new(&not_a_number).is_none());
    }

    /// An ill-conditioned system falls back to damping (and says so); a good one does not.
    #[test]
    fn solve_spd_damps_only_ill_conditioned_systems() {
        let b = Vector6::repeat(1.0);
        let (z, damped) = solve_spd(Matrix6::identity() * 2.0, b);
        assert!(!damped && (z - b / 2.0).norm() < 1e-15);
        let mut nearly_singular = Matrix6::identity();
        nearly_singular[(0, 0)] = 1e-12;
        let (z, damped) = solve_spd(nearly_singular, b);
        assert!(damped && z.iter().all(|v| v.is_finite() && v.abs() < 1e3));
    }
}
