//! Euclidean components of an organised scan through image windows the pinhole model bounds.

use kiddo::{ImmutableKdTree, SquaredEuclidean};

use super::{dist2, finish, ClusterList, Dsu};
use crate::cloud::{Cloud, Intrinsics};
use crate::frame::BinPoints;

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
/// [`kdtree_clusters`](super::kdtree_clusters)). `points` must come from `cloud` (same raster).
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
