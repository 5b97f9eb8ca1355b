//! Invariants for arbitrary scenes: every push stays in the bin, passes an independent
//! re-check of admissibility, goes through its target's centroid, and is bit-identical when
//! planned twice; arbitrary invalid input gives errors, never panics.
//!
//! The re-check is deliberately not the planner's GJK code: it samples the sweep every
//! 0.25 mm and tests rectangle-polygon overlap with the separating axis theorem.

use budge::clearance::Strictness;
use budge::{Bin, Config, Planner, Policy, PushAction, Pusher, Scene};
use proptest::prelude::*;

type TestScene = Scene<12, 64>;

#[derive(Clone, Debug)]
struct RandomBox {
    centre: [f32; 2],
    half: [f32; 2],
    angle: f32,
    top: f32,
}

fn bin_strategy() -> impl Strategy<Value = Bin> {
    (0.25f32..0.8, 0.2f32..0.6).prop_map(|(sx, sy)| Bin {
        min: [-0.5 * sx, 0.1],
        max: [0.5 * sx, 0.1 + sy],
        wall_height: 0.12,
    })
}

fn boxes_strategy() -> impl Strategy<Value = Vec<RandomBox>> {
    prop::collection::vec(
        (
            (0.0f32..1.0, 0.0f32..1.0),
            (0.008f32..0.05, 0.008f32..0.05),
            0.0f32..core::f32::consts::PI,
            0.004f32..0.12,
        )
            .prop_map(|((u, v), (hx, hy), angle, top)| RandomBox {
                centre: [u, v],
                half: [hx, hy],
                angle,
                top,
            }),
        1..10,
    )
}

/// A box's top face as a 7 x 7 grid, kept inside the bin.
fn points(bin: &Bin, b: &RandomBox) -> Vec<[f32; 3]> {
    let [sx, sy] = bin.size();
    let c = [bin.min[0] + b.centre[0] * sx, bin.min[1] + b.centre[1] * sy];
    let (s, co) = b.angle.sin_cos();
    let mut out = Vec::new();
    for i in 0..7 {
        for j in 0..7 {
            let (a, e) = (
                (i as f32 / 3.0 - 1.0) * b.half[0],
                (j as f32 / 3.0 - 1.0) * b.half[1],
            );
            let x = (c[0] + co * a - s * e).clamp(bin.min[0], bin.max[0]);
            let y = (c[1] + s * a + co * e).clamp(bin.min[1], bin.max[1]);
            out.push([x, y, b.top]);
        }
    }
    out
}

fn build(bin: Bin, boxes: &[RandomBox]) -> TestScene {
    let mut scene = TestScene::new(bin, Pusher::default()).unwrap();
    for b in boxes {
        scene.add_cluster(&points(&bin, b)).unwrap();
    }
    scene
}

type V = [f64; 2];

fn pusher_polygon(p: &Pusher, centre: V, dir: V) -> [V; 4] {
    let (t, w) = (0.5 * p.thickness as f64, 0.5 * p.width as f64);
    let n = [-dir[1], dir[0]];
    let at = |a: f64, b: f64| {
        [
            centre[0] + dir[0] * a + n[0] * b,
            centre[1] + dir[1] * a + n[1] * b,
        ]
    };
    [at(t, w), at(-t, w), at(-t, -w), at(t, -w)]
}

/// Separating axis test for two convex polygons (any vertex order); a segment counts.
fn overlap(a: &[V], b: &[V], slack: f64) -> bool {
    let axes = |poly: &[V]| -> Vec<V> {
        let mut out = Vec::new();
        for k in 0..poly.len() {
            let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
            let e = [q[0] - p[0], q[1] - p[1]];
            let len = (e[0] * e[0] + e[1] * e[1]).sqrt();
            if len > 1e-12 {
                out.push([-e[1] / len, e[0] / len]);
                out.push([e[0] / len, e[1] / len]);
            }
        }
        out
    };
    for axis in axes(a).into_iter().chain(axes(b)) {
        let proj = |poly: &[V]| {
            poly.iter().fold((f64::MAX, f64::MIN), |(lo, hi), v| {
                let d = v[0] * axis[0] + v[1] * axis[1];
                (lo.min(d), hi.max(d))
            })
        };
        let ((a0, a1), (b0, b1)) = (proj(a), proj(b));
        if a1 + slack < b0 || b1 + slack < a0 {
            return false;
        }
    }
    true
}

/// Euclidean distance between two convex polygons, 0 when they overlap: for disjoint convex
/// polygons the closest pair is a vertex of one and an edge of the other. (A separating-axis
/// gap is only a lower bound of it, too strict where two corners face each other.)
fn distance(a: &[V], b: &[V]) -> f64 {
    if overlap(a, b, 0.0) {
        return 0.0;
    }
    let point_segment = |p: V, s: V, e: V| {
        let d = [e[0] - s[0], e[1] - s[1]];
        let len2 = d[0] * d[0] + d[1] * d[1];
        let t = if len2 > 0.0 {
            (((p[0] - s[0]) * d[0] + (p[1] - s[1]) * d[1]) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let q = [s[0] + t * d[0] - p[0], s[1] + t * d[1] - p[1]];
        (q[0] * q[0] + q[1] * q[1]).sqrt()
    };
    let one_way = |a: &[V], b: &[V]| {
        let mut best = f64::MAX;
        for &p in a {
            for k in 0..b.len() {
                best = best.min(point_segment(p, b[k], b[(k + 1) % b.len()]));
            }
        }
        best
    };
    one_way(a, b).min(one_way(b, a))
}

fn hull(scene: &TestScene, k: usize) -> Vec<V> {
    scene.footprints()[k]
        .hull
        .vertices()
        .iter()
        .map(|v| [v[0] as f64, v[1] as f64])
        .collect()
}

/// The independent re-check. Panics with a reason when the push is not admissible.
fn recheck(scene: &TestScene, config: &Config, push: &PushAction, strictness: Strictness) {
    let bin = scene.bin();
    let pusher = scene.pusher();
    let z = push.start[2];
    assert_eq!(push.start[2], push.end[2], "level push");
    let s = [push.start[0] as f64, push.start[1] as f64];
    let e = [push.end[0] as f64, push.end[1] as f64];
    let len = ((e[0] - s[0]).powi(2) + (e[1] - s[1]).powi(2)).sqrt();
    assert!(len > 0.0);
    let dir = [(e[0] - s[0]) / len, (e[1] - s[1]) / len];
    let target = &scene.footprints()[push.target];
    // Through the centroid.
    let rel = [
        target.centroid[0] as f64 - s[0],
        target.centroid[1] as f64 - s[1],
    ];
    assert!(
        (rel[0] * dir[1] - rel[1] * dir[0]).abs() < 1e-4,
        "line misses centroid"
    );
    assert!(
        (z as f64) < target.top_height as f64,
        "pushes above the target"
    );
    // Inside the bin at both ends (so along the whole sweep: the bin is convex).
    for centre in [s, e] {
        for v in pusher_polygon(pusher, centre, dir) {
            let inside = v[0] >= bin.min[0] as f64 - 1e-6
                && v[0] <= bin.max[0] as f64 + 1e-6
                && v[1] >= bin.min[1] as f64 - 1e-6
                && v[1] <= bin.max[1] as f64 + 1e-6;
            assert!(inside, "pusher leaves the bin at {v:?}");
        }
    }
    let obstacles: Vec<usize> = (0..scene.len())
        .filter(|&k| scene.footprints()[k].top_height > z)
        .collect();
    // Lowered pusher overlaps nothing (with the configured margin, less rounding).
    let start_poly = pusher_polygon(pusher, s, dir);
    let margin = config.collision_margin as f64 - 1e-5;
    for &k in &obstacles {
        let gap = distance(&start_poly, &hull(scene, k));
        assert!(gap >= margin, "lowered within {gap} m of {k}");
    }
    // Walk the sweep: the first obstacle touched must be the target (Full), and the target
    // must be touched early enough to be pushed `min_push_travel`.
    let step = 0.000_25;
    let mut t = 0.0;
    let mut first = None;
    while t <= len {
        let poly = pusher_polygon(pusher, [s[0] + dir[0] * t, s[1] + dir[1] * t], dir);
        if let Some(&k) = obstacles
            .iter()
            .find(|&&k| overlap(&poly, &hull(scene, k), -1e-6))
        {
            first = Some((k, t));
            break;
        }
        t += step;
    }
    let (k, t) = first.expect("the sweep touches nothing");
    if strictness == Strictness::Full {
        // A neighbour touched within one step of the target is a tie the sampler cannot
        // order; the planner's exact times decide those.
        if k != push.target {
            let poly = pusher_polygon(
                pusher,
                [s[0] + dir[0] * (t + step), s[1] + dir[1] * (t + step)],
                dir,
            );
            assert!(
                overlap(&poly, &hull(scene, push.target), 1e-6),
                "first contact is {k}, not the target"
            );
        }
    }
    // Reaches the target.
    let mut reached = false;
    let mut u = 0.0;
    // Contact found by sampling can lag the exact one by up to a step.
    while u <= len - config.min_push_travel as f64 + step {
        let poly = pusher_polygon(pusher, [s[0] + dir[0] * u, s[1] + dir[1] * u], dir);
        if overlap(&poly, &hull(scene, push.target), 1e-6) {
            reached = true;
            break;
        }
        u += step;
    }
    assert!(
        reached,
        "the push never moves the target by min_push_travel"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn pushes_are_admissible_and_deterministic(bin in bin_strategy(), boxes in boxes_strategy(), seed in any::<u64>()) {
        let scene = build(bin, &boxes);
        let config = Config::default();
        let planner = Planner::new(config).unwrap();
        for policy in Policy::ALL {
            let first = planner.plan(&scene, policy, seed);
            let again = planner.plan(&scene.clone(), policy, seed);
            match (&first, &again) {
                (Ok(a), Ok(b)) => {
                    prop_assert_eq!(a.start.map(f32::to_bits), b.start.map(f32::to_bits));
                    prop_assert_eq!(a.end.map(f32::to_bits), b.end.map(f32::to_bits));
                    prop_assert_eq!(a.score.to_bits(), b.score.to_bits());
                    let strictness = if policy == Policy::QuasiRandom { Strictness::Executable } else { Strictness::Full };
                    recheck(&scene, &config, a, strictness);
                    prop_assert!(budge::clearance::check(&scene, &config, a.target, a.start, a.end, strictness).is_ok());
                }
                (Err(a), Err(b)) => prop_assert_eq!(a, b),
                _ => prop_assert!(false, "planning twice disagreed"),
            }
        }
    }

    #[test]
    fn arbitrary_input_never_panics(
        bin in (any::<f32>(), any::<f32>(), any::<f32>(), any::<f32>(), any::<f32>()),
        pusher in (any::<f32>(), any::<f32>(), any::<f32>()),
        clusters in prop::collection::vec(prop::collection::vec((any::<f32>(), any::<f32>(), any::<f32>()), 0..80), 0..16),
        seed in any::<u64>(),
    ) {
        let bin = Bin { min: [bin.0, bin.1], max: [bin.2, bin.3], wall_height: bin.4 };
        let pusher = Pusher { width: pusher.0, thickness: pusher.1, height: pusher.2 };
        if let Ok(mut scene) = TestScene::new(bin, pusher) {
            for c in &clusters {
                let pts: Vec<[f32; 3]> = c.iter().map(|p| [p.0, p.1, p.2]).collect();
                let before = scene.len();
                match scene.add_cluster(&pts) {
                    Ok(i) => prop_assert_eq!(i, before),
                    Err(_) => prop_assert_eq!(scene.len(), before),
                }
            }
            let planner = Planner::new(Config::default()).unwrap();
            for policy in Policy::ALL {
                if let Ok(p) = planner.plan(&scene, policy, seed) {
                    prop_assert!(p.start.iter().chain(&p.end).all(|v| v.is_finite()));
                }
            }
        }
    }

    #[test]
    fn valid_bins_with_wild_clusters_never_panic(
        bin in bin_strategy(),
        clusters in prop::collection::vec(prop::collection::vec((-1.0f32..1.0, -1.0f32..1.0, -0.1f32..0.3), 2..40), 1..14),
        seed in any::<u64>(),
    ) {
        let mut scene = TestScene::new(bin, Pusher::default()).unwrap();
        for c in &clusters {
            let pts: Vec<[f32; 3]> = c.iter().map(|p| [p.0, p.1, p.2]).collect();
            let _ = scene.add_cluster(&pts);
        }
        let config = Config::default();
        let planner = Planner::new(config).unwrap();
        for policy in Policy::ALL {
            if let Ok(p) = planner.plan(&scene, policy, seed) {
                let strictness = if policy == Policy::QuasiRandom { Strictness::Executable } else { Strictness::Full };
                prop_assert!(budge::clearance::check(&scene, &config, p.target, p.start, p.end, strictness).is_ok());
            }
        }
    }
}
