//! Pushes on known geometry: a box on a free floor, and a box pushed into a wall.

use budge_sim::objects::{Library, ShapeSpec};
use budge_sim::push::{execute_push, PushParams, Segment};
use budge_sim::state::{BinSpec, HeapState, ObjectState};
use budge_sim::world::{SimParams, World};

const HALF: f32 = 0.02;

/// A heap of the promise corpus (`tests/promises/heap-SEED.heap.json`) and its built shapes.
fn corpus_heap(seed: &str) -> (HeapState, Vec<budge_sim::objects::ObjectShape>) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/promises");
    let state = HeapState::load(&dir.join(format!("heap-{seed}.heap.json"))).unwrap();
    let lib = Library::for_state(None, &state).unwrap();
    let shapes = budge_sim::heap::build_shapes(&lib, &state).unwrap();
    (state, shapes)
}

/// A settled 4 cm cube at (x, 0.2) in the default bin.
fn cube_at(lib: &Library, x: f32) -> (HeapState, Vec<budge_sim::objects::ObjectShape>) {
    let spec = ShapeSpec::Cuboid {
        half_extents: [HALF; 3],
    };
    let shape = lib.build(&spec).unwrap();
    let mut state = HeapState::new(BinSpec::default(), 1);
    state.objects.push(ObjectState::placed(
        0,
        spec,
        500.0,
        0.5,
        [x, 0.2, HALF + 0.001],
        [0.0, 0.0, 0.0, 1.0],
    ));
    let shapes = vec![shape];
    let mut w = World::from_state(&state, &shapes, SimParams::default()).unwrap();
    assert!(w.settle().at_rest);
    (w.state(), shapes)
}

#[test]
fn a_box_on_a_free_floor_moves_as_far_as_the_pusher_travels_past_contact() {
    let lib = Library::bundled().unwrap();
    let (state, shapes) = cube_at(&lib, 0.15);
    let pusher = budge::Pusher::default();
    let x0 = state.objects[0].translation[0];
    let (start, end) = (0.05, 0.27);
    let seg = Segment {
        start: [start, 0.2, 0.01],
        end: [end, 0.2, 0.01],
    };
    let out = execute_push(&state, &shapes, seg, &pusher, &PushParams::default()).unwrap();
    assert!(out.report.settled && out.report.escaped.is_empty());
    // Contact when the pusher's front face meets the box's back face.
    let contact_centre = x0 - HALF - 0.5 * pusher.thickness;
    let expected = end - contact_centre;
    let o = &out.state.objects[0];
    let moved = o.translation[0] - x0;
    assert!(
        (moved - expected).abs() < 0.01,
        "moved {moved} m, pusher travelled {expected} m past contact"
    );
    assert!(
        (o.translation[1] - 0.2).abs() < 0.01,
        "drifted sideways: {o:?}"
    );
    assert!(!out.pusher_crossed_wall);
}

#[test]
fn a_box_pushed_into_a_wall_stops_at_the_wall() {
    let lib = Library::bundled().unwrap();
    let (state, shapes) = cube_at(&lib, 0.35);
    let bin = state.bin;
    let pusher = budge::Pusher::default();
    // The pusher stops where, without the wall, the box would end 1 mm past the wall's face.
    let end = bin.max[0] - 2.0 * HALF - 0.5 * pusher.thickness + 0.001;
    let seg = Segment {
        start: [0.25, 0.2, 0.01],
        end: [end, 0.2, 0.01],
    };
    let out = execute_push(&state, &shapes, seg, &pusher, &PushParams::default()).unwrap();
    assert!(out.report.escaped.is_empty() && out.report.sunk.is_empty());
    let o = &out.state.objects[0];
    let front = o.translation[0] + HALF;
    assert!(
        front <= bin.max[0] + 0.002 && front > bin.max[0] - 0.01,
        "box front at {front} m, wall at {} m: {o:?}",
        bin.max[0]
    );
}

#[test]
fn a_push_from_the_same_state_gives_the_same_bits() {
    let lib = Library::bundled().unwrap();
    let (state, shapes) = cube_at(&lib, 0.2);
    let seg = Segment {
        start: [0.1, 0.19, 0.015],
        end: [0.3, 0.21, 0.015],
    };
    let p = budge::Pusher::default();
    let a = execute_push(&state, &shapes, seg, &p, &PushParams::default()).unwrap();
    let b = execute_push(&state, &shapes, seg, &p, &PushParams::default()).unwrap();
    assert_eq!(a.state.to_json().unwrap(), b.state.to_json().unwrap());
}

#[test]
fn bad_pushes_are_refused() {
    let lib = Library::bundled().unwrap();
    let (state, shapes) = cube_at(&lib, 0.2);
    let p = budge::Pusher::default();
    for seg in [
        Segment {
            start: [f32::NAN, 0.2, 0.01],
            end: [0.3, 0.2, 0.01],
        },
        Segment {
            start: [0.1, 0.2, -0.01],
            end: [0.3, 0.2, -0.01],
        },
    ] {
        assert!(execute_push(&state, &shapes, seg, &p, &PushParams::default()).is_err());
    }
    let thin = budge::Pusher { width: 0.0, ..p };
    let seg = Segment {
        start: [0.1, 0.2, 0.01],
        end: [0.3, 0.2, 0.01],
    };
    assert!(execute_push(&state, &shapes, seg, &thin, &PushParams::default()).is_err());
}

/// Over a sweep of heap seeds (not one chosen heap): on every 5-object heap at least three
/// policies find a push, and every planned push targets an object of the heap, loses none and
/// keeps the pusher inside the walls.
#[test]
fn every_policy_plans_on_ground_truth_and_its_push_runs_over_a_seed_sweep() {
    let lib = Library::bundled().unwrap();
    let params = budge_sim::heap::HeapParams {
        count: Some(5),
        ..budge_sim::heap::HeapParams::default()
    };
    for seed in 30..36 {
        let heap = budge_sim::heap::sample_heap(&lib, &params, seed).unwrap();
        let mut pushed = 0;
        for policy in budge::Policy::ALL {
            match budge_sim::episode::plan_and_push(
                &heap.state,
                &heap.shapes,
                policy,
                1,
                &budge::Config::default(),
                &PushParams::default(),
            ) {
                Ok(run) => {
                    pushed += 1;
                    assert_eq!(run.push.policy, policy.name());
                    let report = &run.outcome.report;
                    assert!(
                        report.escaped.is_empty() && report.sunk.is_empty(),
                        "heap {seed} {policy:?}: {report}"
                    );
                    assert!(heap
                        .state
                        .objects
                        .iter()
                        .any(|o| o.id == run.push.target_id));
                    assert!(!run.outcome.pusher_crossed_wall, "heap {seed} {policy:?}");
                }
                Err(budge_sim::SimError::Plan(_)) => {}
                Err(e) => panic!("heap {seed} {policy:?}: {e}"),
            }
        }
        assert!(
            pushed >= 3,
            "heap {seed}: only {pushed} policies found a push"
        );
    }
}

#[test]
fn a_sleeping_box_restored_from_its_file_is_woken_and_pushed() {
    let lib = Library::bundled().unwrap();
    let (state, shapes) = cube_at(&lib, 0.15);
    let mut w = World::from_state(&state, &shapes, SimParams::default()).unwrap();
    for _ in 0..240 {
        w.step();
    }
    let asleep = w.state();
    assert!(asleep.objects[0].asleep, "a resting box sleeps within 1 s");
    let text = asleep.to_json().unwrap();
    let restored = HeapState::from_json(&text, std::path::Path::new("sleeping.json")).unwrap();
    assert_eq!(restored, asleep);
    let seg = Segment {
        start: [0.05, 0.2, 0.01],
        end: [0.25, 0.2, 0.01],
    };
    let pusher = budge::Pusher::default();
    let out = execute_push(&restored, &shapes, seg, &pusher, &PushParams::default()).unwrap();
    let moved = out.state.objects[0].translation[0] - asleep.objects[0].translation[0];
    let expected = 0.25 - (asleep.objects[0].translation[0] - HALF - 0.5 * pusher.thickness);
    assert!(
        (moved - expected).abs() < 0.01,
        "moved {moved} m, pusher travelled {expected} m past contact"
    );
}

/// A push planned 6 cm past a box that stands 1.1 cm from a wall: the force-limited pusher
/// stalls, and the box is neither driven into the floor nor through the wall.
#[test]
fn a_push_into_a_wall_stalls_without_sinking_the_object() {
    let lib = Library::bundled().unwrap();
    let bin = BinSpec::default();
    let (state, shapes) = cube_at(&lib, bin.max[0] - 0.011 - HALF);
    let pusher = budge::Pusher::default();
    let x0 = state.objects[0].translation[0];
    let back = x0 - HALF - 0.5 * pusher.thickness;
    for z in [0.005, 0.01, 0.03] {
        let seg = Segment {
            start: [back - 0.02, 0.2, z],
            end: [back + 0.06, 0.2, z],
        };
        let out = execute_push(&state, &shapes, seg, &pusher, &PushParams::default()).unwrap();
        let stop = out.stalled_at.expect("the push should stall at the wall");
        assert!(stop[0] < back + 0.011 + 0.004, "stalled at {stop:?}");
        assert!(out.report.escaped.is_empty() && out.report.sunk.is_empty());
        let o = &out.state.objects[0];
        let front = o.translation[0] + HALF;
        assert!(front <= bin.max[0] + 0.002, "box front at {front} m: {o:?}");
        assert!(o.translation[2] > HALF - 0.002, "box sank: {o:?}");
    }
}

/// Contact tracking: the first contact with the box is found while pushing, where the pusher's
/// front face meets the box's back face (to within one step of travel), and the box's motion
/// is measured along and across the push.
#[test]
fn the_first_contact_is_recorded_where_the_faces_meet() {
    use budge_sim::push::Phase;
    use budge_sim::world::Touched;
    let lib = Library::bundled().unwrap();
    let (state, shapes) = cube_at(&lib, 0.15);
    let pusher = budge::Pusher::default();
    let params = PushParams::default();
    let x0 = state.objects[0].translation[0];
    let seg = Segment {
        start: [0.05, 0.2, 0.01],
        end: [0.2, 0.2, 0.01],
    };
    let out = execute_push(&state, &shapes, seg, &pusher, &params).unwrap();
    assert_eq!(out.contacts.len(), 1, "{:?}", out.contacts);
    let c = out.first_contact_with(Touched::Object(0)).unwrap();
    assert_eq!(c.phase, Phase::Pushing);
    let expected = (x0 - HALF - 0.5 * pusher.thickness) - 0.05;
    let step = params.speed * params.sim.dt;
    assert!(
        c.travel >= expected - 1e-4 && c.travel <= expected + step + 1e-4,
        "contact at {} m of travel, faces meet at {expected} m",
        c.travel
    );
    assert!((c.fingertips[2] - 0.01).abs() < 1e-6);
    let m = out.motion_of(0).unwrap();
    assert!((m.along - (0.15 - expected)).abs() < 0.01, "{m:?}");
    assert!(m.across.abs() < 0.005, "{m:?}");
    // 5 cm from the x min wall at the start (half thickness 8 mm): 4.2 cm clearance.
    assert!((out.wall_clearance - (0.05 - 0.5 * pusher.thickness)).abs() < 1e-5);
}

/// A pusher lowered onto the box touches it while lowering; one lowered into a wall touches
/// the wall (kinematic-fixed contacts are detected, never solved).
#[test]
fn lowering_onto_a_box_or_into_a_wall_is_recorded() {
    use budge_sim::push::Phase;
    use budge_sim::world::{BinPart, Touched};
    let lib = Library::bundled().unwrap();
    let (state, shapes) = cube_at(&lib, 0.15);
    let pusher = budge::Pusher::default();
    let onto = Segment {
        start: [0.15, 0.2, 0.01],
        end: [0.2, 0.2, 0.01],
    };
    let out = execute_push(&state, &shapes, onto, &pusher, &PushParams::default()).unwrap();
    let c = out.first_contact_with(Touched::Object(0)).unwrap();
    assert_eq!(c.phase, Phase::Lowering, "{:?}", out.contacts);
    assert!(c.fingertips[2] > 0.01 && c.travel == 0.0, "{c:?}");
    let wall = Segment {
        start: [0.004, 0.3, 0.01],
        end: [0.004, 0.35, 0.01],
    };
    let out = execute_push(&state, &shapes, wall, &pusher, &PushParams::default()).unwrap();
    let w = out
        .first_contact_with(Touched::Bin(BinPart::WallMinX))
        .unwrap_or_else(|| panic!("{:?}", out.contacts));
    assert_eq!(w.phase, Phase::Lowering);
    assert!(out.wall_clearance < 0.0);
}

/// A light tile (4 x 4 x 0.4 cm, 5 g) under a 5 cm cube of 100 g, the cube then pushed 6 cm
/// into the wall it stands 1.1 cm from: the lowest point of the tile, after the heap settled
/// and after the push, metres.
fn tile_under_pushed_cube(sim: SimParams) -> (f32, f32, Option<[f32; 3]>) {
    let lib = Library::bundled().unwrap();
    let bin = BinSpec::default();
    let tile = ShapeSpec::Cuboid {
        half_extents: [0.02, 0.02, 0.002],
    };
    let cube = ShapeSpec::Cuboid {
        half_extents: [0.025; 3],
    };
    let x = bin.max[0] - 0.011 - 0.025;
    let mut state = HeapState::new(bin, 1);
    state.objects.push(ObjectState::placed(
        0,
        tile.clone(),
        800.0,
        0.5,
        [x, 0.2, 0.0021],
        [0.0, 0.0, 0.0, 1.0],
    ));
    state.objects.push(ObjectState::placed(
        1,
        cube.clone(),
        800.0,
        0.5,
        [x, 0.2, 0.0042 + 0.0251],
        [0.0, 0.0, 0.0, 1.0],
    ));
    let shapes = vec![lib.build(&tile).unwrap(), lib.build(&cube).unwrap()];
    let mut w = World::from_state(&state, &shapes, sim).unwrap();
    assert!(w.settle().at_rest);
    let lowest = |w: &World| w.object_states()[0].1.mins.z;
    let settled = lowest(&w);
    let state = w.state();
    let pusher = budge::Pusher::default();
    let back = x - 0.025 - 0.5 * pusher.thickness;
    let seg = Segment {
        start: [back - 0.02, 0.2, 0.02],
        end: [back + 0.06, 0.2, 0.02],
    };
    let params = PushParams {
        sim,
        ..PushParams::default()
    };
    let out = execute_push(&state, &shapes, seg, &pusher, &params).unwrap();
    let w = World::from_state(&out.state, &shapes, sim).unwrap();
    (settled, lowest(&w), out.stalled_at)
}

/// A light object under a pushed one: a 5 g tile under a 100 g cube that is pushed into a wall
/// until the pusher stalls is not lost through the floor (within the sink tolerance, settled and
/// after the push). rapier's contact softness is a spring relative to each contact's effective
/// mass, so with the floor's stiffening off (factor 1) the tile rests over 2 mm inside the floor
/// under the cube alone at 30 Hz; 120 Hz contacts hold it within 1 mm, and so does the default
/// (30 Hz, floor contacts stiffened by the load, `SimParams::floor_max_stiffening` 30).
#[test]
fn a_light_object_under_a_pushed_one_is_not_driven_through_the_floor() {
    use budge_sim::heap::SINK_TOLERANCE;
    let soft = SimParams {
        floor_max_stiffening: 1.0,
        ..SimParams::default()
    };
    let (settled, pushed, stalled) = tile_under_pushed_cube(soft);
    assert!(stalled.is_some(), "the push should stall at the wall");
    assert!(
        settled > -SINK_TOLERANCE && pushed > -SINK_TOLERANCE,
        "tile's lowest point {settled} m settled, {pushed} m after the push"
    );
    assert!(settled < -2e-3 && pushed < -2e-3, "{settled} {pushed}");
    let stiff = SimParams {
        contact_frequency: 120.0,
        ..soft
    };
    let (settled, pushed, stalled) = tile_under_pushed_cube(stiff);
    assert!(stalled.is_some(), "the push should stall at the wall");
    assert!(settled > -1e-3 && pushed > -1e-3, "{settled} {pushed}");
    let (settled, pushed, stalled) = tile_under_pushed_cube(SimParams::default());
    assert!(stalled.is_some(), "the push should stall at the wall");
    assert!(settled > -1e-3 && pushed > -1e-3, "{settled} {pushed}");
}

/// The floor's stiffening acts only on loaded bodies: a box alone on the floor, pushed along it,
/// carries (nearly) nothing, and ends within 0.1 mm and 0.1 degrees of where it ends without
/// the stiffening.
#[test]
fn floor_stiffening_leaves_a_box_alone_on_the_floor_as_it_was() {
    let lib = Library::bundled().unwrap();
    let (state, shapes) = cube_at(&lib, 0.15);
    let pusher = budge::Pusher::default();
    let seg = Segment {
        start: [0.05, 0.2, 0.01],
        end: [0.27, 0.2, 0.01],
    };
    let run = |floor_max_stiffening: f32| {
        let params = PushParams {
            sim: SimParams {
                floor_max_stiffening,
                ..SimParams::default()
            },
            ..PushParams::default()
        };
        execute_push(&state, &shapes, seg, &pusher, &params)
            .unwrap()
            .state
    };
    let (plain, stiffened) = (run(1.0), run(30.0));
    let (a, b) = (&plain.objects[0], &stiffened.objects[0]);
    let moved = a.translation[0] - state.objects[0].translation[0];
    assert!(moved > 0.05, "the box moved {moved} m");
    let apart: f32 = (0..3)
        .map(|i| (a.translation[i] - b.translation[i]).powi(2))
        .sum::<f32>()
        .sqrt();
    let turned = (0..4)
        .map(|i| a.rotation[i] * b.rotation[i])
        .sum::<f32>()
        .abs()
        .min(1.0)
        .acos()
        .to_degrees()
        * 2.0;
    assert!(apart < 1e-4 && turned < 0.1, "{a:?} against {b:?}");
}

/// Stiffer contacts and the back-off: at 120 Hz a 4 cm box stalled against a wall at 1 cm height
/// is tipped over when the pusher is raised through its contacts still squeezing it
/// (`SimParams::pusher_free_raise` off); a pusher that backs off on the stall first
/// (`PushParams::back_off_on_stall`) leaves it upright at the wall, and so does one that rises
/// free of the objects (the default).
#[test]
fn backing_off_a_stall_keeps_a_box_upright_under_stiff_contacts() {
    let lib = Library::bundled().unwrap();
    let bin = BinSpec::default();
    let (state, shapes) = cube_at(&lib, bin.max[0] - 0.011 - HALF);
    let pusher = budge::Pusher::default();
    let back = state.objects[0].translation[0] - HALF - 0.5 * pusher.thickness;
    let seg = Segment {
        start: [back - 0.02, 0.2, 0.01],
        end: [back + 0.06, 0.2, 0.01],
    };
    // The angle of the box's local z axis from the vertical, degrees.
    let tilt = |back_off_on_stall: bool, pusher_free_raise: bool| {
        let params = PushParams {
            sim: SimParams {
                contact_frequency: 120.0,
                pusher_free_raise,
                ..SimParams::default()
            },
            back_off_on_stall,
            ..PushParams::default()
        };
        let out = execute_push(&state, &shapes, seg, &pusher, &params).unwrap();
        assert!(
            out.stalled_at.is_some(),
            "the push should stall at the wall"
        );
        assert!(out.report.escaped.is_empty() && out.report.sunk.is_empty());
        let o = &out.state.objects[0];
        let [x, y, _, _] = o.rotation;
        let front = o.translation[0] + HALF;
        (
            (1.0 - 2.0 * (x * x + y * y))
                .clamp(-1.0, 1.0)
                .acos()
                .to_degrees(),
            front,
        )
    };
    let (tipped, _) = tilt(false, false);
    assert!(tipped > 45.0, "tilt {tipped} deg without the back-off");
    let (upright, front) = tilt(true, false);
    assert!(upright < 2.0, "tilt {upright} deg with the back-off");
    assert!((front - bin.max[0]).abs() < 0.002, "box front at {front} m");
    let (upright, front) = tilt(false, true);
    assert!(upright < 2.0, "tilt {upright} deg rising free");
    assert!((front - bin.max[0]).abs() < 0.002, "box front at {front} m");
}

/// `SimParams::pusher_level_normals` turns normals steeper than 37 degrees above level: on
/// truth heap 4549951449589219776 (max clearance, validate's seen heap 743) the fingers' bottom
/// edge meets a piece of the target sloping 37-45 degrees; with the old 45-degree bound its
/// normal was kept, the pusher stalled at 5 N after moving the target 6.4 mm, and pybullet
/// 3.2.7 carries it 38.7 mm from the same state.
#[test]
fn level_pusher_normals_carry_a_piece_sloping_under_45_degrees() {
    let (state, shapes) = corpus_heap("4549951449589219776");
    let seg = Segment {
        start: [0.248_233_41, 0.108_475_27, 0.035_020_24],
        end: [0.225_272_4, 0.163_908_03, 0.035_020_24],
    };
    let out = execute_push(
        &state,
        &shapes,
        seg,
        &budge::Pusher::default(),
        &PushParams::default(),
    )
    .unwrap();
    assert!(out.stalled_at.is_none(), "stalled at {:?}", out.stalled_at);
    let along = out.motion_of(6).unwrap().along;
    assert!(along > 0.02, "the target moved {along} m along the push");
}

/// `SimParams::pusher_level_normals`: a corpus stall with the force on the pusher mostly up
/// (truth heap 10063927519047464468, free space: the target moved 6.7 mm, 9.4 N up at the
/// stall) runs on and carries the target along, as pybullet 3.2.7 carries it (VALIDATE.md,
/// "The same pushes in pybullet"); the guarded descent onto a box still stalls above the
/// push height, and a cube pushed into a wall still stalls there.
#[test]
fn level_pusher_normals_push_a_piece_under_the_fingertips_along() {
    let (state, shapes) = corpus_heap("10063927519047464468");
    let pusher = budge::Pusher::default();
    let seg = Segment {
        start: [0.356_388_45, 0.198_198_81, 0.01],
        end: [0.198_196_84, 0.222_186_7, 0.01],
    };
    let params = |level: bool| PushParams {
        sim: SimParams {
            pusher_level_normals: level,
            ..SimParams::default()
        },
        ..PushParams::default()
    };
    let plain = execute_push(&state, &shapes, seg, &pusher, &params(false)).unwrap();
    let [back, _, up] = plain.stall_force.expect("rapier's normals stall");
    assert!(up > -back, "force at the stall {:?}", plain.stall_force);
    let along = plain.motion_of(3).unwrap().along;
    assert!(along < 9e-3, "the target moved {along} m");
    let level = execute_push(&state, &shapes, seg, &pusher, &params(true)).unwrap();
    assert!(
        level.stalled_at.is_none(),
        "stalled at {:?}",
        level.stalled_at
    );
    let along = level.motion_of(3).unwrap().along;
    assert!(along > 0.05, "the target moved {along} m");

    let lib = Library::bundled().unwrap();
    let (state, shapes) = cube_at(&lib, 0.15);
    let onto = Segment {
        start: [0.15, 0.2, 0.01],
        end: [0.2, 0.2, 0.01],
    };
    let out = execute_push(&state, &shapes, onto, &pusher, &params(true)).unwrap();
    let at = out.stalled_at.expect("lowered onto the box");
    assert!(at[2] > 0.01, "stalled at {at:?}");
    let (_, _, stalled) = tile_under_pushed_cube(params(true).sim);
    assert!(stalled.is_some(), "the push should stall at the wall");
}

/// The release (`PushParams::hold_before_raise`, `SimParams::pusher_free_raise`): on truth
/// heap 9716139087059297617 (free space, validate's seen heap 804) the pusher carries the
/// target 45 mm and rests millimetres inside it; raised at once through its contacts it lifts
/// the target 91 mm, and the target falls 5 mm behind its start. Held still for 0.4 s and
/// raised free of the objects, the pusher leaves it ahead, past the promised travel.
#[test]
fn the_release_leaves_a_carried_target_where_the_pusher_left_it() {
    let (state, shapes) = corpus_heap("9716139087059297617");
    let seg = Segment {
        start: [0.174_176_65, 0.187_439_68, 0.028_616_572],
        end: [0.168_960_06, 0.262_385_37, 0.028_616_572],
    };
    let along = |hold_before_raise: f32, pusher_free_raise: bool| {
        let params = PushParams {
            hold_before_raise,
            sim: SimParams {
                pusher_free_raise,
                ..SimParams::default()
            },
            ..PushParams::default()
        };
        let out = execute_push(&state, &shapes, seg, &budge::Pusher::default(), &params).unwrap();
        assert!(out.stalled_at.is_none(), "stalled at {:?}", out.stalled_at);
        out.motion_of(3).unwrap().along
    };
    let dragged = along(0.0, false);
    assert!(
        dragged < 0.0,
        "raised at once: the target moved {dragged} m"
    );
    let released = along(PushParams::default().hold_before_raise, true);
    assert!(released > 0.02, "released: the target moved {released} m");
}
