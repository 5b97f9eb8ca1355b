//! Parallel-jaw grasps (Dex-Net 2.0): antipodal sampling, contacts, soft-finger wrench.

use parry3d::math::{Point, Vector};
use parry3d::na::Vector3;
use rand::Rng;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use crate::collision::{jaw_closing_collides, jaw_collides, Obstacles};
use crate::config::{ContactConfig, FerrariCannyConfig, GraspConfig, JawConfig};
use crate::epsilon::{jaw_wrenches, wrench_hull_epsilon};
use crate::geometry::{complete_frame, PreparedObject, SurfaceHit};
use crate::robust::Perturbation;
use crate::wrench::{Limit, WrenchProblem};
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

/// Generator `i` of `faces` of the linearised friction cone about the inward normal `n`
/// (tangents `t1`, `t2`): unit normal part, tangential part μ.
pub(crate) fn cone_generator(
    n: &Vector3<f64>,
    t1: &Vector3<f64>,
    t2: &Vector3<f64>,
    mu: f64,
    i: usize,
    faces: usize,
) -> Vector3<f64> {
    let th = core::f64::consts::TAU * i as f64 / faces as f64;
    n + (t1 * th.cos() + t2 * th.sin()) * mu
}

/// The soft-finger contact-force problem of two contacts (`hits`, outward normals) on
/// an object whose gravity points along `gravity` (unit, object frame).
pub(crate) fn jaw_problem(
    obj: &PreparedObject,
    hits: &[SurfaceHit; 2],
    gravity: &Vector<f32>,
    friction: f32,
    contact: &ContactConfig,
    jaw: &JawConfig,
) -> WrenchProblem {
    let s = 1.0 / f64::from(obj.length_scale);
    let mu = f64::from(friction);
    let faces = contact.cone_faces;
    // Soft finger: |τ_n| ≤ γ f_n with γ = (2/3)·a·μ (uniform pressure on a disc of radius a).
    let gamma = contact.torsion_per_newton(mu);
    let com = obj.com.coords.cast::<f64>();
    let mut columns = Vec::with_capacity(2 * (faces + 2));
    let mut limits = Vec::with_capacity(2 * (faces + 4));
    for hit in hits {
        let n_in = -hit.normal;
        let (t1, t2) = complete_frame(&n_in);
        let (n, t1, t2) = (n_in.cast::<f64>(), t1.cast::<f64>(), t2.cast::<f64>());
        let r = hit.point.coords.cast::<f64>() - com;
        let first = columns.len();
        for i in 0..faces {
            let f = cone_generator(&n, &t1, &t2, mu, i, faces);
            let tau = r.cross(&f) * s;
            columns.push([f.x, f.y, f.z, tau.x, tau.y, tau.z]);
        }
        for sign in [1.0, -1.0] {
            let tau = n * (sign * gamma * s);
            columns.push([0.0, 0.0, 0.0, tau.x, tau.y, tau.z]);
        }
        let cone: Vec<usize> = (first..first + faces).collect();
        let tors = [first + faces, first + faces + 1];
        for j in first..first + faces + 2 {
            limits.push(Limit {
                terms: vec![(j, -1.0)],
                bound: 0.0,
            });
        }
        // Torsion weights bounded by the normal force Σα (each cone generator has unit normal part).
        let mut t: Vec<(usize, f64)> = tors.iter().map(|&j| (j, 1.0)).collect();
        t.extend(cone.iter().map(|&j| (j, -1.0)));
        limits.push(Limit {
            terms: t,
            bound: 0.0,
        });
        limits.push(Limit {
            terms: cone.iter().map(|&j| (j, 1.0)).collect(),
            bound: f64::from(jaw.finger_force_limit),
        });
    }
    WrenchProblem::against_gravity(columns, limits, obj, gravity, contact)
}

/// A certificate that the grasp resists, found without the QP: the minimum-norm contact
/// forces and torsions that balance gravity exactly, plus a squeeze along the line between
/// the contacts (which adds no net wrench), searched over the squeeze for one that meets
/// every cone face, torsion and force limit of [`jaw_problem`]. `true` is exact (the point
/// is admissible for the same polyhedral model); `false` proves nothing and the caller
/// falls back to the QP.
pub(crate) fn squeeze_certificate(
    obj: &PreparedObject,
    hits: &[SurfaceHit; 2],
    gravity: &Vector<f32>,
    friction: f32,
    contact: &ContactConfig,
    jaw: &JawConfig,
) -> bool {
    use parry3d::na::{Matrix6, SMatrix, Vector6};
    let com = obj.com.coords.cast::<f64>();
    let p = hits.map(|h| h.point.coords.cast::<f64>());
    let n = hits.map(|h| (-h.normal).cast::<f64>());
    let Some(u) = (p[1] - p[0]).try_normalize(1e-12) else {
        return false;
    };
    // Columns: f1 (3), f2 (3), torsion τ1 about n1, τ2 about n2.
    let mut a = SMatrix::<f64, 6, 8>::zeros();
    for k in 0..2 {
        let r = p[k] - com;
        for i in 0..3 {
            let e = Vector3::ith(i, 1.0);
            let tau = r.cross(&e);
            a.fixed_view_mut::<3, 1>(0, 3 * k + i).copy_from(&e);
            a.fixed_view_mut::<3, 1>(3, 3 * k + i).copy_from(&tau);
        }
        a.fixed_view_mut::<3, 1>(3, 6 + k).copy_from(&n[k]);
    }
    let weight = f64::from(obj.mass) * f64::from(contact.gravity);
    let g = gravity.cast::<f64>() * weight;
    let t = Vector6::new(-g.x, -g.y, -g.z, 0.0, 0.0, 0.0);
    let aat: Matrix6<f64> = a * a.transpose();
    let Some(y) = aat.lu().solve(&t) else {
        return false;
    };
    let x = a.transpose() * y;
    let mu = f64::from(friction);
    let faces = contact.cone_faces;
    let gamma = contact.torsion_per_newton(mu);
    let inscribed = mu * (core::f64::consts::PI / faces as f64).cos();
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    // Adds the constraint c0 + c1·s ≤ 0 on the squeeze s (newtons).
    let mut add = |c0: f64, c1: f64| {
        let slack = 1e-12 * (1.0 + weight);
        if c1.abs() < 1e-15 {
            if c0 > slack {
                hi = f64::NEG_INFINITY;
            }
        } else if c1 > 0.0 {
            hi = hi.min((slack - c0) / c1);
        } else {
            lo = lo.max((slack - c0) / c1);
        }
    };
    for k in 0..2 {
        let f0 = Vector3::new(x[3 * k], x[3 * k + 1], x[3 * k + 2]);
        let d = if k == 0 { u } else { -u };
        let (t1, t2) = complete_frame(&hits[k].normal.map(|v| -v));
        let (t1, t2) = (t1.cast::<f64>(), t2.cast::<f64>());
        let (a0, a1) = (f0.dot(&n[k]), d.dot(&n[k]));
        for e in 0..faces {
            let phi = core::f64::consts::TAU * (e as f64 + 0.5) / faces as f64;
            let c = t1 * phi.cos() + t2 * phi.sin();
            // Tangential part on the face normal within the polygon's inscribed radius.
            add(f0.dot(&c) - inscribed * a0, d.dot(&c) - inscribed * a1);
        }
        let tau = x[6 + k];
        add(tau.abs() - gamma * a0, -gamma * a1);
        add(a0 - f64::from(jaw.finger_force_limit), a1);
    }
    lo <= hi
}

/// An exact rejection found without the QP: forces at the two contacts lie on the line
/// through them and have no torque about it, so only the fingers' torsion (at most
/// `γ·f_max` each, projected on the line) can cancel the weight's torque about that line.
/// `true` when the shortfall alone puts the QP's scaled residual above twice `tol`;
/// `false` proves nothing.
pub(crate) fn line_torque_rejects(
    obj: &PreparedObject,
    hits: &[SurfaceHit; 2],
    gravity: &Vector<f32>,
    friction: f32,
    contact: &ContactConfig,
    jaw: &JawConfig,
    tol: f64,
) -> bool {
    let p = hits.map(|h| h.point.coords.cast::<f64>());
    let Some(u) = (p[1] - p[0]).try_normalize(1e-12) else {
        return false;
    };
    let weight = f64::from(obj.mass) * f64::from(contact.gravity);
    let arm = obj.com.coords.cast::<f64>() - p[0];
    let need = arm.cross(&(gravity.cast::<f64>() * weight)).dot(&u).abs();
    let gamma = contact.torsion_per_newton(f64::from(friction));
    let reach: f64 = hits
        .iter()
        .map(|h| h.normal.cast::<f64>().dot(&u).abs())
        .sum();
    let can = gamma * f64::from(jaw.finger_force_limit) * reach;
    (need - can) / f64::from(obj.length_scale) > 2.0 * tol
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
    if squeeze_certificate(obj, &hits, &gravity, pert.friction, &cfg.contact, &cfg.jaw) {
        return Trial::Resists;
    }
    let tol = cfg.contact.residual_tolerance * f64::from(obj.mass) * f64::from(cfg.contact.gravity);
    let (contact, jaw) = (&cfg.contact, &cfg.jaw);
    if line_torque_rejects(obj, &hits, &gravity, pert.friction, contact, jaw, tol) {
        return Trial::Fails;
    }
    let prob = jaw_problem(obj, &hits, &gravity, pert.friction, &cfg.contact, &cfg.jaw);
    match prob.min_residual() {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robust::{rng_for, Stream};
    use crate::shapes::{cuboid, cylinder};
    use crate::{BinBox, GraspScene};

    /// The squeeze certificate never claims a grasp the QP rejects, and it decides most
    /// resisting trials of good grasps (which is what makes it worth having); the line-torque
    /// rejection never refuses a grasp the QP accepts.
    #[test]
    fn squeeze_certificate_agrees_with_the_qp() {
        let bin = BinBox {
            min: [0.0, 0.0],
            max: [0.4, 0.3],
            wall_height: 0.12,
        };
        let objs = [
            cuboid(1, [0.1, 0.1, 0.02], [0.02, 0.015, 0.02], 0.3, 1000.0),
            cylinder(
                2,
                [0.25, 0.15, 0.02],
                0.02,
                0.04,
                [1.0, 1.0, 0.0],
                32,
                1000.0,
            ),
        ];
        let scene = GraspScene::new(&objs, bin).unwrap();
        let cfg = GraspConfig::default();
        let (mut both, mut qp_only, mut trials, mut rejections) = (0, 0, 0, 0);
        for index in 0..scene.len() {
            let obj = &scene.objects[index];
            let mut rng = rng_for(3, Stream::JawSampling, index, 0);
            for g in sample_jaw_grasps(&scene, index, &cfg, &mut rng)
                .iter()
                .take(40)
            {
                let mut rng = rng_for(3, Stream::JawRobust, index, 0);
                for _ in 0..10 {
                    let pert = Perturbation::sample(&mut rng, &cfg.robust, &cfg.contact);
                    let (c, [axis, _], gravity) =
                        pert.apply(&Point::from(g.centre), [Vector::from(g.axis); 2], &obj.com);
                    let Some(hits) = close_jaws(obj, &c, &axis, cfg.jaw.max_opening) else {
                        continue;
                    };
                    trials += 1;
                    let tol = cfg.contact.residual_tolerance * f64::from(obj.mass) * 9.81;
                    let cert = squeeze_certificate(
                        obj,
                        &hits,
                        &gravity,
                        pert.friction,
                        &cfg.contact,
                        &cfg.jaw,
                    );
                    let prob =
                        jaw_problem(obj, &hits, &gravity, pert.friction, &cfg.contact, &cfg.jaw);
                    let r = prob.min_residual().unwrap();
                    let rejected = line_torque_rejects(
                        obj,
                        &hits,
                        &gravity,
                        pert.friction,
                        &cfg.contact,
                        &cfg.jaw,
                        tol,
                    );
                    if rejected {
                        assert!(r > tol, "line-torque rejection but QP residual {r}");
                        rejections += 1;
                    }
                    if cert {
                        // The QP accepts it (its interior-point residual is within tolerance).
                        assert!(r <= tol, "certificate but QP residual {r} > {tol}");
                        both += 1;
                    } else if r <= tol {
                        qp_only += 1;
                    }
                }
            }
        }
        eprintln!("{trials} trials: certificate {both}, QP only {qp_only}, rejected {rejections}");
        assert!(trials > 200, "{trials}");
        assert!(both > 4 * qp_only, "certificate {both}, QP only {qp_only}");
    }
}
