//! The solver loop allocates nothing on the heap: a solve's allocation count does not grow with
//! its number of iterations.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use basepose::{AxesFrame, Base, Frame, Scene, Solver, SolverOptions, Task, TaskAxis};
use nalgebra::{Isometry3, Matrix3, Vector3};

struct CountingAllocator;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn allocations_of_a_solve(iterations: usize, free: &[TaskAxis], frame: AxesFrame) -> (usize, usize) {
    let robot = common::shipped("amigo.urdf", "amigo/grippoint_left", Base::Planar);
    // 1.9 m up: above the arm's reach but within the tip's height bounds, so the solve runs its
    // whole budget.
    let target = Frame {
        rotation: Matrix3::identity(),
        translation: Vector3::new(2.0, 0.0, 1.9),
    };
    let task = Task::new(target).unwrap().with_free(free, frame).unwrap();
    let options = SolverOptions {
        max_iterations: iterations,
        max_restarts: 0,
        ..SolverOptions::default()
    };
    let solver = Solver::new(&robot, options).unwrap();
    let q0 = robot.mid_configuration();
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let solution = solver.solve(&task, q0.as_slice()).unwrap();
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    (after - before, solution.iterations)
}

/// A solve against a desk with a target just inside its top (5 mm, less than the collision margin,
/// so that it is solved): the collision terms act in every iteration (dampers, the nullspace
/// cost, halved steps), and the budget runs out.
fn allocations_of_a_scene_solve(iterations: usize, from_start: bool) -> (usize, usize, usize) {
    let robot = common::shipped("amigo.urdf", "amigo/grippoint_left", Base::Planar);
    let mut scene = Scene::new();
    scene
        .add_box("desk", [0.8, 1.2, 0.75], Isometry3::translation(1.5, 0.0, 0.375))
        .unwrap();
    let target = Frame {
        rotation: Matrix3::identity(),
        translation: Vector3::new(1.5, 0.0, 0.745),
    };
    let options = SolverOptions {
        max_iterations: iterations,
        // Restarts make their start vector (one allocation each, with or without a scene).
        max_restarts: 0,
        collision_restarts: 0,
        collisions_from_start: from_start,
        ..SolverOptions::default()
    };
    let solver = Solver::new(&robot, options).unwrap().with_scene(&scene).unwrap();
    let task = Task::new(target).unwrap();
    let q0 = robot.mid_configuration();
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let solution = solver.solve(&task, q0.as_slice()).unwrap();
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    (after - before, solution.iterations, solution.collision_queries)
}

/// With no free axis, and with free ones (one free rotation takes the twist-swing error,
/// target-frame axes rotate the rows each iteration). One test, as the counter is global and the
/// test harness runs tests in parallel.
#[test]
fn the_iteration_loop_allocates_nothing() {
    for (free, frame) in [
        (&[][..], AxesFrame::World),
        (&[TaskAxis::Yaw][..], AxesFrame::World),
        (&[TaskAxis::Yaw][..], AxesFrame::Target),
        (&[TaskAxis::Roll, TaskAxis::Pitch][..], AxesFrame::Target),
    ] {
        let (short, short_iterations) = allocations_of_a_solve(10, free, frame);
        let (long, long_iterations) = allocations_of_a_solve(400, free, frame);
        assert_eq!(
            (short_iterations, long_iterations),
            (10, 400),
            "{free:?} {frame:?}"
        );
        assert_eq!(
            short, long,
            "{free:?} in {frame:?}: a solve of 400 iterations allocated more than one of 10"
        );
    }
    // With a scene, the collision path too. The final verdict (names of the closest pair, the
    // nearest-pair search's candidates) allocates a few times more or less depending on where
    // the solve ends, so the counts may differ by a handful, never by one per iteration.
    for from_start in [false, true] {
        let (short, short_iterations, short_queries) = allocations_of_a_scene_solve(10, from_start);
        let (long, long_iterations, long_queries) = allocations_of_a_scene_solve(1000, from_start);
        assert_eq!((short_iterations, long_iterations), (10, 1000));
        assert!(long_queries > short_queries + 900, "{long_queries} queries");
        assert!(
            long.abs_diff(short) <= 8,
            "a scene solve of 1000 iterations allocated {long} times, one of 10 {short} times"
        );
    }
}
