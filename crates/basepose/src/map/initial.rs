//! The initial base pose of paper section IV (Fig. 16): sample the costmap on a circle around
//! the object and start where the object sits at the arm's favourite grasp offset and the base has
//! the most clearance.
//!
//! A good start matters because the IK is local: starting at a distance and heading that suit
//! grasping, away from obstacles, makes slow convergence and local minima less likely.

use std::f64::consts::PI;

use crate::error::{Error, Result};
use crate::map::costmap::Costmap;

/// Which arm grasps: the offset's y is mirrored for the right arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Arm {
    /// The object at (x_offset, y_offset) in the base frame.
    #[default]
    Left,
    /// The object at (x_offset, -y_offset) in the base frame.
    Right,
}

/// The most samples [`initial_pose`] takes: far more than a circle of a metre needs, and a bound
/// on the memory a careless argument can ask for.
pub const MAX_INITIAL_POSE_SAMPLES: usize = 100_000;

/// Options of [`initial_pose`]; the defaults are the paper's (AMIGO's workspace analysis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialPoseOptions {
    /// Where the object should be ahead of the base (base-frame x), metres. Default 0.5.
    pub x_offset: f64,
    /// Where the object should be to the side (base-frame y, left arm), metres. Default 0.2.
    pub y_offset: f64,
    /// The grasping arm. Default left.
    pub arm: Arm,
    /// The number of headings sampled, evenly from 0. Default 36 (every 10 degrees).
    pub samples: usize,
}

impl Default for InitialPoseOptions {
    fn default() -> Self {
        InitialPoseOptions {
            x_offset: 0.5,
            y_offset: 0.2,
            arm: Arm::Left,
            samples: 36,
        }
    }
}

/// One candidate base pose on the circle around the object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseSample {
    /// Base x in the map frame.
    pub x: f64,
    /// Base y in the map frame.
    pub y: f64,
    /// Base heading in (-pi, pi].
    pub theta: f64,
    /// Whether the base centre is free on the (inflated) costmap.
    pub free: bool,
    /// [`Costmap::clearance`] at the base centre.
    pub distance: f64,
    /// [`Costmap::cost`] at the base centre.
    pub cost: f64,
}

/// The chosen initial base pose and every sample, for plotting (Fig. 16).
#[derive(Debug, Clone, PartialEq)]
pub struct InitialPose {
    /// The chosen base pose (x, y, theta).
    pub pose: [f64; 3],
    /// The index of the chosen sample in `samples`.
    pub chosen: usize,
    /// The radius of the sample circle, sqrt(x_offset^2 + y_offset^2).
    pub radius: f64,
    /// Every sample, in order of heading index.
    pub samples: Vec<PoseSample>,
}

/// Samples `options.samples` base poses on the circle around `object` and returns the free one
/// with the largest clearance (the first of equals), or [`Error::NoFreeInitialPose`].
///
/// Sample i has heading theta_i = 2 pi i / n (wrapped to (-pi, pi]) and sits at
/// `object - R(theta_i) (x_offset, y_offset)`, so that the object lies at (x_offset, y_offset) in
/// its base frame ((x_offset, -y_offset) for the right arm). Inflate the costmap by the footprint
/// first: the samples check only the base centre.
///
/// ```
/// use basepose::{initial_pose, Costmap, InitialPoseOptions};
///
/// let map = Costmap::from_bools(60, 60, 0.05, [-1.5, -1.5], &vec![false; 3600])?.inflate(0.3, 0.0)?;
/// let start = initial_pose(&map, [0.0, 0.0], &InitialPoseOptions::default())?;
/// let [x, y, theta] = start.pose;
/// // The object, seen from the base, is 0.5 m ahead and 0.2 m to the left.
/// let (dx, dy) = (0.0 - x, 0.0 - y);
/// let ahead = dx * theta.cos() + dy * theta.sin();
/// let left = -dx * theta.sin() + dy * theta.cos();
/// assert!((ahead - 0.5).abs() < 1e-12 && (left - 0.2).abs() < 1e-12);
/// assert_eq!(start.samples.len(), 36);
/// # Ok::<(), basepose::Error>(())
/// ```
pub fn initial_pose(
    costmap: &Costmap,
    object: [f64; 2],
    options: &InitialPoseOptions,
) -> Result<InitialPose> {
    check(object, options)?;
    let y_offset = match options.arm {
        Arm::Left => options.y_offset,
        Arm::Right => -options.y_offset,
    };
    let radius = options.x_offset.hypot(y_offset);
    let n = options.samples;
    let samples: Vec<PoseSample> = (0..n)
        .map(|i| sample(costmap, object, options.x_offset, y_offset, heading(i, n)))
        .collect();
    let chosen = best(&samples).ok_or_else(|| Error::NoFreeInitialPose {
        object,
        radii: vec![radius],
        samples: n,
        outside_map: costmap.cell_at(object[0], object[1]).is_none(),
    })?;
    let s = samples[chosen];
    Ok(InitialPose {
        pose: [s.x, s.y, s.theta],
        chosen,
        radius,
        samples,
    })
}

fn check(object: [f64; 2], options: &InitialPoseOptions) -> Result<()> {
    crate::check::finite("object", &object)?;
    crate::check::finite_value("x_offset", options.x_offset)?;
    crate::check::finite_value("y_offset", options.y_offset)?;
    if options.x_offset == 0.0 && options.y_offset == 0.0 {
        return Err(Error::InvalidValue {
            what: "x_offset and y_offset".to_string(),
            value: 0.0,
            requirement: "must not both be 0 (the base would stand on the object)".to_string(),
        });
    }
    if !(1..=MAX_INITIAL_POSE_SAMPLES).contains(&options.samples) {
        return Err(Error::InvalidValue {
            what: "samples".to_string(),
            value: options.samples as f64,
            requirement: format!("must be 1..={MAX_INITIAL_POSE_SAMPLES}"),
        });
    }
    Ok(())
}

/// 2 pi i / n, wrapped to (-pi, pi].
fn heading(i: usize, n: usize) -> f64 {
    let theta = 2.0 * PI * i as f64 / n as f64;
    if theta > PI {
        theta - 2.0 * PI
    } else {
        theta
    }
}

fn sample(costmap: &Costmap, object: [f64; 2], x_offset: f64, y_offset: f64, theta: f64) -> PoseSample {
    let (sin, cos) = theta.sin_cos();
    let x = object[0] - (cos * x_offset - sin * y_offset);
    let y = object[1] - (sin * x_offset + cos * y_offset);
    PoseSample {
        x,
        y,
        theta,
        free: costmap.is_free(x, y),
        distance: costmap.clearance(x, y),
        cost: costmap.cost(x, y),
    }
}

/// The free sample with the largest clearance, the first among equals.
fn best(samples: &[PoseSample]) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, s) in samples.iter().enumerate() {
        if s.free && best.map_or(true, |b| s.distance > samples[b].distance) {
            best = Some(i);
        }
    }
    best
}

/// The arm a robot grasps with, as far as the initial pose cares: the side of the base the tip is
/// on at mid-range (a left arm reaches to +y of the base).
pub fn arm_side(robot: &crate::Robot) -> Arm {
    let tip = robot
        .fk_unchecked(robot.mid_configuration().as_slice())
        .translation;
    if tip.y >= 0.0 {
        Arm::Left
    } else {
        Arm::Right
    }
}

impl crate::names::Named for Arm {
    const WHAT: &'static str = "arm";
    const VALUES: &'static [Self] = &[Arm::Left, Arm::Right];

    fn name(self) -> &'static str {
        match self {
            Arm::Left => "left",
            Arm::Right => "right",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4 m x 4 m room centred on the origin, cells of 5 cm, with a wall along x = 0.6..0.8.
    fn room_with_wall() -> Costmap {
        let (n, res) = (80, 0.05);
        let mut obstacles = vec![false; n * n];
        for r in 0..n {
            for c in 52..56 {
                obstacles[r * n + c] = true;
            }
        }
        Costmap::from_bools(n, n, res, [-2.0, -2.0], &obstacles)
            .unwrap()
            .inflate(0.25, 0.05)
            .unwrap()
    }

    #[test]
    fn the_chosen_sample_is_free_and_has_the_most_clearance() {
        let map = room_with_wall();
        let start = initial_pose(&map, [0.3, 0.0], &InitialPoseOptions::default()).unwrap();
        let chosen = start.samples[start.chosen];
        assert!(chosen.free);
        assert!(
            start.samples.iter().any(|s| !s.free),
            "the wall blocks some samples"
        );
        for s in start.samples.iter().filter(|s| s.free) {
            assert!(s.distance <= chosen.distance);
        }
        // Away from the wall on the +x side: the base stands at negative x.
        assert!(start.pose[0] < 0.3);
    }

    #[test]
    fn the_right_arm_mirrors_the_offset() {
        let map = room_with_wall();
        let options = InitialPoseOptions {
            arm: Arm::Right,
            ..Default::default()
        };
        let start = initial_pose(&map, [-0.5, 0.3], &options).unwrap();
        for s in &start.samples {
            let (dx, dy) = (-0.5 - s.x, 0.3 - s.y);
            let (sin, cos) = s.theta.sin_cos();
            assert!((dx * cos + dy * sin - 0.5).abs() < 1e-12);
            assert!((-dx * sin + dy * cos + 0.2).abs() < 1e-12);
            assert!(s.theta > -PI && s.theta <= PI);
        }
    }

    #[test]
    fn no_free_sample_names_the_object_and_radius() {
        let map = room_with_wall().inflate(5.0, 0.0).unwrap();
        let err = initial_pose(&map, [0.1, 0.2], &InitialPoseOptions::default()).unwrap_err();
        let message = err.to_string();
        let Error::NoFreeInitialPose {
            object,
            radii,
            samples,
            outside_map,
        } = err
        else {
            panic!("expected NoFreeInitialPose, got {err:?}")
        };
        assert_eq!(object, [0.1, 0.2]);
        assert!((radii[0] - 0.29f64.sqrt()).abs() < 1e-12);
        assert_eq!(samples, 36);
        assert!(!outside_map);
        assert!(message.contains("radius 0.539 m"), "{message}");
        let far = initial_pose(&map, [50.0, 0.0], &InitialPoseOptions::default()).unwrap_err();
        assert!(far.to_string().contains("which is outside the map"), "{far}");
    }

    #[test]
    fn bad_options_are_refused() {
        let map = room_with_wall();
        let with = |f: fn(&mut InitialPoseOptions)| {
            let mut o = InitialPoseOptions::default();
            f(&mut o);
            initial_pose(&map, [0.0, 0.0], &o)
        };
        assert!(matches!(with(|o| o.samples = 0), Err(Error::InvalidValue { .. })));
        assert!(matches!(
            with(|o| o.x_offset = f64::NAN),
            Err(Error::InvalidValue { .. })
        ));
        assert!(matches!(
            with(|o| {
                o.x_offset = 0.0;
                o.y_offset = 0.0;
            }),
            Err(Error::InvalidValue { .. })
        ));
        let err = initial_pose(&map, [f64::INFINITY, 0.0], &InitialPoseOptions::default()).unwrap_err();
        assert!(matches!(err, Error::NonFinite { what: "object", .. }));
    }
}
