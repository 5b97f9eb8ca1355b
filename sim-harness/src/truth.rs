//! Ground-truth clusters for the core: one cluster of bin-frame points per object, reduced to
//! the core's fixed capacity by the host's reducer (hull points kept first, then an even spread).
//!
//! Two sources: the vertices of the object's convex pieces in its pose (exact footprint, centroid
//! of the hull vertices, exact top), or the points of a camera render labelled with its id (what
//! a perfect segmentation of the scan would give; hidden objects have no cluster).

use budge_host::capacity::{MAX_CLUSTERS, MAX_POINTS};

use crate::camera::{PixelLabel, Render};
use crate::error::SimError;
use crate::objects::ObjectShape;
use crate::state::{HeapState, ObjectState};

/// The scene type the host passes to the core.
pub type CoreScene = budge::Scene<MAX_CLUSTERS, MAX_POINTS>;

/// One object's points, bin frame, metres.
#[derive(Clone, Debug, PartialEq)]
pub struct TruthCluster {
    /// The object's id.
    pub id: u32,
    /// Points, bin frame, metres.
    pub points: Vec<[f32; 3]>,
}

/// Maps a local point of `o` to the bin frame.
pub fn to_bin(o: &ObjectState, p: [f32; 3]) -> [f32; 3] {
    let [x, y, z, w] = o.rotation;
    // v' = v + 2 w (q x v) + 2 q x (q x v), for a unit quaternion (x, y, z, w).
    let q = [x, y, z];
    let cross = |a: [f32; 3], b: [f32; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let t = cross(q, p);
    let t = [2.0 * t[0], 2.0 * t[1], 2.0 * t[2]];
    let u = cross(q, t);
    [
        p[0] + w * t[0] + u[0] + o.translation[0],
        p[1] + w * t[1] + u[1] + o.translation[1],
        p[2] + w * t[2] + u[2] + o.translation[2],
    ]
}

/// Clusters from the convex pieces' vertices (every object has one).
pub fn vertex_clusters(state: &HeapState, shapes: &[ObjectShape]) -> Vec<TruthCluster> {
    state
        .objects
        .iter()
        .zip(shapes)
        .map(|(o, s)| TruthCluster {
            id: o.id,
            points: s.pieces.iter().flatten().map(|p| to_bin(o, *p)).collect(),
        })
        .collect()
}

/// Clusters from a render: the bin-frame points of the pixels labelled with each object, in id
/// order; objects with fewer than `min_points` visible pixels get no cluster.
pub fn render_clusters(state: &HeapState, render: &Render, min_points: usize) -> Vec<TruthCluster> {
    let mut out = Vec::new();
    for o in &state.objects {
        let points: Vec<[f32; 3]> = render
            .labels
            .iter()
            .zip(&render.points_bin)
            .filter(|(l, _)| **l == PixelLabel::Object(o.id))
            .filter_map(|(_, p)| *p)
            .collect();
        if points.len() >= min_points.max(1) {
            out.push(TruthCluster { id: o.id, points });
        }
    }
    out
}

/// Builds the core's scene from clusters (each reduced to the capacity) for planning with
/// `planner`, returning it with the object id of each cluster index.
pub fn core_scene(
    state: &HeapState,
    clusters: &[TruthCluster],
    pusher: budge::Pusher,
    planner: &budge::Config,
) -> Result<(Box<CoreScene>, Vec<u32>), SimError> {
    if clusters.len() > MAX_CLUSTERS {
        return Err(SimError::InvalidParameter(format!(
            "{} objects, the core takes at most {MAX_CLUSTERS} clusters",
            clusters.len()
        )));
    }
    let mut scene = Box::new(
        CoreScene::with_config(state.bin.into(), pusher, planner).map_err(|e| match e {
            budge::SceneError::Config(e) => {
                SimError::InvalidParameter(format!("planner configuration: {e}"))
            }
            e => SimError::Plan(e.to_string()),
        })?,
    );
    let mut ids = Vec::with_capacity(clusters.len());
    for c in clusters {
        let reduced = budge_host::reduce::reduce_cluster(&c.points, MAX_POINTS);
        scene
            .add_cluster(&reduced)
            .map_err(|e| SimError::Plan(format!("object {}: {e}", c.id)))?;
        ids.push(c.id);
    }
    Ok((scene, ids))
}
