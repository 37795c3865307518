//! The straight approach of a solve with an approach (see `approach.rs`): the segment from the
//! target to the pre-grasp pose, its densification by an arm-only continuation with the base
//! locked, and the final check of every property the path must have.
//!
//! The continuation starts at the target's configuration and walks the segment out to the
//! pre-grasp pose in steps of at most [`APPROACH_STEP`]; each row is a damped Newton solve of the
//! pose at its point of the segment from the row before, with the joints pulled in the task's
//! nullspace toward the configurations the stacked solve found along the segment. A row whose
//! joints jump by more than the step bounds is reached by halving the step; a row that cannot
//! be reached, still jumps after [`MAX_HALVINGS`] halvings, or collides ends the continuation.

use nalgebra::{DVector, Matrix6, Matrix6xX, Vector3};

use super::shared::collision::SceneCheck;
use crate::error::Result;
use crate::frame::Frame;
use crate::robot::{Base, DofKind, Robot};
use crate::task::Task;

/// The longest step of the tip along the segment between two rows of an approach path (m).
pub const APPROACH_STEP: f64 = 0.01;
/// The most a revolute (or continuous) joint moves between two rows of an approach path (rad).
pub const APPROACH_REVOLUTE_STEP: f64 = 0.05;
/// The most a prismatic joint moves between two rows of an approach path (m).
pub const APPROACH_PRISMATIC_STEP: f64 = 0.02;
/// How far the tip of a row of an approach path may be from the segment (m).
pub const APPROACH_POSITION_TOLERANCE: f64 = 1e-4;
/// How far the tip's orientation in a row of an approach path may be from the target's (rad).
pub const APPROACH_ROTATION_TOLERANCE: f64 = 1e-3;

/// The most halvings of one continuation step.
const MAX_HALVINGS: usize = 6;
/// The most Newton iterations of one row.
const ROW_ITERATIONS: usize = 40;
/// The fraction of the way to the reference configuration a Newton iteration moves in the
/// task's nullspace.
const REFERENCE_GAIN: f64 = 0.2;
/// The largest nullspace move of one Newton iteration per joint (rad or m): a fraction of the
/// step bounds, so that the pull alone never makes a row jump.
const MAX_REFERENCE_STEP: f64 = 0.01;
/// The Tikhonov damping of `J J^T`: keeps a row near a singular arm finite (its step then fails
/// the bounds and is halved).
const DAMPING: f64 = 1e-9;

/// The straight segment from the target (`s = 0`) to the pre-grasp pose (`s = 1`).
#[derive(Clone, Debug)]
pub(super) struct Segment {
    /// The task at the target (free axes as given, no approach).
    task: Task,
    /// The pre-grasp pose's translation minus the target's, in the world frame.
    offset: Vector3<f64>,
}

impl Segment {
    /// The segment of `task`'s approach (of length 0 without one).
    pub(super) fn of(task: &Task) -> Self {
        let target = *task.target();
        Segment {
            task: task.retargeted(target),
            offset: task.pre_grasp().translation - target.translation,
        }
    }

    pub(super) fn length(&self) -> f64 {
        self.offset.norm()
    }

    /// The task of reaching the point `s` of the way out (the target's rotation and free axes).
    pub(super) fn task_at(&self, s: f64) -> Task {
        let target = self.task.target();
        self.task.retargeted(Frame {
            rotation: target.rotation,
            translation: target.translation + s * self.offset,
        })
    }

    /// The point of the segment nearest to `p`, as its `s`.
    fn nearest(&self, p: &Vector3<f64>) -> f64 {
        let squared = self.offset.norm_squared();
        if squared == 0.0 {
            return 0.0;
        }
        ((p - self.task.target().translation).dot(&self.offset) / squared).clamp(0.0, 1.0)
    }
}

/// The index of the first arm DoF (after the base's).
fn first_arm(robot: &Robot) -> usize {
    match robot.base() {
        Base::Planar => 3,
        _ => 0,
    }
}

/// `to - from` for DoF `i`, the short way round for a continuous joint.
fn difference(robot: &Robot, i: usize, to: f64, from: f64) -> f64 {
    match robot.dofs()[i].kind {
        DofKind::Continuous => crate::check::wrap_angle(to - from),
        _ => to - from,
    }
}

/// Whether no arm joint moves more than its step bound from `from` to `to`.
fn small_step(robot: &Robot, from: &DVector<f64>, to: &DVector<f64>) -> bool {
    (first_arm(robot)..robot.dof()).all(|i| {
        let bound = match robot.dofs()[i].kind {
            DofKind::Prismatic => APPROACH_PRISMATIC_STEP,
            _ => APPROACH_REVOLUTE_STEP,
        };
        (to[i] - from[i]).abs() <= bound
    })
}

/// The arm-only continuation along a segment.
pub(super) struct Continuation<'r> {
    robot: &'r Robot,
    segment: &'r Segment,
    twist_swing: bool,
    tolerance: f64,
    /// The configurations the path is pulled toward, by `s` ascending from 0 (the first is the
    /// target's configuration, where the path starts).
    references: Vec<(f64, DVector<f64>)>,
    jacobian: Matrix6xX<f64>,
    /// The Newton iterations made.
    pub(super) iterations: usize,
}

impl<'r> Continuation<'r> {
    /// A continuation of `robot` along `segment` from `references[0]`, meeting `tolerance` (the
    /// solve's) in every row.
    pub(super) fn new(
        robot: &'r Robot,
        segment: &'r Segment,
        tolerance: f64,
        twist_swing: bool,
        references: Vec<(f64, DVector<f64>)>,
    ) -> Self {
        Continuation {
            robot,
            segment,
            twist_swing,
            tolerance,
            references,
            jacobian: Matrix6xX::zeros(robot.dof()),
            iterations: 0,
        }
    }

    /// The rows from the target's configuration out to the pre-grasp pose (in that order), each
    /// clear of the scene when `check` is given; `None` when a row fails.
    ///
    /// # Errors
    /// [`Error::GeometryQuery`](crate::Error::GeometryQuery) when a collision query fails.
    pub(super) fn run(
        &mut self,
        mut check: Option<&mut SceneCheck<'_>>,
    ) -> Result<Option<Vec<DVector<f64>>>> {
        let mut rows = vec![self.references[0].1.clone()];
        let length = self.segment.length();
        if length == 0.0 {
            return Ok(Some(rows));
        }
        // A 0.1 m segment is 10 steps, not 11 for the rounding of 0.1 / 0.01.
        let steps = (length / APPROACH_STEP - 1e-9).ceil().max(1.0) as usize;
        let mut s = 0.0;
        for i in 1..=steps {
            let next = i as f64 / steps as f64;
            if !self.advance(&mut rows, s, next, 0, check.as_deref_mut())? {
                return Ok(None);
            }
            s = next;
        }
        Ok(Some(rows))
    }

    /// Appends the rows from `s0` (the last row's) to `s1`, halving the step while a row jumps.
    fn advance(
        &mut self,
        rows: &mut Vec<DVector<f64>>,
        s0: f64,
        s1: f64,
        depth: usize,
        mut check: Option<&mut SceneCheck<'_>>,
    ) -> Result<bool> {
        let from = rows
            .last()
            .expect("a path starts with the target's configuration")
            .clone();
        if let Some(q) = self.reach(&from, s1) {
            if small_step(self.robot, &from, &q) {
                if let Some(check) = check {
                    if !check.free(std::slice::from_ref(&q))? {
                        return Ok(false);
                    }
                }
                rows.push(q);
                return Ok(true);
            }
        }
        if depth >= MAX_HALVINGS {
            return Ok(false);
        }
        let mid = 0.5 * (s0 + s1);
        Ok(self.advance(rows, s0, mid, depth + 1, check.as_deref_mut())?
            && self.advance(rows, mid, s1, depth + 1, check)?)
    }

    /// The reference configuration at `s`: the references interpolated (continuous joints the
    /// short way round).
    fn reference(&self, s: f64) -> DVector<f64> {
        let refs = &self.references;
        let k = refs.iter().rposition(|(at, _)| *at <= s).unwrap_or(0);
        let (s0, q0) = &refs[k];
        let Some((s1, q1)) = refs.get(k + 1) else {
            return q0.clone();
        };
        let t = ((s - s0) / (s1 - s0)).clamp(0.0, 1.0);
        DVector::from_fn(q0.len(), |i, _| {
            q0[i] + t * difference(self.robot, i, q1[i], q0[i])
        })
    }

    /// The configuration reaching the point `s` of the segment by damped Newton steps of the arm
    /// from `from` (the base locked), with the nullspace pull toward the reference; `None` when
    /// it does not meet the tolerance within [`ROW_ITERATIONS`].
    fn reach(&mut self, from: &DVector<f64>, s: f64) -> Option<DVector<f64>> {
        let robot = self.robot;
        let task = self.segment.task_at(s);
        let reference = self.reference(s);
        let mut q = from.clone();
        for _ in 0..ROW_ITERATIONS {
            let tip = robot.fk_jacobian_into(q.as_slice(), &mut self.jacobian);
            let error = task.error_with(&tip, self.twist_swing);
            if error.norm() < self.tolerance {
                return Some(q);
            }
            self.iterations += 1;
            task.project_jacobian(&mut self.jacobian);
            let step = self.locked_step(&q, &reference, &error)?;
            if !step.iter().all(|v| v.is_finite()) {
                return None;
            }
            q += step;
            robot.clamp(q.as_mut_slice());
        }
        None
    }
}

impl Continuation<'_> {
    /// The Newton step of the arm toward `error` with the nullspace pull toward `reference`,
    /// the joints at a limit that the step would push beyond it locked (the step is recomputed
    /// without them, so that the other joints do their share); `None` when it cannot be solved.
    fn locked_step(
        &self,
        q: &DVector<f64>,
        reference: &DVector<f64>,
        error: &nalgebra::Vector6<f64>,
    ) -> Option<DVector<f64>> {
        let robot = self.robot;
        let arm = first_arm(robot);
        let n = robot.dof();
        let mut locked = vec![false; n];
        locked[..arm].fill(true);
        loop {
            let mut jacobian = self.jacobian.clone();
            let mut pull = DVector::zeros(n);
            for i in 0..n {
                if locked[i] {
                    jacobian.column_mut(i).fill(0.0);
                } else {
                    pull[i] = REFERENCE_GAIN * difference(robot, i, reference[i], q[i]);
                }
            }
            let largest = pull.amax();
            if largest > MAX_REFERENCE_STEP {
                pull *= MAX_REFERENCE_STEP / largest;
            }
            let mut gram: Matrix6<f64> = &jacobian * jacobian.transpose();
            let mut rhs = error - &jacobian * &pull;
            for r in 0..6 {
                if gram[(r, r)] == 0.0 {
                    gram[(r, r)] = 1.0;
                    rhs[r] = 0.0;
                }
                gram[(r, r)] += DAMPING;
            }
            let multipliers = gram.cholesky()?.solve(&rhs);
            let step = pull + jacobian.transpose() * multipliers;
            let dofs = robot.dofs();
            let pushed: Vec<usize> = (arm..n)
                .filter(|&i| {
                    !locked[i]
                        && ((q[i] <= dofs[i].lower && step[i] < 0.0)
                            || (q[i] >= dofs[i].upper && step[i] > 0.0))
                })
                .collect();
            if pushed.is_empty() {
                return Some(step);
            }
            for i in pushed {
                locked[i] = true;
            }
        }
    }
}

/// The final check of an approach path (see [`Solution::approach_path`](crate::Solution::approach_path)):
/// ends at `q`, one base pose in every row, the first row at the pre-grasp pose, every row's
/// tip on the segment in the target's orientation (free axes left free) and its joints within
/// limits, consecutive rows within the step bounds and [`APPROACH_STEP`] apart along the
/// segment, and every row clear of the scene when `check` is given.
///
/// # Errors
/// [`Error::GeometryQuery`](crate::Error::GeometryQuery) when a collision query fails.
pub(super) fn path_holds(
    robot: &Robot,
    segment: &Segment,
    rows: &[DVector<f64>],
    q: &DVector<f64>,
    twist_swing: bool,
    mut check: Option<&mut SceneCheck<'_>>,
) -> Result<bool> {
    let (Some(first), Some(last)) = (rows.first(), rows.last()) else {
        return Ok(false);
    };
    if last != q {
        return Ok(false);
    }
    let arm = first_arm(robot);
    let within = |task: &Task, tip: &Frame| {
        let (position, rotation) = task.error_norms_with(tip, twist_swing);
        position <= APPROACH_POSITION_TOLERANCE && rotation <= APPROACH_ROTATION_TOLERANCE
    };
    let mut previous: Option<(&DVector<f64>, Vector3<f64>)> = None;
    for row in rows {
        if row.len() != q.len() || row.rows(0, arm) != q.rows(0, arm) || !robot.within_limits(row.as_slice())
        {
            return Ok(false);
        }
        let tip = robot.fk_unchecked(row.as_slice());
        let s = segment.nearest(&tip.translation);
        if !within(&segment.task_at(s), &tip) {
            return Ok(false);
        }
        if let Some((before, at)) = previous {
            let along = (tip.translation - at).norm();
            if !small_step(robot, before, row) || along > APPROACH_STEP + 2.0 * APPROACH_POSITION_TOLERANCE {
                return Ok(false);
            }
        }
        if let Some(check) = check.as_deref_mut() {
            if !check.free(std::slice::from_ref(row))? {
                return Ok(false);
            }
        }
        previous = Some((row, tip.translation));
    }
    let ends = [(first, 1.0), (last, 0.0)];
    Ok(ends
        .iter()
        .all(|(row, s)| within(&segment.task_at(*s), &robot.fk_unchecked(row.as_slice()))))
}
