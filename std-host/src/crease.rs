//! Splitting Euclidean clusters where the organised scan shows two surfaces meeting.
//!
//! Euclidean extraction joins touching objects: where they touch, their surfaces come within
//! the tolerance. Seen from above, the seam between two touching objects is mostly a step
//! from one surface down onto the other (on the simulator's heaps, 1.5-3.5 mm between
//! neighbouring pixels), or a concave crease (a valley), while an object's own visible
//! surface is mostly continuous and convex: the observation behind PCL's LCCP segmentation
//! (Stein et al., CVPR 2014), applied here to the raster instead of supervoxels.
//!
//! Two tests, each optional: raster neighbours are cut apart where they step from one
//! surface onto another ([`CreaseParams::jump`]: their distance well over the surface's own
//! spacing just before and after them along the line), and a point is marked where its
//! row's or column's section turns concave by more than [`CreaseParams::angle_deg`] over
//! `reach` to either side. The regions left (raster neighbours within the cluster tolerance,
//! neither cut nor marked) of at least the minimum cluster size are seeds; every other point
//! of the cluster is flooded from them over raster neighbours, shortest 3D edge first, so a
//! band of marked points is shared out along the valley's middle; points no raster path
//! reaches (fragments the Euclidean search joined through 3D proximity) take the piece of
//! their nearest flooded point. A cluster with fewer than two seeds is left whole, so every
//! point stays in some cluster.
//!
//! Only organised scans: the points must keep their pixels (not after voxels); otherwise the
//! clusters are returned as they are.

use alloc::collections::BinaryHeap;
use core::cmp::Reverse;

use kiddo::{ImmutableKdTree, SquaredEuclidean};

use crate::cluster::{dist2, ClusterList, Dsu};
use crate::frame::BinPoints;

/// How creases are found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CreaseParams {
    /// A point is on a crease when the surface turns concave by more than this, degrees,
    /// along its row or column; 0 turns the stage off.
    pub angle_deg: f32,
    /// How far the surface's section is followed on either side of a point, m.
    pub reach: f32,
    /// Raster neighbours farther apart than this (m, the cluster tolerance) are not joined.
    pub tolerance: f32,
    /// Raster neighbours are cut apart where their distance is more than this many times
    /// the spacing of the surface on either side along the same line (a step from one
    /// surface down onto another); 0 turns the test off.
    pub jump: f32,
    /// Smallest piece, points (the minimum cluster size).
    pub min_points: usize,
}

/// A jump is at least this long, m: steps under it are noise or a surface's own texture.
const MIN_JUMP: f32 = 0.0015;

const NONE: u32 = u32::MAX;

/// Pixel offsets to a point's raster neighbours: right, down, left, up.
const STEPS: [(isize, isize); 4] = [(1, 0), (0, 1), (-1, 0), (0, -1)];

/// The raster around some clusters' points: which point each pixel holds, and which cluster.
struct Raster<'a> {
    points: &'a BinPoints,
    /// Pixel to point index, `NONE` where no candidate cluster's point is.
    at: Vec<u32>,
    /// Point index to its cluster's index, `NONE` for points of other clusters.
    cluster_of: Vec<u32>,
    /// Point index to its position in its cluster.
    local: Vec<u32>,
}

impl Raster<'_> {
    /// The point `steps` pixels from point `i` along (du, dv), if it lies in cluster `c`.
    #[allow(clippy::cast_possible_wrap, clippy::cast_sign_loss)]
    fn along(&self, i: u32, (du, dv): (isize, isize), steps: isize, c: u32) -> Option<u32> {
        let w = self.points.width;
        let pix = self.points.pixel[i as usize] as usize;
        let u = (pix % w) as isize + du * steps;
        let v = (pix / w) as isize + dv * steps;
        if u < 0 || v < 0 || u >= w as isize || v >= self.points.height as isize {
            return None;
        }
        let j = self.at[v as usize * w + u as usize];
        (j != NONE && self.cluster_of[j as usize] == c).then_some(j)
    }

    fn point(&self, i: u32) -> [f32; 3] {
        self.points.points_bin[i as usize]
    }
}

/// Splits each cluster of `clusters` (indices into `points`) at its creases; the pieces come
/// in no particular order (the caller sorts). Clusters under twice `params.min_points` are
/// left whole, as is every cluster of a cloud that does not follow its raster.
#[allow(clippy::cast_possible_truncation)]
pub fn split_at_creases(
    points: &BinPoints,
    clusters: ClusterList,
    params: &CreaseParams,
) -> ClusterList {
    let (w, h) = (points.width, points.height);
    let pixels = w.checked_mul(h).filter(|&n| n <= NONE as usize);
    let on = (params.angle_deg > 0.0 && params.angle_deg < 90.0 || params.jump > 1.0)
        && params.reach > 0.0;
    let candidate = |c: &Vec<u32>| c.len() >= 2 * params.min_points.max(1);
    let Some(pixels) = pixels.filter(|_| on && h > 1 && points.pixel.len() == points.len()) else {
        return clusters;
    };
    if !clusters.iter().any(candidate) || points.pixel.iter().any(|&p| p as usize >= pixels) {
        return clusters;
    }
    let mut raster = Raster {
        points,
        at: vec![NONE; pixels],
        cluster_of: vec![NONE; points.len()],
        local: vec![NONE; points.len()],
    };
    for (c, cluster) in clusters.iter().enumerate().filter(|(_, c)| candidate(c)) {
        for (k, &i) in cluster.iter().enumerate() {
            raster.at[points.pixel[i as usize] as usize] = i;
            raster.cluster_of[i as usize] = c as u32;
            raster.local[i as usize] = k as u32;
        }
    }
    let steps = raster_steps(&raster, &clusters, params.reach);
    let tan = if params.angle_deg > 0.0 && params.angle_deg < 90.0 {
        params.angle_deg.to_radians().tan()
    } else {
        f32::INFINITY
    };
    let mut out = Vec::with_capacity(clusters.len());
    for (c, cluster) in clusters.into_iter().enumerate() {
        if candidate(&cluster) {
            out.extend(split_one(&raster, c as u32, cluster, steps, tan, params));
        } else {
            out.push(cluster);
        }
    }
    out
}

/// Pixels that span `reach` on the scan's surfaces: `reach` over the median distance between
/// row neighbours (a sample of the candidate clusters' points), 1 to 32.
#[allow(
    clippy::cast_possible_truncation,
    clippy::cast_sign_loss,
    clippy::cast_precision_loss
)]
fn raster_steps(raster: &Raster, clusters: &ClusterList, reach: f32) -> isize {
    const SAMPLES: usize = 4096;
    let total: usize = clusters
        .iter()
        .filter(|c| raster.cluster_of[c[0] as usize] != NONE)
        .map(Vec::len)
        .sum();
    let every = (total / SAMPLES).max(1);
    let mut spacing: Vec<f32> = clusters
        .iter()
        .flatten()
        .filter(|&&i| raster.cluster_of[i as usize] != NONE)
        .step_by(every)
        .filter_map(|&i| {
            let j = raster.along(i, STEPS[0], 1, raster.cluster_of[i as usize])?;
            Some(dist2(&raster.point(i), &raster.point(j)).sqrt())
        })
        .collect();
    if spacing.is_empty() {
        return 1;
    }
    let mid = spacing.len() / 2;
    let (_, m, _) = spacing.select_nth_unstable_by(mid, f32::total_cmp);
    let m = *m;
    if m > 0.0 {
        ((reach / m).round() as isize).clamp(1, 32)
    } else {
        1
    }
}

/// Whether the surface through `a`, `p`, `b` (in that order along a raster line) turns
/// concave at `p` by more than the angle whose tangent is `tan`: the section's horizontal
/// coordinate is the x-y distance, its vertical the height.
fn concave(a: [f32; 3], p: [f32; 3], b: [f32; 3], tan: f32) -> bool {
    let sa = (p[0] - a[0]).hypot(p[1] - a[1]);
    let ha = p[2] - a[2];
    let sb = (b[0] - p[0]).hypot(b[1] - p[1]);
    let hb = b[2] - p[2];
    // The turn from (sa, ha) to (sb, hb): its sine and cosine times both lengths.
    let cross = sa * hb - ha * sb;
    let dot = sa * sb + ha * hb;
    cross > 0.0 && (dot <= 0.0 || cross > tan * dot)
}

/// Whether the raster edge from point `i` to its neighbour `j` (one pixel along `d`) steps
/// from one surface onto another: it is at least [`MIN_JUMP`] long and more than `ratio`
/// times the spacing of the points before `i` and after `j` along the same line (a steep face
/// is sampled sparsely all along, a step only across it).
fn jump(raster: &Raster, c: u32, i: u32, j: u32, d: (isize, isize), ratio: f32) -> bool {
    if ratio <= 1.0 {
        return false;
    }
    let gap2 = dist2(&raster.point(i), &raster.point(j));
    if gap2 < MIN_JUMP * MIN_JUMP {
        return false;
    }
    let before = raster
        .along(i, d, -1, c)
        .map(|h| dist2(&raster.point(h), &raster.point(i)));
    let after = raster
        .along(j, d, 1, c)
        .map(|k| dist2(&raster.point(j), &raster.point(k)));
    let side = match (before, after) {
        (Some(a), Some(b)) => a.max(b),
        (Some(a), None) | (None, Some(a)) => a,
        (None, None) => return false,
    };
    gap2 > ratio * ratio * side
}

/// Whether any raster edge of cluster `c` is a [`jump`]: most clusters have none, and this
/// pass (a point's right and lower neighbours, by pixel arithmetic, the full test only for
/// edges of at least [`MIN_JUMP`]) is cheaper than the regions' union-find.
#[allow(clippy::cast_possible_wrap)]
fn any_jump(raster: &Raster, c: u32, cluster: &[u32], ratio: f32) -> bool {
    if ratio <= 1.0 {
        return false;
    }
    let (w, h) = (raster.points.width, raster.points.height);
    cluster.iter().any(|&i| {
        let pix = raster.points.pixel[i as usize] as usize;
        let p = raster.point(i);
        let right = (pix % w + 1 < w).then(|| (raster.at[pix + 1], STEPS[0]));
        let down = (pix / w + 1 < h).then(|| (raster.at[pix + w], STEPS[1]));
        [right, down].into_iter().flatten().any(|(j, d)| {
            j != NONE
                && raster.cluster_of[j as usize] == c
                && dist2(&p, &raster.point(j)) >= MIN_JUMP * MIN_JUMP
                && jump(raster, c, i, j, d, ratio)
        })
    })
}

/// One cluster's pieces: the cluster itself when it has fewer than two seeds.
#[allow(clippy::cast_possible_truncation)]
fn split_one(
    raster: &Raster,
    c: u32,
    cluster: Vec<u32>,
    steps: isize,
    tan: f32,
    params: &CreaseParams,
) -> Vec<Vec<u32>> {
    let n = cluster.len();
    if !tan.is_finite() && !any_jump(raster, c, &cluster, params.jump) {
        return vec![cluster];
    }
    let local = |i: u32| raster.local[i as usize] as usize;
    // Farther than this from `p`, `a` or `b` is across a gap, not the same surface.
    let span2 = {
        let s = 6.0 * params.reach + params.tolerance;
        s * s
    };
    let marked: Vec<bool> = if !tan.is_finite() {
        vec![false; n]
    } else {
        cluster
            .iter()
            .map(|&i| {
                let p = raster.point(i);
                STEPS[..2].iter().any(|&d| {
                    let (Some(a), Some(b)) =
                        (raster.along(i, d, -steps, c), raster.along(i, d, steps, c))
                    else {
                        return false;
                    };
                    let (a, b) = (raster.point(a), raster.point(b));
                    dist2(&a, &p) <= span2 && dist2(&b, &p) <= span2 && concave(a, p, b, tan)
                })
            })
            .collect()
    };
    let r2 = params.tolerance * params.tolerance;
    // Unmarked regions: raster neighbours (right, down) within tolerance.
    let mut dsu = Dsu::new(n);
    for (k, &i) in cluster.iter().enumerate() {
        if marked[k] {
            continue;
        }
        for &d in &STEPS[..2] {
            if let Some(j) = raster.along(i, d, 1, c) {
                let kj = local(j);
                if !marked[kj]
                    && dist2(&raster.point(i), &raster.point(j)) <= r2
                    && !jump(raster, c, i, j, d, params.jump)
                {
                    let (ra, rb) = (dsu.find(k as u32), dsu.find(kj as u32));
                    dsu.link(ra, rb);
                }
            }
        }
    }
    let mut size = vec![0usize; n];
    for k in 0..n {
        if !marked[k] {
            size[dsu.find(k as u32) as usize] += 1;
        }
    }
    let mut piece_of_root = vec![NONE; n];
    let mut pieces = 0u32;
    let mut label = vec![NONE; n];
    for k in 0..n {
        if marked[k] {
            continue;
        }
        let r = dsu.find(k as u32) as usize;
        if size[r] >= params.min_points.max(1) {
            if piece_of_root[r] == NONE {
                piece_of_root[r] = pieces;
                pieces += 1;
            }
            label[k] = piece_of_root[r];
        }
    }
    if pieces < 2 {
        return vec![cluster];
    }
    // Flood from the seeds, shortest raster edge first (ties by the order queued).
    let mut queue = BinaryHeap::new();
    let mut seq = 0u64;
    let mut push_edges =
        |queue: &mut BinaryHeap<Reverse<(u32, u64, u32, u32)>>, label: &[u32], k: usize| {
            let i = cluster[k];
            let p = raster.point(i);
            for &d in &STEPS {
                if let Some(j) = raster.along(i, d, 1, c) {
                    let kj = local(j);
                    let d2 = dist2(&p, &raster.point(j));
                    if label[kj] == NONE && d2 <= r2 {
                        // Non-negative f32s order as their bits do.
                        queue.push(Reverse((d2.to_bits(), seq, kj as u32, label[k])));
                        seq += 1;
                    }
                }
            }
        };
    for k in 0..n {
        if label[k] != NONE {
            push_edges(&mut queue, &label, k);
        }
    }
    while let Some(Reverse((_, _, k, piece))) = queue.pop() {
        let k = k as usize;
        if label[k] != NONE {
            continue;
        }
        label[k] = piece;
        push_edges(&mut queue, &label, k);
    }
    // The rest: the piece of the nearest flooded point.
    if label.contains(&NONE) {
        let flooded: Vec<usize> = (0..n).filter(|&k| label[k] != NONE).collect();
        let pts: Vec<[f32; 3]> = flooded.iter().map(|&k| raster.point(cluster[k])).collect();
        if let Ok(tree) = ImmutableKdTree::<f32, 3>::new_from_slice(&pts) {
            for k in 0..n {
                if label[k] == NONE {
                    let near = tree
                        .query(&raster.point(cluster[k]))
                        .nearest_one::<SquaredEuclidean<f32>>()
                        .execute();
                    label[k] = label[flooded[near.item as usize]];
                }
            }
        }
    }
    let mut out = vec![Vec::new(); pieces as usize];
    for (k, &i) in cluster.iter().enumerate() {
        // A point no tree reached (none can be left) stays with the first piece.
        let piece = if label[k] == NONE { 0 } else { label[k] };
        out[piece as usize].push(i);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An organised raster `w` x `h` of 0.7 mm pixels seen from above, height `z(u, v)` (m),
    /// every pixel a point; with the one cluster of all of them.
    #[allow(clippy::cast_precision_loss, clippy::cast_possible_truncation)]
    fn raster(w: usize, h: usize, z: impl Fn(usize, usize) -> f32) -> (BinPoints, ClusterList) {
        let mut points = BinPoints {
            width: w,
            height: h,
            points_bin: Vec::new(),
            pixel: Vec::new(),
        };
        for v in 0..h {
            for u in 0..w {
                points
                    .points_bin
                    .push([u as f32 * 7e-4, v as f32 * 7e-4, z(u, v)]);
                points.pixel.push((v * w + u) as u32);
            }
        }
        let all = (0..(w * h) as u32).collect();
        (points, vec![all])
    }

    const PARAMS: CreaseParams = CreaseParams {
        angle_deg: 0.0,
        reach: 0.003,
        tolerance: 0.004,
        jump: 2.0,
        min_points: 200,
    };

    #[test]
    fn a_step_onto_a_lower_surface_splits_the_cluster_there() {
        // Two flat tops 2.5 mm apart in height, touching at column 30: Euclidean joins them.
        let (points, clusters) = raster(60, 40, |u, _| if u < 30 { 0.0325 } else { 0.03 });
        let pieces = split_at_creases(&points, clusters.clone(), &PARAMS);
        assert_eq!(pieces.len(), 2);
        for piece in &pieces {
            let high = points.points_bin[piece[0] as usize][2] > 0.031;
            assert_eq!(piece.len(), 30 * 40);
            assert!(piece
                .iter()
                .all(|&i| (points.points_bin[i as usize][2] > 0.031) == high));
        }
        // Off, or on a cloud that has lost its raster: whole.
        let off = CreaseParams {
            jump: 0.0,
            ..PARAMS
        };
        assert_eq!(split_at_creases(&points, clusters.clone(), &off), clusters);
        let unorganised = BinPoints {
            width: points.len(),
            height: 1,
            ..points.clone()
        };
        assert_eq!(
            split_at_creases(&unorganised, clusters.clone(), &PARAMS),
            clusters
        );
    }

    #[test]
    fn one_surface_stays_whole() {
        // A ramp steeper than 60 degrees is sampled sparsely all along: no step.
        #[allow(clippy::cast_precision_loss)]
        let (points, clusters) = raster(60, 40, |u, _| 0.02 + u as f32 * 1.3e-3);
        assert_eq!(
            split_at_creases(&points, clusters.clone(), &PARAMS),
            clusters
        );
        // A convex cap of 3 cm radius, and the same with a 1 mm step too small to be a jump.
        #[allow(clippy::cast_precision_loss)]
        let cap = |u: usize, v: usize| {
            let (x, y) = ((u as f32 - 30.0) * 7e-4, (v as f32 - 20.0) * 7e-4);
            (0.03f32 * 0.03 - x * x - y * y).sqrt()
        };
        let (points, clusters) = raster(60, 40, cap);
        assert_eq!(
            split_at_creases(&points, clusters.clone(), &PARAMS),
            clusters
        );
        let (points, clusters) = raster(60, 40, |u, v| cap(u, v) + if u < 30 { 1e-3 } else { 0.0 });
        assert_eq!(
            split_at_creases(&points, clusters.clone(), &PARAMS),
            clusters
        );
        // Too small to hold two pieces of the minimum size.
        let (points, clusters) = raster(20, 15, |u, _| if u < 10 { 0.0325 } else { 0.03 });
        assert_eq!(
            split_at_creases(&points, clusters.clone(), &PARAMS),
            clusters
        );
    }

    #[test]
    fn a_valley_is_concave_and_a_ridge_is_not() {
        let tan = 40f32.to_radians().tan();
        // A valley of two 45 degree slopes turns 90 degrees.
        assert!(concave([-1.0, 0.0, 1.0], [0.0; 3], [1.0, 0.0, 1.0], tan));
        assert!(!concave([-1.0, 0.0, -1.0], [0.0; 3], [1.0, 0.0, -1.0], tan));
        // A flat run does not turn; a 30 degree turn is under 40.
        assert!(!concave([-1.0, 0.0, 0.0], [0.0; 3], [1.0, 0.0, 0.0], tan));
        let t30 = 30f32.to_radians().tan();
        assert!(!concave([-1.0, 0.0, 0.0], [0.0; 3], [1.0, 0.0, t30], tan));
        assert!(concave(
            [-1.0, 0.0, 0.0],
            [0.0; 3],
            [1.0, 0.0, 50f32.to_radians().tan()],
            tan
        ));
        // Either direction along the line.
        assert!(concave([1.0, 0.0, 1.0], [0.0; 3], [-1.0, 0.0, 1.0], tan));
        // A step down onto a lower surface is concave at its foot.
        assert!(concave(
            [-0.001, 0.0, 0.003],
            [0.0; 3],
            [0.003, 0.0, 0.0],
            tan
        ));
    }
}
