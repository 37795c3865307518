//! The restarts of a solve: base poses on a circle around the target, moved out of the
//! furniture when there is a scene.

use nalgebra::DVector;
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

use super::Solver;
use crate::map::free_space::{nearest_free, FreeSpace};
use crate::task::Task;

/// The restarts after `first`: base poses on a circle around the target, each with the
/// target where the arm reaches best (the tip's planar offset at mid-range), arm at mid-range,
/// skipping those whose base is not free. With a scene there are
/// [`SolverOptions::collision_restarts`](super::SolverOptions::collision_restarts) of them, a
/// restart in an obstacle moves to the nearest free position, and the arm starts from a seeded
/// random posture. With the base locked ([`Solver::with_base_locked`]) the base stays where
/// `first` has it and only the arm restarts, from those random postures.
pub(super) fn restarts<'s>(
    solver: &'s Solver<'_>,
    task: &'s Task,
    first: &DVector<f64>,
    free_space: Option<&'s dyn FreeSpace>,
) -> impl Iterator<Item = DVector<f64>> + 's {
    let planar = solver.robot.base() == crate::robot::Base::Planar;
    let reach = solver.reach;
    let target = task.target().translation;
    let toward = (target.y - first[1]).atan2(target.x - first[0]) - reach.y.atan2(reach.x);
    let mid = &solver.centres;
    let first_base = if planar {
        [first[0], first[1], first[2]]
    } else {
        [0.0; 3]
    };
    let moves_out = solver.scene.is_some();
    let count = if moves_out {
        solver.options.collision_restarts
    } else {
        solver.options.max_restarts
    };
    (1..=count).filter_map(move |k| {
        if !planar {
            return None;
        }
        // Alternate around the heading that faces the target from the first start.
        let turn = k.div_ceil(2) as f64 * std::f64::consts::PI / 4.0 * if k % 2 == 1 { 1.0 } else { -1.0 };
        let heading = toward + turn;
        let (s, c) = heading.sin_cos();
        let mut q = mid.clone();
        if moves_out || solver.base_locked {
            // With a scene, the arm starts half-way from mid-range to a configuration drawn at
            // random (the same for every solve): a restart should not bring the arm back into
            // the posture whose answer collided.
            let mut rng = SmallRng::seed_from_u64(k as u64);
            for (i, dof) in solver.robot.dofs().iter().enumerate().skip(3) {
                let (low, high) = if dof.is_bounded() {
                    (dof.lower, dof.upper)
                } else {
                    (-std::f64::consts::PI, std::f64::consts::PI)
                };
                let drawn = low + rng.random_range(0.0..1.0) * (high - low);
                q[i] = 0.5 * (mid[i] + drawn);
            }
        }
        if solver.base_locked {
            // An arm-only solve: the arm restarts from another posture, the base stays.
            q.rows_mut(0, 3).copy_from_slice(&first_base);
            return Some(q);
        }
        q[0] = target.x - (c * reach.x - s * reach.y);
        q[1] = target.y - (s * reach.x + c * reach.y);
        q[2] = heading;
        match free_space {
            // With a scene (whose furniture covers much of the circle) a restart in an obstacle
            // moves to the nearest free position; without one it is skipped.
            Some(space) if !space.is_free(q[0], q[1]) => {
                if !moves_out {
                    return None;
                }
                let [x, y] = nearest_free(space, [q[0], q[1]])?;
                q[0] = x;
                q[1] = y;
                Some(q)
            }
            _ => Some(q),
        }
    })
}
