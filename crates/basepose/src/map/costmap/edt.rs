//! The exact Euclidean distance transform of Felzenszwalb and Huttenlocher ("Distance Transforms
//! of Sampled Functions", Theory of Computing 8, 2012).
//!
//! The squared distance in 2-D is separable: one 1-D pass down every column, then one along every
//! row of the column result. Each 1-D pass computes the lower envelope of the parabolas
//! `(q - p)^2 + f(p)` in linear time, so the whole transform is O(width * height) and exact, unlike
//! chamfer or brushfire approximations whose error grows with the distance.

/// Stands for "no obstacle in this 1-D line". Large but finite, so that the envelope arithmetic
/// (differences of squares) never produces `inf - inf = NaN`; real squared distances on any grid
/// that fits in memory are far below it.
pub(crate) const FAR: f64 = 1e20;

/// Squared distance, in cells, from every cell to the nearest cell where `obstacle` is true.
///
/// `obstacle` is row-major, `height` rows of `width` cells. Cells with no obstacle anywhere in the
/// grid get a huge value (>= 1e20): the caller guarantees an obstacle exists (the border ring).
#[cfg(test)]
pub(crate) fn squared_distance(obstacle: &[bool], width: usize, height: usize) -> Vec<f64> {
    debug_assert_eq!(obstacle.len(), width * height);
    let mut grid: Vec<f64> = obstacle.iter().map(|&o| if o { 0.0 } else { FAR }).collect();
    squared_distance_in_place(&mut grid, width, height);
    grid
}

/// [`squared_distance`] computed in `grid`, which holds 0 at obstacles and [`FAR`] elsewhere on
/// entry (so that the caller decides how the grid's memory is allocated).
pub(crate) fn squared_distance_in_place(grid: &mut [f64], width: usize, height: usize) {
    debug_assert_eq!(grid.len(), width * height);
    let mut scratch = Envelope::with_len(width.max(height));
    let mut line = vec![0.0; height];
    let mut out = vec![0.0; width.max(height)];
    for c in 0..width {
        for (r, v) in line.iter_mut().enumerate() {
            *v = grid[r * width + c];
        }
        scratch.transform(&line, &mut out[..height]);
        for (r, v) in out[..height].iter().enumerate() {
            grid[r * width + c] = *v;
        }
    }
    for r in 0..height {
        let row = &mut grid[r * width..(r + 1) * width];
        scratch.transform(row, &mut out[..width]);
        row.copy_from_slice(&out[..width]);
    }
}

/// Work space of the 1-D transform, allocated once per grid rather than once per line.
struct Envelope {
    /// Locations of the parabolas in the lower envelope.
    vertex: Vec<usize>,
    /// Boundaries between them: parabola `vertex[k]` is lowest on `[bound[k], bound[k + 1])`.
    bound: Vec<f64>,
}

impl Envelope {
    fn with_len(n: usize) -> Self {
        Envelope {
            vertex: vec![0; n],
            bound: vec![0.0; n + 1],
        }
    }

    /// `out[q] = min_p (q - p)^2 + f[p]`.
    fn transform(&mut self, f: &[f64], out: &mut [f64]) {
        let n = f.len();
        if n == 0 {
            return;
        }
        let (v, z) = (&mut self.vertex, &mut self.bound);
        let mut k = 0;
        v[0] = 0;
        z[0] = f64::NEG_INFINITY;
        z[1] = f64::INFINITY;
        for q in 1..n {
            let mut s = intersection(f, v[k], q);
            while s <= z[k] {
                // Parabola v[k] is nowhere lowest any more. k > 0 here, because z[0] = -inf.
                k -= 1;
                s = intersection(f, v[k], q);
            }
            k += 1;
            v[k] = q;
            z[k] = s;
            z[k + 1] = f64::INFINITY;
        }
        k = 0;
        for (q, o) in out.iter_mut().enumerate() {
            let qf = q as f64;
            while z[k + 1] < qf {
                k += 1;
            }
            let d = qf - v[k] as f64;
            *o = d * d + f[v[k]];
        }
    }
}

/// Where the parabolas rooted at `p` and `q` (p < q) intersect.
fn intersection(f: &[f64], p: usize, q: usize) -> f64 {
    let (pf, qf) = (p as f64, q as f64);
    ((f[q] + qf * qf) - (f[p] + pf * pf)) / (2.0 * (qf - pf))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{rngs::SmallRng, Rng, SeedableRng};

    fn brute_force(obstacle: &[bool], width: usize, height: usize) -> Vec<f64> {
        let obstacles: Vec<(i64, i64)> = (0..obstacle.len())
            .filter(|&i| obstacle[i])
            .map(|i| ((i / width) as i64, (i % width) as i64))
            .collect();
        (0..width * height)
            .map(|i| {
                let (r, c) = ((i / width) as i64, (i % width) as i64);
                obstacles
                    .iter()
                    .map(|&(orow, ocol)| ((r - orow).pow(2) + (c - ocol).pow(2)) as f64)
                    .fold(f64::INFINITY, f64::min)
            })
            .collect()
    }

    #[test]
    fn matches_brute_force_on_random_grids() {
        let mut rng = SmallRng::seed_from_u64(7);
        for trial in 0..200 {
            let width = rng.random_range(1..25);
            let height = rng.random_range(1..25);
            let density = rng.random_range(0.0..0.3);
            let mut obstacle: Vec<bool> = (0..width * height).map(|_| rng.random_bool(density)).collect();
            obstacle[rng.random_range(0..width * height)] = true;
            let fast = squared_distance(&obstacle, width, height);
            let slow = brute_force(&obstacle, width, height);
            assert_eq!(fast, slow, "trial {trial}: {width} x {height}");
        }
    }

    #[test]
    fn a_single_obstacle_gives_exact_squared_distances() {
        let (width, height) = (7, 5);
        let mut obstacle = vec![false; width * height];
        obstacle[2 * width + 3] = true;
        let d = squared_distance(&obstacle, width, height);
        assert_eq!(d[2 * width + 3], 0.0);
        assert_eq!(d[0], 4.0 + 9.0);
        assert_eq!(d[4 * width + 6], 4.0 + 9.0);
        assert_eq!(d[2 * width + 4], 1.0);
    }
}
