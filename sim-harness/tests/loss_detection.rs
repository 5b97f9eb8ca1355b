//! The detectors that every heap and push report relies on, each shown firing on a case built
//! for it (elsewhere they are only ever asserted silent): an object that left the bin, an
//! object below the floor, and a pusher path through a wall.

use budge_sim::heap::{classify, settle_and_remove_lost, SINK_TOLERANCE};
use budge_sim::objects::{Library, ObjectShape, ShapeSpec};
use budge_sim::push::{execute_push, PushParams, Segment};
use budge_sim::state::{BinSpec, HeapState, ObjectState};
use budge_sim::world::{SimParams, World};

const HALF: f32 = 0.02;

/// A world holding 4 cm cubes with ids 0.. at these centres.
fn cubes_at(centres: &[[f32; 3]]) -> (HeapState, Vec<ObjectShape>) {
    let lib = Library::bundled().unwrap();
    let spec = ShapeSpec::Cuboid {
        half_extents: [HALF; 3],
    };
    let mut state = HeapState::new(BinSpec::default(), 0);
    let mut shapes = Vec::new();
    for (id, c) in (0..).zip(centres) {
        state.objects.push(ObjectState::placed(
            id,
            spec.clone(),
            500.0,
            0.5,
            *c,
            [0.0, 0.0, 0.0, 1.0],
        ));
        shapes.push(lib.build(&spec).unwrap());
    }
    (state, shapes)
}

#[test]
fn a_cube_resting_on_a_wall_top_is_escaped_and_one_inside_is_not() {
    let bin = BinSpec::default();
    let on_wall = [
        bin.max[0] + 0.5 * bin.wall_thickness,
        0.2,
        bin.wall_height + HALF,
    ];
    let (state, shapes) = cubes_at(&[[0.25, 0.2, HALF], on_wall]);
    let world = World::from_state(&state, &shapes, SimParams::default()).unwrap();
    assert_eq!(classify(&world), (vec![1], vec![]));
}

#[test]
fn a_cube_below_the_floor_by_more_than_the_tolerance_is_sunk() {
    // Lowest points just inside and just outside the tolerance, classified without stepping.
    let inside = HALF - 0.5 * SINK_TOLERANCE;
    let below = HALF - 2.0 * SINK_TOLERANCE;
    let (state, shapes) = cubes_at(&[[0.15, 0.2, inside], [0.35, 0.2, below]]);
    let world = World::from_state(&state, &shapes, SimParams::default()).unwrap();
    assert_eq!(classify(&world), (vec![], vec![1]));
}

#[test]
fn settling_removes_and_names_a_cube_that_fell_through_the_floor() {
    // Entirely under the floor slab, inside the bin's rectangle: it falls until the cap.
    let (state, shapes) = cubes_at(&[[0.25, 0.2, HALF], [0.25, 0.2, -0.3]]);
    let params = SimParams {
        max_settle_steps: 240,
        ..SimParams::default()
    };
    let mut world = World::from_state(&state, &shapes, params).unwrap();
    let out = settle_and_remove_lost(&mut world);
    assert_eq!(out.sunk, vec![1]);
    assert!(out.escaped.is_empty());
    assert_eq!(out.sunk_depth.len(), 1);
    assert!(out.sunk_depth[0] < -0.3, "{:?}", out.sunk_depth);
    let left: Vec<u32> = world.state().objects.iter().map(|o| o.id).collect();
    assert_eq!(left, vec![0]);
}

#[test]
fn a_pusher_path_through_a_wall_is_flagged_and_one_inside_is_not() {
    let (state, shapes) = cubes_at(&[[0.25, 0.2, HALF]]);
    let mut w = World::from_state(&state, &shapes, SimParams::default()).unwrap();
    assert!(w.settle().at_rest);
    let state = w.state();
    let pusher = budge::Pusher::default();
    let bin = state.bin;
    // From 1 cm outside the +y wall, below its top, into the bin.
    let through = Segment {
        start: [0.10, bin.max[1] + 0.01, 0.02],
        end: [0.10, bin.max[1] - 0.10, 0.02],
    };
    let inside = Segment {
        start: [0.10, 0.30, 0.02],
        end: [0.10, 0.10, 0.02],
    };
    let params = PushParams::default();
    let out = execute_push(&state, &shapes, through, &pusher, &params).unwrap();
    assert!(out.pusher_crossed_wall);
    let out = execute_push(&state, &shapes, inside, &pusher, &params).unwrap();
    assert!(!out.pusher_crossed_wall);
    // Above the wall tops the same path crosses no wall.
    let above = Segment {
        start: [through.start[0], through.start[1], bin.wall_height + 0.01],
        end: [through.end[0], through.end[1], bin.wall_height + 0.01],
    };
    let out = execute_push(&state, &shapes, above, &pusher, &params).unwrap();
    assert!(!out.pusher_crossed_wall);
}
