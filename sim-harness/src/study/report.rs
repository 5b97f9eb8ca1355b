//! What the study's `report.json` holds: the counts, the quality distributions, each
//! metric's statistics (overall and by heap size) and, for a partial analysis, the shards it
//! covers. [`super::analysis`] computes it.

use serde::{Deserialize, Serialize};

use super::analysis::{Metric, StudySettings};
use super::stats::{Anova, PairedComparison, Regression, Summary};

/// Name written in `report.json`.
pub const REPORT_FORMAT: &str = "budge-sim-study-report";
/// Version of the report layout.
pub const REPORT_FORMAT_VERSION: u32 = 3;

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
