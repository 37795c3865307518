//! A target inside an obstacle: a solve whose grasp point lies in an obstacle's solid can never
//! converge with the scene, so it says so at once ([`super::Status::TargetInObstacle`]).

use parry3d_f64::math::Vector;

use crate::scene::Scene;
use crate::task::Task;

/// The obstacle whose solid holds the task's target position more than `margin` deep, and a
/// depth (m) it holds it at (the deepest one part holds it, at least `margin`): the position is
/// inside a part more than `margin` deep, or it and the 26 points `margin` from it towards the
/// corners, edges and faces of a cube around it each lie in some part of the obstacle (so that
/// a target in a wall made of several pieces is found where it lies near the cuts between them).
/// Only a task that constrains the three position rows has a target position.
pub(super) fn target_in_obstacle(scene: &Scene, task: &Task, margin: f64) -> Option<(String, f64)> {
    if !task.constrained()[..3].iter().all(|&c| c) {
        return None;
    }
    let t = task.target().translation;
    let point = Vector::new(t.x, t.y, t.z);
    let mut found: Option<(String, f64)> = None;
    for obstacle in scene.obstacles() {
        let depth_in = |p: Vector| {
            obstacle
                .parts()
                .iter()
                .filter_map(|part| {
                    let shape = part.shape();
                    let projection =
                        shape
                            .parry_shape()
                            .project_point(&shape.parry_pose(part.pose()), p, false);
                    projection.is_inside.then(|| (projection.point - p).length())
                })
                .fold(None, |a: Option<f64>, d| Some(a.map_or(d, |a| a.max(d))))
        };
        let Some(depth) = depth_in(point) else {
            continue;
        };
        let deep = depth > margin
            || (margin > 0.0
                && (0..27).filter(|&i| i != 13).all(|i| {
                    let step = Vector::new(
                        (i % 3) as f64 - 1.0,
                        ((i / 3) % 3) as f64 - 1.0,
                        (i / 9) as f64 - 1.0,
                    );
                    depth_in(point + step.normalize() * margin).is_some()
                }));
        let depth = depth.max(margin);
        if deep && !found.as_ref().is_some_and(|(_, d)| depth <= *d) {
            found = Some((obstacle.name().to_string(), depth));
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::Frame;
    use nalgebra::{Isometry3, Matrix3, Vector3};

    fn task_at(p: [f64; 3]) -> Task {
        Task::new(Frame {
            rotation: Matrix3::identity(),
            translation: Vector3::from(p),
        })
        .unwrap()
    }

    #[test]
    fn a_target_deep_in_a_box_is_found_and_one_near_its_face_is_not() {
        let mut scene = Scene::new();
        scene
            .add_box("crate", [1.0, 1.0, 1.0], Isometry3::translation(2.0, 0.0, 0.5))
            .unwrap();
        let (name, depth) = target_in_obstacle(&scene, &task_at([2.0, 0.0, 0.3]), 0.01).unwrap();
        assert_eq!(name, "crate");
        assert!((depth - 0.3).abs() < 1e-9, "{depth}");
        assert!(target_in_obstacle(&scene, &task_at([2.0, 0.0, 0.995]), 0.01).is_none());
        assert!(target_in_obstacle(&scene, &task_at([2.0, 0.0, 1.2]), 0.01).is_none());
    }
}
