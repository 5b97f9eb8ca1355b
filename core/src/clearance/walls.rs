//! The bin's walls: whether the pusher is inside the bin, and how far the pusher or a
//! footprint can travel before it comes within a margin of a wall.

use crate::footprint::Footprint;
use crate::geometry::{LENGTH_EPS, V2};
use crate::scene::{Bin, Pusher};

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
    let mut room = f32::INFINITY;
    if dir.x > LENGTH_EPS {
        room = room.min((bin.max[0] - margin - f.hull.support(V2::x())) / dir.x);
    } else if dir.x < -LENGTH_EPS {
        room = room.min((bin.min[0] + margin + f.hull.support(-V2::x())) / dir.x);
    }
    if dir.y > LENGTH_EPS {
        room = room.min((bin.max[1] - margin - f.hull.support(V2::y())) / dir.y);
    } else if dir.y < -LENGTH_EPS {
        room = room.min((bin.min[1] + margin + f.hull.support(-V2::y())) / dir.y);
    }
    room
}
