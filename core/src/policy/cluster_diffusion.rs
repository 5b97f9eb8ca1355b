//! §V-E, cluster diffusion: push an object away from the centre of its cluster.
//!
//! 1. Group the objects into clusters of one to `max_cluster_size` (the paper: three) by
//!    single linkage on footprint gaps below `cluster_link_gap`, smallest gap first; find
//!    each cluster's centroid m.
//! 2. For each object c of a cluster of two or more, take the push vector m → c.
//! 3. Score each push by its cosine similarity with the object's free-space direction and
//!    return the best admissible one.
//!
//! When every object is alone, each is pushed toward its free-space point instead (score 1).

use super::{footprint_gap, Best, Context, PlanError, Policy, PushAction};
use crate::clearance::{self, Strictness};
use crate::geometry::{cosine, norm, unit, V2};

/// Work: at most `n²/2` exact gaps (pairs whose bounding circles or boxes keep them apart by
/// the link gap need none), at most `n - 1` merge rounds of `n²/2` comparisons, at
/// most `n` free-space searches, `n` candidates and checks. Stack: a `K x K` gap table of
/// f32 in [`cluster_labels`]' own frame, gone before the searches.
pub(super) fn plan<const K: usize, const P: usize>(
    ctx: &Context<'_, K, P>,
) -> Result<PushAction, PlanError> {
    let fs = ctx.scene.footprints();
    let n = fs.len();
    let label = cluster_labels(ctx);
    // Per cluster label (its smallest member index): member count and the sum of the
    // members' centroids, added in index order (the order the mean is defined by).
    let mut size = [0u16; K];
    let mut sum = [V2::zeros(); K];
    for (f, &l) in fs.iter().zip(&label) {
        if let (Some(c), Some(m)) = (size.get_mut(l), sum.get_mut(l)) {
            *c = c.saturating_add(1);
            *m += f.centre();
        }
    }
    let members = |l: usize| size.get(l).copied().unwrap_or(0);
    let clustered = label.iter().take(n).any(|&l| members(l) > 1);
    let mut best = Best::new(Policy::ClusterDiffusion);
    for (i, f) in fs.iter().enumerate() {
        let l = at(&label, i);
        if clustered && members(l) < 2 {
            continue;
        }
        if !clustered {
            // Every object alone: each is pushed toward its free-space point (score 1).
            let Some((dir, _)) = ctx.free_space_direction(i) else {
                continue;
            };
            let candidate = ctx.candidate(i, dir, ctx.config.push_length);
            best.offer(ctx, candidate, 1.0, Strictness::Full);
            continue;
        }
        // Step 1: the cluster's centroid m, mean of its members' centroids.
        let Some(&total) = sum.get(l) else { continue };
        let m = total / f32::from(members(l));
        // Step 2: m → c; skip an object sitting on its cluster's centroid.
        let Some(dir) = unit(f.centre() - m) else {
            continue;
        };
        let Some(candidate) = ctx.candidate(i, dir, ctx.config.push_length) else {
            best.offer(ctx, None, f32::NEG_INFINITY, Strictness::Full);
            continue;
        };
        // Checked before it is scored: an inadmissible push needs no free-space search.
        let verdict = clearance::check(
            ctx.scene,
            ctx.config,
            candidate.target,
            candidate.start,
            candidate.end,
            Strictness::Full,
        );
        // Step 3: cosine similarity with the free-space direction.
        best.offer_checked(candidate, verdict, || {
            ctx.free_space_direction(i)
                .map_or(0.0, |(fd, _)| cosine(dir, fd))
        });
    }
    best.finish()
}

/// Slack (m) on the bounds that spare a gap: a pair is left unlinked without one only when
/// its bounding circles or boxes are a millimetre farther apart than the link gap, far above
/// the rounding of the bounds and of the gap.
const LINK_SLACK: f32 = 1.0e-3;

/// Step 1: the cluster label of each object (the smallest member index), linking the pair
/// at the smallest footprint gap under `cluster_link_gap` whose clusters together hold at
/// most `max_cluster_size` objects, until no pair links. Entries past `n` are unused.
///
/// A gap is the distance between two points of the hulls, so never below the gap of their
/// bounding circles or axis-aligned boxes: a pair those keep beyond the link gap cannot link
/// and needs no gap computed (it is left infinite).
///
/// Not inlined: its gap table (`4 K²` bytes, 1 KiB at K = 16) would otherwise stay in the
/// planner's frame under every free-space search that follows.
#[inline(never)]
pub(super) fn cluster_labels<const K: usize, const P: usize>(
    ctx: &Context<'_, K, P>,
) -> [usize; K] {
    let fs = ctx.scene.footprints();
    let n = fs.len();
    let link = ctx.config.cluster_link_gap;
    let mut gaps = [[f32::INFINITY; K]; K];
    for (i, a) in fs.iter().enumerate() {
        let [a_lo_x, a_hi_x, a_lo_y, a_hi_y] = a.axis_support();
        for (j, b) in fs.iter().enumerate().skip(i + 1) {
            let circles = norm(a.centre() - b.centre()) - a.radius - b.radius;
            let [b_lo_x, b_hi_x, b_lo_y, b_hi_y] = b.axis_support();
            let boxes = (-b_lo_x - a_hi_x)
                .max(-a_lo_x - b_hi_x)
                .max(-b_lo_y - a_hi_y)
                .max(-a_lo_y - b_hi_y);
            if circles.max(boxes) - LINK_SLACK >= link {
                continue;
            }
            let g = footprint_gap(a, b);
            set(&mut gaps, i, j, g);
            set(&mut gaps, j, i, g);
        }
    }
    // Cluster label of each object: the smallest member index; and each label's size.
    let mut label = [0usize; K];
    let mut size = [1usize; K];
    for (i, l) in label.iter_mut().enumerate() {
        *l = i;
    }
    let max_size = usize::from(ctx.config.max_cluster_size);
    for _ in 1..n {
        let mut merge: Option<(usize, usize, f32)> = None;
        for i in 0..n {
            for j in (i + 1)..n {
                // The cheap test first: most pairs are not below the link gap.
                let g = get(&gaps, i, j);
                if !(g < link && merge.is_none_or(|(_, _, best)| g < best)) {
                    continue;
                }
                let (li, lj) = (at(&label, i), at(&label, j));
                if li != lj && at(&size, li).saturating_add(at(&size, lj)) <= max_size {
                    merge = Some((li.min(lj), li.max(lj), g));
                }
            }
        }
        let Some((keep, gone, _)) = merge else { break };
        let joined = at(&size, keep).saturating_add(at(&size, gone));
        if let Some(s) = size.get_mut(keep) {
            *s = joined;
        }
        for l in label.iter_mut().take(n) {
            if *l == gone {
                *l = keep;
            }
        }
    }

    label
}

fn at(labels: &[usize], i: usize) -> usize {
    labels.get(i).copied().unwrap_or(usize::MAX)
}

fn get<const K: usize>(t: &[[f32; K]; K], i: usize, j: usize) -> f32 {
    t.get(i)
        .and_then(|r| r.get(j))
        .copied()
        .unwrap_or(f32::INFINITY)
}

fn set<const K: usize>(t: &mut [[f32; K]; K], i: usize, j: usize, v: f32) {
    if let Some(x) = t.get_mut(i).and_then(|r| r.get_mut(j)) {
        *x = v;
    }
}
