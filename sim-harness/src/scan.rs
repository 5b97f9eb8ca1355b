//! The perception path a real cell runs, on a simulated heap: the overhead camera renders
//! the heap, the host's pipeline segments the scan into the scene the planner takes, and
//! each cluster is named by the object most of its points show (for records and checks
//! only; the planner never sees the names).

use budge_host::pipeline::{segment_scan, ClusterMethod, SegmentedScan, Timings};
use budge_host::segment::SegmentParams;

use alloc::collections::BTreeMap;

use kiddo::{ImmutableKdTree, SquaredEuclidean};

use crate::camera::{Camera, PixelLabel, Render};
use crate::error::SimError;
use crate::objects::ObjectShape;
use crate::state::HeapState;

/// A rendered scan and its segmentation.
#[derive(Debug)]
pub struct SegmentedRender {
    /// What the camera saw, with per-pixel object labels.
    pub render: Render,
    /// The host's segmentation and the checked scene built from it.
    pub segmented: SegmentedScan,
    /// Per kept cluster (target order), the objects its points show and how many points
    /// each, most first (ties: lower id first); points on the bin or nothing are not counted.
    pub cluster_objects: Vec<Vec<(u32, usize)>>,
}

impl SegmentedRender {
    /// Per kept cluster, the object with most of its points (`u32::MAX` when none of its
    /// points lies on an object): the object a push of that cluster is meant to move.
    pub fn majority_objects(&self) -> Vec<u32> {
        self.cluster_objects
            .iter()
            .map(|objects| objects.first().map_or(u32::MAX, |&(id, _)| id))
            .collect()
    }
}

/// Renders `state` with `camera` and segments the scan with the host's pipeline
/// (organised search where it applies), as `budge plan --cloud` would.
pub fn scan_and_segment(
    state: &HeapState,
    shapes: &[ObjectShape],
    camera: &Camera,
    params: &SegmentParams,
) -> Result<SegmentedRender, SimError> {
    let render = camera.render(state, shapes)?;
    let segmented = segment_scan(
        &render.cloud,
        &camera.camera_to_bin(),
        state.bin,
        None,
        params,
        ClusterMethod::Auto,
        &mut Timings::default(),
    )
    .map_err(|e| SimError::Plan(format!("segmentation: {e}")))?;
    let cluster_objects = label_clusters(&render, &segmented.seg.reduced);
    Ok(SegmentedRender {
        render,
        segmented,
        cluster_objects,
    })
}

/// Names the objects of each cluster: every cluster point takes the label of the nearest
/// rendered point (the pipeline's points are the render's, transformed and reduced, so
/// this is the pixel it came from up to rounding and the floor-offset correction).
/// Work: one kd-tree build over the rendered points, one nearest query per cluster point.
fn label_clusters(render: &Render, clusters: &[Vec<[f32; 3]>]) -> Vec<Vec<(u32, usize)>> {
    let (points, labels): (Vec<[f32; 3]>, Vec<PixelLabel>) = render
        .points_bin
        .iter()
        .zip(&render.labels)
        .filter_map(|(p, l)| p.map(|p| (p, *l)))
        .unzip();
    let Ok(tree) = ImmutableKdTree::<f32, 3>::new_from_slice(&points) else {
        return vec![Vec::new(); clusters.len()];
    };
    clusters
        .iter()
        .map(|cluster| {
            let mut counts: BTreeMap<u32, usize> = BTreeMap::new();
            for p in cluster {
                let nearest = tree
                    .query(p)
                    .nearest_one::<SquaredEuclidean<f32>>()
                    .execute();
                if let Some(PixelLabel::Object(id)) = labels.get(nearest.item as usize) {
                    *counts.entry(*id).or_default() += 1;
                }
            }
            let mut objects: Vec<(u32, usize)> = counts.into_iter().collect();
            objects.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
            objects
        })
        .collect()
}
