//! Property tests at scale: no input makes the URDF loader, the ROS map loader or the solver
//! panic, hang or return NaN.
//!
//! The case count per property comes from `BASEPOSE_FUZZ_CASES` (default 300, the short run of
//! `make test`); the long run is
//! `BASEPOSE_FUZZ_CASES=20000 cargo test --release -p basepose --test fuzz`.

mod common;

use basepose::{
    AxesFrame, Base, Costmap, Frame, JointLimitGain, Robot, Solver, SolverOptions, Task, TaskAxis,
};
use nalgebra::{Rotation3, Vector3};
use proptest::prelude::*;
use proptest::test_runner::Config;

fn cases() -> u32 {
    std::env::var("BASEPOSE_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(300)
}

fn config() -> Config {
    Config {
        cases: cases(),
        failure_persistence: None,
        ..Config::default()
    }
}

/// Numbers a URDF writer might produce, sane or not.
fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        (-3.0f64..3.0).prop_map(|v| format!("{v}")),
        Just("0".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e308".to_string()),
        Just("".to_string()),
        Just("abc".to_string()),
    ]
}

fn triple() -> impl Strategy<Value = String> {
    prop_oneof![
        (number(), number(), number()).prop_map(|(a, b, c)| format!("{a} {b} {c}")),
        Just("0 0 1".to_string()),
        Just("1 0".to_string()),
    ]
}

fn joint_type() -> impl Strategy<Value = &'static str> {
    prop::sample::select(vec![
        "revolute",
        "continuous",
        "prismatic",
        "fixed",
        "floating",
        "planar",
        "bogus",
    ])
}

/// A chain-ish URDF of random joints between links l0..l5, with random attributes, mimic
/// references and the odd structural mistake.
fn urdf() -> impl Strategy<Value = String> {
    let joint = (
        joint_type(),
        0usize..6,
        0usize..7,
        triple(),
        triple(),
        triple(),
        number(),
        number(),
        prop::option::of(0usize..6),
    );
    (prop::collection::vec(joint, 0..8), 0usize..7).prop_map(|(joints, links)| {
        let mut xml = String::from("<robot name=\"fuzz\">");
        for l in 0..links {
            xml.push_str(&format!("<link name=\"l{l}\"/>"));
        }
        for (i, (kind, parent, child, xyz, rpy, axis, lower, upper, mimic)) in joints.into_iter().enumerate()
        {
            xml.push_str(&format!(
                "<joint name=\"j{i}\" type=\"{kind}\"><parent link=\"l{parent}\"/><child link=\"l{child}\"/>\
                 <origin xyz=\"{xyz}\" rpy=\"{rpy}\"/><axis xyz=\"{axis}\"/>\
                 <limit lower=\"{lower}\" upper=\"{upper}\" effort=\"1\" velocity=\"1\"/>"
            ));
            if let Some(m) = mimic {
                xml.push_str(&format!("<mimic joint=\"j{m}\" multiplier=\"{lower}\"/>"));
            }
            xml.push_str("</joint>");
        }
        xml.push_str("</robot>");
        xml
    })
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn the_urdf_loader_never_panics_and_loaded_chains_are_finite(xml in urdf(), tip in 0usize..7, planar in any::<bool>()) {
        let base = if planar { Base::Planar } else { Base::Fixed };
        if let Ok(robot) = Robot::from_urdf_str(&xml, &format!("l{tip}"), base) {
            let q = robot.mid_configuration();
            let (tip, jacobian) = robot.fk_jacobian(q.as_slice()).unwrap();
            prop_assert!(tip.rotation.iter().chain(tip.translation.iter()).all(|v| v.is_finite()));
            prop_assert!(jacobian.iter().all(|v| v.is_finite()));
        }
    }

    #[test]
    fn the_urdf_loader_survives_arbitrary_text(text in ".{0,200}") {
        let _ = Robot::from_urdf_str(&text, "l0", Base::Planar);
    }
}

/// A ROS map: a YAML text and image bytes, each either well-formed with random values or junk.
fn ros_map() -> impl Strategy<Value = (String, Vec<u8>)> {
    let yaml = (
        prop::sample::select(vec!["map.pgm", "missing.pgm", ""]),
        number(),
        prop::sample::select(vec![
            "[0.0, 0.0, 0.0]",
            "[1, -2, 0.5]",
            "[nan, 0, 0]",
            "[0, 0]",
            "zero",
        ]),
        prop::sample::select(vec!["0", "1", "2", "true"]),
        number(),
        number(),
        prop::sample::select(vec![
            "",
            "mode: trinary",
            "mode: scale",
            "mode: raw",
            "mode: weird",
        ]),
    )
        .prop_map(|(image, resolution, origin, negate, occupied, free, mode)| {
            format!(
                "image: {image}\nresolution: {resolution}\norigin: {origin}\nnegate: {negate}\n\
                 occupied_thresh: {occupied}\nfree_thresh: {free}\n{mode}\n"
            )
        });
    let pgm = (
        0usize..40,
        0usize..40,
        prop::sample::select(vec![0u32, 1, 255, 256, 65535, 70000]),
        prop::collection::vec(any::<u8>(), 0..2000),
        any::<bool>(),
    )
        .prop_map(|(w, h, maxval, data, comment)| {
            let mut bytes =
                format!("P5\n{}{w} {h}\n{maxval}\n", if comment { "# fuzz\n" } else { "" }).into_bytes();
            bytes.extend(data);
            bytes
        });
    let junk = prop::collection::vec(any::<u8>(), 0..300);
    (
        prop_oneof![yaml, ".{0,120}".prop_map(|s: String| s)],
        prop_oneof![pgm, junk],
    )
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn the_ros_map_loader_never_panics_and_loaded_maps_are_sane((yaml, image) in ros_map(), case in any::<u64>()) {
        let dir = std::env::temp_dir().join(format!("basepose-fuzz-{}-{case}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("map.yaml"), &yaml).unwrap();
        std::fs::write(dir.join("map.pgm"), &image).unwrap();
        let loaded = Costmap::from_ros_map(dir.join("map.yaml"));
        std::fs::remove_dir_all(&dir).unwrap();
        if let Ok(map) = loaded {
            prop_assert_eq!(map.occupancy().len(), map.width() * map.height());
            prop_assert!(map.occupancy().iter().all(|v| (-1..=100).contains(v)));
            prop_assert!(map.distance_field().iter().all(|d| d.is_finite() && *d >= 0.0));
        }
    }
}

fn target() -> impl Strategy<Value = Frame> {
    let position = prop_oneof![
        (-2.0f64..2.0, -2.0f64..2.0, 0.0f64..2.0),
        (-1e4f64..1e4, -1e4f64..1e4, -1e4f64..1e4),
    ];
    (position, -3.2f64..3.2, -3.2f64..3.2, -3.2f64..3.2).prop_map(|((x, y, z), r, p, w)| Frame {
        rotation: Rotation3::from_euler_angles(r, p, w).into_inner(),
        translation: Vector3::new(x, y, z),
    })
}

fn options() -> impl Strategy<Value = SolverOptions> {
    (
        prop::option::of(prop::collection::vec(1e-3f64..1e3, 11)),
        1e-3f64..10.0,
        1e-3f64..2.0,
        prop_oneof![Just(0.0), 1e-3f64..100.0],
        prop_oneof![Just(1e-12), 1e-8f64..1e-1],
        1usize..120,
        0usize..4,
        any::<bool>(),
    )
        .prop_map(
            |(weights, gain, dt, k, tolerance, max_iterations, max_restarts, paper)| SolverOptions {
                weights,
                task_gain: [gain; 6],
                dt,
                joint_limit_gain: JointLimitGain::Uniform(k),
                tolerance,
                max_iterations,
                max_restarts,
                ..if paper {
                    SolverOptions::paper()
                } else {
                    SolverOptions::default()
                }
            },
        )
}

fn free_axes() -> impl Strategy<Value = Vec<TaskAxis>> {
    prop::sample::subsequence(TaskAxis::ALL.to_vec(), 0..6)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn a_solve_ends_within_its_budget_with_finite_results(
        target in target(),
        options in options(),
        free in free_axes(),
        in_target_frame in any::<bool>(),
        q0 in prop::collection::vec(-1e3f64..1e3, 11),
    ) {
        let robot = common::amigo();
        let frame = if in_target_frame { AxesFrame::Target } else { AxesFrame::World };
        let task = Task::new(target).unwrap().with_free(&free, frame).unwrap();
        let budget = options.max_iterations;
        let solver = Solver::new(&robot, options).unwrap();
        let solution = solver.solve(&task, &q0).unwrap();
        prop_assert!(solution.iterations <= budget);
        prop_assert!(solution.q.iter().all(|v| v.is_finite()));
        prop_assert!(robot.within_limits(solution.q.as_slice()));
        prop_assert!(solution.position_error.is_finite() && solution.rotation_error.is_finite());
        prop_assert!(solution.joint_limit_cost.is_finite());
    }

    #[test]
    fn a_solve_on_a_random_costmap_keeps_the_base_free(
        target in target(),
        obstacles in prop::collection::vec(any::<bool>(), 400),
        resolution in 0.05f64..0.5,
        radius in 0.0f64..0.5,
    ) {
        let robot = common::amigo();
        let map = Costmap::from_bools(20, 20, resolution, [-5.0 * resolution, -5.0 * resolution], &obstacles)
            .unwrap()
            .inflate(radius, 0.0)
            .unwrap();
        let options = SolverOptions { max_iterations: 60, move_out_of_obstacle: true, record: true, ..SolverOptions::default() };
        let solver = Solver::new(&robot, options).unwrap().with_free_space(&map);
        match solver.solve(&Task::new(target).unwrap(), robot.mid_configuration().as_slice()) {
            Ok(solution) => {
                prop_assert!(solution.iterations <= 60);
                for row in &solution.trace {
                    prop_assert!(map.is_free(row.q[0], row.q[1]));
                }
            }
            Err(basepose::Error::NoFreeSpace { .. }) => {}
            Err(other) => prop_assert!(false, "unexpected error {other}"),
        }
    }
}
