//! Whether bounded forces at two jaw contacts hold an object against gravity: the soft-finger
//! QP (Dex-Net 2.0's wrench resistance), and the exact shortcuts tried before it (a squeeze
//! that balances gravity, a torque about the contact line no torsion can cancel).

use parry3d::math::Vector;
use parry3d::na::Vector3;

use crate::config::{ContactConfig, GraspConfig, JawConfig};
use crate::geometry::{complete_frame, PreparedObject, SurfaceHit};
use crate::wrench::{Limit, WrenchProblem};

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

/// Two jaw contacts on an object in one (perturbed) world: what the force checks read.
pub(crate) struct JawContacts<'a> {
    /// The object, in its own frame.
    pub obj: &'a PreparedObject,
    /// The contacts, outward normals.
    pub hits: &'a [SurfaceHit; 2],
    /// Unit direction of gravity, object frame.
    pub gravity: &'a Vector<f32>,
    /// Friction coefficient at the contacts.
    pub friction: f32,
    /// The contact model.
    pub contact: &'a ContactConfig,
    /// The gripper.
    pub jaw: &'a JawConfig,
}

impl<'a> JawContacts<'a> {
    /// The contacts `hits` on `obj` under the contact model and gripper of `cfg`.
    pub(crate) fn new(
        obj: &'a PreparedObject,
        hits: &'a [SurfaceHit; 2],
        gravity: &'a Vector<f32>,
        friction: f32,
        cfg: &'a GraspConfig,
    ) -> Self {
        Self {
            obj,
            hits,
            gravity,
            friction,
            contact: &cfg.contact,
            jaw: &cfg.jaw,
        }
    }

    /// The soft-finger contact-force problem of the two contacts against gravity.
    pub(crate) fn problem(&self) -> WrenchProblem {
        let s = 1.0 / f64::from(self.obj.length_scale);
        let mu = f64::from(self.friction);
        let faces = self.contact.cone_faces;
        // Soft finger: |τ_n| ≤ γ f_n with γ = (2/3)·a·μ (uniform pressure on a disc of radius a).
        let gamma = self.contact.torsion_per_newton(mu);
        let com = self.obj.com.coords.cast::<f64>();
        let mut columns = Vec::with_capacity(2 * (faces + 2));
        let mut limits = Vec::with_capacity(2 * (faces + 4));
        for hit in self.hits {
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
                bound: f64::from(self.jaw.finger_force_limit),
            });
        }
        WrenchProblem::against_gravity(columns, limits, self.obj, self.gravity, self.contact)
    }

    /// A certificate that the grasp resists, found without the QP: the minimum-norm contact
    /// forces and torsions that balance gravity exactly, plus a squeeze along the line between
    /// the contacts (which adds no net wrench), searched over the squeeze for one that meets
    /// every cone face, torsion and force limit of [`Self::problem`]. `true` is exact (the point
    /// is admissible for the same polyhedral model); `false` proves nothing and the caller
    /// falls back to the QP.
    pub(crate) fn squeeze_certificate(&self) -> bool {
        use parry3d::na::{Matrix6, SMatrix, Vector6};
        let com = self.obj.com.coords.cast::<f64>();
        let p = self.hits.map(|h| h.point.coords.cast::<f64>());
        let n = self.hits.map(|h| (-h.normal).cast::<f64>());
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
        let weight = f64::from(self.obj.mass) * f64::from(self.contact.gravity);
        let g = self.gravity.cast::<f64>() * weight;
        let t = Vector6::new(-g.x, -g.y, -g.z, 0.0, 0.0, 0.0);
        let aat: Matrix6<f64> = a * a.transpose();
        let Some(y) = aat.lu().solve(&t) else {
            return false;
        };
        let x = a.transpose() * y;
        let mu = f64::from(self.friction);
        let faces = self.contact.cone_faces;
        let gamma = self.contact.torsion_per_newton(mu);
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
            let (t1, t2) = complete_frame(&self.hits[k].normal.map(|v| -v));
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
            add(a0 - f64::from(self.jaw.finger_force_limit), a1);
        }
        lo <= hi
    }

    /// An exact rejection found without the QP: forces at the two contacts lie on the line
    /// through them and have no torque about it, so only the fingers' torsion (at most
    /// `γ·f_max` each, projected on the line) can cancel the weight's torque about that line.
    /// `true` when the shortfall alone puts the QP's scaled residual above twice `tol`;
    /// `false` proves nothing.
    pub(crate) fn line_torque_rejects(&self, tol: f64) -> bool {
        let p = self.hits.map(|h| h.point.coords.cast::<f64>());
        let Some(u) = (p[1] - p[0]).try_normalize(1e-12) else {
            return false;
        };
        let weight = f64::from(self.obj.mass) * f64::from(self.contact.gravity);
        let arm = self.obj.com.coords.cast::<f64>() - p[0];
        let need = arm
            .cross(&(self.gravity.cast::<f64>() * weight))
            .dot(&u)
            .abs();
        let gamma = self.contact.torsion_per_newton(f64::from(self.friction));
        let reach: f64 = self
            .hits
            .iter()
            .map(|h| h.normal.cast::<f64>().dot(&u).abs())
            .sum();
        let can = gamma * f64::from(self.jaw.finger_force_limit) * reach;
        (need - can) / f64::from(self.obj.length_scale) > 2.0 * tol
    }
}

#[cfg(test)]
mod tests {
    use parry3d::math::Point;

    use super::*;
    use crate::jaw::{close_jaws, sample_jaw_grasps};
    use crate::robust::{rng_for, Perturbation, Stream};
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
                    let forces = JawContacts::new(obj, &hits, &gravity, pert.friction, &cfg);
                    let cert = forces.squeeze_certificate();
                    let r = forces.problem().min_residual().unwrap();
                    let rejected = forces.line_torque_rejects(tol);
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
