//! Parallel-jaw grasps (Dex-Net 2.0): antipodal sampling, contacts, perturbed trials; the
//! soft-finger force checks of a trial are in [`forces`].

mod forces;

pub(crate) use forces::cone_generator;
use forces::JawContacts;

use parry3d::math::{Point, Vector};
use rand::Rng;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use crate::collision::{jaw_closing_collides, jaw_collides, Obstacles};
use crate::config::{FerrariCannyConfig, GraspConfig, JawConfig};
use crate::epsilon::{jaw_wrenches, wrench_hull_epsilon};
use crate::geometry::{complete_frame, PreparedObject, SurfaceHit};
use crate::robust::Perturbation;
use crate::GraspScene;

/// Contacts closer than this (metres) are a degenerate grasp (a sliver or an edge).
const MIN_WIDTH: f32 = 1e-3;

/// A parallel-jaw grasp, world (bin) frame, metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JawGrasp {
    /// Grasp centre: midpoint between the contacts.
    pub centre: [f32; 3],
    /// Unit jaw axis (the line the fingers close along).
    pub axis: [f32; 3],
    /// Unit approach direction, perpendicular to the axis, pointing into the object.
    pub approach: [f32; 3],
}

impl JawGrasp {
    /// The grasp at `centre` along `axis` approached as steeply downward as the axis
    /// allows (the approach is world −z projected perpendicular to the axis). `None` if
    /// the input is not finite or the axis is within 1e-3 rad of vertical.
    pub fn top_down(centre: [f32; 3], axis: [f32; 3]) -> Option<Self> {
        let c = Point::from(centre);
        let a = Vector::from(axis);
        if !(c.coords.iter().all(|v| v.is_finite()) && a.iter().all(|v| v.is_finite())) {
            return None;
        }
        let a = a.try_normalize(1e-9)?;
        let approach = top_down_approach(&a)?;
        Some(Self {
            centre,
            axis: a.into(),
            approach: approach.into(),
        })
    }

    /// Angle between the approach and world −z, radians.
    pub fn tilt(&self) -> f32 {
        (-self.approach[2]).clamp(-1.0, 1.0).acos()
    }
}

fn top_down_approach(axis: &Vector<f32>) -> Option<Vector<f32>> {
    let down = -Vector::z();
    (down - axis * axis.dot(&down)).try_normalize(1e-3)
}

/// The two contacts of jaws closing along `axis` through `centre` from the fully open
/// width, on the object's own (unperturbed) mesh: `None` if either jaw misses the object,
/// starts inside it (the object is wider than the opening there) or the contacts cross.
pub(crate) fn close_jaws(
    obj: &PreparedObject,
    centre: &Point<f32>,
    axis: &Vector<f32>,
    max_opening: f32,
) -> Option<[SurfaceHit; 2]> {
    let half = 0.5 * max_opening;
    let mut hits = [None, None];
    for (slot, sign) in hits.iter_mut().zip([1.0_f32, -1.0]) {
        let dir = axis * sign;
        let start = centre - dir * half;
        let (hit, enters) = obj.cast_any(start, dir, max_opening)?;
        // The first surface is left, not entered: the jaw starts inside the object.
        if !enters {
            return None;
        }
        *slot = Some(hit);
    }
    let [a, b] = hits;
    let (a, b) = (a?, b?);
    if a.toi + b.toi > max_opening {
        return None;
    }
    Some([a, b])
}

/// Outcome of one perturbed evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Trial {
    Resists,
    Fails,
    SolverFailed,
}

/// The contacts of the grasp on object `index` of `scene` in one perturbed world, with world
/// gravity and the jaw axis in the object's frame: `None` when the jaws miss the moved
/// object, the open gripper (at the grasp pose and along the approach) hits the bin, another
/// object or the moved object itself, or the closing fingers pass another object.
pub(crate) fn perturbed_contacts(
    scene: &GraspScene,
    index: usize,
    grasp: &JawGrasp,
    pert: &Perturbation,
    cfg: &GraspConfig,
) -> Option<([SurfaceHit; 2], Vector<f32>, Vector<f32>)> {
    let obj = &scene.objects[index];
    let centre = Point::from(grasp.centre);
    let axis = Vector::from(grasp.axis);
    let approach = Vector::from(grasp.approach);
    let (c, [axis_o, _], gravity) = pert.apply(&centre, [axis, axis], &obj.com);
    let hits = close_jaws(obj, &c, &axis_o, cfg.jaw.max_opening)?;
    let (c_w, [axis_w, approach_w]) = pert.gripper_in_world(&centre, [axis, approach]);
    let around = Obstacles::all(&scene.bin_shapes, &scene.objects);
    let open = around.moving(index, pert.object_pose(&obj.com));
    if jaw_collides(&c_w, &axis_w, &approach_w, &cfg.jaw, &open) {
        return None;
    }
    let travel = hits.map(|h| h.toi);
    if jaw_closing_collides(
        &c_w,
        &axis_w,
        &approach_w,
        travel,
        &cfg.jaw,
        &around.without(index),
    ) {
        return None;
    }
    Some((hits, gravity, axis_o))
}

/// Whether the grasp holds object `index` of `scene` in one perturbed world: the contacts
/// of [`perturbed_contacts`] exist and bounded contact forces cancel the weight.
pub(crate) fn jaw_trial(
    scene: &GraspScene,
    index: usize,
    grasp: &JawGrasp,
    pert: &Perturbation,
    cfg: &GraspConfig,
) -> Trial {
    let obj = &scene.objects[index];
    let Some((hits, gravity, _)) = perturbed_contacts(scene, index, grasp, pert, cfg) else {
        return Trial::Fails;
    };
    let forces = JawContacts::new(obj, &hits, &gravity, pert.friction, cfg);
    if forces.squeeze_certificate() {
        return Trial::Resists;
    }
    let tol = cfg.contact.residual_tolerance * f64::from(obj.mass) * f64::from(cfg.contact.gravity);
    if forces.line_torque_rejects(tol) {
        return Trial::Fails;
    }
    match forces.problem().min_residual() {
        Some(r) if r <= tol => Trial::Resists,
        Some(_) => Trial::Fails,
        None => Trial::SolverFailed,
    }
}

/// Ferrari–Canny ε of the grasp in one perturbed world: 0 when [`perturbed_contacts`] finds
/// none, `None` when the wrench set is refused.
pub(crate) fn jaw_epsilon_trial(
    scene: &GraspScene,
    index: usize,
    grasp: &JawGrasp,
    pert: &Perturbation,
    cfg: &GraspConfig,
    fc: &FerrariCannyConfig,
) -> Option<f64> {
    let Some((hits, _, axis_o)) = perturbed_contacts(scene, index, grasp, pert, cfg) else {
        return Some(0.0);
    };
    let obj = &scene.objects[index];
    let wrenches = jaw_wrenches(obj, &hits, &axis_o, pert.friction, &cfg.contact, fc);
    wrench_hull_epsilon(&wrenches).ok()
}

/// A unit direction within `half_angle` of the unit vector `axis`, uniform in angle and
/// azimuth (Dex-Net 2.0 samples grasp axes inside the friction cone this way).
fn sample_cone(rng: &mut Pcg64, axis: &Vector<f32>, half_angle: f32) -> Vector<f32> {
    let (t1, t2) = complete_frame(axis);
    let th = rng.random::<f32>() * half_angle;
    let az = rng.random::<f32>() * core::f32::consts::TAU;
    (axis * th.cos() + (t1 * az.cos() + t2 * az.sin()) * th.sin()).normalize()
}

/// Up to `grasps_per_object` antipodal candidates on object `index` and how many surface
/// points were tried. Worst case `grasps_per_object × attempts_per_grasp` ray pairs.
pub(crate) fn sample_jaw_grasps(
    scene: &GraspScene,
    index: usize,
    cfg: &GraspConfig,
    rng: &mut Pcg64,
) -> Vec<JawGrasp> {
    let obj = &scene.objects[index];
    let jaw = &cfg.jaw;
    let half_cone = cfg.contact.friction.atan();
    let max_axis_z = jaw.tilt_limit.sin();
    let mut out = Vec::with_capacity(jaw.grasps_per_object);
    for _ in 0..jaw.grasps_per_object * jaw.attempts_per_grasp {
        if out.len() >= jaw.grasps_per_object {
            break;
        }
        let Some((p1, n1)) = obj.sample_surface(rng) else {
            continue;
        };
        let v = sample_cone(rng, &-n1, half_cone);
        // The opposite contact: where the ray through the object leaves it.
        let Some(exit) = obj.exit(p1 + v * 1e-5, v, jaw.max_opening) else {
            continue;
        };
        let d = exit.point - p1;
        let width = d.norm();
        if !(MIN_WIDTH..=jaw.max_opening).contains(&width) {
            continue;
        }
        let axis = d / width;
        // Both contacts inside their friction cones about the line between them.
        if axis.dot(&-n1) < half_cone.cos() || axis.dot(&exit.normal) < half_cone.cos() {
            continue;
        }
        if axis.z.abs() > max_axis_z {
            continue;
        }
        let Some(approach) = top_down_approach(&axis) else {
            continue;
        };
        let centre = p1 + d * 0.5;
        out.push(JawGrasp {
            centre: centre.into(),
            axis: axis.into(),
            approach: approach.into(),
        });
    }
    out
}

/// Whether the open gripper collides at this grasp or along its approach.
pub(crate) fn jaw_grasp_collides(scene: &GraspScene, grasp: &JawGrasp, cfg: &JawConfig) -> bool {
    jaw_collides(
        &Point::from(grasp.centre),
        &Vector::from(grasp.axis),
        &Vector::from(grasp.approach),
        cfg,
        &Obstacles::all(&scene.bin_shapes, &scene.objects),
    )
}
