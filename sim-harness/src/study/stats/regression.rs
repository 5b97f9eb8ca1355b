//! Robust (Huber) regression of a metric on policy with heap fixed effects.

use alloc::collections::BTreeMap;

use nalgebra::{DMatrix, DVector};
use statrs::distribution::{ContinuousCDF, StudentsT};

use super::{validate_policies, Observation, StatsError};

/// One policy's effect relative to the baseline.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Coefficient {
    /// The policy index (1.., the baseline 0 is the reference).
    pub policy: usize,
    /// Estimated difference from the baseline, in the metric's units.
    pub estimate: f64,
    /// Huber sandwich standard error of the estimate.
    pub se: f64,
    /// estimate / se.
    pub t: f64,
    /// Two-sided p-value from Student's t with n - p_params degrees of freedom.
    pub p: f64,
}

/// Result of [`robust_fixed_effects`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Regression {
    /// Coefficients of policies 1..policies, in policy order.
    pub coefficients: Vec<Coefficient>,
    /// Observations used (those of heaps with at least two observations).
    pub observations: usize,
    /// Heaps used (with at least two observations each).
    pub heaps: usize,
    /// Final robust scale: the normalised MAD of the residuals about zero.
    pub scale: f64,
    /// IRLS iterations after the starting least-squares fit.
    pub iterations: usize,
}

/// Huber's tuning constant: 95 % efficiency at the normal distribution.
pub const HUBER_T: f64 = 1.345;
/// Cap on the IRLS iterations of [`robust_fixed_effects`].
pub const MAX_IRLS_ITERATIONS: usize = 1000;
/// Φ⁻¹(3/4): MAD / this estimates σ for normal residuals.
const MAD_NORMAL: f64 = 0.674_489_750_196_081_7;
/// Relative change of coefficients and scale at which IRLS stops.
const IRLS_TOLERANCE: f64 = 1e-12;

/// Observations grouped by heap, heaps with one observation dropped.
struct Design {
    y: Vec<f64>,
    /// Policy index of each observation.
    policy: Vec<usize>,
    /// Index ranges of the heaps in `y`.
    groups: Vec<core::ops::Range<usize>>,
    /// Policy dummies, i.e. policies - 1.
    q: usize,
}

impl Design {
    /// The heap-demeaned dummies x̃ (row i, column m: [policy_i = m + 1] minus the weighted
    /// share of policy m + 1 in the heap) and the demeaned y. With a full set of heap dummies the
    /// weighted least-squares coefficients of the policies are exactly those of the demeaned
    /// problem (Frisch-Waugh-Lovell), so the heaps never enter the solve.
    fn demean(&self, w: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
        let n = self.y.len();
        let mut x = DMatrix::<f64>::zeros(n, self.q);
        let mut y = DVector::<f64>::zeros(n);
        let mut share = vec![0.0; self.q];
        for g in &self.groups {
            let mut wsum = 0.0;
            let mut wy = 0.0;
            share.iter_mut().for_each(|s| *s = 0.0);
            for i in g.clone() {
                wsum += w[i];
                wy += w[i] * self.y[i];
                if self.policy[i] > 0 {
                    share[self.policy[i] - 1] += w[i];
                }
            }
            let ybar = wy / wsum;
            for s in &mut share {
                *s /= wsum;
            }
            for i in g.clone() {
                y[i] = self.y[i] - ybar;
                for (m, s) in share.iter().enumerate() {
                    let d = if self.policy[i] == m + 1 { 1.0 } else { 0.0 };
                    x[(i, m)] = d - s;
                }
            }
        }
        (x, y)
    }

    /// Weighted least squares with heap fixed effects: the policy coefficients and the residuals.
    fn wls(&self, w: &[f64]) -> Result<(DVector<f64>, Vec<f64>), StatsError> {
        let (x, y) = self.demean(w);
        let mut xtwx = DMatrix::<f64>::zeros(self.q, self.q);
        let mut xtwy = DVector::<f64>::zeros(self.q);
        for i in 0..self.y.len() {
            for a in 0..self.q {
                let wa = w[i] * x[(i, a)];
                xtwy[a] += wa * y[i];
                for b in 0..self.q {
                    xtwx[(a, b)] += wa * x[(i, b)];
                }
            }
        }
        let beta = xtwx
            .cholesky()
            .ok_or_else(|| StatsError::SingularDesign {
                reason: "the weighted normal equations are not positive definite".into(),
            })?
            .solve(&xtwy);
        let fitted = &x * &beta;
        let resid = (0..self.y.len()).map(|i| y[i] - fitted[i]).collect();
        Ok((beta, resid))
    }
}

/// Normalised MAD about zero (statsmodels' RLM scale, `mad(resid, center=0)`).
fn mad_scale(resid: &[f64]) -> f64 {
    let mut a: Vec<f64> = resid.iter().map(|r| r.abs()).collect();
    a.sort_by(f64::total_cmp);
    let n = a.len();
    let median = if n % 2 == 1 {
        a[n / 2]
    } else {
        0.5 * (a[n / 2 - 1] + a[n / 2])
    };
    median / MAD_NORMAL
}

fn huber_weight(u: f64) -> f64 {
    if u.abs() <= HUBER_T {
        1.0
    } else {
        HUBER_T / u.abs()
    }
}

/// Robust linear regression of value on policy dummies (policy 0 = baseline is the reference)
/// controlling for heap fixed effects, as the paper's "robust linear regressions ... controlling
/// for differences between heaps".
///
/// Model: value = α_heap + β_policy + e, β_0 = 0. Huber M-estimator (tuning constant
/// [`HUBER_T`] = 1.345) with scale s = MAD(residuals about 0) / Φ⁻¹(3/4), fitted by iteratively
/// reweighted least squares exactly as statsmodels' `RLM(y, [heap dummies, policy dummies],
/// HuberT()).fit(cov="H1")`: start from OLS, then repeat {weights w = min(1, c / |r / s|),
/// weighted LS, new s from the new residuals} until the coefficients and s change by less than
/// 1e-12 relative, at most [`MAX_IRLS_ITERATIONS`] times. Each weighted LS eliminates the heap
/// effects exactly by weighted demeaning within each heap (no dense heap dummies), so the cost
/// is O(n k²) per iteration.
///
/// Standard errors: Huber's (1981) covariance, statsmodels' "H1":
/// Cov(β) = K² · [Σ ψ(r_i/s)² / (n - p)] · s² / [(1/n) Σ ψ'(r_i/s)]² · (XᵀX)⁻¹_ββ, with
/// K = 1 + (p/n) · Var(ψ') / mean(ψ')² (population variance), p = (k - 1) + heaps parameters,
/// and (XᵀX)⁻¹_ββ the policy block of the unweighted inverse, i.e. (X̃ᵀX̃)⁻¹ of the
/// unweighted heap-demeaned dummies. t = β / se; p two-sided from Student's t with n - p
/// degrees of freedom (statsmodels uses the normal here; the difference is negligible for the
/// study's n).
///
/// Heaps with a single observation are dropped: their own effect fits them exactly, so they carry
/// no information on the policies, and their zero residuals would shrink the MAD scale.
///
/// Refuses fewer than 2 policies, bad values, no residual degrees of freedom, a policy effect
/// that the data cannot identify (singular design), a zero MAD scale, or no convergence.
// No crate does robust regression with fixed effects, so this one is ours.
pub fn robust_fixed_effects(
    obs: &[Observation],
    policies: usize,
) -> Result<Regression, StatsError> {
    validate_policies(obs, policies, 2)?;
    let mut by_heap: BTreeMap<u64, Vec<usize>> = BTreeMap::new();
    for (i, o) in obs.iter().enumerate() {
        by_heap.entry(o.heap).or_default().push(i);
    }
    let mut design = Design {
        y: Vec::with_capacity(obs.len()),
        policy: Vec::with_capacity(obs.len()),
        groups: Vec::with_capacity(by_heap.len()),
        q: policies - 1,
    };
    for members in by_heap.values().filter(|m| m.len() >= 2) {
        let start = design.y.len();
        for &i in members {
            design.y.push(obs[i].value);
            design.policy.push(obs[i].policy);
        }
        design.groups.push(start..design.y.len());
    }
    let n = design.y.len();
    let heaps = design.groups.len();
    let q = design.q;
    let params = q + heaps;
    if n <= params {
        return Err(StatsError::TooFewObservations {
            observations: n,
            parameters: params,
        });
    }
    let xtx_inv = unweighted_inverse(&design)?;
    // Exactly additive data leave residuals of rounding size, not zero: a scale below this is
    // treated as zero.
    let (_, y_within) = design.demean(&vec![1.0; n]);
    let tiny_scale = 1e-12 * y_within.amax();

    let mut w = vec![1.0; n];
    let (mut beta, mut resid) = design.wls(&w)?;
    let mut scale = mad_scale(&resid);
    let mut iterations = 0;
    loop {
        if scale <= tiny_scale {
            return Err(StatsError::ZeroScale);
        }
        if iterations == MAX_IRLS_ITERATIONS {
            return Err(StatsError::NotConverged { iterations });
        }
        for (wi, r) in w.iter_mut().zip(&resid) {
            *wi = huber_weight(r / scale);
        }
        let (next_beta, next_resid) = design.wls(&w)?;
        let next_scale = mad_scale(&next_resid);
        iterations += 1;
        let size = 1.0 + next_beta.amax();
        let step = (&next_beta - &beta).amax();
        let scale_step = (next_scale - scale).abs();
        beta = next_beta;
        resid = next_resid;
        scale = next_scale;
        if step <= IRLS_TOLERANCE * size && scale_step <= IRLS_TOLERANCE * scale {
            break;
        }
    }
    if scale <= tiny_scale {
        return Err(StatsError::ZeroScale);
    }

    // Huber (1981) / statsmodels H1 sandwich covariance of the policy coefficients.
    let nf = n as f64;
    let df_resid = (n - params) as f64;
    let mut ss_psi = 0.0;
    let mut s_dpsi = 0.0;
    for r in &resid {
        let u = r / scale;
        let inside = u.abs() <= HUBER_T;
        let psi = if inside { u } else { HUBER_T * u.signum() };
        ss_psi += psi * psi;
        if inside {
            s_dpsi += 1.0;
        }
    }
    let m = s_dpsi / nf;
    // ψ' is 0 or 1, so its population variance is m (1 - m).
    let var_dpsi = m * (1.0 - m);
    // The MAD puts half the |r / s| below 0.6745 < c, so m >= 1/2; guarded, not assumed.
    if m <= 0.0 {
        return Err(StatsError::SingularDesign {
            reason:
                "no residual lies within the Huber threshold, so the H1 covariance is undefined"
                    .into(),
        });
    }
    let k_corr = 1.0 + params as f64 / nf * var_dpsi / (m * m);
    let factor = k_corr * k_corr * (ss_psi / df_resid) * scale * scale / (m * m);
    let t_dist =
        StudentsT::new(0.0, 1.0, df_resid).map_err(|e| StatsError::Distribution(e.to_string()))?;
    let coefficients = (0..q)
        .map(|j| {
            let estimate = beta[j];
            let se = (factor * xtx_inv[(j, j)]).sqrt();
            let t = estimate / se;
            Coefficient {
                policy: j + 1,
                estimate,
                se,
                t,
                p: 2.0 * t_dist.sf(t.abs()),
            }
        })
        .collect();
    Ok(Regression {
        coefficients,
        observations: n,
        heaps,
        scale,
        iterations,
    })
}

/// (X̃ᵀX̃)⁻¹ of the unweighted heap-demeaned policy dummies, after checking that every policy
/// effect is identified.
fn unweighted_inverse(design: &Design) -> Result<DMatrix<f64>, StatsError> {
    let ones = vec![1.0; design.y.len()];
    let (x, _) = design.demean(&ones);
    let xtx = x.transpose() * &x;
    let q = design.q;
    let mut inv_sqrt_diag = vec![0.0; q];
    for (j, d) in inv_sqrt_diag.iter_mut().enumerate() {
        // A policy absent from every used heap, or alone in each, has a zero demeaned column.
        if xtx[(j, j)] <= 1e-12 {
            return Err(StatsError::SingularDesign {
                reason: format!(
                    "policy {} never appears in a heap beside another policy",
                    j + 1
                ),
            });
        }
        *d = 1.0 / xtx[(j, j)].sqrt();
    }
    // Collinearity shows as a tiny eigenvalue of the correlation-scaled matrix.
    let corr = DMatrix::from_fn(q, q, |a, b| {
        xtx[(a, b)] * inv_sqrt_diag[a] * inv_sqrt_diag[b]
    });
    let min_eigen = corr.symmetric_eigenvalues().min();
    if min_eigen.is_nan() || min_eigen <= 1e-10 {
        return Err(StatsError::SingularDesign {
            reason: "the policy dummies are collinear with the heap effects \
                     (is the baseline policy observed beside the others?)"
                .into(),
        });
    }
    xtx.cholesky()
        .map(|c| c.inverse())
        .ok_or_else(|| StatsError::SingularDesign {
            reason: "the policy normal equations are not positive definite".into(),
        })
}
