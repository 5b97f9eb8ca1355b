//! Euclidean cluster extraction with PCL's semantics (`pcl::EuclideanClusterExtraction`):
//! clusters are the connected components of the graph joining points at most `tolerance`
//! apart; components smaller than `min_size` or larger than `max_size` are dropped (not
//! split); the rest come largest first.
//!
//! Two ways to find the same components:
//! - [`kdtree_clusters`]: radius queries on a kd-tree (kiddo), as PCL does; any cloud.
//! - [`organised_clusters`]: for an organised scan, every point within `tolerance` of a
//!   pixel's point lies inside an image window whose half-size follows from the pinhole
//!   model (see [`window_half_size`]), so candidates are read off the raster with no tree.
//!   The window is widened by the measured reprojection error of the scan, so it never
//!   misses a neighbour, and the two functions return identical clusters (tested).

use kiddo::{ImmutableKdTree, SquaredEuclidean};

use crate::cloud::{Cloud, Intrinsics};
use crate::frame::BinPoints;

/// Clusters as sorted point indices (into the `BinPoints` given), largest first; ties by
/// smallest member index, so the order is a pure function of the input.
pub type ClusterList = Vec<Vec<u32>>;

fn dist2(a: &[f32; 3], b: &[f32; 3]) -> f32 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
}

/// Keeps components within the size limits, each sorted, largest first.
fn finish(mut clusters: ClusterList, min_size: usize, max_size: usize) -> ClusterList {
    clusters.retain(|c| c.len() >= min_size && c.len() <= max_size);
    for c in &mut clusters {
        c.sort_unstable();
    }
    clusters.sort_by(|a, b| b.len().cmp(&a.len()).then(a[0].cmp(&b[0])));
    clusters
}

/// PCL's breadth-first extraction over kiddo radius queries. `O(n log n)` build plus one
/// radius query per point.
#[allow(clippy::cast_possible_truncation)]
pub fn kdtree_clusters(
    points: &[[f32; 3]],
    tolerance: f32,
    min_size: usize,
    max_size: usize,
) -> ClusterList {
    if points.is_empty() {
        return Vec::new();
    }
    let Ok(tree) = ImmutableKdTree::<f32, 3>::new_from_slice(points) else {
        return Vec::new();
    };
    let r2 = tolerance * tolerance;
    let mut processed = vec![false; points.len()];
    let mut clusters = Vec::new();
    let mut queue: Vec<u32> = Vec::new();
    for seed in 0..points.len() {
        if processed[seed] {
            continue;
        }
        processed[seed] = true;
        queue.clear();
        queue.push(seed as u32);
        let mut head = 0;
        while head < queue.len() {
            let p = points[queue[head] as usize];
            head += 1;
            let found = tree
                .query(&p)
                .within::<SquaredEuclidean<f32>>(r2)
                .unsorted()
                .execute();
            for n in found {
                let j = n.item as usize;
                if let Some(done) = processed.get_mut(j) {
                    if !*done {
                        *done = true;
                        queue.push(n.item);
                    }
                }
            }
        }
        clusters.push(queue.clone());
    }
    finish(clusters, min_size, max_size)
}

/// A grid cell's side over the tolerance: its diagonal (sqrt 3 sides) is 0.999 of the
/// tolerance, so any two points of one cell are neighbours, with room for f32 rounding.
const CELL_PER_TOLERANCE: f64 = 0.999 / 1.732_050_807_568_877_2;

/// Cells on either side, along each axis, that can hold a neighbour: a tolerance is 1.734
/// cell sides, so a neighbour's cell is at most 2 away.
const REACH: usize = 2;

/// Columns (x-y cells) of the grid beyond this many per point plus [`GRID_COLUMNS_FREE`]
/// make [`grid_clusters`] decline (a cloud spread far wider than its points cover).
const GRID_COLUMNS_PER_POINT: usize = 4;

/// Columns any cloud may use, however few its points.
const GRID_COLUMNS_FREE: usize = 1 << 16;

/// Euclidean clusters of any cloud through a grid of cells a little under tolerance / sqrt 3
/// on a side: the points of one cell are all within tolerance of each other, so a cell is
/// one node of a union-find and two cells (at most two apart on every axis) are joined at
/// the first pair of their points within tolerance, once per pair of cells not joined yet.
/// The work follows the occupied cells, not the points or the image resolution, and it
/// needs neither a raster nor intrinsics, so noisy, tilted, distorted or downsampled scans
/// take the same path. `None` when the points' extent needs more than
/// `4 * n + 65536` grid columns (x-y cells), or a coordinate is not finite, or the tolerance
/// is not positive (then use [`kdtree_clusters`]).
///
/// Points are counting-sorted into x-y columns (one dense array over the extent, the
/// columns of a bin) and sorted by height cell within each column; a cell's candidate
/// neighbours are the cells of the 5 x 5 columns around it within two height cells, each
/// pair visited once.
#[allow(
    clippy::cast_possible_truncation,
    clippy::cast_sign_loss,
    clippy::cast_precision_loss
)]
pub fn grid_clusters(
    points: &[[f32; 3]],
    tolerance: f32,
    min_size: usize,
    max_size: usize,
) -> Option<ClusterList> {
    let n = points.len();
    if n == 0 {
        return Some(Vec::new());
    }
    if !(tolerance.is_finite() && tolerance > 0.0) || n >= (u32::MAX / 2) as usize {
        return None;
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for a in 0..3 {
            let v = f64::from(p[a]);
            if !v.is_finite() {
                return None;
            }
            lo[a] = lo[a].min(v);
            hi[a] = hi[a].max(v);
        }
    }
    let side = f64::from(tolerance) * CELL_PER_TOLERANCE;
    // f64 keeps the cell of an f32 coordinate exact to far below a cell's width.
    let cell_of = |v: f32, a: usize| ((f64::from(v) - lo[a]) / side) as usize;
    let dims: [f64; 3] = core::array::from_fn(|a| ((hi[a] - lo[a]) / side).floor() + 1.0);
    let max_columns = (GRID_COLUMNS_PER_POINT * n + GRID_COLUMNS_FREE) as f64;
    if dims[0] * dims[1] > max_columns || dims[2] > f64::from(u32::MAX) {
        return None;
    }
    let (nx, ny) = (dims[0] as usize, dims[1] as usize);
    let columns = nx * ny;

    // Counting sort of the points by column, then by height cell (and index) in a column.
    let mut cell_of_point = Vec::with_capacity(n);
    let mut start = vec![0u32; columns + 1];
    for p in points {
        let c = cell_of(p[0], 0) * ny + cell_of(p[1], 1);
        cell_of_point.push((c as u32, cell_of(p[2], 2) as u32));
        start[c + 1] += 1;
    }
    for c in 0..columns {
        start[c + 1] += start[c];
    }
    // (height cell, index) as one key: sorting a column's keys sorts its points by height.
    let mut keys = vec![0u64; n];
    {
        let mut next = start.clone();
        for (i, &(c, h)) in cell_of_point.iter().enumerate() {
            keys[next[c as usize] as usize] = (u64::from(h) << 32) | i as u64;
            next[c as usize] += 1;
        }
    }
    drop(cell_of_point);
    // Cells: runs of one height cell in a column. `column_cells[c]..column_cells[c + 1]`
    // are column c's cells, `cell_start[k]..cell_start[k + 1]` cell k's points in `order`.
    let mut column_cells = vec![0u32; columns + 1];
    let mut cell_start: Vec<u32> = Vec::new();
    let mut cell_height: Vec<u32> = Vec::new();
    for c in 0..columns {
        let (s, e) = (start[c] as usize, start[c + 1] as usize);
        keys[s..e].sort_unstable();
        let mut k = s;
        while k < e {
            let h = (keys[k] >> 32) as u32;
            cell_start.push(k as u32);
            cell_height.push(h);
            while k < e && (keys[k] >> 32) as u32 == h {
                k += 1;
            }
        }
        column_cells[c + 1] = cell_start.len() as u32;
    }
    drop(start);
    cell_start.push(n as u32);
    let cells = cell_height.len();
    let order: Vec<u32> = keys.iter().map(|&k| k as u32).collect();
    drop(keys);
    // The points in cell order, so a cell's points are contiguous in memory, and each cell's
    // bounding box: two cells whose boxes are over tolerance apart have no pair to test.
    let sorted: Vec<[f32; 3]> = order.iter().map(|&i| points[i as usize]).collect();
    let boxes: Vec<[[f32; 3]; 2]> = (0..cells)
        .map(|k| {
            let mut b = [[f32::INFINITY; 3], [f32::NEG_INFINITY; 3]];
            for p in &sorted[cell_start[k] as usize..cell_start[k + 1] as usize] {
                for a in 0..3 {
                    b[0][a] = b[0][a].min(p[a]);
                    b[1][a] = b[1][a].max(p[a]);
                }
            }
            b
        })
        .collect();

    let r2 = tolerance * tolerance;
    let points_of = |k: usize| &sorted[cell_start[k] as usize..cell_start[k + 1] as usize];
    let near =
        |a: &[[f32; 3]], b: &[[f32; 3]]| a.iter().any(|p| b.iter().any(|q| dist2(p, q) <= r2));
    // The boxes' gap, squared, under-estimated a little so rounding never skips a pair.
    let boxes_apart = |a: usize, b: usize| {
        let (a, b) = (&boxes[a], &boxes[b]);
        let mut g = 0.0f32;
        for k in 0..3 {
            let d = (a[0][k] - b[1][k]).max(b[0][k] - a[1][k]).max(0.0);
            g += d * d;
        }
        g * 0.999 > r2
    };
    let mut dsu = Dsu::new(cells);
    let join = |dsu: &mut Dsu, a: usize, b: usize| {
        let (ra, rb) = (dsu.find(a as u32), dsu.find(b as u32));
        if ra != rb && !boxes_apart(a, b) && near(points_of(a), points_of(b)) {
            dsu.link(ra, rb);
        }
    };
    for x in 0..nx {
        for y in 0..ny {
            let col = x * ny + y;
            let own = column_cells[col] as usize..column_cells[col + 1] as usize;
            for a in own.clone() {
                let h = cell_height[a];
                // This column: the cells above, within reach.
                for (b, &h2) in cell_height.iter().enumerate().take(own.end).skip(a + 1) {
                    if h2 > h + REACH as u32 {
                        break;
                    }
                    join(&mut dsu, a, b);
                }
                // Later columns: the rest of this row of columns, and the next REACH rows.
                for x2 in x..=(x + REACH).min(nx - 1) {
                    let y_from = if x2 == x {
                        y + 1
                    } else {
                        y.saturating_sub(REACH)
                    };
                    for y2 in y_from..=(y + REACH).min(ny - 1) {
                        let col2 = x2 * ny + y2;
                        let (s, e) = (column_cells[col2] as usize, column_cells[col2 + 1] as usize);
                        if s == e {
                            continue;
                        }
                        let low = h.saturating_sub(REACH as u32);
                        let first = s + cell_height[s..e].partition_point(|&h2| h2 < low);
                        for (b, &h2) in cell_height.iter().enumerate().take(e).skip(first) {
                            if h2 > h + REACH as u32 {
                                break;
                            }
                            join(&mut dsu, a, b);
                        }
                    }
                }
            }
        }
    }

    // Components as point indices, in index order within each.
    const NONE: u32 = u32::MAX;
    let mut cluster_of_root = vec![NONE; cells];
    let mut label = vec![NONE; n];
    let mut clusters: ClusterList = Vec::new();
    for k in 0..cells {
        let r = dsu.find(k as u32) as usize;
        if cluster_of_root[r] == NONE {
            cluster_of_root[r] = clusters.len() as u32;
            clusters.push(Vec::new());
        }
        let c = cluster_of_root[r];
        for &i in &order[cell_start[k] as usize..cell_start[k + 1] as usize] {
            label[i as usize] = c;
        }
    }
    for (i, &c) in label.iter().enumerate() {
        clusters[c as usize].push(i as u32);
    }
    Some(finish(clusters, min_size, max_size))
}

/// Disjoint sets with path halving and union by size. Hand-written: twenty lines, and the
/// crates that offer it (petgraph, disjoint-sets) would add a dependency for this alone.
struct Dsu {
    parent: Vec<u32>,
    size: Vec<u32>,
}

impl Dsu {
    #[allow(clippy::cast_possible_truncation)]
    fn new(n: usize) -> Self {
        Self {
            parent: (0..n as u32).collect(),
            size: vec![1; n],
        }
    }
    fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let g = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = g;
            x = g;
        }
        x
    }
    /// Joins two roots; returns the root of the union.
    fn link(&mut self, mut a: u32, mut b: u32) -> u32 {
        if a == b {
            return a;
        }
        if self.size[a as usize] < self.size[b as usize] {
            core::mem::swap(&mut a, &mut b);
        }
        self.parent[b as usize] = a;
        self.size[a as usize] += self.size[b as usize];
        a
    }
}

/// Image-window half-sizes (columns, rows) that contain every pixel whose point lies within
/// `tol` of the point `p_cam` seen at pixel (u, v).
///
/// For Q = P + d with |d| <= tol: |u(Q) - u(P)| = fx |dx Z - X dz| / (Z (Z + dz))
/// <= tol (fx + |X/Z| fx) / (Z - tol), and |X/Z| fx = |u(P) - cx|. `slack` adds the scan's
/// reprojection error (twice: once for each end) plus one pixel for rounding.
#[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
pub fn window_half_size(
    p_cam: [f32; 3],
    u: f64,
    v: f64,
    k: &Intrinsics,
    tol: f64,
    reproj_error: f64,
) -> Option<(usize, usize)> {
    let z = f64::from(p_cam[2]);
    if z - tol <= 0.0 {
        return None;
    }
    let slack = 2.0 * reproj_error + 1.0;
    let ru = tol * (k.fx + (u - k.cx).abs() + reproj_error) / (z - tol) + slack;
    let rv = tol * (k.fy + (v - k.cy).abs() + reproj_error) / (z - tol) + slack;
    // A window wider than the raster means "look everywhere": the caller falls back.
    (ru.is_finite() && rv.is_finite() && ru < 1e5 && rv < 1e5)
        .then(|| (ru.ceil() as usize, rv.ceil() as usize))
}

/// Distance, pixels (larger of the two axes), between each kept point's projection and its
/// raster position; `None` if a point is missing or behind the camera.
fn reprojection_errors(points: &BinPoints, cloud: &Cloud, k: &Intrinsics) -> Option<Vec<f64>> {
    let mut out = Vec::with_capacity(points.len());
    for &pix in &points.pixel {
        let p = (*cloud.points_cam.get(pix as usize)?)?;
        let (u, v) = project(p, k)?;
        let (pu, pv) = (
            f64::from(pix % points.width as u32),
            f64::from(pix / points.width as u32),
        );
        out.push((u - pu).abs().max((v - pv).abs()));
    }
    Some(out)
}

/// The pinhole projection (u, v) of a camera-frame point, pixels.
fn project(p: [f32; 3], k: &Intrinsics) -> Option<(f64, f64)> {
    let z = f64::from(p[2]);
    (z > 0.0).then(|| {
        (
            k.fx * f64::from(p[0]) / z + k.cx,
            k.fy * f64::from(p[1]) / z + k.cy,
        )
    })
}

/// Points that reproject to their pixel within this many pixels are searched through image
/// windows; the others (outliers of a noisy, filtered or mis-calibrated scan) are joined
/// exactly through their own projection and a kd-tree of the outliers alone.
pub const MAX_REPROJECTION_ERROR: f64 = 2.0;

/// Above this share of outliers the intrinsics do not describe the raster, and the whole
/// cloud goes to the kd-tree.
pub const MAX_OUTLIER_FRACTION: f64 = 0.25;

/// Euclidean clusters of an organised scan through image-space windows; `None` when the
/// scan is not organised, has no intrinsics, or more than [`MAX_OUTLIER_FRACTION`] of its
/// points reproject more than [`MAX_REPROJECTION_ERROR`] px off their pixel (then use
/// [`kdtree_clusters`]). `points` must come from `cloud` (same raster).
///
/// Every pair within `tolerance` is joined, so the clusters are PCL's: a pair of inliers
/// through the windows (widened by the inliers' largest error), a pair of an outlier and an
/// inlier through a window around the outlier's projection, a pair of outliers through a
/// kd-tree of the outliers.
#[allow(clippy::cast_possible_truncation, clippy::cast_precision_loss)]
pub fn organised_clusters(
    points: &BinPoints,
    cloud: &Cloud,
    tolerance: f32,
    min_size: usize,
    max_size: usize,
) -> Option<ClusterList> {
    let k = cloud.intrinsics.as_ref()?;
    let (w, h) = (points.width, points.height);
    if h <= 1 || w == 0 || cloud.width != w || cloud.height != h || w * h > u32::MAX as usize {
        return None;
    }
    let errors = reprojection_errors(points, cloud, k)?;
    let outliers: Vec<u32> = (0..points.len() as u32)
        .filter(|&i| errors[i as usize] > MAX_REPROJECTION_ERROR)
        .collect();
    if outliers.len() as f64 > MAX_OUTLIER_FRACTION * points.len() as f64 {
        return None;
    }
    let err = errors
        .iter()
        .copied()
        .filter(|&e| e <= MAX_REPROJECTION_ERROR)
        .fold(0.0, f64::max);
    const NONE: u32 = u32::MAX;
    let mut at = vec![NONE; w * h];
    for (i, &pix) in points.pixel.iter().enumerate() {
        *at.get_mut(pix as usize)? = i as u32;
    }
    let tol = f64::from(tolerance);
    let r2 = tolerance * tolerance;
    let mut dsu = Dsu::new(points.len());
    for (i, &pix) in points.pixel.iter().enumerate() {
        if errors[i] > MAX_REPROJECTION_ERROR {
            continue;
        }
        let (u, v) = (pix as usize % w, pix as usize / w);
        let p_cam = (*cloud.points_cam.get(pix as usize)?)?;
        let (ru, rv) = window_half_size(p_cam, u as f64, v as f64, k, tol, err)?;
        let p = points.points_bin[i];
        // The root of i's set, kept current so each neighbour costs one find.
        let mut root = dsu.find(i as u32);
        // Half window: rows above, and the left part of this row. Each pair is seen once,
        // from whichever end comes later in raster order.
        let u0 = u.saturating_sub(ru);
        let u1 = (u + ru).min(w - 1);
        for vv in v.saturating_sub(rv)..=v {
            let row = vv * w;
            let end = if vv == v { u } else { u1 + 1 };
            for uu in u0..end {
                let j = at[row + uu];
                if j == NONE {
                    continue;
                }
                if dist2(&p, &points.points_bin[j as usize]) <= r2 {
                    let rj = dsu.find(j);
                    root = dsu.link(root, rj);
                }
            }
        }
    }
    // Outlier to inlier: the window around the outlier's projection holds every inlier
    // within tolerance (the inlier's pixel is within `err` of its projection).
    for &o in &outliers {
        let p_cam = (*cloud.points_cam.get(points.pixel[o as usize] as usize)?)?;
        let (uo, vo) = project(p_cam, k)?;
        let (ru, rv) = window_half_size(p_cam, uo, vo, k, tol, err)?;
        let p = points.points_bin[o as usize];
        let (cu, cv) = (uo.round() as i64, vo.round() as i64);
        let (ru, rv) = (ru as i64, rv as i64);
        let u0 = (cu - ru).max(0);
        let u1 = (cu + ru).min(w as i64 - 1);
        let v0 = (cv - rv).max(0);
        let v1 = (cv + rv).min(h as i64 - 1);
        let mut root = dsu.find(o);
        for vv in v0..=v1 {
            for uu in u0..=u1 {
                let j = at[vv as usize * w + uu as usize];
                if j == NONE || errors[j as usize] > MAX_REPROJECTION_ERROR {
                    continue;
                }
                if dist2(&p, &points.points_bin[j as usize]) <= r2 {
                    let rj = dsu.find(j);
                    root = dsu.link(root, rj);
                }
            }
        }
    }
    // Outlier to outlier: a kd-tree of the outliers alone.
    if outliers.len() > 1 {
        let pts: Vec<[f32; 3]> = outliers
            .iter()
            .map(|&o| points.points_bin[o as usize])
            .collect();
        let tree = ImmutableKdTree::<f32, 3>::new_from_slice(&pts).ok()?;
        for (a, p) in pts.iter().enumerate() {
            for n in tree
                .query(p)
                .within::<SquaredEuclidean<f32>>(r2)
                .unsorted()
                .execute()
            {
                let (ra, rb) = (dsu.find(outliers[a]), dsu.find(outliers[n.item as usize]));
                dsu.link(ra, rb);
            }
        }
    }
    let mut by_root: Vec<u32> = vec![NONE; points.len()];
    let mut clusters: ClusterList = Vec::new();
    for i in 0..points.len() as u32 {
        let r = dsu.find(i) as usize;
        if by_root[r] == NONE {
            by_root[r] = clusters.len() as u32;
            clusters.push(Vec::new());
        }
        clusters[by_root[r] as usize].push(i);
    }
    Some(finish(clusters, min_size, max_size))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Components by brute force: every pair compared, joined when `dist2 <= tolerance²`.
    fn brute_force(points: &[[f32; 3]], tolerance: f32) -> ClusterList {
        let r2 = tolerance * tolerance;
        let mut dsu = Dsu::new(points.len());
        for i in 0..points.len() {
            for j in 0..i {
                if dist2(&points[i], &points[j]) <= r2 {
                    let (a, b) = (dsu.find(i as u32), dsu.find(j as u32));
                    dsu.link(a, b);
                }
            }
        }
        let mut by_root: Vec<Vec<u32>> = vec![Vec::new(); points.len()];
        for i in 0..points.len() as u32 {
            by_root[dsu.find(i) as usize].push(i);
        }
        finish(
            by_root.into_iter().filter(|c| !c.is_empty()).collect(),
            1,
            usize::MAX,
        )
    }

    /// A deterministic cloud: blobs of several densities, thin lines, isolated points and a
    /// lattice whose spacing is exactly the tolerance (pairs on the boundary, and points on
    /// cell faces); its extent is about 100 tolerances, as a bin's is.
    fn cloud(seed: u64, tolerance: f32) -> Vec<[f32; 3]> {
        let scale = tolerance / 0.004;
        let mut state = seed | 1;
        let mut unit = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f32 / (1u64 << 53) as f32
        };
        let mut pts = Vec::new();
        for blob in 0..6 {
            let c = [
                unit() * 0.2 * scale,
                unit() * 0.2 * scale,
                unit() * 0.05 * scale,
            ];
            let spread = (0.002 + 0.01 * blob as f32 / 5.0) * scale;
            for _ in 0..200 {
                pts.push([
                    c[0] + spread * (unit() - 0.5),
                    c[1] + spread * (unit() - 0.5),
                    c[2] + spread * (unit() - 0.5),
                ]);
            }
        }
        for k in 0..100 {
            let s = 0.9 * tolerance * k as f32;
            pts.push([0.25 * scale + s, 0.05 * scale, 0.01 * scale + 0.3 * s]);
        }
        for _ in 0..100 {
            pts.push([
                unit() * 0.3 * scale,
                unit() * 0.3 * scale,
                unit() * 0.1 * scale,
            ]);
        }
        for i in 0..8 {
            for j in 0..8 {
                pts.push([
                    tolerance * i as f32,
                    0.3 * scale + tolerance * j as f32,
                    0.0,
                ]);
            }
        }
        pts
    }

    #[test]
    fn the_grid_finds_the_brute_force_components() {
        for (seed, tolerance) in [(1, 0.004), (2, 0.004), (3, 0.01), (4, 0.0015), (5, 0.03)] {
            let pts = cloud(seed, tolerance);
            let expected = brute_force(&pts, tolerance);
            assert!(
                expected.len() > 10,
                "seed {seed}: {} components",
                expected.len()
            );
            assert_eq!(
                grid_clusters(&pts, tolerance, 1, usize::MAX).unwrap(),
                expected,
                "seed {seed}, tolerance {tolerance}"
            );
            let limited: ClusterList = expected
                .iter()
                .filter(|c| (3..=150).contains(&c.len()))
                .cloned()
                .collect();
            assert_eq!(grid_clusters(&pts, tolerance, 3, 150).unwrap(), limited);
        }
    }

    #[test]
    fn the_grid_declines_what_it_cannot_hold() {
        assert_eq!(grid_clusters(&[], 0.004, 1, 10), Some(Vec::new()));
        let one = [[0.1f32, 0.2, 0.3]];
        assert_eq!(grid_clusters(&one, 0.004, 1, 10), Some(vec![vec![0]]));
        // A point 1 km away: a column grid over the extent would be 10^11 cells.
        let far = [[0.0f32, 0.0, 0.0], [1000.0, 1000.0, 0.0]];
        assert_eq!(grid_clusters(&far, 0.004, 1, 10), None);
        let nan = [[0.0f32, 0.0, 0.0], [f32::NAN, 0.0, 0.0]];
        assert_eq!(grid_clusters(&nan, 0.004, 1, 10), None);
        assert_eq!(grid_clusters(&one, 0.0, 1, 10), None);
        assert_eq!(grid_clusters(&one, f32::NAN, 1, 10), None);
    }
}
