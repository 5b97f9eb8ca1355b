//! Known answers for the §VI study statistics (means and SEM, repeated-measures ANOVA, robust
//! regression with heap fixed effects) and the Fig. 2/3 bar chart.

use budge_sim::study::figures::{write_bar_chart, BarChart};
use budge_sim::study::stats::{
    ci95_half_width, paired_against_baseline, repeated_measures_anova, repeated_measures_table,
    robust_fixed_effects, summaries, Observation, Regression, StatsError, Summary,
};
use budge_sim::SimError;
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};
use rand_pcg::Pcg64;
use statrs::distribution::{ContinuousCDF, FisherSnedecor, StudentsT};

fn obs(heap: u64, policy: usize, value: f64) -> Observation {
    Observation {
        heap,
        policy,
        value,
    }
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

// ---------------------------------------------------------------- summaries

/// Student's t with 2 degrees of freedom has closed forms: F⁻¹(p) = (2p − 1) / √(2p(1 − p))
/// and sf(t) = 1/2 − t / (2√(2 + t²)).
#[test]
fn paired_comparison_of_three_heaps_matches_the_closed_form() {
    // Differences 1, 2, 3 (the baseline's values vary; only differences matter): mean 2,
    // sd 1, SEM 1/√3, t = 2√3.
    let data = [
        obs(5, 0, 0.5),
        obs(5, 1, 1.5),
        obs(6, 0, -1.0),
        obs(6, 1, 1.0),
        obs(7, 0, 0.0),
        obs(7, 1, 3.0),
        // A heap without the policy's value is left out of the pair.
        obs(8, 0, 9.0),
    ];
    let c = paired_against_baseline(&data, 2).unwrap();
    assert_eq!(c.len(), 1);
    let c = &c[0];
    assert_eq!((c.policy, c.heaps), (1, 3));
    assert!(close(c.mean_difference, 2.0, 1e-12));
    let t_inv = |p: f64| (2.0 * p - 1.0) / (2.0 * p * (1.0 - p)).sqrt();
    let sem = 1.0 / 3.0_f64.sqrt();
    let half = t_inv(0.975) * sem;
    assert!(close(c.ci95[0], 2.0 - half, 1e-9), "{c:?}");
    assert!(close(c.ci95[1], 2.0 + half, 1e-9), "{c:?}");
    let t = 2.0 * 3.0_f64.sqrt();
    let p = 2.0 * (0.5 - t / (2.0 * (2.0 + t * t).sqrt()));
    assert!(close(c.p, p, 1e-9), "{} vs {p}", c.p);
    assert!(close(
        c.minimum_detectable,
        (t_inv(0.975) + t_inv(0.8)) * sem,
        1e-9
    ));
    // The CI of a mean uses the same quantile.
    assert!(close(ci95_half_width(sem, 3).unwrap(), half, 1e-9));
    assert!(ci95_half_width(1.0, 1).is_err());
}

#[test]
fn paired_comparison_refuses_too_few_heaps_and_reads_zero_spread() {
    assert!(matches!(
        paired_against_baseline(&[obs(1, 0, 0.0), obs(1, 1, 1.0)], 2),
        Err(StatsError::TooFewSubjects { .. })
    ));
    assert!(paired_against_baseline(&[obs(1, 0, 0.0)], 1).is_err());
    let same = [
        obs(1, 0, 0.2),
        obs(1, 1, 0.2),
        obs(2, 0, 0.4),
        obs(2, 1, 0.4),
    ];
    let c = &paired_against_baseline(&same, 2).unwrap()[0];
    assert_eq!(
        (c.mean_difference, c.p, c.minimum_detectable),
        (0.0, 1.0, 0.0)
    );
    let shifted = [
        obs(1, 0, 0.2),
        obs(1, 1, 0.3),
        obs(2, 0, 0.4),
        obs(2, 1, 0.5),
    ];
    let c = &paired_against_baseline(&shifted, 2).unwrap()[0];
    assert_eq!(c.p, 0.0);
}

#[test]
fn summaries_by_hand() {
    // Policy 0: 1, 2, 4 -> mean 7/3, sd² = ((4/3)² + (1/3)² + (5/3)²) / 2 = 7/3.
    // Policy 1: 10 alone -> sem 0.
    let data = [
        obs(0, 0, 1.0),
        obs(1, 0, 2.0),
        obs(2, 1, 10.0),
        obs(2, 0, 4.0),
    ];
    let s = summaries(&data, 2).unwrap();
    assert_eq!(s.len(), 2);
    assert_eq!((s[0].policy, s[0].n), (0, 3));
    assert!(close(s[0].mean, 7.0 / 3.0, 1e-15));
    assert!(close(
        s[0].sem,
        (7.0_f64 / 3.0).sqrt() / 3.0_f64.sqrt(),
        1e-15
    ));
    assert_eq!(
        s[1],
        Summary {
            policy: 1,
            n: 1,
            mean: 10.0,
            sem: 0.0
        }
    );
}

#[test]
fn summaries_refuse_bad_input() {
    let nan = [obs(0, 0, 1.0), obs(3, 0, f64::NAN)];
    assert_eq!(
        summaries(&nan, 1),
        Err(StatsError::NonFinite { heap: 3, policy: 0 })
    );
    let inf = [obs(0, 0, f64::INFINITY)];
    assert!(matches!(
        summaries(&inf, 1),
        Err(StatsError::NonFinite { .. })
    ));
    assert_eq!(
        summaries(&[], 2),
        Err(StatsError::NoObservations { policy: 0 })
    );
    assert_eq!(
        summaries(&[obs(0, 0, 1.0)], 2),
        Err(StatsError::NoObservations { policy: 1 })
    );
    assert_eq!(
        summaries(&[obs(5, 2, 1.0)], 2),
        Err(StatsError::PolicyOutOfRange {
            heap: 5,
            policy: 2,
            policies: 2
        })
    );
    assert!(matches!(
        summaries(&[], 0),
        Err(StatsError::TooFewPolicies { .. })
    ));
}

// ---------------------------------------------------------------- ANOVA

/// Field, "Discovering Statistics Using SPSS" (3rd ed., §13.4), the Bushtucker Trial: 8
/// celebrities (subjects) x 4 animals (treatments), time to retch in seconds.
const BUSHTUCKER: [[f64; 4]; 8] = [
    [8.0, 7.0, 1.0, 6.0],
    [9.0, 5.0, 2.0, 5.0],
    [6.0, 2.0, 3.0, 8.0],
    [5.0, 3.0, 1.0, 9.0],
    [8.0, 4.0, 5.0, 8.0],
    [7.0, 5.0, 6.0, 7.0],
    [10.0, 2.0, 7.0, 2.0],
    [12.0, 6.0, 8.0, 1.0],
];

fn bushtucker() -> Vec<Observation> {
    let mut v = Vec::new();
    for (i, row) in BUSHTUCKER.iter().enumerate() {
        for (j, &x) in row.iter().enumerate() {
            v.push(obs(100 + i as u64, j, x));
        }
    }
    v
}

#[test]
fn anova_matches_the_bushtucker_worked_example() {
    let data = bushtucker();
    // Hand computation: grand mean 151/32 = 4.71875; policy means 8.125, 4.25, 4.125, 5.75.
    // SS_T = Σx² - (Σx)²/N = 967 - 151²/32 = 253.875
    // SS_M = 8 Σ(mean_j - G)² = 83.125; SS_subjects = 4 Σ(mean_i - G)² = 17.375;
    // SS_R = 253.875 - 83.125 - 17.375 = 153.375.
    let t = repeated_measures_table(&data, 4).unwrap();
    assert!(close(t.ss_total, 253.875, 1e-10));
    assert!(close(t.ss_treatment, 83.125, 1e-10));
    assert!(close(t.ss_subjects, 17.375, 1e-10));
    assert!(close(t.ss_error, 153.375, 1e-10));
    assert_eq!((t.subjects, t.policies), (8, 4));

    let a = repeated_measures_anova(&data, 4).unwrap();
    // Field reports F(3, 21) = 3.79, p = .026 (sphericity assumed).
    assert_eq!((a.df_treatment, a.df_error, a.subjects), (3.0, 21.0, 8));
    let f = (83.125 / 3.0) / (153.375 / 21.0);
    assert!(close(a.f, f, 1e-12));
    assert!(close(a.f, 3.79, 0.005));
    let p = FisherSnedecor::new(3.0, 21.0).unwrap().sf(f);
    assert!(close(a.p, p, 1e-9));
    // scipy.stats.f.sf(3.793806030969845, 3, 21)
    assert!(close(a.p, 0.025_570_296_863_039_365, 1e-9));
}

#[test]
fn anova_uses_complete_heaps_only() {
    let mut data = bushtucker();
    let reference = repeated_measures_anova(&data, 4).unwrap();
    // An incomplete heap, a heap with a duplicated policy, and the order shuffled.
    data.extend([obs(1, 0, 100.0), obs(1, 1, -50.0), obs(1, 2, 3.0)]);
    data.extend([
        obs(2, 0, 1.0),
        obs(2, 0, 9.0),
        obs(2, 1, 2.0),
        obs(2, 2, 3.0),
        obs(2, 3, 4.0),
    ]);
    data.reverse();
    let a = repeated_measures_anova(&data, 4).unwrap();
    assert_eq!(a.subjects, 8);
    assert!(close(a.f, reference.f, 1e-12));
    assert!(close(a.p, reference.p, 1e-12));
}

#[test]
fn anova_refuses_degenerate_designs() {
    let data = bushtucker();
    let one_subject: Vec<_> = data.iter().copied().filter(|o| o.heap == 100).collect();
    assert_eq!(
        repeated_measures_anova(&one_subject, 4),
        Err(StatsError::TooFewSubjects {
            complete: 1,
            needed: 2
        })
    );
    let one_policy: Vec<_> = data.iter().copied().filter(|o| o.policy == 0).collect();
    assert!(matches!(
        repeated_measures_anova(&one_policy, 1),
        Err(StatsError::TooFewPolicies { needed: 2, got: 1 })
    ));
    // Exactly additive: heap effect + policy effect, no error.
    let additive: Vec<_> = (0..6_u64)
        .flat_map(|h| (0..3).map(move |j| obs(h, j, 0.3 * h as f64 + [0.0, 0.1, 0.7][j])))
        .collect();
    assert_eq!(
        repeated_measures_anova(&additive, 3),
        Err(StatsError::ZeroErrorVariance)
    );
    let mut bad = data.clone();
    bad[5].value = f64::NAN;
    assert!(matches!(
        repeated_measures_anova(&bad, 4),
        Err(StatsError::NonFinite { heap: 101, .. })
    ));
    assert!(matches!(
        repeated_measures_anova(&data, 3),
        Err(StatsError::PolicyOutOfRange { policy: 3, .. })
    ));
}

// ---------------------------------------------------------------- robust regression

/// OLS with a dense design of heap dummies and policy dummies, computed independently:
/// (coefficients of policies 1.., their standard errors, residuals).
fn dense_ols(data: &[Observation], policies: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut heaps: Vec<u64> = data.iter().map(|o| o.heap).collect();
    heaps.sort_unstable();
    heaps.dedup();
    let h = heaps.len();
    let p = h + policies - 1;
    let x = DMatrix::from_fn(data.len(), p, |i, c| {
        let o = data[i];
        let is = if c < h {
            heaps[c] == o.heap
        } else {
            o.policy == c - h + 1
        };
        if is {
            1.0
        } else {
            0.0
        }
    });
    let y = DVector::from_iterator(data.len(), data.iter().map(|o| o.value));
    let xtx = x.transpose() * &x;
    let chol = xtx.cholesky().expect("full-rank test design");
    let beta = chol.solve(&(x.transpose() * &y));
    let resid = &y - &x * &beta;
    let sigma2 = resid.norm_squared() / (data.len() - p) as f64;
    let inv = chol.inverse();
    let coef = (h..p).map(|c| beta[c]).collect();
    let se = (h..p).map(|c| (sigma2 * inv[(c, c)]).sqrt()).collect();
    (coef, se, resid.iter().copied().collect())
}

/// Heaps x policies with heap effects, true policy effects and Normal noise.
fn simulated(seed: u64, heaps: u64, effects: &[f64], sd: f64) -> Vec<Observation> {
    let mut rng = Pcg64::seed_from_u64(seed);
    let noise = Normal::new(0.0, sd).unwrap();
    let mut v = Vec::new();
    for h in 0..heaps {
        let heap_effect: f64 = rng.random_range(-0.5..0.5);
        for (j, e) in effects.iter().enumerate() {
            v.push(obs(h, j, heap_effect + e + noise.sample(&mut rng)));
        }
    }
    v
}

#[test]
fn huber_equals_ols_heap_dummies_when_no_residual_is_downweighted() {
    // Noise with magnitudes in a narrow band that sums to zero within each heap: every OLS
    // residual then stays well inside 1.345 MAD-scales, so all Huber weights are 1.
    let effects = [0.0, 0.04, -0.02, 0.1, 0.0];
    let mut rng = Pcg64::seed_from_u64(11);
    let mut data = Vec::new();
    for h in 0..30_u64 {
        let heap_effect: f64 = rng.random_range(-1.0..1.0);
        let a: f64 = rng.random_range(0.8..1.0);
        let b: f64 = rng.random_range(0.8..1.0);
        let mut e = [a, -a, b, -b, 0.0];
        for i in (1..5).rev() {
            e.swap(i, rng.random_range(0..=i));
        }
        for j in 0..5 {
            data.push(obs(h, j, heap_effect + effects[j] + 0.05 * e[j]));
        }
    }
    let (coef, se, resid) = dense_ols(&data, 5);
    // The premise: the largest OLS residual is below c times the MAD scale.
    let mut abs: Vec<f64> = resid.iter().map(|r| r.abs()).collect();
    abs.sort_by(f64::total_cmp);
    let mad_scale = 0.5 * (abs[abs.len() / 2 - 1] + abs[abs.len() / 2]) / 0.674_489_750_196_081_7;
    assert!(abs[abs.len() - 1] / mad_scale < 1.3, "premise of the test");

    let r = robust_fixed_effects(&data, 5).unwrap();
    assert_eq!(
        (r.observations, r.heaps, r.coefficients.len()),
        (150, 30, 4)
    );
    assert!(close(r.scale, mad_scale, 1e-12));
    for (j, c) in r.coefficients.iter().enumerate() {
        assert_eq!(c.policy, j + 1);
        assert!(
            close(c.estimate, coef[j], 1e-9),
            "{} vs {}",
            c.estimate,
            coef[j]
        );
        // All weights 1: ψ' ≡ 1, K = 1, and H1 reduces to the OLS covariance.
        assert!(close(c.se, se[j], 1e-9), "{} vs {}", c.se, se[j]);
        let df = (150 - 34) as f64;
        let p = 2.0
            * StudentsT::new(0.0, 1.0, df)
                .unwrap()
                .sf((coef[j] / se[j]).abs());
        assert!(close(c.p, p, 1e-9));
    }
}

/// 10 heaps x 4 policies with three gross outliers (rows 5, 22, 37).
const STATSMODELS_DATA: [(u64, usize, f64); 40] = [
    (0, 0, 0.015),
    (0, 1, 0.037),
    (0, 2, 0.076),
    (0, 3, -0.052),
    (1, 0, -0.294),
    (1, 1, 1.32),
    (1, 2, -0.202),
    (1, 3, -0.359),
    (2, 0, 0.165),
    (2, 1, 0.202),
    (2, 2, 0.22),
    (2, 3, 0.115),
    (3, 0, 0.141),
    (3, 1, 0.236),
    (3, 2, 0.234),
    (3, 3, 0.114),
    (4, 0, -0.564),
    (4, 1, -0.566),
    (4, 2, -0.419),
    (4, 3, -0.575),
    (5, 0, -0.182),
    (5, 1, -0.033),
    (5, 2, -1.939),
    (5, 3, -0.08),
    (6, 0, -0.483),
    (6, 1, -0.458),
    (6, 2, -0.379),
    (6, 3, -0.436),
    (7, 0, -0.244),
    (7, 1, -0.148),
    (7, 2, -0.151),
    (7, 3, -0.278),
    (8, 0, 0.036),
    (8, 1, 0.022),
    (8, 2, 0.157),
    (8, 3, 0.071),
    (9, 0, -0.421),
    (9, 1, 0.392),
    (9, 2, -0.376),
    (9, 3, -0.394),
];

#[test]
fn huber_matches_statsmodels_rlm_with_heap_dummies() {
    // statsmodels 0.15: RLM(y, [heap dummies, policy dummies], HuberT(1.345))
    //   .fit(cov="H1", conv="coefs", tol=1e-14, maxiter=5000); p from scipy's t(27).
    let data: Vec<_> = STATSMODELS_DATA
        .iter()
        .map(|&(h, j, v)| obs(h, j, v))
        .collect();
    let r = robust_fixed_effects(&data, 4).unwrap();
    let params = [
        0.078_360_366_782_124_16,
        0.089_736_865_340_314_73,
        -0.006_156_911_188_078_234_6,
    ];
    let bse = [
        0.022_287_834_152_054_65,
        0.022_287_834_152_054_663,
        0.022_287_834_152_054_663,
    ];
    let p_t = [
        0.001_568_275_426_001_152_8,
        0.000_412_842_065_961_387_3,
        0.784_463_171_099_541_1,
    ];
    assert!(
        close(r.scale, 0.029_976_706_628_090_218, 1e-10),
        "{}",
        r.scale
    );
    for j in 0..3 {
        let c = &r.coefficients[j];
        assert!(close(c.estimate, params[j], 1e-10), "{j}: {}", c.estimate);
        assert!(close(c.se, bse[j], 1e-10), "{j}: {}", c.se);
        assert!(close(c.p, p_t[j], 1e-8), "{j}: {}", c.p);
    }
    // OLS on the same data is dragged to +0.283 and -0.095 by the outliers.
    let (ols, _, _) = dense_ols(&data, 4);
    assert!(close(ols[0], 0.2835, 1e-9) && close(ols[1], -0.0948, 1e-9));
}

#[test]
fn huber_resists_gross_outliers_that_pull_ols() {
    let truth = [0.0, 0.2, -0.1];
    let mut data = simulated(5, 60, &truth, 0.02);
    // Every fifth heap gets a wild value on policy 1.
    for o in data.iter_mut() {
        if o.policy == 1 && o.heap % 5 == 0 {
            o.value += 5.0;
        }
    }
    let r = robust_fixed_effects(&data, 3).unwrap();
    let (ols, _, _) = dense_ols(&data, 3);
    assert!(
        close(r.coefficients[0].estimate, 0.2, 0.02),
        "{:?}",
        r.coefficients
    );
    assert!(
        close(r.coefficients[1].estimate, -0.1, 0.02),
        "{:?}",
        r.coefficients
    );
    assert!(ols[0] > 0.2 + 0.5, "OLS should be pulled: {}", ols[0]);
}

#[test]
fn heap_constants_do_not_change_policy_effects() {
    let data = simulated(21, 40, &[0.0, 0.05, 0.1, -0.05], 0.1);
    let shifted: Vec<_> = data
        .iter()
        .map(|o| {
            obs(
                o.heap,
                o.policy,
                o.value + 3.0 * (o.heap as f64).sin() + o.heap as f64,
            )
        })
        .collect();
    let a = robust_fixed_effects(&data, 4).unwrap();
    let b = robust_fixed_effects(&shifted, 4).unwrap();
    assert!(close(a.scale, b.scale, 1e-9));
    for (x, y) in a.coefficients.iter().zip(&b.coefficients) {
        assert!(close(x.estimate, y.estimate, 1e-9));
        assert!(close(x.se, y.se, 1e-9));
    }
    // Some residual was downweighted, so this exercised the reweighting, not just OLS.
    let (ols, _, _) = dense_ols(&data, 4);
    assert!((a.coefficients[0].estimate - ols[0]).abs() > 1e-6);
}

#[test]
fn a_known_effect_is_found_and_a_null_one_is_not() {
    // Policy 2 = +0.1 over the baseline; policies 1 and 3 have no effect.
    let data = simulated(2026, 200, &[0.0, 0.0, 0.1, 0.0], 0.1);
    let r: Regression = robust_fixed_effects(&data, 4).unwrap();
    assert_eq!((r.observations, r.heaps), (800, 200));
    let [null1, effect, null3] = [&r.coefficients[0], &r.coefficients[1], &r.coefficients[2]];
    assert!(effect.p < 0.001, "{effect:?}");
    assert!(close(effect.estimate, 0.1, 0.03), "{effect:?}");
    assert!(null1.p > 0.01, "{null1:?}");
    assert!(null3.p > 0.01, "{null3:?}");
    // Same input, same bits.
    assert_eq!(robust_fixed_effects(&data, 4).unwrap(), r);
}

#[test]
fn singleton_heaps_are_dropped() {
    let mut data = simulated(8, 20, &[0.0, 0.1, 0.2], 0.05);
    let reference = robust_fixed_effects(&data, 3).unwrap();
    data.push(obs(1000, 2, 99.0));
    data.push(obs(1001, 0, -99.0));
    let r = robust_fixed_effects(&data, 3).unwrap();
    assert_eq!(r, reference);
}

#[test]
fn regression_refuses_unidentified_or_bad_input() {
    let base = simulated(3, 10, &[0.0, 0.1], 0.05);
    // Policy 2 appears only in a heap of its own.
    let mut alone = base.clone();
    alone.push(obs(77, 2, 1.0));
    assert!(matches!(
        robust_fixed_effects(&alone, 3),
        Err(StatsError::SingularDesign { .. })
    ));
    // No baseline anywhere: the policy dummies sum to the heap dummies.
    let no_baseline: Vec<_> = simulated(4, 10, &[0.0, 0.1, 0.3], 0.05)
        .into_iter()
        .filter(|o| o.policy != 0)
        .collect();
    assert!(matches!(
        robust_fixed_effects(&no_baseline, 3),
        Err(StatsError::SingularDesign { .. })
    ));
    // One heap of two: two parameters, no residual degrees of freedom.
    assert_eq!(
        robust_fixed_effects(&[obs(0, 0, 1.0), obs(0, 1, 2.0)], 2),
        Err(StatsError::TooFewObservations {
            observations: 2,
            parameters: 2
        })
    );
    // Exactly additive data: every residual is rounding.
    let additive: Vec<_> = (0..8_u64)
        .flat_map(|h| (0..3).map(move |j| obs(h, j, 0.37 * h as f64 + [0.0, 0.1, 0.7][j])))
        .collect();
    assert_eq!(
        robust_fixed_effects(&additive, 3),
        Err(StatsError::ZeroScale)
    );
    let mut nan = base.clone();
    nan[3].value = f64::NEG_INFINITY;
    assert!(matches!(
        robust_fixed_effects(&nan, 2),
        Err(StatsError::NonFinite { .. })
    ));
    let mut out_of_range = base.clone();
    out_of_range.push(obs(4, 5, 0.0));
    assert!(matches!(
        robust_fixed_effects(&out_of_range, 2),
        Err(StatsError::PolicyOutOfRange { policy: 5, .. })
    ));
    assert!(matches!(
        robust_fixed_effects(&base, 0),
        Err(StatsError::TooFewPolicies { .. })
    ));
}

// ---------------------------------------------------------------- figures

const METRICS: [&str; 4] = [
    "Mean Object Separation Gain",
    "Overall Grasp Confidence Gain",
    "Parallel Jaw Grasp Confidence Gain",
    "Suction Grasp Confidence Gain",
];
const POLICIES: [&str; 5] = [
    "Quasi-Random (baseline)",
    "Boundary Shear",
    "Free Space",
    "Max Clearance",
    "Cluster Diffusion",
];

fn chart_summaries() -> Vec<Vec<Summary>> {
    (0..4)
        .map(|m| {
            (0..5)
                .map(|j| Summary {
                    policy: j,
                    n: 481,
                    mean: 0.02 * (m as f64 + 1.0) * (j as f64 - 1.0) + 0.05,
                    sem: 0.01 + 0.002 * j as f64,
                })
                .collect()
        })
        .collect()
}

#[test]
fn bar_chart_writes_a_png_of_the_requested_size() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fig2.png");
    let summaries = chart_summaries();
    let chart = BarChart {
        title: "Gains per policy (mean ± SEM)",
        metrics: &METRICS,
        policies: &POLICIES,
        summaries: &summaries,
        y_label: "Grasp confidence gain (probability)",
    };
    write_bar_chart(&chart, &path, 1000, 600).unwrap();
    if let Ok(keep) = std::env::var("BUDGE_KEEP_CHART") {
        std::fs::copy(&path, keep).unwrap();
    }
    let file = std::fs::File::open(&path).unwrap();
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    let info = reader.info();
    assert_eq!((info.width, info.height), (1000, 600));
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let frame = reader.next_frame(&mut buf).unwrap();
    assert_eq!(frame.color_type, png::ColorType::Rgb);
    // Every policy's bar colour is on the picture (the first five Tableau colours).
    let pixels: Vec<[u8; 3]> = buf[..frame.buffer_size()]
        .chunks_exact(3)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    for colour in [
        [31, 119, 180],
        [255, 127, 14],
        [44, 160, 44],
        [214, 39, 40],
        [148, 103, 189],
    ] {
        let count = pixels.iter().filter(|&&p| p == colour).count();
        assert!(count > 200, "{colour:?}: {count} pixels");
    }
}

#[test]
fn bar_chart_refuses_mismatched_input_and_reports_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let summaries = chart_summaries();
    let chart = BarChart {
        title: "t",
        metrics: &METRICS[..3],
        policies: &POLICIES,
        summaries: &summaries,
        y_label: "y",
    };
    assert!(matches!(
        write_bar_chart(&chart, &dir.path().join("a.png"), 800, 600),
        Err(SimError::InvalidParameter(_))
    ));
    let chart = BarChart {
        metrics: &METRICS,
        ..chart
    };
    assert!(matches!(
        write_bar_chart(&chart, &dir.path().join("a.png"), 10, 600),
        Err(SimError::InvalidParameter(_))
    ));
    let missing = dir.path().join("no/such/dir/a.png");
    match write_bar_chart(&chart, &missing, 800, 600) {
        Err(SimError::Io { path, .. }) => assert_eq!(path, missing),
        other => panic!("expected an I/O error, got {other:?}"),
    }
}

#[test]
fn study_sized_data_with_outliers_recovers_the_effects() {
    // The paper's scale: ~1000 heaps x 5 policies, Normal noise plus 3 % wild values.
    let truth = [0.0, 0.07, 0.08, 0.0, -0.02];
    let mut data = simulated(1907, 1000, &truth, 0.05);
    let mut rng = Pcg64::seed_from_u64(481);
    for o in data.iter_mut() {
        if rng.random_bool(0.03) {
            o.value += if rng.random_bool(0.5) { 1.0 } else { -0.6 };
        }
    }
    let r = robust_fixed_effects(&data, 5).unwrap();
    assert_eq!((r.observations, r.heaps), (5000, 1000));
    assert!(r.iterations < 200, "{} IRLS iterations", r.iterations);
    for (c, t) in r.coefficients.iter().zip(&truth[1..]) {
        assert!(close(c.estimate, *t, 0.008), "{c:?} vs {t}");
    }
    assert!(r.coefficients[0].p < 1e-6 && r.coefficients[1].p < 1e-6);
    assert!(r.coefficients[2].p > 0.01, "{:?}", r.coefficients[2]);
    let anova = repeated_measures_anova(&data, 5).unwrap();
    assert_eq!((anova.df_treatment, anova.df_error), (4.0, 3996.0));
    assert!(anova.p < 1e-6);
}
