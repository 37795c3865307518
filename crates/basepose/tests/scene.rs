//! Scenes: obstacles, the YAML file format (round trips, MoveIt-style input, refusals) and the
//! floor footprint as a costmap.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use basepose::{Costmap, Error, Scene, SceneFormat, ShapeKind, UriResolver, SCENE_COSTMAP_MARGIN};
use nalgebra::{Isometry3, Matrix4, Vector3};

fn scratch_dir(name: &str) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("basepose-scene-{}-{name}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const CUBE_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
                        f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

fn from_str(text: &str) -> basepose::Result<Scene> {
    Scene::from_yaml_str(text, &UriResolver::default())
}

/// Two scenes hold the same obstacles, shapes and poses (to rounding).
fn assert_same(a: &Scene, b: &Scene) {
    assert_eq!(a.len(), b.len());
    let (pa, pb): (Vec<_>, Vec<_>) = (a.shapes().collect(), b.shapes().collect());
    assert_eq!(pa.len(), pb.len());
    for ((na, sa, posea), (nb, sb, poseb)) in pa.iter().zip(&pb) {
        assert_eq!(na, nb);
        match (sa.kind(), sb.kind()) {
            (ShapeKind::ConvexMesh { hull: ha }, ShapeKind::ConvexMesh { hull: hb }) => {
                assert_eq!(ha.vertices(), hb.vertices());
                assert_eq!(ha.scale(), hb.scale());
            }
            (ka, kb) => assert_eq!(ka, kb),
        }
        assert!(
            (posea.to_homogeneous() - poseb.to_homogeneous()).abs().max() < 1e-12,
            "{na}"
        );
    }
}

fn sample_scene(dir: &std::path::Path) -> Scene {
    let mesh = dir.join("meshes/cube.obj");
    std::fs::create_dir_all(mesh.parent().unwrap()).unwrap();
    std::fs::write(&mesh, CUBE_OBJ).unwrap();
    let turned = Isometry3::new(Vector3::new(1.0, -2.0, 0.3), Vector3::new(0.1, 0.2, 2.9));
    let mut scene = Scene::new();
    scene
        .add_box(
            "table \"big\"",
            [1.2, 0.8, 0.05],
            Isometry3::translation(2.0, 0.0, 0.725),
        )
        .unwrap();
    scene.add_cylinder("bin", 0.2, 0.5, turned).unwrap();
    scene
        .add_sphere("ball", 0.1, Isometry3::translation(0.1, 1e-7, 1.0 / 3.0))
        .unwrap();
    scene
        .add_capsule("pole", 0.05, 1.5, turned.to_homogeneous())
        .unwrap();
    scene.add_mesh("crate", &mesh, turned, [0.5, 0.25, 2.0]).unwrap();
    scene
}

#[test]
fn scenes_round_trip_through_strings_and_files() {
    let dir = scratch_dir("round-trip");
    let scene = sample_scene(&dir);
    let text = scene.to_yaml_string();
    assert_same(&scene, &from_str(&text).unwrap());
    let path = dir.join("scene.yaml");
    scene.to_file_as(&path, SceneFormat::Basepose).unwrap();
    let written = std::fs::read_to_string(&path).unwrap();
    assert!(
        written.contains("resource: \"meshes/cube.obj\""),
        "relative to the file: {written}"
    );
    assert_same(&scene, &Scene::from_file(&path).unwrap());
    // Written elsewhere, the mesh path is absolute.
    let other = scratch_dir("round-trip-elsewhere").join("scene.yaml");
    scene.to_file_as(&other, SceneFormat::Basepose).unwrap();
    assert_same(&scene, &Scene::from_file(&other).unwrap());
    let mut world = Scene::new();
    world.set_frame_id("world");
    world.add_sphere("s", 1.0, Isometry3::identity()).unwrap();
    assert_eq!(from_str(&world.to_yaml_string()).unwrap().frame_id(), "world");
    assert_eq!(from_str(&text).unwrap().frame_id(), "map");
    assert!(Scene::new().to_yaml_string().contains("objects: []"));
    assert!(from_str(&Scene::new().to_yaml_string()).unwrap().is_empty());
}

#[test]
fn moveit_style_objects_are_read() {
    let dir = scratch_dir("moveit");
    std::fs::create_dir_all(dir.join("pkgs/my_world/meshes")).unwrap();
    std::fs::write(dir.join("pkgs/my_world/meshes/cube.obj"), CUBE_OBJ).unwrap();
    std::fs::write(dir.join("local.obj"), CUBE_OBJ).unwrap();
    let text = r#"
frame_id: map
objects:
  - id: table
    header: {frame_id: map, stamp: {sec: 0, nanosec: 0}}
    operation: 0
    type: {key: '', db: ''}
    pose:
      position: {x: 2.0, y: 1.0, z: 0.0}
      orientation: {x: 0.0, y: 0.0, z: 0.7071068, w: 0.7071068}
    primitives:
      - type: 1
        dimensions: [1.2, 0.8, 0.05]
      - type: CYLINDER
        dimensions: [0.7, 0.03]
    primitive_poses:
      - position: [0, 0, 0.725]
        orientation: [0, 0, 0, 1]
      - position: {x: 0.5, y: 0.3, z: 0.35}
        orientation: {x: 0, y: 0, z: 0, w: 0}
    subframe_names: []
    subframe_poses: []
    planes: []
    plane_poses: []
  - id: crates
    operation: ADD
    meshes:
      - resource: package://my_world/meshes/cube.obj
        scale: [2, 2, 2]
      - resource: local.obj
    mesh_poses:
      - position: [5, 5, 0]
        orientation: [0, 0, 0, 1]
      - {position: [7, 5, 0], orientation: [0, 0, 0, 1]}
"#;
    let resolver = UriResolver::default()
        .with_base_dir(&dir)
        .with_package_dirs([dir.join("pkgs")]);
    let scene = Scene::from_yaml_str(text, &resolver).unwrap();
    let table = scene.get("table").unwrap();
    assert_eq!(table.parts().len(), 2);
    assert_eq!(
        table.parts()[0].shape().kind(),
        &ShapeKind::Box {
            size: [1.2, 0.8, 0.05]
        }
    );
    assert_eq!(
        table.parts()[1].shape().kind(),
        &ShapeKind::Cylinder {
            radius: 0.03,
            length: 0.7
        }
    );
    // The leg's pose is the object's (a quarter turn about z at (2, 1)) times its own: x -> y.
    let leg = table.parts()[1].pose().translation.vector;
    assert!(
        (leg - Vector3::new(2.0 - 0.3, 1.0 + 0.5, 0.35)).norm() < 1e-6,
        "{leg:?}"
    );
    let top = table.parts()[0].pose();
    assert!((top.rotation.angle() - std::f64::consts::FRAC_PI_2).abs() < 1e-6);
    let crates = scene.get("crates").unwrap();
    assert_eq!(
        crates.parts()[0].uri(),
        Some("package://my_world/meshes/cube.obj")
    );
    assert_eq!(crates.parts()[0].aabb().max.x, 7.0);
    assert_eq!(crates.parts()[1].aabb().max.x, 8.0);
    // Written back, the package URI stays a package URI.
    assert!(scene
        .to_yaml_string()
        .contains("\"package://my_world/meshes/cube.obj\""));
    assert_same(
        &scene,
        &Scene::from_yaml_str(&scene.to_yaml_string(), &resolver).unwrap(),
    );
}

#[test]
fn malformed_scene_files_are_refused_with_what_and_where() {
    let object = |body: &str| format!("objects:\n  - id: thing\n{body}");
    let box_at = "    primitives: [{type: box, dimensions: [1, 1, 1]}]\n    primitive_poses: [{position: [0, 0, 0], orientation: [0, 0, 0, 1]}]\n";
    let cases: Vec<(String, &str)> = vec![
        ("a: &x [1]\nb: *x\n".into(), "anchors and aliases"),
        ("objects: &o []\n".into(), "anchors and aliases"),
        (format!("objects: {}{}\n", "[".repeat(100), "]".repeat(100)), "nest more than 64"),
        (format!("objects:\n{}", (0..80).map(|i| format!("{}- \n", "  ".repeat(i))).collect::<String>()), "nest more than 64"),
        ("objects: [\n".into(), "not valid YAML"),
        ("objects: 3\n".into(), "objects: must be a list"),
        ("frame_id: map\nobject: []\n".into(), "unknown key \"object\""),
        ("--- {}\n--- {}\n".into(), "2 YAML documents"),
        ("objects:\n  - primitives: []\n".into(), "has no \"id\""),
        (object("    primitives: [{type: box, dimensions: [1, 1]}]\n    primitive_poses: [{}]\n"), "objects[0] (id \"thing\").primitives[0].dimensions: must be a list of 3"),
        (object("    primitives: [{type: box, dimensions: [1, -1, 1]}]\n    primitive_poses: [{}]\n"), "box size y is -1"),
        (object("    primitives: [{type: sphere, dimensions: [1]}]\n"), "has 0 poses for 1 primitives"),
        (object("    primitives: [{type: cone, dimensions: [1, -1]}]\n    primitive_poses: [{}]\n"), "cone size is -1"),
        (object("    primitives: [{type: torus, dimensions: [1]}]\n    primitive_poses: [{}]\n"), "\"torus\" is not one of"),
        (object("    primitives: [{type: 7, dimensions: [1]}]\n    primitive_poses: [{}]\n"), "7 is not a SolidPrimitive"),
        (object("    primitives: [{type: sphere, dimensions: [1]}]\n    primitive_poses: [{orientation: [0, 0, 1, 1]}]\n"), "has norm 1.41"),
        (object("    primitives: [{type: sphere, dimensions: [.nan]}]\n    primitive_poses: [{}]\n"), "finite numbers"),
        (object("    primitives: [{type: sphere, dimensions: [1]}]\n    primitive_poses: [{position: {x: 1, y: 2}}]\n"), "position.z: must be a finite number"),
        (object("    primitive: []\n"), "unknown key \"primitive\""),
        (object("    header: {frame_id: odom}\n"), "\"odom\" is not a frame whose pose is known"),
        (object("    operation: REMOVE\n"), "only ADD"),
        (object("    planes: [{coef: [0, 0, 1, 0]}]\n"), "planes are unbounded"),
        (object("    pose: {position: [0, 0, 0]}\n"), "no primitives and no meshes"),
        (object("    meshes: [{vertices: [], triangles: []}]\n    mesh_poses: [{}]\n"), "the inline mesh has no triangles"),
        (object("    meshes: [{vertices: [[0, 0, 0]], triangles: [[0, 0, 3]]}]\n    mesh_poses: [{}]\n"), "3 is not the index of one of the 1 vertices"),
        (object("    meshes: [{resource: a.stl, vertices: [], triangles: []}]\n    mesh_poses: [{}]\n"), "not both"),
        ("world: {collision_objects: 3}\n".into(), "world.collision_objects: must be a list"),
        ("world: {}\nfixed_frame_transforms: [{child_frame_id: a}]\n".into(), "has no header"),
        ("name: x\nobjects: []\n".into(), "unknown key \"objects\""),
        (object("    meshes: [{resource: nowhere/x.stl}]\n    mesh_poses: [{}]\n"), "obstacle \"thing\": mesh \"nowhere/x.stl\" not found"),
        (format!("{}{box_at}  - id: thing\n{box_at}", object("")), "already has an obstacle named \"thing\""),
    ];
    for (text, says) in cases {
        let err = from_str(&text).unwrap_err();
        assert!(
            err.to_string().contains(says),
            "{text}\n-> {err}\nexpected: {says}"
        );
        if !matches!(
            err,
            Error::InvalidObstacle { .. } | Error::DuplicateObstacle { .. }
        ) {
            assert!(matches!(err, Error::SceneFile { .. }), "{err:?}");
        }
    }
    let dir = scratch_dir("bad-file");
    let path = dir.join("scene.yaml");
    std::fs::write(&path, "objects: {}\n").unwrap();
    let err = Scene::from_file(&path).unwrap_err();
    assert!(err.to_string().contains(path.to_str().unwrap()), "{err}");
    std::fs::write(dir.join("flat.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    std::fs::write(
        &path,
        "objects:\n  - id: sheet\n    meshes: [{resource: flat.obj}]\n    mesh_poses: [{}]\n",
    )
    .unwrap();
    let err = Scene::from_file(&path).unwrap_err();
    assert!(
        matches!(&err, Error::InvalidObstacle { source, .. } if matches!(**source, Error::DegenerateMesh { .. })),
        "{err}"
    );
    assert!(matches!(
        Scene::from_file(dir.join("none.yaml")),
        Err(Error::Io { .. })
    ));
}

#[test]
fn scenes_and_shapes_can_be_shared_between_threads() {
    fn shareable<T: Send + Sync + Clone>() {}
    shareable::<Scene>();
    shareable::<basepose::Shape>();
    shareable::<basepose::ConvexHull>();
    shareable::<basepose::UriResolver>();
}

#[test]
fn poses_given_as_matrices_must_be_rigid() {
    let mut scene = Scene::new();
    let mut m = Matrix4::identity();
    m[(0, 3)] = 1.0;
    scene.add_box("ok", [1.0; 3], m).unwrap();
    m[(0, 1)] = 0.1;
    let err = scene.add_box("sheared", [1.0; 3], m).unwrap_err();
    assert!(
        err.to_string().contains("\"sheared\"") && err.to_string().contains("not a rotation matrix"),
        "{err}"
    );
    let rows = [
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, f64::NAN],
        [0.0, 0.0, 0.0, 1.0],
    ];
    assert!(scene
        .add_box("nan", [1.0; 3], rows)
        .unwrap_err()
        .to_string()
        .contains("[2, 3] is NaN"));
}

// --- Costmaps. ---

/// The distance between the square of cell (row, col) and a disc (negative when they overlap).
fn square_to_disc(map: &Costmap, row: usize, col: usize, centre: [f64; 2], radius: f64) -> f64 {
    let [cx, cy] = map.cell_center(row, col);
    let h = map.resolution() / 2.0;
    let dx = ((centre[0] - cx).abs() - h).max(0.0);
    let dy = ((centre[1] - cy).abs() - h).max(0.0);
    dx.hypot(dy) - radius
}

/// The largest separation of a cell's square and a rectangle of half sides `half`, centred at
/// `centre`, turned by `yaw`, along the four edge normals (> 0: apart; <= 0: they overlap).
fn square_to_rectangle(
    map: &Costmap,
    row: usize,
    col: usize,
    centre: [f64; 2],
    half: [f64; 2],
    yaw: f64,
) -> f64 {
    let [cx, cy] = map.cell_center(row, col);
    let h = map.resolution() / 2.0;
    let (s, c) = yaw.sin_cos();
    let axes = [[1.0, 0.0], [0.0, 1.0], [c, s], [-s, c]];
    let d = [cx - centre[0], cy - centre[1]];
    axes.iter()
        .map(|a| {
            let gap = (d[0] * a[0] + d[1] * a[1]).abs();
            let square = h * (a[0].abs() + a[1].abs());
            let rect = half[0] * (a[0] * c + a[1] * s).abs() + half[1] * (-a[0] * s + a[1] * c).abs();
            gap - square - rect
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Checks every cell: marked where the footprint overlaps its square, unmarked where the
/// footprint is farther than `slack` from it.
fn check_cells(map: &Costmap, separation: impl Fn(usize, usize) -> f64, slack: f64) -> usize {
    let mut marked = 0;
    for row in 0..map.height() {
        for col in 0..map.width() {
            let occupied = map.cell_state(row, col).unwrap().is_obstacle();
            let gap = separation(row, col);
            if gap < -1e-9 {
                assert!(
                    occupied,
                    "cell ({row}, {col}) overlaps the footprint (by {gap}) but is free"
                );
            }
            if gap > slack {
                assert!(
                    !occupied,
                    "cell ({row}, {col}) is {gap} m from the footprint but marked"
                );
            }
            marked += usize::from(occupied);
        }
    }
    marked
}

fn table() -> Scene {
    // A 1.2 x 0.8 m top at 0.7 to 0.75 m on four 5 cm legs at its corners, centred at (1, 2).
    let mut scene = Scene::new();
    scene
        .add_box("top", [1.2, 0.8, 0.05], Isometry3::translation(1.0, 2.0, 0.725))
        .unwrap();
    for (i, (x, y)) in [(0.425, 1.625), (1.575, 1.625), (0.425, 2.375), (1.575, 2.375)]
        .iter()
        .enumerate()
    {
        scene
            .add_box(
                &format!("leg{i}"),
                [0.05, 0.05, 0.7],
                Isometry3::translation(*x, *y, 0.35),
            )
            .unwrap();
    }
    scene
}

#[test]
fn a_tables_footprint_is_its_legs_below_the_top_and_all_of_it_above() {
    let scene = table();
    let below = scene.to_costmap(0.05, (0.0, 0.5)).unwrap();
    let legs = [(0.425, 1.625), (1.575, 1.625), (0.425, 2.375), (1.575, 2.375)];
    let to_legs = |row, col| {
        legs.iter()
            .map(|&(x, y)| square_to_rectangle(&below, row, col, [x, y], [0.025, 0.025], 0.0))
            .fold(f64::INFINITY, f64::min)
    };
    let marked = check_cells(&below, to_legs, 1e-6);
    assert!((4..=4 * 9).contains(&marked), "{marked} cells for four 5 cm legs");
    assert!(below.is_free(1.0, 2.0), "under the table is free below its top");
    let whole = scene.to_costmap(0.05, (0.0, 1.0)).unwrap();
    let to_top = |row, col| square_to_rectangle(&whole, row, col, [1.0, 2.0], [0.6, 0.4], 0.0);
    let marked = check_cells(&whole, to_top, 1e-6);
    assert!((24 * 16..=26 * 18).contains(&marked), "{marked}");
    assert!(!whole.is_free(1.0, 2.0));
    // Only the top: above the legs.
    let above = scene.to_costmap(0.05, (0.72, 2.0)).unwrap();
    assert!(!above.is_free(1.0, 2.0));
    // Nothing between 0.8 m and 2 m.
    let nothing = scene.to_costmap(0.05, (0.8, 2.0)).unwrap();
    assert!(nothing.occupancy().iter().all(|&o| o == 0));
    // Extent: the obstacles' bounds plus the margin, the origin on a multiple of the resolution.
    let [x0, x1, y0, y1] = whole.extent();
    assert!(x0 <= 0.4 - SCENE_COSTMAP_MARGIN && x0 > 0.4 - SCENE_COSTMAP_MARGIN - 0.05);
    assert!((x0 / 0.05 - (x0 / 0.05).round()).abs() < 1e-9);
    assert!(
        x1 >= 1.6 + SCENE_COSTMAP_MARGIN
            && y0 <= 1.6 - SCENE_COSTMAP_MARGIN
            && y1 >= 2.4 + SCENE_COSTMAP_MARGIN
    );
}

#[test]
fn rotated_boxes_and_cylinders_mark_exactly_the_cells_they_cover() {
    let yaw = 0.5;
    let mut scene = Scene::new();
    let pose = Isometry3::new(Vector3::new(0.3, -0.2, 0.5), Vector3::z() * yaw);
    scene.add_box("crate", [1.0, 0.4, 1.0], pose).unwrap();
    let map = scene.to_costmap(0.04, (0.0, 2.0)).unwrap();
    check_cells(
        &map,
        |r, c| square_to_rectangle(&map, r, c, [0.3, -0.2], [0.5, 0.2], yaw),
        1e-6,
    );
    let mut scene = Scene::new();
    scene
        .add_cylinder("bin", 0.33, 0.8, Isometry3::translation(-1.0, 0.7, 0.4))
        .unwrap();
    let map = scene.to_costmap(0.05, (0.1, 0.2)).unwrap();
    let marked = check_cells(&map, |r, c| square_to_disc(&map, r, c, [-1.0, 0.7], 0.33), 1e-6);
    let area = std::f64::consts::PI * 0.33 * 0.33 / (0.05 * 0.05);
    assert!(
        marked as f64 > area && (marked as f64) < area + 4.0 * 0.66 / 0.05 + 4.0,
        "{marked} vs {area}"
    );
    // Lying on its side, the same cylinder covers a 0.8 x 0.66 rectangle.
    let mut scene = Scene::new();
    let lying = Isometry3::new(
        Vector3::new(0.0, 0.0, 0.33),
        Vector3::y() * std::f64::consts::FRAC_PI_2,
    );
    scene.add_cylinder("log", 0.33, 0.8, lying).unwrap();
    let map = scene.to_costmap(0.05, (0.0, 1.0)).unwrap();
    check_cells(
        &map,
        |r, c| square_to_rectangle(&map, r, c, [0.0, 0.0], [0.4, 0.33], 0.0),
        1e-6,
    );
    // Cut at 0.6 m, below the top of the log: the chord at height 0.27 above its axis.
    let cut = scene.to_costmap(0.05, (0.6, 1.0)).unwrap();
    let half_chord = (0.33f64 * 0.33 - 0.27 * 0.27).sqrt();
    check_cells(
        &cut,
        |r, c| square_to_rectangle(&cut, r, c, [0.0, 0.0], [0.4, half_chord], 0.0),
        1e-6,
    );
}

#[test]
fn combining_keeps_the_maps_cells_and_adds_the_scenes() {
    // 4 m x 2 m, 0.1 m cells: an unknown cell and a wall row along y = 0.
    let (width, height) = (40, 20);
    let mut data = vec![0i8; width * height];
    data[5 * width + 5] = -1;
    for cell in data.iter_mut().take(width) {
        *cell = 100;
    }
    let map = Costmap::from_occupancy(width, height, 0.1, [-2.0, -1.0], &data)
        .unwrap()
        .inflate(0.3, 0.05)
        .unwrap();
    let mut scene = Scene::new();
    scene
        .add_sphere("ball", 0.25, Isometry3::translation(1.0, 0.5, 0.25))
        .unwrap();
    scene
        .add_box(
            "far away",
            [1.0, 1.0, 1.0],
            Isometry3::translation(50.0, 0.0, 0.5),
        )
        .unwrap();
    let combined = scene.combine(&map, (0.0, 2.0)).unwrap();
    assert_eq!(
        (combined.width(), combined.height(), combined.origin()),
        (width, height, [-2.0, -1.0])
    );
    assert_eq!(combined.inflation_radius(), map.inflation_radius());
    assert_eq!(combined.occupancy()[5 * width + 5], -1);
    assert!(combined.occupancy()[..width].iter().all(|&o| o == 100));
    check_cells(
        &combined,
        |r, c| {
            if r == 0 || (r, c) == (5, 5) {
                -1.0
            } else {
                square_to_disc(&combined, r, c, [1.0, 0.5], 0.25)
            }
        },
        1e-6,
    );
    let ball = map.cell_at(1.0, 0.5).unwrap();
    assert_eq!(combined.occupancy()[ball.0 * width + ball.1], 100);
    assert!(scene.combine(&map, (1.0, 0.0)).is_err());
}
