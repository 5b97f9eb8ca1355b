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
//! A third test, on by default: raster neighbours are cut apart where the surface folds
//! concave between them by more than [`CreaseParams::fold_deg`], each side's normal from its
//! own side's points only, so a seam where two objects meet at one height (no step) in a
//! valley is cut, while a convex edge of one object is not.
//!
//! Two refinements, off by default (each split about as many single objects as it separated
//! merged ones, `segment.rs`): the concavity test only near a jump
//! ([`CreaseParams::near_jump`]), and seeds smaller than the minimum when their boundary is
//! mostly a step ([`CreaseParams::small_seed`]).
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
    /// A region smaller than `min_points` but at least this share of it is a seed too when
    /// its seam is mostly a step ([`CreaseParams::seam_step`]); 0 keeps only full-size seeds.
    pub small_seed: f32,
    /// Share of a small region's boundary (raster edges out of it) that must be jumps for
    /// it to be a seed: a second object cut off by a step, not a fragment of the first.
    pub seam_step: f32,
    /// When above 0, m: the concavity test marks only points this near a jump (over the
    /// surface), where a step seam runs on as a valley between the two objects.
    pub near_jump: f32,
    /// When above 0, degrees: raster neighbours are also cut apart where the surface folds
    /// concave between them by more than this ([`fold`]); 0 turns the test off.
    pub fold_deg: f32,
}

impl CreaseParams {
    /// The fewest points of a seed: `min_points`, or its `small_seed` share when small
    /// seeds are on (they need the jump test, which finds their seams).
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        clippy::cast_precision_loss
    )]
    fn smallest_seed(&self) -> usize {
        let min = self.min_points.max(1);
        if self.small_seed > 0.0 && self.small_seed < 1.0 && self.jump > 1.0 {
            ((min as f32 * self.small_seed).ceil() as usize).clamp(1, min)
        } else {
            min
        }
    }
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

impl<'a> Raster<'a> {
    /// The raster of the clusters `candidate` takes (`pixels` = width x height).
    #[allow(clippy::cast_possible_truncation)]
    fn new(
        points: &'a BinPoints,
        clusters: &ClusterList,
        pixels: usize,
        candidate: impl Fn(&Vec<u32>) -> bool,
    ) -> Self {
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
        raster
    }

    /// The point `steps` pixels from point `i` along (du, dv), if it lies in cluster `c`.
    fn along(&self, i: u32, (du, dv): (isize, isize), steps: isize, c: u32) -> Option<u32> {
        let (u, v) = self.pixel_of(i);
        self.at_pixel((u + du * steps, v + dv * steps), c)
    }

    /// Point `i`'s pixel: column, row.
    #[allow(clippy::cast_possible_wrap)]
    fn pixel_of(&self, i: u32) -> (isize, isize) {
        let w = self.points.width;
        let pix = self.points.pixel[i as usize] as usize;
        ((pix % w) as isize, (pix / w) as isize)
    }

    /// The point at pixel (u, v), if it lies in cluster `c`.
    #[allow(clippy::cast_possible_wrap, clippy::cast_sign_loss)]
    fn at_pixel(&self, (u, v): (isize, isize), c: u32) -> Option<u32> {
        let w = self.points.width;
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
    let on = (params.angle_deg > 0.0 && params.angle_deg < 90.0
        || params.jump > 1.0
        || params.fold_deg > 0.0)
        && params.reach > 0.0;
    let smallest = params.smallest_seed();
    let candidate = |c: &Vec<u32>| c.len() >= params.min_points.max(1) + smallest;
    let Some(pixels) = pixels.filter(|_| on && h > 1 && points.pixel.len() == points.len()) else {
        return clusters;
    };
    if !clusters.iter().any(candidate) || points.pixel.iter().any(|&p| p as usize >= pixels) {
        return clusters;
    }
    let raster = Raster::new(points, &clusters, pixels, candidate);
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

/// One side's surface normal at point `p` (at pixel `(u, v)`), up (z >= 0), not normalised:
/// the tangent `along` the line, and the tangent across it through `p` (centred where both
/// neighbours are in the cluster, else one-sided); `None` where a side has no points.
#[inline(always)]
fn side_normal(
    raster: &Raster,
    c: u32,
    (p, (u, v)): ([f32; 3], (isize, isize)),
    along: [f32; 3],
    e: (isize, isize),
    steps: isize,
) -> Option<[f32; 3]> {
    let across_point = |n: isize| {
        raster
            .at_pixel((u + e.0 * n, v + e.1 * n), c)
            .map(|k| raster.point(k))
    };
    let (fwd, bwd) = (across_point(steps), across_point(-steps));
    let across = match (fwd, bwd) {
        (Some(a), Some(b)) => sub(a, b),
        (Some(a), None) => sub(a, p),
        (None, Some(b)) => sub(p, b),
        (None, None) => return None,
    };
    let n = cross(along, across);
    Some(if n[2] < 0.0 { [-n[0], -n[1], -n[2]] } else { n })
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Whether the surface folds concave between point `i` and its raster neighbour `j` (one
/// pixel along `d`) by more than the angle whose cosine is `cos_max`: the normal on `i`'s
/// side from the points up to `steps` pixels behind `i`, the normal on `j`'s side from those
/// ahead of `j`, so neither mixes the two surfaces of a seam. Concave as LCCP's convexity
/// criterion says: the normals turn towards each other, (n_i - n_j) . (a - b) < 0 for `a`
/// behind `i` and `b` ahead of `j`. Points farther than `span2` (squared) are across a gap.
#[allow(clippy::too_many_arguments)]
fn fold(
    raster: &Raster,
    c: u32,
    i: u32,
    j: u32,
    d: (isize, isize),
    steps: isize,
    cos_max: f32,
    span2: f32,
) -> bool {
    // Pixel arithmetic from `i`'s pixel (`j` is the next one along `d`).
    let (u, v) = raster.pixel_of(i);
    let ahead = |n: isize| (u + d.0 * n, v + d.1 * n);
    let (Some(a), Some(b)) = (
        raster.at_pixel(ahead(-steps), c),
        raster.at_pixel(ahead(1 + steps), c),
    ) else {
        return false;
    };
    let (pa, pi, pj, pb) = (
        raster.point(a),
        raster.point(i),
        raster.point(j),
        raster.point(b),
    );
    if dist2(&pa, &pi) > span2 || dist2(&pb, &pj) > span2 {
        return false;
    }
    let e = (d.1, d.0);
    let (Some(ni), Some(nj)) = (
        side_normal(raster, c, (pi, ahead(0)), sub(pi, pa), e, steps),
        side_normal(raster, c, (pj, ahead(1)), sub(pb, pj), e, steps),
    ) else {
        return false;
    };
    let (li, lj) = (dot(ni, ni).sqrt(), dot(nj, nj).sqrt());
    if li <= 0.0 || lj <= 0.0 {
        return false;
    }
    let (ni, nj) = (
        [ni[0] / li, ni[1] / li, ni[2] / li],
        [nj[0] / lj, nj[1] / lj, nj[2] / lj],
    );
    dot(ni, nj) < cos_max && dot(sub(ni, nj), sub(pa, pb)) < 0.0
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

/// The regions of cluster `c` between cuts: unmarked raster neighbours (right, down) within
/// `r2` (squared) are joined unless `cut` says the edge between them is cut. `cut` runs only
/// on edges between points not joined yet: an edge within a region cannot change the
/// regions, and the fold's normals are most of the stage's cost (a cluster of one smooth
/// surface tests about one edge a point instead of two).
#[allow(clippy::cast_possible_truncation)]
fn regions(
    raster: &Raster,
    c: u32,
    cluster: &[u32],
    marked: &[bool],
    r2: f32,
    cut: impl Fn(u32, u32, (isize, isize)) -> bool,
) -> Dsu {
    let mut dsu = Dsu::new(cluster.len());
    for (k, &i) in cluster.iter().enumerate() {
        if marked[k] {
            continue;
        }
        for &d in &STEPS[..2] {
            if let Some(j) = raster.along(i, d, 1, c) {
                let kj = raster.local[j as usize];
                if !marked[kj as usize] && dist2(&raster.point(i), &raster.point(j)) <= r2 {
                    let (ra, rb) = (dsu.find(k as u32), dsu.find(kj));
                    if ra != rb && !cut(i, j, d) {
                        dsu.link(ra, rb);
                    }
                }
            }
        }
    }
    dsu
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
    let near_only = params.near_jump > 0.0;
    let folds = params.fold_deg > 0.0 && params.fold_deg < 180.0;
    let cos_fold = params.fold_deg.to_radians().cos();
    if !folds && (!tan.is_finite() || near_only) && !any_jump(raster, c, &cluster, params.jump) {
        return vec![cluster];
    }
    let local = |i: u32| raster.local[i as usize] as usize;
    let r2 = params.tolerance * params.tolerance;
    // Within `near_jump` of a jump, over raster neighbours within tolerance (breadth first
    // from the jumps' ends, in pixels): where a step seam runs on as a valley.
    let near: Option<Vec<bool>> = (near_only && tan.is_finite()).then(|| {
        #[allow(clippy::cast_possible_truncation, clippy::cast_precision_loss)]
        let radius = ((params.near_jump / params.reach * steps as f32).round() as u32).max(1);
        let mut depth = vec![u32::MAX; n];
        let mut frontier = Vec::new();
        for (k, &i) in cluster.iter().enumerate() {
            let ends = STEPS.iter().any(|&d| {
                raster
                    .along(i, d, 1, c)
                    .is_some_and(|j| jump(raster, c, i, j, d, params.jump))
            });
            if ends {
                depth[k] = 0;
                frontier.push(k);
            }
        }
        for level in 1..=radius {
            let mut next = Vec::new();
            for &k in &frontier {
                let i = cluster[k];
                for &d in &STEPS {
                    if let Some(j) = raster.along(i, d, 1, c) {
                        let kj = local(j);
                        if depth[kj] == u32::MAX && dist2(&raster.point(i), &raster.point(j)) <= r2
                        {
                            depth[kj] = level;
                            next.push(kj);
                        }
                    }
                }
            }
            frontier = next;
        }
        depth.iter().map(|&d| d != u32::MAX).collect()
    });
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
            .enumerate()
            .map(|(k, &i)| {
                if near.as_ref().is_some_and(|near| !near[k]) {
                    return false;
                }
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
    // A raster edge is cut where it steps onto another surface or folds concave.
    let cut = |i: u32, j: u32, d: (isize, isize)| {
        jump(raster, c, i, j, d, params.jump)
            || folds && fold(raster, c, i, j, d, steps, cos_fold, span2)
    };
    let mut dsu = regions(raster, c, &cluster, &marked, r2, cut);
    let mut size = vec![0usize; n];
    for k in 0..n {
        if !marked[k] {
            size[dsu.find(k as u32) as usize] += 1;
        }
    }
    let min = params.min_points.max(1);
    let smallest = params.smallest_seed();
    // Small regions' seams: raster edges out of the region, and how many of them are jumps.
    let mut seam = vec![(0u32, 0u32); if smallest < min { n } else { 0 }];
    if smallest < min {
        let root: Vec<u32> = (0..n as u32).map(|k| dsu.find(k)).collect();
        for (k, &i) in cluster.iter().enumerate() {
            let r = root[k] as usize;
            if marked[k] || size[r] < smallest || size[r] >= min {
                continue;
            }
            for &d in &STEPS {
                let j = raster.along(i, d, 1, c);
                if j.is_some_and(|j| !marked[local(j)] && root[local(j)] as usize == r) {
                    continue;
                }
                seam[r].0 += 1;
                if j.is_some_and(|j| cut(i, j, d)) {
                    seam[r].1 += 1;
                }
            }
        }
    }
    #[allow(clippy::cast_precision_loss)]
    let seed = |r: usize| {
        size[r] >= min
            || size[r] >= smallest
                && seam[r].0 > 0
                && seam[r].1 as f32 >= params.seam_step * seam[r].0 as f32
    };
    let mut piece_of_root = vec![NONE; n];
    let mut pieces = 0u32;
    let mut label = vec![NONE; n];
    for k in 0..n {
        if marked[k] {
            continue;
        }
        let r = dsu.find(k as u32) as usize;
        if seed(r) {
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
        small_seed: 0.0,
        seam_step: 0.0,
        near_jump: 0.0,
        fold_deg: 0.0,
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
    fn a_small_piece_is_kept_apart_only_when_its_seam_is_mostly_a_step() {
        // A 40-column top and a 20-column lower piece (800 points) under the minimum of 1000.
        let (points, clusters) = raster(60, 40, |u, _| if u < 40 { 0.0325 } else { 0.03 });
        let params = CreaseParams {
            min_points: 1000,
            ..PARAMS
        };
        assert_eq!(
            split_at_creases(&points, clusters.clone(), &params),
            clusters
        );
        // Its boundary: 40 step edges at the seam, 80 to the raster's edge (no points).
        let small = |seam_step| CreaseParams {
            small_seed: 0.5,
            seam_step,
            ..params
        };
        let pieces = split_at_creases(&points, clusters.clone(), &small(0.3));
        let mut sizes: Vec<usize> = pieces.iter().map(Vec::len).collect();
        sizes.sort_unstable();
        assert_eq!(sizes, [800, 1600]);
        assert_eq!(
            split_at_creases(&points, clusters.clone(), &small(0.4)),
            clusters
        );
        // Under the small-seed share of the minimum: flooded.
        let tiny = CreaseParams {
            small_seed: 0.9,
            ..small(0.3)
        };
        assert_eq!(split_at_creases(&points, clusters.clone(), &tiny), clusters);
    }

    #[test]
    fn near_jump_keeps_the_angle_test_off_a_valley_with_no_step() {
        // One trough of two 45 degree slopes: the angle test alone cuts it at its valley.
        #[allow(clippy::cast_precision_loss)]
        let (points, clusters) = raster(60, 40, |u, _| 0.03 + (u as f32 - 30.0).abs() * 7e-4);
        let angle = CreaseParams {
            angle_deg: 40.0,
            ..PARAMS
        };
        assert!(split_at_creases(&points, clusters.clone(), &angle).len() > 1);
        let near = CreaseParams {
            near_jump: 0.004,
            ..angle
        };
        assert_eq!(split_at_creases(&points, clusters.clone(), &near), clusters);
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

    /// The fold test at the host's default angle, no other cut.
    const FOLD: CreaseParams = CreaseParams {
        jump: 0.0,
        fold_deg: crate::segment::DEFAULT_CREASE_FOLD,
        ..PARAMS
    };

    /// A flat top for columns under 30, then a face rising at `deg` degrees (+) or falling (-).
    #[allow(clippy::cast_precision_loss)]
    fn fold_at_30(deg: f32) -> impl Fn(usize, usize) -> f32 {
        let slope = deg.to_radians().tan() * 7e-4;
        move |u, _| 0.03 + u.saturating_sub(30) as f32 * slope
    }

    #[test]
    fn a_seam_folding_concave_past_the_fold_angle_splits_the_cluster_there() {
        // A box's flat top against a neighbour's face leaning at 75 degrees, meeting at one
        // height: no step (0.7 mm at the seam), a valley of 75 degrees.
        const { assert!(FOLD.fold_deg > 0.0 && FOLD.fold_deg < 75.0) };
        let (points, clusters) = raster(60, 40, fold_at_30(75.0));
        assert_eq!(
            split_at_creases(&points, clusters.clone(), &PARAMS),
            clusters
        );
        let pieces = split_at_creases(&points, clusters.clone(), &FOLD);
        assert_eq!(pieces.len(), 2);
        let column = |i: u32| points.pixel[i as usize] as usize % 60;
        for piece in &pieces {
            let flat = column(piece[0]) < 30;
            // The seam's own column may go either way; every other column stays on its side.
            assert!(piece
                .iter()
                .all(|&i| column(i) == 30 || (column(i) < 30) == flat));
            assert!((29 * 40..=31 * 40).contains(&piece.len()));
        }
    }

    #[test]
    fn one_object_folded_convex_or_gently_stays_whole() {
        const { assert!(FOLD.fold_deg > 30.0) };
        // A ridge falling away at 75 degrees (a box's edge seen over its corner), and a
        // valley of 30 degrees (one bent object): neither is a concave fold past the angle.
        for deg in [-75.0, 30.0] {
            let (points, clusters) = raster(60, 40, fold_at_30(deg));
            assert_eq!(
                split_at_creases(&points, clusters.clone(), &FOLD),
                clusters,
                "{deg}"
            );
        }
        // A convex cap of 3 cm radius.
        #[allow(clippy::cast_precision_loss)]
        let (points, clusters) = raster(60, 40, |u, v| {
            let (x, y) = ((u as f32 - 30.0) * 7e-4, (v as f32 - 20.0) * 7e-4);
            (0.03f32 * 0.03 - x * x - y * y).sqrt()
        });
        assert_eq!(split_at_creases(&points, clusters.clone(), &FOLD), clusters);
    }

    /// A raster `w` x `h` of 0.7 mm pixels of random surfaces, for comparing two ways of one
    /// test: the highest (folds concave where they meet) or the lowest (convex) of three random
    /// planes up to 80 degrees steep, a 2.5 mm step on some, 0.2 mm noise, 5 % of pixels
    /// missing; the points split into two clusters at a random column.
    #[allow(
        clippy::cast_precision_loss,
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss
    )]
    fn random_raster(seed: u64, w: usize, h: usize) -> (BinPoints, ClusterList) {
        use rand_core::{RngCore, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
        let mut unit = move || (rng.next_u32() >> 8) as f32 / (1u32 << 24) as f32;
        let planes: Vec<[f32; 3]> = (0..3)
            .map(|_| {
                let (slope, heading) = (
                    (unit() * 80.0).to_radians().tan(),
                    unit() * core::f32::consts::TAU,
                );
                [slope * heading.cos(), slope * heading.sin(), 0.03 * unit()]
            })
            .collect();
        let (highest, step, split) = (
            unit() < 0.5,
            unit() < 0.3,
            1 + (unit() * (w - 2) as f32) as usize,
        );
        let mut points = BinPoints {
            width: w,
            height: h,
            points_bin: Vec::new(),
            pixel: Vec::new(),
        };
        let mut clusters = vec![Vec::new(), Vec::new()];
        for v in 0..h {
            for u in 0..w {
                let noise = (unit() - 0.5) * 4e-4;
                if unit() < 0.05 {
                    continue;
                }
                let (x, y) = (u as f32 * 7e-4, v as f32 * 7e-4);
                let heights = planes.iter().map(|p| p[0] * x + p[1] * y + p[2]);
                let z = if highest {
                    heights.fold(f32::MIN, f32::max)
                } else {
                    heights.fold(f32::MAX, f32::min)
                };
                let z = z + noise + if step && u >= w / 2 { 0.0025 } else { 0.0 };
                clusters[usize::from(u >= split)].push(points.len() as u32);
                points.points_bin.push([x, y, z]);
                points.pixel.push((v * w + u) as u32);
            }
        }
        (points, clusters)
    }

    /// The fold test as it was first written, every point by [`Raster::along`] from its
    /// neighbour (the reference for the pixel arithmetic).
    #[allow(clippy::too_many_arguments)]
    fn fold_by_along(
        raster: &Raster,
        c: u32,
        i: u32,
        j: u32,
        d: (isize, isize),
        steps: isize,
        cos_max: f32,
        span2: f32,
    ) -> bool {
        let normal = |i: u32, along: [f32; 3], e: (isize, isize)| {
            let p = raster.point(i);
            let fwd = raster.along(i, e, steps, c).map(|k| raster.point(k));
            let bwd = raster.along(i, e, -steps, c).map(|k| raster.point(k));
            let across = match (fwd, bwd) {
                (Some(a), Some(b)) => sub(a, b),
                (Some(a), None) => sub(a, p),
                (None, Some(b)) => sub(p, b),
                (None, None) => return None,
            };
            let n = cross(along, across);
            Some(if n[2] < 0.0 { [-n[0], -n[1], -n[2]] } else { n })
        };
        let (Some(a), Some(b)) = (raster.along(i, d, -steps, c), raster.along(j, d, steps, c))
        else {
            return false;
        };
        let (pa, pi, pj, pb) = (
            raster.point(a),
            raster.point(i),
            raster.point(j),
            raster.point(b),
        );
        if dist2(&pa, &pi) > span2 || dist2(&pb, &pj) > span2 {
            return false;
        }
        let e = (d.1, d.0);
        let (Some(ni), Some(nj)) = (normal(i, sub(pi, pa), e), normal(j, sub(pb, pj), e)) else {
            return false;
        };
        let (li, lj) = (dot(ni, ni).sqrt(), dot(nj, nj).sqrt());
        if li <= 0.0 || lj <= 0.0 {
            return false;
        }
        let (ni, nj) = (
            [ni[0] / li, ni[1] / li, ni[2] / li],
            [nj[0] / lj, nj[1] / lj, nj[2] / lj],
        );
        dot(ni, nj) < cos_max && dot(sub(ni, nj), sub(pa, pb)) < 0.0
    }

    #[test]
    fn the_fold_test_by_pixel_arithmetic_equals_it_by_raster_lookups() {
        let (mut cuts, mut edges) = (0, 0);
        for seed in 0..24 {
            let (points, clusters) = random_raster(seed, 48, 36);
            let raster = Raster::new(&points, &clusters, 48 * 36, |_| true);
            for (c, cluster) in clusters.iter().enumerate() {
                let c = c as u32;
                for &i in cluster {
                    for d in STEPS {
                        let Some(j) = raster.along(i, d, 1, c) else {
                            continue;
                        };
                        for (steps, deg) in [(1, 30f32), (4, 60.0), (7, 80.0)] {
                            let (cos, span2) = (deg.to_radians().cos(), 0.02 * 0.02);
                            let fast = fold(&raster, c, i, j, d, steps, cos, span2);
                            assert_eq!(
                                fast,
                                fold_by_along(&raster, c, i, j, d, steps, cos, span2),
                                "seed {seed}, point {i}, {d:?}, {steps} steps"
                            );
                            cuts += usize::from(fast);
                            edges += 1;
                        }
                    }
                }
            }
        }
        // Both answers are exercised.
        assert!(cuts > 100 && cuts < edges - 100, "{cuts} of {edges}");
    }

    #[test]
    fn regions_test_only_edges_between_regions_and_equal_every_edge_tested() {
        let mut tested_share = Vec::new();
        for seed in 0..24 {
            let (points, clusters) = random_raster(seed, 48, 36);
            let raster = Raster::new(&points, &clusters, 48 * 36, |_| true);
            let (steps, cos, span2, r2) = (4, 60f32.to_radians().cos(), 0.02 * 0.02, 0.004 * 0.004);
            for (c, cluster) in clusters.iter().enumerate() {
                let c = c as u32;
                // Some points marked, as the angle test marks them.
                let marked: Vec<bool> = cluster.iter().map(|&i| i % 17 == 3).collect();
                let cut = |i: u32, j: u32, d| {
                    jump(&raster, c, i, j, d, 2.0) || fold(&raster, c, i, j, d, steps, cos, span2)
                };
                let tested = core::cell::Cell::new(0usize);
                let mut fast = regions(&raster, c, cluster, &marked, r2, |i, j, d| {
                    tested.set(tested.get() + 1);
                    cut(i, j, d)
                });
                // Every edge tested, in another order (down before right).
                let n = cluster.len();
                let mut every = Dsu::new(n);
                let mut edges = 0;
                for d in [STEPS[1], STEPS[0]] {
                    for (k, &i) in cluster.iter().enumerate() {
                        let Some(j) = raster.along(i, d, 1, c) else {
                            continue;
                        };
                        let kj = raster.local[j as usize];
                        if marked[k]
                            || marked[kj as usize]
                            || dist2(
                                &points.points_bin[i as usize],
                                &points.points_bin[j as usize],
                            ) > r2
                        {
                            continue;
                        }
                        edges += 1;
                        if !cut(i, j, d) {
                            let (ra, rb) = (every.find(k as u32), every.find(kj));
                            every.link(ra, rb);
                        }
                    }
                }
                // The same partition: each point's region named by its first point.
                let names = |dsu: &mut Dsu| {
                    let mut first = vec![u32::MAX; n];
                    (0..n as u32)
                        .map(|k| {
                            let r = dsu.find(k) as usize;
                            if first[r] == u32::MAX {
                                first[r] = k;
                            }
                            first[r]
                        })
                        .collect::<Vec<u32>>()
                };
                assert_eq!(
                    names(&mut fast),
                    names(&mut every),
                    "seed {seed}, cluster {c}"
                );
                tested_share.push(tested.get() as f64 / edges.max(1) as f64);
            }
        }
        // Most clusters are one surface with a few folds: about one edge in two is tested.
        tested_share.sort_by(f64::total_cmp);
        let median = tested_share[tested_share.len() / 2];
        assert!(median < 0.7, "{median}");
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
