use super::wrap::wrap_candidates;
use super::*;

fn square(n: usize) -> heapless::Vec<[f32; 3], 4096> {
    // n x n grid over the unit square at 0.01 m spacing, plus heights.
    let mut pts = heapless::Vec::new();
    for i in 0..n {
        for j in 0..n {
            let _ = pts.push([i as f32 * 0.01, j as f32 * 0.01, 0.02]);
        }
    }
    pts
}

#[test]
fn hull_of_grid_is_its_four_corners() {
    let pts = square(10);
    let hull = Hull::from_points(&pts).unwrap();
    assert_eq!(hull.vertices().len(), 4);
    assert!((hull.area() - 0.09 * 0.09).abs() < 1e-7);
}

#[test]
fn a_hull_holds_strictly_its_interior_only() {
    // A 4 cm by 2 cm rectangle at (0.1, 0.2) and a triangle: inside, on an edge, at a corner,
    // outside beside each edge; a segment holds nothing, not even its own midpoint.
    let rect = [
        [0.1, 0.2, 0.0],
        [0.14, 0.2, 0.0],
        [0.14, 0.22, 0.0],
        [0.1, 0.22, 0.0],
    ];
    let hull = Hull::from_points(&rect).unwrap();
    let at = |x: f32, y: f32| hull.holds_strictly(V2::new(x, y));
    assert!(at(0.12, 0.21) && at(0.1001, 0.2001) && at(0.1399, 0.2199));
    for (x, y) in [
        (0.12, 0.2),
        (0.14, 0.21),
        (0.12, 0.22),
        (0.1, 0.21),
        (0.1, 0.2),
    ] {
        assert!(!at(x, y), "on the boundary: {x} {y}");
    }
    for (x, y) in [
        (0.12, 0.19),
        (0.15, 0.21),
        (0.12, 0.23),
        (0.09, 0.21),
        (0.2, 0.3),
    ] {
        assert!(!at(x, y), "outside: {x} {y}");
    }
    let tri = Hull::from_points(&[[0.0, 0.0, 0.0], [0.04, 0.0, 0.0], [0.0, 0.03, 0.0]]).unwrap();
    assert!(tri.holds_strictly(V2::new(0.01, 0.01)));
    // Beyond the hypotenuse, inside the box: only the third edge rules it out.
    assert!(!tri.holds_strictly(V2::new(0.03, 0.02)));
    let seg = Hull::from_points(&[[0.0, 0.0, 0.0], [0.02, 0.0, 0.0]]).unwrap();
    assert!(!seg.holds_strictly(V2::new(0.01, 0.0)));
}

#[test]
fn collinear_points_give_a_segment() {
    let pts = [[0.0, 0.0, 0.0], [0.01, 0.0, 0.0], [0.02, 0.0, 0.0]];
    let hull = Hull::from_points(&pts).unwrap();
    assert_eq!(hull.vertices(), &[[0.0, 0.0], [0.02, 0.0]]);
    assert_eq!(hull.area(), 0.0);
}

#[test]
fn coincident_points_have_no_hull() {
    let pts = [[0.1, 0.1, 0.0], [0.1, 0.1, 0.05]];
    assert!(Hull::from_points(&pts).is_none());
}

#[test]
fn circle_with_many_vertices_falls_back_to_an_enclosing_polygon() {
    let mut pts: heapless::Vec<[f32; 3], 256> = heapless::Vec::new();
    for k in 0..200 {
        let a = k as f32 * core::f32::consts::TAU / 200.0;
        let _ = pts.push([0.05 * libm::cosf(a), 0.05 * libm::sinf(a), 0.0]);
    }
    let hull = Hull::from_points(&pts).unwrap();
    assert_eq!(hull.vertices().len(), HULL_CAPACITY);
    // Encloses every point, and exceeds the circle by less than 1 %.
    for p in &pts {
        for k in 0..64 {
            let n = crate::geometry::direction(k as f32 * 0.1);
            assert!(hull.support(n) >= p[0] * n.x + p[1] * n.y - 1e-7);
        }
    }
    for v in hull.vertices() {
        assert!(libm::sqrtf(v[0] * v[0] + v[1] * v[1]) < 0.0505);
    }
}

fn xy(points: &[[f32; 3]]) -> impl Iterator<Item = [f32; 2]> + Clone + '_ {
    points.iter().map(|p| [p[0], p[1]])
}

fn start(points: &[[f32; 3]]) -> [f32; 2] {
    let min = |a: [f32; 2], b: [f32; 2]| if (b[0], b[1]) < (a[0], a[1]) { b } else { a };
    xy(points).fold([f32::INFINITY; 2], min)
}

/// `n` points on a circle of radius `r` about `centre`, then `rings` inner rings of `n`.
fn disc(centre: [f32; 2], r: f32, n: usize, rings: usize) -> heapless::Vec<[f32; 3], 256> {
    let mut pts = heapless::Vec::new();
    for ring in 0..=rings {
        let radius = r * (rings + 1 - ring) as f32 / (rings + 1) as f32;
        for k in 0..n {
            let t = (k as f32 + 0.37 * ring as f32) * core::f32::consts::TAU / n as f32;
            let p = [
                centre[0] + radius * libm::cosf(t),
                centre[1] + radius * libm::sinf(t),
            ];
            let _ = pts.push([p[0], p[1], 0.03]);
        }
    }
    pts
}

#[test]
fn the_octagon_filter_keeps_a_grids_boundary_and_drops_its_inside() {
    // 10 x 10 grid: the octagon is the square of its corners; the 8 x 8 points off the
    // boundary lie at least 0.01 m inside it.
    let pts = square(10);
    let kept = wrap_candidates(&pts).unwrap();
    assert_eq!(kept.len(), 36);
    for p in &pts {
        let boundary = [p[0], p[1]].iter().any(|v| *v == 0.0 || *v == 9.0 * 0.01);
        assert_eq!(kept.contains(&[p[0], p[1]]), boundary, "{p:?}");
    }
}

#[test]
fn the_octagon_filter_keeps_a_discs_rim_alone() {
    // The octagon of a circle's points is inscribed in it: its edges lie at least
    // r cos(22.5 deg) = 0.924 r from the centre, so the rings at 7/8 r and less are dropped.
    let pts = disc([0.2, 0.15], 0.04, 32, 7);
    let kept = wrap_candidates(&pts).unwrap();
    assert_eq!(
        &kept[..],
        &pts[..32]
            .iter()
            .map(|p| [p[0], p[1]])
            .collect::<heapless::Vec<_, 32>>()[..]
    );
    let filtered = Hull::wrap(kept.iter().copied(), start(&pts)).unwrap();
    assert_eq!(filtered, Hull::wrap(xy(&pts), start(&pts)).unwrap());
    assert_eq!(filtered.vertices().len(), 32);
}

#[test]
fn the_octagon_filter_gives_up_when_it_keeps_too_many_or_has_no_inside() {
    // 100 points on a circle: all of them on the hull, more than the filter holds.
    assert_eq!(wrap_candidates(&disc([0.2, 0.2], 0.05, 100, 0)), None);
    // Collinear points: the octagon has two corners, no inside.
    let line = [[0.1, 0.1, 0.0], [0.15, 0.1, 0.0], [0.2, 0.1, 0.0]];
    assert_eq!(wrap_candidates(&line), None);
    // A point within the margin of a corner is merged with it: a triangle's two corners
    // 5 um apart leave two distinct corners, no inside.
    let sliver = [[0.1, 0.1, 0.0], [0.3, 0.1, 0.0], [0.3, 0.100005, 0.0]];
    assert_eq!(wrap_candidates(&sliver), None);
}

#[test]
fn a_point_within_the_margin_inside_the_octagon_is_kept() {
    // Square 0.1 m, one point 5 um inside its bottom edge (kept), one 20 um (dropped).
    let pts = [
        [0.0, 0.0, 0.0],
        [0.1, 0.0, 0.0],
        [0.1, 0.1, 0.0],
        [0.0, 0.1, 0.0],
        [0.05, 0.000005, 0.0],
        [0.05, 0.00002, 0.0],
    ];
    let kept = wrap_candidates(&pts).unwrap();
    assert_eq!(
        &kept[..],
        &[
            [0.0, 0.0],
            [0.1, 0.0],
            [0.1, 0.1],
            [0.0, 0.1],
            [0.05, 0.000005]
        ]
    );
}

#[test]
fn the_filtered_wrap_finds_the_hull_of_all_points() {
    // Random clouds (uniform squares, discs, thin slivers, far from the origin): the hull
    // over the kept points is the hull over all points, and every dropped point is
    // strictly inside it.
    use rand_core::{RngCore, SeedableRng};
    let mut rng = rand_pcg::Pcg32::seed_from_u64(18);
    let mut unit = move || (rng.next_u32() >> 8) as f32 / (1u32 << 24) as f32;
    let mut filtered = 0;
    for case in 0..400 {
        let n = 3 + (unit() * 250.0) as usize;
        let origin = if case % 4 == 3 {
            [120.0, -90.0]
        } else {
            [0.2, 0.1]
        };
        let (sx, sy) = (0.01 + 0.2 * unit(), [0.0001, 0.01, 0.2][case % 3]);
        let round = case % 2 == 0;
        let mut pts: heapless::Vec<[f32; 3], 256> = heapless::Vec::new();
        for _ in 0..n {
            let (u, v) = (unit() - 0.5, unit() - 0.5);
            let (u, v) = if round && u * u + v * v > 0.25 {
                (0.5 * u, 0.5 * v)
            } else {
                (u, v)
            };
            let _ = pts.push([origin[0] + sx * u, origin[1] + sy * v, 0.02]);
        }
        let all = Hull::wrap(xy(&pts), start(&pts));
        let Some(kept) = wrap_candidates(&pts) else {
            continue;
        };
        filtered += 1;
        assert_eq!(
            Hull::wrap(kept.iter().copied(), start(&pts)),
            all,
            "case {case}"
        );
        if let Some(hull) = all {
            let v = hull.vertices();
            for p in pts.iter().filter(|p| !kept.contains(&[p[0], p[1]])) {
                for (i, a) in v.iter().enumerate() {
                    let b = v[(i + 1) % v.len()];
                    let cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
                    assert!(cross > 0.0, "case {case}: dropped {p:?} not inside");
                }
            }
        }
    }
    assert!(filtered > 200, "{filtered}");
}

#[test]
fn the_support_polygon_has_its_corners_on_the_supporting_lines() {
    // 64 points on a circle of radius 0.05, every other one on a supporting line's
    // normal: each corner lies where lines k and k + 1 at angles k tau / 32 meet,
    // r / cos(pi / 32) from the centre, at angle (k + 1/2) tau / 32.
    let pts = disc([0.0, 0.0], 0.05, 64, 0);
    let hull = Hull::support_polygon(&pts);
    let step = core::f32::consts::TAU / HULL_CAPACITY as f32;
    let corner = 0.05 / libm::cosf(0.5 * step);
    for (k, v) in hull.vertices().iter().enumerate() {
        let t = (k as f32 + 0.5) * step;
        let expected = [corner * libm::cosf(t), corner * libm::sinf(t)];
        let error = libm::hypotf(v[0] - expected[0], v[1] - expected[1]);
        assert!(error < 1e-6, "corner {k}: {v:?} against {expected:?}");
    }
}

#[test]
fn footprint_statistics() {
    let pts = [
        [0.0, 0.0, 0.01],
        [0.02, 0.0, 0.03],
        [0.02, 0.02, 0.02],
        [0.0, 0.02, 0.02],
    ];
    let f = Footprint::from_points(&pts, &Config::default()).unwrap();
    assert_eq!(f.centroid, [0.01, 0.01, 0.02]);
    assert_eq!(f.bottom_height, 0.01);
    assert_eq!(f.top_height, 0.03);
    assert!((f.radius - libm::sqrtf(2.0) * 0.01).abs() < 1e-7);
    assert_eq!(f.hull.vertices().len(), 4);
}

#[test]
fn the_contact_part_is_inside_the_hull_of_the_points_at_or_above_its_height() {
    // A cone of rings of 24 points: radius shrinks with height. Each contact part (24
    // vertices, more than fit: the extremes along 16 directions) has its corners among
    // the points at or above its height, and falls short of their hull by at most
    // r (1 - cos 15 deg) = 3.4 % of their radius (chosen corners at most 30 deg apart).
    let mut pts: heapless::Vec<[f32; 3], 256> = heapless::Vec::new();
    for ring in 0..8 {
        let (r, z) = (0.05 - 0.005 * ring as f32, 0.01 * ring as f32);
        for k in 0..24 {
            let t = (k as f32 + 0.3 * ring as f32) * core::f32::consts::TAU / 24.0;
            let _ = pts.push([0.2 + r * libm::cosf(t), 0.2 + r * libm::sinf(t), z]);
        }
    }
    for height in [0.0, 0.025, 0.045, 0.065] {
        let part = Hull::inner_of_points_above(&pts, height).unwrap();
        let above: heapless::Vec<[f32; 3], 256> =
            pts.iter().copied().filter(|p| p[2] >= height).collect();
        let r = 0.05 - 0.5 * libm::ceilf(height / 0.01 - 1e-4) * 0.01;
        for v in part.vertices() {
            assert!(above.iter().any(|p| [p[0], p[1]] == *v), "{v:?}");
        }
        for k in 0..64 {
            let n = crate::geometry::direction(k as f32 * 0.1);
            let exact = above
                .iter()
                .map(|p| p[0] * n.x + p[1] * n.y)
                .fold(f32::NEG_INFINITY, f32::max);
            let s = part.support(n);
            assert!(s <= exact + 1e-7 && s >= exact - 0.035 * r, "{height} {k}");
        }
    }
    assert_eq!(Hull::inner_of_points_above(&pts, 0.08), None);
    // One point at the top: a point.
    let peak = [[0.1, 0.1, 0.0], [0.2, 0.1, 0.0], [0.15, 0.15, 0.05]];
    let part = Hull::inner_of_points_above(&peak, 0.03).unwrap();
    assert_eq!(part.vertices(), &[[0.15, 0.15]]);
}

#[test]
fn a_contact_part_taken_from_the_hull_build_is_the_one_built_from_its_points() {
    // Every point at or above the push height: the footprint reuses its hull's filter and
    // wrap for the contact part. It must be what the filtered build gives, on boxes
    // (hulls of at most 16 vertices), noisy discs (more: the extremes) and rims of more
    // points than the octagon filter keeps (no filter: extremes over every point).
    use rand_core::{RngCore, SeedableRng};
    let mut rng = rand_pcg::Pcg32::seed_from_u64(16);
    let mut unit = move || (rng.next_u32() >> 8) as f32 / (1u32 << 24) as f32;
    let config = Config::default();
    let mut shapes = [0usize; 3];
    for case in 0..120 {
        let mut pts: heapless::Vec<[f32; 3], 256> = heapless::Vec::new();
        let centre = [0.1 + 0.3 * unit(), 0.1 + 0.2 * unit()];
        let noise = [0.0, 1.0e-4, 1.0e-3][case % 3];
        let top = 0.03 + 0.05 * unit();
        let n = match case % 4 {
            0 | 1 => 100 + (unit() * 156.0) as usize,
            _ => 256,
        };
        for k in 0..n {
            let (u, v) = match case % 4 {
                // A rotated box's top grid.
                0 | 1 => (unit() - 0.5, unit() - 0.5),
                // Rings of 32 (a disc), or one rim of 256 points.
                2 => {
                    let (ring, at) = ((k / 32) as f32 + 1.0, (k % 32) as f32);
                    let t = (at + 0.37 * ring) * core::f32::consts::TAU / 32.0;
                    (0.0625 * ring * libm::cosf(t), 0.0625 * ring * libm::sinf(t))
                }
                _ => {
                    let t = k as f32 * core::f32::consts::TAU / 256.0;
                    (0.5 * libm::cosf(t), 0.5 * libm::sinf(t))
                }
            };
            let jitter = |unit: &mut dyn FnMut() -> f32| noise * (2.0 * unit() - 1.0);
            let (dx, dy) = (jitter(&mut unit), jitter(&mut unit));
            let dz = jitter(&mut unit);
            let _ = pts.push([
                centre[0] + 0.06 * u + dx,
                centre[1] + 0.04 * v + dy,
                top + dz,
            ]);
        }
        let f = Footprint::from_points(&pts, &config).unwrap();
        assert!(f.bottom_height >= f.contact_height, "case {case}");
        let built = Hull::inner_of_points_above(&pts, f.contact_height).unwrap();
        assert_eq!(f.contact, built, "case {case}");
        let wrapped = wrap_candidates(&pts).is_some();
        let index = if !wrapped {
            2
        } else {
            usize::from(f.hull.vertices().len() > CONTACT_CAPACITY)
        };
        shapes[index] += 1;
    }
    // Each of the three ways the contact part is taken is exercised.
    assert!(shapes.iter().all(|&s| s > 5), "{shapes:?}");
}

#[test]
fn a_footprints_contact_part_is_for_its_push_height() {
    // Box 4 cm tall with its top at 4 cm and a flange at 5 mm: push height 2 cm.
    let pts = [
        [0.10, 0.10, 0.04],
        [0.14, 0.10, 0.04],
        [0.14, 0.14, 0.04],
        [0.10, 0.14, 0.04],
        [0.02, 0.10, 0.005],
        [0.02, 0.14, 0.005],
    ];
    let f = Footprint::from_points(&pts, &Config::default()).unwrap();
    assert_eq!(f.contact_height, 0.02);
    assert_eq!(f.contact.vertices().len(), 4);
    assert!((f.contact.area() - 0.04 * 0.04).abs() < 1e-7);
    assert!((f.hull.area() - 0.12 * 0.04).abs() < 1e-7);
    // Too low to push (top 1 cm): the contact part is its top.
    let low = [[0.1, 0.1, 0.0], [0.2, 0.1, 0.01], [0.2, 0.2, 0.01]];
    let f = Footprint::from_points(&low, &Config::default()).unwrap();
    assert_eq!(f.contact_height, 0.01);
    assert_eq!(f.contact.vertices(), &[[0.2, 0.1], [0.2, 0.2]]);
}

/// A 5 x 5 grid of points 1 cm apart at 3 cm, row by row from its lowest leftmost corner
/// (0.1, 0.2), and its four corners counter-clockwise from that one.
fn grid_5x5() -> (heapless::Vec<[f32; 3], 25>, [[f32; 2]; 4]) {
    let at = |a: usize, b: usize| [0.1 + 0.01 * a as f32, 0.2 + 0.01 * b as f32];
    let mut pts = heapless::Vec::new();
    for b in 0..5 {
        for a in 0..5 {
            let [x, y] = at(a, b);
            let _ = pts.push([x, y, 0.03]);
        }
    }
    (pts, [at(0, 0), at(4, 0), at(4, 4), at(0, 4)])
}

#[test]
fn the_contact_part_starts_at_its_lowest_leftmost_point_in_any_input_order() {
    // A 5 x 5 grid, 1 cm spacing, every point above the height: the contact part is the
    // square of its corners, counter-clockwise from the lowest of the leftmost points (a
    // point, not an arbitrary one of the column), whichever order the points come in.
    let (mut pts, square) = grid_5x5();
    let forward = Hull::inner_of_points_above(&pts, 0.02).unwrap();
    assert_eq!(forward.vertices(), &square);
    pts.reverse();
    let backward = Hull::inner_of_points_above(&pts, 0.02).unwrap();
    assert_eq!(backward.vertices(), &square);
}

#[test]
fn a_contact_part_of_more_than_its_capacity_is_counter_clockwise() {
    // 24 points on a circle, all above the height: more vertices than CONTACT_CAPACITY, so
    // the extremes along 16 directions, taken in counter-clockwise order: a positive area,
    // that of the regular 16-gon inscribed (within 2 %: the corners are the circle's points
    // nearest the directions).
    let mut pts: heapless::Vec<[f32; 3], 24> = heapless::Vec::new();
    for k in 0..24 {
        let t = k as f32 * core::f32::consts::TAU / 24.0;
        let _ = pts.push([0.2 + 0.05 * libm::cosf(t), 0.2 + 0.05 * libm::sinf(t), 0.03]);
    }
    let part = Hull::inner_of_points_above(&pts, 0.02).unwrap();
    assert_eq!(part.vertices().len(), CONTACT_CAPACITY);
    let sixteen_gon = 8.0 * 0.05 * 0.05 * libm::sinf(core::f32::consts::TAU / 16.0);
    assert!(
        (part.area() - sixteen_gon).abs() < 0.02 * sixteen_gon,
        "{}",
        part.area()
    );
}

#[test]
fn points_within_a_micrometre_of_one_another_have_no_footprint() {
    // 1 µm apart (1e-6 squared is 1e-12 in f32 as well) and 0.5 µm apart: one floor
    // location, no hull; 1.1 µm apart: a segment.
    let config = Config::default();
    for d in [1.0e-6, 5.0e-7] {
        let pts = [[0.0, 0.0, 0.0], [d, 0.0, 0.05]];
        assert!(Footprint::from_points(&pts, &config).is_none(), "{d}");
    }
    let pts = [[0.0, 0.0, 0.0], [1.1e-6, 0.0, 0.05]];
    assert!(Footprint::from_points(&pts, &config).is_some());
}

#[test]
fn a_hull_starts_at_its_lowest_leftmost_point_in_any_input_order() {
    // As the contact part's case above, for the footprint's hull: the 5 x 5 grid's corners,
    // counter-clockwise from the lowest of the leftmost points, in either input order.
    let (mut pts, square) = grid_5x5();
    let config = Config::default();
    let forward = Footprint::from_points(&pts, &config).unwrap();
    assert_eq!(forward.hull.vertices(), &square);
    pts.reverse();
    let backward = Footprint::from_points(&pts, &config).unwrap();
    assert_eq!(backward.hull.vertices(), &square);
}

#[test]
fn a_contact_part_of_collinear_points_is_the_one_built_from_its_points() {
    // Points in a row at one height: the octagon filter has no inside and the hull is a
    // segment; the contact part the hull build hands back is the one built from the points
    // (their extremes), not the segment as wrapped.
    let pts: [[f32; 3]; 5] = core::array::from_fn(|k| [0.1 + 0.01 * k as f32, 0.2, 0.03]);
    let f = Footprint::from_points(&pts, &Config::default()).unwrap();
    let built = Hull::inner_of_points_above(&pts, f.contact_height).unwrap();
    assert_eq!(f.contact, built);
}

#[test]
fn a_triangles_contact_part_is_the_triangle() {
    // A right triangle of points (corners and one inside), all at one height: its octagon
    // has three corners, enough to filter by, so the contact part is the exact hull,
    // counter-clockwise from the lowest leftmost corner.
    let pts = [
        [0.1, 0.1, 0.03],
        [0.2, 0.1, 0.03],
        [0.1, 0.2, 0.03],
        [0.12, 0.12, 0.03],
    ];
    let f = Footprint::from_points(&pts, &Config::default()).unwrap();
    assert_eq!(f.contact.vertices(), &[[0.1, 0.1], [0.2, 0.1], [0.1, 0.2]]);
    assert_eq!(f.hull.vertices(), f.contact.vertices());
}

#[test]
fn the_support_polygon_of_a_lopsided_cloud_encloses_it() {
    // An eighth of a disc with its centre, symmetric about no supporting line's normal: every
    // point lies inside the enclosing polygon along 64 directions.
    let mut pts: heapless::Vec<[f32; 3], 64> = heapless::Vec::new();
    let _ = pts.push([0.3, 0.2, 0.03]);
    for k in 0..40 {
        let t = k as f32 * 0.25 * core::f32::consts::PI / 39.0;
        let _ = pts.push([0.3 + 0.05 * libm::cosf(t), 0.2 + 0.05 * libm::sinf(t), 0.03]);
    }
    let hull = Hull::support_polygon(&pts);
    for p in &pts {
        for k in 0..64 {
            let n = crate::geometry::direction(k as f32 * 0.1);
            assert!(
                hull.support(n) >= p[0] * n.x + p[1] * n.y - 1e-6,
                "{p:?} {k}"
            );
        }
    }
}

#[test]
fn the_octagons_corners_are_the_extremes_along_the_eight_directions_wherever_the_cloud_lies() {
    // 16 points on a 4 cm circle at multiples of 22.5°, 16 more at 0.91 of its radius
    // halfway between them. The octagon of the extremes along multiples of 45° is inscribed
    // in the circle, its edges 0.924 r from the centre, so it drops every inner point (at
    // most 0.91 r cos 11.25° = 0.893 r out along any edge's normal) and keeps the rim. An
    // octagon with a corner of another direction has an edge across 67.5° or more (at most
    // 0.831 r from the centre), which leaves an inner point outside. The clouds lie in each
    // quadrant and far out, where a wrong extent such as x * y or y / x picks another point.
    let r = 0.04;
    for centre in [
        [0.3, 0.05],
        [0.05, 0.3],
        [-0.3, 0.05],
        [-0.05, -0.3],
        [0.3, -0.05],
        [100.0, -20.0],
    ] {
        let mut pts: heapless::Vec<[f32; 3], 32> = heapless::Vec::new();
        for (radius, phase) in [(r, 0.0), (0.91 * r, 0.5)] {
            for k in 0..16 {
                let t = (k as f32 + phase) * core::f32::consts::TAU / 16.0;
                let p = [
                    centre[0] + radius * libm::cosf(t),
                    centre[1] + radius * libm::sinf(t),
                    0.03,
                ];
                pts.push(p).unwrap();
            }
        }
        let kept = wrap_candidates(&pts).unwrap();
        let rim: heapless::Vec<[f32; 2], 16> = xy(&pts[..16]).collect();
        assert_eq!(&kept[..], &rim[..], "cloud about {centre:?}");
    }
}
