//! The oracle's results: scored grasps, per-gripper and per-object summaries, a heap's
//! Q*_j, Q*_s, Q*_o, and the report on one given grasp.

use serde::{Deserialize, Serialize};

use crate::{JawGrasp, QualityMetric, SuctionGrasp};

/// Version of the JSON written for a [`SceneQuality`].
pub const QUALITY_FORMAT_VERSION: u32 = 1;

/// Either gripper's grasp.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "gripper", rename_all = "snake_case")]
pub enum Grasp {
    /// Parallel jaw.
    ParallelJaw(JawGrasp),
    /// Suction cup.
    Suction(SuctionGrasp),
}

/// A grasp with its robust quality, a probability in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ScoredGrasp {
    /// Fraction of perturbed samples that resist gravity.
    pub quality: f64,
    /// The grasp, world frame.
    pub grasp: Grasp,
}

/// One gripper's results on one object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GripperSummary {
    /// Candidate grasps sampled (passed the geometric sampler).
    pub sampled: usize,
    /// Candidates left after collision and proximity pruning (the ones scored).
    pub kept: usize,
    /// Perturbed samples whose QP did not converge (counted as not resisting).
    pub solver_failures: usize,
    /// The best kept grasp (first in sampling order among equals), if any was kept.
    pub best: Option<ScoredGrasp>,
}

impl GripperSummary {
    /// The best quality, 0 when no grasp was kept.
    pub fn best_quality(&self) -> f64 {
        self.best.map_or(0.0, |b| b.quality)
    }
}

/// Results for one object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectQuality {
    /// The object's id.
    pub id: u32,
    /// Parallel-jaw results.
    pub parallel_jaw: GripperSummary,
    /// Suction results.
    pub suction: GripperSummary,
}

impl ObjectQuality {
    /// The better of the best jaw and best suction grasp (jaw on a tie).
    pub fn best_overall(&self) -> Option<ScoredGrasp> {
        match (self.parallel_jaw.best, self.suction.best) {
            (Some(j), Some(s)) => Some(if s.quality > j.quality { s } else { j }),
            (j, s) => j.or(s),
        }
    }
}

/// The best grasp of a heap, with the object it is on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BestGrasp {
    /// The object's id.
    pub object_id: u32,
    /// The grasp and its quality.
    pub scored: ScoredGrasp,
}

/// Grasp quality of a whole heap: Q*_j, Q*_s, Q*_o and the winning grasps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneQuality {
    /// [`QUALITY_FORMAT_VERSION`].
    pub format_version: u32,
    /// The seed the numbers came from.
    pub seed: u64,
    /// Per object, in scene order.
    pub objects: Vec<ObjectQuality>,
    /// Q*_j: best parallel-jaw quality over the heap (0 if none kept).
    pub q_jaw: f64,
    /// Q*_s: best suction quality over the heap (0 if none kept).
    pub q_suction: f64,
    /// Q*_o = max(Q*_j, Q*_s).
    pub q_overall: f64,
    /// The grasp reaching Q*_j.
    pub best_jaw: Option<BestGrasp>,
    /// The grasp reaching Q*_s.
    pub best_suction: Option<BestGrasp>,
    /// The grasp reaching Q*_o (the jaw grasp on a tie).
    pub best_overall: Option<BestGrasp>,
    /// What the qualities are; written only when it is not wrench resistance. Under
    /// Ferrari–Canny every quality is a robust ε and suction is not scored (Q*_s = 0).
    #[serde(default, skip_serializing_if = "QualityMetric::is_wrench_resistance")]
    pub metric: QualityMetric,
}

/// How one given grasp fares.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GraspReport {
    /// The gripper is free of the bin and all objects at the pose and along the approach.
    pub collision_free: bool,
    /// The grasp resists gravity in the unperturbed world.
    pub nominal_resists: bool,
    /// Robust quality in [0, 1]; 0 when the gripper collides.
    pub quality: f64,
    /// Perturbed samples whose QP did not converge.
    pub solver_failures: usize,
}

/// Ferrari–Canny ε of one given parallel-jaw grasp.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EpsilonReport {
    /// The gripper is free of the bin and all objects at the pose and along the approach.
    pub collision_free: bool,
    /// ε in the unperturbed world (0 when the jaws miss or collide).
    pub nominal_epsilon: f64,
    /// Mean ε over the perturbed trials; 0 when the gripper collides.
    pub robust_epsilon: f64,
    /// Perturbed trials whose wrench set was refused (counted as ε = 0).
    pub failures: usize,
}
