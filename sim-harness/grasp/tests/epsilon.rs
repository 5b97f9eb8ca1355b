//! Known answers of Ferrari–Canny ε on real contacts: a two-finger grasp across a cube.

use budge_grasp::shapes::cuboid;
use budge_grasp::{
    evaluate, evaluate_jaw_grasp_epsilon, evaluate_with_metric, BinBox, FerrariCannyConfig,
    GraspConfig, GraspScene, JawGrasp, QualityMetric,
};

/// Half side of the cube, metres.
const H: f64 = 0.02;

fn cube_scene() -> GraspScene {
    let bin = BinBox {
        min: [0.0, 0.0],
        max: [0.4, 0.3],
        wall_height: 0.12,
    };
    let cube = cuboid(1, [0.2, 0.15, 0.02], [0.02, 0.02, 0.02], 0.0, 1000.0);
    GraspScene::new(&[cube], bin).unwrap()
}

fn across_centre() -> JawGrasp {
    JawGrasp::top_down([0.2, 0.15, 0.02], [1.0, 0.0, 0.0]).unwrap()
}

fn config(mu: f32) -> GraspConfig {
    let mut cfg = GraspConfig::default();
    cfg.contact.friction = mu;
    cfg
}

/// Torques scaled by 1/H, the contacts' distance from the centre of mass.
fn soft(soft_fingers: bool) -> FerrariCannyConfig {
    FerrariCannyConfig {
        soft_fingers,
        torque_scaling: Some(1.0 / H),
    }
}

/// ε of the antipodal grasp across a cube's centre, derived by hand. Contacts at ∓H on x,
/// inward normals ±x; each cone's generators are n + μ(t₁cos θ + t₂sin θ) (8 faces), torques
/// r × f times 1/H, torsion ±γ/H about x with γ = (2/3)·a·μ. In the coordinates
/// fx, (fy ∓ τz)/√2, (fz ± τy)/√2, τx (a rotation of wrench space) the first contact's cone is
/// {1} × an octagon of circumradius R = √2μ in one plane, the second's {−1} × the same octagon
/// in another, the torsion ±g e_τx with g = γ/H. Minimising the support function
/// max(u₁ + ρ(a), −u₁ + ρ(b), g|u₆|) over unit u, with ρ ≥ c‖·‖, c = R cos(π/8) the octagon's
/// inradius, gives ε = (1 + 4/c² + 1/g²)^(−1/2).
fn hand_epsilon(mu: f64, patch_radius: f64) -> f64 {
    let c = 2.0_f64.sqrt() * mu * (core::f64::consts::PI / 8.0).cos();
    let g = 2.0 / 3.0 * patch_radius * mu / H;
    (1.0 + 4.0 / (c * c) + 1.0 / (g * g)).powf(-0.5)
}

fn nominal_epsilon(mu: f32, fc: &FerrariCannyConfig) -> f64 {
    let cfg = config(mu);
    evaluate_jaw_grasp_epsilon(&cube_scene(), 0, &across_centre(), &cfg, fc, 1)
        .unwrap()
        .nominal_epsilon
}

#[test]
fn antipodal_cube_grasp_matches_the_closed_form_and_grows_with_friction() {
    let mut last = 0.0;
    for mu in [0.1_f32, 0.2, 0.3, 0.5, 0.8, 1.0] {
        let eps = nominal_epsilon(mu, &soft(true));
        let want = hand_epsilon(f64::from(mu), 0.005);
        assert!(
            (eps - want).abs() < 1e-6 * want,
            "μ {mu}: ε {eps}, by hand {want}"
        );
        assert!(eps > last, "μ {mu}: ε {eps} not above {last}");
        last = eps;
    }
}

#[test]
fn hard_fingers_cannot_resist_torsion_about_the_grasp_axis() {
    // Point contacts have no moment about the line through them: some wrench is unresisted.
    assert_eq!(nominal_epsilon(0.5, &soft(false)), 0.0);
}

#[test]
fn jaws_that_miss_give_zero() {
    let miss = JawGrasp::top_down([0.2, 0.25, 0.02], [1.0, 0.0, 0.0]).unwrap();
    let r =
        evaluate_jaw_grasp_epsilon(&cube_scene(), 0, &miss, &config(0.5), &soft(true), 1).unwrap();
    assert_eq!(r.nominal_epsilon, 0.0);
    assert_eq!(r.robust_epsilon, 0.0);
}

#[test]
fn robust_epsilon_is_reproducible_and_positive_for_a_good_grasp() {
    let run = |seed| {
        evaluate_jaw_grasp_epsilon(
            &cube_scene(),
            0,
            &across_centre(),
            &config(0.5),
            &soft(true),
            seed,
        )
        .unwrap()
    };
    let r = run(3);
    assert!(r.collision_free);
    assert_eq!(r.failures, 0);
    assert!(
        r.robust_epsilon > 0.0 && r.robust_epsilon.is_finite(),
        "{r:?}"
    );
    assert_eq!(run(3), r);
}

#[test]
fn the_default_metric_is_wrench_resistance_bit_for_bit() {
    let scene = cube_scene();
    let cfg = GraspConfig::default();
    let a = evaluate(&scene, &cfg, 5).unwrap();
    let b = evaluate_with_metric(&scene, &cfg, 5, &QualityMetric::WrenchResistance).unwrap();
    assert_eq!(a, b);
    let json = serde_json::to_string(&a).unwrap();
    assert!(!json.contains("metric"), "{json}");
}

#[test]
fn ferrari_canny_scores_jaw_grasps_only() {
    let scene = cube_scene();
    let metric = QualityMetric::FerrariCanny(FerrariCannyConfig::default());
    let q = evaluate_with_metric(&scene, &GraspConfig::default(), 5, &metric).unwrap();
    assert_eq!(q.objects[0].suction.sampled, 0);
    assert!(q.best_suction.is_none());
    assert!(q.q_jaw > 0.0 && q.q_overall == q.q_jaw, "{q:?}");
    let json = serde_json::to_string(&q).unwrap();
    assert!(
        json.contains("\"metric\":{\"name\":\"ferrari_canny\""),
        "{json}"
    );
}
