//! The clearance checker: is a push executable, and does it push the object it means to?
//!
//! The paper checks pushes for collisions with FCL (full state) or an image clearance checker
//! (point clouds). Here every object is its floor footprint and the pusher is the closed
//! gripper's rectangle, `thickness` along the push and `width` across it. An object is an
//! obstacle at push height `z` when its top is above `z - collision_margin`; lower objects pass
//! under the fingers with at least the margin to spare (an object whose top is a fraction of a
//! millimetre under the fingertips is touched by them in simulation: resting objects rock by
//! that much).
//!
//! A push from `start` to `end` at height `z` is admissible when
//! 1. the pusher, lowered vertically at `start`, keeps `collision_margin` from every obstacle
//!    footprint (the target included) and from the walls,
//! 2. its whole sweep stays inside the bin by `collision_margin` (the bin is convex and the
//!    pusher translates along its own axis, so checking both end poses suffices),
//! 3. it reaches the target and travels at least `min_push_travel` past first contact, and
//! 4. the first obstacle it meets along the sweep is the target, and
//! 5. with [`TargetAtWall::Stop`](crate::TargetAtWall::Stop) (the default), the target's footprint, carried along the
//!    push from first contact to the end, stays `collision_margin` inside the walls, and so
//!    does every footprint it pushes ahead of it: the carried target meets a footprint (their
//!    hulls translated along the push), which is carried from there on and may meet others
//!    in turn. Footprints that overlap by more than 5 mm along the push lie on one another
//!    and do not join the chain. The paper checks none of this
//!    ([`TargetAtWall::Ignore`](crate::TargetAtWall::Ignore)); the chain is a rigid,
//!    straight-line model of what a force-limited pusher jams against a wall, and cannot know
//!    friction: a neighbour wedged beside the target, or one resting on it, still holds it.
//!
//! First contact with the target (conditions 3 and 4) is found on its contact part
//! ([`Footprint::contact`](crate::Footprint::contact)), the points at least the fingers' 6 mm overlap above the push
//! height, so a low part of the target reaching under the fingers (a flange, a lying handle,
//! a rounded foot the fingertips slide over) neither counts as met nor as travel; obstacles and the lowered pusher are checked against whole
//! footprints, which contain every part the fingers could meet. A push above the height a
//! footprint's contact part was built for (a scene built with another configuration than the
//! planner's: use [`Scene::with_config`](crate::Scene::with_config)) is met on the whole footprint, the paper's model.
//!
//! The pusher's rectangle is tested against the footprint [`Hull`](crate::Hull)s exactly
//! (`pusher.rs`: the sweep along its axis is the least reach of the hull clipped to the swept
//! band, the distance is taken edge by edge); parry2d's GJK ray cast, used before, can report a
//! miss once its bounds agree to a relative `sqrt(eps)`, and on the firmware corpus it admitted a push
//! that meets a neighbour 3.9 mm in, 7.6 mm before the target. The maximum-clearance policy's
//! sweeps of one footprint past another are exact too (`sweep.rs`: one Minkowski difference
//! per pair, walked by a whole fan of directions), and so are footprint-to-footprint gaps and
//! the chain's carries (`TargetAtWall::StopChain`): the point's distance to, or a ray's entry
//! into, the pair's Minkowski difference (`distance.rs`), in place of GJK, which was off by
//! up to 1.6 cm in the checker's sweeps.
//!
//! What these conditions cannot promise (the target's own motion; objects a scan does not
//! show) is listed in the crate's README,
//! "What the clearance checker promises, and what it cannot", and measured in physics by
//! `budge-sim validate`.
//!
//! Layout: [`check`] (the conditions, in `check.rs`), the pusher against a hull (`pusher.rs`),
//! the push height (`height.rs`), the bin's walls (`walls.rs`: the pusher inside the bin,
//! travel and room to a wall), the gap and sweep between two footprints (`distance.rs`) and the
//! exact fan sweeps (`sweep.rs`); this file holds the verdict types.

use core::fmt;

mod check;
mod distance;
mod height;
mod pusher;
pub(crate) mod sweep;
mod walls;

pub use check::check;
pub(crate) use distance::gap;
#[cfg(feature = "unit-costs")]
pub(crate) use distance::time_of_impact;
pub use height::push_height;
pub(crate) use height::{height_for_top, MIN_FINGER_OVERLAP};
#[cfg(feature = "unit-costs")]
pub(crate) use pusher::Frame;
pub(crate) use sweep::{Difference, Nearby, FAN_CAPACITY};
pub(crate) use walls::{chain_room, footprint_room, max_travel};

/// Why a push is not admissible.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum Inadmissible {
    /// The target index names no cluster.
    NoSuchTarget,
    /// Start and end differ in height, are non-finite, or coincide.
    NotALinearPush,
    /// The push height is not 6 mm below the target's top (fingers reaching only its top edge
    /// pass over it), or below `min_push_height`.
    TargetTooLow,
    /// The lowered pusher is not inside the bin by `collision_margin`.
    StartOutsideBin,
    /// The pusher's final pose is not inside the bin by `collision_margin`.
    EndOutsideBin,
    /// The lowered pusher comes within `collision_margin` of this cluster's footprint.
    StartOverlaps {
        /// The cluster's index.
        cluster: usize,
    },
    /// The sweep never meets the target.
    MissesTarget,
    /// The sweep meets the target but ends less than `min_push_travel` past contact.
    TooShort,
    /// The sweep meets this cluster before the target.
    FirstContact {
        /// The cluster's index.
        cluster: usize,
    },
    /// The push would carry the target's footprint closer than `collision_margin` to a wall
    /// (checked with [`TargetAtWall::Stop`](crate::TargetAtWall::Stop) and
    /// [`TargetAtWall::StopChain`](crate::TargetAtWall::StopChain)).
    TargetIntoWall,
    /// The push would carry this cluster's footprint, which the target pushes ahead of it
    /// (directly or through others), closer than `collision_margin` to a wall (checked with
    /// [`TargetAtWall::StopChain`](crate::TargetAtWall::StopChain)).
    PushesIntoWall {
        /// The cluster's index.
        cluster: usize,
    },
}

impl fmt::Display for Inadmissible {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NoSuchTarget => f.write_str("the target names no cluster"),
            Self::NotALinearPush => {
                f.write_str("start and end are not distinct points at one height")
            }
            Self::TargetTooLow => f.write_str("the push height is not 6 mm below the target's top"),
            Self::StartOutsideBin => f.write_str("the lowered pusher is not inside the bin"),
            Self::EndOutsideBin => f.write_str("the pusher leaves the bin"),
            Self::StartOverlaps { cluster } => {
                write!(f, "the lowered pusher touches cluster {cluster}")
            }
            Self::MissesTarget => f.write_str("the sweep misses the target"),
            Self::TooShort => f.write_str("the push ends too soon after contact"),
            Self::FirstContact { cluster } => {
                write!(f, "the sweep meets cluster {cluster} before the target")
            }
            Self::TargetIntoWall => f.write_str("the push carries the target into a wall"),
            Self::PushesIntoWall { cluster } => {
                write!(f, "the target pushes cluster {cluster} into a wall")
            }
        }
    }
}

impl core::error::Error for Inadmissible {}

/// How strict a check is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Strictness {
    /// Conditions 1-3: the push can be executed and moves the target. The quasi-random
    /// baseline asks only this, as in the paper, where it is merely clipped to the bin.
    Executable,
    /// Conditions 1-4. Every other policy asks this.
    Full,
}

/// What an admissible push does.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Contact {
    /// Pusher travel from the start to first contact with the target (m).
    pub travel_to_contact: f32,
    /// Pusher travel from first contact to the end (m).
    pub travel_past_contact: f32,
}

#[cfg(test)]
mod tests;
