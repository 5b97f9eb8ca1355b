//! Euclidean components through a grid of cells a little under tolerance / sqrt 3 on a side.

use super::{dist2, finish, ClusterList, Dsu};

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
/// is not positive (then use [`kdtree_clusters`](super::kdtree_clusters)).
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
