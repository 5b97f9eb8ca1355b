//! What a push did ([`PushOutcome`]): the settled state, how each object moved along the push
//! ([`MotionAlongPush`]), the stall, the contacts and the pusher's clearance to the walls.

use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

use super::motion::{Motion, PushContact};
use super::params::Segment;
use crate::heap::{HeapReport, SettledHeap};
use crate::state::HeapState;
use crate::world::Touched;

/// What a push did.
#[derive(Clone, Debug, PartialEq)]
pub struct PushOutcome {
    /// The state after the push and settling (escaped or sunk objects removed).
    pub state: HeapState,
    /// Steps of the pusher's motion (lower, push, back off, hold, raise).
    pub motion_steps: usize,
    /// Settling after the pusher left: steps, escapes, objects still moving.
    pub report: HeapReport,
    /// Horizontal displacement of each object that stayed, (id, metres).
    pub displacement: Vec<(u32, f32)>,
    /// True when the pusher box's path crossed a wall (the wall does not stop the kinematic
    /// pusher; the core's clipped pushes should never do this).
    pub pusher_crossed_wall: bool,
    /// Where the fingertips stopped when the contact force exceeded the limit (the push
    /// stalled), bin frame, metres: along the segment, or at the start point above the push
    /// height when the pusher came down on an object while lowering; `None` when the push ran
    /// to its end.
    pub stalled_at: Option<[f32; 3]>,
    /// The first contact with each body the pusher touched, in the order they happened
    /// (bodies first touched at the same step in [`Touched`] order). Contacts are found by
    /// each step's collision detection, on the poses before that step's motion: to within
    /// one step of travel (`speed * dt / motion_dt_divisor`, 0.83 mm by default).
    pub contacts: Vec<PushContact>,
    /// Where the contact force went when the push stalled along the segment (empty when it
    /// did not): the objects reached from the pusher through contacts carrying at least
    /// [`STALL_PATH_FORCE`](super::STALL_PATH_FORCE) each, nearest first, then the walls so
    /// reached. A wall in it: the pusher jammed the objects against that wall.
    pub stall_path: Vec<Touched>,
    /// The contact force on the pusher at the step it stalled along the segment, newtons:
    /// `[along the push, across it (to the left positive), up]` (`None` when it did not).
    /// Mostly `-along`: what lies ahead resists. Mostly `up`: the pusher's bottom face is
    /// inside the target (it sank into a target that did not give way by more than the
    /// fingers' overlap of it, and the contact's normal turned vertical), pressing it into
    /// the floor instead of along.
    pub stall_force: Option<[f32; 3]>,
    /// Unit direction of the push in the floor plane (x, y); `[1, 0]` for a zero-length one.
    pub direction: [f32; 2],
    /// Horizontal displacement (x, y) of each object that stayed, after settling, metres.
    pub moved: Vec<(u32, [f32; 2])>,
    /// For each object the pusher touched (in [`Self::contacts`] order), the horizontal
    /// displacement (x, y) after settling of the object's material point the pusher's front
    /// face first touched (at the fingertips' height), metres: how far the pushed point moved,
    /// which a turning object's centre understates.
    pub touched_point_moved: Vec<(u32, [f32; 2])>,
    /// Smallest distance (m) from the pusher's floor footprint to the walls, over its path
    /// from the start to where it stopped (the bin is convex and the pusher translates, so
    /// both end poses bound it); negative when it reaches past a wall.
    pub wall_clearance: f32,
}

/// How an object moved relative to the push.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotionAlongPush {
    /// Displacement along the push direction, metres (negative: backwards).
    pub along: f32,
    /// Displacement across it (to the left of the push positive), metres.
    pub across: f32,
    /// Displacement along the push of the point the pusher first touched, metres (`None`
    /// when the pusher never touched the object).
    pub touched_point_along: Option<f32>,
}

impl PushOutcome {
    /// How object `id` moved along and across the push (`None` if it left the bin).
    pub fn motion_of(&self, id: u32) -> Option<MotionAlongPush> {
        let (_, [dx, dy]) = self.moved.iter().find(|(o, _)| *o == id)?;
        let [ux, uy] = self.direction;
        let touched_point_along = self
            .touched_point_moved
            .iter()
            .find(|(o, _)| *o == id)
            .map(|(_, [px, py])| px * ux + py * uy);
        Some(MotionAlongPush {
            along: dx * ux + dy * uy,
            across: -dx * uy + dy * ux,
            touched_point_along,
        })
    }

    /// The first contact with `body`, if the pusher touched it.
    pub fn first_contact_with(&self, body: Touched) -> Option<&PushContact> {
        self.contacts.iter().find(|c| c.body == body)
    }
}

/// Smallest distance from the footprint of a pusher (`half_along` x `half_across`, centred at
/// `centre`, facing `dir`) to the walls of `bin`, metres; negative outside.
fn footprint_wall_clearance(
    bin: &crate::state::BinSpec,
    centre: [f32; 2],
    dir: [f32; 2],
    half_along: f32,
    half_across: f32,
) -> f32 {
    // The footprint's reach along x and y from its centre.
    let rx = (dir[0] * half_along).abs() + (dir[1] * half_across).abs();
    let ry = (dir[1] * half_along).abs() + (dir[0] * half_across).abs();
    [
        centre[0] - rx - bin.min[0],
        bin.max[0] - centre[0] - rx,
        centre[1] - ry - bin.min[1],
        bin.max[1] - centre[1] - ry,
    ]
    .into_iter()
    .fold(f32::INFINITY, f32::min)
}

/// The outcome of `motion` (running `segment` on `state`), once the heap has `settled` in
/// `after`.
pub(super) fn measure(
    state: &HeapState,
    segment: Segment,
    motion: Motion,
    settled: SettledHeap,
    after: HeapState,
) -> PushOutcome {
    let before: Vec<(u32, [f32; 3])> = state
        .objects
        .iter()
        .map(|o| (o.id, o.translation))
        .collect();
    let [sx, sy, z] = segment.start;
    let [ex, ey, _] = segment.end;
    let Motion {
        dir,
        half,
        steps: motion_steps,
        stalled_at,
        stop,
        contacts,
        stall_path,
        stall_force,
    } = motion;
    let moved: Vec<(u32, [f32; 2])> = after
        .objects
        .iter()
        .filter_map(|o| {
            let (_, p0) = before.iter().find(|(id, _)| *id == o.id)?;
            Some((o.id, [o.translation[0] - p0[0], o.translation[1] - p0[1]]))
        })
        .collect();
    let displacement = moved
        .iter()
        .map(|(id, [mx, my])| (*id, (mx * mx + my * my).sqrt()))
        .collect();
    let bin = state.bin;
    // The box's footprint reaches `r` from the segment: half thickness along, half width across.
    let r = half[0].max(half[1]);
    let below_top = z < bin.wall_height;
    let outside = |x: f32, y: f32| {
        x - r < bin.min[0] || x + r > bin.max[0] || y - r < bin.min[1] || y + r > bin.max[1]
    };
    let pusher_crossed_wall = below_top && (outside(sx, sy) || outside(ex, ey));
    let touched_point_moved = contacts
        .iter()
        .filter_map(|c| {
            let Touched::Object(id) = c.body else {
                return None;
            };
            let o0 = state.objects.iter().find(|o| o.id == id)?;
            let o1 = after.objects.iter().find(|o| o.id == id)?;
            let f = c.fingertips;
            let point = [f[0] + dir[0] * half[0], f[1] + dir[1] * half[0], f[2]];
            let moved = o1.pose() * (o0.pose().inverse() * Point::from(point));
            Some((id, [moved.x - point[0], moved.y - point[1]]))
        })
        .collect();
    let wall_clearance = [[sx, sy], [stop[0], stop[1]]]
        .into_iter()
        .map(|c| footprint_wall_clearance(&bin, c, dir, half[0], half[1]))
        .fold(f32::INFINITY, f32::min);
    PushOutcome {
        state: after,
        motion_steps,
        report: settled.report(
            state.objects.len(),
            state.objects.first().map_or(0.0, |o| o.friction),
        ),
        displacement,
        pusher_crossed_wall,
        stalled_at,
        contacts,
        stall_path,
        stall_force,
        direction: dir,
        moved,
        touched_point_moved,
        wall_clearance,
    }
}
