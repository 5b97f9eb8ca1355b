//! Scoring a whole heap (§IV-B..D): sample, prune and score grasps on every object.

use rayon::prelude::*;

use crate::jaw::{self, Trial};
use crate::prune::{cups_near, jaws_near, prune_nearby};
use crate::robust::{rng_for, Perturbation, Stream};
use crate::suction;
use crate::{
    BestGrasp, Grasp, GraspConfig, GraspError, GraspScene, GripperSummary, JawGrasp, ObjectQuality,
    QualityMetric, SceneQuality, ScoredGrasp, SuctionGrasp, QUALITY_FORMAT_VERSION,
};

/// Robust quality of one grasp: (quality, solver failures). Work: `samples` trials.
pub(crate) fn robust_quality(
    samples: usize,
    rng: &mut rand_pcg::Pcg64,
    cfg: &GraspConfig,
    mut trial: impl FnMut(&Perturbation) -> Trial,
) -> (f64, usize) {
    let (mut ok, mut failed) = (0_usize, 0_usize);
    for _ in 0..samples {
        let pert = Perturbation::sample(rng, &cfg.robust, &cfg.contact);
        match trial(&pert) {
            Trial::Resists => ok += 1,
            Trial::Fails => {}
            Trial::SolverFailed => failed += 1,
        }
    }
    (ok as f64 / samples as f64, failed)
}

/// Mean Ferrari–Canny ε of one grasp over `samples` trials drawn as [`robust_quality`]
/// draws them: (mean ε, trials whose wrench set was refused, counted as 0).
pub(crate) fn robust_epsilon(
    samples: usize,
    rng: &mut rand_pcg::Pcg64,
    cfg: &GraspConfig,
    mut trial: impl FnMut(&Perturbation) -> Option<f64>,
) -> (f64, usize) {
    let (mut sum, mut failed) = (0.0_f64, 0_usize);
    for _ in 0..samples {
        let pert = Perturbation::sample(rng, &cfg.robust, &cfg.contact);
        match trial(&pert) {
            Some(eps) => sum += eps,
            None => failed += 1,
        }
    }
    (sum / samples as f64, failed)
}

/// Picks the best of scored grasps: highest quality, the earliest among equals.
fn summarise(sampled: usize, scored: Vec<(f64, usize, Grasp)>) -> GripperSummary {
    let kept = scored.len();
    let solver_failures = scored.iter().map(|s| s.1).sum();
    let mut best: Option<ScoredGrasp> = None;
    for (quality, _, grasp) in scored {
        if best.is_none_or(|b| quality > b.quality) {
            best = Some(ScoredGrasp { quality, grasp });
        }
    }
    GripperSummary {
        sampled,
        kept,
        solver_failures,
        best,
    }
}

fn object_quality(
    scene: &GraspScene,
    index: usize,
    cfg: &GraspConfig,
    seed: u64,
    metric: &QualityMetric,
) -> ObjectQuality {
    let obj = &scene.objects[index];
    let mut rng = rng_for(seed, Stream::JawSampling, index, 0);
    let jaws = jaw::sample_jaw_grasps(scene, index, cfg, &mut rng);
    let cups = if metric.is_wrench_resistance() {
        let mut rng = rng_for(seed, Stream::SuctionSampling, index, 0);
        suction::sample_suction_grasps(scene, index, cfg, &mut rng)
    } else {
        Vec::new()
    };
    // Algorithm 1: prune by collision, then by proximity to a grasp kept earlier. Each grasp
    // keeps the robust stream of its sampling index, so pruning never changes a kept score.
    let jaw_free: Vec<(usize, JawGrasp)> = jaws
        .par_iter()
        .copied()
        .enumerate()
        .filter(|(_, g)| !jaw::jaw_grasp_collides(scene, g, &cfg.jaw))
        .collect();
    let jaw_kept = prune_nearby(jaw_free, |a, b| jaws_near(a, b, &cfg.proximity));
    let jaw_scored: Vec<(f64, usize, Grasp)> = jaw_kept
        .par_iter()
        .map(|(k, g)| {
            let mut rng = rng_for(seed, Stream::JawRobust, index, *k);
            let (q, f) = match metric {
                QualityMetric::WrenchResistance => {
                    robust_quality(cfg.robust.samples, &mut rng, cfg, |p| {
                        jaw::jaw_trial(scene, index, g, p, cfg)
                    })
                }
                QualityMetric::FerrariCanny(fc) => {
                    robust_epsilon(cfg.robust.samples, &mut rng, cfg, |p| {
                        jaw::jaw_epsilon_trial(scene, index, g, p, cfg, fc)
                    })
                }
            };
            (q, f, Grasp::ParallelJaw(*g))
        })
        .collect();
    let cup_free: Vec<(usize, SuctionGrasp)> = cups
        .par_iter()
        .copied()
        .enumerate()
        .filter(|(_, g)| !suction::suction_grasp_collides(scene, index, g, &cfg.suction))
        .collect();
    let cup_kept = prune_nearby(cup_free, |a, b| cups_near(a, b, &cfg.proximity));
    let cup_scored: Vec<(f64, usize, Grasp)> = cup_kept
        .par_iter()
        .map(|(k, g)| {
            let mut rng = rng_for(seed, Stream::SuctionRobust, index, *k);
            let (q, f) = robust_quality(cfg.robust.samples, &mut rng, cfg, |p| {
                suction::suction_trial(scene, index, g, p, cfg)
            });
            (q, f, Grasp::Suction(*g))
        })
        .collect();
    ObjectQuality {
        id: obj.id,
        parallel_jaw: summarise(jaws.len(), jaw_scored),
        suction: summarise(cups.len(), cup_scored),
    }
}

fn best_of(
    objects: &[ObjectQuality],
    pick: impl Fn(&ObjectQuality) -> Option<ScoredGrasp>,
) -> Option<BestGrasp> {
    let mut best: Option<BestGrasp> = None;
    for o in objects {
        if let Some(s) = pick(o) {
            if best.is_none_or(|b| s.quality > b.scored.quality) {
                best = Some(BestGrasp {
                    object_id: o.id,
                    scored: s,
                });
            }
        }
    }
    best
}

/// Samples, prunes and scores grasps on every object of `scene` (§IV-B..D).
///
/// Work: per object at most `grasps_per_object × attempts_per_grasp` sampling draws per
/// gripper, one collision check per candidate and `robust.samples` trials (ray casts and
/// one small QP each) per kept grasp. Parallel over objects and grasps (rayon); the
/// result does not depend on the thread count.
pub fn evaluate(
    scene: &GraspScene,
    cfg: &GraspConfig,
    seed: u64,
) -> Result<SceneQuality, GraspError> {
    evaluate_with_metric(scene, cfg, seed, &QualityMetric::WrenchResistance)
}

/// [`evaluate`] with the grasps scored by `metric`. Under
/// [`QualityMetric::FerrariCanny`] only parallel-jaw grasps are sampled and scored (each
/// trial enumerates the facets of a 6-D wrench hull, see [`crate::wrench_hull_epsilon`]),
/// with the same grasps, pruning and perturbations as wrench resistance.
pub fn evaluate_with_metric(
    scene: &GraspScene,
    cfg: &GraspConfig,
    seed: u64,
    metric: &QualityMetric,
) -> Result<SceneQuality, GraspError> {
    cfg.validate()?;
    if let QualityMetric::FerrariCanny(fc) = metric {
        fc.validate()?;
    }
    let objects: Vec<ObjectQuality> = (0..scene.objects.len())
        .into_par_iter()
        .map(|i| object_quality(scene, i, cfg, seed, metric))
        .collect();
    let best_jaw = best_of(&objects, |o| o.parallel_jaw.best);
    let best_suction = best_of(&objects, |o| o.suction.best);
    let best_overall = best_of(&objects, ObjectQuality::best_overall);
    let q = |b: &Option<BestGrasp>| b.map_or(0.0, |b| b.scored.quality);
    Ok(SceneQuality {
        format_version: QUALITY_FORMAT_VERSION,
        seed,
        q_jaw: q(&best_jaw),
        q_suction: q(&best_suction),
        q_overall: q(&best_overall),
        objects,
        best_jaw,
        best_suction,
        best_overall,
        metric: *metric,
    })
}
