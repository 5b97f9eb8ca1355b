//! Known answers of the grasp oracle (issue 5): boxes, cylinders, suction seals, heavy
//! objects, and two boxes pressed together in a corner.

use budge_grasp::shapes::{cuboid, cylinder};
use budge_grasp::{
    evaluate, evaluate_jaw_grasp, evaluate_suction_grasp, BinBox, Grasp, GraspConfig, GraspError,
    GraspObject, GraspScene, JawGrasp, RobustConfig, SuctionGrasp,
};

const DENSITY: f32 = 1000.0;
const SEED: u64 = 7;

fn bin() -> BinBox {
    BinBox {
        min: [0.0, 0.0],
        max: [0.4, 0.3],
        wall_height: 0.12,
    }
}

fn scene(objects: &[GraspObject]) -> GraspScene {
    GraspScene::new(objects, bin()).unwrap()
}

/// A 4 cm cube resting on the floor in the middle of the bin.
fn cube4(id: u32, x: f32, y: f32) -> GraspObject {
    cuboid(id, [x, y, 0.02], [0.02, 0.02, 0.02], 0.0, DENSITY)
}

fn jaw(centre: [f32; 3], axis: [f32; 3]) -> JawGrasp {
    JawGrasp::top_down(centre, axis).unwrap()
}

const DOWN: [f32; 3] = [0.0, 0.0, -1.0];

/// The oracle with the earlier, smaller pose noise (object 4 mm, gripper 3 mm): the known
/// answers below were derived for it.
fn small_noise() -> GraspConfig {
    GraspConfig {
        robust: RobustConfig::SMALL_POSE_NOISE,
        ..GraspConfig::default()
    }
}

/// Seeds every seeded threshold below must hold for.
const SEEDS: core::ops::Range<u64> = 0..12;

/// `small_noise` with `samples` perturbations per grasp: enough that a hand-derived
/// probability p is met within ±4 binomial standard deviations on every seed of [`SEEDS`].
fn small_noise_samples(samples: usize) -> GraspConfig {
    let mut c = small_noise();
    c.robust.samples = samples;
    c
}

#[test]
fn cube_across_opposite_faces_is_high() {
    // Hand-derived, small noise (relative pose σ = √(4² + 3²) = 5 mm per axis). A 4 cm cube
    // leaves 5 mm per side in the 5 cm opening: a finger lands on the box when the relative
    // shift along the axis passes 5 mm (P = 0.683 it does not), and the palm (25 mm above the
    // grasp centre, the box top 20 mm) is hit when the box rises 5 mm relative to it
    // (P = 0.841 it does not): Q ≈ 0.683 · 0.841 = 0.574. A 3 cm cube leaves 1 cm per side
    // and 1 cm under the palm: Q ≈ 0.954 · 0.977 = 0.932. 200 samples: σ_Q ≤ 0.035.
    let cfg = small_noise_samples(200);
    let s4 = scene(&[cube4(1, 0.2, 0.15)]);
    let g4 = jaw([0.2, 0.15, 0.02], [1.0, 0.0, 0.0]);
    let s3 = scene(&[cuboid(2, [0.2, 0.15, 0.015], [0.015; 3], 0.0, DENSITY)]);
    let g3 = jaw([0.2, 0.15, 0.015], [1.0, 0.0, 0.0]);
    for seed in SEEDS {
        let r = evaluate_jaw_grasp(&s4, 0, &g4, &cfg, seed).unwrap();
        assert!(r.collision_free && r.nominal_resists, "{r:?}");
        assert!((0.574 - r.quality).abs() <= 0.14, "seed {seed}: {r:?}");
        assert_eq!(r.solver_failures, 0);
        let r3 = evaluate_jaw_grasp(&s3, 0, &g3, &cfg, seed).unwrap();
        assert!((0.932 - r3.quality).abs() <= 0.07, "seed {seed}: {r3:?}");
        assert!(r3.quality > r.quality, "seed {seed}: {r3:?} vs {r:?}");
    }
}

#[test]
fn dex_net_noise_on_a_4cm_cube_matches_the_hand_derived_quality() {
    // Dex-Net's noise: relative σ = √(10² + 5²) = 11.2 mm per axis. Holds when the shift
    // along the axis stays under 5 mm (P = 0.345), the box rises under 5 mm towards the palm
    // (P = 0.673) and the jaw line still crosses the 4 cm box sideways, |Δy| < 20 mm
    // (P = 0.926): Q ≈ 0.215. 400 samples: σ_Q = 0.021.
    let mut cfg = GraspConfig::default();
    assert_eq!(cfg.robust, RobustConfig::DEX_NET);
    cfg.robust.samples = 400;
    let s = scene(&[cube4(1, 0.2, 0.15)]);
    let g = jaw([0.2, 0.15, 0.02], [1.0, 0.0, 0.0]);
    for seed in SEEDS {
        let r = evaluate_jaw_grasp(&s, 0, &g, &cfg, seed).unwrap();
        assert!((0.215 - r.quality).abs() <= 0.085, "seed {seed}: {r:?}");
    }
}

#[test]
fn finger_force_limit_decides_how_heavy_a_cube_can_be() {
    // Two fingers on opposite faces, gravity along the faces: each friction cone carries at
    // most μ f_max (8 faces: at least μ cos(π/8) f_max) with f_max = 20 N, μ = 0.5, so a cube
    // of mass m holds iff m g ≤ 2 μ c f_max: holds up to 1.88 kg, fails beyond 2.04 kg.
    let cfg = GraspConfig::default();
    let g = jaw([0.2, 0.15, 0.02], [1.0, 0.0, 0.0]);
    let volume = 0.04_f32.powi(3);
    for (mass, holds) in [(1.8_f32, true), (2.1, false)] {
        let s = scene(&[cuboid(1, [0.2, 0.15, 0.02], [0.02; 3], 0.0, mass / volume)]);
        let r = evaluate_jaw_grasp(&s, 0, &g, &cfg, SEED).unwrap();
        assert_eq!(r.nominal_resists, holds, "{mass} kg: {r:?}");
    }
    // A higher limit lifts the heavier one.
    let mut strong = cfg;
    strong.jaw.finger_force_limit = 30.0;
    let s = scene(&[cuboid(1, [0.2, 0.15, 0.02], [0.02; 3], 0.0, 2.1 / volume)]);
    assert!(
        evaluate_jaw_grasp(&s, 0, &g, &strong, SEED)
            .unwrap()
            .nominal_resists
    );
}

#[test]
fn jaw_torsion_decides_an_off_centre_grasp_on_a_bar() {
    // A 4 × 12 × 4 cm bar (0.192 kg, weight 1.884 N) along y, grasped across x at distance
    // d along y from its centre of mass. The contacts lie on the jaw axis, so only the
    // fingers' soft-contact torsion, |τ| ≤ (2/3)·a·μ·f_n = 1.667 mm · f_n each (a = 5 mm),
    // can cancel the weight's torque m g d about that axis: at f_n ≤ 20 N at most
    // 0.0667 N·m, so d ≤ 35.4 mm holds (d = 30 mm needs 0.0565 N·m) and d = 45 mm
    // (0.0848 N·m) fails. Without torsion (patch radius 0) even d = 10 mm fails.
    let cfg = GraspConfig::default();
    let bar = cuboid(1, [0.2, 0.15, 0.02], [0.02, 0.06, 0.02], 0.0, DENSITY);
    let s = scene(&[bar]);
    let at = |d: f32| jaw([0.2, 0.15 + d, 0.02], [1.0, 0.0, 0.0]);
    let r = |d: f32, c: &GraspConfig| evaluate_jaw_grasp(&s, 0, &at(d), c, SEED).unwrap();
    assert!(r(0.03, &cfg).nominal_resists, "{:?}", r(0.03, &cfg));
    assert!(!r(0.045, &cfg).nominal_resists, "{:?}", r(0.045, &cfg));
    let mut no_torsion = cfg;
    no_torsion.contact.patch_radius = 0.0;
    assert!(r(0.0, &no_torsion).nominal_resists);
    assert!(!r(0.01, &no_torsion).nominal_resists);
}

#[test]
fn a_neighbour_beside_the_finger_costs_the_trials_that_reach_it() {
    // The open finger's outer face is 33 mm from the centre of a 4 cm cube's jaw grasp; a
    // neighbour 3 mm beyond it leaves the nominal grasp free, but every trial whose
    // gripper shifts more than 3 mm towards it (σ 3 mm: P = 0.16) collides. The streams
    // are the same with and without it, so its quality is lower by those trials exactly.
    let cfg = small_noise_samples(200);
    let g = jaw([0.2, 0.15, 0.02], [1.0, 0.0, 0.0]);
    let alone = scene(&[cube4(1, 0.2, 0.15)]);
    let beside = scene(&[cube4(1, 0.2, 0.15), cube4(2, 0.2 + 0.036 + 0.02, 0.15)]);
    for seed in SEEDS {
        let a = evaluate_jaw_grasp(&alone, 0, &g, &cfg, seed).unwrap();
        let b = evaluate_jaw_grasp(&beside, 0, &g, &cfg, seed).unwrap();
        assert!(b.collision_free, "seed {seed}: {b:?}");
        assert!(b.quality + 0.03 <= a.quality, "seed {seed}: {b:?} vs {a:?}");
    }
}

#[test]
fn jaws_closing_through_a_thin_neighbour_fail() {
    // A 3 cm cube and a 4 mm plate standing 2 mm beside it, inside the open jaws: the open
    // gripper misses the plate (its finger pad starts 25 mm from the centre, the plate
    // spans 17-21 mm), but the closing finger would pass through it to reach the cube.
    let cfg = GraspConfig::default();
    let cube = cuboid(1, [0.2, 0.15, 0.015], [0.015; 3], 0.0, DENSITY);
    let plate = cuboid(
        2,
        [0.2 + 0.019, 0.15, 0.015],
        [0.002, 0.02, 0.015],
        0.0,
        DENSITY,
    );
    let g = jaw([0.2, 0.15, 0.015], [1.0, 0.0, 0.0]);
    let alone =
        evaluate_jaw_grasp(&scene(core::slice::from_ref(&cube)), 0, &g, &cfg, SEED).unwrap();
    assert!(alone.collision_free && alone.nominal_resists, "{alone:?}");
    let r = evaluate_jaw_grasp(&scene(&[cube.clone(), plate.clone()]), 0, &g, &cfg, SEED).unwrap();
    assert!(r.collision_free, "{r:?}");
    assert!(!r.nominal_resists, "{r:?}");
    // The trials that still hold are those whose cube moved 6 mm or more towards the plate
    // (into it: object pose noise ignores contacts between objects), so the finger reaches
    // the cube before the plate.
    for seed in SEEDS {
        let r =
            evaluate_jaw_grasp(&scene(&[cube.clone(), plate.clone()]), 0, &g, &cfg, seed).unwrap();
        assert!(r.quality <= 0.25, "seed {seed}: {r:?}");
    }
}

#[test]
fn a_sheared_jaw_frame_is_refused() {
    let s = scene(&[cube4(1, 0.2, 0.15)]);
    let (sn, cs) = 1.0_f32.to_radians().sin_cos();
    let sheared = JawGrasp {
        centre: [0.2, 0.15, 0.02],
        axis: [1.0, 0.0, 0.0],
        // unit, but 1° off perpendicular to the axis
        approach: [sn, 0.0, -cs],
    };
    let cfg = GraspConfig::default();
    assert!(matches!(
        evaluate_jaw_grasp(&s, 0, &sheared, &cfg, SEED),
        Err(GraspError::NotOrthonormal { .. })
    ));
    assert!(matches!(
        budge_grasp::jaw_contacts(&s, 0, &sheared, &cfg),
        Err(GraspError::NotOrthonormal { .. })
    ));
}

#[test]
fn cube_on_its_edges_or_too_wide_is_zero() {
    let cfg = GraspConfig::default();
    // Diagonal across a 3 cm cube (42 mm, inside the 5 cm opening, so the open gripper is
    // free): the jaws meet two vertical edges, whose faces are 45° off the axis, outside
    // the 26.6° friction cone: the friction logic, not a collision, refuses it.
    let s = scene(&[cuboid(1, [0.2, 0.15, 0.015], [0.015; 3], 0.0, DENSITY)]);
    let d = core::f32::consts::FRAC_1_SQRT_2;
    let edge =
        evaluate_jaw_grasp(&s, 0, &jaw([0.2, 0.15, 0.015], [d, d, 0.0]), &cfg, SEED).unwrap();
    assert!(edge.collision_free, "{edge:?}");
    assert!(!edge.nominal_resists, "{edge:?}");
    assert!(edge.quality <= 0.05, "{edge:?}");
    // A 6 cm cube does not fit in the 5 cm opening.
    let wide = scene(&[cuboid(
        2,
        [0.2, 0.15, 0.03],
        [0.03, 0.03, 0.03],
        0.0,
        DENSITY,
    )]);
    let r = evaluate_jaw_grasp(
        &wide,
        0,
        &jaw([0.2, 0.15, 0.03], [1.0, 0.0, 0.0]),
        &cfg,
        SEED,
    )
    .unwrap();
    assert!(!r.nominal_resists);
    assert_eq!(r.quality, 0.0, "{r:?}");
}

#[test]
fn cylinder_across_its_axis_beats_a_slanted_line() {
    let cfg = small_noise();
    // Lying on the floor along y, radius 2 cm.
    let s = scene(&[cylinder(
        1,
        [0.2, 0.15, 0.02],
        0.02,
        0.04,
        [0.0, 1.0, 0.0],
        64,
        DENSITY,
    )]);
    let across =
        evaluate_jaw_grasp(&s, 0, &jaw([0.2, 0.15, 0.02], [1.0, 0.0, 0.0]), &cfg, SEED).unwrap();
    // 35° from the cross-section: the surface normals are 35° off the line, outside the
    // 26.6° friction cone of μ = 0.5.
    let (sn, cs) = 35.0_f32.to_radians().sin_cos();
    let slanted =
        evaluate_jaw_grasp(&s, 0, &jaw([0.2, 0.15, 0.02], [cs, sn, 0.0]), &cfg, SEED).unwrap();
    assert!(
        across.nominal_resists && across.quality >= 0.5,
        "{across:?}"
    );
    assert!(!slanted.nominal_resists, "{slanted:?}");
    assert!(
        slanted.quality + 0.4 <= across.quality,
        "{slanted:?} vs {across:?}"
    );
}

#[test]
fn suction_on_a_flat_top_over_the_centre_of_mass_seals_and_holds() {
    let s = scene(&[cube4(1, 0.2, 0.15)]);
    let g = SuctionGrasp {
        target: [0.2, 0.15, 0.04],
        approach: DOWN,
    };
    let r = evaluate_suction_grasp(&s, 0, &g, &small_noise(), SEED).unwrap();
    assert!(r.collision_free && r.nominal_resists, "{r:?}");
    assert!(r.quality >= 0.85, "{r:?}");
}

#[test]
fn suction_on_an_edge_or_a_tight_curve_does_not_seal() {
    let cfg = GraspConfig::default();
    let s = scene(&[cube4(1, 0.2, 0.15)]);
    // On the top edge x = 0.22: half the rim hangs over the side.
    let edge = SuctionGrasp {
        target: [0.22, 0.15, 0.04],
        approach: DOWN,
    };
    let r = evaluate_suction_grasp(&s, 0, &edge, &cfg, SEED).unwrap();
    assert!(!r.nominal_resists, "{r:?}");
    assert!(r.quality <= 0.2, "{r:?}");
    // Top line of cylinders of radius 1 cm (springs over-stretch) and 5 mm (rim misses).
    for radius in [0.01_f32, 0.005] {
        let s = scene(&[cylinder(
            2,
            [0.2, 0.15, radius],
            radius,
            0.04,
            [0.0, 1.0, 0.0],
            96,
            DENSITY,
        )]);
        let g = SuctionGrasp {
            target: [0.2, 0.15, 2.0 * radius],
            approach: DOWN,
        };
        let r = evaluate_suction_grasp(&s, 0, &g, &cfg, SEED).unwrap();
        assert!(!r.nominal_resists, "radius {radius}: {r:?}");
        assert_eq!(r.quality, 0.0, "radius {radius}: {r:?}");
    }
    // A gentle curve (radius 4 cm) still seals: the test above is about tightness.
    let s = scene(&[cylinder(
        3,
        [0.2, 0.15, 0.04],
        0.04,
        0.04,
        [0.0, 1.0, 0.0],
        128,
        DENSITY,
    )]);
    let g = SuctionGrasp {
        target: [0.2, 0.15, 0.08],
        approach: DOWN,
    };
    assert!(
        evaluate_suction_grasp(&s, 0, &g, &cfg, SEED)
            .unwrap()
            .nominal_resists
    );
}

#[test]
fn heavy_object_far_from_the_cup_axis_is_lower() {
    let cfg = small_noise();
    // A 16 × 4 × 4 cm bar of 0.5 kg: at 6 cm from the centre of mass its weight bends the
    // cup by ~0.29 N·m, past the π r κ material limit.
    let mut bar = cuboid(1, [0.2, 0.15, 0.02], [0.08, 0.02, 0.02], 0.0, DENSITY);
    bar.mass = 0.5;
    let s = scene(&[bar]);
    let centre = evaluate_suction_grasp(
        &s,
        0,
        &SuctionGrasp {
            target: [0.2, 0.15, 0.04],
            approach: DOWN,
        },
        &cfg,
        SEED,
    )
    .unwrap();
    let far = evaluate_suction_grasp(
        &s,
        0,
        &SuctionGrasp {
            target: [0.26, 0.15, 0.04],
            approach: DOWN,
        },
        &cfg,
        SEED,
    )
    .unwrap();
    assert!(
        centre.nominal_resists && centre.quality >= 0.7,
        "{centre:?}"
    );
    assert!(!far.nominal_resists, "{far:?}");
    assert!(far.quality + 0.5 <= centre.quality, "{far:?} vs {centre:?}");
}

#[test]
fn boxes_pressed_together_in_a_corner_have_no_jaw_grasp_until_separated() {
    let cfg = small_noise();
    // A in the corner (0, 0), B against A's +x face and the y = 0 wall.
    let a = cube4(1, 0.02, 0.02);
    let b = cube4(2, 0.06, 0.02);
    let pressed = evaluate(&scene(&[a.clone(), b]), &cfg, SEED).unwrap();
    for o in &pressed.objects {
        assert!(o.parallel_jaw.sampled > 50, "{o:?}");
        assert_eq!(o.parallel_jaw.kept, 0, "{o:?}");
    }
    assert_eq!(pressed.q_jaw, 0.0);
    // Suction from above is still available on both tops.
    assert!(pressed.q_suction >= 0.85, "{}", pressed.q_suction);
    // B pushed to the middle of the bin.
    let apart = evaluate(&scene(&[a, cube4(2, 0.2, 0.15)]), &cfg, SEED).unwrap();
    assert!(apart.q_jaw >= 0.5, "{}", apart.q_jaw);
    let best = apart.best_jaw.unwrap();
    assert_eq!(best.object_id, 2);
    assert!(matches!(best.scored.grasp, Grasp::ParallelJaw(_)));
    assert_eq!(apart.objects[0].parallel_jaw.kept, 0);
    assert_eq!(apart.q_overall, apart.q_jaw.max(apart.q_suction));
}

#[test]
fn same_seed_same_bits_on_any_thread_count() {
    let cfg = GraspConfig::default();
    let objs = [
        cube4(1, 0.1, 0.1),
        cylinder(
            2,
            [0.25, 0.15, 0.02],
            0.02,
            0.04,
            [1.0, 1.0, 0.0],
            32,
            DENSITY,
        ),
        cuboid(3, [0.16, 0.2, 0.015], [0.03, 0.015, 0.015], 0.4, DENSITY),
    ];
    let s = scene(&objs);
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| evaluate(&s, &cfg, 42).unwrap())
    };
    let one = run(1);
    let two = run(2);
    assert_eq!(one, two);
    assert_eq!(
        serde_json::to_string(&one).unwrap(),
        serde_json::to_string(&two).unwrap()
    );
    assert!(one.q_overall > 0.0);
    // A different seed samples different grasps.
    let other = evaluate(&s, &cfg, 43).unwrap();
    assert_ne!(
        other.objects[0].parallel_jaw.best,
        one.objects[0].parallel_jaw.best
    );
}

#[test]
fn bad_input_is_a_typed_error() {
    let mut o = cube4(1, 0.2, 0.15);
    o.vertices[3][1] = f32::NAN;
    assert!(matches!(
        GraspScene::new(&[o], bin()),
        Err(GraspError::BadObject { id: 1, .. })
    ));
    let mut o = cube4(1, 0.2, 0.15);
    o.triangles[0][0] = 99;
    assert!(matches!(
        GraspScene::new(&[o], bin()),
        Err(GraspError::BadObject { .. })
    ));
    let mut o = cube4(1, 0.2, 0.15);
    o.mass = 0.0;
    assert!(GraspScene::new(&[o], bin()).is_err());
    assert_eq!(
        GraspScene::new(&[cube4(4, 0.1, 0.1), cube4(4, 0.2, 0.1)], bin()).unwrap_err(),
        GraspError::DuplicateId(4)
    );
    let flat = BinBox {
        min: [0.0, 0.0],
        max: [0.0, 0.3],
        wall_height: 0.1,
    };
    assert!(matches!(
        GraspScene::new(&[], flat),
        Err(GraspError::BadBin(_))
    ));
    let s = scene(&[cube4(1, 0.2, 0.15)]);
    let cfg = GraspConfig::default();
    let g = jaw([0.2, 0.15, 0.02], [1.0, 0.0, 0.0]);
    assert!(matches!(
        evaluate_jaw_grasp(&s, 3, &g, &cfg, 0),
        Err(GraspError::NoSuchObject { index: 3, len: 1 })
    ));
    let bad = JawGrasp {
        axis: [2.0, 0.0, 0.0],
        ..g
    };
    assert!(matches!(
        evaluate_jaw_grasp(&s, 0, &bad, &cfg, 0),
        Err(GraspError::BadGrasp(_))
    ));
    let mut c = cfg;
    c.robust.samples = 0;
    assert!(matches!(evaluate(&s, &c, 0), Err(GraspError::BadConfig(_))));
    // An empty heap has no grasp at all.
    let empty = evaluate(&scene(&[]), &cfg, 0).unwrap();
    assert_eq!((empty.q_overall, empty.best_overall), (0.0, None));
}

/// Degenerate but finite input (flat pieces, slivers, far-away coordinates) is refused or
/// scored, never a panic.
#[test]
fn degenerate_input_never_panics() {
    let cfg = GraspConfig::default();
    // A flat convex piece: all points in z = 0.
    let mut flat = cube4(1, 0.2, 0.15);
    flat.convex_pieces = vec![vec![
        [0.0, 0.0, 0.0],
        [0.1, 0.0, 0.0],
        [0.0, 0.1, 0.0],
        [0.1, 0.1, 0.0],
    ]];
    assert!(GraspScene::new(&[flat], bin()).is_err());
    // A flat piece beside a solid one is left out (nothing to collide with): the object
    // scores exactly as without it.
    let mut with_flat = cube4(6, 0.2, 0.15);
    let solid = with_flat.clone();
    with_flat.convex_pieces.push(vec![
        [0.19, 0.14, 0.03],
        [0.21, 0.14, 0.03],
        [0.19, 0.16, 0.03],
        [0.21, 0.16, 0.03],
    ]);
    assert_eq!(
        evaluate(&scene(&[with_flat]), &cfg, 3).unwrap(),
        evaluate(&scene(&[solid]), &cfg, 3).unwrap()
    );
    // Repeated points only.
    let mut dup = cube4(2, 0.2, 0.15);
    dup.convex_pieces = vec![vec![[0.1, 0.1, 0.1]; 6]];
    assert!(GraspScene::new(&[dup], bin()).is_err());
    // Far outside the bin and absurdly far away.
    let mut far = cube4(3, 0.2, 0.15);
    for v in far
        .vertices
        .iter_mut()
        .chain(far.convex_pieces.iter_mut().flatten())
    {
        v[0] += 1e7;
    }
    assert!(matches!(
        GraspScene::new(&[far], bin()),
        Err(GraspError::BadObject { .. })
    ));
    // A sliver box (0.1 mm thick) and a tiny one are scored without trouble.
    let sliver = cuboid(4, [0.2, 0.15, 0.00005], [0.02, 0.02, 0.00005], 0.0, DENSITY);
    let tiny = cuboid(5, [0.1, 0.1, 0.0005], [0.0005; 3], 0.0, DENSITY);
    let q = evaluate(&scene(&[sliver, tiny]), &cfg, 1).unwrap();
    assert!((0.0..=1.0).contains(&q.q_overall));
}

/// A groove (`slope` > 0) or a ridge (`slope` < 0) along y through (0.2, 0.15, 0.03): two
/// 1 cm slabs whose top faces rise (groove) or fall (ridge) at `slope` radians on either
/// side of the line. 50 g, centre of mass 5 mm under the line.
fn groove(id: u32, slope: f32) -> GraspObject {
    let p0 = [0.2_f32, 0.15, 0.03];
    let (length, half_width, thickness) = (0.02_f32, 0.02_f32, 0.01_f32);
    // The groove's slabs overlap by 1 mm under the line so the line itself is inside.
    let overlap = if slope > 0.0 { 0.001 } else { 0.0 };
    let (sn, cs) = slope.sin_cos();
    // (along the slab towards its far end, a range along it): right slab, then left.
    let slabs = [
        ([cs, 0.0, sn], [-overlap, length]),
        ([cs, 0.0, -sn], [-length, overlap]),
    ];
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    let mut convex_pieces = Vec::new();
    for (e0, [a0, a1]) in slabs {
        // Right-handed frame (e0, y, e2 = e0 × y): e2 is the slab's outward top normal.
        let e2 = [-e0[2], 0.0, e0[0]];
        let mut corners = Vec::with_capacity(8);
        for i in 0..8_u32 {
            let a = if i & 1 == 0 { a0 } else { a1 };
            let b = if i & 2 == 0 { -half_width } else { half_width };
            let c = if i & 4 == 0 { -thickness } else { 0.0 };
            corners.push([
                p0[0] + e0[0] * a + e2[0] * c,
                p0[1] + b,
                p0[2] + e0[2] * a + e2[2] * c,
            ]);
        }
        let base = vertices.len() as u32;
        let box_tris = cuboid(0, [0.0; 3], [1.0; 3], 0.0, 1.0).triangles;
        triangles.extend(box_tris.iter().map(|t| t.map(|k| k + base)));
        vertices.extend_from_slice(&corners);
        convex_pieces.push(corners);
    }
    GraspObject {
        id,
        vertices,
        triangles,
        convex_pieces,
        mass: 0.05,
        com: [p0[0], p0[1], p0[2] - 0.005],
    }
}

#[test]
fn suction_seal_checks_compression_as_well_as_stretch() {
    // Cup r = 7.5 mm, apex h = 15 mm above the axis contact, cone springs of rest length
    // √(r² + h²) = 16.77 mm, at most 10 % longer or shorter. On a groove of slope α the rim
    // point across the line sits r·tan α higher than the axis contact, so its cone spring
    // is √(r² + (h − r tan α)²) long; on a ridge as much lower, √(r² + (h + r tan α)²).
    //   α = 20°: groove 14.38 mm (−14.3 %, no seal), ridge 19.25 mm (+14.8 %, no seal);
    //   α = 10°: groove 15.64 mm (−6.8 %, seals),    ridge 17.97 mm (+7.2 %, seals).
    // Stretch alone would let the 20° groove seal while its mirror image fails.
    let cfg = GraspConfig::default();
    let g = SuctionGrasp {
        target: [0.2, 0.15, 0.03],
        approach: DOWN,
    };
    for (degrees, seals) in [(20.0_f32, false), (10.0, true)] {
        for sign in [1.0_f32, -1.0] {
            let s = scene(&[groove(1, sign * degrees.to_radians())]);
            let r = evaluate_suction_grasp(&s, 0, &g, &cfg, SEED).unwrap();
            let shape = if sign > 0.0 { "groove" } else { "ridge" };
            assert!(r.collision_free, "{shape} {degrees}°: {r:?}");
            assert_eq!(r.nominal_resists, seals, "{shape} {degrees}°: {r:?}");
        }
    }
}

/// A 2 mm plate standing on its edge, its faces normal to x, of `mass` kg, `half_y` wide.
fn plate(mass: f32, half_y: f32) -> GraspObject {
    let half = [0.001, half_y, 0.02];
    let volume = 8.0 * half[0] * half[1] * half[2];
    cuboid(1, [0.2, 0.15, 0.05], half, 0.0, mass / volume)
}

/// A cup on the plate's −x face at `y`, approaching along +x.
fn side_cup(y: f32) -> SuctionGrasp {
    SuctionGrasp {
        target: [0.199, y, 0.05],
        approach: [1.0, 0.0, 0.0],
    }
}

#[test]
fn suction_friction_decides_a_side_grasp_on_a_thin_plate() {
    // The cup holds the plate's face from the side: the weight m g lies in the cup's
    // tangent plane (f_z = 0), so friction needs √3 m g ≤ μ V, m ≤ 0.5 · 250 / (√3 · 9.81)
    // = 7.36 kg; the centre of mass is 1 mm behind the face, so bending needs
    // √2 · 0.001 m g ≤ π r κ = 0.118 N·m, m ≤ 8.49 kg. Between the two, friction decides:
    // 7.0 kg holds, 7.7 kg slips, and at μ = 0.6 (limit 8.83 kg) 7.7 kg holds again.
    // (With V = 250 N friction binds only for masses no bin object has.)
    let cfg = GraspConfig::default();
    let g = side_cup(0.15);
    let holds = |mass: f32, c: &GraspConfig| {
        let r = evaluate_suction_grasp(&scene(&[plate(mass, 0.02)]), 0, &g, c, SEED).unwrap();
        assert!(r.collision_free, "{mass} kg: {r:?}");
        r.nominal_resists
    };
    assert!(holds(7.0, &cfg));
    assert!(!holds(7.7, &cfg));
    let mut grippy = cfg;
    grippy.contact.friction = 0.6;
    assert!(holds(7.7, &grippy));
}

#[test]
fn suction_torsion_decides_an_off_centre_side_grasp() {
    // A 2 kg, 10 cm wide plate held from the side d off its centre of mass sideways: the
    // weight's torque about the cup axis is d m g and the ring's torsion limit is
    // √3|τ_z| ≤ r μ V = 0.0075 · 0.5 · 250 = 0.9375 N·m, so d ≤ 27.6 mm. Friction
    // (√3 · 19.6 N ≤ 125 N) and bending (√2 · 0.001 m g = 0.028 ≤ 0.118 N·m) have room:
    // torsion decides. 25 mm holds, 30 mm twists off.
    let cfg = GraspConfig::default();
    let s = scene(&[plate(2.0, 0.05)]);
    let at = |d: f32| evaluate_suction_grasp(&s, 0, &side_cup(0.15 + d), &cfg, SEED).unwrap();
    assert!(at(0.025).nominal_resists, "{:?}", at(0.025));
    assert!(!at(0.03).nominal_resists, "{:?}", at(0.03));
}
