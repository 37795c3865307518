//! The median time of one Rust solve of the typical AMIGO grasp (a can 1.5 m ahead at table
//! height, gripper level, from mid-range), over batches of 100 solves: what `basepose.solve`
//! costs without Python, for `benches/python_overhead.py`.
//!
//! `cargo run --release -p basepose --example solve_time -- [batches]` prints the median in
//! seconds.

use basepose::{Base, Frame, Robot, Solver, SolverOptions, Task};

fn main() {
    let batches: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(300);
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../python/basepose/data/amigo.urdf"
    );
    let robot = Robot::from_urdf_file(urdf, "amigo/grippoint_left", Base::Planar).expect("AMIGO loads");
    let mut target = Frame::identity();
    target.translation = nalgebra::Vector3::new(1.5, 0.0, 0.8);
    let task = Task::new(target).expect("a valid target");
    let q0 = robot.mid_configuration();
    let solver = Solver::new(&robot, SolverOptions::default()).expect("default options");
    let mut samples: Vec<f64> = (0..batches.max(1))
        .map(|_| {
            let start = std::time::Instant::now();
            for _ in 0..100 {
                let solution = solver.solve(&task, q0.as_slice()).expect("solves");
                std::hint::black_box(solution.iterations);
            }
            start.elapsed().as_secs_f64() / 100.0
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    println!("{}", samples[samples.len() / 2]);
}
