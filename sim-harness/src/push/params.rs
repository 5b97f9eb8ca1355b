//! How a push is executed ([`PushParams`]) and the segment it runs ([`Segment`]), with the
//! checks a push's inputs must pass.

use crate::error::SimError;
use crate::world::SimParams;

/// How a push is executed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PushParams {
    /// Speed along the segment, m/s.
    pub speed: f32,
    /// Speed when lowering and raising, m/s.
    pub vertical_speed: f32,
    /// The pusher starts and ends this far above the higher of the wall tops and the heap, metres.
    pub clearance: f32,
    /// Friction of the pusher's surface.
    pub friction: f32,
    /// The pusher stops (the push stalls) when the net contact force on it exceeds this,
    /// newtons (averaged over `force_window_steps`).
    pub max_force: f32,
    /// Steps the contact force is averaged over before it is compared with `max_force`, at
    /// least 1.
    pub force_window_steps: usize,
    /// After a stall while pushing, back off along the push (at `speed`, at most
    /// `force_window_steps` steps, until the contact force is under a tenth of `max_force`)
    /// before raising, as a controller that stops on force does. Off by default: at the
    /// default 30 Hz contacts it changes no test's outcome, and it is what lets stiffer contacts
    /// stall a box against a wall without tipping it (README, "Contact stiffness and sinking").
    pub back_off_on_stall: bool,
    /// Seconds the pusher is held still at the segment's end before it is raised: a
    /// position-controlled arm comes to rest at the end of a move, and the target, carried at
    /// the push speed, slides on and comes to rest off the fingers instead of being raised
    /// with them. A stalled push is raised at once (the controller stopped on force). At
    /// least 0.
    pub hold_before_raise: f32,
    /// The pusher's motion (lowering, pushing, backing off, raising) is simulated at
    /// `sim.dt` divided by this (at least 1), the force window spanning as many more steps (the
    /// same time); the heap settles afterwards at `sim.dt`.
    pub motion_dt_divisor: usize,
    /// Physics settings.
    pub sim: SimParams,
}

impl Default for PushParams {
    /// 20 cm/s along the push (near quasi-static: a pushed object slides on about
    /// v^2 / (2 mu g) = 4 mm at mu = 0.5 after the pusher stops), 50 cm/s up and down, 1 cm
    /// above everything, friction 0.5, stopping above 5 N of contact force averaged over
    /// 33 ms.
    fn default() -> Self {
        Self {
            speed: 0.20,
            vertical_speed: 0.50,
            clearance: 0.01,
            friction: 0.5,
            // 5 N: a quarter of the YuMi smart gripper's rated 20 N grip force, the kind of
            // contact-force threshold a controller stops on; pushing a 10-object heap of 4-8 cm
            // objects (under 0.1 kg each, mu <= 0.9) takes under 5 N, and at 5 N a squeezed object
            // is pressed under 3 mm into a wall by rapier's compliant contacts.
            max_force: 5.0,
            // 8 steps = 33 ms at 240 Hz: a 30 Hz low-pass, as a wrist force sensor's
            // controller filters its signal before it acts on a threshold.
            force_window_steps: 8,
            back_off_on_stall: false,
            // 0.4 s: with `SimParams::pusher_free_raise`, 26 -> 13 travel breaks on the 4,545
            // pushes of the seen validate run, where 0.1 s breaks 23 and 0.8 s 21 (raising through
            // rapier's contacts); a carried object comes to rest in about 0.1 s (VALIDATE.md,
            // "Released").
            hold_before_raise: 0.4,
            // 1: the heap's own 1/240 s. At 4 (0.21 mm of travel a step) 93 of the promise
            // corpus' 176 documented travel breaks stall instead of 142, but on 150 fresh heaps
            // of seen meshes it breaks 25 travel promises where 1 breaks 11 (VALIDATE.md, "What
            // is left").
            motion_dt_divisor: 1,
            sim: SimParams::default(),
        }
    }
}

/// A push segment, bin frame, metres: fingertips at `start`, then moved to `end` (same z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Where the closed gripper is lowered to.
    pub start: [f32; 3],
    /// Where it stops before it is raised.
    pub end: [f32; 3],
}

impl From<&budge::PushAction> for Segment {
    fn from(p: &budge::PushAction) -> Self {
        Self {
            start: p.start,
            end: p.end,
        }
    }
}

/// Refuses a push whose values are not finite, whose pusher sizes, speeds, force limit or
/// force window are not positive, or whose height is below the floor.
pub(super) fn check(
    segment: Segment,
    pusher: &budge::Pusher,
    params: &PushParams,
) -> Result<(), SimError> {
    let vals = segment.start.iter().chain(&segment.end);
    let dims = [pusher.width, pusher.thickness, pusher.height];
    let positive = |v: f32| v.is_finite() && v > 0.0;
    let ok = vals.into_iter().all(|v| v.is_finite())
        && dims.iter().all(|v| positive(*v))
        && positive(params.speed)
        && positive(params.vertical_speed)
        && params.clearance.is_finite()
        && params.clearance >= 0.0
        && params.hold_before_raise.is_finite()
        && params.hold_before_raise >= 0.0
        && positive(params.max_force)
        && params.force_window_steps >= 1
        && params.motion_dt_divisor >= 1;
    if !ok {
        return Err(SimError::InvalidParameter(format!(
            "push {segment:?} with pusher {pusher:?} and {params:?}: values must be finite, \
             pusher sizes, speeds, the force limit, its window and the motion's dt divisor positive, \
             the hold before raising at least 0"
        )));
    }
    if segment.start[2] < 0.0 {
        return Err(SimError::InvalidParameter(format!(
            "push height {} m is below the floor",
            segment.start[2]
        )));
    }
    Ok(())
}
