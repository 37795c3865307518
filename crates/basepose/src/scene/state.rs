//! What a scene file holds besides obstacles: the scene's name and the robot's joint positions.

use super::Scene;
use crate::error::{Error, Result};

impl Scene {
    /// The scene's name: a PlanningScene's `name`, a `.scene` file's first line (empty unless a
    /// file or [`Scene::set_name`] gave one). Written back by [`Scene::to_file`].
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Names the scene (one line: line breaks are replaced by spaces, as a `.scene` file
    /// holds the name on its first line).
    pub fn set_name(&mut self, name: &str) {
        self.name = name.replace(['\n', '\r'], " ");
    }

    /// The robot's joint positions (rad or m) a PlanningScene gave in
    /// `robot_state.joint_state`, by name, in the file's order: what a robot loader takes as
    /// its off-chain joint positions ([`crate::RobotBuilder::joint_positions`]). Written back
    /// by [`Scene::to_file`] in the PlanningScene format.
    pub fn robot_state(&self) -> &[(String, f64)] {
        &self.robot_state
    }

    /// Sets the robot's joint positions.
    ///
    /// # Errors
    /// [`Error::InvalidValue`] for a position that is not finite; [`Error::Shape`] for an
    /// empty or repeated joint name. Nothing changes on an error.
    pub fn set_robot_state<S: AsRef<str>>(
        &mut self,
        positions: impl IntoIterator<Item = (S, f64)>,
    ) -> Result<()> {
        let positions: Vec<(String, f64)> = positions
            .into_iter()
            .map(|(name, value)| (name.as_ref().to_string(), value))
            .collect();
        check_robot_state(&positions)?;
        self.robot_state = positions;
        Ok(())
    }
}

/// Refuses a joint state with a position that is not finite or a name that is empty or given
/// twice.
pub(super) fn check_robot_state(positions: &[(String, f64)]) -> Result<()> {
    let mut seen = std::collections::HashSet::new();
    for (name, value) in positions {
        if !value.is_finite() {
            return Err(Error::InvalidValue {
                what: format!("the robot state's position of joint {name:?}"),
                value: *value,
                requirement: "must be finite".to_string(),
            });
        }
        if name.is_empty() || !seen.insert(name.as_str()) {
            return Err(Error::Shape {
                what: "the robot state's joint names",
                expected: "each a non-empty name, given once".to_string(),
                actual: format!("{name:?} {}", if name.is_empty() { "" } else { "twice" }),
            });
        }
    }
    Ok(())
}
