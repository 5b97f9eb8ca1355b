//! A validation run's report: per policy and promise, how many pushes the promise was made
//! for, held and broke, the share of pushes that kept every promise, and the worst broken
//! cases (largest shortfall per promise), rendered before and after with the contact marked.
//! Built from the heap lines alone, sorted by heap index, so a resumed or sharded run gives
//! the same bytes.
//!
//! By concern: this file the tallies and [`analyse`]; `scan.rs` the scan causes and merges;
//! `markdown.rs` the Markdown; `worst.rs` the worst cases' pictures.

mod markdown;
mod scan;
mod worst;

pub use super::promise::MERGED_SHARE;
pub use markdown::report_markdown;
pub use scan::{CauseTally, MergeTally, ScanCause};
pub use worst::{render_worst, worst_picture_name};

use serde::{Deserialize, Serialize};

use super::promise::{Promise, Verdict};
use super::run::{HeapChecks, ValidateSettings};

/// Worst cases kept per promise.
pub const WORST_PER_PROMISE: usize = 3;

/// One promise's counts over a set of pushes.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PromiseTally {
    /// The promise's name.
    pub promise: String,
    /// Pushes the promise was made for.
    pub made: usize,
    /// ... of which it held.
    pub held: usize,
    /// ... and broke.
    pub broken: usize,
    /// `held / made` (1 when it was made for none).
    pub held_rate: f64,
}

/// One policy's counts.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PolicyTally {
    /// Policy name (`all` for every policy together).
    pub policy: String,
    /// Pushes planned, executed and checked.
    pub pushes: usize,
    /// Heaps on which the planner found no push.
    pub no_push: usize,
    /// Pushes that kept every promise made for them.
    pub kept_all: usize,
    /// `kept_all / pushes` (1 for no pushes).
    pub kept_all_rate: f64,
    /// Per promise, in [`Promise::ALL`] order.
    pub promises: Vec<PromiseTally>,
}

/// A broken promise among the worst of its kind.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WorstCase {
    /// The promise.
    pub promise: String,
    /// Heap index and seed.
    pub heap_index: usize,
    /// The heap's seed (its files are `broken/heap-SEED.*`).
    pub seed: u64,
    /// Policy name.
    pub policy: String,
    /// Metres by which it was missed.
    pub shortfall: f32,
    /// The measurement in words.
    pub detail: String,
    /// Fingertips at the breaking contact, if a contact broke it.
    pub at: Option<[f32; 3]>,
}

/// The report of one run (or the merged shards of one).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ValidateReport {
    /// The run's settings.
    pub settings: ValidateSettings,
    /// Heaps checked.
    pub heaps: usize,
    /// ... of which settled after the drop.
    pub heaps_settled: usize,
    /// Every policy together.
    pub total: PolicyTally,
    /// One per policy, in `budge::Policy::ALL` order.
    pub policies: Vec<PolicyTally>,
    /// Up to [`WORST_PER_PROMISE`] per promise, largest shortfall first.
    pub worst: Vec<WorstCase>,
    /// With scan perception, the pushes that broke a promise counted by cause, in
    /// [`ScanCause::ALL`] order; empty on ground truth.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub scan_causes: Vec<CauseTally>,
    /// With scan perception, how often the segmentation merged objects into one cluster and
    /// how the pushes planned on merged clusters fared; `None` on ground truth.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub merges: Option<MergeTally>,
}

/// `n / d`, 1 when `d` is 0.
pub(super) fn rate(n: usize, d: usize) -> f64 {
    if d == 0 {
        1.0
    } else {
        #[allow(clippy::cast_precision_loss)]
        let r = n as f64 / d as f64;
        r
    }
}

fn tally<'a>(name: &str, lines: &[HeapChecks], keep: impl Fn(&str) -> bool + 'a) -> PolicyTally {
    let mut t = PolicyTally {
        policy: name.into(),
        promises: Promise::ALL
            .iter()
            .map(|p| PromiseTally {
                promise: p.name().into(),
                ..PromiseTally::default()
            })
            .collect(),
        ..PolicyTally::default()
    };
    for check in lines
        .iter()
        .flat_map(|l| &l.pushes)
        .filter(|c| keep(&c.policy))
    {
        let Some(v) = &check.verdicts else {
            t.no_push += 1;
            continue;
        };
        t.pushes += 1;
        if v.all_held() {
            t.kept_all += 1;
        }
        for (p, pt) in Promise::ALL.iter().zip(&mut t.promises) {
            match v.get(*p) {
                Verdict::Held => {
                    pt.made += 1;
                    pt.held += 1;
                }
                Verdict::Broken { .. } => {
                    pt.made += 1;
                    pt.broken += 1;
                }
                Verdict::NotPromised => {}
            }
        }
    }
    t.kept_all_rate = rate(t.kept_all, t.pushes);
    for pt in &mut t.promises {
        pt.held_rate = rate(pt.held, pt.made);
    }
    t
}

/// The report of `lines` (any order) of a run with `settings`.
pub fn analyse(settings: ValidateSettings, lines: &[HeapChecks]) -> ValidateReport {
    let mut lines = lines.to_vec();
    lines.sort_by_key(|l| l.heap_index);
    let total = tally("all", &lines, |_| true);
    let policies = budge::Policy::ALL
        .iter()
        .map(|p| tally(p.name(), &lines, |n| n == p.name()))
        .collect();
    let mut worst = Vec::new();
    for promise in Promise::ALL {
        let mut cases: Vec<WorstCase> = lines
            .iter()
            .flat_map(|l| l.pushes.iter().map(move |c| (l, c)))
            .filter_map(|(l, c)| match c.verdicts.as_ref()?.get(promise) {
                Verdict::Broken {
                    shortfall,
                    detail,
                    at,
                    ..
                } => Some(WorstCase {
                    promise: promise.name().into(),
                    heap_index: l.heap_index,
                    seed: l.seed,
                    policy: c.policy.clone(),
                    shortfall: *shortfall,
                    detail: detail.clone(),
                    at: *at,
                }),
                _ => None,
            })
            .collect();
        // Largest shortfall first; ties in heap then policy order (the lines are sorted).
        cases.sort_by(|a, b| b.shortfall.total_cmp(&a.shortfall));
        worst.extend(cases.into_iter().take(WORST_PER_PROMISE));
    }
    ValidateReport {
        settings,
        heaps: lines.len(),
        heaps_settled: lines.iter().filter(|l| l.settled).count(),
        total,
        policies,
        worst,
        scan_causes: scan::scan_causes(&lines),
        merges: scan::merges(&lines),
    }
}
