//! A 3-D scene of named obstacles in the map frame, its file format, and its floor footprint as a
//! costmap.
//!
//! An [`Obstacle`] is a name and one or more [`Part`]s, each a [`Shape`] at a pose in the map
//! frame (the frame of the costmap: x, y on the floor, z up). The `add_*` methods make
//! one-part obstacles; [`Scene::add_obstacle`] takes several, as one MoveIt collision object with
//! several primitives is.
//!
//! # File format
//!
//! YAML after `moveit_msgs/CollisionObject`, so that a ROS user can write one from a message
//! dump, and read by [`Scene::from_file`]:
//!
//! ```yaml
//! frame_id: map                # optional (default map): the one frame every object is in
//! objects:
//!   - id: table                # the obstacle's name, unique
//!     pose:                    # optional: the object's pose, which the poses below are
//!       position: [2.0, 0.5, 0.0]  # relative to (default: identity)
//!       orientation: [0, 0, 0, 1]  # quaternion x, y, z, w
//!     primitives:
//!       - type: box            # box, sphere, cylinder or capsule (or 1, 2, 3: BOX, SPHERE, CYLINDER)
//!         dimensions: [1.2, 0.8, 0.05]
//!       - type: cylinder
//!         dimensions: [0.7, 0.03]    # [height, radius], MoveIt's order
//!     primitive_poses:         # one per primitive
//!       - position: [0.0, 0.0, 0.725]
//!         orientation: [0, 0, 0, 1]
//!       - position: {x: 0.55, y: 0.35, z: 0.35}          # the message's mapping form also works
//!         orientation: {x: 0, y: 0, z: 0, w: 1}
//!     meshes:
//!       - resource: package://my_world/meshes/shelf.stl  # or a path, relative to this file
//!         scale: [1, 1, 1]     # optional
//!         concave: auto        # optional: true, false or auto (the default; see below)
//!     mesh_poses: [{position: [0, 1, 0], orientation: [0, 0, 0, 1]}]
//! ```
//!
//! The mapping onto the message, and where it differs:
//! - `dimensions` follow `shape_msgs/SolidPrimitive`: box `[x, y, z]`, sphere `[radius]`, cylinder
//!   and cone `[height, radius]` (a cone's box centred on its frame, its tip up +z). `capsule` is
//!   not in the message; it takes `[height, radius]` like the cylinder, `height` being its
//!   cylindrical part. A cone is held as the convex hull of its tip and a 32-sided polygon around
//!   its base (never smaller than the cone).
//! - A mesh names a file (`resource`, as a URDF `<mesh filename>`: a path, `package://` or
//!   `file://`, see [`UriResolver`]) and a `scale`, or is given inline as `shape_msgs/Mesh` is
//!   (`vertices: [{x, y, z}, ...]` and `triangles: [{vertex_indices: [a, b, c]}, ...]`, or plain
//!   lists). An inline mesh is its convex hull; a file's mesh is its hull or, as its `concave`
//!   key asks ([`Concave`]: `true`, `false` or `auto`, the default), convex pieces that keep its
//!   concavity ([`crate::decompose`]); `auto` decomposes a closed mesh whose hull encloses more
//!   than [`crate::CONCAVE_AUTO_RATIO`] times its volume. [`Scene::to_file`] writes the key back
//!   where it is not `auto`.
//! - `operation` must be `ADD` (or 0) if present; `type`, `subframe_names` and `subframe_poses`
//!   are accepted and ignored; `planes` must be empty (a plane is unbounded). Any other key is an
//!   error.
//!
//! # PlanningScene files and frames
//!
//! A `moveit_msgs/PlanningScene` as MoveIt writes it (a document with `world`, `name`,
//! `robot_state`, `fixed_frame_transforms`, `is_diff`, ...) is read too: its
//! `world.collision_objects` are the objects; `fixed_frame_transforms` (`header.frame_id`, the
//! parent, `child_frame_id` and `transform: {translation, rotation}`) place frames in others;
//! `robot_state`, `allowed_collision_matrix`, `link_padding`, `link_scale`, `object_colors` and
//! `world.octomap` are accepted and not read.
//!
//! Each object is in its `header.frame_id` (default: the file's `frame_id`, else `map`). The
//! scene's frame is the file's `frame_id` (default `map`); with `frames`
//! ([`Scene::from_file_in_frames`]: each frame's name and its pose in the map frame) it is `map`,
//! and objects in a given frame are placed by its pose. An object in a frame that is neither the
//! scene's, nor given, nor reached from those through `fixed_frame_transforms`, is an error
//! naming the frame. A solve with a costmap refuses a scene in another frame than `map`
//! ([`Error::SceneFrame`]).
//!
//! # Limits
//!
//! - Every part's pose (the object's `pose` times the part's) must lie within
//!   [`MAX_COORDINATE`](crate::MAX_COORDINATE) (1e6 m) of the origin.
//! - Orientations are taken as written when their norm is within 4 ulps of 1 (so that a file
//!   [`Scene::to_file`] wrote reads back to the same bits), normalised if it is within 1e-3 of 1;
//!   all zeros means identity
//!   (as MoveIt reads it); anything else is an error.
//! - YAML anchors and aliases (`&a`, `*a`) are refused, since they allow a small file to expand
//!   exponentially, and so is nesting deeper than 64 levels.
//!
//! [`Scene::to_file_as`] with [`SceneFormat::Basepose`] writes the first format back, in the
//! scene's frame: one object per obstacle, primitives before meshes, cones and inline meshes as
//! they were given, `package://` resources as they were given and other mesh paths relative to
//! the written file's folder when beneath it (absolute otherwise).
//!
//! A PlanningScene's `name` is [`Scene::name`], and its `robot_state.joint_state` (`name`,
//! `position`) is [`Scene::robot_state`]: the robot's joint positions, for
//! [`crate::RobotBuilder::robot_state`]. A frame's transform to itself in
//! `fixed_frame_transforms` (MoveIt writes its planning frame's) makes that frame the file's.
//!
//! # MoveIt's .scene files
//!
//! The text RViz's Motion Planning panel exports and `PlanningScene::loadGeometryFromStream`
//! reads, read by [`Scene::from_file`] for a `.scene` path and [`Scene::from_scene_str`]:
//!
//! ```text
//! kitchen                 the scene's name (the whole first line)
//! * table                 an object: "*" and its id (the rest of the line)
//! 1 0.5 0                 the object's position x y z    } MoveIt >= 1.1 only
//! 0 0 0.707107 0.707107   and orientation qx qy qz qw    }
//! 1                       the number of shapes
//! box                     a shape's type: box, sphere, cylinder, cone, mesh
//! 1.2 0.8 0.05            box: x y z; sphere: radius; cylinder and cone: radius length;
//!                         mesh: vertex and triangle counts, then the vertices x y z and the
//!                         triangles' vertex indices
//! 0 0 0.725               the shape's pose in the object: x y z
//! 0 0 0 1                 and qx qy qz qw
//! 0.8 0.5 0.2 1           its colour r g b a (read, not kept)
//! 0                       the number of subframes; each a name and a pose (read, not kept)
//! .                       the end
//! ```
//!
//! Numbers are read as MoveIt reads them, one whitespace-separated token after another; whether
//! objects carry their pose and subframes (files of MoveIt before 1.1 have neither, and their
//! shape poses are in the planning frame) is decided as MoveIt decides it: by whether the line
//! after the first that starts with `*` holds more than one number. A `plane` (unbounded) is an
//! error naming the object; so is every token that does not follow the format, naming its line
//! and what was expected there, and a count larger than the rest of the text can hold (refused
//! before anything is read for it). The objects are in MoveIt's planning frame, which is the
//! scene's (`map`); frames cannot be given. Orientations follow the rule of the YAML formats.
//!
//! # Writing MoveIt's formats
//!
//! [`Scene::to_file`] writes a `moveit_msgs/PlanningScene` YAML for a `.yaml` path
//! ([`Scene::to_planning_scene_string`]): the scene's name and robot state, the scene frame's
//! transform to itself, and a diff (`is_diff: true`, so that loading it adds the objects and
//! keeps the rest of MoveIt's scene) of one `ADD` collision object per obstacle in the scene's
//! frame, its pose the identity and its parts' poses in `primitive_poses` (`type` 1 to 4) and
//! `mesh_poses`. The message has no mesh files: a mesh read from a file is written inline as its
//! convex hull (the obstacle basepose checks), an inline mesh as it was given. For a `.scene`
//! path it writes the text format above ([`Scene::to_scene_string`]) in MoveIt's newer variant,
//! colours `0 0 0 0` and no subframes. Numbers are written in the shortest form that reads back
//! to the same `f64` (in YAML with a point and a signed exponent, as YAML 1.1 readers need), so
//! that every format reads back to the same obstacles to the bit. A capsule, which neither
//! MoveIt format has, is [`Error::SceneFormatShape`].

mod costmap;
mod planning;
mod read;
mod state;
mod text;
mod write;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use nalgebra::Isometry3;

use crate::error::{Error, Result};
pub(crate) use crate::geometry::Given;
use crate::geometry::{Aabb, Concave, IntoPose, Shape, UriResolver};
pub use crate::geometry::{Obstacle, Part};

pub use costmap::{MAX_SCENE_COSTMAP_CELLS, SCENE_COSTMAP_MARGIN};

/// Named obstacles in the map frame.
///
/// ```
/// use basepose::Scene;
/// use nalgebra::Isometry3;
///
/// let mut scene = Scene::new();
/// scene.add_box("table", [1.2, 0.8, 0.05], Isometry3::translation(2.0, 0.0, 0.725))?;
/// scene.add_cylinder("bin", 0.2, 0.5, Isometry3::translation(0.0, 1.5, 0.25))?;
/// assert!(scene.add_sphere("table", 0.1, Isometry3::identity()).is_err()); // names are unique
///
/// let text = scene.to_yaml_string();
/// let back = Scene::from_yaml_str(&text, &basepose::UriResolver::new())?;
/// assert_eq!(back.len(), 2);
///
/// // The floor footprint of everything between 0 and 2 m high, 5 cm cells.
/// let map = scene.to_costmap(0.05, (0.0, 2.0))?;
/// assert!(!map.is_free(2.0, 0.0) && map.is_free(0.8, 0.0));
/// # Ok::<(), basepose::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    frame_id: String,
    /// The scene's name (a PlanningScene's `name`, a `.scene` file's first line).
    name: String,
    /// The robot's joint positions a PlanningScene gave (`robot_state.joint_state`), by name.
    robot_state: Vec<(String, f64)>,
    obstacles: Vec<Obstacle>,
    /// The index in `obstacles` of each name, so that adding many obstacles takes linear time.
    index: HashMap<String, usize>,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            frame_id: "map".to_string(),
            name: String::new(),
            robot_state: Vec::new(),
            obstacles: Vec::new(),
            index: HashMap::new(),
        }
    }
}

impl Scene {
    /// An empty scene in the frame `map`.
    pub fn new() -> Self {
        Scene::default()
    }

    /// The name of the frame every pose of the scene is in (`map` unless the file or
    /// [`Scene::set_frame_id`] said otherwise): the frame of the costmap and of the base poses
    /// the solver is given.
    pub fn frame_id(&self) -> &str {
        &self.frame_id
    }

    /// Renames the scene's frame (nothing moves: the poses are taken to be in it already).
    pub fn set_frame_id(&mut self, frame_id: &str) {
        self.frame_id = frame_id.to_string();
    }

    /// Adds an obstacle made of `parts` (shapes at poses in the map frame).
    ///
    /// # Errors
    /// [`Error::DuplicateObstacle`] when the name is taken; [`Error::InvalidObstacle`] (holding
    /// the cause) when `parts` is empty.
    pub fn add_obstacle(&mut self, name: &str, parts: Vec<Part>) -> Result<()> {
        if self.get(name).is_some() {
            return Err(Error::DuplicateObstacle {
                name: name.to_string(),
            });
        }
        if parts.is_empty() {
            return Err(Error::InvalidObstacle {
                obstacle: name.to_string(),
                source: Box::new(Error::Shape {
                    what: "parts",
                    expected: "at least one part".to_string(),
                    actual: "none".to_string(),
                }),
            });
        }
        self.index.insert(name.to_string(), self.obstacles.len());
        self.obstacles.push(Obstacle {
            name: name.to_string(),
            parts,
        });
        Ok(())
    }

    /// Adds a box of full side lengths `size` centred at `pose`.
    ///
    /// # Errors
    /// [`Error::DuplicateObstacle`]; [`Error::InvalidObstacle`] holding the size or pose error.
    pub fn add_box(&mut self, name: &str, size: [f64; 3], pose: impl IntoPose) -> Result<()> {
        self.add_shape(name, || Shape::cuboid(size), pose)
    }

    /// Adds a cylinder along the pose's z axis, of full length `length`.
    ///
    /// # Errors
    /// As [`Scene::add_box`].
    pub fn add_cylinder(&mut self, name: &str, radius: f64, length: f64, pose: impl IntoPose) -> Result<()> {
        self.add_shape(name, || Shape::cylinder(radius, length), pose)
    }

    /// Adds a sphere.
    ///
    /// # Errors
    /// As [`Scene::add_box`].
    pub fn add_sphere(&mut self, name: &str, radius: f64, pose: impl IntoPose) -> Result<()> {
        self.add_shape(name, || Shape::sphere(radius), pose)
    }

    /// Adds a capsule along the pose's z axis (`length` is its cylindrical part).
    ///
    /// # Errors
    /// As [`Scene::add_box`].
    pub fn add_capsule(&mut self, name: &str, radius: f64, length: f64, pose: impl IntoPose) -> Result<()> {
        self.add_shape(name, || Shape::capsule(radius, length), pose)
    }

    /// Adds the mesh file at `path` (scaled by `scale`), its frame at `pose`, as
    /// [`Concave::Auto`] asks (see [`Scene::add_mesh_concave`]).
    ///
    /// # Errors
    /// [`Error::DuplicateObstacle`]; [`Error::InvalidObstacle`] holding the error of reading the
    /// mesh ([`crate::convex_hull`]) or of the pose.
    pub fn add_mesh(
        &mut self,
        name: &str,
        path: impl AsRef<Path>,
        pose: impl IntoPose,
        scale: [f64; 3],
    ) -> Result<()> {
        self.add_mesh_concave(name, path, pose, scale, Concave::default())
    }

    /// Adds the mesh file at `path` (scaled by `scale`), its frame at `pose`, as `concave` asks:
    /// its convex hull, or one part per convex piece of its decomposition (see [`Concave`] and
    /// [`crate::decompose`]). Scene files take the same choice as a mesh's `concave` key.
    ///
    /// # Errors
    /// As [`Scene::add_mesh`], and those of [`crate::mesh_pieces`] (a mesh that cannot be
    /// decomposed within [`crate::MAX_PIECES`] pieces with `Concave::Always`).
    pub fn add_mesh_concave(
        &mut self,
        name: &str,
        path: impl AsRef<Path>,
        pose: impl IntoPose,
        scale: [f64; 3],
        concave: Concave,
    ) -> Result<()> {
        if self.get(name).is_some() {
            return Err(Error::DuplicateObstacle {
                name: name.to_string(),
            });
        }
        let parts = Part::mesh(path, scale, concave, pose).map_err(|e| obstacle_error(name, e))?;
        self.add_obstacle(name, parts)
    }

    fn add_shape(
        &mut self,
        name: &str,
        shape: impl FnOnce() -> Result<Shape>,
        pose: impl IntoPose,
    ) -> Result<()> {
        if self.get(name).is_some() {
            return Err(Error::DuplicateObstacle {
                name: name.to_string(),
            });
        }
        let part = shape()
            .and_then(|shape| Part::new(shape, pose))
            .map_err(|e| obstacle_error(name, e))?;
        self.add_obstacle(name, vec![part])
    }

    /// Removes the obstacle named `name` and returns it.
    pub fn remove(&mut self, name: &str) -> Option<Obstacle> {
        let index = self.index.remove(name)?;
        for later in self.index.values_mut().filter(|i| **i > index) {
            *later -= 1;
        }
        Some(self.obstacles.remove(index))
    }

    /// The obstacle named `name`.
    pub fn get(&self, name: &str) -> Option<&Obstacle> {
        self.index.get(name).map(|&i| &self.obstacles[i])
    }

    /// The obstacles, in the order they were added.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// Every part of every obstacle as (obstacle name, shape, pose in the scene's frame): what a
    /// collision check iterates over.
    ///
    /// ```
    /// use basepose::{contact_within, Scene, Shape};
    /// use nalgebra::Isometry3;
    ///
    /// let mut scene = Scene::new();
    /// scene.add_box("wall", [0.1, 4.0, 2.0], Isometry3::translation(1.0, 0.0, 1.0))?;
    /// scene.add_sphere("lamp", 0.2, Isometry3::translation(-3.0, 0.0, 1.5))?;
    /// let gripper = Shape::sphere(0.05)?;
    /// let at = Isometry3::translation(0.8, 0.0, 1.0);
    /// let mut near = Vec::new();
    /// for (name, shape, pose) in scene.shapes() {
    ///     if let Some(contact) = contact_within(&gripper, &at, shape, pose, 0.5)? {
    ///         near.push((name, contact.distance));
    ///     }
    /// }
    /// assert_eq!(near.len(), 1);
    /// assert_eq!(near[0].0, "wall");
    /// assert!((near[0].1 - 0.1).abs() < 1e-9); // 0.95 - 0.85
    /// # Ok::<(), basepose::Error>(())
    /// ```
    pub fn shapes(&self) -> impl Iterator<Item = (&str, &Shape, &Isometry3<f64>)> + '_ {
        self.obstacles
            .iter()
            .flat_map(|o| o.parts.iter().map(move |p| (o.name.as_str(), &p.shape, &p.pose)))
    }

    /// The number of obstacles.
    pub fn len(&self) -> usize {
        self.obstacles.len()
    }

    /// Whether the scene has no obstacles.
    pub fn is_empty(&self) -> bool {
        self.obstacles.is_empty()
    }

    /// The box around every obstacle, `None` for an empty scene.
    pub fn aabb(&self) -> Option<Aabb> {
        let mut boxes = self.obstacles.iter().map(Obstacle::aabb);
        let first = boxes.next()?;
        Some(boxes.fold(first, |a, b| a.merged(&b)))
    }

    /// Reads a scene file (see the module docs): MoveIt's `.scene` text format for a path
    /// ending in `.scene`, YAML (basepose's format or a `moveit_msgs/PlanningScene`) otherwise;
    /// relative mesh paths are taken from the file's folder, `package://` URIs from
    /// `ROS_PACKAGE_PATH` and `AMENT_PREFIX_PATH`.
    ///
    /// # Errors
    /// The errors of reading a file, [`Error::SceneFile`] for text that does not follow the
    /// format, and the errors of [`Scene::add_obstacle`] and [`Scene::add_mesh`].
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        Self::from_file_with(path, UriResolver::new())
    }

    /// Reads a scene file, resolving mesh URIs with `resolver` (its base folder replaced by the
    /// file's folder).
    ///
    /// # Errors
    /// As [`Scene::from_file`].
    pub fn from_file_with(path: impl AsRef<Path>, resolver: UriResolver) -> Result<Self> {
        Self::from_file_in_frames(path, resolver, &[])
    }

    /// [`Scene::from_file_with`], placing the objects given in other frames by `frames`: each
    /// a frame's name and its pose in the map frame (see "Frames" in the module docs). With
    /// `frames`, the scene is in the map frame.
    ///
    /// # Errors
    /// As [`Scene::from_file`]; [`Error::SceneFile`] for an object in a frame that is neither
    /// the scene's nor in `frames` or the file's `fixed_frame_transforms`, and for `frames`
    /// given with a `.scene` file (which names no frames).
    pub fn from_file_in_frames(
        path: impl AsRef<Path>,
        resolver: UriResolver,
        frames: &[(String, Isometry3<f64>)],
    ) -> Result<Self> {
        let path = path.as_ref();
        let text = crate::file::read_text(path, crate::file::MAX_YAML_BYTES)?;
        if SceneFormat::of_path(path) == SceneFormat::SceneText {
            return text::read_in_frames(&text, &path.display().to_string(), frames);
        }
        let folder = path.parent().map_or_else(PathBuf::new, Path::to_path_buf);
        read::read(
            &text,
            &path.display().to_string(),
            &resolver.with_base_dir(folder),
            frames,
        )
    }

    /// Reads a scene from YAML text; mesh URIs are resolved with `resolver` (relative paths
    /// against its base folder).
    ///
    /// # Errors
    /// As [`Scene::from_file`], the origin in messages being `<string>`.
    pub fn from_yaml_str(text: &str, resolver: &UriResolver) -> Result<Self> {
        read::read(text, "<string>", resolver, &[])
    }

    /// [`Scene::from_yaml_str`] with `frames`, as [`Scene::from_file_in_frames`].
    ///
    /// # Errors
    /// As [`Scene::from_file_in_frames`].
    pub fn from_yaml_str_in_frames(
        text: &str,
        resolver: &UriResolver,
        frames: &[(String, Isometry3<f64>)],
    ) -> Result<Self> {
        read::read(text, "<string>", resolver, frames)
    }

    /// Reads a scene in MoveIt's `.scene` text format (see "MoveIt's .scene files" in the
    /// module docs).
    ///
    /// # Errors
    /// [`Error::SceneFile`] naming the line for text that does not follow the format, and the
    /// errors of [`Scene::add_obstacle`].
    pub fn from_scene_str(text: &str) -> Result<Self> {
        text::read_in_frames(text, "<string>", &[])
    }

    /// The scene as YAML in basepose's own format (the first of the module docs), mesh paths
    /// absolute (or as the `package://` URIs they were read from).
    pub fn to_yaml_string(&self) -> String {
        write::write(self, None)
    }

    /// The scene as a `moveit_msgs/PlanningScene` YAML document (see "Writing MoveIt's
    /// formats" in the module docs).
    ///
    /// # Errors
    /// [`Error::SceneFormatShape`] for a capsule, which the message cannot hold.
    pub fn to_planning_scene_string(&self) -> Result<String> {
        planning::write(self)
    }

    /// The scene in MoveIt's `.scene` text format.
    ///
    /// # Errors
    /// [`Error::SceneFormatShape`] for a capsule, which the format cannot hold.
    pub fn to_scene_string(&self) -> Result<String> {
        text::write(self)
    }

    /// Writes the scene to `path` in the format its name asks for ([`SceneFormat::of_path`]):
    /// MoveIt's `.scene` text for `.scene`, a `moveit_msgs/PlanningScene` YAML otherwise.
    ///
    /// # Errors
    /// [`Error::Write`] when the file cannot be written; [`Error::SceneFormatShape`] for a
    /// shape the format cannot hold.
    pub fn to_file(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        self.to_file_as(path, SceneFormat::of_path(path))
    }

    /// Writes the scene to `path` in `format`; in [`SceneFormat::Basepose`], mesh paths are
    /// relative to the file's folder when beneath it.
    ///
    /// # Errors
    /// As [`Scene::to_file`].
    pub fn to_file_as(&self, path: impl AsRef<Path>, format: SceneFormat) -> Result<()> {
        let path = path.as_ref();
        let text = match format {
            SceneFormat::PlanningScene => self.to_planning_scene_string()?,
            SceneFormat::SceneText => self.to_scene_string()?,
            SceneFormat::Basepose => {
                let folder = path.parent().filter(|p| !p.as_os_str().is_empty());
                let folder = match folder {
                    Some(f) => std::fs::canonicalize(f).ok(),
                    None => std::env::current_dir().ok(),
                };
                write::write(self, folder.as_deref())
            }
        };
        std::fs::write(path, text).map_err(|source| Error::Write {
            path: path.to_path_buf(),
            source,
        })
    }
}

/// The file formats a scene is written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum SceneFormat {
    /// A `moveit_msgs/PlanningScene` YAML document, which MoveIt loads.
    PlanningScene,
    /// MoveIt's `.scene` text format (RViz's Motion Planning panel exports and imports it).
    SceneText,
    /// basepose's own YAML format (the first of the module docs): it keeps capsules, mesh files
    /// by path or `package://` URI, and the scene's frame.
    Basepose,
}

impl SceneFormat {
    /// The format a file name asks for: [`SceneFormat::SceneText`] for a `.scene` extension (in
    /// any case), [`SceneFormat::PlanningScene`] otherwise.
    pub fn of_path(path: &Path) -> SceneFormat {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("scene") => SceneFormat::SceneText,
            _ => SceneFormat::PlanningScene,
        }
    }
}

/// `error` about the obstacle `name`.
/// A mesh's `concave` key: `true`, `false` or `auto` (a YAML boolean or string).
pub(crate) fn concave_key(value: &yaml_rust2::Yaml) -> std::result::Result<Concave, String> {
    match value {
        yaml_rust2::Yaml::Boolean(true) => Ok(Concave::Always),
        yaml_rust2::Yaml::Boolean(false) => Ok(Concave::Never),
        yaml_rust2::Yaml::String(s) if s == "auto" => Ok(Concave::Auto),
        other => Err(format!("must be true, false or auto, got {other:?}")),
    }
}

pub(crate) fn obstacle_error(name: &str, error: Error) -> Error {
    Error::InvalidObstacle {
        obstacle: name.to_string(),
        source: Box::new(error),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix4;

    #[test]
    fn obstacles_are_named_uniquely_and_checked() {
        let mut scene = Scene::new();
        scene
            .add_box("a", [1.0, 1.0, 1.0], Isometry3::identity())
            .unwrap();
        let err = scene.add_sphere("a", 1.0, Isometry3::identity()).unwrap_err();
        assert!(matches!(err, Error::DuplicateObstacle { ref name } if name == "a"));
        let err = scene
            .add_box("b", [1.0, -1.0, 1.0], Isometry3::identity())
            .unwrap_err();
        assert!(
            err.to_string().starts_with("obstacle \"b\": box size y is -1"),
            "{err}"
        );
        let err = scene.add_sphere("c", 0.5, Matrix4::new_scaling(2.0)).unwrap_err();
        assert!(
            err.to_string().contains("\"c\"") && err.to_string().contains("not a valid pose"),
            "{err}"
        );
        let err = scene
            .add_mesh("d", "/nonexistent/d.stl", Isometry3::identity(), [1.0; 3])
            .unwrap_err();
        assert!(
            matches!(&err, Error::InvalidObstacle { source, .. } if matches!(**source, Error::Io { .. }))
        );
        assert!(scene.add_obstacle("e", vec![]).is_err());
        let rows = [
            [1.0, 0.0, 0.0, 3.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ];
        scene.add_capsule("f", 0.1, 0.5, rows).unwrap();
        assert_eq!(scene.len(), 2);
        assert_eq!(scene.get("f").unwrap().parts()[0].pose().translation.x, 3.0);
        let names: Vec<&str> = scene.shapes().map(|(n, _, _)| n).collect();
        assert_eq!(names, ["a", "f"]);
        assert!(scene.remove("a").is_some() && scene.remove("a").is_none());
        assert_eq!(scene.aabb().unwrap().max.x, 3.1);
    }
}
