//! FK and Jacobian of real robot models: the Jacobian against central finite differences of FK,
//! the planar base against a hand-built transform, and mimic joints.

mod common;

use basepose::{Base, BaseBox, Robot};
use common::{rotation_vector, shipped, SHIPPED};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::rngs::SmallRng;
use rand::SeedableRng;

/// Central differences of FK: position derivative and world-frame angular velocity.
fn finite_difference_jacobian(robot: &Robot, q: &[f64]) -> nalgebra::Matrix6xX<f64> {
    let h = 1e-6;
    let mut jacobian = nalgebra::Matrix6xX::zeros(robot.dof());
    for i in 0..robot.dof() {
        let (mut plus, mut minus) = (q.to_vec(), q.to_vec());
        plus[i] += h;
        minus[i] -= h;
        let (fp, fm) = (robot.fk(&plus).unwrap(), robot.fk(&minus).unwrap());
        let linear = (fp.translation - fm.translation) / (2.0 * h);
        let angular = rotation_vector(&(fp.rotation * fm.rotation.transpose())) / (2.0 * h);
        jacobian.fixed_view_mut::<3, 1>(0, i).copy_from(&linear);
        jacobian.fixed_view_mut::<3, 1>(3, i).copy_from(&angular);
    }
    jacobian
}

#[test]
fn jacobian_matches_finite_differences_on_shipped_models() {
    for (file, tips) in SHIPPED {
        for tip in *tips {
            let robot = shipped(file, tip, Base::Planar);
            let mut rng = SmallRng::seed_from_u64(7);
            for _ in 0..100 {
                let q = robot.random_configuration(&mut rng, &BaseBox::default()).unwrap();
                let analytic = robot.jacobian(q.as_slice()).unwrap();
                let numeric = finite_difference_jacobian(&robot, q.as_slice());
                let worst = (analytic - numeric).abs().max();
                assert!(worst < 1e-6, "{file} {tip}: Jacobian off by {worst}");
            }
        }
    }
}

#[test]
fn planar_base_places_the_urdf_root_at_the_base_pose() {
    let planar = shipped("amigo.urdf", "amigo/grippoint_left", Base::Planar);
    let fixed = shipped("amigo.urdf", "amigo/grippoint_left", Base::Fixed);
    let arm = fixed.mid_configuration();
    let (x, y, theta) = (0.7, -1.2, 2.5);
    let mut q = vec![x, y, theta];
    q.extend(arm.iter());
    let base = Isometry3::from_parts(
        Translation3::new(x, y, 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta),
    );
    let expected = base * fixed.fk(arm.as_slice()).unwrap().to_isometry();
    let actual = planar.fk(&q).unwrap();
    assert!((expected.to_homogeneous() - actual.to_homogeneous()).abs().max() < 1e-12);
}

#[test]
fn base_columns_of_the_jacobian_are_planar_motions() {
    let robot = shipped("pr2.urdf", "l_gripper_tool_frame", Base::Planar);
    let q = robot.mid_configuration();
    let jacobian = robot.jacobian(q.as_slice()).unwrap();
    let tip = robot.fk(q.as_slice()).unwrap().translation;
    let expected_x = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let expected_y = [0.0, 1.0, 0.0, 0.0, 0.0, 0.0];
    let expected_theta = [-tip.y, tip.x, 0.0, 0.0, 0.0, 1.0];
    for (column, expected) in [(0, expected_x), (1, expected_y), (2, expected_theta)] {
        for (row, value) in expected.iter().enumerate() {
            assert!(
                (jacobian[(row, column)] - value).abs() < 1e-12,
                "column {column} row {row}"
            );
        }
    }
}

const MIMIC_URDF: &str = r#"<robot name="mimic">
  <link name="root"/><link name="a"/><link name="b"/><link name="tip"/>
  <joint name="j1" type="revolute">
    <parent link="root"/><child link="a"/><origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="a"/><child link="b"/><origin xyz="0.4 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
    <mimic joint="j1" multiplier="-0.5" offset="0.1"/>
  </joint>
  <joint name="j3" type="fixed">
    <parent link="b"/><child link="tip"/><origin xyz="0.25 0 0"/>
  </joint>
</robot>"#;

#[test]
fn a_mimic_joint_follows_its_master() {
    let robot = Robot::from_urdf_str(MIMIC_URDF, "tip", Base::Fixed).unwrap();
    assert_eq!(robot.joint_names(), ["j1"]);
    let q1: f64 = 0.8;
    let q2 = -0.5 * q1 + 0.1;
    let expected = Vector3::new(
        0.4 * q1.cos() + 0.25 * (q1 + q2).cos(),
        0.4 * q1.sin() + 0.25 * (q1 + q2).sin(),
        0.3,
    );
    let tip = robot.fk(&[q1]).unwrap().translation;
    assert!((tip - expected).norm() < 1e-12);
    let numeric = finite_difference_jacobian(&robot, &[q1]);
    assert!((robot.jacobian(&[q1]).unwrap() - numeric).abs().max() < 1e-7);
}

#[test]
fn non_unit_axes_are_normalised() {
    let urdf = MIMIC_URDF.replace(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 11"/>"#);
    let scaled = Robot::from_urdf_str(&urdf, "tip", Base::Fixed).unwrap();
    let unit = Robot::from_urdf_str(MIMIC_URDF, "tip", Base::Fixed).unwrap();
    let (a, b) = (scaled.fk(&[0.3]).unwrap(), unit.fk(&[0.3]).unwrap());
    assert!((a.to_homogeneous() - b.to_homogeneous()).abs().max() < 1e-15);
}

#[test]
fn random_configurations_respect_limits_and_the_base_box() {
    let robot = shipped("pr2.urdf", "r_gripper_tool_frame", Base::Planar);
    let base_box = BaseBox {
        x: [2.0, 3.0],
        y: [-0.5, 0.0],
    };
    let mut rng = SmallRng::seed_from_u64(3);
    for _ in 0..200 {
        let q = robot.random_configuration(&mut rng, &base_box).unwrap();
        assert!(robot.within_limits(q.as_slice()));
        assert!((2.0..=3.0).contains(&q[0]) && (-0.5..=0.0).contains(&q[1]));
        for (value, dof) in q.iter().zip(robot.dofs()) {
            if !dof.is_bounded() {
                assert!(value.abs() <= std::f64::consts::PI, "{} = {value}", dof.name);
            }
        }
    }
}

#[test]
fn mid_configuration_is_the_centre_of_bounded_ranges() {
    let robot = shipped("amigo.urdf", "amigo/grippoint_right", Base::Planar);
    let mid = robot.mid_configuration();
    assert_eq!(&mid.as_slice()[..3], &[0.0, 0.0, 0.0]);
    // AMIGO's torso range is [0.09, 0.4]: q = 0 is outside it.
    assert!((mid[3] - 0.245).abs() < 1e-12);
    assert!(robot.within_limits(mid.as_slice()));
    // A configuration of the wrong length is not within the limits, whatever its values.
    assert!(!robot.within_limits(&mid.as_slice()[..5]));
}

#[test]
fn to_urdf_gives_the_same_whole_body_chain_as_a_fixed_base_urdf() {
    for (file, tips) in SHIPPED {
        for tip in *tips {
            let robot = shipped(file, tip, Base::Planar);
            let whole_body = Robot::from_urdf_str(&robot.to_urdf(), tip, Base::Fixed).unwrap();
            assert_eq!(whole_body.joint_names(), robot.joint_names());
            assert_eq!(whole_body.lower().as_slice()[3..], robot.lower().as_slice()[3..]);
            assert_eq!(whole_body.upper().as_slice()[3..], robot.upper().as_slice()[3..]);
            let mut rng = SmallRng::seed_from_u64(12);
            for _ in 0..50 {
                let q = robot.random_configuration(&mut rng, &BaseBox::default()).unwrap();
                let (a, b) = (
                    robot.fk(q.as_slice()).unwrap(),
                    whole_body.fk(q.as_slice()).unwrap(),
                );
                assert!(
                    (a.to_homogeneous() - b.to_homogeneous()).abs().max() < 1e-12,
                    "{file} {tip}"
                );
            }
        }
    }
}
