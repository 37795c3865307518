//! Costmaps end to end: the real nav2 maps, map files written here in every supported format,
//! the distance field against brute force, and the errors for broken map files.

mod common;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use basepose::{initial_pose, CellState, Costmap, Error, Footprint, InitialPoseOptions};
use rand::{rngs::SmallRng, Rng, SeedableRng};

/// nav2's published maps in `<shared>/maps`, `None` (the test skips) when the folder is absent.
fn maps_dir() -> Option<PathBuf> {
    common::shared_file("maps")
}

/// A fresh empty folder under the system temp folder, unique per test.
fn scratch_dir(name: &str) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("basepose-costmap-{}-{name}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A P5 PGM read the simplest way that works for these files (header lines, `#` lines skipped).
fn read_pgm(path: &Path) -> (usize, usize, Vec<u8>) {
    let bytes = std::fs::read(path).unwrap();
    let mut fields = Vec::new();
    let mut pos = 0;
    while fields.len() < 4 {
        let end = pos + bytes[pos..].iter().position(|&b| b == b'\n').unwrap();
        let line = std::str::from_utf8(&bytes[pos..end]).unwrap();
        if !line.starts_with('#') {
            fields.extend(line.split_whitespace().map(String::from));
        }
        pos = end + 1;
    }
    assert_eq!(fields[0], "P5");
    let (w, h) = (fields[1].parse().unwrap(), fields[2].parse().unwrap());
    (w, h, bytes[pos..pos + w * h].to_vec())
}

#[test]
fn the_nav2_maps_read_as_map_server_reads_them() {
    // (name, size, resolution, origin, free_thresh); occupied_thresh is 0.65 and negate 0 in all.
    let maps = [
        ("depot", (604, 307), 0.05, [0.0, 0.0], 0.25),
        ("warehouse", (1006, 1674), 0.03, [-15.1, -25.0], 0.1),
        ("tb3_sandbox", (384, 384), 0.05, [-10.0, -10.0], 0.196),
    ];
    let Some(dir) = maps_dir() else {
        return;
    };
    for (name, (w, h), resolution, origin, free_thresh) in maps {
        let map = Costmap::from_ros_map(dir.join(format!("{name}.yaml"))).unwrap();
        assert_eq!((map.width(), map.height()), (w, h), "{name}");
        assert_eq!(map.resolution(), resolution);
        assert_eq!(map.origin(), origin);
        let (pw, ph, pixels) = read_pgm(&dir.join(format!("{name}.pgm")));
        assert_eq!((pw, ph), (w, h));
        let mut counts = [0usize; 3];
        for (i, &pixel) in pixels.iter().enumerate() {
            let (image_row, col) = (i / w, i % w);
            let occ = (255.0 - f64::from(pixel)) / 255.0;
            let expected = if occ > 0.65 {
                100
            } else if occ < free_thresh {
                0
            } else {
                -1
            };
            let row = h - 1 - image_row;
            assert_eq!(map.occupancy()[row * w + col], expected, "{name} pixel {i}");
            counts[match expected {
                0 => 0,
                100 => 1,
                _ => 2,
            }] += 1;
        }
        // depot has no unknown cells; the other two have all three kinds.
        assert!(
            counts[0] > 0 && counts[1] > 0,
            "{name}: free and occupied cells occur: {counts:?}"
        );
    }
}

#[test]
fn the_distance_field_matches_brute_force() {
    let mut rng = SmallRng::seed_from_u64(11);
    for trial in 0..60 {
        let (w, h) = (rng.random_range(1..30), rng.random_range(1..30));
        let res = rng.random_range(0.01..0.5);
        let data: Vec<i8> = (0..w * h)
            .map(|_| match rng.random_range(0..20) {
                0 => 100,
                1 => -1,
                2 => 70,
                3 => 30,
                _ => 0,
            })
            .collect();
        let map = Costmap::from_occupancy(w, h, res, [1.0, -2.0], &data).unwrap();
        // Obstacles: occupied (>= 65) and unknown cells, and the ring just outside the grid.
        let mut obstacles = Vec::new();
        for r in -1..=h as i64 {
            for c in -1..=w as i64 {
                let outside = r < 0 || c < 0 || r == h as i64 || c == w as i64;
                if outside || {
                    let v = data[r as usize * w + c as usize];
                    !(0..65).contains(&v)
                } {
                    obstacles.push((r, c));
                }
            }
        }
        for r in 0..h {
            for c in 0..w {
                let brute = obstacles
                    .iter()
                    .map(|&(orow, ocol)| {
                        (((r as i64 - orow).pow(2) + (c as i64 - ocol).pow(2)) as f64).sqrt() * res
                    })
                    .fold(f64::INFINITY, f64::min);
                let fast = map.distance_field()[r * w + c];
                assert!(
                    (fast - brute).abs() < 1e-9,
                    "trial {trial}, cell ({r}, {c}): {fast} vs {brute}"
                );
                let [x, y] = map.cell_center(r, c);
                assert_eq!(map.distance(x, y), fast);
            }
        }
    }
}

#[test]
fn a_lone_obstacle_is_inflated_by_radius_plus_margin() {
    let (n, res) = (41, 0.1);
    let mut obstacles = vec![false; n * n];
    obstacles[20 * n + 20] = true;
    let map = Costmap::from_bools(n, n, res, [0.0, 0.0], &obstacles).unwrap();
    let footprint = Footprint::polygon(&[[0.3, 0.2], [-0.3, 0.2], [-0.3, -0.2], [0.3, -0.2]]).unwrap();
    let inflated = map.inflate_footprint(&footprint, 0.12).unwrap();
    let limit = 0.13f64.sqrt() + 0.12;
    assert!((inflated.inflation_radius() - limit).abs() < 1e-12);
    let [ox, oy] = map.cell_center(20, 20);
    for r in 5..36 {
        for c in 5..36 {
            let [x, y] = map.cell_center(r, c);
            let d = (x - ox).hypot(y - oy);
            // Conservative: the obstacle cell's area reaches half a cell diagonal from its centre.
            let clear = d - res * std::f64::consts::FRAC_1_SQRT_2;
            assert_eq!(inflated.is_free(x, y), clear > limit, "cell ({r}, {c}) at {d} m");
        }
    }
}

/// The distance from `(x, y)` to the square area of cell (row, col).
fn distance_to_cell(map: &Costmap, x: f64, y: f64, row: usize, col: usize) -> f64 {
    let [cx, cy] = map.cell_center(row, col);
    let half = 0.5 * map.resolution();
    let dx = ((x - cx).abs() - half).max(0.0);
    let dy = ((y - cy).abs() - half).max(0.0);
    dx.hypot(dy)
}

/// Never optimistic: over random obstacle layouts, resolutions, inflation radii and query points
/// (anywhere in a cell, not only at centres), no point reported free lies within the inflation
/// radius of an obstacle cell's area or of the map's outside.
#[test]
fn no_point_reported_free_is_closer_than_the_radius_to_any_obstacle_area() {
    let mut rng = SmallRng::seed_from_u64(17);
    let mut free_points = 0;
    for _ in 0..60 {
        let (w, h) = (rng.random_range(3..30), rng.random_range(3..30));
        let res = [0.01, 0.05, 0.1, 0.5][rng.random_range(0..4)];
        let density = rng.random_range(0.0..0.15);
        let cells: Vec<bool> = (0..w * h).map(|_| rng.random_bool(density)).collect();
        let origin = [rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0)];
        let radius = rng.random_range(0.0..6.0) * res;
        let map = Costmap::from_bools(w, h, res, origin, &cells)
            .unwrap()
            .inflate(radius, 0.0)
            .unwrap();
        let [xmin, xmax, ymin, ymax] = map.extent();
        for _ in 0..300 {
            let (x, y) = (rng.random_range(xmin..xmax), rng.random_range(ymin..ymax));
            if !map.is_free(x, y) {
                continue;
            }
            free_points += 1;
            let to_outside = (x - xmin).min(xmax - x).min(y - ymin).min(ymax - y);
            assert!(
                to_outside > radius,
                "({x}, {y}) is {to_outside} m from the map's edge"
            );
            for r in 0..h {
                for c in 0..w {
                    if cells[r * w + c] {
                        let d = distance_to_cell(&map, x, y, r, c);
                        assert!(
                            d > radius,
                            "({x}, {y}) is {d} m from cell ({r}, {c}), radius {radius}"
                        );
                    }
                }
            }
        }
    }
    assert!(
        free_points > 1000,
        "the layouts leave enough free points: {free_points}"
    );
}

#[test]
fn bisection_truncates_a_step_into_an_inflated_obstacle() {
    let (n, res) = (60, 0.05);
    let mut obstacles = vec![false; n * n];
    for r in 25..35 {
        for c in 25..35 {
            obstacles[r * n + c] = true;
        }
    }
    let map = Costmap::from_bools(n, n, res, [-1.5, -1.5], &obstacles)
        .unwrap()
        .inflate(0.2, 0.05)
        .unwrap();
    let mut rng = SmallRng::seed_from_u64(3);
    let mut truncated = 0;
    for _ in 0..500 {
        let from = [rng.random_range(-1.4..1.4), rng.random_range(-1.4..1.4)];
        let to = [
            from[0] + rng.random_range(-0.3..0.3),
            from[1] + rng.random_range(-0.3..0.3),
        ];
        if !map.is_free(from[0], from[1]) {
            continue;
        }
        let s = map.free_fraction(from, to, 1e-3);
        let point = [from[0] + s * (to[0] - from[0]), from[1] + s * (to[1] - from[1])];
        assert!(map.is_free(point[0], point[1]), "{from:?} -> {to:?}: s = {s}");
        if s < 1.0 {
            truncated += 1;
            let length = (to[0] - from[0]).hypot(to[1] - from[1]);
            let ds = 1e-3 / length;
            let beyond = [
                point[0] + ds * (to[0] - from[0]),
                point[1] + ds * (to[1] - from[1]),
            ];
            assert!(!map.is_free(beyond[0], beyond[1]), "within 1 mm of the boundary");
        }
    }
    assert!(truncated > 20, "enough steps hit the obstacle: {truncated}");
}

#[test]
fn initial_pose_on_a_real_map() {
    let Some(dir) = maps_dir() else {
        return;
    };
    let map = Costmap::from_ros_map(dir.join("tb3_sandbox.yaml"))
        .unwrap()
        .inflate(0.22, 0.05)
        .unwrap();
    // The object at the cell with the most clearance, so that some samples are free.
    let field = map.distance_field();
    let best = (0..field.len()).fold(0, |b, i| if field[i] > field[b] { i } else { b });
    let (r, c) = (best / map.width(), best % map.width());
    assert!(field[best] > 0.6, "clearance {}", field[best]);
    let object = map.cell_center(r, c);
    let start = initial_pose(&map, object, &InitialPoseOptions::default()).unwrap();
    let chosen = start.samples[start.chosen];
    assert!(chosen.free && map.is_free(start.pose[0], start.pose[1]));
    assert!(start
        .samples
        .iter()
        .filter(|s| s.free)
        .all(|s| s.distance <= chosen.distance));
}

// --- Map files written by the tests. ---

fn write_yaml(dir: &Path, image: &str, extra: &str) -> PathBuf {
    let path = dir.join("map.yaml");
    let text = format!(
        "image: {image}\nresolution: 0.1\norigin: [1.0, 2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n{extra}"
    );
    std::fs::write(&path, text).unwrap();
    path
}

fn write_png(
    path: &Path,
    width: u32,
    height: u32,
    colour: png::ColorType,
    depth: png::BitDepth,
    data: &[u8],
) {
    let file = std::fs::File::create(path).unwrap();
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    encoder.set_color(colour);
    encoder.set_depth(depth);
    encoder.write_header().unwrap().write_image_data(data).unwrap();
}

/// The three rows of the test image, top first: black, mid grey (unknown), white.
const GREYS: [u8; 3] = [0, 128, 255];
/// Their OccupancyGrid reading, row 0 (the image's bottom row) first.
const EXPECTED: [i8; 6] = [0, 0, -1, -1, 100, 100];

#[test]
fn every_png_colour_type_reads_like_the_pgm() {
    let dir = scratch_dir("png");
    let grey: Vec<u8> = GREYS.iter().flat_map(|&g| [g, g]).collect();
    let cases: Vec<(&str, png::ColorType, png::BitDepth, Vec<u8>)> = vec![
        (
            "grey.png",
            png::ColorType::Grayscale,
            png::BitDepth::Eight,
            grey.clone(),
        ),
        (
            "grey16.png",
            png::ColorType::Grayscale,
            png::BitDepth::Sixteen,
            grey.iter().flat_map(|&g| [g, g]).collect(),
        ),
        (
            "rgb.png",
            png::ColorType::Rgb,
            png::BitDepth::Eight,
            grey.iter().flat_map(|&g| [g, g, g]).collect(),
        ),
        (
            "rgba.png",
            png::ColorType::Rgba,
            png::BitDepth::Eight,
            grey.iter().flat_map(|&g| [g, g, g, 255]).collect(),
        ),
    ];
    for (name, colour, depth, data) in cases {
        write_png(&dir.join(name), 2, 3, colour, depth, &data);
        let map = Costmap::from_ros_map(write_yaml(&dir, name, "")).unwrap();
        // Opaque alpha joins the average in trinary mode: mid grey 128 becomes
        // (3 * 128 + 255) / 4 = 159.75, occ 0.37, still unknown; black becomes occ 0.75.
        assert_eq!(map.occupancy(), EXPECTED, "{name}");
        assert_eq!(map.origin(), [1.0, 2.0]);
    }
    // A palette image: indices 0, 1, 2 into black, mid grey, white.
    let file = std::fs::File::create(dir.join("palette.png")).unwrap();
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), 2, 3);
    encoder.set_color(png::ColorType::Indexed);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_palette(GREYS.iter().flat_map(|&g| [g, g, g]).collect::<Vec<u8>>());
    encoder
        .write_header()
        .unwrap()
        .write_image_data(&[0, 0, 1, 1, 2, 2])
        .unwrap();
    let map = Costmap::from_ros_map(write_yaml(&dir, "palette.png", "")).unwrap();
    assert_eq!(map.occupancy(), EXPECTED, "palette.png");
    let mut pgm = b"P5\n# comment\n2 3\n255\n".to_vec();
    pgm.extend(&grey);
    std::fs::write(dir.join("map.pgm"), pgm).unwrap();
    let map = Costmap::from_ros_map(write_yaml(&dir, "map.pgm", "mode: trinary\n")).unwrap();
    assert_eq!(map.occupancy(), EXPECTED);
    let ascii = "P2\n2 3\n255\n0 0\n128 128\n255 255\n";
    std::fs::write(dir.join("ascii.pgm"), ascii).unwrap();
    let map = Costmap::from_ros_map(write_yaml(&dir, "ascii.pgm", "")).unwrap();
    assert_eq!(map.occupancy(), EXPECTED);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn alpha_and_modes_follow_map_server() {
    let dir = scratch_dir("alpha");
    // Grey + alpha, one row: (white, transparent), (white, opaque), (grey 140, opaque).
    write_png(
        &dir.join("ga.png"),
        3,
        1,
        png::ColorType::GrayscaleAlpha,
        png::BitDepth::Eight,
        &[255, 0, 255, 255, 140, 255],
    );
    let trinary = Costmap::from_ros_map(write_yaml(&dir, "ga.png", "")).unwrap();
    // Transparent white: (3 * 255 + 0) / 4 -> occ 0.25, not < free_thresh -> unknown.
    assert_eq!(trinary.occupancy(), [-1, 0, -1]);
    let scale = Costmap::from_ros_map(write_yaml(&dir, "ga.png", "mode: scale\n")).unwrap();
    // Transparent -> unknown; 140 -> (0.451 - 0.25) / 0.4 * 100 = 50.2 -> 50.
    assert_eq!(scale.occupancy(), [-1, 0, 50]);
    assert_eq!(scale.cell_state(0, 2), Some(CellState::Free));
    // Raw: the pixel value itself where it is 0..=100 (alpha plays no part), -1 elsewhere.
    write_png(
        &dir.join("raw.png"),
        4,
        1,
        png::ColorType::Grayscale,
        png::BitDepth::Eight,
        &[0, 37, 100, 101],
    );
    let raw = Costmap::from_ros_map(write_yaml(&dir, "raw.png", "mode: raw\n")).unwrap();
    assert_eq!(raw.occupancy(), [0, 37, 100, -1]);
    // negate: 1 (or true) swaps black and white.
    for negate in ["1", "true"] {
        let yaml = dir.join("negate.yaml");
        let text = format!("image: raw.png\nresolution: 1\norigin: [0, 0, 0]\nnegate: {negate}\noccupied_thresh: 0.65\nfree_thresh: 0.25\n");
        std::fs::write(&yaml, text).unwrap();
        assert_eq!(Costmap::from_ros_map(&yaml).unwrap().occupancy(), [0, 0, -1, -1]);
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn broken_map_files_are_named_in_the_error() {
    let dir = scratch_dir("broken");
    std::fs::write(dir.join("ok.pgm"), b"P5 1 1 255\n\xff").unwrap();
    let cases: Vec<(&str, &str)> = vec![
        ("image: ok.pgm\nresolution: [1\n", "malformed map YAML"),
        ("- a\n- b\n", "not a mapping"),
        ("resolution: 0.1\n", "no \"image\" key"),
        (
            "image: ok.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\nfree_thresh: 0.2\n",
            "no \"occupied_thresh\" key",
        ),
        (
            "image: ok.pgm\nresolution: 0\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.6\nfree_thresh: 0.2\n",
            "resolution\" is 0",
        ),
        (
            "image: ok.pgm\nresolution: abc\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.6\nfree_thresh: 0.2\n",
            "\"abc\"",
        ),
        (
            "image: ok.pgm\nresolution: 0.1\norigin: [0, 0]\nnegate: 0\noccupied_thresh: 0.6\nfree_thresh: 0.2\n",
            "[0, 0]",
        ),
        (
            "image: ok.pgm\nresolution: 0.1\norigin: [0, 0, 0.5]\nnegate: 0\noccupied_thresh: 0.6\nfree_thresh: 0.2\n",
            "origin yaw is 0.5",
        ),
        (
            "image: ok.pgm\nresolution: 1e300\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.6\nfree_thresh: 0.2\n",
            "must be positive and at most 1000 m",
        ),
        (
            "image: ok.pgm\nresolution: 0.1\norigin: [1e300, 0, 0]\nnegate: 0\noccupied_thresh: 0.6\nfree_thresh: 0.2\n",
            "within +-1e6 m",
        ),
        (
            "image: ok.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: maybe\noccupied_thresh: 0.6\nfree_thresh: 0.2\n",
            "\"maybe\"",
        ),
        (
            "image: ok.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.6\nfree_thresh: 0.2\nmode: Trinary\n",
            "unsupported mode \"Trinary\"; valid modes: trinary, scale, raw",
        ),
    ];
    for (i, (yaml, expected)) in cases.iter().enumerate() {
        let path = dir.join(format!("case{i}.yaml"));
        std::fs::write(&path, yaml).unwrap();
        let message = Costmap::from_ros_map(&path).unwrap_err().to_string();
        assert!(
            message.contains(expected),
            "case {i}: {message:?} should mention {expected:?}"
        );
        assert!(
            message.contains(&format!("case{i}.yaml")),
            "case {i}: {message:?} names the file"
        );
    }
    // Missing files are I/O errors naming the path.
    let err = Costmap::from_ros_map(dir.join("nothing.yaml")).unwrap_err();
    assert!(
        matches!(&err, Error::Io { path, .. } if path.ends_with("nothing.yaml")),
        "{err}"
    );
    let err = Costmap::from_ros_map(write_yaml(&dir, "missing.pgm", "")).unwrap_err();
    assert!(
        matches!(&err, Error::Io { path, .. } if path.ends_with("missing.pgm")),
        "{err}"
    );
    std::fs::write(dir.join("bad.pgm"), b"P5\n2 2\n255\n\x00").unwrap();
    let err = Costmap::from_ros_map(write_yaml(&dir, "bad.pgm", "")).unwrap_err();
    assert!(matches!(&err, Error::MapImage { .. }), "{err}");
    assert!(
        err.to_string().contains("bad.pgm") && err.to_string().contains("truncated"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(dir);
}
