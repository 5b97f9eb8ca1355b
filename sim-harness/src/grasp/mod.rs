//! Analytic robust grasp-quality oracle for the paper's metrics (§IV-B to D).
//!
//! Ground-truth geometry in, best grasps out: for every object, about 100 parallel-jaw
//! grasps (Dex-Net 2.0 antipodal sampling) and 100 suction grasps (Dex-Net 3.0 surface
//! sampling) are drawn, those whose gripper collides with the bin or any object at the
//! grasp pose or along the approach are pruned, and each kept grasp is scored by robust
//! wrench resistance: the fraction of perturbed worlds (object pose, gripper pose,
//! friction) in which bounded contact forces cancel the object's weight. Q*_j, Q*_s and
//! Q*_o = max(Q*_j, Q*_s) are the best scores over the heap.
//!
//! Frames and units: world = bin frame, metres, z up, floor at z = 0; masses in kg,
//! forces in N. Same scene, configuration and seed give the same bits on any number of
//! threads: every grasp draws from its own seeded stream and results are reduced in
//! object-then-grasp order. See `sim-harness/GRASP.md` for the model and parameters.

pub mod cli;
mod collision;
pub mod config;
mod geometry;
pub mod jaw;
mod robust;
pub mod shapes;
pub mod suction;
mod wrench;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

pub use config::{
    ContactConfig, GraspConfig, JawConfig, ProximityConfig, RobustConfig, SuctionConfig,
};
pub use jaw::JawGrasp;
pub use suction::SuctionGrasp;

use collision::BinShapes;
use geometry::PreparedObject;
use jaw::Trial;
use robust::{rng_for, Perturbation, Stream};

/// Version of the JSON written for a [`SceneQuality`].
pub const QUALITY_FORMAT_VERSION: u32 = 1;

/// Errors of the grasp oracle: bad input is refused with a sentence, never a panic.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GraspError {
    /// An object's geometry or mass is unusable.
    #[error("object {id}: {what}")]
    BadObject {
        /// The object's id.
        id: u32,
        /// What is wrong.
        what: &'static str,
    },
    /// The bin is not a finite box with positive size.
    #[error("bin: {0}")]
    BadBin(&'static str),
    /// A configuration value is out of range.
    #[error("grasp config: {0}")]
    BadConfig(&'static str),
    /// Two objects share an id.
    #[error("two objects have id {0}")]
    DuplicateId(u32),
    /// An object index past the end of the scene.
    #[error("object index {index} out of range for {len} objects")]
    NoSuchObject {
        /// The index asked for.
        index: usize,
        /// Number of objects in the scene.
        len: usize,
    },
    /// A grasp given by the caller is not finite or not unit length.
    #[error("grasp: {0}")]
    BadGrasp(&'static str),
}

/// One rigid object of a heap, in its current pose, world (bin) frame, metres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraspObject {
    /// Caller's id (e.g. the heap's object id), reported back with the results.
    pub id: u32,
    /// Surface mesh vertices, world frame, metres.
    pub vertices: Vec<[f32; 3]>,
    /// Triangles as vertex indices, counter-clockwise seen from outside (so the normals
    /// face out); the mesh should be closed for the inside tests to hold.
    pub triangles: Vec<[u32; 3]>,
    /// Convex pieces (point sets, world frame) whose hulls are the collision shape.
    pub convex_pieces: Vec<Vec<[f32; 3]>>,
    /// Mass, kg.
    pub mass: f32,
    /// Centre of mass, world frame, metres.
    pub com: [f32; 3],
}

/// The bin: floor at z = 0 and four walls whose inner faces bound `min..max` (bin
/// frame, metres) up to `wall_height`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BinBox {
    /// Inner rectangle's lower corner (x, y), metres.
    pub min: [f32; 2],
    /// Inner rectangle's upper corner (x, y), metres.
    pub max: [f32; 2],
    /// Wall height above the floor, metres.
    pub wall_height: f32,
}

/// A validated heap ready for grasp queries.
#[derive(Debug, Clone)]
pub struct GraspScene {
    pub(crate) objects: Vec<PreparedObject>,
    pub(crate) bin: BinBox,
    pub(crate) bin_shapes: BinShapes,
}

impl GraspScene {
    /// Checks and prepares the objects (meshes, hulls) and the bin.
    pub fn new(objects: &[GraspObject], bin: BinBox) -> Result<Self, GraspError> {
        let vals = [
            bin.min[0],
            bin.min[1],
            bin.max[0],
            bin.max[1],
            bin.wall_height,
        ];
        if !vals.iter().all(|v| v.is_finite()) {
            return Err(GraspError::BadBin("a bound is not finite"));
        }
        if bin.min[0] >= bin.max[0] || bin.min[1] >= bin.max[1] || bin.wall_height <= 0.0 {
            return Err(GraspError::BadBin("needs min < max and wall_height > 0"));
        }
        let mut ids: Vec<u32> = objects.iter().map(|o| o.id).collect();
        ids.sort_unstable();
        if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
            return Err(GraspError::DuplicateId(w[0]));
        }
        let prepared = objects
            .iter()
            .map(PreparedObject::new)
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            objects: prepared,
            bin,
            bin_shapes: BinShapes::new(&bin),
        })
    }

    /// Number of objects.
    pub fn len(&self) -> usize {
        self.objects.len()
    }

    /// Whether the scene has no object.
    pub fn is_empty(&self) -> bool {
        self.objects.is_empty()
    }

    /// The bin.
    pub fn bin(&self) -> &BinBox {
        &self.bin
    }

    /// Id of the object at `index`.
    pub fn id(&self, index: usize) -> Option<u32> {
        self.objects.get(index).map(|o| o.id)
    }
}

/// Either gripper's grasp.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "gripper", rename_all = "snake_case")]
pub enum Grasp {
    /// Parallel jaw.
    ParallelJaw(JawGrasp),
    /// Suction cup.
    Suction(SuctionGrasp),
}

/// A grasp with its robust quality, a probability in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ScoredGrasp {
    /// Fraction of perturbed samples that resist gravity.
    pub quality: f64,
    /// The grasp, world frame.
    pub grasp: Grasp,
}

/// One gripper's results on one object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GripperSummary {
    /// Candidate grasps sampled (passed the geometric sampler).
    pub sampled: usize,
    /// Candidates left after collision and proximity pruning (the ones scored).
    pub kept: usize,
    /// Perturbed samples whose QP did not converge (counted as not resisting).
    pub solver_failures: usize,
    /// The best kept grasp (first in sampling order among equals), if any was kept.
    pub best: Option<ScoredGrasp>,
}

impl GripperSummary {
    /// The best quality, 0 when no grasp was kept.
    pub fn best_quality(&self) -> f64 {
        self.best.map_or(0.0, |b| b.quality)
    }
}

/// Results for one object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectQuality {
    /// The object's id.
    pub id: u32,
    /// Parallel-jaw results.
    pub parallel_jaw: GripperSummary,
    /// Suction results.
    pub suction: GripperSummary,
}

impl ObjectQuality {
    /// The better of the best jaw and best suction grasp (jaw on a tie).
    pub fn best_overall(&self) -> Option<ScoredGrasp> {
        match (self.parallel_jaw.best, self.suction.best) {
            (Some(j), Some(s)) => Some(if s.quality > j.quality { s } else { j }),
            (j, s) => j.or(s),
        }
    }
}

/// The best grasp of a heap, with the object it is on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BestGrasp {
    /// The object's id.
    pub object_id: u32,
    /// The grasp and its quality.
    pub scored: ScoredGrasp,
}

/// Grasp quality of a whole heap: Q*_j, Q*_s, Q*_o and the winning grasps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneQuality {
    /// [`QUALITY_FORMAT_VERSION`].
    pub format_version: u32,
    /// The seed the numbers came from.
    pub seed: u64,
    /// Per object, in scene order.
    pub objects: Vec<ObjectQuality>,
    /// Q*_j: best parallel-jaw quality over the heap (0 if none kept).
    pub q_jaw: f64,
    /// Q*_s: best suction quality over the heap (0 if none kept).
    pub q_suction: f64,
    /// Q*_o = max(Q*_j, Q*_s).
    pub q_overall: f64,
    /// The grasp reaching Q*_j.
    pub best_jaw: Option<BestGrasp>,
    /// The grasp reaching Q*_s.
    pub best_suction: Option<BestGrasp>,
    /// The grasp reaching Q*_o (the jaw grasp on a tie).
    pub best_overall: Option<BestGrasp>,
}

/// How one given grasp fares.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GraspReport {
    /// The gripper is free of the bin and all objects at the pose and along the approach.
    pub collision_free: bool,
    /// The grasp resists gravity in the unperturbed world.
    pub nominal_resists: bool,
    /// Robust quality in [0, 1]; 0 when the gripper collides.
    pub quality: f64,
    /// Perturbed samples whose QP did not converge.
    pub solver_failures: usize,
}

/// Robust quality of one grasp: (quality, solver failures). Work: `samples` trials.
fn robust_quality(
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

/// Stream index used for a grasp the caller passes in (sampled grasps use 0..N).
const GIVEN_GRASP: usize = 0xFFFF;

fn check_unit(v: &[f32; 3], what: &'static str) -> Result<(), GraspError> {
    let n = v.iter().map(|x| x * x).sum::<f32>().sqrt();
    if v.iter().all(|x| x.is_finite()) && (n - 1.0).abs() <= 1e-3 {
        Ok(())
    } else {
        Err(GraspError::BadGrasp(what))
    }
}

fn object_index(scene: &GraspScene, index: usize) -> Result<&PreparedObject, GraspError> {
    scene.objects.get(index).ok_or(GraspError::NoSuchObject {
        index,
        len: scene.objects.len(),
    })
}

/// Collision check and robust quality of a given parallel-jaw grasp on object `index`.
pub fn evaluate_jaw_grasp(
    scene: &GraspScene,
    index: usize,
    grasp: &JawGrasp,
    cfg: &GraspConfig,
    seed: u64,
) -> Result<GraspReport, GraspError> {
    cfg.validate()?;
    let obj = object_index(scene, index)?;
    if !grasp.centre.iter().all(|v| v.is_finite()) {
        return Err(GraspError::BadGrasp("centre is not finite"));
    }
    check_unit(&grasp.axis, "axis must be a finite unit vector")?;
    check_unit(&grasp.approach, "approach must be a finite unit vector")?;
    let collision_free = !jaw::jaw_grasp_collides(scene, grasp, &cfg.jaw);
    let rng = rng_for(seed, Stream::JawRobust, index, GIVEN_GRASP);
    Ok(given_grasp_report(collision_free, rng, cfg, |p| {
        jaw::jaw_trial(obj, grasp, p, cfg)
    }))
}

/// A given grasp's report: its trial in the unperturbed world and, when it is collision-free,
/// its robust quality from `rng`.
fn given_grasp_report(
    collision_free: bool,
    mut rng: rand_pcg::Pcg64,
    cfg: &GraspConfig,
    mut trial: impl FnMut(&Perturbation) -> Trial,
) -> GraspReport {
    let nominal = trial(&Perturbation::none(&cfg.contact));
    let (quality, solver_failures) = if collision_free {
        robust_quality(cfg.robust.samples, &mut rng, cfg, trial)
    } else {
        (0.0, 0)
    };
    GraspReport {
        collision_free,
        nominal_resists: nominal == Trial::Resists,
        quality,
        solver_failures,
    }
}

/// Where the jaws of `grasp` touch object `index` when they close from the full opening on
/// its unperturbed geometry (bin frame, metres), for drawing; `None` when a jaw misses the
/// object or starts inside it.
pub fn jaw_contacts(
    scene: &GraspScene,
    index: usize,
    grasp: &JawGrasp,
    cfg: &GraspConfig,
) -> Result<Option<[[f32; 3]; 2]>, GraspError> {
    let obj = object_index(scene, index)?;
    if !grasp.centre.iter().all(|v| v.is_finite()) {
        return Err(GraspError::BadGrasp("centre is not finite"));
    }
    check_unit(&grasp.axis, "axis must be a finite unit vector")?;
    let centre = parry3d::math::Point::from(grasp.centre);
    let axis = parry3d::math::Vector::from(grasp.axis);
    Ok(jaw::close_jaws(obj, &centre, &axis, cfg.jaw.max_opening)
        .map(|[a, b]| [a.point.into(), b.point.into()]))
}

/// Collision check and robust quality of a given suction grasp on object `index`.
pub fn evaluate_suction_grasp(
    scene: &GraspScene,
    index: usize,
    grasp: &SuctionGrasp,
    cfg: &GraspConfig,
    seed: u64,
) -> Result<GraspReport, GraspError> {
    cfg.validate()?;
    let obj = object_index(scene, index)?;
    if !grasp.target.iter().all(|v| v.is_finite()) {
        return Err(GraspError::BadGrasp("target is not finite"));
    }
    check_unit(&grasp.approach, "approach must be a finite unit vector")?;
    let collision_free = !suction::suction_grasp_collides(scene, index, grasp, &cfg.suction);
    let rng = rng_for(seed, Stream::SuctionRobust, index, GIVEN_GRASP);
    Ok(given_grasp_report(collision_free, rng, cfg, |p| {
        suction::suction_trial(obj, grasp, p, cfg)
    }))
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

/// Indices (into the sampled list) of the grasps that survive proximity pruning, in sampling
/// order: a grasp is dropped when `near(kept, it)` holds for a grasp kept before it.
/// Work: at most n² / 2 comparisons (n ≤ `grasps_per_object`).
fn prune_nearby<G>(free: Vec<(usize, G)>, near: impl Fn(&G, &G) -> bool) -> Vec<(usize, G)> {
    let mut kept: Vec<(usize, G)> = Vec::with_capacity(free.len());
    for (k, g) in free {
        if !kept.iter().any(|(_, h)| near(h, &g)) {
            kept.push((k, g));
        }
    }
    kept
}

fn dot(a: &[f32; 3], b: &[f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn distance(a: &[f32; 3], b: &[f32; 3]) -> f32 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    dot(&d, &d).sqrt()
}

/// Jaw grasps are near duplicates when their centres are within `jaw_distance` and their
/// axes within `jaw_angle` (an axis and its reverse are the same jaw line).
fn jaws_near(a: &JawGrasp, b: &JawGrasp, p: &ProximityConfig) -> bool {
    p.jaw_distance > 0.0
        && distance(&a.centre, &b.centre) <= p.jaw_distance
        && dot(&a.axis, &b.axis).abs() >= p.jaw_angle.cos()
}

/// Suction grasps are near duplicates when their targets are within `suction_distance` and
/// their approaches within `suction_angle`.
fn cups_near(a: &SuctionGrasp, b: &SuctionGrasp, p: &ProximityConfig) -> bool {
    p.suction_distance > 0.0
        && distance(&a.target, &b.target) <= p.suction_distance
        && dot(&a.approach, &b.approach) >= p.suction_angle.cos()
}

fn object_quality(scene: &GraspScene, index: usize, cfg: &GraspConfig, seed: u64) -> ObjectQuality {
    let obj = &scene.objects[index];
    let mut rng = rng_for(seed, Stream::JawSampling, index, 0);
    let jaws = jaw::sample_jaw_grasps(scene, index, cfg, &mut rng);
    let mut rng = rng_for(seed, Stream::SuctionSampling, index, 0);
    let cups = suction::sample_suction_grasps(scene, index, cfg, &mut rng);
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
            let (q, f) = robust_quality(cfg.robust.samples, &mut rng, cfg, |p| {
                jaw::jaw_trial(obj, g, p, cfg)
            });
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
                suction::suction_trial(obj, g, p, cfg)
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
    cfg.validate()?;
    let objects: Vec<ObjectQuality> = (0..scene.objects.len())
        .into_par_iter()
        .map(|i| object_quality(scene, i, cfg, seed))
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
    })
}

#[cfg(test)]
mod proximity_tests {
    use super::*;

    fn jaw(centre: [f32; 3], axis: [f32; 3]) -> JawGrasp {
        JawGrasp {
            centre,
            axis,
            approach: [0.0, 0.0, -1.0],
        }
    }

    #[test]
    fn near_jaw_grasps_are_pruned_keeping_the_first() {
        let p = ProximityConfig::default();
        let c = (2.0_f32).to_radians();
        let grasps = vec![
            (0, jaw([0.0, 0.0, 0.02], [1.0, 0.0, 0.0])),
            // 1 mm away, axis reversed and 2° off: the same jaw line, dropped
            (1, jaw([0.001, 0.0, 0.02], [-c.cos(), -c.sin(), 0.0])),
            // 1 mm away but across: another grasp, kept
            (2, jaw([0.0, 0.001, 0.02], [0.0, 1.0, 0.0])),
            // 3 mm away, same axis: kept
            (3, jaw([0.003, 0.0, 0.02], [1.0, 0.0, 0.0])),
        ];
        let kept = prune_nearby(grasps.clone(), |a, b| jaws_near(a, b, &p));
        let idx: Vec<usize> = kept.iter().map(|(k, _)| *k).collect();
        assert_eq!(idx, vec![0, 2, 3]);
        let off = ProximityConfig {
            jaw_distance: 0.0,
            ..p
        };
        assert_eq!(prune_nearby(grasps, |a, b| jaws_near(a, b, &off)).len(), 4);
    }

    #[test]
    fn near_suction_grasps_are_pruned_but_not_opposite_approaches() {
        let p = ProximityConfig::default();
        let cup = |target: [f32; 3], approach: [f32; 3]| SuctionGrasp { target, approach };
        let grasps = vec![
            (0, cup([0.0, 0.0, 0.03], [0.0, 0.0, -1.0])),
            (1, cup([0.0015, 0.0, 0.03], [0.0, 0.0, -1.0])),
            (2, cup([0.0, 0.0, 0.03], [0.0, -1.0, 0.0])),
            (3, cup([0.0, 0.0005, 0.03], [0.0, 0.0, 1.0])),
        ];
        let kept = prune_nearby(grasps, |a, b| cups_near(a, b, &p));
        let idx: Vec<usize> = kept.iter().map(|(k, _)| *k).collect();
        assert_eq!(idx, vec![0, 2, 3]);
    }

    #[test]
    fn pruning_keeps_the_scores_of_kept_grasps() {
        // A lone box: with and without pruning, the grasps scored with pruning are a subset
        // with the same scores, so the best can only drop by a pruned near copy.
        let b = shapes::cuboid(0, [0.25, 0.2, 0.015], [0.02, 0.015, 0.015], 0.0, 800.0);
        let bin = BinBox {
            min: [0.0, 0.0],
            max: [0.5, 0.4],
            wall_height: 0.12,
        };
        let scene = GraspScene::new(&[b], bin).unwrap();
        let on = GraspConfig::default();
        let mut off = on;
        off.proximity.jaw_distance = 0.0;
        off.proximity.suction_distance = 0.0;
        let a = evaluate(&scene, &on, 4).unwrap();
        let z = evaluate(&scene, &off, 4).unwrap();
        let (pa, pz) = (&a.objects[0], &z.objects[0]);
        assert_eq!(pa.parallel_jaw.sampled, pz.parallel_jaw.sampled);
        assert!(pa.parallel_jaw.kept <= pz.parallel_jaw.kept);
        assert!(
            pa.suction.kept < pz.suction.kept,
            "no suction grasp pruned on a flat top"
        );
        assert!(a.q_overall <= z.q_overall);
        assert!(
            a.q_overall >= z.q_overall - 0.1,
            "{} vs {}",
            a.q_overall,
            z.q_overall
        );
    }
}
