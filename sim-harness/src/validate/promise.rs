//! The clearance checker's promises about a push it admits, and their check against what the
//! push did in physics.
//!
//! `budge::clearance::check` admits a push when (its conditions 1-4) the lowered pusher keeps
//! `collision_margin` from every footprint and wall, its sweep stays in the bin by that margin,
//! it travels at least `min_push_travel` past first contact with the target, and (every policy
//! but the quasi-random baseline, which asks only conditions 1-3) the first obstacle the sweep
//! meets is the target. Here each becomes a promise about the executed push:
//!
//! | promise | held when, in physics |
//! | --- | --- |
//! | [`Promise::LoweredClear`] | the pusher touched nothing while it was lowered |
//! | [`Promise::FirstContactTarget`] | the first object it touched along the sweep was the target (ties within one step count as the target) |
//! | [`Promise::WallMargin`] | it never touched a wall or the floor, and its footprint kept `collision_margin` from the walls from start to stop |
//! | [`Promise::TargetTravel`] | the target moved at least `min_push_travel` along the push, less [`TRAVEL_TOLERANCE`]: its centre, or the point the pusher touched (a target that turns moves its pushed point further than its centre) |

use serde::{Deserialize, Serialize};

use crate::episode::PolicyRun;
use crate::push::{Phase, PushContact};
use crate::world::Touched;

/// Slack on the target's travel (m): what the settled simulation can resolve (the still
/// window's 1 mm) and the contact found within one step of the motion (0.83 mm) of where the
/// faces met.
pub const TRAVEL_TOLERANCE: f32 = 1.0e-3;

/// Slack on the wall margin (m): the pusher's footprint is computed exactly, so only
/// single-precision rounding of bin-frame coordinates (under 0.5 µm at 0.5 m) is forgiven.
pub const MARGIN_TOLERANCE: f32 = 1.0e-5;

/// One promise the clearance checker makes about an admitted push.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Promise {
    /// The lowered pusher touches nothing (condition 1).
    LoweredClear,
    /// The first object the pusher meets is the target (condition 4; not made for the
    /// quasi-random baseline).
    FirstContactTarget,
    /// The pusher keeps `collision_margin` from the walls and its sweep stays in the bin
    /// (conditions 1 and 2).
    WallMargin,
    /// The target moves at least `min_push_travel` past contact (condition 3).
    TargetTravel,
}

impl Promise {
    /// Every promise, in report order.
    pub const ALL: [Self; 4] = [
        Self::LoweredClear,
        Self::FirstContactTarget,
        Self::WallMargin,
        Self::TargetTravel,
    ];

    /// The name used in files and reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::LoweredClear => "lowered_clear",
            Self::FirstContactTarget => "first_contact_target",
            Self::WallMargin => "wall_margin",
            Self::TargetTravel => "target_travel",
        }
    }

    /// What it says, in words.
    pub fn statement(self) -> &'static str {
        match self {
            Self::LoweredClear => "the lowered pusher touches nothing",
            Self::FirstContactTarget => "the first object the pusher meets is the target",
            Self::WallMargin => "the pusher keeps collision_margin from the walls, in the bin",
            Self::TargetTravel => "the target moves at least min_push_travel past contact",
        }
    }

    /// Whether the clearance checker makes this promise for `policy`'s pushes: the
    /// quasi-random baseline is checked with `Strictness::Executable` (conditions 1-3), so its
    /// first contact may be another object, as in the paper.
    pub fn made_for(self, policy: budge::Policy) -> bool {
        !(self == Self::FirstContactTarget && policy == budge::Policy::QuasiRandom)
    }
}

/// How a push fared against one promise.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "verdict")]
pub enum Verdict {
    /// The promise held.
    Held,
    /// The promise was broken, by `shortfall` metres (how far the measurement is on the wrong
    /// side of the promise; larger is worse), as `detail` says in words with the numbers.
    Broken {
        /// Metres by which the promise was missed (ranks the worst cases).
        shortfall: f32,
        /// The measurement in words, e.g. "first contact was object 3 at 4.0 mm of travel".
        detail: String,
        /// Where the fingertips were at the breaking contact, if a contact broke it.
        at: Option<[f32; 3]>,
        /// The object whose contact broke it (lowered onto, or met before the target).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        object: Option<u32>,
    },
    /// The checker does not make this promise for this policy.
    NotPromised,
}

impl Verdict {
    /// Whether the promise was broken.
    pub fn is_broken(&self) -> bool {
        matches!(self, Self::Broken { .. })
    }
}

/// The verdict on each promise of [`Promise::ALL`], in that order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Verdicts {
    /// [`Promise::LoweredClear`].
    pub lowered_clear: Verdict,
    /// [`Promise::FirstContactTarget`].
    pub first_contact_target: Verdict,
    /// [`Promise::WallMargin`].
    pub wall_margin: Verdict,
    /// [`Promise::TargetTravel`].
    pub target_travel: Verdict,
}

impl Verdicts {
    /// The verdict on `promise`.
    pub fn get(&self, promise: Promise) -> &Verdict {
        match promise {
            Promise::LoweredClear => &self.lowered_clear,
            Promise::FirstContactTarget => &self.first_contact_target,
            Promise::WallMargin => &self.wall_margin,
            Promise::TargetTravel => &self.target_travel,
        }
    }

    /// Whether every promise made held.
    pub fn all_held(&self) -> bool {
        Promise::ALL.iter().all(|p| !self.get(*p).is_broken())
    }

    /// The promises broken, in [`Promise::ALL`] order.
    pub fn broken(&self) -> Vec<Promise> {
        Promise::ALL
            .into_iter()
            .filter(|p| self.get(*p).is_broken())
            .collect()
    }
}

fn mm(v: f32) -> String {
    format!("{:.1} mm", 1000.0 * v)
}

fn body_name(t: Touched) -> String {
    match t {
        Touched::Object(id) => format!("object {id}"),
        Touched::Bin(part) => format!("the {}", part.name()),
    }
}

fn object_id(t: Touched) -> Option<u32> {
    match t {
        Touched::Object(id) => Some(id),
        Touched::Bin(_) => None,
    }
}

/// What a stall pushed against, in words: the force on the pusher (back along the push and
/// up) and where it went, through which objects into which wall.
fn stall_cause(force: Option<[f32; 3]>, path: &[Touched]) -> String {
    let Some([along, _, up]) = force else {
        return String::new();
    };
    let how = if up > -along {
        "mostly up: the pusher's bottom face inside the target"
    } else {
        "mostly back along the push"
    };
    let objects: Vec<String> = path
        .iter()
        .filter_map(|t| object_id(*t).map(|id| id.to_string()))
        .collect();
    let walls: Vec<String> = path
        .iter()
        .filter(|t| object_id(**t).is_none())
        .map(|t| body_name(*t))
        .collect();
    let into = if walls.is_empty() {
        "no wall".to_string()
    } else {
        walls.join(" and ")
    };
    format!(
        " ({:.1} N back, {:.1} N up, {how}; through {} into {into})",
        -along,
        up,
        if objects.is_empty() {
            "no object".to_string()
        } else {
            format!("object {}", objects.join(", "))
        }
    )
}

/// Checks `run` (planned with push height `run.push.start[2]`) against every promise, with the
/// margins of `promised` (the configuration whose promises are checked; the planner's own may
/// differ, as in the tests that break a promise on purpose).
///
/// `members` are the objects the pushed cluster shows (see [`cluster_members`]): one on
/// ground truth, several when a scan's segmentation merged touching objects into one cluster.
/// The planner's promise is about its cluster, so the first contact with any member is the
/// target's, and the target whose travel is checked is the member the pusher met first (the
/// cluster's majority object, `run.push.target_id`, when it met none).
pub fn classify(run: &PolicyRun, promised: &budge::Config, members: &[u32]) -> Verdicts {
    let out = &run.outcome;
    let is_member = |b: Touched| match b {
        Touched::Object(id) => id == run.push.target_id || members.contains(&id),
        Touched::Bin(_) => false,
    };
    let target_id = out
        .contacts
        .iter()
        .find(|c| c.phase != Phase::Raising && is_member(c.body))
        .map_or(run.push.target_id, |c| match c.body {
            Touched::Object(id) => id,
            Touched::Bin(_) => run.push.target_id,
        });
    let target = Touched::Object(target_id);
    let z = run.push.start[2];
    let is_object = |c: &&PushContact| matches!(c.body, Touched::Object(_));

    let lowered_clear = match out.contacts.iter().find(|c| c.phase == Phase::Lowering) {
        None => Verdict::Held,
        Some(c) => Verdict::Broken {
            // How high above the push height the fingertips were when they touched.
            shortfall: (c.fingertips[2] - z).max(0.0),
            detail: format!(
                "lowered onto {} (fingertips {} above the push height)",
                body_name(c.body),
                mm(c.fingertips[2] - z)
            ),
            at: Some(c.fingertips),
            object: object_id(c.body),
        },
    };

    let first_contact_target = if !Promise::FirstContactTarget.made_for(run.policy) {
        Verdict::NotPromised
    } else {
        // The sweep's contacts: one made while lowering is the lowered-clear promise's.
        let first = out
            .contacts
            .iter()
            .filter(is_object)
            .find(|c| c.phase == Phase::Pushing);
        let target_contact = out
            .first_contact_with(target)
            .filter(|c| c.phase != Phase::Raising);
        match (first, target_contact) {
            (None, _) => Verdict::Held,
            (Some(f), _) if is_member(f.body) => Verdict::Held,
            // Met in the same step as the target: within the contact's resolution.
            (Some(f), Some(t)) if t.travel <= f.travel => Verdict::Held,
            (Some(f), t) => Verdict::Broken {
                shortfall: t.map_or(run.push.length(), |t| t.travel) - f.travel,
                detail: format!(
                    "first contact was {} at {} of travel ({})",
                    body_name(f.body),
                    mm(f.travel),
                    t.map_or("the target was never touched".to_string(), |t| format!(
                        "target met at {}",
                        mm(t.travel)
                    ))
                ),
                at: Some(f.fingertips),
                object: object_id(f.body),
            },
        }
    };

    let margin = promised.collision_margin;
    let bin_contact = out
        .contacts
        .iter()
        .find(|c| matches!(c.body, Touched::Bin(_)) && c.phase != Phase::Raising);
    let wall_margin = if let Some(c) = bin_contact {
        Verdict::Broken {
            shortfall: margin - out.wall_clearance.min(0.0),
            detail: format!(
                "pusher touched {} at {} of travel ({} from the walls at its closest)",
                body_name(c.body),
                mm(c.travel),
                mm(out.wall_clearance)
            ),
            at: Some(c.fingertips),
            object: None,
        }
    } else if out.wall_clearance < margin - MARGIN_TOLERANCE {
        Verdict::Broken {
            shortfall: margin - out.wall_clearance,
            detail: format!(
                "pusher {} from a wall (margin {})",
                mm(out.wall_clearance),
                mm(margin)
            ),
            at: None,
            object: None,
        }
    } else {
        Verdict::Held
    };

    let want = promised.min_push_travel - TRAVEL_TOLERANCE;
    let stalled = |s: &str| {
        out.stalled_at.map_or(String::new(), |p| {
            let travel = (p[0] - run.push.start[0]) * out.direction[0]
                + (p[1] - run.push.start[1]) * out.direction[1];
            format!(
                "{s}pusher stalled at the force limit after {}{}",
                mm(travel),
                stall_cause(out.stall_force, &out.stall_path)
            )
        })
    };
    let target_travel = match out.motion_of(target_id) {
        None => Verdict::Broken {
            shortfall: promised.min_push_travel,
            detail: format!("target left the bin{}", stalled("; ")),
            at: None,
            object: None,
        },
        Some(m) if m.along.max(m.touched_point_along.unwrap_or(m.along)) >= want => Verdict::Held,
        Some(m) => Verdict::Broken {
            shortfall: promised.min_push_travel
                - m.along.max(m.touched_point_along.unwrap_or(m.along)),
            detail: format!(
                "target moved {} along the push ({} at the touched point), {} across{}{}",
                mm(m.along),
                m.touched_point_along.map_or("-".into(), mm),
                mm(m.across),
                out.first_contact_with(target)
                    .map_or("; never touched".to_string(), |c| format!(
                        "; touched at {} of {} travel",
                        mm(c.travel),
                        mm(run.push.length())
                    )),
                stalled("; ")
            ),
            at: None,
            object: None,
        },
    };

    Verdicts {
        lowered_clear,
        first_contact_target,
        wall_margin,
        target_travel,
    }
}

/// Share of a cluster's points an object must hold to count as one of the cluster's members
/// (a few points of a neighbour at a cluster's edge are labelling, not merging).
pub const MERGED_SHARE: f64 = 0.1;

/// The members of a cluster showing `objects` (object id and its point count, most first):
/// every object with at least [`MERGED_SHARE`] of the points, the first always.
pub fn cluster_members(objects: &[(u32, usize)]) -> Vec<u32> {
    let total: usize = objects.iter().map(|&(_, n)| n).sum();
    objects
        .iter()
        .enumerate()
        .filter(|&(i, &(_, n))| {
            #[allow(clippy::cast_precision_loss)]
            let share = n as f64 / total.max(1) as f64;
            i == 0 || share >= MERGED_SHARE
        })
        .map(|(_, &(id, _))| id)
        .collect()
}
