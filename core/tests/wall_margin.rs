//! The wall margin: the lowered pusher and its end pose keep `collision_margin` from the
//! walls, each refused by its own reason 0.1 mm inside the margin and let through 0.1 mm
//! outside it (the clearance checker's conditions 1 and 2, at the margin's edge).

use budge::clearance::{check, Inadmissible, Strictness};
use budge::{Bin, Config, Pusher, Scene};

/// A 4 cm box's top face at 4 cm, 5 x 5 points.
fn box_points(cx: f32, cy: f32) -> Vec<[f32; 3]> {
    (0..25)
        .map(|k| {
            let (a, b) = ((k % 5) as f32 / 4.0, (k / 5) as f32 / 4.0);
            [cx - 0.02 + 0.04 * a, cy - 0.02 + 0.04 * b, 0.04]
        })
        .collect()
}

fn scene(cx: f32) -> Scene<4, 32> {
    let mut s = Scene::new(Bin::TOTE, Pusher::default()).unwrap();
    s.add_cluster(&box_points(cx, 0.2)).unwrap();
    s
}

/// Half the default pusher's thickness (m): its extent along the push from its centre.
const HALF_THICKNESS: f32 = 0.008;

#[test]
fn the_lowered_pusher_keeps_the_margin_from_the_wall_behind_it() {
    // Pushing +x from near the x = 0 wall a box at x = 0.1: the lowered pusher's back edge
    // `back` m from the wall, the push 10 cm long (the box met after about 6 cm).
    let config = Config::default();
    let s = scene(0.1);
    let push = |back: f32| {
        let x = back + HALF_THICKNESS;
        check(
            &s,
            &config,
            0,
            [x, 0.2, 0.02],
            [x + 0.1, 0.2, 0.02],
            Strictness::Full,
        )
    };
    let margin = config.collision_margin;
    assert!(push(margin + 1e-4).is_ok(), "{:?}", push(margin + 1e-4));
    assert_eq!(push(margin - 1e-4), Err(Inadmissible::StartOutsideBin));
}

#[test]
fn the_pusher_ends_the_margin_short_of_the_wall_ahead() {
    // Pushing +x a box at x = 0.4 toward the x = 0.5 wall, from 7 cm behind it: the
    // pusher's front edge ends `short` m before the wall. Just outside the margin the end
    // pose passes (the carried box is then refused for the wall: the next condition).
    let config = Config::default();
    let s = scene(0.4);
    let push = |short: f32| {
        let x = 0.5 - short - HALF_THICKNESS;
        check(
            &s,
            &config,
            0,
            [0.33, 0.2, 0.02],
            [x, 0.2, 0.02],
            Strictness::Full,
        )
    };
    let margin = config.collision_margin;
    assert_eq!(push(margin + 1e-4), Err(Inadmissible::TargetIntoWall));
    assert_eq!(push(margin - 1e-4), Err(Inadmissible::EndOutsideBin));
}
