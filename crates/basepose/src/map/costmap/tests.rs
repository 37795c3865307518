//! Unit tests of the costmap: the grid layout, the outside ring, thresholds, inflation, bad
//! geometry and the bisection.

use super::*;

fn lone_obstacle(width: usize, height: usize, row: usize, col: usize) -> Costmap {
    let mut data = vec![0i8; width * height];
    data[row * width + col] = 100;
    Costmap::from_occupancy(width, height, 0.5, [-1.0, 2.0], &data).unwrap()
}

#[test]
fn cells_follow_the_occupancy_grid_layout() {
    let map = lone_obstacle(4, 3, 2, 1);
    // Row 2 is the highest y: y in [3.0, 3.5); column 1: x in [-0.5, 0.0).
    assert_eq!(map.cell_at(-0.25, 3.25), Some((2, 1)));
    assert!(!map.is_free(-0.25, 3.25));
    assert_eq!(map.cell_state(2, 1), Some(CellState::Occupied));
    assert_eq!(map.cell_state(0, 1), Some(CellState::Free));
    assert_eq!(map.cell_center(2, 1), [-0.25, 3.25]);
    assert_eq!(map.cell_at(-1.0, 2.0), Some((0, 0)));
    assert_eq!(map.cell_at(1.0, 2.0), None); // x = ox + width res is outside
    assert_eq!(map.cell_at(f64::NAN, 2.0), None);
    assert_eq!(map.extent(), [-1.0, 1.0, 2.0, 3.5]);
}

#[test]
fn the_outside_is_an_obstacle_ring() {
    let map = Costmap::from_occupancy(5, 5, 0.1, [0.0, 0.0], &[0; 25]).unwrap();
    let field = map.distance_field();
    assert!((field[0] - 0.1).abs() < 1e-12);
    assert!((field[2 * 5 + 2] - 0.3).abs() < 1e-12);
    assert_eq!(map.distance(-0.05, 0.25), 0.0);
    assert!(!map.is_free(0.6, 0.2));
}

#[test]
fn unknown_and_thresholded_cells_are_obstacles() {
    let map = Costmap::from_occupancy(4, 1, 1.0, [0.0, 0.0], &[-1, 64, 65, 0]).unwrap();
    assert!(!map.is_free(0.5, 0.5));
    assert!(map.is_free(1.5, 0.5));
    assert!(!map.is_free(2.5, 0.5));
    assert!(map.is_free(3.5, 0.5));
    assert_eq!(map.cell_state(0, 0), Some(CellState::Unknown));
}

#[test]
fn inflation_frees_only_beyond_the_radius() {
    let map = lone_obstacle(21, 21, 10, 10);
    let centre = map.cell_center(10, 10);
    let inflated = map.inflate(1.5, 0.5).unwrap();
    assert_eq!(inflated.inflation_radius(), 2.0);
    // Cell centres 2.0 m and 2.5 m to the right of the obstacle's centre: their clearance is
    // that less half a cell diagonal (the obstacle cell's area reaches that far).
    let half_diagonal = 0.5 * std::f64::consts::FRAC_1_SQRT_2;
    assert!((inflated.clearance(centre[0] + 2.5, centre[1]) - (2.5 - half_diagonal)).abs() < 1e-12);
    assert!(!inflated.is_free(centre[0] + 2.0, centre[1]));
    assert!(inflated.is_free(centre[0] + 2.5, centre[1]));
    assert_eq!(inflated.cost(centre[0] + 2.0, centre[1]), 1.0);
    let cost = inflated.cost(centre[0] + 2.5, centre[1]);
    assert!((cost - (-COST_DECAY * (0.5 - half_diagonal)).exp()).abs() < 1e-12);
    // Off the cell centre the point's own offset counts too.
    let off = inflated.clearance(centre[0] + 2.5 + 0.2, centre[1]);
    assert!((off - (2.5 - 0.2 - half_diagonal)).abs() < 1e-12);
    // Inflating again replaces the radius and shares the grid.
    let again = inflated.inflate(0.1, 0.0).unwrap();
    assert_eq!(again.inflation_radius(), 0.1);
    assert!(Arc::ptr_eq(&again.grid, &map.grid));
}

#[test]
fn bad_geometry_is_refused_with_the_value() {
    let err = Costmap::from_occupancy(0, 3, 0.1, [0.0, 0.0], &[]).unwrap_err();
    assert!(matches!(err, Error::EmptyCostmap { width: 0, height: 3 }));
    let err = Costmap::from_bools(1, 1, -0.1, [0.0, 0.0], &[false]).unwrap_err();
    assert!(matches!(err, Error::InvalidResolution { resolution } if resolution == -0.1));
    let err = Costmap::from_bools(1, 1, f64::NAN, [0.0, 0.0], &[false]).unwrap_err();
    assert!(matches!(err, Error::InvalidResolution { .. }));
    let err = Costmap::from_bools(1, 1, 0.1, [f64::INFINITY, 0.0], &[false]).unwrap_err();
    assert!(matches!(err, Error::NonFiniteOrigin { .. }));
    let err = Costmap::from_occupancy(2, 2, 0.1, [0.0, 0.0], &[0; 3]).unwrap_err();
    assert!(matches!(
        err,
        Error::CostmapDataLength {
            expected: 4,
            actual: 3,
            ..
        }
    ));
    let err = Costmap::from_occupancy(2, 1, 0.1, [0.0, 0.0], &[0, 101]).unwrap_err();
    assert!(matches!(err, Error::OccupancyOutOfRange { index: 1, value: 101 }));
    let map = lone_obstacle(3, 3, 1, 1);
    assert!(matches!(map.inflate(-1.0, 0.0), Err(Error::InvalidValue { .. })));
    assert!(matches!(
        map.inflate(0.1, f64::NAN),
        Err(Error::InvalidValue { .. })
    ));
}

#[test]
fn bisection_stops_at_the_inflated_boundary() {
    let map = lone_obstacle(41, 41, 20, 20).inflate(2.0, 0.0).unwrap();
    let c = map.cell_center(20, 20);
    let from = [c[0] - 8.0, c[1]];
    let to = [c[0], c[1]];
    let s = map.free_fraction(from, to, 1e-3);
    let x = from[0] + s * 8.0;
    assert!(map.is_free(x, c[1]));
    assert!(!map.is_free(x + 1e-3, c[1]));
    assert_eq!(map.free_fraction(from, [c[0] - 5.0, c[1]], 1e-3), 1.0);
    assert_eq!(map.free_fraction(to, to, 1e-3), 0.0);
    let s = map.free_fraction(from, to, 0.0);
    assert!(map.is_free(from[0] + s * 8.0, c[1]));
    assert_eq!(map.free_fraction([f64::NAN, 0.0], to, 1e-3), 0.0);
}
