//! The solver loop allocates nothing on the heap: a solve's allocation count does not grow with
//! its number of iterations.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use basepose::{AxesFrame, Base, Frame, Solver, SolverOptions, Task, TaskAxis};
use nalgebra::{Matrix3, Vector3};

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
    // 4 m up: unreachable, so the solve runs its whole budget.
    let target = Frame {
        rotation: Matrix3::identity(),
        translation: Vector3::new(2.0, 0.0, 4.0),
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
}
