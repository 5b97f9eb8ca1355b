//! Validation runs: sample heaps with the study's sampler, plan every policy on what the
//! planner sees (ground truth or a segmented scan), execute each push from the identical state,
//! and check it against every promise ([`super::promise::classify`]).
//!
//! Seeds: heap i of a run with seed S is sampled from `heap_seed(S, i)`, the study's; the
//! quasi-random baseline and the scan's camera draw from that heap seed's own streams, so a
//! heap's checks do not depend on the thread count, the shard or the order heaps finish in.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::promise::{classify, cluster_members, Verdicts};
use super::report::ScanCause;
use crate::episode::{plan_and_push_on, ExecutedPush, PolicyRun};
use crate::error::SimError;
use crate::heap::{sample_heap, HeapParams};
use crate::journal::Differences;
use crate::objects::{Library, ObjectShape};
use crate::push::PushParams;
use crate::state::HeapState;
use crate::study::rollout::{perceive_with_objects, Perception};
use crate::study::{heap_seed, seed_for, Stream};
use crate::truth::TruthCluster;

/// Everything that decides a validation run's numbers, as its journal header records it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ValidateSettings {
    /// Run seed: heap i is sampled from `heap_seed(seed, i)`.
    pub seed: u64,
    /// Heaps in the run.
    pub heaps: usize,
    /// What the planner sees.
    pub perception: Perception,
    /// The object set, in words (`bundled meshes`, or the `--assets` folder's name and its
    /// mesh count).
    pub objects: String,
}

impl crate::journal::Settings for ValidateSettings {
    const FORMAT: &'static str = "budge-sim-validate-journal";
    const VERSION: u32 = 1;
    const KIND: &'static str = "validate run";
    const UNIT: &'static str = "heap";

    fn units(&self) -> usize {
        self.heaps
    }

    fn differences(&self, other: &Self) -> Vec<String> {
        Differences::default()
            .shown("seed", &self.seed, &other.seed)
            .shown("heaps", &self.heaps, &other.heaps)
            .debugged("perception", &self.perception, &other.perception)
            .shown("objects", &self.objects, &other.objects)
            .finish(self != other, "the run's settings")
    }
}

impl crate::journal::Line for HeapChecks {
    fn index(&self) -> usize {
        self.heap_index
    }
}

/// Every `HELD_OUT_EVERY`-th mesh of a library (sorted names, positions 7, 15, 23, ...) is held
/// out: 11 of the 88 bundled meshes (12.5 %), never used while finding and fixing broken
/// promises, then checked on their own.
pub const HELD_OUT_EVERY: usize = 8;

/// Which meshes of a library heaps are drawn from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum MeshSplit {
    /// Every mesh.
    #[default]
    All,
    /// The meshes not held out (7 of every 8).
    Seen,
    /// The held-out meshes (1 of every 8).
    HeldOut,
}

impl MeshSplit {
    /// The names of `names` (sorted) in this split.
    pub fn select(self, names: &[String]) -> Vec<String> {
        names
            .iter()
            .enumerate()
            .filter(|(i, _)| {
                let held = i % HELD_OUT_EVERY == HELD_OUT_EVERY - 1;
                match self {
                    Self::All => true,
                    Self::Seen => !held,
                    Self::HeldOut => held,
                }
            })
            .map(|(_, n)| n.clone())
            .collect()
    }

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::All => "all",
            Self::Seen => "seen",
            Self::HeldOut => "held-out",
        }
    }
}

/// A validation run's parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct ValidateConfig {
    /// What is recorded.
    pub settings: ValidateSettings,
    /// How heaps are sampled (its object set is the library's meshes or a subset).
    pub heap: HeapParams,
    /// The planner's configuration.
    pub planner: budge::Config,
    /// The configuration whose promises are checked (the planner's, unless a test breaks a
    /// promise on purpose).
    pub promised: budge::Config,
    /// How pushes are executed.
    pub push: PushParams,
}

/// One policy's push on one heap and its verdicts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PushCheck {
    /// Policy name.
    pub policy: String,
    /// The planner's reason when it found no push (then nothing was executed or checked).
    pub no_push_reason: Option<String>,
    /// Id of the pushed object (with scan perception: the object with most of the cluster's
    /// points).
    pub target_id: Option<u32>,
    /// Index of the pushed cluster among the heap's clusters.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_cluster: Option<usize>,
    /// Fingertips lowered here, bin frame, metres.
    pub start: Option<[f32; 3]>,
    /// Fingertips planned to stop here, bin frame, metres.
    pub end: Option<[f32; 3]>,
    /// What the push did.
    pub executed: Option<ExecutedPush>,
    /// The verdict on each promise (`None` when there was no push).
    pub verdicts: Option<Verdicts>,
    /// With scan perception, why a push that broke a promise broke it, by the render's
    /// labels ([`ScanCause::of`]; what the report counts and the corpus records).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scan_cause: Option<ScanCause>,
}

impl PushCheck {
    /// Whether a push was planned, executed and checked.
    pub fn pushed(&self) -> bool {
        self.verdicts.is_some()
    }
}

/// One heap's checks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeapChecks {
    /// Index of the heap in the run.
    pub heap_index: usize,
    /// Its seed.
    pub seed: u64,
    /// Objects in the bin after the drop.
    pub objects: usize,
    /// Whether the dropped heap settled before the pushes.
    pub settled: bool,
    /// Clusters the planner saw.
    pub clusters: usize,
    /// With scan perception, per cluster the objects its points show and how many points
    /// each, most first (what names the causes of broken promises); empty on ground truth.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cluster_objects: Vec<Vec<(u32, usize)>>,
    /// One per policy, in `budge::Policy::ALL` order.
    pub pushes: Vec<PushCheck>,
}

/// A checked push with the run behind it (the state after, for pictures and the corpus).
#[derive(Debug)]
pub struct CheckedPush {
    /// The record.
    pub check: PushCheck,
    /// The planned and executed push, `None` when the planner found none.
    pub run: Option<PolicyRun>,
}

/// Plans `policy` on `clusters` of `state` with `config.planner`, executes its push from
/// `state` and checks it against the promises of `config.promised`. `cluster_objects` are the
/// objects each cluster shows, most points first (a scan's; empty on ground truth, where each
/// cluster is its own object): the push is judged against every member of its cluster
/// ([`classify`]). `baseline_seed` seeds the quasi-random baseline.
pub fn check_push(
    state: &HeapState,
    shapes: &[ObjectShape],
    clusters: &[TruthCluster],
    cluster_objects: &[Vec<(u32, usize)>],
    policy: budge::Policy,
    config: &ValidateConfig,
    baseline_seed: u64,
) -> Result<CheckedPush, SimError> {
    let planned = plan_and_push_on(
        state,
        shapes,
        clusters,
        policy,
        baseline_seed,
        &config.planner,
        &config.push,
    );
    Ok(match planned {
        Ok(run) => CheckedPush {
            check: PushCheck {
                policy: policy.name().into(),
                no_push_reason: None,
                target_id: Some(run.push.target_id),
                target_cluster: Some(run.target_cluster),
                start: Some(run.push.start),
                end: Some(run.push.end),
                executed: run.push.executed.clone(),
                verdicts: Some(classify(
                    &run,
                    &config.promised,
                    &cluster_objects
                        .get(run.target_cluster)
                        .map_or_else(Vec::new, |c| cluster_members(c)),
                )),
                scan_cause: None,
            },
            run: Some(run),
        },
        Err(SimError::Plan(reason)) => CheckedPush {
            check: PushCheck {
                policy: policy.name().into(),
                no_push_reason: Some(reason),
                target_id: None,
                target_cluster: None,
                start: None,
                end: None,
                executed: None,
                verdicts: None,
                scan_cause: None,
            },
            run: None,
        },
        Err(e) => return Err(e),
    })
}

/// [`check_push`] for every policy of `budge::Policy::ALL`, each from the identical state.
pub fn check_pushes(
    state: &HeapState,
    shapes: &[ObjectShape],
    clusters: &[TruthCluster],
    cluster_objects: &[Vec<(u32, usize)>],
    config: &ValidateConfig,
    baseline_seed: u64,
) -> Result<Vec<CheckedPush>, SimError> {
    budge::Policy::ALL
        .into_iter()
        .map(|policy| {
            check_push(
                state,
                shapes,
                clusters,
                cluster_objects,
                policy,
                config,
                baseline_seed,
            )
        })
        .collect()
}

impl ValidateConfig {
    /// The default planner, physics and heaps, promising what the planner's configuration
    /// promises, for `settings`.
    pub fn new(settings: ValidateSettings) -> Self {
        Self {
            settings,
            heap: HeapParams::default(),
            planner: budge::Config::default(),
            promised: budge::Config::default(),
            push: PushParams::default(),
        }
    }
}

/// The clusters the planner sees on a heap with seed `seed`, with each cluster's objects
/// (see [`perceive_with_objects`]); a scan that segments into nothing usable gives none:
/// every policy then finds no push.
#[allow(clippy::type_complexity)]
pub fn clusters_seen(
    state: &HeapState,
    shapes: &[ObjectShape],
    perception: Perception,
    seed: u64,
) -> Result<(Vec<TruthCluster>, Vec<Vec<(u32, usize)>>), SimError> {
    match perceive_with_objects(state, shapes, perception, seed) {
        Ok(c) => Ok(c),
        Err(SimError::Plan(_)) => Ok((Vec::new(), Vec::new())),
        Err(e) => Err(e),
    }
}

/// One heap of a run: sampled, perceived and every policy checked. Returns the line and the
/// heap with its checked pushes (for the broken cases' files).
pub fn check_heap(
    lib: &Library,
    config: &ValidateConfig,
    heap_index: usize,
) -> Result<(HeapChecks, HeapState, Vec<CheckedPush>), SimError> {
    let seed = heap_seed(config.settings.seed, heap_index);
    let heap = sample_heap(lib, &config.heap, seed)?;
    let (clusters, cluster_objects) =
        clusters_seen(&heap.state, &heap.shapes, config.settings.perception, seed)?;
    let baseline = seed_for(seed, Stream::Baseline, 0);
    let mut checked = check_pushes(
        &heap.state,
        &heap.shapes,
        &clusters,
        &cluster_objects,
        config,
        baseline,
    )?;
    if config.settings.perception == Perception::Scan {
        for c in &mut checked {
            c.check.scan_cause = ScanCause::of(&c.check, &cluster_objects);
        }
    }
    let line = HeapChecks {
        heap_index,
        seed,
        objects: heap.state.objects.len(),
        settled: heap.report.settled,
        clusters: clusters.len(),
        cluster_objects: match config.settings.perception {
            Perception::Scan => cluster_objects,
            Perception::Truth => Vec::new(),
        },
        pushes: checked.iter().map(|c| c.check.clone()).collect(),
    };
    Ok((line, heap.state, checked))
}

/// Runs the heaps of `shard` of the run `config` into `dir` with its journal (resumable with
/// `resume`), saving each broken push's files into `dir/broken`. Returns the shard's lines in
/// heap order.
pub fn run(
    lib: &Library,
    config: &ValidateConfig,
    shard: crate::journal::Shard,
    dir: &Path,
    resume: bool,
    progress: &(dyn Fn(&HeapChecks) + Sync),
) -> Result<Vec<HeapChecks>, SimError> {
    if config.settings.heaps == 0 {
        return Err(SimError::InvalidParameter(
            "validate needs at least one heap".into(),
        ));
    }
    let header = crate::journal::Header::new(config.settings.clone(), shard);
    let broken = dir.join("broken");
    crate::journal::run_units(
        dir,
        &header,
        resume,
        |i| {
            let (line, state, checked) = check_heap(lib, config, i)?;
            save_broken(&state, &checked, &broken)?;
            Ok(line)
        },
        progress,
    )?
    .read_all()
}

/// Saves each push of `checked` that broke a promise into `dir` as `heap-SEED.heap.json` and
/// `heap-SEED.POLICY.push.json` (the push file records what the push did): the material of
/// the regression corpus and of the worst-case pictures.
pub fn save_broken(state: &HeapState, checked: &[CheckedPush], dir: &Path) -> Result<(), SimError> {
    let broken: Vec<&PolicyRun> = checked
        .iter()
        .filter(|c| c.check.verdicts.as_ref().is_some_and(|v| !v.all_held()))
        .filter_map(|c| c.run.as_ref())
        .collect();
    if broken.is_empty() {
        return Ok(());
    }
    std::fs::create_dir_all(dir).map_err(crate::error::io_err(dir))?;
    let heap = dir.join(format!("heap-{}.heap.json", state.seed));
    crate::journal::publish(&heap, state.to_json()?.as_bytes())?;
    for run in broken {
        let path = dir.join(format!("heap-{}.{}.push.json", state.seed, run.push.policy));
        let text = serde_json::to_string_pretty(&run.push)
            .map_err(|e| SimError::Internal(format!("push file to JSON: {e}")))?;
        crate::journal::publish(&path, text.as_bytes())?;
    }
    Ok(())
}
