//! Building a [`Robot`] from a URDF with every option: the base, the limits, and the collision
//! model (where meshes are found, the SRDF's disabled pairs, the positions of the joints off the
//! chain).

use std::ffi::{OsStr, OsString};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::collision::{
    build_model, group_state_positions, read_srdf_group_states, read_srdf_pairs, ModelInputs,
};
use crate::error::{Error, Result};
use crate::geometry::{ConvexHull, UriResolver};
use crate::robot::{Base, Robot};
use crate::urdf::LimitSource;

/// A position of joints off the chain, as given.
#[derive(Clone, Debug)]
enum JointSetting {
    Joint(String, f64),
    /// An SRDF `<group_state>` by name (or `group/name`).
    GroupState(String),
}

/// Where a document comes from.
#[derive(Clone, Debug)]
enum Source {
    Text { text: String, origin: String },
    File(PathBuf),
}

/// Builds a [`Robot`] from a URDF: the chain from the URDF root to the tip with the base in
/// front, and the collision model of every link.
///
/// Mesh URIs are resolved with a [`UriResolver`]: `package://` in each of the package folders
/// given, then in `ROS_PACKAGE_PATH` (and `AMENT_PREFIX_PATH`); `file://` and relative paths
/// against the URDF's folder (or the folder given with [`RobotBuilder::base_dir`]).
///
/// ```
/// use basepose::{Base, RobotBuilder};
///
/// let urdf = r#"<robot name="r">
///   <link name="base"><collision><geometry><cylinder radius="0.3" length="0.2"/></geometry></collision></link>
///   <link name="arm"><collision><origin xyz="0.2 0 0"/><geometry><box size="0.4 0.1 0.1"/></geometry></collision></link>
///   <link name="head"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
///   <joint name="lift" type="prismatic"><parent link="base"/><child link="arm"/><origin xyz="0 0 0.5"/>
///     <axis xyz="0 0 1"/><limit lower="0" upper="0.5" effort="1" velocity="1"/></joint>
///   <joint name="pan" type="revolute"><parent link="base"/><child link="head"/><origin xyz="0 0 1.2"/>
///     <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
/// </robot>"#;
/// let robot = RobotBuilder::from_str(urdf, "arm")
///     .base(Base::Planar)
///     .joint_position("pan", 0.5) // the head is off the chain: it stays there
///     .build()?;
/// let model = robot.collision_model().expect("the URDF has collision elements");
/// assert_eq!(model.links().len(), 3);
/// assert!(robot.in_collision(&[0.0, 0.0, 0.0, 0.65], &[], 0.0)?); // the arm reaches the head
/// assert!(!robot.in_collision(&[0.0, 0.0, 0.0, 0.2], &[], 0.0)?);
/// # Ok::<(), basepose::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct RobotBuilder {
    source: Source,
    tip: String,
    base: Base,
    limits: LimitSource,
    collision: bool,
    package_dirs: Vec<PathBuf>,
    base_dir: Option<PathBuf>,
    ros_package_path: Option<Option<OsString>>,
    srdf: Option<Source>,
    joint_settings: Vec<JointSetting>,
    robot_state: Vec<(String, f64)>,
    hulls: Vec<(String, Arc<ConvexHull>)>,
}

impl RobotBuilder {
    fn new(source: Source, tip: &str) -> Self {
        RobotBuilder {
            source,
            tip: tip.to_string(),
            base: Base::Planar,
            limits: LimitSource::Hard,
            collision: true,
            package_dirs: Vec::new(),
            base_dir: None,
            ros_package_path: None,
            srdf: None,
            joint_settings: Vec::new(),
            robot_state: Vec::new(),
            hulls: Vec::new(),
        }
    }

    /// A robot from URDF text, to the link `tip`.
    #[allow(clippy::should_implement_trait)]
    pub fn from_str(xml: &str, tip: &str) -> Self {
        Self::from_text(xml, "<string>", tip)
    }

    /// A robot from URDF text; `origin` names where it came from in error messages.
    pub fn from_text(xml: &str, origin: &str, tip: &str) -> Self {
        Self::new(
            Source::Text {
                text: xml.to_string(),
                origin: origin.to_string(),
            },
            tip,
        )
    }

    /// A robot from a URDF file (relative mesh paths are taken from its folder).
    pub fn from_file(path: impl AsRef<Path>, tip: &str) -> Self {
        Self::new(Source::File(path.as_ref().to_path_buf()), tip)
    }

    /// The base: [`Base::Planar`] (the default) or [`Base::Fixed`].
    pub fn base(mut self, base: Base) -> Self {
        self.base = base;
        self
    }

    /// The joint limits: [`LimitSource::Hard`] (the default) or [`LimitSource::Soft`].
    pub fn limits(mut self, limits: LimitSource) -> Self {
        self.limits = limits;
        self
    }

    /// Whether to read the collision model (the default): `false` gives the kinematic chain
    /// alone, for a robot whose meshes are not at hand.
    pub fn collision(mut self, collision: bool) -> Self {
        self.collision = collision;
        self
    }

    /// Adds folders holding ROS packages (each package a sub-folder of its name), searched for
    /// `package://` URIs in order, before `ROS_PACKAGE_PATH`.
    pub fn package_dirs<P: Into<PathBuf>>(mut self, dirs: impl IntoIterator<Item = P>) -> Self {
        self.package_dirs.extend(dirs.into_iter().map(Into::into));
        self
    }

    /// The folder relative mesh paths are taken from (default: the URDF file's folder; none for
    /// text, whose relative paths are taken from the working directory).
    pub fn base_dir(mut self, dir: impl Into<PathBuf>) -> Self {
        self.base_dir = Some(dir.into());
        self
    }

    /// Replaces the environment's `ROS_PACKAGE_PATH` with `value` (`None` for none).
    pub fn ros_package_path(mut self, value: Option<&OsStr>) -> Self {
        self.ros_package_path = Some(value.map(OsStr::to_os_string));
        self
    }

    /// Disables the `<disable_collisions>` pairs of an SRDF given as text.
    pub fn srdf_str(self, text: &str) -> Self {
        self.srdf_text(text, "<string>")
    }

    /// [`RobotBuilder::srdf_str`] for text read from `origin` (a path), which errors name.
    pub fn srdf_text(mut self, text: &str, origin: &str) -> Self {
        self.srdf = Some(Source::Text {
            text: text.to_string(),
            origin: origin.to_string(),
        });
        self
    }

    /// Disables the `<disable_collisions>` pairs of an SRDF file.
    pub fn srdf_file(mut self, path: impl AsRef<Path>) -> Self {
        self.srdf = Some(Source::File(path.as_ref().to_path_buf()));
        self
    }

    /// Puts the joint `name`, off the chain, at `value` (rad or m) instead of 0 clamped into its
    /// limits; its mimic joints follow.
    pub fn joint_position(mut self, name: &str, value: f64) -> Self {
        self.joint_settings
            .push(JointSetting::Joint(name.to_string(), value));
        self
    }

    /// [`RobotBuilder::joint_position`] for each pair.
    pub fn joint_positions<S: AsRef<str>>(mut self, positions: impl IntoIterator<Item = (S, f64)>) -> Self {
        self.joint_settings.extend(
            positions
                .into_iter()
                .map(|(n, v)| JointSetting::Joint(n.as_ref().to_string(), v)),
        );
        self
    }

    /// Puts the joints of the SRDF's `<group_state>` named `name` at its positions, as
    /// [`RobotBuilder::joint_position`] does each (a gripper's `open`): `name` takes every
    /// group state of that name (one per gripper), `group/name` that group's. Positions given
    /// later, by either method, win over earlier ones.
    ///
    /// ```
    /// use basepose::RobotBuilder;
    ///
    /// let urdf = r#"<robot name="r">
    ///   <link name="base"/><link name="hand"/>
    ///   <link name="finger"><collision><geometry><box size="0.02 0.02 0.1"/></geometry></collision></link>
    ///   <joint name="arm" type="revolute"><parent link="base"/><child link="hand"/>
    ///     <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    ///   <joint name="finger_joint" type="prismatic"><parent link="hand"/><child link="finger"/>
    ///     <axis xyz="1 0 0"/><limit lower="0" upper="0.04" effort="1" velocity="1"/></joint>
    /// </robot>"#;
    /// let srdf = r#"<robot name="r">
    ///   <group_state name="open" group="gripper"><joint name="finger_joint" value="0.04"/></group_state>
    /// </robot>"#;
    /// let robot = RobotBuilder::from_str(urdf, "hand").srdf_text(srdf, "r.srdf").group_state("open").build()?;
    /// assert!(robot.warnings().is_empty());
    /// let err = RobotBuilder::from_str(urdf, "hand").srdf_text(srdf, "r.srdf").group_state("opne").build().unwrap_err();
    /// assert!(err.to_string().contains("gripper/open"), "{err}");
    /// # Ok::<(), basepose::Error>(())
    /// ```
    pub fn group_state(mut self, name: &str) -> Self {
        self.joint_settings
            .push(JointSetting::GroupState(name.to_string()));
        self
    }

    /// Takes the off-chain joint positions of a MoveIt robot state (a PlanningScene's
    /// `robot_state.joint_state`, [`crate::Scene::robot_state`]), before those given with
    /// [`RobotBuilder::joint_position`] and [`RobotBuilder::group_state`]. Such a state lists
    /// every joint: those on the chain (whose positions are the configuration `q`), fixed,
    /// multi-DOF and mimic joints are passed over; a name the URDF lacks or a position outside
    /// a joint's limits is an error, as there.
    pub fn robot_state<S: AsRef<str>>(mut self, positions: impl IntoIterator<Item = (S, f64)>) -> Self {
        self.robot_state
            .extend(positions.into_iter().map(|(n, v)| (n.as_ref().to_string(), v)));
        self
    }

    /// Takes these hulls for the meshes the URDF names by these URIs (at the hull's scale)
    /// instead of reading the files: a robot rebuilt from
    /// [`CollisionModel::mesh_hulls`](crate::CollisionModel::mesh_hulls) has the geometry it
    /// had, wherever and whenever it is rebuilt.
    pub fn mesh_hulls(mut self, hulls: impl IntoIterator<Item = (String, Arc<ConvexHull>)>) -> Self {
        self.hulls.extend(hulls);
        self
    }

    /// Reads the URDF (and the SRDF and meshes) and builds the robot. The meshes are read in
    /// parallel and their hulls cached, so a second robot from the same files is quick.
    ///
    /// # Errors
    /// The errors of reading a file; those of [`Robot::from_urdf_str`] for the chain;
    /// [`Error::InvalidCollisionShape`] for a collision size that is negative, not finite or
    /// above 1e6 m, or an origin that is not finite or farther than 1e6 m; [`Error::LinkMesh`] for a mesh that cannot be found or read (naming the link, the
    /// URI and every place tried); [`Error::SrdfParse`] for a malformed SRDF and
    /// [`Error::SrdfMismatch`] for one that names none of the URDF's links;
    /// [`Error::JointNotFound`], [`Error::InvalidJointPosition`] and [`Error::OffChainMimic`] for
    /// joints off the chain that cannot be placed; [`Error::GroupStateNotFound`] for a group
    /// state the SRDF lacks.
    pub fn build(&self) -> Result<Robot> {
        let (text, origin, folder) = match &self.source {
            Source::Text { text, origin } => (text.clone(), origin.clone(), None),
            Source::File(path) => (
                crate::urdf::read_urdf_text(path)?,
                path.display().to_string(),
                path.parent().map(Path::to_path_buf),
            ),
        };
        let positioned = !self.joint_settings.is_empty() || !self.robot_state.is_empty();
        let read_links = self.collision || positioned;
        let (chain, links) = crate::urdf::read(&text, &origin, &self.tip, self.limits, read_links)?;
        let mut robot = Robot::from_chain(chain, self.base)?;
        if !self.collision && positioned {
            // A group state's joints, or the error saying why it has none.
            let given = self.resolve_joint_settings(self.read_srdf()?.as_ref())?;
            let (joint, value) = self
                .robot_state
                .first()
                .or(given.first())
                .cloned()
                .unwrap_or_default();
            return Err(Error::InvalidJointPosition {
                joint,
                value,
                message: "the robot is built without its collision model, which is what places the links off the chain".to_string(),
            });
        }
        if let (true, Some(links)) = (self.collision, links) {
            let mut resolver = UriResolver::new().with_package_dirs(self.package_dirs.iter());
            if let Some(value) = &self.ros_package_path {
                resolver = resolver.with_ros_package_path(value.as_deref());
            }
            if let Some(dir) = self.base_dir.clone().or(folder) {
                resolver = resolver.with_base_dir(dir);
            }
            let srdf_text = self.read_srdf()?;
            let srdf = match &srdf_text {
                Some((text, origin)) => Some((read_srdf_pairs(text, origin)?, origin.clone())),
                None => None,
            };
            let joint_positions = self.resolve_joint_settings(srdf_text.as_ref())?;
            if let Some((pairs, origin)) = &srdf {
                let known = |name: &String| links.link_index(name).is_some();
                if !pairs.is_empty() && !pairs.iter().any(|p| known(&p.a) || known(&p.b)) {
                    return Err(Error::SrdfMismatch {
                        origin: origin.clone(),
                        robot: robot.name().to_string(),
                        pairs: pairs.len(),
                        example: pairs[0].a.clone(),
                    });
                }
            }
            let srdf = srdf.map(|(pairs, _)| pairs);
            let inputs = ModelInputs {
                resolver: &resolver,
                hulls: &self.hulls,
                joint_positions: &joint_positions,
                robot_state: &self.robot_state,
                srdf: srdf.as_deref(),
            };
            robot.collision = build_model(&robot, links, &inputs)?.map(Arc::new);
        }
        Ok(robot)
    }

    /// The SRDF's text and where it came from.
    fn read_srdf(&self) -> Result<Option<(String, String)>> {
        match &self.srdf {
            None => Ok(None),
            Some(Source::Text { text, origin }) => Ok(Some((text.clone(), origin.clone()))),
            Some(Source::File(path)) => {
                let text = crate::file::read_text(path, crate::file::MAX_XML_BYTES)?;
                Ok(Some((text, path.display().to_string())))
            }
        }
    }

    /// The joint positions given, in order, group states replaced by their joints' positions.
    fn resolve_joint_settings(&self, srdf: Option<&(String, String)>) -> Result<Vec<(String, f64)>> {
        let mut states = None;
        let mut positions = Vec::new();
        for setting in &self.joint_settings {
            match setting {
                JointSetting::Joint(name, value) => positions.push((name.clone(), *value)),
                JointSetting::GroupState(name) => {
                    let Some((text, origin)) = srdf else {
                        return Err(Error::GroupStateNotFound {
                            name: name.clone(),
                            origin: String::new(),
                            known: Vec::new(),
                        });
                    };
                    if states.is_none() {
                        states = Some(read_srdf_group_states(text, origin)?);
                    }
                    let states = states.as_deref().unwrap_or_default();
                    positions.extend(group_state_positions(states, name, origin)?);
                }
            }
        }
        Ok(positions)
    }
}
