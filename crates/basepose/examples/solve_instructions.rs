//! Solves of the solver bench without a scene for an instruction count: the typical AMIGO grasp
//! (a can 1.5 m ahead at table height, from mid-range, default options) or 100 iterations on an
//! unreachable target 1.9 m up (above the arm's reach, within the tip's height bounds; no restarts), `solves` times in [`measured`], the function to
//! count, after one solve outside it. It prints the iterations of one solve and of all the
//! measured ones, to compare two builds by (the same counts mean the same iterations).
//!
//! `valgrind --tool=callgrind --toggle-collect='solve_instructions::measured*'
//! target/release/examples/solve_instructions grasp|unreachable [solves]` (100 solves by
//! default: the count per solve is callgrind's total over `solves`).

use basepose::{Base, Frame, Robot, Solver, SolverOptions, Task};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: solve_instructions grasp|unreachable [solves]";
    let unreachable = match args.get(1).map(String::as_str) {
        Some("grasp") => false,
        Some("unreachable") => true,
        _ => panic!("{usage}"),
    };
    let solves: usize = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(100);
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../python/basepose/data/amigo.urdf"
    );
    let robot = Robot::from_urdf_file(urdf, "amigo/grippoint_left", Base::Planar).expect("AMIGO loads");
    let mut target = Frame::identity();
    target.translation = if unreachable {
        nalgebra::Vector3::new(2.0, 0.0, 1.9)
    } else {
        nalgebra::Vector3::new(1.5, 0.0, 0.8)
    };
    let task = Task::new(target).expect("a valid target");
    let options = if unreachable {
        SolverOptions {
            max_iterations: 100,
            max_restarts: 0,
            ..SolverOptions::default()
        }
    } else {
        SolverOptions::default()
    };
    let solver = Solver::new(&robot, options).expect("valid options");
    let q0 = robot.mid_configuration();
    let one = solver.solve(&task, q0.as_slice()).expect("solves").iterations;
    let all = measured(&solver, &task, q0.as_slice(), solves);
    println!("{one} iterations in one solve, {all} in {solves} measured solves");
}

/// `solves` solves of `task` from `q0`: their iterations in all.
#[inline(never)]
fn measured(solver: &Solver, task: &Task, q0: &[f64], solves: usize) -> usize {
    (0..solves)
        .map(|_| {
            std::hint::black_box(solver.solve(std::hint::black_box(task), q0))
                .expect("solves")
                .iterations
        })
        .sum()
}
