//! A target inside an obstacle: a solve whose grasp point lies in an obstacle's solid can never
//! converge with the scene, so it says so at once ([`super::Status::TargetInObstacle`]).

use parry3d_f64::math::Vector;

use crate::scene::Scene;
use crate::task::Task;

/// The obstacle whose solid holds the task's target position deepest, and that depth (m), when
/// some part of it holds the position more than `margin` deep. Only a task that constrains the
/// three position rows has a target position.
pub(super) fn target_in_obstacle(scene: &Scene, task: &Task, margin: f64) -> Option<(String, f64)> {
    if !task.constrained()[..3].iter().all(|&c| c) {
        return None;
    }
    let t = task.target().translation;
    let point = Vector::new(t.x, t.y, t.z);
    let mut deepest: Option<(String, f64)> = None;
    for obstacle in scene.obstacles() {
        for part in obstacle.parts() {
            let shape = part.shape();
            let pose = shape.parry_pose(part.pose());
            let projection = shape.parry_shape().project_point(&pose, point, false);
            if !projection.is_inside {
                continue;
            }
            let depth = (projection.point - point).length();
            if depth > margin && deepest.as_ref().is_none_or(|(_, d)| depth > *d) {
                deepest = Some((obstacle.name().to_string(), depth));
            }
        }
    }
    deepest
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
