//! One-way repeated-measures ANOVA over heaps (subjects) and policies (treatments).

use alloc::collections::BTreeMap;

use statrs::distribution::{ContinuousCDF, FisherSnedecor};

use super::{at_least_two, validate_policies, Observation, StatsError};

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

/// The sums of squares of a one-way repeated-measures ANOVA over the complete heaps (exactly
/// one observation of every policy); see [`repeated_measures_anova`].
pub fn repeated_measures_table(
    obs: &[Observation],
    policies: usize,
) -> Result<AnovaTable, StatsError> {
    validate_policies(obs, policies, 2)?;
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
    at_least_two(n)?;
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
