//! The perception path a real cell runs, on a simulated heap: the overhead camera renders
//! the heap, the host's pipeline segments the scan into the scene the planner takes, and
//! each cluster is named by the object it shows (for records and checks only; the planner
//! never sees the names).

use budge_host::pipeline::{segment_scan, ClusterMethod, SegmentedScan, Timings};
use budge_host::segment::SegmentParams;

use crate::camera::{Camera, Render};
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
    /// Per kept cluster (target order), the id of the object whose centre is horizontally
    /// nearest the cluster's centroid (`u32::MAX` for an empty heap).
    pub nearest_object: Vec<u32>,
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
    let nearest_object = segmented
        .seg
        .clusters
        .iter()
        .map(|summary| {
            let c = summary.centroid;
            state
                .objects
                .iter()
                .map(|o| {
                    let d = (o.translation[0] - c[0]).powi(2) + (o.translation[1] - c[1]).powi(2);
                    (o.id, d)
                })
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map_or(u32::MAX, |(id, _)| id)
        })
        .collect();
    Ok(SegmentedRender {
        render,
        segmented,
        nearest_object,
    })
}
