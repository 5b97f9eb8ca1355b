//! Analysis of the study (§VI): improvable heaps, counts, distributions and per-metric
//! statistics, gathered in the report that `report.json` holds.
//!
//! A heap is *improvable* when at least one policy, the baseline included, raised Q*_o
//! (ΔQ*_o > 0); the others are rejected, as in the paper. Statistics run on the improvable
//! heaps only, with the quasi-random baseline as policy 0 and the other policies in
//! `budge::Policy::ALL` order after it. A statistic that cannot be computed (too few heaps)
//! is reported with the reason instead of failing the run.

use alloc::collections::BTreeSet;

use serde::{Deserialize, Serialize};

use super::dataset::RecordReason;
use super::journal::HeapSummary;
use super::rollout::{Perception, PolicyRecord, ProximityModel};
use super::stats::{
    paired_against_baseline, repeated_measures_anova, robust_fixed_effects, summaries, Anova,
    Observation, PairedComparison, Regression, Summary,
};
use super::Qualities;

/// Name written in `report.json`.
pub const REPORT_FORMAT: &str = "budge-sim-study-report";
/// Version of the report layout.
pub const REPORT_FORMAT_VERSION: u32 = 3;

/// The four §IV metrics, in the order of the report.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// ΔD, mean object separation gain (§IV-A).
    SeparationGain,
    /// ΔQ*_o, overall grasp quality gain (§IV-D).
    OverallGain,
    /// ΔQ*_j, parallel-jaw grasp quality gain (§IV-B).
    JawGain,
    /// ΔQ*_s, suction grasp quality gain (§IV-C).
    SuctionGain,
}

impl Metric {
    /// All four, in report order.
    pub const ALL: [Metric; 4] = [
        Metric::SeparationGain,
        Metric::OverallGain,
        Metric::JawGain,
        Metric::SuctionGain,
    ];

    /// The metric's symbol in tables and charts.
    pub fn label(self) -> &'static str {
        match self {
            Self::SeparationGain => "ΔD",
            Self::OverallGain => "ΔQ*_o",
            Self::JawGain => "ΔQ*_j",
            Self::SuctionGain => "ΔQ*_s",
        }
    }

    /// The metric's value in a record.
    pub fn value(self, r: &RecordStats) -> f64 {
        match self {
            Self::SeparationGain => r.separation_gain,
            Self::OverallGain => r.gain.overall,
            Self::JawGain => r.gain.jaw,
            Self::SuctionGain => r.gain.suction,
        }
    }
}

/// The numbers of one rollout record the analysis uses: what a study keeps per heap and
/// policy while the records themselves stream from the journal to `records.csv`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecordStats {
    /// Index of the heap in the study.
    pub heap_index: usize,
    /// The heap's seed.
    pub heap_seed: u64,
    /// Index of the policy in `budge::Policy::ALL` (0 = quasi-random baseline).
    pub policy_index: usize,
    /// Whether the planner found a push (and it was executed).
    pub pushed: bool,
    /// Objects that left the bin during the push.
    pub escaped: usize,
    /// Objects that sank below the floor.
    pub sunk: usize,
    /// The pusher's path crossed a wall.
    pub pusher_crossed_wall: bool,
    /// The heap came to rest after the push.
    pub settled: bool,
    /// Objects before the push.
    pub objects_before: usize,
    /// ΔD.
    pub separation_gain: f64,
    /// Q*_o before (mean over the measurement seeds).
    pub quality_before: f64,
    /// ΔQ*_j, ΔQ*_s, ΔQ*_o.
    pub gain: Qualities,
}

impl RecordStats {
    /// The numbers of `r`.
    pub fn of(r: &PolicyRecord) -> Self {
        Self {
            heap_index: r.heap_index,
            heap_seed: r.heap_seed,
            policy_index: r.policy_index,
            pushed: r.pushed,
            escaped: r.escaped.len(),
            sunk: r.sunk.len(),
            pusher_crossed_wall: r.pusher_crossed_wall,
            settled: r.settled,
            objects_before: r.objects_before,
            separation_gain: r.separation_gain,
            quality_before: r.quality_before.overall,
            gain: r.gain,
        }
    }
}

/// The arguments a study ran with (everything that decides its numbers).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StudySettings {
    /// Study seed.
    pub seed: u64,
    /// Heaps sampled.
    pub heaps: usize,
    /// `procedural` or `library`.
    pub objects: String,
    /// What the planner saw.
    pub perception: Perception,
    /// Q*_o threshold of Algorithm 1.
    pub threshold: f64,
    /// Consecutive failed grasps after which a heap is recorded.
    pub max_failures: usize,
    /// Independent oracle seeds averaged to measure each state before and after a push.
    pub oracle_repeats: usize,
    /// The planner's distance model (journals written before it was an option used the
    /// footprint model).
    #[serde(default)]
    pub proximity: ProximityModel,
}

/// One policy's counts over the recorded heaps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolicyCounts {
    /// Policy name.
    pub policy: String,
    /// Heaps on which it found and executed a push.
    pub pushes: usize,
    /// Heaps on which it found no push.
    pub no_push: usize,
    /// Objects that left the bin during its pushes.
    pub escaped: usize,
    /// Objects that sank below the floor during its pushes.
    pub sunk: usize,
    /// Pushes whose pusher path crossed a wall.
    pub crossed_wall: usize,
    /// Pushes after which the heap was still moving at the step cap.
    pub unsettled: usize,
    /// Pushes with ΔQ*_o > 0 (all recorded heaps).
    pub improved: usize,
}

/// Counts of the whole study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Counts {
    /// Heaps sampled (Algorithm 1 runs).
    pub heaps_sampled: usize,
    /// Heaps grasped empty (never recorded).
    pub cleared: usize,
    /// Heaps recorded in the dataset.
    pub recorded: usize,
    /// ... because Q*_o was at or below the threshold.
    pub recorded_low_quality: usize,
    /// ... because `max_failures` grasps in a row failed.
    pub recorded_consecutive_failures: usize,
    /// Recorded heaps where some policy had ΔQ*_o > 0.
    pub improvable: usize,
    /// Recorded heaps where none did.
    pub rejected: usize,
    /// Grasps executed by Algorithm 1 over all heaps.
    pub grasp_attempts: usize,
    /// ... of which succeeded.
    pub grasp_successes: usize,
    /// Objects lost (escaped or sunk) while heaps were dropped.
    pub objects_lost_in_drop: usize,
    /// Recorded heaps by the number of objects left (index = objects, 0..=10 and more).
    pub recorded_by_objects: Vec<usize>,
    /// Per policy, in `Policy::ALL` order.
    pub policies: Vec<PolicyCounts>,
}

/// Five-number-ish summary of a sample of qualities.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Distribution {
    /// Sample size.
    pub n: usize,
    /// Mean (0 for an empty sample).
    pub mean: f64,
    /// Smallest, lower quartile, median, upper quartile, largest (nearest-rank; 0 when empty).
    pub quantiles: [f64; 5],
}

impl Distribution {
    /// The summary of `values`.
    pub fn of(values: &[f64]) -> Self {
        let mut v: Vec<f64> = values.to_vec();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let at = |q: f64| {
            if n == 0 {
                return 0.0;
            }
            #[allow(
                clippy::cast_possible_truncation,
                clippy::cast_sign_loss,
                clippy::cast_precision_loss
            )]
            let i = ((q * (n - 1) as f64).round() as usize).min(n - 1);
            v[i]
        };
        let mean = if n == 0 {
            0.0
        } else {
            v.iter().sum::<f64>() / n as f64
        };
        Self {
            n,
            mean,
            quantiles: [at(0.0), at(0.25), at(0.5), at(0.75), at(1.0)],
        }
    }
}

/// The statistics of one metric on the improvable heaps; each is either a value or the reason
/// it could not be computed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MetricReport {
    /// Which metric.
    pub metric: Metric,
    /// Its symbol.
    pub label: String,
    /// Mean and SEM per policy (policy 0 = baseline).
    pub summaries: Option<Vec<Summary>>,
    /// Why the summaries are missing.
    pub summaries_error: Option<String>,
    /// One-way repeated-measures ANOVA over heaps.
    pub anova: Option<Anova>,
    /// Why the ANOVA is missing.
    pub anova_error: Option<String>,
    /// Huber regression with heap fixed effects, baseline as reference.
    pub regression: Option<Regression>,
    /// Why the regression is missing.
    pub regression_error: Option<String>,
    /// Each policy minus the baseline, paired by heap: 95 % CI, p, minimum detectable
    /// difference.
    pub comparisons: Option<Vec<PairedComparison>>,
    /// Why the comparisons are missing.
    pub comparisons_error: Option<String>,
}

/// Heap sizes the report splits the improvable heaps by (objects in the bin before the push,
/// inclusive bounds): boundary shear cannot act on one object.
pub const SIZE_GROUPS: [[usize; 2]; 3] = [[1, 1], [2, 3], [4, usize::MAX]];

/// The improvable heaps of one size group and their ΔQ*_o and ΔD statistics.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SizeGroup {
    /// Fewest objects in the group.
    pub min_objects: usize,
    /// Most objects (`usize::MAX`: no upper bound).
    pub max_objects: usize,
    /// Improvable heaps in the group.
    pub heaps: usize,
    /// ΔQ*_o and ΔD on these heaps.
    pub metrics: Vec<MetricReport>,
}

impl SizeGroup {
    /// "1 object", "2–3 objects", "≥ 4 objects".
    pub fn label(&self) -> String {
        match (self.min_objects, self.max_objects) {
            (1, 1) => "1 object".into(),
            (a, usize::MAX) => format!("≥ {a} objects"),
            (a, b) if a == b => format!("{a} objects"),
            (a, b) => format!("{a}–{b} objects"),
        }
    }
}

/// Which shards of a study a partial analysis covers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Coverage {
    /// Shard indices analysed (each complete).
    pub shards: Vec<usize>,
    /// Shards of the split.
    pub shard_count: usize,
    /// Heaps those shards hold.
    pub heaps: usize,
}

/// Everything `report.json` holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StudyReport {
    /// Always [`REPORT_FORMAT`].
    pub format: String,
    /// Always [`REPORT_FORMAT_VERSION`].
    pub version: u32,
    /// The arguments.
    pub settings: StudySettings,
    /// Policy names, index = policy in the statistics (0 = baseline).
    pub policies: Vec<String>,
    /// The counts.
    pub counts: Counts,
    /// Q*_o of every freshly dropped heap (Algorithm 1's step 0).
    pub initial_quality: Distribution,
    /// Q*_o of the recorded heaps before pushing, with the seed that recorded them (biased
    /// low: that seed selected them for scoring at or below the threshold).
    pub recorded_quality: Distribution,
    /// Q*_o of the same heaps before pushing with the independent measurement seeds, which
    /// every gain starts from.
    pub measured_quality: Distribution,
    /// Mean of `measured_quality` minus mean of `recorded_quality`: the regression to the mean
    /// a gain would have credited to every push had it re-used the recording seed.
    pub selection_bias: f64,
    /// Seeds of the improvable heaps, in study order.
    pub improvable_heaps: Vec<u64>,
    /// Per metric, on the improvable heaps.
    pub metrics: Vec<MetricReport>,
    /// ΔQ*_o and ΔD on the improvable heaps of each of [`SIZE_GROUPS`].
    pub by_size: Vec<SizeGroup>,
    /// Set when only some shards were analysed (`study analyse --partial`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub partial: Option<Coverage>,
}

/// Seeds of the heaps on which at least one policy (the baseline included) had ΔQ*_o > 0, in
/// the order they first appear in `records` (heap order for a study's records).
pub fn improvable_heaps(records: &[RecordStats]) -> Vec<u64> {
    let mut seen = BTreeSet::new();
    let mut out = Vec::new();
    for r in records {
        if r.gain.overall > 0.0 && seen.insert(r.heap_seed) {
            out.push(r.heap_seed);
        }
    }
    out
}

/// The observations of `metric` on the heaps in `heaps` (policy = index in `Policy::ALL`).
pub fn observations(records: &[RecordStats], heaps: &[u64], metric: Metric) -> Vec<Observation> {
    let heaps: BTreeSet<u64> = heaps.iter().copied().collect();
    records
        .iter()
        .filter(|r| heaps.contains(&r.heap_seed))
        .map(|r| Observation {
            heap: r.heap_seed,
            policy: r.policy_index,
            value: metric.value(r),
        })
        .collect()
}

fn split<T, E: core::fmt::Display>(r: Result<T, E>) -> (Option<T>, Option<String>) {
    match r {
        Ok(v) => (Some(v), None),
        Err(e) => (None, Some(e.to_string())),
    }
}

/// The statistics of one metric on `heaps`.
pub fn metric_report(records: &[RecordStats], heaps: &[u64], metric: Metric) -> MetricReport {
    let k = budge::Policy::ALL.len();
    let obs = observations(records, heaps, metric);
    let (summaries, summaries_error) = split(summaries(&obs, k));
    let (anova, anova_error) = split(repeated_measures_anova(&obs, k));
    let (regression, regression_error) = split(robust_fixed_effects(&obs, k));
    let (comparisons, comparisons_error) = split(paired_against_baseline(&obs, k));
    MetricReport {
        metric,
        label: metric.label().into(),
        summaries,
        summaries_error,
        anova,
        anova_error,
        regression,
        regression_error,
        comparisons,
        comparisons_error,
    }
}

/// The improvable heaps split by [`SIZE_GROUPS`] (objects before the push), with ΔQ*_o and ΔD.
pub fn size_groups(records: &[RecordStats], improvable: &[u64]) -> Vec<SizeGroup> {
    let objects: alloc::collections::BTreeMap<u64, usize> = records
        .iter()
        .filter(|r| r.policy_index == 0)
        .map(|r| (r.heap_seed, r.objects_before))
        .collect();
    SIZE_GROUPS
        .iter()
        .map(|&[lo, hi]| {
            let heaps: Vec<u64> = improvable
                .iter()
                .copied()
                .filter(|h| objects.get(h).is_some_and(|n| (lo..=hi).contains(n)))
                .collect();
            SizeGroup {
                min_objects: lo,
                max_objects: hi,
                heaps: heaps.len(),
                metrics: [Metric::OverallGain, Metric::SeparationGain]
                    .iter()
                    .map(|m| metric_report(records, &heaps, *m))
                    .collect(),
            }
        })
        .collect()
}

/// Counts, distributions and statistics of a study from its Algorithm 1 runs and rollout
/// records (both in heap order).
pub fn analyse(
    settings: StudySettings,
    heaps: &[HeapSummary],
    records: &[RecordStats],
) -> StudyReport {
    let entries: Vec<_> = heaps.iter().filter_map(|h| h.recorded.as_ref()).collect();
    let improvable = improvable_heaps(records);
    let mut recorded_by_objects = vec![0usize; 11];
    for e in &entries {
        let i = e.objects.min(10);
        recorded_by_objects[i] += 1;
    }
    let policies: Vec<PolicyCounts> = budge::Policy::ALL
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mine: Vec<&RecordStats> = records.iter().filter(|r| r.policy_index == i).collect();
            PolicyCounts {
                policy: p.name().into(),
                pushes: mine.iter().filter(|r| r.pushed).count(),
                no_push: mine.iter().filter(|r| !r.pushed).count(),
                escaped: mine.iter().map(|r| r.escaped).sum(),
                sunk: mine.iter().map(|r| r.sunk).sum(),
                crossed_wall: mine.iter().filter(|r| r.pusher_crossed_wall).count(),
                unsettled: mine.iter().filter(|r| !r.settled).count(),
                improved: mine.iter().filter(|r| r.gain.overall > 0.0).count(),
            }
        })
        .collect();
    let counts = Counts {
        heaps_sampled: heaps.len(),
        cleared: heaps.len() - entries.len(),
        recorded: entries.len(),
        recorded_low_quality: entries
            .iter()
            .filter(|e| e.reason == RecordReason::LowQuality)
            .count(),
        recorded_consecutive_failures: entries
            .iter()
            .filter(|e| e.reason == RecordReason::ConsecutiveFailures)
            .count(),
        improvable: improvable.len(),
        rejected: entries.len().saturating_sub(improvable.len()),
        grasp_attempts: heaps.iter().map(|h| h.grasp_attempts).sum(),
        grasp_successes: heaps.iter().map(|h| h.grasp_successes).sum(),
        objects_lost_in_drop: heaps.iter().map(|h| h.start.lost_in_drop).sum(),
        recorded_by_objects,
        policies,
    };
    let initial: Vec<f64> = heaps
        .iter()
        .filter_map(|h| h.start.initial_quality.map(|q| q.overall))
        .collect();
    let before: Vec<f64> = entries.iter().map(|e| e.quality.overall).collect();
    // Every policy's record of a heap holds the same before-quality; take the baseline's.
    let measured: Vec<f64> = records
        .iter()
        .filter(|r| r.policy_index == 0)
        .map(|r| r.quality_before)
        .collect();
    let (recorded_quality, measured_quality) =
        (Distribution::of(&before), Distribution::of(&measured));
    let selection_bias = measured_quality.mean - recorded_quality.mean;
    StudyReport {
        format: REPORT_FORMAT.into(),
        version: REPORT_FORMAT_VERSION,
        settings,
        policies: budge::Policy::ALL
            .iter()
            .map(|p| p.name().to_string())
            .collect(),
        counts,
        initial_quality: Distribution::of(&initial),
        recorded_quality,
        measured_quality,
        selection_bias,
        metrics: Metric::ALL
            .iter()
            .map(|m| metric_report(records, &improvable, *m))
            .collect(),
        by_size: size_groups(records, &improvable),
        improvable_heaps: improvable,
        partial: None,
    }
}
