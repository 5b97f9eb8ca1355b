//! Running the core's policies over a scene and the JSON the `budge plan` command prints.
//!
//! Output: `{"pushes": [{"policy": "free_space", "target": 0, "start": [x, y, z],
//! "end": [x, y, z], "score": s}, ...]}`, bin frame, metres; a policy that finds no
//! admissible push appears as `{"policy": "...", "error": "..."}`.

use serde::Serialize;

use crate::capacity::HostScene;

/// Which policies to run: one by name, or all five in the core's order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PolicyChoice {
    /// Every policy of `budge::Policy::ALL`.
    All,
    /// Just this one.
    One(budge::Policy),
}

impl PolicyChoice {
    /// Parses `all` or a policy name (`quasi_random`, `boundary_shear`, `free_space`,
    /// `max_clearance`, `cluster_diffusion`).
    pub fn parse(name: &str) -> Result<Self, String> {
        if name == "all" {
            return Ok(Self::All);
        }
        budge::Policy::from_name(name)
            .map(Self::One)
            .ok_or_else(|| {
                let names: Vec<&str> = budge::Policy::ALL.iter().map(|p| p.name()).collect();
                format!(
                    "unknown policy `{name}` (expected `all` or one of {})",
                    names.join(", ")
                )
            })
    }

    /// The policies this choice runs, in order.
    pub fn policies(self) -> Vec<budge::Policy> {
        match self {
            Self::All => budge::Policy::ALL.to_vec(),
            Self::One(p) => vec![p],
        }
    }
}

/// One line of the output: a planned push or the reason there is none.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PushReport {
    /// Policy name.
    pub policy: &'static str,
    /// Index of the pushed cluster in the input.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target: Option<usize>,
    /// Where the closed gripper is lowered, bin frame, metres.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start: Option<[f32; 3]>,
    /// Where it stops, bin frame, metres (same z as `start`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end: Option<[f32; 3]>,
    /// The policy's own score of the chosen push (larger is better within a policy).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub score: Option<f32>,
    /// Why the policy returned no push.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

impl PushReport {
    /// The push, if the policy found one.
    pub fn push(&self) -> Option<([f32; 3], [f32; 3])> {
        Some((self.start?, self.end?))
    }
}

/// The whole `--scene` output.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlanOutput {
    /// One entry per policy run, in order.
    pub pushes: Vec<PushReport>,
}

/// Runs each policy on the scene with the given seed (only `quasi_random` draws from it).
pub fn plan_scene(
    planner: &budge::Planner,
    scene: &HostScene,
    choice: PolicyChoice,
    seed: u64,
) -> Vec<PushReport> {
    choice
        .policies()
        .into_iter()
        .map(|policy| match planner.plan(scene, policy, seed) {
            Ok(a) => PushReport {
                policy: policy.name(),
                target: Some(a.target),
                start: Some(a.start),
                end: Some(a.end),
                score: a.score.is_finite().then_some(a.score),
                error: None,
            },
            Err(e) => PushReport {
                policy: policy.name(),
                target: None,
                start: None,
                end: None,
                score: None,
                error: Some(e.to_string()),
            },
        })
        .collect()
}
