//! Algorithm 1: bin dataset generation.
//!
//! A heap is sampled and settled ([`sample_heap`]); then, while fewer than `max_failures`
//! grasps in a row have failed and objects remain, the oracle scores the current state with a
//! new seed (a new image, new grasp samples). If the best overall quality Q*_o exceeds the
//! threshold, the best grasp u* is executed: Dex-Net's robust quality is the probability that
//! the grasp succeeds under its perturbation model, so success is a seeded Bernoulli draw with
//! that probability. A success lifts the object out and the rest settle; a failure leaves the
//! heap unchanged. If Q*_o is at or below the threshold the heap is recorded (Algorithm 1's
//! "add heap to bin dataset"); a heap on which `max_failures` grasps failed in a row is also
//! recorded (§VI: "if the bin is not cleared, we record the heap"), with that reason.

use std::path::Path;

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use super::{assess, seed_for, Qualities, Stream};
use crate::error::SimError;
use crate::grasp::{Grasp, GraspConfig};
use crate::heap::{kept_shapes, sample_heap, settle_and_remove_lost, HeapParams};
use crate::objects::{Library, ObjectShape};
use crate::state::HeapState;
use crate::world::World;

/// Name written in every dataset entry file.
pub const ENTRY_FORMAT: &str = "budge-sim-study-entry";
/// Version of the dataset entry layout.
pub const ENTRY_FORMAT_VERSION: u32 = 1;

/// Default threshold on Q*_o: Dex-Net's usual cut between a grasp worth executing and one that
/// is not (its policies report "success" above 0.5), and on this oracle about the median of
/// Q*_o over freshly dropped heaps (see the study section of `sim-harness/README.md`).
pub const DEFAULT_THRESHOLD: f64 = 0.5;

/// Default number of consecutive failed grasps after which a heap is recorded.
pub const DEFAULT_MAX_FAILURES: usize = 3;

/// How the dataset is generated.
#[derive(Clone, Debug, PartialEq)]
pub struct DatasetParams {
    /// How heaps are sampled (object set, 3..=10 objects, friction per heap, physics).
    pub heap: HeapParams,
    /// The oracle's configuration; its nominal friction is replaced by each heap's own.
    pub grasp: GraspConfig,
    /// A heap whose Q*_o is at or below this is recorded, in [0, 1].
    pub threshold: f64,
    /// A heap on which this many grasps failed in a row is recorded, at least 1.
    pub max_failures: usize,
}

impl Default for DatasetParams {
    fn default() -> Self {
        Self {
            heap: HeapParams::default(),
            grasp: GraspConfig::default(),
            threshold: DEFAULT_THRESHOLD,
            max_failures: DEFAULT_MAX_FAILURES,
        }
    }
}

impl DatasetParams {
    /// Checks the threshold and failure count (heap and oracle parameters are checked where
    /// they are used).
    pub fn check(&self) -> Result<(), SimError> {
        if !(0.0..=1.0).contains(&self.threshold) {
            return Err(SimError::InvalidParameter(format!(
                "threshold {} must be within 0..=1 (a grasp success probability)",
                self.threshold
            )));
        }
        if self.max_failures == 0 {
            return Err(SimError::InvalidParameter(
                "max_failures must be at least 1".into(),
            ));
        }
        self.grasp
            .validate()
            .map_err(|e| SimError::InvalidParameter(e.to_string()))
    }
}

/// Why a heap was added to the dataset.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RecordReason {
    /// Q*_o was at or below the threshold (Algorithm 1's else branch).
    LowQuality,
    /// `max_failures` grasps in a row failed (§VI's "fails n times in a row").
    ConsecutiveFailures,
}

impl RecordReason {
    /// The snake_case name used in files.
    pub fn name(self) -> &'static str {
        match self {
            Self::LowQuality => "low_quality",
            Self::ConsecutiveFailures => "consecutive_failures",
        }
    }
}

/// Which gripper a grasp uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Gripper {
    /// Parallel jaw.
    ParallelJaw,
    /// Suction cup.
    Suction,
}

/// One executed grasp of Algorithm 1.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GraspAttempt {
    /// Algorithm 1's t.
    pub step: usize,
    /// The oracle's seed at this step.
    pub oracle_seed: u64,
    /// Q*_j, Q*_s, Q*_o of the state the grasp was chosen on.
    pub quality: Qualities,
    /// The object grasped.
    pub object_id: u32,
    /// The gripper of u*.
    pub gripper: Gripper,
    /// u* itself (bin frame).
    pub grasp: Grasp,
    /// The uniform draw in [0, 1); the grasp succeeds when it is below u*'s quality.
    pub draw: f64,
    /// Whether the object was lifted out.
    pub succeeded: bool,
    /// Objects that left the bin or sank while the rest settled after a success (removed).
    pub lost: Vec<u32>,
}

/// A heap of the dataset, as `dataset/heap-SEED.entry.json` stores it (the state itself is
/// the heap file `dataset/heap-SEED.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DatasetEntry {
    /// Always [`ENTRY_FORMAT`].
    pub format: String,
    /// Always [`ENTRY_FORMAT_VERSION`].
    pub version: u32,
    /// Index of the heap in the study (seed order).
    pub heap_index: usize,
    /// The seed the heap was sampled from.
    pub seed: u64,
    /// Why it was recorded.
    pub reason: RecordReason,
    /// Algorithm 1's t when it was recorded.
    pub step: usize,
    /// The oracle seed of the before-push evaluation (the rollout reuses it after each push).
    pub oracle_seed: u64,
    /// Q*_j, Q*_s, Q*_o before pushing.
    pub quality: Qualities,
    /// The heap's friction coefficient (also the oracle's nominal μ).
    pub friction: f32,
    /// Objects dropped when the heap was sampled.
    pub dropped: usize,
    /// Objects left when it was recorded.
    pub objects: usize,
    /// Every grasp executed before it was recorded.
    pub attempts: Vec<GraspAttempt>,
    /// The recorded state.
    pub state: HeapState,
}

impl DatasetEntry {
    /// Writes `dir/heap-SEED.json` (a heap file `budge-sim push` reads) and
    /// `dir/heap-SEED.entry.json` (this entry).
    pub fn save(&self, dir: &Path) -> Result<(), SimError> {
        self.state
            .save(&dir.join(format!("heap-{}.json", self.seed)))?;
        let path = dir.join(format!("heap-{}.entry.json", self.seed));
        let text = serde_json::to_string_pretty(self)
            .map_err(|e| SimError::Internal(format!("entry to JSON: {e}")))?;
        std::fs::write(&path, text).map_err(|source| SimError::Io { path, source })
    }
}

/// How Algorithm 1 ended on one heap.
#[derive(Clone, Debug)]
pub enum Outcome {
    /// The heap was added to the dataset; its built shapes are kept for the rollout.
    Recorded {
        /// The entry.
        entry: Box<DatasetEntry>,
        /// The built shape of each object of `entry.state`, in order.
        shapes: Vec<ObjectShape>,
    },
    /// Every object was grasped out (or none was left after the drop).
    Cleared,
}

/// A heap as Algorithm 1 starts on it: which heap, what its drop did, Q* at step 0.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeapStart {
    /// Index of the heap in the study.
    pub heap_index: usize,
    /// Its seed.
    pub seed: u64,
    /// Objects dropped.
    pub dropped: usize,
    /// Objects lost to escapes or sinking when the heap was dropped.
    pub lost_in_drop: usize,
    /// The heap's friction.
    pub friction: f32,
    /// Q*_o of the freshly settled heap (step 0), `None` if nothing was left in the bin.
    pub initial_quality: Option<Qualities>,
}

/// Algorithm 1 on one heap.
#[derive(Clone, Debug)]
pub struct HeapRun {
    /// The heap it started on.
    pub start: HeapStart,
    /// Every grasp executed.
    pub attempts: Vec<GraspAttempt>,
    /// How it ended.
    pub outcome: Outcome,
}

impl HeapRun {
    /// The entry, when the heap was recorded.
    pub fn entry(&self) -> Option<&DatasetEntry> {
        match &self.outcome {
            Outcome::Recorded { entry, .. } => Some(entry),
            Outcome::Cleared => None,
        }
    }
}

/// Lifts object `id` out of the heap and lets the rest settle; returns the new state, its
/// shapes, the ids of objects that escaped or sank while settling (also removed), and the
/// settling's steps.
pub fn remove_and_settle(
    state: &HeapState,
    shapes: &[ObjectShape],
    id: u32,
    params: &HeapParams,
) -> Result<(HeapState, Vec<ObjectShape>, Vec<u32>, usize), SimError> {
    // Restored awake: whatever rested on the lifted object must fall.
    let mut awake = state.clone();
    for o in &mut awake.objects {
        o.asleep = false;
    }
    let mut world = World::from_state(&awake, shapes, params.sim)?;
    if world.remove_objects(&[id]) != 1 {
        return Err(SimError::Internal(format!(
            "object {id} to remove is not in the heap"
        )));
    }
    let settled = settle_and_remove_lost(&mut world);
    let after = world.state();
    let kept = kept_shapes(state, shapes, &after);
    Ok((after, kept, settled.lost(), settled.settled.steps))
}

/// Runs Algorithm 1 on the heap sampled from `seed` (index `heap_index` in the study).
///
/// Work: every step either removes an object or counts a failure, and failures are reset only
/// by a success, so there are at most `(objects + 1) * (max_failures + 1)` oracle evaluations.
pub fn generate(
    lib: &Library,
    params: &DatasetParams,
    heap_index: usize,
    seed: u64,
) -> Result<HeapRun, SimError> {
    params.check()?;
    let heap = sample_heap(lib, &params.heap, seed)?;
    let mut run = grasp_until_stuck(heap.state, heap.shapes, params, heap_index, seed)?;
    run.start.dropped = heap.report.dropped;
    run.start.lost_in_drop = heap.report.escaped.len() + heap.report.sunk.len();
    run.start.friction = heap.report.friction;
    if let Outcome::Recorded { entry, .. } = &mut run.outcome {
        entry.dropped = run.start.dropped;
    }
    Ok(run)
}

/// Algorithm 1's loop from a given settled heap (`shapes`: its built shapes, in state order):
/// grasp while Q*_o exceeds the threshold and fewer than `max_failures` grasps in a row
/// failed; `seed` drives the oracle and the success draws. Work as [`generate`].
pub fn grasp_until_stuck(
    state: HeapState,
    shapes: Vec<ObjectShape>,
    params: &DatasetParams,
    heap_index: usize,
    seed: u64,
) -> Result<HeapRun, SimError> {
    params.check()?;
    if shapes.len() != state.objects.len() {
        return Err(SimError::InvalidParameter(format!(
            "{} shapes for {} objects",
            shapes.len(),
            state.objects.len()
        )));
    }
    let dropped = state.objects.len();
    let lost_in_drop = 0;
    let friction = state.objects.first().map_or(0.0, |o| o.friction);
    let (mut state, mut shapes) = (state, shapes);
    let mut attempts = Vec::new();
    let mut initial_quality = None;
    let mut failures = 0usize;
    let mut step = 0usize;
    let outcome = loop {
        if state.objects.is_empty() {
            break Outcome::Cleared;
        }
        let oracle_seed = seed_for(seed, Stream::Oracle, step as u64);
        let assessment = assess(&state, &shapes, &params.grasp, oracle_seed)?;
        let quality = assessment.qualities();
        if step == 0 {
            initial_quality = Some(quality);
        }
        let best = assessment
            .quality
            .as_ref()
            .and_then(|q| q.best_overall)
            .filter(|_| quality.overall > params.threshold);
        let reason = if failures >= params.max_failures {
            Some(RecordReason::ConsecutiveFailures)
        } else if best.is_none() {
            Some(RecordReason::LowQuality)
        } else {
            None
        };
        if let Some(reason) = reason {
            let entry = DatasetEntry {
                format: ENTRY_FORMAT.into(),
                version: ENTRY_FORMAT_VERSION,
                heap_index,
                seed,
                reason,
                step,
                oracle_seed,
                quality,
                friction,
                dropped,
                objects: state.objects.len(),
                attempts: attempts.clone(),
                state,
            };
            break Outcome::Recorded {
                entry: Box::new(entry),
                shapes,
            };
        }
        let Some(best) = best else {
            return Err(SimError::Internal(
                "no best grasp above the threshold".into(),
            ));
        };
        let mut rng = Pcg64::seed_from_u64(seed_for(seed, Stream::GraspSuccess, step as u64));
        let draw: f64 = rng.random();
        let succeeded = draw < best.scored.quality;
        let mut lost = Vec::new();
        if succeeded {
            let (s, k, l, _) = remove_and_settle(&state, &shapes, best.object_id, &params.heap)?;
            (state, shapes, lost) = (s, k, l);
            failures = 0;
        } else {
            failures += 1;
        }
        attempts.push(GraspAttempt {
            step,
            oracle_seed,
            quality,
            object_id: best.object_id,
            gripper: match best.scored.grasp {
                Grasp::ParallelJaw(_) => Gripper::ParallelJaw,
                Grasp::Suction(_) => Gripper::Suction,
            },
            grasp: best.scored.grasp,
            draw,
            succeeded,
            lost,
        });
        step += 1;
    };
    Ok(HeapRun {
        start: HeapStart {
            heap_index,
            seed,
            dropped,
            lost_in_drop,
            friction,
            initial_quality,
        },
        attempts,
        outcome,
    })
}
