//! The paper's simulation study (§VI): Algorithm 1 builds a dataset of heaps on which no good
//! grasp is left, every push policy is rolled out on each from the identical state, the §IV
//! metrics are measured, non-improvable heaps are rejected, and the policies are compared
//! (means and standard errors, repeated-measures ANOVA, robust regression with heap fixed
//! effects, Fig. 2 and Fig. 3 style charts, Fig. 4 and Fig. 5 style before/after grids).
//!
//! Seeds: the study seed and a heap's index give the heap's seed ([`heap_seed`]); every later
//! draw (oracle sampling at step t, grasp success at step t, the quasi-random baseline, the
//! camera) comes from [`seed_for`] of that heap seed, a stream and a step, so no result depends
//! on the number of threads or the order heaps finish in.

pub mod analysis;
pub mod dataset;
pub mod figures;
pub mod grids;
pub mod journal;
pub mod report;
pub mod rollout;
pub mod run;
pub mod stats;
pub mod tables;

use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::geometry::grasp_objects;
use crate::grasp::{evaluate, GraspConfig, GraspScene, SceneQuality};
use crate::objects::ObjectShape;
use crate::state::HeapState;

/// Which random draws a derived seed feeds; streams never share a seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    /// Heap sampling (objects, sizes, friction, drop poses), per heap index.
    Heap = 1,
    /// The grasp oracle at Algorithm 1's step t (a new image: new grasp samples).
    Oracle = 2,
    /// The Bernoulli draw deciding whether the grasp executed at step t succeeds.
    GraspSuccess = 3,
    /// The quasi-random baseline's choices.
    Baseline = 4,
    /// The sampled camera pose of `--perception scan`.
    Camera = 5,
    /// The oracle's seeds measuring Q* before and after each push (step = repeat), independent
    /// of the [`Stream::Oracle`] seed that selected the heap, so a gain carries no regression
    /// to the mean of that selection.
    Measure = 6,
    /// The oracle's seeds scoring the states an episode's Ψ rule looks ahead to (two per step).
    Lookahead = 7,
}

/// SplitMix64's finaliser: a bijection of u64 with good avalanche.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of `stream` at `step` under `base` (a study seed or a heap seed).
pub fn seed_for(base: u64, stream: Stream, step: u64) -> u64 {
    mix(mix(mix(base) ^ (stream as u64)).wrapping_add(step))
}

/// The seed of the heap with this index in a study with this seed.
pub fn heap_seed(study_seed: u64, heap_index: usize) -> u64 {
    seed_for(study_seed, Stream::Heap, heap_index as u64)
}

/// Best grasp qualities of one state (probabilities in [0, 1]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Qualities {
    /// Q*_j, best parallel-jaw grasp.
    pub jaw: f64,
    /// Q*_s, best suction grasp.
    pub suction: f64,
    /// Q*_o = max(Q*_j, Q*_s).
    pub overall: f64,
}

impl Qualities {
    /// The three best qualities of an oracle result.
    pub fn of(q: &SceneQuality) -> Self {
        Self {
            jaw: q.q_jaw,
            suction: q.q_suction,
            overall: q.q_overall,
        }
    }

    /// An empty bin: no grasp at all.
    pub const NONE: Self = Self {
        jaw: 0.0,
        suction: 0.0,
        overall: 0.0,
    };
}

/// What the oracle says about one state, with the objects' centres of mass for ΔD.
#[derive(Clone, Debug, PartialEq)]
pub struct Assessment {
    /// Best grasps and qualities (all zero for an empty bin).
    pub quality: Option<SceneQuality>,
    /// Centre of mass of each object, bin frame, metres, in state order.
    pub centroids: Vec<[f32; 3]>,
}

impl Assessment {
    /// Q*_j, Q*_s, Q*_o (zero for an empty bin).
    pub fn qualities(&self) -> Qualities {
        self.quality.as_ref().map_or(Qualities::NONE, Qualities::of)
    }
}

/// The oracle seeds that measure a heap's qualities before and after every push: `repeats`
/// draws of [`Stream::Measure`] under the heap seed.
pub fn measure_seeds(heap_seed: u64, repeats: usize) -> Vec<u64> {
    (0..repeats as u64)
        .map(|r| seed_for(heap_seed, Stream::Measure, r))
        .collect()
}

/// [`assess`] with each seed of `seeds` (at least one): the centroids (which no seed changes)
/// and the mean of the qualities.
pub fn assess_mean(
    state: &HeapState,
    shapes: &[ObjectShape],
    base: &GraspConfig,
    seeds: &[u64],
) -> Result<(Qualities, Vec<[f32; 3]>), SimError> {
    let Some((first, rest)) = seeds.split_first() else {
        return Err(SimError::InvalidParameter(
            "at least one oracle seed is needed".into(),
        ));
    };
    let a = assess(state, shapes, base, *first)?;
    let mut sum = a.qualities();
    for s in rest {
        let q = assess(state, shapes, base, *s)?.qualities();
        sum.jaw += q.jaw;
        sum.suction += q.suction;
        sum.overall += q.overall;
    }
    #[allow(clippy::cast_precision_loss)] // repeats are at most 64
    let n = seeds.len() as f64;
    let mean = if seeds.len() == 1 {
        sum
    } else {
        Qualities {
            jaw: sum.jaw / n,
            suction: sum.suction / n,
            overall: sum.overall / n,
        }
    };
    Ok((mean, a.centroids))
}

/// Runs the grasp oracle on `state` (built shapes `shapes`) with the heap's friction
/// ([`HeapState::grasp_config`]) and `seed`. An empty bin has no grasps and no centroids.
pub fn assess(
    state: &HeapState,
    shapes: &[ObjectShape],
    base: &GraspConfig,
    seed: u64,
) -> Result<Assessment, SimError> {
    if state.objects.is_empty() {
        return Ok(Assessment {
            quality: None,
            centroids: Vec::new(),
        });
    }
    let objects = grasp_objects(state, shapes)?;
    let centroids = objects.iter().map(|o| o.com).collect();
    // The configuration is validated before a study runs, so a refusal here is a bad state.
    let refused = |e: crate::grasp::GraspError| {
        SimError::Internal(format!("grasp oracle on heap {}: {e}", state.seed))
    };
    let scene =
        GraspScene::new(&objects, crate::geometry::grasp_bin(&state.bin)).map_err(refused)?;
    let quality = evaluate(&scene, &state.grasp_config(base), seed).map_err(refused)?;
    Ok(Assessment {
        quality: Some(quality),
        centroids,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_and_steps_give_distinct_seeds() {
        let mut seen = alloc::collections::BTreeSet::new();
        for base in [0, 1, 7] {
            for stream in [
                Stream::Heap,
                Stream::Oracle,
                Stream::GraspSuccess,
                Stream::Measure,
            ] {
                for step in 0..50 {
                    assert!(seen.insert(seed_for(base, stream, step)));
                }
            }
        }
        assert_eq!(heap_seed(3, 4), heap_seed(3, 4));
        assert_ne!(heap_seed(3, 4), heap_seed(4, 3));
    }
}
