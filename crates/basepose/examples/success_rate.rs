//! Success rate on random reachable targets: the convergence tables of BENCHMARKS.md.
//!
//! `cargo run --release -p basepose --example success_rate -- [count] [paper|norestart]`, with
//! the environment variables `JLG` (joint-limit gain), `FADE` (null_space_fade), `NOLOCK`
//! (plain clamping) and `GAIN` to vary the options.

use std::path::PathBuf;

use basepose::{Base, BaseBox, Robot, Solver, SolverOptions, Task};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

fn main() {
    let count: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(500);
    let variant = std::env::args().nth(2).unwrap_or_default();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../urdf");
    for (file, tip) in [
        ("amigo.urdf", "amigo/grippoint_left"),
        ("pr2.urdf", "l_gripper_tool_frame"),
    ] {
        let robot = Robot::from_urdf_file(root.join(file), tip, Base::Planar).unwrap();
        let mut options = match variant.as_str() {
            "paper" => SolverOptions::paper(),
            "norestart" => SolverOptions {
                max_restarts: 0,
                ..SolverOptions::default()
            },
            _ => SolverOptions::default(),
        };
        if let Ok(k) = std::env::var("JLG") {
            options.joint_limit_gain = basepose::JointLimitGain::Uniform(k.parse().unwrap());
        }
        if let Ok(f) = std::env::var("FADE") {
            options.null_space_fade = f.parse().unwrap();
        }
        if std::env::var("NOLOCK").is_ok() {
            options.lock_joints_at_limits = false;
        }
        if let Ok(g) = std::env::var("GAIN") {
            options.task_gain = [g.parse().unwrap(); 6];
        }
        let solver = Solver::new(&robot, options).unwrap();
        let mut rng = SmallRng::seed_from_u64(2024);
        let start = robot.mid_configuration();
        let mut iterations = Vec::new();
        let mut failures = 0;
        let mut restarts = 0;
        let mut cost = 0.0;
        let mut near_limits = 0;
        let begin = std::time::Instant::now();
        for _ in 0..count {
            let goal = loop {
                let q = robot.random_configuration(&mut rng, &BaseBox::default()).unwrap();
                if q[0].hypot(q[1]) <= 1.0 {
                    break q;
                }
            };
            let _ = rng.random::<f64>();
            let target = robot.fk(goal.as_slice()).unwrap();
            let solution = solver
                .solve(&Task::new(target).unwrap(), start.as_slice())
                .unwrap();
            if solution.converged {
                iterations.push(solution.iterations);
                cost += solution.joint_limit_cost;
                near_limits += robot
                    .dofs()
                    .iter()
                    .zip(solution.q.iter())
                    .filter(|(d, q)| {
                        d.is_bounded()
                            && ((*q - d.lower) < 0.02 * (d.upper - d.lower)
                                || (d.upper - *q) < 0.02 * (d.upper - d.lower))
                    })
                    .count();
            } else {
                failures += 1;
            }
            restarts += solution.restarts;
        }
        let elapsed = begin.elapsed();
        iterations.sort();
        println!(
            "{file}: {:.1}% converged, median {} max {} iterations, {} failures, {} restarts, {:.1} us/solve, mean H {:.3}, {:.2} joints near limits",
            100.0 * iterations.len() as f64 / count as f64,
            iterations.get(iterations.len() / 2).copied().unwrap_or(0),
            iterations.last().copied().unwrap_or(0),
            failures,
            restarts,
            elapsed.as_secs_f64() * 1e6 / count as f64,
            cost / iterations.len() as f64,
            near_limits as f64 / iterations.len() as f64
        );
    }
}
