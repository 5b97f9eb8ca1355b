//! The bin's walls: whether the pusher is inside the bin, and how far the pusher, a
//! footprint or the chain of footprints a carried target pushes ahead of it can travel before
//! it comes within a margin of a wall.

use super::distance::time_of_impact;
use crate::footprint::Footprint;
use crate::geometry::{perp, LENGTH_EPS, V2};
use crate::scene::{Bin, Pusher, Scene};

/// True when the pusher centred at `centre`, facing `dir`, is inside the bin by `margin`.
pub(super) fn pusher_inside(bin: &Bin, p: &Pusher, centre: V2, dir: V2, margin: f32) -> bool {
    corners(p, centre, dir)
        .iter()
        .all(|q| bin.contains_xy(q.x, q.y, -margin))
}

pub(super) fn corners(p: &Pusher, centre: V2, dir: V2) -> [V2; 4] {
    let along = dir * (0.5 * p.thickness);
    let across = crate::geometry::perp(dir) * (0.5 * p.width);
    [
        centre + along + across,
        centre + along - across,
        centre - along + across,
        centre - along - across,
    ]
}

/// Longest travel along `dir` from `centre` that keeps the pusher inside the bin by `margin`.
pub(crate) fn max_travel(bin: &Bin, p: &Pusher, centre: V2, dir: V2, margin: f32) -> f32 {
    let mut best = f32::INFINITY;
    for q in corners(p, centre, dir) {
        for (axis, lo, hi) in [
            (0, bin.min[0] + margin, bin.max[0] - margin),
            (1, bin.min[1] + margin, bin.max[1] - margin),
        ] {
            let (qa, da) = if axis == 0 {
                (q.x, dir.x)
            } else {
                (q.y, dir.y)
            };
            if da > LENGTH_EPS {
                best = best.min((hi - qa) / da);
            } else if da < -LENGTH_EPS {
                best = best.min((lo - qa) / da);
            }
        }
    }
    best
}

/// Longest translation (m) of `f` along unit `dir` that keeps its footprint inside the bin
/// by `margin`; negative when it is already closer than `margin` to a wall that way.
pub(crate) fn footprint_room(bin: &Bin, f: &Footprint, dir: V2, margin: f32) -> f32 {
    // The hull's support values along -x, +x, -y, +y, kept with the footprint.
    let [min_x, max_x, min_y, max_y] = f.axis_support();
    let mut room = f32::INFINITY;
    if dir.x > LENGTH_EPS {
        room = room.min((bin.max[0] - margin - max_x) / dir.x);
    } else if dir.x < -LENGTH_EPS {
        room = room.min((bin.min[0] + margin + min_x) / dir.x);
    }
    if dir.y > LENGTH_EPS {
        room = room.min((bin.max[1] - margin - max_y) / dir.y);
    } else if dir.y < -LENGTH_EPS {
        room = room.min((bin.min[1] + margin + min_y) / dir.y);
    }
    room
}

/// Footprints that overlap by more than this along the push (m) lie on one another (a part
/// resting on or leaning over another), not side by side: the carried one slides over or
/// under the other instead of pushing it, so it does not join the chain.
pub(crate) const STACKED_OVERLAP: f32 = 0.005;

/// How far the target's footprint can be carried along unit `dir`, and the footprint that
/// limits it: the chain of footprints it pushes ahead of it.
///
/// The target is carried from 0; a footprint the carried ones meet (their hulls translated
/// along `dir`, [`STACKED_OVERLAP`] excepted) is carried too from the carry at which it is
/// met, and every carried footprint must stay `margin` inside the walls. Returns the
/// largest carry (m) that keeps them so, or any value at least `limit` when the chain has
/// room for `limit`, with the index of the footprint that stops it (the target when it
/// reaches a wall itself or nothing stops it).
///
/// Work: the footprints are taken in the order they join (nearest first, as Dijkstra's
/// shortest paths, at most `K` rounds); each joined one is tested against the others by
/// bounding circles and one exact time of impact where the circles could meet within the carry
/// that is left, at most `K * (K - 1) / 2` of them.
pub(crate) fn chain_room<const K: usize, const P: usize>(
    scene: &Scene<K, P>,
    target: usize,
    dir: V2,
    margin: f32,
    limit: f32,
) -> (f32, usize) {
    let footprints = scene.footprints();
    // The carry at which each footprint joins the chain; infinite until one meets it.
    let mut joins = [f32::INFINITY; K];
    let mut joined = [false; K];
    let Some(first) = joins.get_mut(target) else {
        return (f32::INFINITY, target);
    };
    *first = 0.0;
    let side = perp(dir);
    let mut room = (f32::INFINITY, target);
    loop {
        // The next footprint to join: the one met at the smallest carry.
        let mut next: Option<(usize, f32)> = None;
        for (j, (&at, &done)) in joins.iter().zip(&joined).enumerate().take(footprints.len()) {
            if !done && next.is_none_or(|(_, best)| at < best) {
                next = Some((j, at));
            }
        }
        let Some((i, at)) = next else {
            break;
        };
        // A footprint met only after the chain has stopped, or past the carry asked for,
        // cannot stop it.
        let reach = room.0.min(limit);
        if at >= reach || reach.is_nan() {
            break;
        }
        let (Some(done), Some(carried)) = (joined.get_mut(i), footprints.get(i)) else {
            break;
        };
        *done = true;
        let own = at + footprint_room(scene.bin(), carried, dir, margin);
        if own < room.0 {
            room = (own, i);
        }
        let left = room.0.min(limit) - at;
        for ((f, at_j), &done) in footprints.iter().zip(joins.iter_mut()).zip(&joined) {
            if done {
                continue;
            }
            let rel = f.centre() - carried.centre();
            let reach = carried.radius + f.radius + PRUNE_SLACK;
            // Beside the carried footprint's band, or ahead of it beyond what is left.
            if rel.dot(&side).abs() > reach || rel.dot(&dir) - reach > left {
                continue;
            }
            if let Some(t) = carry_contact(carried, f, dir) {
                *at_j = at_j.min(at + t);
            }
        }
    }
    room
}

/// Slack (m) on the bounding-circle tests of [`chain_room`], as the checker's.
const PRUNE_SLACK: f32 = 1.0e-5;

/// How far `a` travels along unit `dir` before its hull meets `b`'s; `None` when it never
/// does, or when the two overlap by more than [`STACKED_OVERLAP`] along the push (stacked).
fn carry_contact(a: &Footprint, b: &Footprint, dir: V2) -> Option<f32> {
    // Start `a` that far behind itself: meeting `b` at once from there is an overlap deeper
    // than a touch.
    let t = time_of_impact(&a.hull, -dir * STACKED_OVERLAP, &b.hull, dir)?;
    (t > 0.0).then(|| (t - STACKED_OVERLAP).max(0.0))
}
