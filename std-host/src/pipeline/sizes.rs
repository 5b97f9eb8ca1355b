//! Components by size: the PCL limits, the summaries of kept and dropped clusters, and the
//! warning for dropped components that may be objects.

use serde::Serialize;

use crate::cluster::ClusterList;

/// A cluster found in the scan, before reduction, bin frame.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ClusterSummary {
    /// Points found.
    pub points: usize,
    /// Points handed to the planner (at most `MAX_POINTS`).
    pub kept: usize,
    /// Centroid of all its points (the paper's centre-of-mass estimate), m.
    pub centroid: [f32; 3],
    /// Highest z, m.
    pub top: f32,
}

#[allow(clippy::cast_precision_loss, clippy::cast_possible_truncation)]
pub(super) fn summarise(points: &[[f32; 3]], kept: usize) -> ClusterSummary {
    let mut s = [0.0f64; 3];
    let mut top = f32::NEG_INFINITY;
    for p in points {
        for a in 0..3 {
            s[a] += f64::from(p[a]);
        }
        top = top.max(p[2]);
    }
    let n = points.len().max(1) as f64;
    ClusterSummary {
        points: points.len(),
        kept,
        centroid: [(s[0] / n) as f32, (s[1] / n) as f32, (s[2] / n) as f32],
        top,
    }
}

/// A dropped component whose top-down extent is at least this on both sides (m), away from
/// every kept cluster by as much, may be an object and is named in a warning: 2 cm is the
/// smallest item a bin-picking gripper picks.
pub const OBJECT_SIZE: f32 = 0.02;

/// Splits components into (kept, too small, too large), each sorted largest first as PCL's.
pub(super) fn split_by_size(
    components: ClusterList,
    min: usize,
    max: usize,
) -> (ClusterList, ClusterList, ClusterList) {
    let (mut kept, mut small, mut large) = (Vec::new(), Vec::new(), Vec::new());
    for c in components {
        if c.len() < min {
            small.push(c);
        } else if c.len() > max {
            large.push(c);
        } else {
            kept.push(c);
        }
    }
    (kept, small, large)
}

/// x-y bounding box (min x, min y, max x, max y) of some points, m.
fn xy_box(indices: &[u32], points: &[[f32; 3]]) -> [f32; 4] {
    let mut b = [
        f32::INFINITY,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NEG_INFINITY,
    ];
    for &i in indices {
        let p = points[i as usize];
        b = [
            b[0].min(p[0]),
            b[1].min(p[1]),
            b[2].max(p[0]),
            b[3].max(p[1]),
        ];
    }
    b
}

fn summarise_indices(indices: &[u32], points: &[[f32; 3]]) -> ClusterSummary {
    let p: Vec<[f32; 3]> = indices.iter().map(|&i| points[i as usize]).collect();
    summarise(&p, 0)
}

/// The warning naming the dropped components (`too_small`) that may be objects:
/// object-sized seen from above, and not around a kept cluster (the side fragments of a box
/// surround the box's own cluster). `min_rule` says the minimum in words.
pub(super) fn object_sized_warning(
    too_small: &ClusterList,
    kept: &ClusterList,
    points: &[[f32; 3]],
    min_rule: &str,
) -> Option<String> {
    let kept_boxes: Vec<[f32; 4]> = kept.iter().map(|c| xy_box(c, points)).collect();
    let object_sized: Vec<String> = too_small
        .iter()
        .filter_map(|c| {
            let b = xy_box(c, points);
            let (dx, dy) = (b[2] - b[0], b[3] - b[1]);
            let s = summarise_indices(c, points);
            let beside_kept = kept_boxes.iter().any(|k| {
                let (x, y) = (s.centroid[0], s.centroid[1]);
                x >= k[0] - OBJECT_SIZE
                    && x <= k[2] + OBJECT_SIZE
                    && y >= k[1] - OBJECT_SIZE
                    && y <= k[3] + OBJECT_SIZE
            });
            (dx >= OBJECT_SIZE && dy >= OBJECT_SIZE && !beside_kept).then(|| {
                format!(
                    "{} points, {:.0} x {:.0} mm at ({:.3}, {:.3}, {:.3})",
                    c.len(),
                    dx * 1e3,
                    dy * 1e3,
                    s.centroid[0],
                    s.centroid[1],
                    s.centroid[2]
                )
            })
        })
        .collect();
    if object_sized.is_empty() {
        return None;
    }
    const LISTED: usize = 5;
    let more = object_sized.len().saturating_sub(LISTED);
    Some(format!(
        "{} object-sized components (at least {:.0} x {:.0} mm seen from above) are below the minimum of {min_rule} and dropped: {}{}",
        object_sized.len(),
        OBJECT_SIZE * 1e3,
        OBJECT_SIZE * 1e3,
        object_sized[..object_sized.len().min(LISTED)].join("; "),
        if more > 0 { format!("; and {more} more") } else { String::new() }
    ))
}
