//! Meshes, hulls, shapes, signed distances and mesh URIs: analytic cases, error cases, and the
//! real robot meshes of the shared data folder.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Instant;

use basepose::{
    contact_within, convex_hull, signed_distance, Contact, ConvexHull, Error, MeshFormat, Shape,
    TriangleMesh, UriResolver, MAX_HULL_POINTS,
};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};

/// Counts the allocations of the current thread (the harness runs tests on several threads).
struct CountingAllocator;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn allocations_of<T>(f: impl FnOnce() -> T) -> (usize, T) {
    let before = ALLOCATIONS.with(Cell::get);
    let value = f();
    (ALLOCATIONS.with(Cell::get) - before, value)
}

/// A fresh empty folder under the system temp folder, unique per test.
fn scratch_dir(name: &str) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("basepose-geometry-{}-{name}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The unit cube [0, 1]^3 as OBJ text.
const CUBE_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
                        f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

// --- Real meshes. ---

/// (path below the packages folder, triangles, distinct vertices, bounding box min, max).
type RealMesh = (&'static str, usize, usize, [f64; 3], [f64; 3]);

/// Every collision mesh under `<shared>/robots/packages`, with its triangle count, the number of
/// distinct vertex positions the triangles use, and the bounding box of those vertices (scale 1).
///
/// Obtained independently of basepose with a throw-away Python script: numpy-stl for the STL
/// files; pycollada 0.9.3 for the COLLADA files (its bound geometries of the file's scene, node
/// transforms applied, up axis and unit not; patched to read in float64 instead of float32),
/// triangles counted per primitive, distinct positions by `numpy.unique` on the used vertices.
#[rustfmt::skip]
const REAL_MESHES: &[RealMesh] = &[
    ("amigo_description/media/meshes/bottomcovers.dae", 19440, 11042, [-867.99058558, -866.19650738, -616.34078916], [869.36941442, 871.16356882, 1067.67963502]),
    ("amigo_description/media/meshes/forearmtextured.dae", 3475, 2513, [-118.83794412, -345.88337466, -88.2494861], [94.06630622, 318.59154988, 99.96607854]),
    ("amigo_description/media/meshes/headtextured.dae", 2210, 1065, [-332.0069433, -187.45995274, -173.94469148], [323.44093554, 153.78610848, 147.12623356]),
    ("amigo_description/media/meshes/logo.dae", 12, 8, [-3.81, -38.1, 0.0], [3.81, 38.1, 39.37]),
    ("amigo_description/media/meshes/necktilttextured.dae", 216, 110, [-3.81, -3.75211848, 0.0], [3.81, 3.75211848, 14.478]),
    ("amigo_description/media/meshes/torsoassistslidertextured.dae", 12, 8, [-3.81, -1.27, 0.0], [3.81, 1.27, 152.4]),
    ("amigo_description/media/meshes/torsocovers.dae", 4013, 1986, [-398.91359868, -271.55068414, -312.49492534], [399.04901164, 491.33740146, 211.42231994]),
    ("amigo_description/media/meshes/torsoslidertextured.dae", 216, 110, [-6.396218, 0.0, -5.28263906], [5.795782, 152.4, 6.72413906]),
    ("amigo_description/media/meshes/upperarmtextured.dae", 7249, 4411, [-167.47137688, -240.94684376, -152.58120608], [162.98764724, 245.00977386, 152.5907566]),
    ("pal_hey5_description/meshes/finger_abd_collision.stl", 108, 57, [-0.00647202692926, -0.00700000068173, -0.00650000059977], [0.0154989669099, 0.00700000068173, 0.0104658082128]),
    ("pal_hey5_description/meshes/finger_flex_collision.stl", 108, 57, [-0.00647202739492, -0.00650000013411, -0.00700000021607], [0.0154989678413, 0.0104658082128, 0.00700000021607]),
    ("pal_hey5_description/meshes/finger_flex_tip_collision.stl", 132, 72, [-0.00649903994054, -0.00650000013411, -0.00700000021607], [0.0250000003725, 0.0104999998584, 0.00700000021607]),
    ("pal_hey5_description/meshes/palm_collision.stl", 618, 311, [5.12599962477e-09, -0.0335000008345, -0.0419999994338], [0.143460333347, 0.0224475450814, 0.0489688254893]),
    ("pal_hey5_description/meshes/thumb_abd_collision.stl", 244, 122, [-0.0050000003539, -0.0057622846216, -0.0124243414029], [0.0289934165776, 0.0140033476055, 0.00881400331855]),
    ("pmb2_description/meshes/base/high_resolution/base_collision.stl", 576, 290, [-0.25, -0.249774739146, -0.0734999999404], [0.25, 0.249774739146, 0.201499998569]),
    ("pr2_description/meshes/base_v0/base_L.stl", 96, 50, [-0.334121108055, -0.334121108055, 0.0], [0.334121108055, 0.334121108055, 0.656175076962]),
    ("pr2_description/meshes/base_v0/caster_L.stl", 188, 96, [-0.10000000149, -0.0865521579981, -0.0317698307335], [0.10000000149, 0.0865521579981, 0.167750000954]),
    ("pr2_description/meshes/forearm_v0/forearm.stl", 340, 172, [0.0945433527231, -0.059604588896, -0.05391285941], [0.357172340155, 0.0599884055555, 0.0658878237009]),
    ("pr2_description/meshes/forearm_v0/wrist_flex.stl", 97, 55, [-0.0370088778436, -0.0213291458786, -0.0405051186681], [0.027543798089, 0.0212419480085, 0.037421297282]),
    ("pr2_description/meshes/forearm_v0/wrist_roll_L.stl", 150, 77, [0.0247997567058, -0.0188999995589, -0.0190804544836], [0.0417000949383, 0.0188999995589, 0.0188935231417]),
    ("pr2_description/meshes/gripper_v0/gripper_palm.stl", 170, 87, [0.0294474922121, -0.0502652600408, -0.0242347400635], [0.125400274992, 0.0506431981921, 0.0242445021868]),
    ("pr2_description/meshes/gripper_v0/l_finger.stl", 213, 125, [-0.0089369956404, -0.00875602010638, -0.0275979526341], [0.0951188951731, 0.0456053316593, 0.0275017768145]),
    ("pr2_description/meshes/gripper_v0/l_finger_tip.stl", 149, 77, [-0.0259559862316, -0.0158212333918, -0.011198297143], [0.0310070775449, 0.0288541428745, 0.0112393200397]),
    ("pr2_description/meshes/head_v0/head_pan_L.stl", 220, 112, [-0.11298815906, -0.159888938069, -0.0658614858985], [0.144702926278, 0.161402776837, 0.0793729126453]),
    ("pr2_description/meshes/head_v0/head_tilt_L.stl", 106, 56, [-0.182560637593, -0.146989047527, 0.0461036264896], [0.0810185596347, 0.146989047527, 0.155138120055]),
    ("pr2_description/meshes/shoulder_v0/shoulder_lift.stl", 240, 135, [-0.126943722367, -0.0766959041357, -0.126634031534], [0.121549993753, 0.076082110405, 0.127375409007]),
    ("pr2_description/meshes/shoulder_v0/shoulder_pan.stl", 250, 127, [-0.126993089914, -0.126869156957, -0.491271317005], [0.228695139289, 0.127036646008, 0.141955628991]),
    ("pr2_description/meshes/shoulder_v0/upper_arm_roll_L.stl", 100, 56, [0.118870005012, -0.0721780657768, -0.0721780657768], [0.140369996428, 0.0721780657768, 0.0721780657768]),
    ("pr2_description/meshes/tilting_laser_v0/tilting_hokuyo_L.stl", 90, 49, [-0.0634679123759, -0.0813163295388, -0.0581791475415], [0.0576356463134, 0.0813163295388, 0.0654589012265]),
    ("pr2_description/meshes/torso_v0/torso_lift_L.stl", 150, 79, [-0.287652760744, -0.263627946377, -0.505999982357], [0.111556358635, 0.263627946377, 0.314033567905]),
    ("pr2_description/meshes/upper_arm_v0/elbow_flex.stl", 148, 74, [-0.0802961736917, -0.0469659864902, -0.0799901932478], [0.0925062224269, 0.0458618402481, 0.0801593363285]),
    ("pr2_description/meshes/upper_arm_v0/forearm_roll_L.stl", 200, 102, [-0.0244999993593, -0.0411555543542, -0.0410090945661], [0.106500089169, 0.0410730391741, 0.0409874692559]),
    ("pr2_description/meshes/upper_arm_v0/upper_arm.stl", 320, 162, [-0.0522445812821, -0.0769462063909, -0.0860023275018], [0.483713358641, 0.0756125897169, 0.0825465023518]),
    ("tiago_description/meshes/arm/arm_1_collision.dae", 92, 48, [-0.0515, -0.0515, -0.0828826], [0.176093, 0.087459, 0.038]),
    ("tiago_description/meshes/arm/arm_2_collision.dae", 130, 67, [-0.0519723, -0.0519568, -0.0513442], [0.0815, 0.0517832, 0.0562867]),
    ("tiago_description/meshes/arm/arm_3_collision.dae", 90, 47, [-0.0719771, -0.0496354, -0.273966], [0.0485471, 0.0583852, 0.00899999]),
    ("tiago_description/meshes/arm/arm_4_collision.dae", 108, 56, [-0.1915, -0.0513055, -0.0313337], [0.0519425, 0.0696619, 0.0769154]),
    ("tiago_description/meshes/arm/arm_5_collision-wrist-2010.dae", 100, 52, [-0.0560095, -0.0661357, 0.00947676], [0.054466, 0.0660705, 0.189561]),
    ("tiago_description/meshes/arm/arm_6_collision-wrist-2010.dae", 90, 46, [-0.041671, -0.041671, -0.022291], [0.04733, 0.041671, 0.022291]),
    ("tiago_description/meshes/head/head_1_collision.dae", 1616, 808, [-0.0699491, -0.043, 0.004], [0.0899256, 0.043, 0.172931]),
    ("tiago_description/meshes/head/head_2_collision.dae", 304, 154, [-0.084, -0.0482674, -0.129982], [0.108, 0.125, 0.129893]),
    ("tiago_description/meshes/torso/torso_lift_collision_core.dae", 100, 72, [-0.16277, -0.167031, -0.466964], [0.117006, 0.167557, 2.80514e-05]),
    ("tiago_description/meshes/torso/torso_lift_collision_neck.dae", 24, 16, [0.0794843, -0.0655147, -0.121683], [0.239533, 0.0653564, -7.1004e-06]),
    ("tiago_description/meshes/torso/torso_lift_collision_shoulder.dae", 144, 74, [0.0992976, -0.0412966, -0.259203], [0.20898, 0.0699783, -0.16419]),
];

fn packages() -> Option<PathBuf> {
    common::shared_file("robots/packages")
}

/// The positions the triangles use, each once (by exact value).
fn distinct_used(mesh: &TriangleMesh) -> usize {
    let mut seen = std::collections::HashSet::new();
    for &i in mesh.triangles().iter().flatten() {
        seen.insert(mesh.vertices()[i as usize].coords.map(f64::to_bits));
    }
    seen.len()
}

/// Every .stl and .dae file below `dir`.
fn mesh_files(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if MeshFormat::from_path(&path).is_ok() {
                found.push(path);
            }
        }
    }
    found.sort();
    found
}

#[test]
fn real_meshes_match_an_independent_reading() {
    let Some(root) = packages() else { return };
    let files = mesh_files(&root);
    assert_eq!(
        files.len(),
        REAL_MESHES.len(),
        "every mesh file is in the table: {files:?}"
    );
    for &(relative, triangles, distinct, min, max) in REAL_MESHES {
        let mesh = TriangleMesh::from_file(root.join(relative), [1.0; 3]).unwrap();
        assert_eq!(mesh.triangles().len(), triangles, "{relative}");
        assert_eq!(distinct_used(&mesh), distinct, "{relative}");
        let bounds = mesh.bounds();
        for i in 0..3 {
            assert!(
                (bounds.min[i] - min[i]).abs() < 1e-6,
                "{relative} min {:?} vs {min:?}",
                bounds.min
            );
            assert!(
                (bounds.max[i] - max[i]).abs() < 1e-6,
                "{relative} max {:?} vs {max:?}",
                bounds.max
            );
        }
    }
}

#[test]
fn tiagos_base_is_binary_although_its_header_says_solid() {
    let Some(root) = packages() else { return };
    let path = root.join("pmb2_description/meshes/base/high_resolution/base_collision.stl");
    assert!(std::fs::read(&path).unwrap().starts_with(b"solid"));
    assert_eq!(
        TriangleMesh::from_file(&path, [1.0; 3])
            .unwrap()
            .triangles()
            .len(),
        576
    );
}

/// The (package URI, scale) of every `<collision>` mesh of a URDF.
fn collision_meshes(urdf: &Path) -> Vec<(String, [f64; 3])> {
    let text = std::fs::read_to_string(urdf).unwrap();
    let document = roxmltree::Document::parse(&text).unwrap();
    let mut meshes: Vec<(String, [f64; 3])> = document
        .descendants()
        .filter(|n| n.has_tag_name("collision"))
        .flat_map(|c| c.descendants().filter(|n| n.has_tag_name("mesh")))
        .map(|m| {
            let scale: Vec<f64> = m
                .attribute("scale")
                .unwrap_or("1 1 1")
                .split_whitespace()
                .map(|v| v.parse().unwrap())
                .collect();
            (
                m.attribute("filename").unwrap().to_string(),
                [scale[0], scale[1], scale[2]],
            )
        })
        .collect();
    meshes.sort_by(|a, b| a.partial_cmp(b).unwrap());
    meshes.dedup();
    meshes
}

/// Every vertex of the mesh lies inside or on the hull (to 1e-9 m), and the hull's volume is at
/// least the mesh's; returns hull volume / mesh volume when the mesh is closed.
fn check_hull(mesh: &TriangleMesh, hull: &ConvexHull) -> Option<f64> {
    let worst = mesh
        .used_vertices()
        .iter()
        .map(|v| hull.plane_distance(v))
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        worst <= 1e-9,
        "{}: a vertex is {worst:e} m outside the hull",
        mesh.source().display()
    );
    // The divergence theorem's volume, meaningful when the surface is closed and oriented.
    let volume: f64 = mesh
        .triangles()
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.vertices()[i as usize].coords);
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum::<f64>()
        .abs();
    (volume > 0.0 && volume <= hull.volume() * (1.0 + 1e-9)).then(|| hull.volume() / volume)
}

#[test]
fn every_real_collision_mesh_lies_inside_its_hull_at_its_urdf_scale() {
    let Some(root) = packages() else { return };
    let resolver = UriResolver::default().with_package_dirs([&root]);
    let mut checked = 0;
    for robot in ["amigo.urdf", "pr2.urdf", "tiago.urdf"] {
        let Some(urdf) = common::reference_file(robot) else {
            return;
        };
        let started = Instant::now();
        let mut ratios = Vec::new();
        for (uri, scale) in collision_meshes(&urdf) {
            let path = resolver.resolve(&uri).unwrap();
            let hull = convex_hull(&path, scale).unwrap();
            let mesh = TriangleMesh::from_file(&path, scale).unwrap();
            assert_eq!(hull.scale(), scale);
            ratios.extend(check_hull(&mesh, &hull));
            checked += 1;
        }
        ratios.sort_by(f64::total_cmp);
        eprintln!(
            "{robot}: hulls checked in {:.2?}; hull / mesh volume of the {} closed meshes: {:.2?}",
            started.elapsed(),
            ratios.len(),
            ratios
        );
    }
    assert_eq!(checked, 44, "9 AMIGO + 18 PR2 + 17 TiAGo collision meshes");
}

/// The real meshes with more distinct vertices than `MAX_HULL_POINTS` still get their exact hull
/// (the vertex counts are parry's on all their vertices): few of their vertices lie outside the
/// hull of the sampled support points.
#[test]
fn real_meshes_beyond_the_hull_cap_keep_their_exact_hull() {
    let Some(root) = packages() else { return };
    let meshes = root.join("amigo_description/media/meshes");
    for (file, distinct, hull_vertices) in [
        ("bottomcovers.dae", 11042, 329),
        ("upperarmtextured.dae", 4411, 1287),
        ("forearmtextured.dae", 2513, 367),
    ] {
        let mesh = TriangleMesh::from_file(meshes.join(file), [1.0; 3]).unwrap();
        assert_eq!(distinct_used(&mesh), distinct);
        assert!(distinct > MAX_HULL_POINTS);
        let hull = ConvexHull::from_mesh(&mesh).unwrap();
        assert_eq!(hull.vertices().len(), hull_vertices, "{file}");
        let own: std::collections::HashSet<[u64; 3]> = mesh
            .vertices()
            .iter()
            .map(|v| v.coords.map(f64::to_bits).into())
            .collect();
        assert!(
            hull.vertices()
                .iter()
                .all(|v| own.contains(&<[u64; 3]>::from(v.coords.map(f64::to_bits)))),
            "{file}: the hull's vertices are the mesh's own"
        );
        check_hull(&mesh, &hull);
    }
}

#[test]
fn pr2_hulls_build_in_well_under_a_second() {
    let Some(root) = packages() else { return };
    let meshes: Vec<TriangleMesh> = mesh_files(&root.join("pr2_description"))
        .iter()
        .map(|p| TriangleMesh::from_file(p, [1.0; 3]).unwrap())
        .collect();
    assert_eq!(meshes.len(), 18);
    let started = Instant::now();
    for mesh in &meshes {
        check_hull(mesh, &ConvexHull::from_mesh(mesh).unwrap());
    }
    let elapsed = started.elapsed();
    eprintln!("18 PR2 hulls (about 3.2k triangles) built and checked in {elapsed:.2?}");
    // Unoptimised builds on a shared machine included; an optimised build takes milliseconds.
    assert!(elapsed.as_secs_f64() < 5.0, "{elapsed:?}");
}

/// A cone of 10,000 vertices, 9,998 of them on its base circle: parry alone took 35 s and 7 GB
/// (its time and memory grow with the square of the points on one face).
#[test]
fn a_finely_tessellated_cone_has_a_bounded_conservative_hull() {
    let segments = 9_998;
    let mut points = vec![Point3::new(0.0, 0.0, 1.0), Point3::origin()];
    points.extend((0..segments).map(|s| {
        let angle = std::f64::consts::TAU * s as f64 / segments as f64;
        Point3::new(0.5 * angle.cos(), 0.5 * angle.sin(), 0.0)
    }));
    let mut triangles = Vec::new();
    for s in 0..segments as u32 {
        let next = 2 + (s + 1) % segments as u32;
        triangles.extend([[0, 2 + s, next], [1, next, 2 + s]]);
    }
    let mesh = TriangleMesh::new(points, triangles, [1.0; 3], Path::new("cone")).unwrap();
    assert_eq!(mesh.vertices().len(), 10_000);
    let hull = ConvexHull::from_mesh(&mesh).unwrap();
    assert!(
        hull.vertices().len() <= MAX_HULL_POINTS,
        "{} hull vertices",
        hull.vertices().len()
    );
    let worst = mesh
        .vertices()
        .iter()
        .map(|v| hull.plane_distance(v))
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(worst <= 1e-9, "a vertex is {worst:e} m outside the hull");
    // Conservative and close: the exact hull is the cone of the 9,998-gon.
    let exact = std::f64::consts::PI * 0.25 / 3.0;
    assert!(
        hull.volume() >= exact * (1.0 - 1e-6) && hull.volume() <= exact * 1.001,
        "{} vs {exact}",
        hull.volume()
    );
    let again = ConvexHull::from_mesh(&mesh).unwrap();
    assert_eq!(again.vertices(), hull.vertices(), "the same bits every time");
    assert_eq!(again.triangles(), hull.triangles());
}

// --- Mesh files, hulls and the cache. ---

#[test]
fn hulls_are_cached_per_file_and_scale_and_reread_when_the_file_changes() {
    let dir = scratch_dir("cache");
    let path = dir.join("cube.obj");
    std::fs::write(&path, CUBE_OBJ).unwrap();
    let a = convex_hull(&path, [1.0; 3]).unwrap();
    let b = convex_hull(dir.join(".").join("cube.obj"), [1.0; 3]).unwrap();
    assert!(Arc::ptr_eq(&a, &b), "the same file by another spelling");
    let scaled = convex_hull(&path, [2.0, 1.0, 0.5]).unwrap();
    assert!(!Arc::ptr_eq(&a, &scaled));
    assert!((scaled.volume() - 1.0).abs() < 1e-12 && (a.volume() - 1.0).abs() < 1e-12);
    let top = scaled.vertices().iter().map(|v| v.x).fold(0.0, f64::max);
    assert_eq!(top, 2.0);
    std::fs::write(&path, CUBE_OBJ.replace("v 1 1 1", "v 1 1 3")).unwrap();
    let edited = convex_hull(&path, [1.0; 3]).unwrap();
    assert!(!Arc::ptr_eq(&a, &edited) && edited.volume() > 1.0);
    let shape = Shape::mesh_file(&path, [1.0; 3]).unwrap();
    assert_eq!(shape.type_name(), "mesh");
    assert_eq!(
        shape.aabb(&Isometry3::translation(1.0, 0.0, 0.0)).max,
        Point3::new(2.0, 1.0, 3.0)
    );
}

/// `cp -p` and `rsync -a` replace a file keeping its length and modification time: the hull is
/// keyed by the file's bytes, so the new geometry is read.
#[test]
fn a_mesh_rewritten_with_its_old_length_and_mtime_is_read_again() {
    let dir = scratch_dir("rewrite");
    let path = dir.join("cube.obj");
    std::fs::write(&path, CUBE_OBJ).unwrap();
    let before = std::fs::metadata(&path).unwrap();
    let cube = convex_hull(&path, [1.0; 3]).unwrap();
    assert!((cube.volume() - 1.0).abs() < 1e-12);
    let taller = CUBE_OBJ.replace("v 1 1 1", "v 1 1 3");
    assert_eq!(taller.len(), CUBE_OBJ.len());
    std::fs::write(&path, &taller).unwrap();
    std::fs::File::options()
        .write(true)
        .open(&path)
        .unwrap()
        .set_modified(before.modified().unwrap())
        .unwrap();
    let after = std::fs::metadata(&path).unwrap();
    assert_eq!(
        (after.len(), after.modified().unwrap()),
        (before.len(), before.modified().unwrap())
    );
    let rewritten = convex_hull(&path, [1.0; 3]).unwrap();
    let top = rewritten.vertices().iter().map(|v| v.z).fold(0.0, f64::max);
    assert_eq!(top, 3.0, "the new geometry, not the cached cube");
    assert!(rewritten.volume() > 1.5);
    std::fs::write(&path, CUBE_OBJ).unwrap();
    assert!(Arc::ptr_eq(&convex_hull(&path, [1.0; 3]).unwrap(), &cube));
}

#[test]
fn bad_mesh_files_are_refused_naming_the_file() {
    let dir = scratch_dir("bad");
    let write = |name: &str, bytes: &[u8]| {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        path
    };
    let mut stl = vec![0u8; 80];
    stl.extend_from_slice(&2u32.to_le_bytes());
    stl.extend_from_slice(&[0u8; 60]); // 1.2 triangles
    let cases = [
        (write("short.stl", &stl), "malformed mesh"),
        (
            write(
                "flat.obj",
                b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n",
            ),
            "plane",
        ),
        (write("empty.obj", b"# nothing\n"), "no triangles"),
        (write("nan.obj", b"v 0 0 nan\n"), "finite"),
        (write("bad.dae", b"<COLLADA><library_geometries>"), "well-formed"),
        (write("cube.ply", b"ply\n"), "unsupported format"),
        (dir.join("missing.stl"), "cannot read"),
    ];
    for (path, says) in cases {
        let err = TriangleMesh::from_file(&path, [1.0; 3]).unwrap_err();
        let message = err.to_string();
        assert!(
            message.contains(path.to_str().unwrap()) && message.contains(says),
            "{message}"
        );
        assert!(convex_hull(&path, [1.0; 3]).is_err());
    }
    let folder = dir.join("folder.stl");
    std::fs::create_dir_all(&folder).unwrap();
    assert!(matches!(
        TriangleMesh::from_file(&folder, [1.0; 3]),
        Err(Error::NotAFile { .. })
    ));
    let cube = write("cube.obj", CUBE_OBJ.as_bytes());
    let err = TriangleMesh::from_file(&cube, [1.0, 0.0, 1.0]).unwrap_err();
    assert!(err.to_string().contains("mesh scale y"), "{err}");
}

/// Reading a mesh takes several times its size in memory (a COLLADA file up to 30 times): a mesh
/// file of more than 64 MiB is refused by its size, unread, naming the file, its size and the cap
/// (1 GiB files were read).
#[test]
fn mesh_files_larger_than_the_cap_are_refused_unread() {
    assert_eq!(basepose::MAX_MESH_BYTES, 64 << 20);
    let dir = scratch_dir("large");
    for name in ["large.stl", "large.dae", "large.obj"] {
        let path = dir.join(name);
        // Sparse: it takes no disk.
        let file = std::fs::File::create(&path).unwrap();
        file.set_len(basepose::MAX_MESH_BYTES + 1).unwrap();
        let (allocations, result) = allocations_of(|| TriangleMesh::from_file(&path, [1.0; 3]));
        let err = result.unwrap_err();
        assert!(
            matches!(err, Error::FileTooLarge { size, limit, .. } if size == (64 << 20) + 1 && limit == 64 << 20),
            "{err}"
        );
        let message = err.to_string();
        assert!(
            message.contains(path.to_str().unwrap())
                && message.contains("67108865 bytes, larger than 67108864 bytes"),
            "{message}"
        );
        assert!(
            allocations < 20,
            "{allocations} allocations: the file was not read"
        );
        let err = convex_hull(&path, [1.0; 3]).unwrap_err();
        assert!(matches!(err, Error::FileTooLarge { .. }), "{err}");
    }
}

/// Mutated files (bytes flipped, cut, repeated) are refused or read, never a panic.
#[test]
fn mutated_mesh_bytes_never_panic() {
    let mut stl = vec![b' '; 80];
    stl.extend_from_slice(&4u32.to_le_bytes());
    for t in [[0u8, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]] {
        stl.extend_from_slice(&[0u8; 12]);
        for v in t {
            let p = [
                [0.0f32, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            ][v as usize];
            p.iter().for_each(|c| stl.extend_from_slice(&c.to_le_bytes()));
        }
        stl.extend_from_slice(&[0, 0]);
    }
    let dae = br##"<COLLADA><library_geometries><geometry id="g"><mesh>
        <source id="p"><float_array id="a">0 0 0 1 0 0 0 1 0 0 0 1</float_array>
        <technique_common><accessor source="#a" count="4" stride="3"/></technique_common></source>
        <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
        <polylist><input semantic="VERTEX" source="#v" offset="0"/><vcount>3 3 3 3</vcount>
        <p>0 1 2 0 1 3 0 2 3 1 2 3</p></polylist></mesh></geometry></library_geometries>
        <library_visual_scenes><visual_scene id="s"><node><rotate>0 0 1 30</rotate>
        <instance_geometry url="#g"/></node></visual_scene></library_visual_scenes></COLLADA>"##;
    let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1/1 2/2 4/3\nf -4//1 -2//1 -1//1\nf 2 3 4\n";
    let mut rng = rand::rngs::SmallRng::seed_from_u64(7);
    for (format, original) in [
        (MeshFormat::Stl, &stl[..]),
        (MeshFormat::Collada, &dae[..]),
        (MeshFormat::Obj, &obj[..]),
    ] {
        assert!(
            TriangleMesh::from_bytes(original, format, [1.0; 3], Path::new("ok")).is_ok(),
            "{format:?}"
        );
        for _ in 0..400 {
            let mut bytes = original.to_vec();
            for _ in 0..rng.random_range(1..4) {
                let at = rng.random_range(0..bytes.len());
                match rng.random_range(0..4) {
                    0 => bytes[at] = rng.random(),
                    1 => bytes.truncate(at),
                    2 => bytes.insert(at, b"0123456789 -./<>#\n"[rng.random_range(0..18)]),
                    _ => {
                        let piece = bytes[at..].iter().take(40).copied().collect::<Vec<_>>();
                        bytes.splice(at..at, piece);
                    }
                }
                if bytes.is_empty() {
                    break;
                }
            }
            if let Ok(mesh) = TriangleMesh::from_bytes(&bytes, format, [1.0; 3], Path::new("m")) {
                assert!(
                    ConvexHull::from_mesh(&mesh).is_ok(),
                    "a mesh that loads has a hull"
                );
            }
        }
    }
}

/// `BASEPOSE_FUZZ_CASES` (default 300): the crafted files below are about this many kB.
fn fuzz_cases() -> usize {
    std::env::var("BASEPOSE_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(300)
}

const CUBE_POSITIONS: &str = "0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1";
const CUBE_TRIANGLES: &str = "0 2 1 0 3 2 4 5 6 4 6 7 0 1 5 0 5 4 1 2 6 1 6 5 2 3 7 2 7 6 3 0 4 3 4 7";

/// A `<geometry>` of the unit cube whose positions are read from the float array `array`.
fn cube_geometry(id: &str, array: &str) -> String {
    format!(
        r##"<geometry id="{id}"><mesh><source id="{id}-p"><technique_common><accessor source="#{array}" count="8" stride="3"/></technique_common></source><vertices id="{id}-v"><input semantic="POSITION" source="#{id}-p"/></vertices><triangles count="12"><input semantic="VERTEX" source="#{id}-v" offset="0"/><p>{CUBE_TRIANGLES}</p></triangles></mesh></geometry>"##
    )
}

fn collada(geometries: &str, nodes: &str, scene: &str) -> String {
    format!(
        r##"<?xml version="1.0"?><COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1"><library_geometries><geometry id="data"><mesh><source id="data-p"><float_array id="array">{CUBE_POSITIONS}</float_array></source></mesh></geometry>{geometries}</library_geometries><library_nodes>{nodes}</library_nodes><library_visual_scenes><visual_scene id="s">{scene}</visual_scene></library_visual_scenes><scene><instance_visual_scene url="#s"/></scene></COLLADA>"##
    )
}

/// Files that took time quadratic in their size (2.5 MB ones took 50 s, over 400 s and 290 s):
/// many sources reading one large array (parsed again for each), a node of many children
/// instanced many times (its children scanned again at each instance), and a `<lookat>` node
/// instanced many times (its subtree searched again each time). They read in linear time now (40
/// to 90 ms at 2.5 MB; this debug test took 208 s before); `BASEPOSE_FUZZ_CASES=20000` makes them
/// some 20 MB.
#[test]
fn crafted_collada_files_that_were_quadratic_read_in_linear_time() {
    let size = 1000 * fuzz_cases();
    let read = |text: &str| {
        let mesh =
            TriangleMesh::from_bytes(text.as_bytes(), MeshFormat::Collada, [1.0; 3], Path::new("c.dae"))
                .unwrap();
        (mesh.vertices().len(), mesh.triangles().len())
    };
    // Half the file a float array, half geometries reading their 8 positions from its start.
    let mut geometries = String::new();
    let mut scene = String::new();
    let mut count = 0;
    while geometries.len() + scene.len() < size / 2 {
        geometries += &cube_geometry(&format!("g{count}"), "array");
        scene += &format!(r##"<node><instance_geometry url="#g{count}"/></node>"##);
        count += 1;
    }
    let text = collada(&geometries, "", &scene).replacen(
        CUBE_POSITIONS,
        &format!("{CUBE_POSITIONS}{}", " 0.5".repeat(size / 8)),
        1,
    );
    assert_eq!(read(&text), (8 * count, 12 * count));
    // A node of many children, instanced by many nodes.
    let junk = "<extra/>".repeat(size / 16);
    let nodes = format!(r##"<node id="wide"><instance_geometry url="#cube"/>{junk}</node>"##);
    let instances = r##"<instance_node url="#wide"/>"##.repeat(size / 2 / 27);
    let text = collada(
        &cube_geometry("cube", "array"),
        &nodes,
        &format!("<node>{instances}</node>"),
    );
    assert_eq!(read(&text), (8 * (size / 54), 12 * (size / 54)));
    // A <lookat> node (refused only above a geometry) of a large subtree, instanced many times.
    let nodes =
        format!(r##"<node id="look"><lookat>0 0 1 0 0 0 0 1 0</lookat><extra>{junk}</extra></node>"##);
    let instances = r##"<instance_node url="#look"/>"##.repeat(size / 2 / 27);
    let scene = format!(r##"<node><instance_geometry url="#cube"/>{instances}</node>"##);
    let text = collada(&cube_geometry("cube", "array"), &nodes, &scene);
    assert_eq!(read(&text), (8, 12));
}

// --- Signed distances. ---

fn at(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::translation(x, y, z)
}

/// The contact between a at pose_a and b at pose_b, checked for the invariants every contact
/// has, and `contact_within` agreeing with it.
fn contact(a: &Shape, pa: &Isometry3<f64>, b: &Shape, pb: &Isometry3<f64>) -> Contact {
    let c = signed_distance(a, pa, b, pb).unwrap();
    assert!((c.normal.norm() - 1.0).abs() < 1e-12);
    let predicted = c.point_a + c.normal.into_inner() * c.distance;
    assert!((predicted - c.point_b).norm() < 1e-6, "{c:?}");
    let within = contact_within(a, pa, b, pb, c.distance.max(0.0) + 1e-6)
        .unwrap()
        .expect("within its own distance");
    assert!((within.distance - c.distance).abs() < 1e-9);
    if c.distance > 1e-3 {
        assert!(contact_within(a, pa, b, pb, c.distance - 1e-3).unwrap().is_none());
    }
    c
}

fn close(a: Point3<f64>, b: Point3<f64>, tolerance: f64) -> bool {
    (a - b).norm() < tolerance
}

#[test]
fn sphere_sphere_apart_and_overlapping() {
    let (a, b) = (Shape::sphere(1.0).unwrap(), Shape::sphere(0.5).unwrap());
    let c = contact(&a, &at(0.0, 0.0, 0.0), &b, &at(0.0, 3.0, 0.0));
    assert!((c.distance - 1.5).abs() < 1e-12);
    assert!((c.normal.into_inner() - Vector3::y()).norm() < 1e-12);
    assert!(
        close(c.point_a, Point3::new(0.0, 1.0, 0.0), 1e-12)
            && close(c.point_b, Point3::new(0.0, 2.5, 0.0), 1e-12)
    );
    let c = contact(&a, &at(0.0, 0.0, 0.0), &b, &at(1.2, 0.0, 0.0));
    assert!((c.distance + 0.3).abs() < 1e-12, "{c:?}");
    assert!((c.normal.into_inner() - Vector3::x()).norm() < 1e-12);
    assert!(
        close(c.point_a, Point3::new(1.0, 0.0, 0.0), 1e-12)
            && close(c.point_b, Point3::new(0.7, 0.0, 0.0), 1e-12)
    );
}

#[test]
fn box_sphere_by_face_edge_corner_and_inside() {
    let table = Shape::cuboid([2.0, 1.0, 0.5]).unwrap(); // half 1, 0.5, 0.25
    let ball = Shape::sphere(0.1).unwrap();
    let o = Isometry3::identity();
    let face = contact(&table, &o, &ball, &at(0.3, 0.2, 1.0));
    assert!((face.distance - 0.65).abs() < 1e-9);
    assert!((face.normal.into_inner() - Vector3::z()).norm() < 1e-9);
    assert!(close(face.point_a, Point3::new(0.3, 0.2, 0.25), 1e-9));
    assert!(close(face.point_b, Point3::new(0.3, 0.2, 0.9), 1e-9));
    // Beyond the edge x = 1, z = 0.25: the nearest point is on the edge.
    let edge = contact(&table, &o, &ball, &at(1.3, 0.0, 0.65));
    assert!((edge.distance - 0.4).abs() < 1e-9, "{edge:?}");
    assert!(close(edge.point_a, Point3::new(1.0, 0.0, 0.25), 1e-6));
    assert!((edge.normal.into_inner() - Vector3::new(0.6, 0.0, 0.8)).norm() < 1e-6);
    let corner = contact(&table, &o, &ball, &at(2.0, 1.5, 1.25));
    assert!((corner.distance - (3f64.sqrt() - 0.1)).abs() < 1e-9);
    assert!(close(corner.point_a, Point3::new(1.0, 0.5, 0.25), 1e-6));
    // Centre 0.05 below the top face: 0.15 deep, pushed out through the top.
    let sunk = contact(&table, &o, &ball, &at(0.0, 0.0, 0.2));
    assert!((sunk.distance + 0.15).abs() < 1e-9, "{sunk:?}");
    assert!((sunk.normal.into_inner() - Vector3::z()).norm() < 1e-9);
    assert!(close(sunk.point_a, Point3::new(0.0, 0.0, 0.25), 1e-9));
    assert!(close(sunk.point_b, Point3::new(0.0, 0.0, 0.1), 1e-9));
}

#[test]
fn box_box_apart_rotated_and_overlapping() {
    let cube = Shape::cuboid([1.0, 1.0, 1.0]).unwrap();
    let o = Isometry3::identity();
    let apart = contact(&cube, &o, &cube, &at(3.0, 0.2, -0.3));
    assert!((apart.distance - 2.0).abs() < 1e-9);
    assert!((apart.normal.into_inner() - Vector3::x()).norm() < 1e-9);
    assert!((apart.point_a.x - 0.5).abs() < 1e-9 && (apart.point_b.x - 2.5).abs() < 1e-9);
    // Turned 45 degrees about z, its edge points at the first cube's face x = 0.5.
    let turned = Isometry3::from_parts(
        Translation3::new(2.0, 0.0, 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_4),
    );
    let edge = contact(&cube, &o, &cube, &turned);
    assert!(
        (edge.distance - (1.5 - 0.5 * 2f64.sqrt())).abs() < 1e-9,
        "{edge:?}"
    );
    assert!((edge.point_b.x - (2.0 - 0.5 * 2f64.sqrt())).abs() < 1e-9 && edge.point_b.y.abs() < 1e-9);
    let overlap = contact(&cube, &o, &cube, &at(0.8, 0.1, 0.0));
    assert!((overlap.distance + 0.2).abs() < 1e-9, "{overlap:?}");
    assert!((overlap.normal.into_inner() - Vector3::x()).norm() < 1e-9);
}

#[test]
fn cylinder_sphere_by_side_cap_rim_and_inside() {
    // Radius 0.2, from z = -0.5 to 0.5, then stood at (1, 1, 0.5): z from 0 to 1.
    let can = Shape::cylinder(0.2, 1.0).unwrap();
    let pose = at(1.0, 1.0, 0.5);
    let ball = Shape::sphere(0.1).unwrap();
    let side = contact(&can, &pose, &ball, &at(1.0, 2.0, 0.3));
    assert!((side.distance - 0.7).abs() < 1e-9, "{side:?}");
    assert!((side.normal.into_inner() - Vector3::y()).norm() < 1e-6);
    assert!(close(side.point_a, Point3::new(1.0, 1.2, 0.3), 1e-5));
    let cap = contact(&can, &pose, &ball, &at(1.05, 1.0, 1.6));
    assert!((cap.distance - 0.5).abs() < 1e-9);
    assert!((cap.normal.into_inner() - Vector3::z()).norm() < 1e-6);
    assert!(close(cap.point_a, Point3::new(1.05, 1.0, 1.0), 1e-5));
    let rim = contact(&can, &pose, &ball, &at(1.5, 1.0, 1.4));
    assert!((rim.distance - 0.4).abs() < 1e-9, "{rim:?}");
    assert!(close(rim.point_a, Point3::new(1.2, 1.0, 1.0), 1e-5));
    let inside = contact(&can, &pose, &ball, &at(1.15, 1.0, 0.5));
    assert!((inside.distance + 0.15).abs() < 1e-6, "{inside:?}");
    assert!((inside.normal.into_inner() - Vector3::x()).norm() < 1e-4);
    // Lying along x: the side faces down.
    let lying = Isometry3::new(
        Vector3::new(0.0, 0.0, 0.2),
        Vector3::y() * std::f64::consts::FRAC_PI_2,
    );
    let floor = Shape::cuboid([10.0, 10.0, 0.1]).unwrap();
    let resting = contact(&can, &lying, &floor, &at(0.0, 0.0, -0.05));
    assert!(resting.distance.abs() < 1e-9, "{resting:?}");
}

#[test]
fn capsules_and_meshes_agree_with_their_analytic_shapes() {
    let capsule = Shape::capsule(0.1, 1.0).unwrap(); // segment z in [-0.5, 0.5]
    let ball = Shape::sphere(0.2).unwrap();
    let c = contact(&capsule, &Isometry3::identity(), &ball, &at(0.0, 0.0, 1.5));
    assert!((c.distance - 0.7).abs() < 1e-9);
    let c = contact(&capsule, &Isometry3::identity(), &ball, &at(0.6, 0.0, 0.2));
    assert!((c.distance - 0.3).abs() < 1e-9);
    let dir = scratch_dir("mesh-distance");
    let path = dir.join("cube.obj");
    std::fs::write(&path, CUBE_OBJ).unwrap();
    let mesh = Shape::mesh_file(&path, [1.0; 3]).unwrap();
    let cube = Shape::cuboid([1.0, 1.0, 1.0]).unwrap();
    let mut rng = rand::rngs::SmallRng::seed_from_u64(3);
    for _ in 0..50 {
        let p = at(
            rng.random_range(-2.0..3.0),
            rng.random_range(-2.0..3.0),
            rng.random_range(-2.0..3.0),
        );
        let from_mesh = contact(&mesh, &Isometry3::identity(), &ball, &p);
        let from_box = contact(&cube, &at(0.5, 0.5, 0.5), &ball, &p);
        assert!(
            (from_mesh.distance - from_box.distance).abs() < 1e-6,
            "{from_mesh:?} {from_box:?}"
        );
    }
}

#[test]
fn random_pairs_are_consistent_and_the_cheap_test_never_misses() {
    let shapes = [
        Shape::cuboid([0.3, 0.5, 0.2]).unwrap(),
        Shape::cylinder(0.15, 0.6).unwrap(),
        Shape::sphere(0.25).unwrap(),
        Shape::capsule(0.1, 0.4).unwrap(),
    ];
    let mut rng = rand::rngs::SmallRng::seed_from_u64(11);
    let random_pose = |rng: &mut rand::rngs::SmallRng| {
        Isometry3::new(
            Vector3::new(
                rng.random_range(-0.6..0.6),
                rng.random_range(-0.6..0.6),
                rng.random_range(-0.6..0.6),
            ),
            Vector3::new(
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
            ),
        )
    };
    let (mut apart, mut overlapping) = (0, 0);
    for _ in 0..400 {
        let a = &shapes[rng.random_range(0..4)];
        let b = &shapes[rng.random_range(0..4)];
        let (pa, pb) = (random_pose(&mut rng), random_pose(&mut rng));
        let c = contact(a, &pa, b, &pb);
        let swapped = signed_distance(b, &pb, a, &pa).unwrap();
        assert!((swapped.distance - c.distance).abs() < 1e-6, "{c:?} {swapped:?}");
        if c.distance > 0.0 {
            apart += 1;
        } else {
            overlapping += 1;
        }
    }
    assert!(
        apart > 50 && overlapping > 50,
        "{apart} apart, {overlapping} overlapping"
    );
}

#[test]
fn queries_on_separated_shapes_allocate_nothing() {
    let dir = scratch_dir("allocation");
    let path = dir.join("cube.obj");
    std::fs::write(&path, CUBE_OBJ).unwrap();
    let shapes = [
        Shape::cuboid([0.3, 0.5, 0.2]).unwrap(),
        Shape::cylinder(0.15, 0.6).unwrap(),
        Shape::sphere(0.25).unwrap(),
        Shape::capsule(0.1, 0.4).unwrap(),
        Shape::mesh_file(&path, [0.5; 3]).unwrap(),
    ];
    let turned = Isometry3::new(Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.3, 0.2, 0.1));
    for a in &shapes {
        for b in &shapes {
            for (x, max) in [(1.5, 2.0), (1.5, 0.1), (30.0, 1.0)] {
                let pose_b = Isometry3::new(Vector3::new(x, 0.2, -0.1), Vector3::new(-0.4, 0.1, 0.9));
                let (count, result) = allocations_of(|| contact_within(a, &turned, b, &pose_b, max));
                assert_eq!(
                    result.unwrap().is_some(),
                    x < 10.0 && max > 1.0,
                    "{a:?} {b:?} {x} {max}"
                );
                assert_eq!(count, 0, "{a:?} and {b:?} {x} m apart");
            }
        }
    }
}

#[test]
fn bad_query_arguments_are_refused() {
    let ball = Shape::sphere(0.1).unwrap();
    let o = Isometry3::identity();
    let err = contact_within(&ball, &o, &ball, &o, -1.0).unwrap_err();
    assert!(err.to_string().contains("max_distance"), "{err}");
    assert!(contact_within(&ball, &o, &ball, &o, f64::NAN).is_err());
    let err = signed_distance(&ball, &at(f64::NAN, 0.0, 0.0), &ball, &o).unwrap_err();
    assert!(
        matches!(err, Error::InvalidPose { ref what, .. } if what == "pose_a"),
        "{err}"
    );
}

// --- URIs. ---

#[test]
fn package_uris_are_found_in_package_folders_and_ros_package_path() {
    let dir = scratch_dir("uri");
    let touch = |relative: &str| {
        let path = dir.join(relative);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, b"").unwrap();
        path
    };
    let in_share = touch("share/robot_a/meshes/a.stl");
    let in_ws = touch("ws/src/robot_b/meshes/b.dae");
    let beside = touch("urdf/meshes/c.obj");
    let absolute = touch("elsewhere/d.stl");
    let ros_path = std::env::join_paths([dir.join("ws/src/robot_b"), dir.join("nothing")]).unwrap();
    let resolver = UriResolver::default()
        .with_base_dir(dir.join("urdf"))
        .with_package_dirs([dir.join("share")])
        .with_ros_package_path(Some(&ros_path));
    assert_eq!(
        resolver.resolve("package://robot_a/meshes/a.stl").unwrap(),
        in_share
    );
    // ROS_PACKAGE_PATH naming the package's own folder.
    assert_eq!(resolver.resolve("package://robot_b/meshes/b.dae").unwrap(), in_ws);
    assert_eq!(resolver.resolve("meshes/c.obj").unwrap(), beside);
    assert_eq!(resolver.resolve(absolute.to_str().unwrap()).unwrap(), absolute);
    let uri = format!("file://{}", absolute.display());
    assert_eq!(resolver.resolve(&uri).unwrap(), absolute);
    let err = resolver.resolve("package://robot_a/meshes/z.stl").unwrap_err();
    let Error::MeshNotFound { uri, tried } = &err else {
        panic!("{err}")
    };
    assert_eq!(uri, "package://robot_a/meshes/z.stl");
    let expected: Vec<PathBuf> = vec![
        dir.join("share/robot_a/meshes/z.stl"),
        dir.join("ws/src/robot_b/robot_a/meshes/z.stl"),
        dir.join("nothing/robot_a/meshes/z.stl"),
    ];
    assert_eq!(tried, &expected);
    for path in &expected {
        assert!(err.to_string().contains(path.to_str().unwrap()), "{err}");
    }
    // A folder is not a mesh.
    assert!(resolver.resolve("package://robot_a/meshes").is_err());
    let nowhere = UriResolver::default()
        .resolve("package://robot_a/meshes/a.stl")
        .unwrap_err();
    assert!(
        nowhere.to_string().contains("no package folders were given"),
        "{nowhere}"
    );
}

#[test]
fn the_shared_packages_resolve_as_ros_would() {
    let Some(root) = packages() else { return };
    let resolver = UriResolver::default().with_package_dirs([&root]);
    let path = resolver
        .resolve("package://pr2_description/meshes/base_v0/base_L.stl")
        .unwrap();
    assert_eq!(path, root.join("pr2_description/meshes/base_v0/base_L.stl"));
    let as_package =
        UriResolver::default().with_ros_package_path(Some(root.join("pr2_description").as_os_str()));
    assert_eq!(
        as_package
            .resolve("package://pr2_description/meshes/base_v0/base_L.stl")
            .unwrap(),
        path
    );
}
