//! The push height: where on a target's height the fingers push, and which footprints block
//! fingers at a height.

use crate::config::Config;
use crate::footprint::Footprint;

/// The fingers must overlap the target vertically by at least this much (m). Fingers that
/// reach only the top few millimetres of a low object (pushed at `min_push_height`) meet its
/// rounded or bevelled top edge: the contact pushes it down more than along, and in physics
/// the fingers pass over it (at 2 mm, 79 of the 130 target-travel breaks of the promise
/// corpus, `budge-sim validate`; none left at 6 mm on 200 heaps). Such an object is not pushed.
pub(crate) const MIN_FINGER_OVERLAP: f32 = 0.006;

/// The height a target is pushed at: `push_height_fraction` of its top height, clamped to
/// `min_push_height..=max_push_height`; `None` when that is not at least
/// `MIN_FINGER_OVERLAP` (6 mm) below its top.
pub fn push_height(footprint: &Footprint, config: &Config) -> Option<f32> {
    height_for_top(footprint.top_height, config)
}

/// [`push_height`] of a cluster whose top is at `top` (m).
pub(crate) fn height_for_top(top: f32, config: &Config) -> Option<f32> {
    let z = crate::geometry::clamp(
        top * config.push_height_fraction,
        config.min_push_height,
        config.max_push_height,
    );
    (z <= top - MIN_FINGER_OVERLAP).then_some(z)
}

/// Whether a footprint blocks fingers whose tips are at height `z`: its top is not at least
/// `margin` below them.
pub(super) fn is_obstacle(f: &Footprint, z: f32, margin: f32) -> bool {
    f.top_height > z - margin
}
