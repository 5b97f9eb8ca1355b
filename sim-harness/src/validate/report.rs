//! A validation run's report: per policy and promise, how many pushes the promise was made
//! for, held and broke, the share of pushes that kept every promise, and the worst broken
//! cases (largest shortfall per promise), rendered before and after with the contact marked.
//! Built from the heap lines alone, sorted by heap index, so a resumed or sharded run gives
//! the same bytes.

use core::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::promise::{cluster_members, Promise, Verdict};
use super::run::{HeapChecks, PushCheck, ValidateSettings};
use crate::episode::PushFile;
use crate::error::SimError;
use crate::heap::build_shapes;
use crate::objects::Library;
use crate::picture::{render_pair_marked, Arrow, ContactMark};
use crate::push::{execute_push, PushParams, Segment};
use crate::state::HeapState;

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

/// The segmentation's merges over a scan run: clusters showing more than one object (each
/// with at least [`MERGED_SHARE`] of its points), and the pushes planned on them, which are
/// judged against every object of their cluster.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MergeTally {
    /// Clusters over every heap.
    pub clusters: usize,
    /// ... of which merged.
    pub merged: usize,
    /// `merged / clusters`.
    pub merge_rate: f64,
    /// Pushes planned on a merged cluster.
    pub pushes: usize,
    /// ... of which kept every promise.
    pub kept_all: usize,
}

fn merges(lines: &[HeapChecks]) -> Option<MergeTally> {
    if lines.iter().all(|l| l.cluster_objects.is_empty()) {
        return None;
    }
    let merged = |c: &[(u32, usize)]| cluster_members(c).len() > 1;
    let mut t = MergeTally::default();
    for l in lines {
        t.clusters += l.cluster_objects.len();
        t.merged += l.cluster_objects.iter().filter(|c| merged(c)).count();
        for p in &l.pushes {
            let on_merged = p
                .target_cluster
                .and_then(|i| l.cluster_objects.get(i))
                .is_some_and(|c| merged(c));
            if let (true, Some(v)) = (on_merged, &p.verdicts) {
                t.pushes += 1;
                t.kept_all += usize::from(v.all_held());
            }
        }
    }
    t.merge_rate = rate(t.merged, t.clusters);
    Some(t)
}

/// Why a push planned on a scan broke a promise, as far as the scan's labels tell. Each broken
/// push gets one cause: the first that applies, in [`ScanCause::ALL`] order, looking at the
/// object whose contact broke it (lowered onto, or met before the target), if any.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScanCause {
    /// The pushed cluster shows no object (its points all lie on the bin).
    NoObject,
    /// The object touched has no point in any cluster: hidden from the camera (under
    /// another, or an overhang), or its cluster too small to keep.
    HiddenObject,
    /// The object touched holds at least [`MERGED_SHARE`] of the pushed cluster's points, or
    /// (with no object touched) a second object does: two objects planned as one.
    MergedCluster,
    /// The object touched (the target itself, or a neighbour seen in a cluster) was met
    /// where no footprint had it: a thin part lost in segmentation, a partial view.
    PartLost,
    /// No object broke it and the pushed cluster is one object's: the target's own motion or
    /// contact, as on ground truth.
    AsOnTruth,
}

pub use super::promise::MERGED_SHARE;

impl ScanCause {
    /// Every cause, in the order they are tried.
    pub const ALL: [Self; 5] = [
        Self::NoObject,
        Self::HiddenObject,
        Self::MergedCluster,
        Self::PartLost,
        Self::AsOnTruth,
    ];

    /// The name used in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::NoObject => "cluster on no object",
            Self::HiddenObject => "hidden object",
            Self::MergedCluster => "merged cluster",
            Self::PartLost => "part lost from a footprint",
            Self::AsOnTruth => "as on ground truth",
        }
    }

    /// The cause of `check`'s broken promises, on a heap whose clusters show `objects`.
    pub fn of(check: &PushCheck, objects: &[Vec<(u32, usize)>]) -> Option<Self> {
        let v = check.verdicts.as_ref()?;
        if v.all_held() {
            return None;
        }
        let target = check.target_id?;
        if target == u32::MAX {
            return Some(Self::NoObject);
        }
        let touched = Promise::ALL.iter().find_map(|p| match v.get(*p) {
            Verdict::Broken { object, .. } => *object,
            _ => None,
        });
        let pushed: Vec<&Vec<(u32, usize)>> = objects
            .iter()
            .filter(|c| c.first().is_some_and(|&(id, _)| id == target))
            .collect();
        // Whether `id` holds at least MERGED_SHARE of a pushed cluster's points (a few points
        // of a neighbour at a cluster's edge are labelling, not merging).
        let merged_in = |id: Option<u32>| {
            pushed.iter().any(|c| {
                let total: usize = c.iter().map(|&(_, n)| n).sum();
                c.iter()
                    .skip(1)
                    .any(|&(o, n)| id.is_none_or(|id| id == o) && rate(n, total) >= MERGED_SHARE)
            })
        };
        Some(match touched {
            Some(j) if !objects.iter().any(|c| c.iter().any(|&(o, _)| o == j)) => {
                Self::HiddenObject
            }
            Some(j) if j != target && merged_in(Some(j)) => Self::MergedCluster,
            Some(_) => Self::PartLost,
            None if merged_in(None) => Self::MergedCluster,
            None => Self::AsOnTruth,
        })
    }
}

/// Broken pushes of one cause.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CauseTally {
    /// The cause's name.
    pub cause: String,
    /// Pushes that broke a promise for it.
    pub pushes: usize,
}

fn scan_causes(lines: &[HeapChecks]) -> Vec<CauseTally> {
    if lines.iter().all(|l| l.cluster_objects.is_empty()) {
        return Vec::new();
    }
    ScanCause::ALL
        .iter()
        .map(|&cause| CauseTally {
            cause: cause.name().into(),
            pushes: lines
                .iter()
                .flat_map(|l| {
                    l.pushes
                        .iter()
                        .filter(|c| ScanCause::of(c, &l.cluster_objects) == Some(cause))
                })
                .count(),
        })
        .collect()
}

fn rate(n: usize, d: usize) -> f64 {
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
        scan_causes: scan_causes(&lines),
        merges: merges(&lines),
    }
}

fn pct(r: f64) -> String {
    format!("{:.2} %", 100.0 * r)
}

/// The report as Markdown: the settings, one table row per policy with each promise's held
/// rate, and the worst cases with their measurements.
pub fn report_markdown(r: &ValidateReport) -> String {
    let s = &r.settings;
    let mut m = String::new();
    let unfinished = if r.heaps < s.heaps {
        format!(" of {} (an unfinished run)", s.heaps)
    } else {
        String::new()
    };
    let _ = writeln!(
        m,
        "# budge-sim validate: {} heaps{unfinished}, seed {}, {:?} perception, {}\n",
        r.heaps, s.seed, s.perception, s.objects
    );
    let _ = writeln!(
        m,
        "{} of {} heaps settled after the drop. A push keeps a promise as `budge::clearance` \
         states it; the quasi-random baseline is not promised its first contact.\n",
        r.heaps_settled, r.heaps
    );
    let _ = write!(m, "| policy | pushes | no push | kept every promise |");
    for p in Promise::ALL {
        let _ = write!(m, " {} |", p.name());
    }
    let _ = writeln!(m);
    let _ = writeln!(m, "|---|---|---|---|---|---|---|---|");
    for t in r.policies.iter().chain(core::iter::once(&r.total)) {
        let _ = write!(
            m,
            "| {} | {} | {} | {} ({}) |",
            t.policy,
            t.pushes,
            t.no_push,
            pct(t.kept_all_rate),
            t.kept_all
        );
        for pt in &t.promises {
            if pt.made == 0 {
                let _ = write!(m, " not promised |");
            } else {
                let _ = write!(m, " {} ({} broken) |", pct(pt.held_rate), pt.broken);
            }
        }
        let _ = writeln!(m);
    }
    if !r.scan_causes.is_empty() {
        let _ = writeln!(
            m,
            "\n## Causes of the broken pushes (scan)\n\nBy the render's labels: the first that \
             applies, for the object whose contact broke the promise, if any.\n"
        );
        let _ = writeln!(m, "| cause | pushes |\n|---|---|");
        for c in &r.scan_causes {
            let _ = writeln!(m, "| {} | {} |", c.cause, c.pushes);
        }
    }
    if let Some(t) = &r.merges {
        let _ = writeln!(
            m,
            "\n## Merged clusters (scan)\n\nThe segmentation merged {} of {} clusters ({}): \
             each shows more than one object with at least {} % of its points. {} pushes were \
             planned on a merged cluster, judged against every object in it (the first \
             contact with any is the target's; the travel is that of the object met first); \
             {} of them kept every promise.",
            t.merged,
            t.clusters,
            pct(t.merge_rate),
            100.0 * MERGED_SHARE,
            t.pushes,
            t.kept_all
        );
    }
    let _ = writeln!(m, "\n## Worst cases\n");
    if r.worst.is_empty() {
        let _ = writeln!(m, "No promise was broken.");
    }
    for w in &r.worst {
        let _ = writeln!(
            m,
            "- {}: heap {} (seed {}), {}: {} ([picture](worst/{}))",
            w.promise,
            w.heap_index,
            w.seed,
            w.policy,
            w.detail,
            worst_picture_name(w)
        );
    }
    m
}

/// File name of a worst case's picture inside `worst/`.
pub fn worst_picture_name(w: &WorstCase) -> String {
    format!("{}-heap-{}-{}.png", w.promise, w.seed, w.policy)
}

/// Renders each worst case of `report` into `out/worst/`, before and after with the contact
/// marked, from the broken cases' files in the `broken/` folder of one of `dirs` (the push is
/// executed again from the saved heap: same state, same bits). Returns the pictures written.
pub fn render_worst(
    report: &ValidateReport,
    dirs: &[PathBuf],
    assets: Option<&Path>,
    out: &Path,
) -> Result<Vec<PathBuf>, SimError> {
    let target = out.join("worst");
    let mut written = Vec::new();
    for w in &report.worst {
        let find = |name: &str| {
            dirs.iter()
                .map(|d| d.join("broken").join(name))
                .find(|p| p.exists())
                .ok_or_else(|| {
                    SimError::InvalidParameter(format!(
                        "broken/{name} is in none of the run folders"
                    ))
                })
        };
        let heap = find(&format!("heap-{}.heap.json", w.seed))?;
        let push = find(&format!("heap-{}.{}.push.json", w.seed, w.policy))?;
        let state = HeapState::load(&heap)?;
        let push = PushFile::load(&push)?;
        let lib = Library::for_state(assets, &state)?;
        let shapes = build_shapes(&lib, &state)?;
        let seg = Segment {
            start: push.start,
            end: push.end,
        };
        let after = execute_push(
            &state,
            &shapes,
            seg,
            &budge::Pusher::default(),
            &PushParams::default(),
        )?;
        std::fs::create_dir_all(&target).map_err(crate::error::io_err(&target))?;
        let path = target.join(worst_picture_name(w));
        let mark = ContactMark {
            at: w.at,
            caption: format!("{} {}: {}", w.policy, w.promise, w.detail),
        };
        let arrow = Arrow {
            start: push.start,
            end: push.end,
        };
        render_pair_marked(&lib, &state, Some(arrow), &after.state, &mark, &path)?;
        written.push(path);
    }
    Ok(written)
}
