//! The one error type of basepose.
//!
//! Every fallible function returns [`Result`]. Each variant carries the value that was wrong (the
//! file, link, joint, shape or number), so that a message can be acted on without a debugger, and
//! so that the Python bindings can map each variant onto its own exception class.

use std::path::PathBuf;

/// Alias for `std::result::Result<T, basepose::Error>`.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in basepose.
///
/// The enum is `#[non_exhaustive]`: new variants are added as the library grows, so a `match` on
/// it needs a wildcard arm.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file that was asked for.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },

    /// A file could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file that was to be written.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },

    /// A path names something that is not a regular file (a directory, a FIFO, a device).
    #[error("cannot read {path}: it is {kind}, not a regular file")]
    NotAFile {
        /// The path that was given.
        path: PathBuf,
        /// What it is instead (`a directory`, `a FIFO (named pipe)`, ...).
        kind: &'static str,
    },

    /// A file holds more bytes than basepose reads from a file of its kind.
    #[error("cannot read {path}: it is {size} bytes, larger than {limit} bytes, the most basepose reads from such a file")]
    FileTooLarge {
        /// The file.
        path: PathBuf,
        /// The file's size in bytes (at least this, for a file still growing).
        size: u64,
        /// The cap, in bytes.
        limit: u64,
    },

    /// The URDF text is not well-formed XML or not a valid URDF document.
    #[error("malformed URDF ({origin}): {message}")]
    UrdfParse {
        /// Where the text came from: a file path, or `<string>`.
        origin: String,
        /// The parser's message.
        message: String,
    },

    /// The URDF's joints do not form one tree (several roots, a cycle, a link with two parents,
    /// or a joint naming a link that does not exist).
    #[error("URDF is not a tree: {message}")]
    UrdfTree {
        /// What is wrong with the tree, naming the links and joints involved.
        message: String,
    },

    /// Two links, or two joints, of a URDF have the same name.
    #[error("the URDF has two {kind}s named {name:?}; names must be unique")]
    DuplicateName {
        /// `"link"` or `"joint"`.
        kind: &'static str,
        /// The repeated name.
        name: String,
    },

    /// A revolute or prismatic joint without `<limit>`, which the URDF specification requires.
    #[error("joint {joint:?} is {kind} but has no <limit lower=.. upper=..>; the URDF specification requires one for revolute and prismatic joints")]
    MissingJointLimit {
        /// The joint's name.
        joint: String,
        /// Its type.
        kind: String,
    },

    /// The URDF has no link of the requested name.
    #[error("no link named {link:?} in the URDF; nearest link names: {}", nearest.join(", "))]
    LinkNotFound {
        /// The name that was asked for.
        link: String,
        /// The link names closest to it (by edit distance), best first.
        nearest: Vec<String>,
    },

    /// A joint on the chain has a type that basepose cannot put in a serial chain.
    #[error("joint {joint:?} on the chain to the tip is {kind}, which basepose does not support on a chain (use the planar base instead)")]
    UnsupportedJoint {
        /// The joint's name.
        joint: String,
        /// Its URDF type (`floating`, `planar`, `spherical`).
        kind: String,
    },

    /// A joint's lower limit is above its upper limit, or a limit is NaN.
    #[error("joint {joint:?} has invalid {which} limits: lower {} > upper {}", Num(*.lower), Num(*.upper))]
    InvalidLimits {
        /// The joint's name.
        joint: String,
        /// `"hard"` for `<limit>`, `"soft"` for `<safety_controller>`.
        which: &'static str,
        /// The lower limit as given.
        lower: f64,
        /// The upper limit as given.
        upper: f64,
    },

    /// A movable joint's axis is zero or not finite.
    #[error("joint {joint:?} has axis {axis:?}, which cannot be normalised")]
    InvalidAxis {
        /// The joint's name.
        joint: String,
        /// The axis as written in the URDF.
        axis: [f64; 3],
    },

    /// A number in the URDF (an origin, a mimic multiplier) is NaN or infinite.
    #[error("joint {joint:?} has a non-finite {field}: {}", Num(*.value))]
    NonFiniteUrdfValue {
        /// The joint's name.
        joint: String,
        /// Which field (`origin xyz`, `origin rpy`, `mimic multiplier`, ...).
        field: &'static str,
        /// The offending value.
        value: f64,
    },

    /// A mimic joint on the chain follows a joint that is not a movable, non-mimic joint of the
    /// same chain, so its position cannot be derived from the chain's DoFs.
    #[error("mimic joint {joint:?} on the chain follows {master:?}, which is not a movable joint of the chain root -> tip")]
    UnsupportedMimic {
        /// The mimic joint.
        joint: String,
        /// The joint it follows.
        master: String,
    },

    /// The chain from the root to the tip has no degree of freedom.
    #[error("the chain from {root:?} to {tip:?} has no movable joint and the base is fixed")]
    EmptyChain {
        /// The URDF root link.
        root: String,
        /// The requested tip link.
        tip: String,
    },

    /// An input vector or matrix has the wrong length or shape.
    #[error("{what} has the wrong shape: expected {expected}, got {actual}")]
    Shape {
        /// What the input is (`q`, `target`, ...).
        what: &'static str,
        /// The expected shape, e.g. `(11,)`.
        expected: String,
        /// The shape that was given.
        actual: String,
    },

    /// An input contains NaN or an infinity.
    #[error("{what}[{index}] is {}, but must be finite", Num(*.value))]
    NonFinite {
        /// What the input is (`q`, `target`, ...).
        what: &'static str,
        /// The flat index of the first bad element.
        index: usize,
        /// The bad element.
        value: f64,
    },

    /// An input number is outside the range it must lie in.
    #[error("{what} is {}, but {requirement}", Num(*.value))]
    InvalidValue {
        /// What the number is (`base box x`, ...).
        what: String,
        /// The offending value.
        value: f64,
        /// What it must satisfy, e.g. `must be positive`.
        requirement: String,
    },

    /// A name is not one of the accepted ones.
    #[error("{what} {name:?} is not one of: {}", valid.join(", "))]
    InvalidName {
        /// What the name is for (`free axis`, ...).
        what: &'static str,
        /// The name that was given.
        name: String,
        /// The accepted names.
        valid: Vec<String>,
    },

    /// A pose that is not a finite rigid transform: a 4x4 matrix whose rotation is not
    /// orthonormal with determinant +1, whose last row is not 0 0 0 1, with NaN or infinity; or a
    /// quaternion that is not a unit one.
    #[error("{what} is not a valid pose: {message}")]
    InvalidPose {
        /// What the pose is (`target`, `targets[3]`, an obstacle's pose).
        what: String,
        /// What is wrong with it, naming the entry.
        message: String,
    },

    /// A target pose cannot be used.
    #[error("invalid target: {message}")]
    InvalidTarget {
        /// What is wrong with it.
        message: String,
    },

    /// A robot with a fixed base where a planar one is needed.
    #[error("robot {robot:?} has a fixed base; {what} searches the base pose of a planar-base robot")]
    FixedBaseRobot {
        /// The robot's name.
        robot: String,
        /// What needs the planar base.
        what: &'static str,
    },

    /// A solve or batch stopped because its [`Interrupt`](crate::Interrupt) asked it to.
    #[error("interrupted")]
    Interrupted,

    /// The base starts where the base region (costmap) does not allow it.
    #[error("the base starts at ({}, {}), which is not free on the costmap; pass a free start or ask the solver to move it out first", Num(*.x), Num(*.y))]
    StartInObstacle {
        /// The start's x.
        x: f64,
        /// The start's y.
        y: f64,
    },

    /// No free base position was found near the start to move the base out of an obstacle.
    #[error("no free base position within {} m of ({}, {})", Num(*.radius), Num(*.x), Num(*.y))]
    NoFreeSpace {
        /// The start's x.
        x: f64,
        /// The start's y.
        y: f64,
        /// How far the search went.
        radius: f64,
    },

    /// A collision shape has a size that is negative, not finite or larger than
    /// [`MAX_SHAPE_SIZE`](crate::MAX_SHAPE_SIZE), or an origin that is not finite or farther than
    /// [`MAX_COORDINATE`](crate::MAX_COORDINATE) from its link's frame.
    #[error("link {link:?} has a collision {field} of {}, but it must be {}", Num(*.value), if *.field == "origin" { "finite and within 1e6 m of the link's frame" } else { "finite, >= 0 and at most 1e6 m" })]
    InvalidCollisionShape {
        /// The link the shape belongs to.
        link: String,
        /// Which number (`box size`, `cylinder radius`, `origin`, ...).
        field: &'static str,
        /// The offending value.
        value: f64,
    },

    /// The base has no collision shape (below the height asked for) to take a footprint from.
    #[error("link {link:?} and the links fixed to it have no collision shape{} to take a footprint from; give the footprint as a polygon or radius", match .max_height { Some(h) => format!(" below {} m", Num(*h)), None => String::new() })]
    NoBaseGeometry {
        /// The URDF root link.
        link: String,
        /// The height the shapes were cut at, if any.
        max_height: Option<f64>,
    },

    /// The base has collision meshes, but the robot was built without its collision model, so
    /// a footprint from its primitives alone would be too small.
    #[error("link {link:?} and the links fixed to it have collision meshes ({}) that were not read (the robot has no collision model), so the footprint cannot be had; load the robot with its collision model (package folders for its meshes), or give the footprint as a polygon or radius", meshes.join(", "))]
    BaseMeshesNotRead {
        /// The URDF root link.
        link: String,
        /// The mesh URIs.
        meshes: Vec<String>,
    },

    // --- The collision model. ---
    /// A robot without a collision model was asked a collision query.
    #[error("robot {robot:?} has no collision model: its URDF has no <collision> element, or it was loaded without one")]
    NoCollisionModel {
        /// The robot's name.
        robot: String,
    },

    /// A collision mesh of a link that cannot be found or read: wraps the mesh's error (which
    /// names the file, or every place it was looked for).
    #[error("link {link:?}: collision mesh {uri:?}: {source}")]
    LinkMesh {
        /// The link.
        link: String,
        /// The URI as the URDF writes it.
        uri: String,
        /// What went wrong.
        #[source]
        source: Box<Error>,
    },

    /// A joint position names no joint of the URDF.
    #[error("no joint named {joint:?} in the URDF; nearest joint names: {}", nearest.join(", "))]
    JointNotFound {
        /// The name that was given.
        joint: String,
        /// The joint names closest to it (by edit distance), best first.
        nearest: Vec<String>,
    },

    /// A position given for a joint that cannot take it: a joint of the chain (its position is
    /// part of q), a fixed, mimic or multi-DoF joint, or a value outside the limits.
    #[error("joint {joint:?} cannot be set to {}: {message}", Num(*.value))]
    InvalidJointPosition {
        /// The joint.
        joint: String,
        /// The value given.
        value: f64,
        /// Why not.
        message: String,
    },

    /// A joint off the chain mimics a joint that cannot be followed (missing, or on the chain),
    /// its position overflows, or mimic joints form a cycle whose positions never agree.
    #[error("joint {joint:?} mimics {master:?}: {message}")]
    OffChainMimic {
        /// The mimic joint.
        joint: String,
        /// The joint it follows.
        master: String,
        /// What is wrong.
        message: String,
    },

    /// A scene in another frame than the costmap's (`map`) given to one solve: its poses would
    /// be taken as map poses.
    #[error("the scene is in frame {frame:?}, but the costmap (and the base pose) is in \"map\"; place its objects in the map frame when reading it (frames={{{frame:?}: pose of {frame} in map}})")]
    SceneFrame {
        /// The scene's frame.
        frame: String,
    },

    /// The positions given to joints off the chain put two links of one body into each other
    /// that do not overlap at the model's default positions: every configuration would be in
    /// collision, and the pair is not dropped silently.
    #[error("joint_positions ({joints}) put links {a:?} and {b:?} {} m into each other, which do not overlap at the joints' default positions; both stay on one body, so every configuration would be in self-collision: move those joints elsewhere, or disable the pair in an SRDF", Num(*depth))]
    OffChainOverlap {
        /// One link.
        a: String,
        /// The other.
        b: String,
        /// How deep their shapes overlap (m).
        depth: f64,
        /// The joints given positions.
        joints: String,
    },

    /// An SRDF that is not XML basepose reads.
    #[error("malformed SRDF ({origin}): {message}")]
    SrdfParse {
        /// Where the text came from: a file path, or `<string>`.
        origin: String,
        /// What is wrong, with the line.
        message: String,
    },

    /// An SRDF none of whose `<disable_collisions>` pairs names a link of the URDF: another
    /// robot's.
    #[error("the SRDF ({origin}) disables {pairs} pair(s), none naming a link of robot {robot:?} (it names {example:?}, ...): it is another robot's SRDF")]
    SrdfMismatch {
        /// Where the SRDF came from: a file path, or `<string>`.
        origin: String,
        /// The URDF's robot name.
        robot: String,
        /// How many pairs it disables.
        pairs: usize,
        /// One link it names.
        example: String,
    },

    // --- Costmaps, ROS map files, footprints and the initial base pose. ---
    /// A costmap grid with no cells.
    #[error("the costmap is empty: {width} x {height} cells")]
    EmptyCostmap {
        /// Cells per row.
        width: usize,
        /// Rows.
        height: usize,
    },

    /// A costmap grid with more cells than basepose accepts.
    #[error("the costmap is {width} x {height} cells, more than the {limit} basepose accepts")]
    CostmapTooLarge {
        /// Cells per row.
        width: usize,
        /// Rows.
        height: usize,
        /// The most cells accepted.
        limit: usize,
    },

    /// A costmap made from a scene would have more cells than
    /// [`MAX_SCENE_COSTMAP_CELLS`](crate::MAX_SCENE_COSTMAP_CELLS): its resolution is too fine
    /// for its extent.
    #[error("a costmap of resolution {} m over [{}] would have {} x {} cells, more than the {limit} basepose makes from a scene", Num(*.resolution), .extent.map(|v| Num(v).to_string()).join(", "), Num(*.width), Num(*.height))]
    SceneCostmapTooLarge {
        /// The resolution asked for (m/cell).
        resolution: f64,
        /// The extent `[xmin, xmax, ymin, ymax]` (m).
        extent: [f64; 4],
        /// Cells per row (may be infinite).
        width: f64,
        /// Rows (may be infinite).
        height: f64,
        /// The most cells made.
        limit: usize,
    },

    /// Memory for a large buffer could not be had.
    #[error("out of memory: {what} needs {bytes} bytes")]
    OutOfMemory {
        /// What the memory was for.
        what: &'static str,
        /// How much was asked for.
        bytes: usize,
    },

    /// A costmap resolution that is zero, negative, not finite or absurdly large.
    #[error("costmap resolution is {} m/cell, but must be positive and at most 1000", Num(*.resolution))]
    InvalidResolution {
        /// The resolution as given.
        resolution: f64,
    },

    /// A costmap origin with NaN or an infinity, or farther than 1e6 m from the world origin.
    #[error("costmap origin is [{}, {}], but must be finite and within 1e6 m of the world origin", Num(.origin[0]), Num(.origin[1]))]
    NonFiniteOrigin {
        /// The origin (x, y) as given.
        origin: [f64; 2],
    },

    /// Occupancy data whose length is not width * height.
    #[error("costmap data has {actual} values, but a {width} x {height} grid needs {expected}")]
    CostmapDataLength {
        /// width * height.
        expected: usize,
        /// The number of values given.
        actual: usize,
        /// Cells per row.
        width: usize,
        /// Rows.
        height: usize,
    },

    /// An occupancy value outside -1..=100.
    #[error("costmap data[{index}] is {value}, but occupancy must be -1 (unknown) or 0..=100")]
    OccupancyOutOfRange {
        /// The flat (OccupancyGrid) index of the first bad value.
        index: usize,
        /// The bad value.
        value: i64,
    },

    /// A ROS map YAML file that is not valid YAML, or not a mapping.
    #[error("malformed map YAML {path}: {message}")]
    MapYaml {
        /// The YAML file.
        path: PathBuf,
        /// What the parser said.
        message: String,
    },

    /// A ROS map YAML file without a required key.
    #[error("map YAML {path} has no {key:?} key")]
    MapKeyMissing {
        /// The YAML file.
        path: PathBuf,
        /// The missing key.
        key: &'static str,
    },

    /// A ROS map YAML key whose value has the wrong type or an invalid value.
    #[error("map YAML {path}: {key:?} {message}")]
    MapKeyInvalid {
        /// The YAML file.
        path: PathBuf,
        /// The key.
        key: &'static str,
        /// What is wrong with its value, quoting it.
        message: String,
    },

    /// A ROS map `mode` that map_server does not know.
    #[error("map YAML {path}: unsupported mode {mode:?}; valid modes: trinary, scale, raw")]
    UnsupportedMapMode {
        /// The YAML file.
        path: PathBuf,
        /// The mode as written.
        mode: String,
    },

    /// A ROS map whose origin is rotated; basepose's costmap is axis-aligned with the map frame.
    #[error("map YAML {path}: origin yaw is {} rad; basepose only supports maps with origin yaw 0", Num(*.yaw))]
    RotatedMapOrigin {
        /// The YAML file.
        path: PathBuf,
        /// The yaw as written.
        yaw: f64,
    },

    /// A map image that is not a PGM (P2/P5) or PNG basepose can decode, or is truncated.
    #[error("malformed map image {path}: {message}")]
    MapImage {
        /// The image file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },

    /// A footprint polygon with fewer than 3 vertices.
    #[error("a footprint polygon needs at least 3 points, got {count}")]
    FootprintTooFewPoints {
        /// The number of points given.
        count: usize,
    },

    /// A footprint polygon vertex with NaN or an infinity.
    #[error("footprint point {index} is [{}, {}], but must be finite", Num(.point[0]), Num(.point[1]))]
    NonFiniteFootprintPoint {
        /// The vertex index.
        index: usize,
        /// The vertex.
        point: [f64; 2],
    },

    /// A footprint polygon whose points are (nearly) collinear, so it encloses no area.
    #[error("the footprint polygon {points:?} is degenerate: its points are collinear")]
    DegenerateFootprint {
        /// The points given.
        points: Vec<[f64; 2]>,
    },

    /// No sample on the circles around the object is free on the costmap.
    #[error("no free initial base pose around the object at ({}, {}){}: all {samples} samples on each circle of radius {} m are in (inflated) obstacles or outside the map", Num(.object[0]), Num(.object[1]), if *.outside_map { ", which is outside the map" } else { "" }, .radii.iter().map(|r| format!("{:.3}", r)).collect::<Vec<_>>().join(", "))]
    NoFreeInitialPose {
        /// The object position (x, y).
        object: [f64; 2],
        /// The radii of the circles tried, sqrt(x_offset^2 + y_offset^2) and its multiples.
        radii: Vec<f64>,
        /// How many samples each circle had.
        samples: usize,
        /// Whether the object itself lies outside the map.
        outside_map: bool,
    },

    /// No sample on the circles around the object is both free and connected to the robot's
    /// position (see [`ReachableSpace`](crate::ReachableSpace)).
    #[error("no initial base pose around the object at ({}, {}) is free and reachable by driving from ({}, {}): the samples on each circle of radius {} m are in (inflated) obstacles, outside the map, or in free space not connected to that position", Num(.object[0]), Num(.object[1]), Num(.from[0]), Num(.from[1]), .radii.iter().map(|r| format!("{:.3}", r)).collect::<Vec<_>>().join(", "))]
    NoReachableInitialPose {
        /// The object position (x, y).
        object: [f64; 2],
        /// The radii of the circles tried.
        radii: Vec<f64>,
        /// The robot's position the base must be reachable from.
        from: [f64; 2],
    },

    /// A position where the robot must stand (its current base position) is not free on the
    /// costmap.
    #[error("{what} ({}, {}) is not free on the costmap: the robot's base cannot stand there (in an inflated obstacle or outside the map)", Num(*.x), Num(*.y))]
    NotFree {
        /// What the position is (`reachable_from`, `current_base`).
        what: &'static str,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
    },

    /// An argument that needs another one that was not given.
    #[error("{what} needs {needs}")]
    MissingInput {
        /// The argument given (`reachable_from`, `rank travel`).
        what: &'static str,
        /// What it needs (`a costmap`, `current_base`).
        needs: &'static str,
    },

    /// Robots that cannot share one base in a solve (see [`SharedBase`](crate::SharedBase)).
    #[error("robots[{index}] cannot share a base with robots[0]: {reason}")]
    IncompatibleRobots {
        /// The index of the robot that does not fit.
        index: usize,
        /// Why, naming the link or joint.
        reason: String,
    },

    // --- Meshes, shapes and scenes. ---
    /// A mesh file whose name ends in an extension basepose does not read.
    #[error("cannot read mesh {path}: unsupported format {extension:?}; basepose reads .stl, .dae (COLLADA) and .obj")]
    UnsupportedMeshFormat {
        /// The mesh file.
        path: PathBuf,
        /// Its extension as written (empty when it has none).
        extension: String,
    },

    /// A mesh file that cannot be read as its format: truncated, a number that is not finite, an
    /// index out of range, no triangles.
    #[error("malformed mesh {path}: {message}")]
    MeshParse {
        /// The mesh file (or the label given for bytes read from elsewhere).
        path: PathBuf,
        /// What is wrong, naming the element, line or byte offset.
        message: String,
    },

    /// A mesh whose vertices all coincide or lie on one line or plane, so that it encloses no
    /// volume and has no solid convex hull.
    #[error("mesh {path} is degenerate: {message}; a collision mesh must enclose a volume")]
    DegenerateMesh {
        /// The mesh file.
        path: PathBuf,
        /// How it is degenerate, with the sizes measured.
        message: String,
    },

    /// A mesh URI or path that names no existing file in any of the places it may be in.
    #[error("mesh {uri:?} not found; {}", tried_list(tried))]
    MeshNotFound {
        /// The URI or path as written.
        uri: String,
        /// Every path that was tried, in order.
        tried: Vec<PathBuf>,
    },

    /// A mesh URI that cannot be resolved at all: an unsupported scheme, or `package://` without
    /// a package name.
    #[error("cannot resolve mesh URI {uri:?}: {message}")]
    InvalidUri {
        /// The URI as written.
        uri: String,
        /// What is wrong with it.
        message: String,
    },

    /// A scene already holds an obstacle of this name.
    #[error("the scene already has an obstacle named {name:?}; obstacle names must be unique")]
    DuplicateObstacle {
        /// The repeated name.
        name: String,
    },

    /// An obstacle of a scene cannot be made: wraps the error of its shape, pose or mesh.
    #[error("obstacle {obstacle:?}: {source}")]
    InvalidObstacle {
        /// The obstacle's name.
        obstacle: String,
        /// What is wrong with it.
        #[source]
        source: Box<Error>,
    },

    /// A scene file (or string) that is not YAML basepose accepts, or does not follow the scene
    /// format.
    #[error("malformed scene {origin}: {message}")]
    SceneFile {
        /// Where the text came from: a file path, or `<string>`.
        origin: String,
        /// What is wrong, naming the object and key.
        message: String,
    },

    /// A `<group_state>` name given as joint positions that the SRDF does not have (or no SRDF
    /// was given).
    #[error("no SRDF group_state named {name:?} ({}); give its name or group/name", if .origin.is_empty() { "no SRDF was given: pass srdf=".to_string() } else if .known.is_empty() { format!("the SRDF {} has none", .origin) } else { format!("the SRDF {} has {}", .origin, .known.join(", ")) })]
    GroupStateNotFound {
        /// The name asked for.
        name: String,
        /// The SRDF's origin (a path, or `<string>`); empty when no SRDF was given.
        origin: String,
        /// The SRDF's group states, as `group/name`.
        known: Vec<String>,
    },

    /// A scene written in a file format that has no way to hold one of its obstacles' shapes
    /// (a capsule in a MoveIt file: neither `shape_msgs/SolidPrimitive` nor the `.scene` text
    /// format has one).
    #[error("obstacle {obstacle:?} has a {shape}, which a {format} cannot hold; write the scene in basepose's own format (Scene::to_file_as with SceneFormat::Basepose, format=\"basepose\" in Python)")]
    SceneFormatShape {
        /// The obstacle's name.
        obstacle: String,
        /// The shape's kind.
        shape: &'static str,
        /// The file format.
        format: &'static str,
    },

    /// A scene without obstacles, asked for something that needs at least one.
    #[error("the scene has no obstacles, so {what} has no extent; give the extent instead")]
    EmptyScene {
        /// What was asked for.
        what: &'static str,
    },

    /// A distance or contact query that parry cannot answer for this pair of shapes.
    #[error("no {query} between a {a} and a {b}: {message}")]
    GeometryQuery {
        /// The query (`contact`, `intersection test`).
        query: &'static str,
        /// The first shape's kind.
        a: &'static str,
        /// The second shape's kind.
        b: &'static str,
        /// Why it failed.
        message: &'static str,
    },
}

/// What kind of failure an [`Error`] is ([`Error::kind`]), for callers that sort errors: the
/// Python bindings raise one exception class per kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// A value, array, pose, name, option or file content given to a function is not valid.
    Input,
    /// The robot's description (URDF, SRDF, its collision model) cannot be used.
    Urdf,
    /// A link the caller named is not in the URDF.
    LinkNotFound,
    /// A file cannot be found or read.
    FileRead,
    /// A file cannot be written.
    FileWrite,
    /// A solve's start has its base where it may not be, and cannot be moved out.
    StartPose,
    /// A costmap cannot be built or used as asked.
    Costmap,
    /// A map_server map (its YAML or image) is not valid.
    MapFile,
    /// The input asks for more memory than basepose allocates.
    OutOfMemory,
    /// No base pose around the object is free (or reachable) to start from.
    NoFreePose,
    /// The caller's [`Interrupt`](crate::Interrupt) stopped the work.
    Interrupted,
    /// A geometric query failed on shapes basepose accepted: a bug.
    Internal,
}

impl Error {
    /// What kind of failure this is.
    pub fn kind(&self) -> ErrorKind {
        use ErrorKind as K;
        match self {
            Error::Io { .. } | Error::NotAFile { .. } | Error::FileTooLarge { .. } => K::FileRead,
            Error::LinkMesh { .. } | Error::MeshNotFound { .. } => K::FileRead,
            Error::Write { .. } => K::FileWrite,
            Error::LinkNotFound { .. } => K::LinkNotFound,
            Error::UrdfParse { .. }
            | Error::UrdfTree { .. }
            | Error::DuplicateName { .. }
            | Error::MissingJointLimit { .. }
            | Error::UnsupportedJoint { .. }
            | Error::InvalidLimits { .. }
            | Error::InvalidAxis { .. }
            | Error::NonFiniteUrdfValue { .. }
            | Error::UnsupportedMimic { .. }
            | Error::EmptyChain { .. }
            | Error::NoBaseGeometry { .. }
            | Error::BaseMeshesNotRead { .. }
            | Error::InvalidCollisionShape { .. }
            | Error::NoCollisionModel { .. }
            | Error::OffChainMimic { .. }
            | Error::SrdfParse { .. }
            | Error::SrdfMismatch { .. } => K::Urdf,
            Error::JointNotFound { .. }
            | Error::InvalidJointPosition { .. }
            | Error::OffChainOverlap { .. }
            | Error::SceneFrame { .. }
            | Error::GroupStateNotFound { .. }
            | Error::SceneFormatShape { .. }
            | Error::Shape { .. }
            | Error::NonFinite { .. }
            | Error::InvalidValue { .. }
            | Error::InvalidName { .. }
            | Error::InvalidPose { .. }
            | Error::InvalidTarget { .. }
            | Error::FixedBaseRobot { .. }
            | Error::FootprintTooFewPoints { .. }
            | Error::NonFiniteFootprintPoint { .. }
            | Error::DegenerateFootprint { .. }
            | Error::MissingInput { .. }
            | Error::IncompatibleRobots { .. }
            | Error::UnsupportedMeshFormat { .. }
            | Error::MeshParse { .. }
            | Error::DegenerateMesh { .. }
            | Error::InvalidUri { .. }
            | Error::DuplicateObstacle { .. }
            | Error::SceneFile { .. }
            | Error::EmptyScene { .. } => K::Input,
            Error::StartInObstacle { .. } | Error::NoFreeSpace { .. } | Error::NotFree { .. } => K::StartPose,
            Error::EmptyCostmap { .. }
            | Error::CostmapTooLarge { .. }
            | Error::SceneCostmapTooLarge { .. }
            | Error::InvalidResolution { .. }
            | Error::NonFiniteOrigin { .. }
            | Error::CostmapDataLength { .. }
            | Error::OccupancyOutOfRange { .. } => K::Costmap,
            Error::MapYaml { .. }
            | Error::MapKeyMissing { .. }
            | Error::MapKeyInvalid { .. }
            | Error::UnsupportedMapMode { .. }
            | Error::RotatedMapOrigin { .. }
            | Error::MapImage { .. } => K::MapFile,
            Error::OutOfMemory { .. } => K::OutOfMemory,
            Error::NoFreeInitialPose { .. } | Error::NoReachableInitialPose { .. } => K::NoFreePose,
            Error::Interrupted => K::Interrupted,
            Error::GeometryQuery { .. } => K::Internal,
            // The obstacle's name is in the message; the kind is that of the cause (a missing
            // mesh file stays a file that cannot be read).
            Error::InvalidObstacle { source, .. } => source.kind(),
        }
    }

    /// The file the error is about, if it names one.
    pub fn path(&self) -> Option<&std::path::Path> {
        match self {
            Error::Io { path, .. }
            | Error::Write { path, .. }
            | Error::NotAFile { path, .. }
            | Error::FileTooLarge { path, .. }
            | Error::MapYaml { path, .. }
            | Error::MapKeyMissing { path, .. }
            | Error::MapKeyInvalid { path, .. }
            | Error::UnsupportedMapMode { path, .. }
            | Error::RotatedMapOrigin { path, .. }
            | Error::MapImage { path, .. }
            | Error::UnsupportedMeshFormat { path, .. }
            | Error::MeshParse { path, .. }
            | Error::DegenerateMesh { path, .. } => Some(path),
            Error::InvalidObstacle { source, .. } | Error::LinkMesh { source, .. } => source.path(),
            _ => None,
        }
    }

    /// The link the error is about, if it names one.
    pub fn link(&self) -> Option<&str> {
        match self {
            Error::LinkNotFound { link, .. }
            | Error::InvalidCollisionShape { link, .. }
            | Error::NoBaseGeometry { link, .. }
            | Error::BaseMeshesNotRead { link, .. }
            | Error::LinkMesh { link, .. } => Some(link),
            _ => None,
        }
    }

    /// The joint the error is about, if it names one.
    pub fn joint(&self) -> Option<&str> {
        match self {
            Error::MissingJointLimit { joint, .. }
            | Error::UnsupportedJoint { joint, .. }
            | Error::InvalidLimits { joint, .. }
            | Error::InvalidAxis { joint, .. }
            | Error::NonFiniteUrdfValue { joint, .. }
            | Error::UnsupportedMimic { joint, .. }
            | Error::JointNotFound { joint, .. }
            | Error::InvalidJointPosition { joint, .. }
            | Error::OffChainMimic { joint, .. } => Some(joint),
            _ => None,
        }
    }

    /// For a link or joint name that is not in the URDF, the nearest names there are.
    pub fn nearest(&self) -> Option<&[String]> {
        match self {
            Error::LinkNotFound { nearest, .. } | Error::JointNotFound { nearest, .. } => Some(nearest),
            _ => None,
        }
    }

    /// Whether the error says that a solve had no free start: no base pose around the target
    /// is free (or reachable), or the start's base is in an obstacle and cannot be moved out. A
    /// batch reports such a task as a [`Status::NoFreeStart`](crate::Status::NoFreeStart) row.
    pub fn is_no_free_start(&self) -> bool {
        matches!(
            self,
            Error::NoFreeInitialPose { .. }
                | Error::NoReachableInitialPose { .. }
                | Error::StartInObstacle { .. }
                | Error::NoFreeSpace { .. }
        )
    }

    /// An [`Error::InvalidValue`]: `what` is `value`, but `requirement`.
    pub(crate) fn invalid(what: impl Into<String>, value: f64, requirement: impl Into<String>) -> Self {
        Error::InvalidValue {
            what: what.into(),
            value,
            requirement: requirement.into(),
        }
    }

    pub(crate) fn shape(what: &'static str, expected: impl ToString, actual: impl ToString) -> Self {
        Error::Shape {
            what,
            expected: expected.to_string(),
            actual: actual.to_string(),
        }
    }
}

/// The paths a mesh was looked for in, for [`Error::MeshNotFound`].
fn tried_list(tried: &[PathBuf]) -> String {
    if tried.is_empty() {
        return "there is nowhere to look: no package folders were given and ROS_PACKAGE_PATH and \
                AMENT_PREFIX_PATH are empty"
            .to_string();
    }
    let paths: Vec<String> = tried.iter().map(|p| p.display().to_string()).collect();
    format!("tried: {}", paths.join(", "))
}

/// A number as an error message shows it: as Rust prints it when that is short, rounded to six
/// significant digits otherwise, in exponent notation when very large or small (Rust prints 1e300
/// with all its 301 digits).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        let a = v.abs();
        if !v.is_finite() || v == 0.0 {
            return write!(f, "{v}");
        }
        if !(1e-4..1e6).contains(&a) {
            let text = format!("{v:.5e}");
            let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
            let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
            return write!(f, "{mantissa}e{exponent}");
        }
        let plain = v.to_string();
        if plain.len() <= 12 {
            return f.write_str(&plain);
        }
        let digits = (5 - a.log10().floor() as i32).max(0) as usize;
        let rounded = format!("{v:.digits$}");
        let rounded = if rounded.contains('.') {
            rounded.trim_end_matches('0').trim_end_matches('.')
        } else {
            &rounded
        };
        f.write_str(rounded)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_print_short() {
        let shown = |v: f64| Num(v).to_string();
        assert_eq!(shown(0.5), "0.5");
        assert_eq!(shown(-1.25), "-1.25");
        assert_eq!(shown(1e300), "1e300");
        assert_eq!(shown(-2.5e-9), "-2.5e-9");
        assert_eq!(shown(0.5385164807134504), "0.538516");
        assert_eq!(shown(12345.678901234), "12345.7");
        assert_eq!(shown(f64::NAN), "NaN");
        assert_eq!(shown(f64::NEG_INFINITY), "-inf");
        assert_eq!(shown(0.0), "0");
        assert_eq!(shown(123456789.0), "1.23457e8");
        let err = Error::InvalidValue {
            what: "q0[3]".into(),
            value: 1e300,
            requirement: "must be small".into(),
        };
        assert_eq!(err.to_string(), "q0[3] is 1e300, but must be small");
    }
}
