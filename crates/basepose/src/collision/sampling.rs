//! A collision matrix sampled as MoveIt's setup assistant samples one, for robots that come
//! without an SRDF (or, like AMIGO, with one that disables every pair).
//!
//! Every movable joint of the whole tree (not only the chain's) is drawn uniformly within its
//! limits (continuous joints in [-pi, pi]), mimic joints follow their masters, and every pair of
//! links that is neither rigidly connected nor adjacent is tested for intersection. Pairs in
//! collision in every sample are what the setup assistant calls "always" in collision, pairs in
//! collision in none "never"; disabling both (with
//! [`Robot::with_disabled_collisions`](crate::Robot::with_disabled_collisions)) leaves the pairs
//! whose collision depends on the joints. A pair that never collided in the samples may still
//! collide in a configuration that was not drawn: the more samples, the rarer that is.

use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;

use super::bounds::{pose_of_frame, Bounds, Obb};
use super::build::joint_motion;
use super::model::{CollisionModel, TreeData};
use super::pairs::{tree_status, PairStatus};
use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::geometry::narrow::Narrow;
use crate::interrupt::Interrupt;
use crate::urdf::{JointKind, TreeJointKind};
use parry3d_f64::math::Pose;

/// The most samples [`CollisionModel::sample_pairs`] draws.
pub const MAX_COLLISION_SAMPLES: usize = 10_000_000;

/// Samples drawn per work item (each with its own random stream, so that the result depends on
/// the seed alone, not on the number of threads).
const CHUNK: usize = 256;

/// The pairs of links found always and never in collision over random configurations of the
/// whole tree.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SampledPairs {
    /// How many configurations were drawn.
    pub samples: usize,
    /// Pairs in collision in every sample.
    pub always: Vec<[String; 2]>,
    /// Pairs in collision in no sample.
    pub never: Vec<[String; 2]>,
    /// Pairs in collision at the joint positions the model was built with (the chain's joints
    /// at 0 clamped into their limits): MoveIt's "default" pairs, for information.
    pub default: Vec<[String; 2]>,
    /// How many pairs were tested (neither rigidly connected nor adjacent).
    pub tested: usize,
    /// Every tested pair with the number of samples it was in collision in, in URDF order: for
    /// other thresholds, such as MoveIt's "always" of 95% of its samples.
    pub counts: Vec<([String; 2], usize)>,
}

impl SampledPairs {
    /// `always` and `never` together: the pairs MoveIt's setup assistant disables (besides the
    /// adjacent ones, which basepose never checks).
    pub fn disabled(&self) -> Vec<[String; 2]> {
        self.always.iter().chain(&self.never).cloned().collect()
    }
}

impl CollisionModel {
    /// Draws `samples` configurations of the whole tree from `seed` and counts, for every pair
    /// of links neither rigidly connected nor adjacent, the samples in which they intersect.
    /// The SRDF's and the user's disabled pairs play no part: this is what an SRDF is made from.
    ///
    /// # Errors
    /// [`Error::InvalidValue`] for `samples` outside `1..=`[`MAX_COLLISION_SAMPLES`];
    /// [`Error::GeometryQuery`] when a test fails.
    pub fn sample_pairs(&self, samples: usize, seed: u64) -> Result<SampledPairs> {
        self.sample_pairs_until(samples, seed, None)
    }

    /// [`CollisionModel::sample_pairs`] that asks `interrupt` before each batch of 256 samples
    /// whether to stop (10 million samples of a robot with many meshes take minutes).
    ///
    /// # Errors
    /// As [`CollisionModel::sample_pairs`]; [`Error::Interrupted`] when `interrupt` asked to
    /// stop.
    pub fn sample_pairs_until(
        &self,
        samples: usize,
        seed: u64,
        interrupt: Option<&dyn Interrupt>,
    ) -> Result<SampledPairs> {
        if !(1..=MAX_COLLISION_SAMPLES).contains(&samples) {
            return Err(Error::invalid(
                "samples",
                samples as f64,
                format!("must be in 1..={MAX_COLLISION_SAMPLES}"),
            ));
        }
        let tree = &self.tree;
        let urdf_of: Vec<usize> = (0..tree.urdf.links.len())
            .filter(|&l| tree.collision_link[l].is_some())
            .collect();
        let status = tree_status(tree, &urdf_of);
        let n = self.links.len();
        let pairs: Vec<[usize; 2]> = (0..n)
            .flat_map(|a| (a + 1..n).map(move |b| [a, b]))
            .filter(|&[a, b]| status[a * n + b] == PairStatus::Checked)
            .collect();
        let sampler = Sampler::new(self);
        let chunks = samples.div_ceil(CHUNK);
        let counts = (0..chunks)
            .into_par_iter()
            .map(|chunk| {
                if interrupt.is_some_and(|i| i.interrupted()) {
                    return Err(Error::Interrupted);
                }
                let mut rng =
                    SmallRng::seed_from_u64(seed ^ (chunk as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
                let mut scratch = Scratch::new(self);
                let mut counts = vec![0u32; pairs.len()];
                let draws = CHUNK.min(samples - chunk * CHUNK);
                for _ in 0..draws {
                    sampler.draw(&mut rng, &mut scratch.values);
                    sampler.hits(self, &pairs, &mut scratch, |k| counts[k] += 1)?;
                }
                Ok(counts)
            })
            .try_reduce(
                || vec![0u32; pairs.len()],
                |mut a, b| {
                    a.iter_mut().zip(&b).for_each(|(x, y)| *x += y);
                    Ok(a)
                },
            )?;
        let mut scratch = Scratch::new(self);
        scratch.values.clone_from(&tree.values);
        let mut default = Vec::new();
        sampler.hits(self, &pairs, &mut scratch, |k| default.push(k))?;
        let names = |&[a, b]: &[usize; 2]| [self.links[a].name.clone(), self.links[b].name.clone()];
        let select = |keep: &dyn Fn(u32) -> bool| -> Vec<[String; 2]> {
            pairs
                .iter()
                .zip(&counts)
                .filter(|(_, &c)| keep(c))
                .map(|(p, _)| names(p))
                .collect()
        };
        Ok(SampledPairs {
            samples,
            always: select(&|c| c as usize == samples),
            never: select(&|c| c == 0),
            default: default.iter().map(|&k| names(&pairs[k])).collect(),
            tested: pairs.len(),
            counts: pairs
                .iter()
                .zip(&counts)
                .map(|(p, &c)| (names(p), c as usize))
                .collect(),
        })
    }
}

/// Per-thread working memory.
struct Scratch {
    values: Vec<f64>,
    frames: Vec<Frame>,
    poses: Vec<Pose>,
    bounds: Vec<Bounds>,
    obbs: Vec<Obb>,
    narrow: Narrow,
}

impl Scratch {
    fn new(model: &CollisionModel) -> Self {
        Scratch {
            values: model.tree.values.clone(),
            frames: vec![Frame::identity(); model.tree.urdf.links.len()],
            poses: vec![Pose::IDENTITY; model.shapes.len()],
            bounds: Vec::with_capacity(model.shapes.len()),
            obbs: Vec::with_capacity(model.shapes.len()),
            narrow: Narrow::default(),
        }
    }
}

/// The tree's joints as sampling needs them, and every shape's pose in its link's frame.
struct Sampler<'m> {
    tree: &'m TreeData,
    /// The parry pose of each shape in its link's frame.
    in_link: Vec<Pose>,
    /// The URDF link of each collision link.
    urdf_link: Vec<usize>,
    /// Each joint's master, for mimic joints.
    masters: Vec<Option<usize>>,
}

impl<'m> Sampler<'m> {
    fn new(model: &'m CollisionModel) -> Self {
        let tree = &model.tree;
        let mut urdf_link = vec![0; model.links.len()];
        for (u, c) in tree.collision_link.iter().enumerate() {
            if let Some(c) = c {
                urdf_link[*c] = u;
            }
        }
        let joints = &tree.urdf.joints;
        let masters = joints
            .iter()
            .map(|j| {
                let master = &j.mimic.as_ref()?.master;
                joints.iter().position(|m| &m.name == master)
            })
            .collect();
        Sampler {
            tree,
            in_link: model
                .shapes
                .iter()
                .map(|s| s.shape.parry_pose(&s.origin))
                .collect(),
            urdf_link,
            masters,
        }
    }

    /// Draws every movable joint's position; mimic joints follow their masters.
    fn draw(&self, rng: &mut SmallRng, values: &mut [f64]) {
        for (j, joint) in self.tree.urdf.joints.iter().enumerate() {
            if joint.mimic.is_some() {
                continue;
            }
            values[j] = match joint.kind {
                TreeJointKind::Chainable(JointKind::Continuous) => {
                    rng.random_range(-std::f64::consts::PI..=std::f64::consts::PI)
                }
                TreeJointKind::Chainable(JointKind::Revolute | JointKind::Prismatic)
                    if joint.lower.is_finite() && joint.upper.is_finite() && joint.lower < joint.upper =>
                {
                    rng.random_range(joint.lower..=joint.upper)
                }
                _ => self.tree.values[j],
            };
        }
        for _ in 0..self.tree.urdf.joints.len() {
            let mut changed = false;
            for (j, joint) in self.tree.urdf.joints.iter().enumerate() {
                let (Some(mimic), Some(master)) = (&joint.mimic, self.masters[j]) else {
                    continue;
                };
                let value = mimic.multiplier * values[master] + mimic.offset;
                if value != values[j] {
                    values[j] = value;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
    }

    /// Calls `hit(k)` for every pair `pairs[k]` that intersects with the joints at
    /// `scratch.values`.
    fn hits(
        &self,
        model: &CollisionModel,
        pairs: &[[usize; 2]],
        scratch: &mut Scratch,
        mut hit: impl FnMut(usize),
    ) -> Result<()> {
        let urdf = &self.tree.urdf;
        for &link in &self.tree.order {
            let Some(j) = urdf.links[link].parent_joint else {
                scratch.frames[link] = Frame::identity();
                continue;
            };
            let joint = &urdf.joints[j];
            let motion = joint_motion(joint, scratch.values[j])?;
            scratch.frames[link] = scratch.frames[joint.parent]
                .compose(&Frame::from_isometry(&joint.origin))
                .compose(&motion);
        }
        scratch.bounds.clear();
        scratch.obbs.clear();
        for (s, shape) in model.shapes.iter().enumerate() {
            let link_pose = pose_of_frame(&scratch.frames[self.urdf_link[shape.link]]);
            let pose = link_pose * self.in_link[s];
            scratch.poses[s] = pose;
            let (obb, bounds) = Obb::posed(&pose, shape.local_center, shape.local_half);
            scratch.bounds.push(bounds);
            scratch.obbs.push(obb);
        }
        'pairs: for (k, &[a, b]) in pairs.iter().enumerate() {
            for i in model.links[a].shapes.clone() {
                for j in model.links[b].shapes.clone() {
                    if scratch.bounds[i].distance(&scratch.bounds[j]) > 0.0
                        || scratch.obbs[i].apart(&scratch.obbs[j], 0.0)
                    {
                        continue;
                    }
                    let (s, t) = (&model.shapes[i].shape, &model.shapes[j].shape);
                    let mut toward = scratch.obbs[j].center - scratch.obbs[i].center;
                    let within = scratch.narrow.within(
                        s,
                        &scratch.poses[i],
                        t,
                        &scratch.poses[j],
                        0.0,
                        &mut toward,
                    )?;
                    if within {
                        hit(k);
                        continue 'pairs;
                    }
                }
            }
        }
        Ok(())
    }
}
