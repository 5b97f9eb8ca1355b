//! The whole loop across crates: a simulated heap is scanned by the simulated PhoXi, the host
//! pipeline segments the scan, the core plans with every policy, and the simulator executes
//! each push from the same state. This is the path a real scan takes, with ground truth to
//! check it against.

use budge::{Config, Planner, Policy, Pusher};
use budge_host::segment::SegmentParams;
use budge_sim::camera::Camera;
use budge_sim::objects::Library;
use budge_sim::push::{execute_push, PushParams, Segment};
use budge_sim::scan::scan_and_segment;
use budge_sim::state::HeapState;
use budge_sim::world::{SimParams, World};
use budge_tests::boxes_in_tote;

/// Four 4-6 cm boxes on the floor of the default tote, two of them 1 cm apart: a settled
/// state with known geometry.
fn tote(lib: &Library) -> (HeapState, Vec<budge_sim::objects::ObjectShape>) {
    let boxes = [
        ([0.20, 0.18], [0.02, 0.03, 0.02]),
        ([0.25, 0.18], [0.02, 0.02, 0.025]),
        ([0.38, 0.28], [0.03, 0.02, 0.02]),
        ([0.10, 0.30], [0.025, 0.025, 0.03]),
    ];
    let (state, shapes) = boxes_in_tote(lib, 3, &boxes, 500.0, 0.001).unwrap();
    let mut world = World::from_state(&state, &shapes, SimParams::default()).unwrap();
    assert!(world.settle().at_rest);
    (world.state(), shapes)
}

/// Over a sweep of sampled camera poses (not one chosen pose) and planner seeds.
#[test]
fn scan_segment_plan_push_over_camera_poses() {
    let lib = Library::bundled().unwrap();
    let (state, shapes) = tote(&lib);
    for seed in 8..14 {
        scan_segment_plan_push(&state, &shapes, seed);
    }
}

/// One camera pose: one cluster per box over its box, and every policy's push moves its
/// target with nothing leaving the bin.
fn scan_segment_plan_push(
    state: &HeapState,
    shapes: &[budge_sim::objects::ObjectShape],
    seed: u64,
) {
    let camera = Camera::sample(&state.bin, seed);
    let scan = scan_and_segment(state, shapes, &camera, &SegmentParams::default()).unwrap();
    let seg = &scan.segmented.seg;
    // One cluster per box, each centroid over its box (the camera sees tops and some sides,
    // so the centroid's height is above the box's centre; x and y within 1 cm).
    assert_eq!(seg.clusters.len(), 4, "camera {seed}: {:?}", seg.clusters);
    let mut target_object = Vec::new();
    for (c, &id) in seg.clusters.iter().zip(&scan.majority_objects()) {
        let t = state
            .objects
            .iter()
            .find(|o| o.id == id)
            .unwrap()
            .translation;
        let d = ((c.centroid[0] - t[0]).powi(2) + (c.centroid[1] - t[1]).powi(2)).sqrt();
        assert!(
            d < 0.01,
            "camera {seed}: cluster {c:?} is {d} m from object {id}"
        );
        assert!(!target_object.contains(&id), "two clusters on object {id}");
        target_object.push(id);
    }

    let scene = &scan.segmented.scene;
    let planner = Planner::new(Config::default()).unwrap();
    let mut executed = 0;
    for policy in Policy::ALL {
        let Ok(push) = planner.plan(scene, policy, seed) else {
            continue;
        };
        let outcome = execute_push(
            state,
            shapes,
            Segment::from(&push),
            &Pusher::default(),
            &PushParams::default(),
        )
        .unwrap();
        // The planned target really moves, and nothing leaves the bin.
        let id = target_object[push.target];
        let moved = outcome
            .displacement
            .iter()
            .find(|(o, _)| *o == id)
            .map(|(_, d)| *d)
            .unwrap();
        assert!(
            moved > 0.005,
            "camera {seed} {policy}: target moved {moved} m"
        );
        assert_eq!(
            outcome.state.objects.len(),
            4,
            "{policy}: an object escaped"
        );
        assert!(!outcome.pusher_crossed_wall, "{policy}");
        executed += 1;
    }
    assert!(
        executed >= 4,
        "camera {seed}: only {executed} policies found a push"
    );
}
