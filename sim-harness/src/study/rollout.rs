//! Rolling every push policy out on a dataset heap and measuring the §IV metrics.
//!
//! Every policy of `budge::Policy::ALL` starts from the identical saved state: its push is
//! planned (on the ground-truth clusters, or with `Perception::Scan` on the host's segmentation
//! of a simulated scan), executed and settled, and the oracle scores the state after with the
//! same seeds as the state before (common random numbers: a gain measures the push, not new
//! grasp samples). Those measurement seeds ([`super::measure_seeds`]) are independent of the
//! seed that selected the heap: Algorithm 1 recorded the heap because that seed scored it low,
//! so re-using it would credit every policy with regression to the mean. The recording seed's
//! Q* is kept beside them, so the size of that bias is visible. A policy that finds no push leaves the heap as it was: its gains are 0 and
//! the record says `pushed = false` with the planner's reason (paper Fig. 5 counts such pushes
//! as having no effect).

use budge_host::segment::SegmentParams;
use serde::{Deserialize, Serialize};

use super::dataset::DatasetEntry;
use super::{assess_mean, measure_seeds, seed_for, Qualities, Stream};
use crate::camera::Camera;
use crate::episode::plan_and_push_on;
use crate::error::SimError;
use crate::grasp::GraspConfig;
use crate::heap::kept_shapes;
use crate::objects::ObjectShape;
use crate::push::PushParams;
use crate::scan::scan_and_segment;
use crate::state::HeapState;
use crate::truth::{vertex_clusters, TruthCluster};

/// What the planner sees.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Perception {
    /// Ground-truth clusters: the vertices of each object's convex pieces in its pose.
    #[default]
    Truth,
    /// A simulated PhoXi scan (sampled camera) segmented by the host's pipeline.
    Scan,
}

/// How the planner measures the distance between two objects (`budge::Proximity`), as the
/// study's `--proximity` and its records name it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum ProximityModel {
    /// Gaps between convex floor footprints (the planner's default).
    #[default]
    Footprint,
    /// Distances between centroids, the paper's model.
    Centroid,
}

impl ProximityModel {
    /// The planner configuration: `budge::Config::default()` with this distance model.
    pub fn planner(self) -> budge::Config {
        budge::Config {
            proximity: match self {
                Self::Footprint => budge::Proximity::Footprint,
                Self::Centroid => budge::Proximity::Centroid,
            },
            ..budge::Config::default()
        }
    }
}

/// How the policies are rolled out.
#[derive(Clone, Debug, PartialEq)]
pub struct RolloutParams {
    /// The oracle's configuration (its nominal friction is replaced by each heap's own).
    pub grasp: GraspConfig,
    /// The planner's configuration.
    pub planner: budge::Config,
    /// How pushes are executed.
    pub push: PushParams,
    /// What the planner sees.
    pub perception: Perception,
    /// Independent oracle seeds whose mean Q* measures each state, 1..=[`MAX_ORACLE_REPEATS`].
    pub oracle_repeats: usize,
}

/// Most oracle repeats per state.
pub const MAX_ORACLE_REPEATS: usize = 64;

impl Default for RolloutParams {
    fn default() -> Self {
        Self {
            grasp: GraspConfig::default(),
            planner: budge::Config::default(),
            push: PushParams::default(),
            perception: Perception::Truth,
            oracle_repeats: 1,
        }
    }
}

impl RolloutParams {
    /// Checks the repeat count and the planner's configuration (the oracle's configuration is
    /// checked with the dataset's).
    pub fn check(&self) -> Result<(), SimError> {
        budge::Planner::new(self.planner)
            .map_err(|e| SimError::InvalidParameter(format!("planner configuration: {e}")))?;
        if (1..=MAX_ORACLE_REPEATS).contains(&self.oracle_repeats) {
            Ok(())
        } else {
            Err(SimError::InvalidParameter(format!(
                "oracle repeats {} must be within 1..={MAX_ORACLE_REPEATS}",
                self.oracle_repeats
            )))
        }
    }
}

/// One policy on one heap: the push, what it did, and the §IV metrics.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolicyRecord {
    /// Index of the heap in the study.
    pub heap_index: usize,
    /// The heap's seed.
    pub heap_seed: u64,
    /// Index of the policy in `budge::Policy::ALL` (0 = quasi-random baseline).
    pub policy_index: usize,
    /// The policy's name.
    pub policy: String,
    /// Whether the planner found a push (and it was executed).
    pub pushed: bool,
    /// The planner's reason when it found no push.
    pub no_push_reason: Option<String>,
    /// Id of the pushed object (with scan perception: the object with most of the cluster's
    /// points).
    pub target_id: Option<u32>,
    /// Fingertips lowered here, bin frame, metres.
    pub start: Option<[f32; 3]>,
    /// Fingertips stop here, bin frame, metres.
    pub end: Option<[f32; 3]>,
    /// The policy's score of its push.
    pub score: Option<f32>,
    /// The pusher's path crossed a wall (should never happen).
    pub pusher_crossed_wall: bool,
    /// The heap came to rest after the push (false: objects still moving at the step cap).
    pub settled: bool,
    /// Objects that left the bin during the push (removed from the state after).
    pub escaped: Vec<u32>,
    /// Objects that sank below the floor (removed).
    pub sunk: Vec<u32>,
    /// Objects before the push.
    pub objects_before: usize,
    /// Objects in the bin after the push.
    pub objects_after: usize,
    /// Mean object separation D before the push, metres (object centres of mass).
    pub separation_before: f64,
    /// D after the push, metres (objects left in the bin; 0 for an empty bin).
    pub separation_after: f64,
    /// ΔD = (D1 − D0) / max(D0, D1).
    pub separation_gain: f64,
    /// The first measurement seed of both evaluations (independent of the recording seed).
    pub oracle_seed: u64,
    /// Measurement seeds averaged (the first is `oracle_seed`).
    pub oracle_repeats: usize,
    /// Q*_j, Q*_s, Q*_o before, with the seed that recorded the heap (biased low by the
    /// selection; reported, not used in gains).
    pub quality_recording: Qualities,
    /// Q*_j, Q*_s, Q*_o before (mean over the measurement seeds).
    pub quality_before: Qualities,
    /// Q*_j, Q*_s, Q*_o after (same seeds).
    pub quality_after: Qualities,
    /// ΔQ*_j, ΔQ*_s, ΔQ*_o.
    pub gain: Qualities,
}

/// The mean object separation D of a set of centroids (0 for none).
fn separation(centroids: &[[f32; 3]], state: &HeapState) -> Result<f32, SimError> {
    if centroids.is_empty() {
        return Ok(0.0);
    }
    budge::metrics::mean_separation(centroids, &budge::Bin::from(state.bin))
        .map_err(|e| SimError::Internal(format!("mean separation: {e}")))
}

fn gains(before: Qualities, after: Qualities) -> Result<Qualities, SimError> {
    let g = |a: f64, b: f64| {
        #[allow(clippy::cast_possible_truncation)]
        budge::metrics::quality_gain(a as f32, b as f32)
            .map(f64::from)
            .map_err(|e| SimError::Internal(format!("quality gain: {e}")))
    };
    Ok(Qualities {
        jaw: g(before.jaw, after.jaw)?,
        suction: g(before.suction, after.suction)?,
        overall: g(before.overall, after.overall)?,
    })
}

/// The clusters the planner sees on `state`.
pub fn perceive(
    state: &HeapState,
    shapes: &[ObjectShape],
    perception: Perception,
    heap_seed: u64,
) -> Result<Vec<TruthCluster>, SimError> {
    perceive_with_objects(state, shapes, perception, heap_seed).map(|(clusters, _)| clusters)
}

/// [`perceive`], with each cluster's objects and their point counts, most first (a scan's
/// clusters may show several objects; with ground truth each shows its own).
#[allow(clippy::type_complexity)]
pub fn perceive_with_objects(
    state: &HeapState,
    shapes: &[ObjectShape],
    perception: Perception,
    heap_seed: u64,
) -> Result<(Vec<TruthCluster>, Vec<Vec<(u32, usize)>>), SimError> {
    match perception {
        Perception::Truth => {
            let clusters = vertex_clusters(state, shapes);
            let objects = clusters
                .iter()
                .map(|c| vec![(c.id, c.points.len())])
                .collect();
            Ok((clusters, objects))
        }
        Perception::Scan => scan_clusters(state, shapes, heap_seed),
    }
}

/// Renders `state` with a sampled camera and segments the scan with the host's pipeline; each
/// cluster is named by the object with most of its points (the render's labels), which only
/// labels the push's target in the records.
#[allow(clippy::type_complexity)]
fn scan_clusters(
    state: &HeapState,
    shapes: &[ObjectShape],
    heap_seed: u64,
) -> Result<(Vec<TruthCluster>, Vec<Vec<(u32, usize)>>), SimError> {
    let camera = Camera::sample(&state.bin, seed_for(heap_seed, Stream::Camera, 0));
    let scan = scan_and_segment(state, shapes, &camera, &SegmentParams::default())?;
    let clusters = scan
        .majority_objects()
        .into_iter()
        .zip(scan.segmented.seg.reduced)
        .map(|(id, points)| TruthCluster { id, points })
        .collect();
    Ok((clusters, scan.cluster_objects))
}

/// Rolls every policy out on one dataset heap (`shapes`: its built shapes, in state order).
///
/// Work: per policy one plan, one push with settling and `oracle_repeats` oracle evaluations
/// (none when the planner finds no push); as many of the state before.
pub fn rollout(
    entry: &DatasetEntry,
    shapes: &[ObjectShape],
    params: &RolloutParams,
) -> Result<Vec<PolicyRecord>, SimError> {
    params.check()?;
    let state = &entry.state;
    let seeds = measure_seeds(entry.seed, params.oracle_repeats);
    let (quality_before, centroids) = assess_mean(state, shapes, &params.grasp, &seeds)?;
    let d0 = separation(&centroids, state)?;
    let baseline_seed = seed_for(entry.seed, Stream::Baseline, 0);
    // A scan that segments into nothing usable is every policy's reason for no push.
    let clusters = match perceive(state, shapes, params.perception, entry.seed) {
        Ok(c) => Ok(c),
        Err(SimError::Plan(reason)) => Err(reason),
        Err(e) => return Err(e),
    };
    let mut records = Vec::with_capacity(budge::Policy::ALL.len());
    for (policy_index, policy) in budge::Policy::ALL.into_iter().enumerate() {
        let planned = match &clusters {
            Ok(c) => plan_and_push_on(
                state,
                shapes,
                c,
                policy,
                baseline_seed,
                &params.planner,
                &params.push,
            ),
            Err(reason) => Err(SimError::Plan(reason.clone())),
        };
        let mut record = PolicyRecord {
            heap_index: entry.heap_index,
            heap_seed: entry.seed,
            policy_index,
            policy: policy.name().into(),
            pushed: false,
            no_push_reason: None,
            target_id: None,
            start: None,
            end: None,
            score: None,
            pusher_crossed_wall: false,
            settled: true,
            escaped: Vec::new(),
            sunk: Vec::new(),
            objects_before: state.objects.len(),
            objects_after: state.objects.len(),
            separation_before: f64::from(d0),
            separation_after: f64::from(d0),
            separation_gain: 0.0,
            oracle_seed: seeds[0],
            oracle_repeats: seeds.len(),
            quality_recording: entry.quality,
            quality_before,
            quality_after: quality_before,
            gain: Qualities::NONE,
        };
        match planned {
            Ok(run) => {
                let after_state = &run.outcome.state;
                let after_shapes = kept_shapes(state, shapes, after_state);
                let (quality_after, after_centroids) =
                    assess_mean(after_state, &after_shapes, &params.grasp, &seeds)?;
                let d1 = separation(&after_centroids, after_state)?;
                record.pushed = true;
                record.target_id = Some(run.push.target_id);
                record.start = Some(run.push.start);
                record.end = Some(run.push.end);
                record.score = Some(run.push.score);
                record.pusher_crossed_wall = run.outcome.pusher_crossed_wall;
                record.settled = run.outcome.report.settled;
                record.escaped = run.outcome.report.escaped.clone();
                record.sunk = run.outcome.report.sunk.clone();
                record.objects_after = after_state.objects.len();
                record.separation_after = f64::from(d1);
                record.separation_gain = f64::from(
                    budge::metrics::separation_gain(d0, d1)
                        .map_err(|e| SimError::Internal(format!("separation gain: {e}")))?,
                );
                record.quality_after = quality_after;
                record.gain = gains(quality_before, record.quality_after)?;
            }
            Err(SimError::Plan(reason)) => record.no_push_reason = Some(reason),
            Err(e) => return Err(e),
        }
        records.push(record);
    }
    Ok(records)
}
