//! Analytic robust grasp-quality oracle for the paper's metrics (§IV-B to D).
//!
//! Ground-truth geometry in, best grasps out: for every object, about 100 parallel-jaw
//! grasps (Dex-Net 2.0 antipodal sampling) and 100 suction grasps (Dex-Net 3.0 surface
//! sampling) are drawn, those whose gripper collides with the bin or any object at the
//! grasp pose or along the approach are pruned, and each kept grasp is scored by robust
//! wrench resistance: the fraction of perturbed worlds (object pose, gripper pose,
//! friction) in which bounded contact forces cancel the object's weight. Q*_j, Q*_s and
//! Q*_o = max(Q*_j, Q*_s) are the best scores over the heap.
//!
//! Frames and units: world = bin frame, metres, z up, floor at z = 0; masses in kg,
//! forces in N. Same scene, configuration and seed give the same bits on any number of
//! threads: every grasp draws from its own seeded stream and results are reduced in
//! object-then-grasp order. See `sim-harness/GRASP.md` for the model and parameters.
//!
//! Needs no physics engine: parry3d for geometry and collision tests, clarabel for the
//! contact-force problems.

mod collision;
pub mod config;
mod epsilon;
mod error;
mod evaluate;
mod geometry;
mod given;
pub mod jaw;
mod prune;
mod report;
mod robust;
mod scene;
pub mod shapes;
pub mod suction;
mod wrench;

pub use config::{
    ContactConfig, FerrariCannyConfig, GraspConfig, JawConfig, ProximityConfig, QualityMetric,
    RobustConfig, SuctionConfig,
};
pub use epsilon::{wrench_hull_epsilon, MAX_WRENCHES};
pub use error::GraspError;
pub use evaluate::{evaluate, evaluate_with_metric};
pub use given::{
    evaluate_jaw_grasp, evaluate_jaw_grasp_epsilon, evaluate_suction_grasp, jaw_contacts,
    jaw_wrench_set,
};
pub use jaw::JawGrasp;
pub use report::{
    BestGrasp, EpsilonReport, Grasp, GraspReport, GripperSummary, ObjectQuality, SceneQuality,
    ScoredGrasp, QUALITY_FORMAT_VERSION,
};
pub use scene::{BinBox, GraspObject, GraspScene};
pub use suction::SuctionGrasp;
