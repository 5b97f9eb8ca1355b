//! Metrics of an episodes run per arm, paired differences against grasp-only with 95 %
//! confidence intervals (episodes paired by heap seed) and a repeated-measures ANOVA across
//! arms (the study's [`crate::study::stats`]): the report `report.json` holds. Its texts,
//! `episodes.csv` and `report.md`, are in [`super::tables`].
//!
//! Heaps left empty by the drop have no episode to measure and are counted, not analysed.

use serde::{Deserialize, Serialize};

use super::{Episode, EpisodeSettings, HeapEpisodes, Rule, Stop};
use crate::study::stats::{ci95_half_width, mean_sem, repeated_measures_anova, Anova, Observation};

/// Name written in `report.json`.
pub const REPORT_FORMAT: &str = "budge-sim-episodes-report";
/// Version of the report layout.
pub const REPORT_FORMAT_VERSION: u32 = 2;

/// The per-episode metrics that get paired differences and the ANOVA.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// Objects lifted out of the bin.
    Picks,
    /// Picks per hour from the documented action durations.
    PicksPerHour,
    /// 1 if the bin was emptied, else 0 (VPG's completion).
    Cleared,
    /// Pushes executed.
    Pushes,
}

impl Metric {
    /// All, in report order.
    pub const ALL: [Metric; 4] = [
        Metric::Picks,
        Metric::PicksPerHour,
        Metric::Cleared,
        Metric::Pushes,
    ];

    /// The metric's name in tables.
    pub fn label(self) -> &'static str {
        match self {
            Self::Picks => "objects picked",
            Self::PicksPerHour => "picks per hour",
            Self::Cleared => "bin cleared",
            Self::Pushes => "pushes",
        }
    }

    /// The metric of one episode.
    pub fn value(self, e: &Episode, s: &EpisodeSettings) -> f64 {
        match self {
            Self::Picks => count(e.picks()),
            Self::PicksPerHour => picks_per_hour(e, s),
            Self::Cleared => f64::from(u8::from(e.stop == Stop::Cleared)),
            Self::Pushes => count(e.pushes()),
        }
    }
}

#[allow(clippy::cast_precision_loss)] // counts are far below 2^52
fn count(n: usize) -> f64 {
    n as f64
}

/// Picks per hour of one episode: picks × 3600 over the time its grasps and pushes take.
pub fn picks_per_hour(e: &Episode, s: &EpisodeSettings) -> f64 {
    let time = count(e.grasps()) * s.grasp_seconds + count(e.pushes()) * s.push_seconds;
    if time > 0.0 {
        count(e.picks()) * 3600.0 / time
    } else {
        0.0
    }
}

/// Mean with a 95 % confidence interval (Student's t; `None` bounds below two values).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// Values.
    pub n: usize,
    /// Sample mean.
    pub mean: f64,
    /// Lower 95 % bound.
    pub low: Option<f64>,
    /// Upper 95 % bound.
    pub high: Option<f64>,
}

impl Interval {
    /// The mean and t interval of `values` ([`mean_sem`], [`ci95_half_width`]).
    pub fn of(values: &[f64]) -> Self {
        let n = values.len();
        let (mean, sem) = mean_sem(values).unwrap_or((0.0, 0.0));
        let half = ci95_half_width(sem, n).ok();
        Self {
            n,
            mean,
            low: half.map(|h| mean - h),
            high: half.map(|h| mean + h),
        }
    }
}

/// One arm's metrics over its episodes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArmReport {
    /// `grasp-only` or `RULE/POLICY` (psi arms say they are an oracle upper bound).
    pub arm: String,
    /// The rule.
    pub rule: Rule,
    /// The push policy.
    pub policy: Option<String>,
    /// Whether the arm decides with the simulator as its model (not available to a robot).
    pub oracle_upper_bound: bool,
    /// Episodes.
    pub episodes: usize,
    /// Objects picked per episode.
    pub picks: Interval,
    /// Fraction of bins cleared.
    pub cleared: Interval,
    /// Picks over grasps attempted, all episodes pooled.
    pub pick_success_rate: f64,
    /// Actions over picks, all episodes pooled (VPG's action efficiency, inverted).
    pub actions_per_pick: Option<f64>,
    /// Pushes per episode.
    pub pushes: Interval,
    /// Picks per hour per episode.
    pub picks_per_hour: Interval,
    /// Mean cumulative picks after k actions (k = 0..), an ended episode carrying its total.
    pub cumulative_picks: Vec<Interval>,
}

/// One arm's paired difference against grasp-only on one metric.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairedDifference {
    /// The arm.
    pub arm: String,
    /// The metric.
    pub metric: Metric,
    /// Mean of (arm − grasp-only) over heaps, with its 95 % interval.
    pub difference: Interval,
}

/// The repeated-measures ANOVA of one metric across every arm, or why it was not computed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MetricTest {
    /// The metric.
    pub metric: Metric,
    /// The test.
    pub anova: Option<Anova>,
    /// Why there is none.
    pub not_computed: Option<String>,
}

/// Heap-size groups of the split report, by objects in the bin at the start (inclusive).
pub const SIZE_GROUPS: [[usize; 2]; 3] = [[1, 5], [6, 8], [9, usize::MAX]];

/// The paired differences against grasp-only on the heaps of one size group.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SizeGroup {
    /// Fewest objects at the start.
    pub min_objects: usize,
    /// Most objects at the start (`None`: no upper limit).
    pub max_objects: Option<usize>,
    /// Heaps in the group.
    pub heaps: usize,
    /// Per arm other than grasp-only and per metric, as in [`EpisodesReport::differences`].
    pub differences: Vec<PairedDifference>,
}

/// What `report.json` holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodesReport {
    /// Always [`REPORT_FORMAT`].
    pub format: String,
    /// Always [`REPORT_FORMAT_VERSION`].
    pub version: u32,
    /// The run's arguments.
    pub settings: EpisodeSettings,
    /// Heaps run.
    pub heaps: usize,
    /// Of those, left empty by the drop (not analysed).
    pub empty_heaps: usize,
    /// One per arm, in the settings' order.
    pub arms: Vec<ArmReport>,
    /// Per arm other than grasp-only and per metric.
    pub differences: Vec<PairedDifference>,
    /// Per metric.
    pub tests: Vec<MetricTest>,
    /// The paired differences split by objects at the start ([`SIZE_GROUPS`]).
    pub by_size: Vec<SizeGroup>,
}

/// Each arm's paired differences against grasp-only (arm 0) over `heaps`, per metric.
fn paired_differences(
    settings: &EpisodeSettings,
    heaps: &[&HeapEpisodes],
) -> Vec<PairedDifference> {
    let mut differences = Vec::new();
    for (a, arm) in settings.arms.iter().enumerate().skip(1) {
        for m in Metric::ALL {
            let d: Vec<f64> = heaps
                .iter()
                .map(|h| m.value(&h.episodes[a], settings) - m.value(&h.episodes[0], settings))
                .collect();
            differences.push(PairedDifference {
                arm: arm.label(),
                metric: m,
                difference: Interval::of(&d),
            });
        }
    }
    differences
}

/// The report of a run's heaps (sorted by heap index).
pub fn analyse(settings: &EpisodeSettings, heaps: &[HeapEpisodes]) -> EpisodesReport {
    let used: Vec<&HeapEpisodes> = heaps
        .iter()
        .filter(|h| h.objects > 0 && h.episodes.len() == settings.arms.len())
        .collect();
    let arm_episodes = |a: usize| used.iter().map(move |h| &h.episodes[a]);
    let mut arms = Vec::new();
    for (a, arm) in settings.arms.iter().enumerate() {
        let eps: Vec<&Episode> = arm_episodes(a).collect();
        let values = |m: Metric| eps.iter().map(|e| m.value(e, settings)).collect::<Vec<_>>();
        let picks: usize = eps.iter().map(|e| e.picks()).sum();
        let grasps: usize = eps.iter().map(|e| e.grasps()).sum();
        let actions: usize = eps.iter().map(|e| e.steps.len()).sum();
        let longest = eps.iter().map(|e| e.steps.len()).max().unwrap_or(0);
        let cumulative_picks = (0..=longest)
            .map(|k| {
                let v: Vec<f64> = eps
                    .iter()
                    .map(|e| {
                        count(
                            e.steps
                                .iter()
                                .take(k)
                                .filter(|s| s.action == super::Action::Grasp && s.success)
                                .count(),
                        )
                    })
                    .collect();
                Interval::of(&v)
            })
            .collect();
        arms.push(ArmReport {
            arm: arm.label(),
            rule: arm.rule,
            policy: arm.policy.clone(),
            oracle_upper_bound: arm.rule == Rule::Psi,
            episodes: eps.len(),
            picks: Interval::of(&values(Metric::Picks)),
            cleared: Interval::of(&values(Metric::Cleared)),
            pick_success_rate: if grasps > 0 {
                count(picks) / count(grasps)
            } else {
                0.0
            },
            actions_per_pick: (picks > 0).then(|| count(actions) / count(picks)),
            pushes: Interval::of(&values(Metric::Pushes)),
            picks_per_hour: Interval::of(&values(Metric::PicksPerHour)),
            cumulative_picks,
        });
    }
    let differences = paired_differences(settings, &used);
    let by_size = SIZE_GROUPS
        .iter()
        .map(|&[lo, hi]| {
            let group: Vec<&HeapEpisodes> = used
                .iter()
                .copied()
                .filter(|h| (lo..=hi).contains(&h.objects))
                .collect();
            SizeGroup {
                min_objects: lo,
                max_objects: (hi != usize::MAX).then_some(hi),
                heaps: group.len(),
                differences: paired_differences(settings, &group),
            }
        })
        .collect();
    let tests = Metric::ALL
        .into_iter()
        .map(|m| {
            let obs: Vec<Observation> = used
                .iter()
                .flat_map(|h| {
                    h.episodes
                        .iter()
                        .enumerate()
                        .map(move |(a, e)| Observation {
                            heap: h.heap_seed,
                            policy: a,
                            value: m.value(e, settings),
                        })
                })
                .collect();
            match repeated_measures_anova(&obs, settings.arms.len()) {
                Ok(anova) => MetricTest {
                    metric: m,
                    anova: Some(anova),
                    not_computed: None,
                },
                Err(e) => MetricTest {
                    metric: m,
                    anova: None,
                    not_computed: Some(e.to_string()),
                },
            }
        })
        .collect();
    EpisodesReport {
        format: REPORT_FORMAT.into(),
        version: REPORT_FORMAT_VERSION,
        settings: settings.clone(),
        heaps: heaps.len(),
        empty_heaps: heaps.len() - used.len(),
        arms,
        differences,
        tests,
        by_size,
    }
}
