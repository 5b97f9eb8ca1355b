//! Executing a push: a kinematic box shaped like the closed parallel-jaw gripper is lowered to
//! the push height at the start point, moved along the segment at a set speed, held still for
//! [`PushParams::hold_before_raise`], raised free of the objects
//! ([`crate::world::SimParams::pusher_free_raise`]), and then the heap settles again (paper
//! §III-B: a push is a segment at constant height; how the gripper leaves it is ours).
//!
//! The push height is the fingertips' height above the floor (bin frame, metres), as the core
//! plans it; the box spans `z .. z + pusher.height`, `pusher.thickness` along the push and
//! `pusher.width` across it. Walls are static colliders: an object pushed into a wall stops.
//!
//! The pusher is force-limited as a robot's controller is: it moves along the segment under
//! position control and stops where the contact force on it, averaged over
//! [`PushParams::force_window_steps`] steps as a force sensor's low-pass filter does, first
//! exceeds [`PushParams::max_force`] (the push is then reported as stalled and the pusher is
//! raised from there), so it cannot squeeze an object into a wall or the floor. Lowering is
//! guarded the same way, so the pusher cannot press an object under it into the floor. The average
//! keeps the one-step impulse of meeting a resting object at 20 cm/s (m v / dt, 4.8 N for
//! 0.1 kg) from stalling a push that would move its target freely.
//!
//! Contacts are tracked at every step of the motion: the first contact with each object, wall
//! or the floor, in which phase, at what travel along the push and where the fingertips were
//! ([`PushContact`]), so [`crate::validate`] can check the planner's promises in physics.

mod motion;
mod outcome;
mod params;

pub use motion::{Phase, PushContact, STALL_PATH_FORCE, TOUCH_DISTANCE};
pub use outcome::{MotionAlongPush, PushOutcome};
pub use params::{PushParams, Segment};

use crate::error::SimError;
use crate::heap::settle_and_remove_lost;
use crate::objects::ObjectShape;
use crate::state::HeapState;
use crate::world::World;

/// Runs `segment` with `pusher` on the heap `state` (whose shapes are `shapes`) and settles.
pub fn execute_push(
    state: &HeapState,
    shapes: &[ObjectShape],
    segment: Segment,
    pusher: &budge::Pusher,
    params: &PushParams,
) -> Result<PushOutcome, SimError> {
    params::check(segment, pusher, params)?;
    let mut world = World::from_state(state, shapes, params.sim)?;
    let motion = motion::run(&mut world, state.bin.wall_height, segment, pusher, params);
    let settled = settle_and_remove_lost(&mut world);
    let after = world.state();
    Ok(outcome::measure(state, segment, motion, settled, after))
}
