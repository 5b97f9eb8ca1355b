//! Components below the minimum size joined to the cluster beside them. Euclidean extraction
//! cuts an object's steep sides and thin low parts (seen at a grazing angle, sampled more
//! than the tolerance apart) off its top; PCL drops such pieces, and then the object's
//! footprint lacks them: on the simulator's held-out heaps every pusher lowered onto a part a
//! footprint did not have was lowered onto pixels of such a dropped piece
//! (`sim-harness/examples/lost_parts.rs`). A piece whose points come within the reach of a
//! kept cluster's floor hull, seen from above, joins the nearest such cluster, so the
//! footprint the planner keeps clear of covers it.

use crate::cluster::ClusterList;
use crate::hull::FloorOrder;

/// Distance from `p` to the counter-clockwise polygon `hull`, seen from above (0 inside), m.
fn hull_distance(hull: &[[f32; 2]], p: [f32; 2]) -> f32 {
    let n = hull.len();
    let (px, py) = (f64::from(p[0]), f64::from(p[1]));
    let mut inside = n >= 3;
    let mut best = f64::INFINITY;
    for i in 0..n {
        let (a, b) = (hull[i], hull[(i + 1) % n]);
        let (ax, ay) = (f64::from(a[0]), f64::from(a[1]));
        let (ex, ey) = (f64::from(b[0]) - ax, f64::from(b[1]) - ay);
        let (dx, dy) = (px - ax, py - ay);
        inside &= ex * dy - ey * dx >= 0.0;
        let len2 = ex * ex + ey * ey;
        let t = if len2 > 0.0 {
            ((dx * ex + dy * ey) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (qx, qy) = (dx - t * ex, dy - t * ey);
        best = best.min(qx * qx + qy * qy);
    }
    if inside {
        0.0
    } else {
        #[allow(clippy::cast_possible_truncation)]
        {
            best.sqrt() as f32
        }
    }
}

/// x-y bounding box (min x, min y, max x, max y).
fn xy_box(points: impl IntoIterator<Item = [f32; 2]>) -> [f32; 4] {
    points.into_iter().fold(
        [
            f32::INFINITY,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NEG_INFINITY,
        ],
        |b, p| {
            [
                b[0].min(p[0]),
                b[1].min(p[1]),
                b[2].max(p[0]),
                b[3].max(p[1]),
            ]
        },
    )
}

/// The gap between two boxes along the axis where they are farthest apart (0 when they
/// overlap): a lower bound of the distance between anything inside them.
fn box_gap(a: [f32; 4], b: [f32; 4]) -> f32 {
    (a[0] - b[2])
        .max(b[0] - a[2])
        .max(a[1] - b[3])
        .max(b[1] - a[3])
        .max(0.0)
}

/// What [`join_fragments`] leaves: the components to drop, and each kept cluster's floor
/// hull after the joins, for reduction.
pub(super) struct Joined {
    /// Components joined to no cluster.
    pub left: ClusterList,
    /// Per kept cluster, its floor hull as `hull::floor_hull_indices` of its points (in
    /// order) gives it, found from the hull's sort before the join and the joined points
    /// merged into it; `None` when nothing was tried (no reach, no cluster or no piece).
    pub hulls: Option<Vec<Vec<usize>>>,
}

/// Joins each component of `small` to the cluster of `kept` whose floor hull (as it was
/// before any join) its points come nearest to, seen from above, when that is within
/// `reach` (m); ties go to the earlier (larger) cluster. Joined clusters keep their point
/// order (ascending indices, the raster order of the scan) and their rank. `reach` 0 joins
/// nothing.
///
/// Work: one floor hull per kept cluster, and its sort kept: a joined cluster's hull merges
/// the pieces' sorted points into it in one linear pass, so reduction does not hull the
/// cluster a second time. Per small component, its box against every cluster's, then a
/// distance to the hull's edges per point for the clusters near enough.
pub(super) fn join_fragments(
    kept: &mut ClusterList,
    small: ClusterList,
    points: &[[f32; 3]],
    reach: f32,
) -> Joined {
    if reach <= 0.0 || kept.is_empty() || small.is_empty() {
        return Joined {
            left: small,
            hulls: None,
        };
    }
    let xy = |i: u32| {
        let p = points[i as usize];
        [p[0], p[1]]
    };
    let order_of = |c: &[u32]| FloorOrder::new(&c.iter().map(|&i| xy(i)).collect::<Vec<_>>());
    let orders: Vec<FloorOrder> = kept.iter().map(|c| order_of(c)).collect();
    let mut hull_ids: Vec<Vec<usize>> = kept
        .iter()
        .zip(&orders)
        .map(|(c, o)| o.hull(|k| xy(c[k])))
        .collect();
    let hulls: Vec<Vec<[f32; 2]>> = kept
        .iter()
        .zip(&hull_ids)
        .map(|(c, h)| h.iter().map(|&k| xy(c[k])).collect())
        .collect();
    let boxes: Vec<[f32; 4]> = hulls.iter().map(|h| xy_box(h.iter().copied())).collect();
    let mut left = Vec::new();
    let mut joins: Vec<Vec<u32>> = vec![Vec::new(); kept.len()];
    for comp in small {
        let cb = xy_box(comp.iter().map(|&i| xy(i)));
        let mut best: Option<(f32, usize)> = None;
        for (k, hull) in hulls.iter().enumerate() {
            let bound = best.map_or(reach, |(d, _)| d.min(reach));
            if box_gap(cb, boxes[k]) > bound {
                continue;
            }
            let mut d = f32::INFINITY;
            for &i in &comp {
                d = d.min(hull_distance(hull, xy(i)));
                if d == 0.0 {
                    break;
                }
            }
            if d <= reach && best.is_none_or(|(b, _)| d < b) {
                best = Some((d, k));
            }
        }
        match best {
            Some((_, k)) => joins[k].extend(comp),
            None => left.push(comp),
        }
    }
    for (((c, mut extra), order), hull) in kept.iter_mut().zip(joins).zip(orders).zip(&mut hull_ids)
    {
        if extra.is_empty() {
            continue;
        }
        // Each piece is ascending, their concatenation not.
        extra.sort_unstable();
        let (joined, at, extra_at) = merge_ascending(c, &extra);
        let order = order.merge(&at, order_of(&extra), &extra_at);
        *hull = order.hull(|k| xy(joined[k]));
        *c = joined;
    }
    Joined {
        left,
        hulls: Some(hull_ids),
    }
}

/// The ascending union of two ascending lists of distinct indices, and where each list's
/// entries stand in it.
fn merge_ascending(a: &[u32], b: &[u32]) -> (Vec<u32>, Vec<usize>, Vec<usize>) {
    let mut joined = Vec::with_capacity(a.len() + b.len());
    let (mut at, mut b_at) = (Vec::with_capacity(a.len()), Vec::with_capacity(b.len()));
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        if j == b.len() || (i < a.len() && a[i] < b[j]) {
            at.push(joined.len());
            joined.push(a[i]);
            i += 1;
        } else {
            b_at.push(joined.len());
            joined.push(b[j]);
            j += 1;
        }
    }
    (joined, at, b_at)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hull::floor_hull_indices;

    fn square(x: f32, y: f32, side: f32, z: f32) -> Vec<[f32; 3]> {
        let mut pts = Vec::new();
        for i in 0..=4 {
            for j in 0..=4 {
                pts.push([x + side * i as f32 / 4.0, y + side * j as f32 / 4.0, z]);
            }
        }
        pts
    }

    #[test]
    fn distance_to_a_hull_is_zero_inside_and_the_edge_distance_outside() {
        let hull = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert_eq!(hull_distance(&hull, [0.5, 0.5]), 0.0);
        assert_eq!(hull_distance(&hull, [1.0, 0.5]), 0.0);
        assert!((hull_distance(&hull, [1.5, 0.5]) - 0.5).abs() < 1e-6);
        assert!((hull_distance(&hull, [2.0, 2.0]) - 2f32.sqrt()).abs() < 1e-6);
        // A segment and a point as hulls: distances to them, never inside.
        assert!((hull_distance(&[[0.0, 0.0], [1.0, 0.0]], [0.5, 0.25]) - 0.25).abs() < 1e-6);
        assert!((hull_distance(&[[0.0, 0.0]], [0.3, 0.4]) - 0.5).abs() < 1e-6);
    }

    #[test]
    fn a_piece_beside_a_cluster_joins_the_nearest_and_a_far_one_is_left() {
        // Two 4 cm tops 10 cm apart; a piece 5 mm right of the first, one 3 cm from both.
        let mut points = square(0.0, 0.0, 0.04, 0.05);
        points.extend(square(0.14, 0.0, 0.04, 0.05));
        points.extend(square(0.045, 0.01, 0.005, 0.02));
        points.extend(square(0.07, 0.05, 0.005, 0.02));
        let ids = |from: u32| (from..from + 25).collect::<Vec<u32>>();
        let mut kept = vec![ids(0), ids(25)];
        let small = vec![ids(50), ids(75)];
        let left = join_fragments(&mut kept, small.clone(), &points, 0.01).left;
        assert_eq!(left, vec![ids(75)]);
        assert_eq!(kept[0], (0..25).chain(50..75).collect::<Vec<u32>>());
        assert_eq!(kept[1], ids(25));
        // A reach of 0 joins nothing; a wide one joins the far piece to the nearer cluster
        // (3.2 cm from the first's hull, 6.6 cm from the second's).
        let mut unchanged = vec![ids(0), ids(25)];
        assert_eq!(
            join_fragments(&mut unchanged, small.clone(), &points, 0.0).left,
            small
        );
        assert_eq!(unchanged, vec![ids(0), ids(25)]);
        let mut wide = vec![ids(0), ids(25)];
        assert!(join_fragments(&mut wide, small, &points, 0.05)
            .left
            .is_empty());
        assert_eq!(wide[0].len(), 75);
        assert_eq!(wide[1], ids(25));
    }

    #[test]
    fn a_piece_inside_a_hull_joins_it_and_points_stay_in_order() {
        // A ring's piece under the cluster's own hull (a fragment inside a concave top).
        let mut points = square(0.0, 0.0, 0.04, 0.05);
        points.insert(0, [0.02, 0.02, 0.01]);
        let mut kept = vec![(1..26).collect::<Vec<u32>>()];
        let left = join_fragments(&mut kept, vec![vec![0]], &points, 0.001).left;
        assert!(left.is_empty());
        assert_eq!(kept[0], (0..26).collect::<Vec<u32>>());
    }

    #[test]
    fn joined_clusters_hulls_are_their_points_own_hulls() {
        use rand_core::{RngCore, SeedableRng};
        // Interleaved raster indices, points on a 1 mm lattice (repeated x-y with other
        // heights, collinear runs along the hull) and off it; pieces beside, inside and
        // across two clusters' hulls, so the merged sort meets every kind of tie.
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(15);
        let mut unit = move || f64::from(rng.next_u32()) / f64::from(u32::MAX);
        for round in 0..40 {
            let n = 400 + 40 * round;
            let mut points = Vec::with_capacity(n);
            let mut owner = Vec::with_capacity(n);
            for _ in 0..n {
                let kind = unit();
                let (x, y) = (unit() * 0.08, unit() * 0.05);
                let (x, y) = if kind < 0.6 {
                    ((x * 1e3).round() * 1e-3, (y * 1e3).round() * 1e-3)
                } else {
                    (x, y)
                };
                // The first cluster left of x = 3 cm, the second right of x = 5 cm, the
                // pieces between and among them.
                let who = if kind > 0.9 {
                    2 + (unit() * 6.0) as usize
                } else if x < 0.03 {
                    0
                } else if x > 0.05 {
                    1
                } else {
                    2 + (unit() * 6.0) as usize
                };
                #[allow(clippy::cast_possible_truncation)]
                points.push([x as f32, y as f32, (0.01 + 0.02 * unit()) as f32]);
                owner.push(who);
            }
            let members = |k: usize| -> Vec<u32> {
                (0..n as u32).filter(|&i| owner[i as usize] == k).collect()
            };
            let mut kept = vec![members(0), members(1)];
            let small: ClusterList = (2..8).map(members).filter(|c| !c.is_empty()).collect();
            let joined = join_fragments(&mut kept, small, &points, 0.004);
            let hulls = joined.hulls.expect("hulls found");
            assert_eq!(hulls.len(), 2);
            for (c, hull) in kept.iter().zip(&hulls) {
                assert!(c.windows(2).all(|w| w[0] < w[1]), "round {round}: order");
                let own: Vec<[f32; 3]> = c.iter().map(|&i| points[i as usize]).collect();
                assert_eq!(*hull, floor_hull_indices(&own), "round {round}");
            }
        }
    }
}
