//! Analysis of the study (§VI): improvable heaps, counts, distributions and per-metric
//! statistics, gathered in the report that `report.json` holds ([`super::report`]).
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
pub use super::report::{
    Counts, Coverage, Distribution, MetricReport, PolicyCounts, SizeGroup, StudyReport,
    REPORT_FORMAT, REPORT_FORMAT_VERSION, SIZE_GROUPS,
};
use super::rollout::{Perception, PolicyRecord, ProximityModel};
use super::stats::{
    paired_against_baseline, repeated_measures_anova, robust_fixed_effects, summaries, Observation,
};
use super::Qualities;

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
