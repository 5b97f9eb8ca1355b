//! Statistics of the study (§VI): per-policy means and standard errors (Fig. 2 and 3), one-way
//! repeated-measures ANOVA over heaps, and robust regression with heap fixed effects.
//!
//! Every function validates its input once (finite values, policy indices in range) and returns a
//! [`StatsError`] instead of panicking. Results depend only on the observations and their order,
//! never on hashing: heaps are grouped with a `BTreeMap` and every sum runs in a fixed order.

use alloc::collections::BTreeMap;

use nalgebra::{DMatrix, DVector};
use statrs::distribution::{ContinuousCDF, FisherSnedecor, StudentsT};

/// One measurement: a heap (subject), a policy (treatment index, 0 = the baseline), a value.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Observation {
    /// The heap (subject) the push was rolled out on.
    pub heap: u64,
    /// The policy (treatment) index; 0 is the baseline.
    pub policy: usize,
    /// The measured metric (e.g. a §IV gain), in the metric's own units.
    pub value: f64,
}

/// Mean and standard error of the mean of one policy.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Summary {
    /// The policy index.
    pub policy: usize,
    /// Number of observations of the policy.
    pub n: usize,
    /// Sample mean, in the metric's units.
    pub mean: f64,
    /// Standard error of the mean: sample standard deviation (n - 1 denominator) / sqrt(n);
    /// 0 for n = 1.
    pub sem: f64,
}

/// Result of a one-way repeated-measures ANOVA.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Anova {
    /// F = MS_treatment / MS_error.
    pub f: f64,
    /// Treatment degrees of freedom, k - 1.
    pub df_treatment: f64,
    /// Error degrees of freedom, (k - 1)(n - 1).
    pub df_error: f64,
    /// P(F(df_treatment, df_error) >= f).
    pub p: f64,
    /// Number of complete subjects (heaps) used, n.
    pub subjects: usize,
}

/// Sums of squares of a one-way repeated-measures ANOVA (the table behind [`Anova`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AnovaTable {
    /// Σ (x - grand mean)² over all complete cells.
    pub ss_total: f64,
    /// n Σ_j (policy mean - grand mean)².
    pub ss_treatment: f64,
    /// k Σ_i (heap mean - grand mean)².
    pub ss_subjects: f64,
    /// Σ (x_ij - heap mean_i - policy mean_j + grand mean)²
    /// (= total - treatment - subjects, computed directly for accuracy).
    pub ss_error: f64,
    /// Complete subjects (heaps) n.
    pub subjects: usize,
    /// Treatments (policies) k.
    pub policies: usize,
}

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

/// Why a statistic could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StatsError {
    /// Fewer policies than the statistic needs.
    #[error("{got} policies given; this statistic needs at least {needed}")]
    TooFewPolicies {
        /// The minimum.
        needed: usize,
        /// The number given.
        got: usize,
    },
    /// A value is NaN or infinite.
    #[error("the value of heap {heap}, policy {policy} is not finite")]
    NonFinite {
        /// The heap of the observation.
        heap: u64,
        /// The policy of the observation.
        policy: usize,
    },
    /// A policy index is not below the number of policies.
    #[error(
        "heap {heap} has an observation of policy {policy}, but there are only {policies} policies"
    )]
    PolicyOutOfRange {
        /// The heap of the observation.
        heap: u64,
        /// The offending index.
        policy: usize,
        /// The number of policies.
        policies: usize,
    },
    /// A policy has no observation at all.
    #[error("policy {policy} has no observations")]
    NoObservations {
        /// The policy.
        policy: usize,
    },
    /// Too few heaps have exactly one observation of every policy.
    #[error(
        "{complete} heaps have exactly one observation of every policy; need at least {needed}"
    )]
    TooFewSubjects {
        /// Complete heaps found.
        complete: usize,
        /// The minimum.
        needed: usize,
    },
    /// No residual degrees of freedom are left.
    #[error("{observations} observations leave no residual degrees of freedom for {parameters} parameters")]
    TooFewObservations {
        /// Observations used.
        observations: usize,
        /// Parameters of the model (policy effects plus heap effects).
        parameters: usize,
    },
    /// The data fit the model exactly, so F is undefined.
    #[error("the error variance is zero (the data are exactly additive in heap and policy)")]
    ZeroErrorVariance,
    /// The policy effects are not identified.
    #[error("singular design: {reason}")]
    SingularDesign {
        /// Which effect is not identified, and why.
        reason: String,
    },
    /// The robust scale (MAD of the residuals) is zero to rounding: at least half of the
    /// residuals fit exactly.
    #[error("the robust scale is zero: at least half of the residuals fit exactly")]
    ZeroScale,
    /// IRLS did not converge within its iteration cap.
    #[error("robust regression did not converge in {iterations} iterations")]
    NotConverged {
        /// The cap that was reached.
        iterations: usize,
    },
    /// statrs refused the distribution parameters.
    #[error("distribution: {0}")]
    Distribution(String),
}

/// Huber's tuning constant: 95 % efficiency at the normal distribution.
pub const HUBER_T: f64 = 1.345;
/// Cap on the IRLS iterations of [`robust_fixed_effects`].
pub const MAX_IRLS_ITERATIONS: usize = 1000;
/// Φ⁻¹(3/4): MAD / this estimates σ for normal residuals.
const MAD_NORMAL: f64 = 0.674_489_750_196_081_7;
/// Relative change of coefficients and scale at which IRLS stops.
const IRLS_TOLERANCE: f64 = 1e-12;

fn validate(obs: &[Observation], policies: usize) -> Result<(), StatsError> {
    for o in obs {
        if o.policy >= policies {
            return Err(StatsError::PolicyOutOfRange {
                heap: o.heap,
                policy: o.policy,
                policies,
            });
        }
        if !o.value.is_finite() {
            return Err(StatsError::NonFinite {
                heap: o.heap,
                policy: o.policy,
            });
        }
    }
    Ok(())
}

/// Per policy (0..policies), mean and standard error of the mean (sample sd / sqrt(n); sem = 0
/// for n = 1). Refuses a policy without observations, a non-finite value, an out-of-range
/// policy index, or `policies == 0`.
pub fn summaries(obs: &[Observation], policies: usize) -> Result<Vec<Summary>, StatsError> {
    if policies == 0 {
        return Err(StatsError::TooFewPolicies { needed: 1, got: 0 });
    }
    validate(obs, policies)?;
    let mut n = vec![0_usize; policies];
    let mut sum = vec![0.0_f64; policies];
    for o in obs {
        n[o.policy] += 1;
        sum[o.policy] += o.value;
    }
    let mut out = Vec::with_capacity(policies);
    for (policy, (&count, &total)) in n.iter().zip(&sum).enumerate() {
        if count == 0 {
            return Err(StatsError::NoObservations { policy });
        }
        let mean = total / count as f64;
        // Two passes: the deviations, not the raw squares, keep the variance accurate.
        let ss: f64 = obs
            .iter()
            .filter(|o| o.policy == policy)
            .map(|o| (o.value - mean) * (o.value - mean))
            .sum();
        let sem = if count > 1 {
            (ss / (count - 1) as f64).sqrt() / (count as f64).sqrt()
        } else {
            0.0
        };
        out.push(Summary {
            policy,
            n: count,
            mean,
            sem,
        });
    }
    Ok(out)
}

/// Half width of the two-sided 95 % confidence interval of a mean with this standard error
/// over `n` observations: t(0.975, n - 1) × SEM. Refuses n < 2 (no spread to scale).
pub fn ci95_half_width(sem: f64, n: usize) -> Result<f64, StatsError> {
    if n < 2 {
        return Err(StatsError::TooFewSubjects {
            complete: n,
            needed: 2,
        });
    }
    Ok(t_quantile(0.975, (n - 1) as f64)? * sem)
}

fn t_quantile(p: f64, df: f64) -> Result<f64, StatsError> {
    let t = StudentsT::new(0.0, 1.0, df).map_err(|e| StatsError::Distribution(e.to_string()))?;
    Ok(t.inverse_cdf(p))
}

/// Power of [`PairedComparison::minimum_detectable`].
pub const DETECTION_POWER: f64 = 0.8;

/// One policy against the baseline (policy 0) on the heaps where both were measured: the paired
/// difference of their values.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PairedComparison {
    /// The policy index (1..).
    pub policy: usize,
    /// Heaps with a value of both the policy and the baseline.
    pub heaps: usize,
    /// Mean of (policy − baseline).
    pub mean_difference: f64,
    /// Two-sided 95 % confidence interval of that mean (t with heaps − 1 degrees of freedom).
    pub ci95: [f64; 2],
    /// Two-sided p of the paired t-test.
    pub p: f64,
    /// The smallest true mean difference this many heaps detect with probability
    /// [`DETECTION_POWER`] in a two-sided test at α = 0.05: (t(0.975) + t(0.8)) × sd / √heaps,
    /// with the sample sd of the differences.
    pub minimum_detectable: f64,
}

/// Every policy of 1..policies against policy 0, paired by heap (a heap lacking either value
/// is left out of that pair). Refuses fewer than 2 shared heaps for a policy, a non-finite
/// value or an out-of-range policy.
pub fn paired_against_baseline(
    obs: &[Observation],
    policies: usize,
) -> Result<Vec<PairedComparison>, StatsError> {
    if policies < 2 {
        return Err(StatsError::TooFewPolicies {
            needed: 2,
            got: policies,
        });
    }
    validate(obs, policies)?;
    let mut by_heap: BTreeMap<u64, Vec<Option<f64>>> = BTreeMap::new();
    for o in obs {
        by_heap
            .entry(o.heap)
            .or_insert_with(|| vec![None; policies])[o.policy] = Some(o.value);
    }
    (1..policies)
        .map(|policy| {
            let d: Vec<f64> = by_heap
                .values()
                .filter_map(|v| Some(v[policy]? - v[0]?))
                .collect();
            let n = d.len();
            if n < 2 {
                return Err(StatsError::TooFewSubjects {
                    complete: n,
                    needed: 2,
                });
            }
            let nf = n as f64;
            let mean = d.iter().sum::<f64>() / nf;
            let sd = (d.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (nf - 1.0)).sqrt();
            let sem = sd / nf.sqrt();
            let df = nf - 1.0;
            let t975 = t_quantile(0.975, df)?;
            let t_dist = StudentsT::new(0.0, 1.0, df)
                .map_err(|e| StatsError::Distribution(e.to_string()))?;
            // A zero spread makes t infinite for a non-zero mean (p = 0) and undefined for a
            // zero one (no evidence of a difference: p = 1).
            let p = if sem > 0.0 {
                2.0 * t_dist.sf((mean / sem).abs())
            } else if mean == 0.0 {
                1.0
            } else {
                0.0
            };
            Ok(PairedComparison {
                policy,
                heaps: n,
                mean_difference: mean,
                ci95: [mean - t975 * sem, mean + t975 * sem],
                p,
                minimum_detectable: (t975 + t_quantile(DETECTION_POWER, df)?) * sem,
            })
        })
        .collect()
}

/// The sums of squares of a one-way repeated-measures ANOVA over the complete heaps (exactly
/// one observation of every policy); see [`repeated_measures_anova`].
pub fn repeated_measures_table(
    obs: &[Observation],
    policies: usize,
) -> Result<AnovaTable, StatsError> {
    if policies < 2 {
        return Err(StatsError::TooFewPolicies {
            needed: 2,
            got: policies,
        });
    }
    validate(obs, policies)?;
    // Per heap and policy: (count, value).
    let mut cells: BTreeMap<u64, Vec<(usize, f64)>> = BTreeMap::new();
    for o in obs {
        let row = cells
            .entry(o.heap)
            .or_insert_with(|| vec![(0, 0.0); policies]);
        row[o.policy].0 += 1;
        row[o.policy].1 = o.value;
    }
    let rows: Vec<Vec<f64>> = cells
        .values()
        .filter(|row| row.iter().all(|&(count, _)| count == 1))
        .map(|row| row.iter().map(|&(_, v)| v).collect())
        .collect();
    let n = rows.len();
    if n < 2 {
        return Err(StatsError::TooFewSubjects {
            complete: n,
            needed: 2,
        });
    }
    let k = policies;
    let row_means: Vec<f64> = rows
        .iter()
        .map(|r| r.iter().sum::<f64>() / k as f64)
        .collect();
    let mut col_means = vec![0.0; k];
    for r in &rows {
        for (c, v) in col_means.iter_mut().zip(r) {
            *c += v;
        }
    }
    for c in &mut col_means {
        *c /= n as f64;
    }
    let grand = row_means.iter().sum::<f64>() / n as f64;
    let mut ss_total = 0.0;
    let mut ss_error = 0.0;
    for (r, rm) in rows.iter().zip(&row_means) {
        for (v, cm) in r.iter().zip(&col_means) {
            ss_total += (v - grand) * (v - grand);
            let e = v - rm - cm + grand;
            ss_error += e * e;
        }
    }
    let ss_treatment = n as f64
        * col_means
            .iter()
            .map(|c| (c - grand) * (c - grand))
            .sum::<f64>();
    let ss_subjects = k as f64
        * row_means
            .iter()
            .map(|r| (r - grand) * (r - grand))
            .sum::<f64>();
    Ok(AnovaTable {
        ss_total,
        ss_treatment,
        ss_subjects,
        ss_error,
        subjects: n,
        policies: k,
    })
}

/// One-way repeated-measures ANOVA: subjects = heaps, treatments = policies. Uses only heaps
/// that have exactly one observation for every policy (complete cases); F = MS_treatment /
/// MS_error with df (k-1) and (k-1)(n-1) (sphericity assumed, no correction); p from the F
/// distribution (statrs). Refuses (typed error) fewer than 2 complete subjects or 2 policies, or
/// a zero error variance (to rounding: SS_error <= 1e-20 SS_total).
pub fn repeated_measures_anova(obs: &[Observation], policies: usize) -> Result<Anova, StatsError> {
    let table = repeated_measures_table(obs, policies)?;
    // Exactly additive data leave only rounding in SS_error, about eps² of SS_total.
    if table.ss_error <= table.ss_total * 1e-20 {
        return Err(StatsError::ZeroErrorVariance);
    }
    let df_treatment = (table.policies - 1) as f64;
    let df_error = ((table.policies - 1) * (table.subjects - 1)) as f64;
    let f = (table.ss_treatment / df_treatment) / (table.ss_error / df_error);
    let dist = FisherSnedecor::new(df_treatment, df_error)
        .map_err(|e| StatsError::Distribution(e.to_string()))?;
    Ok(Anova {
        f,
        df_treatment,
        df_error,
        p: dist.sf(f),
        subjects: table.subjects,
    })
}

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
    if policies < 2 {
        return Err(StatsError::TooFewPolicies {
            needed: 2,
            got: policies,
        });
    }
    validate(obs, policies)?;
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
