//! `validate` breaks each promise on purpose and reports exactly that promise: a footprint
//! shrunk by hand (the pusher is lowered onto the object), a hidden object in the pusher's path
//! (met before the target), a wall margin of zero (the pusher ends up closer to a wall than the
//! promised margin). The unbroken runs of the same heaps keep every promise.

use budge::Policy;
use budge_sim::objects::{Library, ObjectShape, ShapeSpec};
use budge_sim::state::{BinSpec, HeapState, ObjectState};
use budge_sim::study::rollout::Perception;
use budge_sim::truth::{vertex_clusters, TruthCluster};
use budge_sim::validate::{check_push, Promise, ValidateConfig, ValidateSettings, Verdicts};
use budge_sim::world::{SimParams, World};

fn config() -> ValidateConfig {
    ValidateConfig::new(ValidateSettings {
        seed: 0,
        heaps: 1,
        perception: Perception::Truth,
        objects: "hand-built".into(),
    })
}

fn cuboid(half: [f32; 3]) -> ShapeSpec {
    ShapeSpec::Cuboid { half_extents: half }
}

/// Boxes `(id, half extents, centre x, y, yaw)` standing on the floor, settled.
fn settled(
    lib: &Library,
    boxes: &[(u32, [f32; 3], f32, f32, f32)],
) -> (HeapState, Vec<ObjectShape>) {
    let mut state = HeapState::new(BinSpec::default(), 1);
    let mut shapes = Vec::new();
    for &(id, half, x, y, yaw) in boxes {
        let spec = cuboid(half);
        shapes.push(lib.build(&spec).unwrap());
        let (s, c) = (0.5 * yaw).sin_cos();
        state.objects.push(ObjectState::placed(
            id,
            spec,
            500.0,
            0.5,
            [x, y, half[2] + 0.0005],
            [0.0, 0.0, s, c],
        ));
    }
    let mut w = World::from_state(&state, &shapes, SimParams::default()).unwrap();
    assert!(w.settle().at_rest);
    (w.state(), shapes)
}

fn broken(v: &Verdicts) -> Vec<Promise> {
    v.broken()
}

const CUBE: [f32; 3] = [0.02, 0.02, 0.02];

#[test]
fn an_unbroken_lone_cube_keeps_every_promise() {
    let lib = Library::bundled().unwrap();
    let (state, shapes) = settled(&lib, &[(0, CUBE, 0.17, 0.13, 0.3)]);
    let clusters = vertex_clusters(&state, &shapes);
    let mut pushed = 0;
    for policy in Policy::ALL {
        let c = check_push(&state, &shapes, &clusters, &[], policy, &config(), 7).unwrap();
        // Boundary shear needs a neighbour to shear from.
        let Some(v) = c.check.verdicts else { continue };
        pushed += 1;
        assert!(v.all_held(), "{policy:?}: {v:?}");
    }
    assert!(pushed >= 3, "{pushed} policies pushed");
}

/// Every vertex moved 19.5 mm toward the cluster's centre (the 4 cm cube seen as a 1.25 cm
/// square): the pusher, lowered 1 cm behind the shrunk footprint, lands 3.8 mm inside the real
/// cube.
#[test]
fn a_footprint_shrunk_by_hand_breaks_the_lowered_clear_promise() {
    let lib = Library::bundled().unwrap();
    let (state, shapes) = settled(&lib, &[(0, CUBE, 0.17, 0.13, 0.3)]);
    let shrunk: Vec<TruthCluster> = vertex_clusters(&state, &shapes)
        .into_iter()
        .map(|mut c| {
            let n = c.points.len() as f32;
            let cx = c.points.iter().map(|p| p[0]).sum::<f32>() / n;
            let cy = c.points.iter().map(|p| p[1]).sum::<f32>() / n;
            for p in &mut c.points {
                let (dx, dy) = (p[0] - cx, p[1] - cy);
                let r = (dx * dx + dy * dy).sqrt();
                let k = (r - 0.0195).max(0.0) / r;
                p[0] = cx + k * dx;
                p[1] = cy + k * dy;
            }
            c
        })
        .collect();
    let mut pushed = 0;
    for policy in Policy::ALL {
        let c = check_push(&state, &shapes, &shrunk, &[], policy, &config(), 7).unwrap();
        let Some(v) = c.check.verdicts else { continue };
        pushed += 1;
        let b = broken(&v);
        assert!(b.contains(&Promise::LoweredClear), "{policy:?}: {v:?}");
        assert!(
            !b.contains(&Promise::FirstContactTarget) && !b.contains(&Promise::WallMargin),
            "{policy:?}: {v:?}"
        );
    }
    assert!(pushed >= 3, "{pushed} policies pushed");
}

/// A 6 mm plate the planner does not see (its cluster removed, as a scan can miss an object)
/// stands across the path 4 mm ahead of the lowered pusher: the pusher meets it before the
/// target, and only the first-contact promise breaks; the quasi-random baseline is not
/// promised its first contact.
#[test]
fn a_hidden_object_in_the_path_breaks_the_first_contact_promise() {
    let lib = Library::bundled().unwrap();
    let (alone, alone_shapes) = settled(&lib, &[(0, CUBE, 0.17, 0.13, 0.3)]);
    let mut checked = 0;
    for policy in Policy::ALL {
        let clusters = vertex_clusters(&alone, &alone_shapes);
        let plan = check_push(&alone, &alone_shapes, &clusters, &[], policy, &config(), 7).unwrap();
        let (Some(start), Some(end)) = (plan.check.start, plan.check.end) else {
            continue;
        };
        let (dx, dy) = (end[0] - start[0], end[1] - start[1]);
        let l = (dx * dx + dy * dy).sqrt();
        let (ux, uy) = (dx / l, dy / l);
        // Plate centre: the pusher's front face (8 mm ahead of the fingertips) plus 4 mm plus
        // half the plate.
        let ahead = 0.008 + 0.004 + 0.003;
        let plate = [0.003, 0.015, 0.02];
        let (px, py) = (start[0] + ux * ahead, start[1] + uy * ahead);
        let (state, shapes) = settled(
            &lib,
            &[(0, CUBE, 0.17, 0.13, 0.3), (1, plate, px, py, uy.atan2(ux))],
        );
        let seen: Vec<TruthCluster> = vertex_clusters(&state, &shapes)
            .into_iter()
            .filter(|c| c.id == 0)
            .collect();
        let c = check_push(&state, &shapes, &seen, &[], policy, &config(), 7).unwrap();
        let v = c.check.verdicts.expect("the same push is planned");
        let b = broken(&v);
        if policy == Policy::QuasiRandom {
            assert!(!b.contains(&Promise::FirstContactTarget), "{v:?}");
            continue;
        }
        checked += 1;
        assert!(
            b.contains(&Promise::FirstContactTarget),
            "{policy:?}: {v:?}"
        );
        assert!(
            !b.contains(&Promise::LoweredClear) && !b.contains(&Promise::WallMargin),
            "{policy:?}: {v:?}"
        );
        let first = &c.check.executed.unwrap().contacts[0];
        assert_eq!(
            first.body,
            budge_sim::world::Touched::Object(1),
            "{policy:?}"
        );
        // The same cluster labelled as a scan's merge of both objects (the plate holds a
        // third of its points): the plate is one of the pushed cluster's objects, so meeting
        // it first keeps the promise; a plate with under a tenth of the points does not.
        for (plate_points, kept) in [(50, true), (5, false)] {
            let merged = [vec![(0, 100), (1, plate_points)]];
            let c = check_push(&state, &shapes, &seen, &merged, policy, &config(), 7).unwrap();
            let v = c.check.verdicts.expect("the same push is planned");
            assert_eq!(
                !v.get(Promise::FirstContactTarget).is_broken(),
                kept,
                "{policy:?}, plate {plate_points} points: {v:?}"
            );
        }
    }
    assert!(checked >= 2, "{checked} policies checked");
}

/// A cube whose back face is 27 mm from a wall: a pusher (16 mm thick) lowered 1 cm behind it
/// fits only with a margin under 1 mm. Planned with `collision_margin = 0` and checked against
/// the default 3 mm, the pushes that start there break the wall-margin promise alone.
#[test]
fn a_wall_margin_of_zero_breaks_the_wall_margin_promise() {
    let lib = Library::bundled().unwrap();
    let bin = BinSpec::default();
    let x = bin.min[0] + 0.027 + CUBE[0];
    let (state, shapes) = settled(&lib, &[(0, CUBE, x, 0.2, 0.0)]);
    let clusters = vertex_clusters(&state, &shapes);
    let mut zero = config();
    zero.planner.collision_margin = 0.0;
    let mut broke = 0;
    for policy in Policy::ALL {
        let c = check_push(&state, &shapes, &clusters, &[], policy, &zero, 7).unwrap();
        let Some(v) = c.check.verdicts else { continue };
        let b = broken(&v);
        assert!(
            b.iter().all(|p| *p == Promise::WallMargin),
            "{policy:?}: {v:?}"
        );
        if !b.is_empty() {
            broke += 1;
            let clearance = c.check.executed.unwrap().wall_clearance;
            assert!(clearance < 0.003, "{policy:?}: {clearance}");
        }
        // Checked against the margin it was planned with, the push keeps every promise.
        let mut same = zero.clone();
        same.promised = zero.planner;
        let again = check_push(&state, &shapes, &clusters, &[], policy, &same, 7).unwrap();
        assert!(again.check.verdicts.unwrap().all_held(), "{policy:?}");
    }
    assert!(broke >= 1, "no push came within 3 mm of the wall");
    // With the default margin no push breaks it.
    for policy in Policy::ALL {
        let c = check_push(&state, &shapes, &clusters, &[], policy, &config(), 7).unwrap();
        if let Some(v) = c.check.verdicts {
            assert!(v.all_held(), "{policy:?}: {v:?}");
        }
    }
}
