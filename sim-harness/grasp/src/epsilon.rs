//! Ferrari–Canny ε (the L1 "epsilon" metric Dex-Net 2.0 reports beside robust wrench
//! resistance): the distance from the origin of wrench space to the boundary of the convex
//! hull of the contacts' primitive wrenches, each of unit normal force; 0 when the origin is
//! not inside the hull (some wrench cannot be resisted at all).
//!
//! The wrenches are those of Dex-Net's `PointGraspMetrics3D.grasp_matrix`: per contact the
//! `cone_faces` generators `n + μ(t₁ cos θ + t₂ sin θ)` scaled by the normal force the closing
//! jaw applies (`normal_force_magnitude`, the cosine between closing direction and inward
//! normal), their torques about the centre of mass times a torque scaling, and with soft
//! fingers the two torsion generators `±γ n` per contact. The torsion limit γ is this
//! oracle's uniform-pressure disc `(2/3)·a·μ` (see `ContactConfig::patch_radius`), not
//! Dex-Net's `π a² μ`, so ε and wrench resistance share one contact model.
//!
//! How ε is computed, exactly and by hand: Dex-Net calls qhull, but the Rust qhull bindings
//! (`qhull` crate) generate their FFI with bindgen and so need libclang on every machine that
//! builds the workspace, and the pure-Rust `chull` computes determinants up to 4×4 only
//! (3-D hulls). The sets here are small (2·(faces + 2) = 20 wrenches with Dex-Net's 8 cone
//! faces), so the facets are enumerated directly: when the origin is inside the hull, every
//! facet is a hyperplane `a·x = 1` through six of the wrenches with `a·w ≤ 1` for all of
//! them, at distance `1/‖a‖` from the origin, and ε is the smallest such distance. Coplanar
//! generators (a contact's whole cone lies on the facet that bounds the squeeze) need no
//! special case: any six affinely independent points of a facet give its hyperplane.
//! Whether the origin is inside is decided first, by a linear program: it is iff the
//! wrenches span 6 dimensions and some strictly positive combination of them is zero.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT::NonnegativeConeT,
    SupportedConeT::ZeroConeT,
};
use parry3d::math::Vector;
use parry3d::na::{DMatrix, Matrix6, Vector6};

use crate::config::{ContactConfig, FerrariCannyConfig};
use crate::geometry::{complete_frame, PreparedObject, SurfaceHit};
use crate::jaw::cone_generator;
use crate::GraspError;

/// A wrench set whose centred points have a singular value below this fraction of the
/// largest spans less than 6 dimensions: its hull has no interior and ε = 0 (a hard-finger
/// pair, whose wrenches all have zero moment about the line through the contacts, is exactly
/// such a set up to rounding).
const FLAT_RATIO: f64 = 1e-9;

/// Relative slack of the "every wrench on the inner side" test of a candidate facet.
const SIDE_SLACK: f64 = 1e-9;

/// Largest wrench set accepted: the enumeration visits C(n, 6) six-point subsets
/// (C(48, 6) ≈ 1.2·10⁷, a few seconds; 20 wrenches, Dex-Net's setting, take 38 760).
pub const MAX_WRENCHES: usize = 48;

/// Ferrari–Canny ε of a wrench set: the largest radius of a ball about the origin inside
/// the convex hull of `wrenches`, 0 when the origin is not in its interior (fewer than 7
/// points, a set spanning less than 6 dimensions, or the origin outside or on the boundary).
///
/// Work: one singular-value decomposition, one small LP, and a 6×6 solve for each of the
/// C(n, 6) subsets of the n distinct wrenches (n ≤ [`MAX_WRENCHES`]).
pub fn wrench_hull_epsilon(wrenches: &[[f64; 6]]) -> Result<f64, GraspError> {
    if wrenches.iter().flatten().any(|v| !v.is_finite()) {
        return Err(GraspError::BadWrench("a wrench is not finite"));
    }
    let mut points: Vec<[f64; 6]> = Vec::with_capacity(wrenches.len());
    for w in wrenches {
        if !points.contains(w) {
            points.push(*w);
        }
    }
    if points.len() > MAX_WRENCHES {
        return Err(GraspError::BadWrench(
            "more distinct wrenches than the facet enumeration takes (48)",
        ));
    }
    if points.len() < 7 || is_flat(&points) || !origin_inside(&points)? {
        return Ok(0.0);
    }
    let w: Vec<Vector6<f64>> = points.iter().map(|p| Vector6::from(*p)).collect();
    let scale = w.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let mut best_norm: f64 = 0.0;
    let mut pick = [0_usize, 1, 2, 3, 4, 5];
    loop {
        let m = Matrix6::from_fn(|r, c| w[pick[r]][c]);
        if let Some(a) = m.lu().solve(&Vector6::repeat(1.0)) {
            let norm = a.norm();
            // Only a hyperplane farther from the origin than the best facet so far matters.
            if norm.is_finite() && norm > best_norm {
                let slack = SIDE_SLACK * (1.0 + norm * scale);
                if w.iter().all(|p| a.dot(p) <= 1.0 + slack) {
                    best_norm = norm;
                }
            }
        }
        if !next_subset(&mut pick, w.len()) {
            break;
        }
    }
    Ok(if best_norm > 0.0 {
        1.0 / best_norm
    } else {
        0.0
    })
}

/// Steps `pick` (strictly increasing indices below `n`) to the next subset in lexicographic
/// order; `false` after the last.
fn next_subset(pick: &mut [usize; 6], n: usize) -> bool {
    for i in (0..6).rev() {
        if pick[i] < n - 6 + i {
            pick[i] += 1;
            for j in i + 1..6 {
                pick[j] = pick[j - 1] + 1;
            }
            return true;
        }
    }
    false
}

/// Whether the points span less than 6 dimensions about their mean.
fn is_flat(points: &[[f64; 6]]) -> bool {
    let n = points.len() as f64;
    let mean = points.iter().fold([0.0; 6], |acc, w| {
        core::array::from_fn(|i| acc[i] + w[i] / n)
    });
    let m = DMatrix::from_fn(6, points.len(), |i, j| points[j][i] - mean[i]);
    let sv = m.singular_values();
    let (lo, hi) = sv.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), &s| {
        (lo.min(s), hi.max(s))
    });
    hi <= 0.0 || lo <= FLAT_RATIO * hi
}

/// Whether some combination `Σ λᵢ wᵢ = 0` with every `λᵢ ≥ 1` exists (the LP is feasible):
/// for a set spanning 6 dimensions, that is the origin lying inside the hull.
fn origin_inside(points: &[[f64; 6]]) -> Result<bool, GraspError> {
    let n = points.len();
    let p = CscMatrix::zeros((n, n));
    let q = vec![0.0; n];
    let (mut ri, mut ci, mut vi) = (Vec::new(), Vec::new(), Vec::new());
    for (j, w) in points.iter().enumerate() {
        for (i, &v) in w.iter().enumerate() {
            if v != 0.0 {
                ri.push(i);
                ci.push(j);
                vi.push(v);
            }
        }
        ri.push(6 + j);
        ci.push(j);
        vi.push(-1.0);
    }
    let a = CscMatrix::new_from_triplets(6 + n, n, ri, ci, vi);
    let mut b = vec![0.0; 6];
    b.extend(core::iter::repeat_n(-1.0, n));
    let cones = [ZeroConeT(6), NonnegativeConeT(n)];
    let settings = DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings)
        .map_err(|_| GraspError::BadWrench("the interior test could not be set up"))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(true),
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => Ok(false),
        _ => Err(GraspError::BadWrench("the interior test did not converge")),
    }
}

/// The primitive wrenches of a two-finger grasp with contacts `hits` (outward normals, object
/// frame) closed along `axis` (the first jaw moves along `+axis`, the second along `−axis`).
pub(crate) fn jaw_wrenches(
    obj: &PreparedObject,
    hits: &[SurfaceHit; 2],
    axis: &Vector<f32>,
    friction: f32,
    contact: &ContactConfig,
    fc: &FerrariCannyConfig,
) -> Vec<[f64; 6]> {
    let s = fc
        .torque_scaling
        .unwrap_or(1.0 / f64::from(obj.length_scale));
    let mu = f64::from(friction);
    let faces = contact.cone_faces;
    let gamma = contact.torsion_per_newton(mu);
    let com = obj.com.coords.cast::<f64>();
    let mut out = Vec::with_capacity(2 * (faces + 2));
    for (hit, closing) in hits.iter().zip([*axis, -axis]) {
        let n_in = -hit.normal;
        let (t1, t2) = complete_frame(&n_in);
        let (n, t1, t2) = (n_in.cast::<f64>(), t1.cast::<f64>(), t2.cast::<f64>());
        // Dex-Net's `normal_force_magnitude`: what a unit closing force presses along n.
        let press = closing.cast::<f64>().dot(&n).max(0.0);
        let r = hit.point.coords.cast::<f64>() - com;
        for i in 0..faces {
            let f = cone_generator(&n, &t1, &t2, mu, i, faces) * press;
            let tau = r.cross(&f) * s;
            out.push([f.x, f.y, f.z, tau.x, tau.y, tau.z]);
        }
        if fc.soft_fingers {
            for sign in [1.0, -1.0] {
                let tau = n * (sign * gamma * press * s);
                out.push([0.0, 0.0, 0.0, tau.x, tau.y, tau.z]);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit(i: usize, v: f64) -> [f64; 6] {
        let mut w = [0.0; 6];
        w[i] = v;
        w
    }

    /// The cross-polytope ±e_i: its facets are the planes Σ±x_i = 1, at distance 1/√6.
    #[test]
    fn cross_polytope_has_inradius_one_over_root_six() {
        let pts: Vec<[f64; 6]> = (0..6).flat_map(|i| [unit(i, 1.0), unit(i, -1.0)]).collect();
        let eps = wrench_hull_epsilon(&pts).unwrap();
        assert!((eps - 1.0 / 6.0_f64.sqrt()).abs() < 1e-12, "{eps}");
    }

    /// The cross-polytope with the centres of 20 of its facets added: seven points on each
    /// of those facets, which stays exact (ε = 1/√6).
    #[test]
    fn coplanar_points_on_facets_leave_epsilon_unchanged() {
        let mut pts: Vec<[f64; 6]> = (0..6).flat_map(|i| [unit(i, 1.0), unit(i, -1.0)]).collect();
        pts.extend((0..20_u32).map(|b| {
            core::array::from_fn(|i| {
                if b >> i & 1 == 1 {
                    1.0 / 6.0
                } else {
                    -1.0 / 6.0
                }
            })
        }));
        let eps = wrench_hull_epsilon(&pts).unwrap();
        assert!((eps - 1.0 / 6.0_f64.sqrt()).abs() < 1e-12, "{eps}");
    }

    /// Shifted along x by d, the cross-polytope's nearest facet to the origin is at
    /// (1 − d)/√6; past d = 1 the origin is outside and ε = 0.
    #[test]
    fn shifted_cross_polytope() {
        for (d, want) in [(0.5, 0.5 / 6.0_f64.sqrt()), (1.0, 0.0), (1.5, 0.0)] {
            let pts: Vec<[f64; 6]> = (0..6)
                .flat_map(|i| [unit(i, 1.0), unit(i, -1.0)])
                .map(|mut w| {
                    w[0] += d;
                    w
                })
                .collect();
            let eps = wrench_hull_epsilon(&pts).unwrap();
            assert!((eps - want).abs() < 1e-12, "shift {d}: {eps}, want {want}");
        }
    }

    /// A set with no extent along one axis (here τ_z) has no interior: ε = 0, whatever its
    /// size in the other five.
    #[test]
    fn flat_set_and_too_few_points_give_zero() {
        let flat: Vec<[f64; 6]> = (0..5).flat_map(|i| [unit(i, 1.0), unit(i, -1.0)]).collect();
        assert_eq!(wrench_hull_epsilon(&flat).unwrap(), 0.0);
        let few: Vec<[f64; 6]> = (0..6).map(|i| unit(i, 1.0)).collect();
        assert_eq!(wrench_hull_epsilon(&few).unwrap(), 0.0);
        assert_eq!(wrench_hull_epsilon(&[]).unwrap(), 0.0);
    }

    #[test]
    fn non_finite_wrench_is_refused() {
        let mut pts: Vec<[f64; 6]> = (0..6).flat_map(|i| [unit(i, 1.0), unit(i, -1.0)]).collect();
        pts[3][2] = f64::NAN;
        assert!(matches!(
            wrench_hull_epsilon(&pts),
            Err(GraspError::BadWrench(_))
        ));
    }
}
