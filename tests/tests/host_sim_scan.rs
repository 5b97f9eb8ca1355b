//! The host's segmentation on the simulator's camera: three boxes dropped by hand into the
//! simulator's bin, rendered by its overhead PhoXi camera, must segment (organised search)
//! into three clusters whose centroids match the simulator's per-pixel truth, and the core
//! must plan on them. Catches any disagreement between the two crates' frames, units or
//! raster conventions.

use budge_host::segment::SegmentParams;
use budge_sim::camera::{Camera, PixelLabel, PHOXI_INTRINSICS};
use budge_sim::objects::Library;
use budge_sim::scan::scan_and_segment;
use budge_sim::state::HeapState;
use budge_tests::boxes_in_tote;

fn boxes() -> (HeapState, Vec<budge_sim::objects::ObjectShape>) {
    let boxes = [
        ([0.12, 0.12], [0.03, 0.02, 0.015]),
        ([0.33, 0.14], [0.025, 0.025, 0.03]),
        ([0.24, 0.29], [0.04, 0.02, 0.02]),
    ];
    boxes_in_tote(&Library::bundled().unwrap(), 0, &boxes, 800.0, 0.0).unwrap()
}

#[test]
fn sim_render_segments_into_its_true_objects() {
    let (state, shapes) = boxes();
    let cam = Camera::overhead(&state.bin, 0.8, PHOXI_INTRINSICS);
    let params = SegmentParams::default();
    let scan = scan_and_segment(&state, &shapes, &cam, &params).unwrap();
    let (r, seg) = (&scan.render, &scan.segmented.seg);
    assert_eq!(seg.method, "grid");
    assert_eq!(seg.clusters.len(), 3, "{:?}", seg.clusters);
    for o in &state.objects {
        // Truth: the object's own pixels above the floor band, bin frame.
        let pts: Vec<[f32; 3]> = r
            .labels
            .iter()
            .zip(&r.points_bin)
            .filter(|(l, _)| **l == PixelLabel::Object(o.id))
            .filter_map(|(_, p)| *p)
            .filter(|p| p[2] > params.floor_tolerance)
            .collect();
        let n = pts.len() as f64;
        let truth: Vec<f64> = (0..3)
            .map(|a| pts.iter().map(|p| f64::from(p[a])).sum::<f64>() / n)
            .collect();
        let c = seg
            .clusters
            .iter()
            .min_by(|a, b| {
                let d = |c: &budge_host::pipeline::ClusterSummary| {
                    (f64::from(c.centroid[0]) - truth[0]).powi(2)
                        + (f64::from(c.centroid[1]) - truth[1]).powi(2)
                };
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        // Stated tolerance 3 mm in x and y: box sides seen steeply from 0.8 m are sampled
        // more than the 4 mm tolerance apart in z and break off (as with PCL), so the
        // cluster is the top and the upper sides; its top height is exact.
        for a in 0..2 {
            assert!(
                (f64::from(c.centroid[a]) - truth[a]).abs() < 3e-3,
                "object {}: cluster {:?} vs truth {truth:?}",
                o.id,
                c.centroid
            );
        }
        let top = pts.iter().map(|p| p[2]).fold(f32::MIN, f32::max);
        assert!(
            (c.top - top).abs() < 1e-6,
            "object {}: top {} vs {top}",
            o.id,
            c.top
        );
    }
    // Purity: every cluster's pixels carry one object's label.
    let bin = state.bin;
    let mut pts = budge_host::frame::to_bin_frame(&r.cloud, &cam.camera_to_bin());
    budge_host::segment::crop(&mut pts, &bin, &params);
    budge_host::segment::remove_floor(&mut pts, &params);
    let clusters = budge_host::cluster::organised_clusters(
        &pts,
        &r.cloud,
        params.cluster_tolerance,
        2,
        usize::MAX,
    )
    .unwrap();
    for c in &clusters {
        let first = r.labels[pts.pixel[c[0] as usize] as usize];
        assert!(matches!(first, PixelLabel::Object(_)), "{first:?}");
        assert!(c
            .iter()
            .all(|&i| r.labels[pts.pixel[i as usize] as usize] == first));
    }
    let planner = budge::Planner::new(budge::Config::default()).unwrap();
    let pushes = budge_host::plan::plan_scene(
        &planner,
        &scan.segmented.scene,
        budge_host::plan::PolicyChoice::All,
        0,
    );
    assert!(pushes.iter().any(|p| p.push().is_some()), "{pushes:?}");
}
