//! With scan perception: why each broken push broke ([`ScanCause`], counted in
//! [`CauseTally`]) and how the segmentation's merged clusters fared ([`MergeTally`]).

use serde::{Deserialize, Serialize};

use super::rate;
use crate::validate::promise::{cluster_members, Promise, Verdict, MERGED_SHARE};
use crate::validate::run::{HeapChecks, PushCheck};

/// The segmentation's merges over a scan run: clusters showing more than one object (each
/// with at least [`MERGED_SHARE`] of its points), and the pushes planned on them, which are
/// judged against every object of their cluster; and its splits: objects that are the
/// majority object of more than one cluster.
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
    /// Objects that are the majority object of some cluster (per heap, summed).
    #[serde(default)]
    pub objects: usize,
    /// ... of which are the majority object of more than one: split by the segmentation
    /// (a partial view, an occluding neighbour, or a cut inside the object).
    #[serde(default)]
    pub split: usize,
    /// `split / objects`.
    #[serde(default)]
    pub split_rate: f64,
}

/// The merge counts of `lines`; `None` on ground truth (no line has cluster labels).
pub(super) fn merges(lines: &[HeapChecks]) -> Option<MergeTally> {
    if lines.iter().all(|l| l.cluster_objects.is_empty()) {
        return None;
    }
    let merged = |c: &[(u32, usize)]| cluster_members(c).len() > 1;
    let mut t = MergeTally::default();
    for l in lines {
        t.clusters += l.cluster_objects.len();
        t.merged += l.cluster_objects.iter().filter(|c| merged(c)).count();
        let mut majority: Vec<u32> = l
            .cluster_objects
            .iter()
            .filter_map(|c| c.first().map(|&(id, _)| id))
            .collect();
        majority.sort_unstable();
        for run in majority.chunk_by(|a, b| a == b) {
            t.objects += 1;
            t.split += usize::from(run.len() > 1);
        }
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
    t.split_rate = rate(t.split, t.objects);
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

/// The broken pushes of `lines` counted by cause; empty on ground truth.
pub(super) fn scan_causes(lines: &[HeapChecks]) -> Vec<CauseTally> {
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
