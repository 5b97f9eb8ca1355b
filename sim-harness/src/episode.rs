//! One push episode on a saved heap: a policy's push planned on clusters of the heap (ground
//! truth or segmented from a scan), executed from the identical state, and saved as a push file.
//!
//! The `push` subcommand and the §VI study's rollout both run their pushes through here.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::objects::ObjectShape;
use crate::push::{execute_push, MotionAlongPush, PushContact, PushOutcome, PushParams, Segment};
use crate::state::HeapState;
use crate::truth::{core_scene, vertex_clusters, TruthCluster};

/// Name written in push files.
pub const PUSH_FORMAT: &str = "budge-sim-push";
/// Version of the push file layout: 2 added the `executed` record (contacts, the target's
/// motion, the pusher's wall clearance).
pub const PUSH_FORMAT_VERSION: u32 = 2;

/// Versions this program reads: a version 1 file has no `executed` record.
pub const PUSH_FORMAT_READS: [u32; 2] = [1, PUSH_FORMAT_VERSION];

/// What the executed push did, as a push file records it (bin frame, metres).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExecutedPush {
    /// The first contact with each body the pusher touched, in order.
    pub contacts: Vec<PushContact>,
    /// How the target moved along and across the push (`None`: it left the bin).
    pub target_motion: Option<MotionAlongPush>,
    /// Where the force-limited pusher stalled, `None` when it ran to the end.
    pub stalled_at: Option<[f32; 3]>,
    /// Where the contact force went at the stall ([`PushOutcome::stall_path`]; absent in
    /// files written before it was recorded, and when the push did not stall).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub stall_path: Vec<crate::world::Touched>,
    /// The contact force on the pusher at the stall, `[along, across, up]` newtons
    /// ([`PushOutcome::stall_force`]; absent in older files and when it did not stall).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stall_force: Option<[f32; 3]>,
    /// Smallest distance from the pusher's footprint to the walls over its path.
    pub wall_clearance: f32,
}

impl ExecutedPush {
    /// The record of `outcome` for a push of `target_id`.
    pub fn of(outcome: &PushOutcome, target_id: u32) -> Self {
        Self {
            contacts: outcome.contacts.clone(),
            target_motion: outcome.motion_of(target_id),
            stalled_at: outcome.stalled_at,
            stall_path: outcome.stall_path.clone(),
            stall_force: outcome.stall_force,
            wall_clearance: outcome.wall_clearance,
        }
    }
}

/// A planned push as `budge-sim push` writes it (bin frame, metres).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PushFile {
    /// Always [`PUSH_FORMAT`].
    pub format: String,
    /// Always [`PUSH_FORMAT_VERSION`].
    pub version: u32,
    /// Policy name.
    pub policy: String,
    /// Id of the pushed object.
    pub target_id: u32,
    /// Fingertips lowered here, metres.
    pub start: [f32; 3],
    /// Fingertips stop here, metres.
    pub end: [f32; 3],
    /// The policy's score.
    pub score: f32,
    /// What the push did when it was executed (absent in version 1 files).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub executed: Option<ExecutedPush>,
}

impl PushFile {
    /// Reads a push file (a version of [`PUSH_FORMAT_READS`]); refuses another format or
    /// version, naming both.
    pub fn load(path: &Path) -> Result<Self, SimError> {
        let text = std::fs::read_to_string(path).map_err(|source| SimError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let bad = |message: String| SimError::BadFile {
            path: path.to_path_buf(),
            message,
        };
        let f: Self = serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
        if f.format != PUSH_FORMAT || !PUSH_FORMAT_READS.contains(&f.version) {
            return Err(bad(format!(
                "format `{}` version {}: not a `{PUSH_FORMAT}` file of a version this program \
                 reads ({PUSH_FORMAT_READS:?})",
                f.format, f.version
            )));
        }
        if !f.start.iter().chain(&f.end).all(|v| v.is_finite()) {
            return Err(bad("a coordinate is not finite".into()));
        }
        Ok(f)
    }

    /// Writes the push file (pretty JSON).
    pub fn save(&self, path: &Path) -> Result<(), SimError> {
        let text =
            serde_json::to_string_pretty(self).map_err(|e| SimError::Internal(e.to_string()))?;
        std::fs::write(path, text).map_err(|source| SimError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Horizontal length of the push, metres.
    pub fn length(&self) -> f32 {
        ((self.end[0] - self.start[0]).powi(2) + (self.end[1] - self.start[1]).powi(2)).sqrt()
    }
}

/// The policies `name` selects (`all` or one name), parsed as the host's `--policy` is.
pub fn policies(name: &str) -> Result<Vec<budge::Policy>, SimError> {
    budge_host::plan::PolicyChoice::parse(name)
        .map(budge_host::plan::PolicyChoice::policies)
        .map_err(SimError::InvalidParameter)
}

/// One policy's planned and executed push.
#[derive(Clone, Debug)]
pub struct PolicyRun {
    /// The policy.
    pub policy: budge::Policy,
    /// The push as planned, with the target's object id.
    pub push: PushFile,
    /// Index of the target's cluster among the clusters planned on.
    pub target_cluster: usize,
    /// The outcome.
    pub outcome: PushOutcome,
}

/// Plans `policy` with `planner` on the ground-truth clusters of `state` and executes its push.
pub fn plan_and_push(
    state: &HeapState,
    shapes: &[ObjectShape],
    policy: budge::Policy,
    seed: u64,
    planner: &budge::Config,
    params: &PushParams,
) -> Result<PolicyRun, SimError> {
    let clusters = vertex_clusters(state, shapes);
    plan_and_push_on(state, shapes, &clusters, policy, seed, planner, params)
}

/// Plans `policy` with `planner` (`budge::Config::default()` unless a study varies it) on
/// `clusters` (ground truth or segmented from a scan; each cluster's `id` is reported as the
/// push's target) and executes its push on `state`.
///
/// A configuration the planner refuses is [`SimError::InvalidParameter`], not a planner
/// refusal of this heap, so callers that count [`SimError::Plan`] as "no push" do not hide it.
pub fn plan_and_push_on(
    state: &HeapState,
    shapes: &[ObjectShape],
    clusters: &[TruthCluster],
    policy: budge::Policy,
    seed: u64,
    planner: &budge::Config,
    params: &PushParams,
) -> Result<PolicyRun, SimError> {
    let pusher = budge::Pusher::default();
    let (scene, ids) = core_scene(state, clusters, pusher, planner)?;
    let planner = budge::Planner::new(*planner)
        .map_err(|e| SimError::InvalidParameter(format!("planner configuration: {e}")))?;
    let action = planner
        .plan(&scene, policy, seed)
        .map_err(|e| SimError::Plan(format!("{}: {e}", policy.name())))?;
    let target_id = *ids
        .get(action.target)
        .ok_or_else(|| SimError::Internal("planner target out of range".into()))?;
    let outcome = execute_push(state, shapes, Segment::from(&action), &pusher, params)?;
    let executed = Some(ExecutedPush::of(&outcome, target_id));
    Ok(PolicyRun {
        policy,
        push: PushFile {
            format: PUSH_FORMAT.into(),
            version: PUSH_FORMAT_VERSION,
            policy: policy.name().into(),
            target_id,
            start: action.start,
            end: action.end,
            score: action.score,
            executed,
        },
        target_cluster: action.target,
        outcome,
    })
}

/// What one selected policy did on a heap: its run, or the planner's reason for no push.
#[derive(Clone, Debug)]
pub enum PolicyResult {
    /// The push was planned and executed.
    Pushed(Box<PolicyRun>),
    /// The planner found no push (its reason).
    NoPush(String),
}

/// Every policy of `selected`, planned with `planner`, from the identical `state` on
/// ground-truth clusters, in order; a planner refusal is a [`PolicyResult::NoPush`], any other
/// failure an error.
pub fn run_policies(
    state: &HeapState,
    shapes: &[ObjectShape],
    selected: &[budge::Policy],
    seed: u64,
    planner: &budge::Config,
    params: &PushParams,
) -> Result<Vec<(budge::Policy, PolicyResult)>, SimError> {
    selected
        .iter()
        .map(
            |&policy| match plan_and_push(state, shapes, policy, seed, planner, params) {
                Ok(run) => Ok((policy, PolicyResult::Pushed(Box::new(run)))),
                Err(SimError::Plan(reason)) => Ok((policy, PolicyResult::NoPush(reason))),
                Err(e) => Err(e),
            },
        )
        .collect()
}
