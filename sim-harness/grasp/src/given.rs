//! Scoring grasps the caller gives: collision check, nominal trial and robust quality.

use crate::epsilon::jaw_wrenches;
use crate::evaluate::{robust_epsilon, robust_quality};
use crate::geometry::PreparedObject;
use crate::jaw::{self, Trial};
use crate::robust::{rng_for, Perturbation, Stream};
use crate::suction;
use crate::{
    EpsilonReport, FerrariCannyConfig, GraspConfig, GraspError, GraspReport, GraspScene, JawGrasp,
    SuctionGrasp,
};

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

/// Largest |axis · approach| of a jaw grasp accepted as perpendicular (about 0.06°).
pub(crate) const ORTHOGONALITY_TOLERANCE: f32 = 1e-3;

/// Refuses a jaw grasp that does not span a right-handed orthonormal frame: finite centre,
/// unit axis and approach, perpendicular within [`ORTHOGONALITY_TOLERANCE`].
fn check_jaw_frame(grasp: &JawGrasp) -> Result<(), GraspError> {
    if !grasp.centre.iter().all(|v| v.is_finite()) {
        return Err(GraspError::BadGrasp("centre is not finite"));
    }
    check_unit(&grasp.axis, "axis must be a finite unit vector")?;
    check_unit(&grasp.approach, "approach must be a finite unit vector")?;
    let dot = grasp
        .axis
        .iter()
        .zip(&grasp.approach)
        .map(|(a, b)| a * b)
        .sum::<f32>()
        .abs();
    if dot > ORTHOGONALITY_TOLERANCE {
        return Err(GraspError::NotOrthonormal {
            dot,
            tolerance: ORTHOGONALITY_TOLERANCE,
        });
    }
    Ok(())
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
    object_index(scene, index)?;
    check_jaw_frame(grasp)?;
    let collision_free = !jaw::jaw_grasp_collides(scene, grasp, &cfg.jaw);
    let rng = rng_for(seed, Stream::JawRobust, index, GIVEN_GRASP);
    Ok(given_grasp_report(collision_free, rng, cfg, |p| {
        jaw::jaw_trial(scene, index, grasp, p, cfg)
    }))
}

/// Ferrari–Canny ε of a given parallel-jaw grasp on object `index`: in the unperturbed world
/// and its mean over the perturbed trials (the same trials [`evaluate_jaw_grasp`] draws for
/// the same seed).
pub fn evaluate_jaw_grasp_epsilon(
    scene: &GraspScene,
    index: usize,
    grasp: &JawGrasp,
    cfg: &GraspConfig,
    fc: &FerrariCannyConfig,
    seed: u64,
) -> Result<EpsilonReport, GraspError> {
    cfg.validate()?;
    fc.validate()?;
    object_index(scene, index)?;
    check_jaw_frame(grasp)?;
    let collision_free = !jaw::jaw_grasp_collides(scene, grasp, &cfg.jaw);
    let trial = |p: &Perturbation| jaw::jaw_epsilon_trial(scene, index, grasp, p, cfg, fc);
    let nominal_epsilon = trial(&Perturbation::none(&cfg.contact))
        .ok_or(GraspError::BadWrench("the nominal wrench set was refused"))?;
    let (robust_epsilon, failures) = if collision_free {
        let mut rng = rng_for(seed, Stream::JawRobust, index, GIVEN_GRASP);
        robust_epsilon(cfg.robust.samples, &mut rng, cfg, trial)
    } else {
        (0.0, 0)
    };
    Ok(EpsilonReport {
        collision_free,
        nominal_epsilon,
        robust_epsilon,
        failures,
    })
}

/// The primitive wrenches whose hull gives Ferrari–Canny ε (see [`crate::wrench_hull_epsilon`])
/// for a given jaw grasp on object `index`'s unperturbed geometry, object frame about its
/// centre of mass, torques scaled: `None` when a jaw misses the object or starts inside it.
pub fn jaw_wrench_set(
    scene: &GraspScene,
    index: usize,
    grasp: &JawGrasp,
    cfg: &GraspConfig,
    fc: &FerrariCannyConfig,
) -> Result<Option<Vec<[f64; 6]>>, GraspError> {
    cfg.validate()?;
    fc.validate()?;
    let obj = object_index(scene, index)?;
    check_jaw_frame(grasp)?;
    let centre = parry3d::math::Point::from(grasp.centre);
    let axis = parry3d::math::Vector::from(grasp.axis);
    let friction = cfg.contact.friction;
    Ok(jaw::close_jaws(obj, &centre, &axis, cfg.jaw.max_opening)
        .map(|hits| jaw_wrenches(obj, &hits, &axis, friction, &cfg.contact, fc)))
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
    check_jaw_frame(grasp)?;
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
    object_index(scene, index)?;
    if !grasp.target.iter().all(|v| v.is_finite()) {
        return Err(GraspError::BadGrasp("target is not finite"));
    }
    check_unit(&grasp.approach, "approach must be a finite unit vector")?;
    let collision_free = !suction::suction_grasp_collides(scene, index, grasp, &cfg.suction);
    let rng = rng_for(seed, Stream::SuctionRobust, index, GIVEN_GRASP);
    Ok(given_grasp_report(collision_free, rng, cfg, |p| {
        suction::suction_trial(scene, index, grasp, p, cfg)
    }))
}
