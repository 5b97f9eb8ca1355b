//! Deterministic reduction of a cluster to the core's fixed point capacity.
//!
//! The core keeps, per cluster, the convex hull of the points on the floor, the top height
//! and the centroid (§III: the centroid estimates the centre of mass). A reduced cluster
//! keeps, in this order:
//! 1. every vertex of the exact floor hull (so the core's footprint is unchanged; if the hull
//!    alone has more than half the capacity, evenly spaced hull vertices, which shrinks the
//!    footprint by at most the sagitta between kept vertices),
//! 2. the highest point (so the top height is unchanged),
//! 3. an evenly spaced sample over the cluster's point order (raster order for scans) for the
//!    rest, so the centroid of the kept points tracks the full centroid; the end-to-end test
//!    measures the shift.
//!
//! The kept points come out in their original order. Same input, same output.

use crate::hull::floor_hull_indices;

/// Reduces `points` to at most `capacity` points as the module doc describes.
/// A cluster that already fits is returned unchanged.
pub fn reduce_cluster(points: &[[f32; 3]], capacity: usize) -> Vec<[f32; 3]> {
    reduce_with_hull(points, capacity, || floor_hull_indices(points))
}

/// [`reduce_cluster`] for a caller that already has the cluster's floor hull:
/// `floor_hull` gives `floor_hull_indices(points)` (called only if the cluster is over
/// `capacity`).
pub fn reduce_with_hull(
    points: &[[f32; 3]],
    capacity: usize,
    floor_hull: impl FnOnce() -> Vec<usize>,
) -> Vec<[f32; 3]> {
    let n = points.len();
    if n <= capacity {
        return points.to_vec();
    }
    if capacity < 4 {
        // No room for a hull and a top point: a degenerate capacity gets a plain prefix.
        return points[..capacity].to_vec();
    }
    let mut keep = vec![false; n];
    let mut count = 0;
    let mark = |i: usize, keep: &mut Vec<bool>, count: &mut usize| {
        if !keep[i] {
            keep[i] = true;
            *count += 1;
        }
    };
    let hull = floor_hull();
    let hull_budget = capacity / 2;
    if hull.len() <= hull_budget {
        for &i in &hull {
            mark(i, &mut keep, &mut count);
        }
    } else {
        for k in 0..hull_budget {
            mark(hull[k * hull.len() / hull_budget], &mut keep, &mut count);
        }
    }
    let top = (0..n)
        .max_by(|&a, &b| points[a][2].total_cmp(&points[b][2]).then(b.cmp(&a)))
        .unwrap_or(0);
    mark(top, &mut keep, &mut count);
    let rest = capacity - count;
    for k in 0..rest {
        // Centre of the k-th of `rest` equal strata, then the next free index after it.
        let mut i = ((2 * k + 1) * n) / (2 * rest);
        while keep[i] {
            i = (i + 1) % n;
        }
        mark(i, &mut keep, &mut count);
    }
    points
        .iter()
        .zip(&keep)
        .filter_map(|(p, k)| k.then_some(*p))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(nx: usize, ny: usize) -> Vec<[f32; 3]> {
        let mut v = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                let z = 0.01 + 0.0001 * ((i * 7 + j * 3) % 11) as f32;
                v.push([0.1 + 0.001 * i as f32, 0.2 + 0.001 * j as f32, z]);
            }
        }
        v
    }

    #[test]
    fn hull_of_a_grid_is_its_four_corners() {
        let g = grid(5, 4);
        let mut h = floor_hull_indices(&g);
        h.sort_unstable();
        assert_eq!(h, vec![0, 4, 15, 19]);
    }

    #[test]
    fn reduction_keeps_hull_top_and_centroid() {
        let g = grid(60, 50);
        let r = reduce_cluster(&g, 1024);
        assert_eq!(r.len(), 1024);
        let top = g.iter().map(|p| p[2]).fold(f32::MIN, f32::max);
        assert_eq!(r.iter().map(|p| p[2]).fold(f32::MIN, f32::max), top);
        for &i in &floor_hull_indices(&g) {
            assert!(r.contains(&g[i]), "hull vertex {i} lost");
        }
        let mean = |v: &[[f32; 3]]| {
            let s = v.iter().fold([0.0f64; 2], |a, p| {
                [a[0] + f64::from(p[0]), a[1] + f64::from(p[1])]
            });
            [s[0] / v.len() as f64, s[1] / v.len() as f64]
        };
        let (a, b) = (mean(&g), mean(&r));
        assert!(
            (a[0] - b[0]).abs() < 5e-4 && (a[1] - b[1]).abs() < 5e-4,
            "{a:?} vs {b:?}"
        );
        assert_eq!(r, reduce_cluster(&g, 1024), "deterministic");
    }

    #[test]
    fn a_hull_over_half_the_capacity_keeps_evenly_spaced_vertices() {
        // 1200 points on a 10 cm circle (all hull vertices) around an interior grid: the
        // hull alone is over the 512 vertices half of 1024 allows.
        let (cx, cy, radius) = (0.3f64, 0.2f64, 0.1f64);
        let n_ring = 1200;
        let mut g: Vec<[f32; 3]> = (0..n_ring)
            .map(|i| {
                let a = core::f64::consts::TAU * f64::from(i) / f64::from(n_ring);
                [
                    (cx + radius * a.cos()) as f32,
                    (cy + radius * a.sin()) as f32,
                    0.03,
                ]
            })
            .collect();
        for j in 0..30 {
            for i in 0..30 {
                let (x, y) = (f64::from(i) / 29.0 - 0.5, f64::from(j) / 29.0 - 0.5);
                g.push([(cx + 0.1 * x) as f32, (cy + 0.1 * y) as f32, 0.04]);
            }
        }
        let hull = floor_hull_indices(&g);
        assert!(hull.len() > 512, "{} hull vertices", hull.len());
        let r = reduce_cluster(&g, 1024);
        assert_eq!(r.len(), 1024);
        for k in 0..512 {
            let v = g[hull[k * hull.len() / 512]];
            assert!(r.contains(&v), "sampled hull vertex {k} lost");
        }
        assert!(r.iter().any(|p| p[2] == 0.04), "the top is kept");
        // The footprint shrinks by at most the sagitta of the widest gap between kept
        // vertices: every ring point lies within it of the kept hull's edges.
        let kept: Vec<[f32; 3]> = floor_hull_indices(&r).iter().map(|&i| r[i]).collect();
        let gap_steps = hull.len().div_ceil(512) as f64;
        let half_gap = core::f64::consts::PI * gap_steps / f64::from(n_ring);
        let sagitta = radius * (1.0 - half_gap.cos());
        let mut worst = 0.0f64;
        for p in &g[..n_ring as usize] {
            let outside = (0..kept.len())
                .map(|j| {
                    let (a, b) = (kept[j], kept[(j + 1) % kept.len()]);
                    let (ex, ey) = (f64::from(b[0] - a[0]), f64::from(b[1] - a[1]));
                    let (px, py) = (f64::from(p[0] - a[0]), f64::from(p[1] - a[1]));
                    -(ex * py - ey * px) / ex.hypot(ey)
                })
                .fold(f64::MIN, f64::max);
            worst = worst.max(outside);
        }
        assert!(
            worst <= sagitta + 1e-7,
            "a ring point lies {worst} m outside the kept hull (sagitta {sagitta} m)"
        );
    }

    #[test]
    fn small_clusters_pass_through() {
        let g = grid(10, 10);
        assert_eq!(reduce_cluster(&g, 1024), g);
    }
}
