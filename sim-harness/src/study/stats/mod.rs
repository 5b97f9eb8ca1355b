//! Statistics of the study (§VI): per-policy means and standard errors (Fig. 2 and 3) and
//! paired comparisons against the baseline here, one-way repeated-measures ANOVA over heaps
//! ([`anova`]), and robust regression with heap fixed effects ([`regression`]).
//!
//! Every function validates its input once (finite values, policy indices in range) and returns a
//! [`StatsError`] instead of panicking. Results depend only on the observations and their order,
//! never on hashing: heaps are grouped with a `BTreeMap` and every sum runs in a fixed order.

use alloc::collections::BTreeMap;

use statrs::distribution::{ContinuousCDF, StudentsT};

pub mod anova;
pub mod regression;

pub use anova::{repeated_measures_anova, repeated_measures_table, Anova, AnovaTable};
pub use regression::{robust_fixed_effects, Coefficient, Regression, HUBER_T, MAX_IRLS_ITERATIONS};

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

/// Refuses fewer than `needed` policies, then an out-of-range policy or a non-finite value.
pub(crate) fn validate_policies(
    obs: &[Observation],
    policies: usize,
    needed: usize,
) -> Result<(), StatsError> {
    if policies < needed {
        return Err(StatsError::TooFewPolicies {
            needed,
            got: policies,
        });
    }
    validate(obs, policies)
}

/// Refuses fewer than two subjects (heaps): a spread needs two.
pub(crate) fn at_least_two(n: usize) -> Result<(), StatsError> {
    if n < 2 {
        return Err(StatsError::TooFewSubjects {
            complete: n,
            needed: 2,
        });
    }
    Ok(())
}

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
    validate_policies(obs, policies, 1)?;
    let mut values = vec![Vec::new(); policies];
    for o in obs {
        values[o.policy].push(o.value);
    }
    values
        .iter()
        .enumerate()
        .map(|(policy, v)| {
            let (mean, sem) = mean_sem(v).ok_or(StatsError::NoObservations { policy })?;
            Ok(Summary {
                policy,
                n: v.len(),
                mean,
                sem,
            })
        })
        .collect()
}

/// Mean and standard error of the mean of `values`, in order: sample sd (n − 1 denominator)
/// over √n, 0 for one value; `None` for none.
pub fn mean_sem(values: &[f64]) -> Option<(f64, f64)> {
    let count = values.len();
    if count == 0 {
        return None;
    }
    let mean = values.iter().fold(0.0, |s, v| s + v) / count as f64;
    // Two passes: the deviations, not the raw squares, keep the variance accurate.
    let ss: f64 = values.iter().map(|v| (v - mean) * (v - mean)).sum();
    let sem = if count > 1 {
        (ss / (count - 1) as f64).sqrt() / (count as f64).sqrt()
    } else {
        0.0
    };
    Some((mean, sem))
}

/// Half width of the two-sided 95 % confidence interval of a mean with this standard error
/// over `n` observations: t(0.975, n - 1) × SEM. Refuses n < 2 (no spread to scale).
pub fn ci95_half_width(sem: f64, n: usize) -> Result<f64, StatsError> {
    at_least_two(n)?;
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
    validate_policies(obs, policies, 2)?;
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
            at_least_two(n)?;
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
