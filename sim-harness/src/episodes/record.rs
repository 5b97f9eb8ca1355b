//! What an episode records: each step's action and qualities, how it stopped, per heap.

use serde::{Deserialize, Serialize};

use super::settings::Arm;

/// What an action was.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Action {
    /// The best grasp u* was executed.
    Grasp,
    /// The policy's push was executed.
    Push,
}

/// The two sides of the Ψ comparison at one step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PsiValues {
    /// Q(u*_g,1, x_p,1): the best grasp after the push (simulated or predicted).
    pub after_push: f64,
    /// Q(u*_g,1) after a successful lift of u*'s object (simulated or predicted).
    pub after_lift: f64,
    /// q0, u*'s robust quality, E[R(u_g,0)].
    pub grasp_quality: f64,
    /// Q*_o of the current state, Q(x0).
    pub now: f64,
    /// Ψ_p = `after_push`.
    pub psi_push: f64,
    /// Ψ_g = q0 + q0·`after_lift` + (1 − q0)·`now`.
    pub psi_grasp: f64,
}

impl PsiValues {
    /// Ψ_p and Ψ_g of the three qualities (§III-C in expectation over the grasp's outcome).
    pub fn new(after_push: f64, after_lift: f64, grasp_quality: f64, now: f64) -> Self {
        let q0 = grasp_quality;
        Self {
            after_push,
            after_lift,
            grasp_quality,
            now,
            psi_push: after_push,
            psi_grasp: q0 + q0 * after_lift + (1.0 - q0) * now,
        }
    }

    /// Whether Ψ_p > Ψ_g.
    pub fn prefers_push(&self) -> bool {
        self.psi_push > self.psi_grasp
    }
}

/// One action of an episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Step {
    /// The action's index in the episode.
    pub step: usize,
    /// Grasp or push.
    pub action: Action,
    /// The push policy (pushes only).
    pub policy: Option<String>,
    /// The grasped or pushed object (none when no grasp was found).
    pub target: Option<u32>,
    /// A grasp lifted its object; a push raised Q*_o.
    pub success: bool,
    /// Objects in the bin after the action.
    pub objects_left: usize,
    /// Q*_o of the state the action was chosen on.
    pub quality_before: f64,
    /// Simulated seconds of the action (pusher motion and settling; a lift's settling).
    pub sim_seconds: f64,
    /// Objects that left the bin or sank during the action (removed, not picked).
    pub lost: usize,
    /// The Ψ comparison, under the Ψ rules.
    pub psi: Option<PsiValues>,
}

/// Why an episode ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stop {
    /// The bin is empty.
    Cleared,
    /// `max_actions` actions were taken.
    MaxActions,
    /// `max_failures` actions in a row failed.
    MaxFailures,
}

/// One arm's episode on one heap.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Episode {
    /// The arm.
    pub arm: Arm,
    /// Objects in the bin at the start.
    pub objects: usize,
    /// Why it ended.
    pub stop: Stop,
    /// Every action, in order.
    pub steps: Vec<Step>,
}

impl Episode {
    /// Objects lifted out.
    pub fn picks(&self) -> usize {
        self.steps
            .iter()
            .filter(|s| s.action == Action::Grasp && s.success)
            .count()
    }

    /// Grasps attempted.
    pub fn grasps(&self) -> usize {
        self.steps
            .iter()
            .filter(|s| s.action == Action::Grasp)
            .count()
    }

    /// Pushes executed.
    pub fn pushes(&self) -> usize {
        self.steps.len() - self.grasps()
    }
}

/// One journal line: every arm's episode from one starting heap.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeapEpisodes {
    /// Index of the heap in the run.
    pub heap_index: usize,
    /// Its seed (the pairing key).
    pub heap_seed: u64,
    /// Objects in the bin after the drop.
    pub objects: usize,
    /// One per arm, in the settings' order.
    pub episodes: Vec<Episode>,
}

impl crate::journal::Line for HeapEpisodes {
    fn index(&self) -> usize {
        self.heap_index
    }
}
