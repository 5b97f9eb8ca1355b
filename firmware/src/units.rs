//! The unit-cost image (`--features unit-costs`): the largest instruction counts of one GJK
//! gap, one sweep, one pair of the maximum-clearance fan, one clearance check, the check's
//! exact pusher tests against one footprint, one free-space search, and the scene build's
//! `Scene::new`, one cluster record decoded and added, one decoded and refused, behind the
//! README's analytic bounds.

use budge::Planner;
use budge_corpus::format::Writer;
use budge_corpus::record::Line;
use budge_corpus::{Corpus, Kind, K, MAX_CLUSTERS, MAX_POINTS, P};

use crate::counter::{ticks, INSN_PER_TICK};
use crate::{exit_failure, Out};

/// Largest instruction count of `f` over `cases` calls (`f(k)` for k in 0..cases).
fn largest(cases: u32, mut f: impl FnMut(u32)) -> u64 {
    let mut worst = 0;
    for k in 0..cases {
        let start = ticks();
        f(k);
        worst = worst.max((ticks() - start) * INSN_PER_TICK);
    }
    worst
}

/// `P` points on a circle of radius `r` around `centre`, top at `top`: the footprint hull
/// exceeds the 32-vertex cap, so it is the 32-vertex enclosing polygon, the largest a
/// footprint gets.
fn disc(centre: [f32; 2], r: f32, top: f32) -> [[f32; 3]; P] {
    let mut points = [[0.0; 3]; P];
    for (k, p) in points.iter_mut().enumerate() {
        let a = k as f32 * core::f32::consts::TAU / P as f32;
        *p = [
            centre[0] + r * libm::cosf(a),
            centre[1] + r * libm::sinf(a),
            top,
        ];
    }
    points
}

/// The unit costs behind the README's analytic bounds: the largest instruction count of one
/// GJK gap and one GJK sweep between two 32-vertex footprints (near, touching, overlapping
/// and far poses in 64 directions each), of one pair of the maximum-clearance fan (the same
/// poses in 16 directions), of one clearance check in a one-cluster scene, and of one
/// free-space search in a one-cluster scene (default config).
pub(crate) fn unit_costs(out: &mut Out, planner: &Planner) {
    use budge::{clearance, unit, Bin, Pusher, Scene};
    use core::hint::black_box;
    let direction = |k: u32, of: u32| {
        let a = k as f32 * core::f32::consts::TAU / of as f32;
        [libm::cosf(a), libm::sinf(a)]
    };
    let (r, a, b) = (0.03, [0.15, 0.2], [0.3, 0.2]);
    let mut pair: Scene<2, P> = match Scene::new(Bin::TOTE, Pusher::default()) {
        Ok(s) => s,
        Err(_) => exit_failure(out, b"unit scene refused"),
    };
    if pair.add_cluster(&disc(a, r, 0.04)).is_err() || pair.add_cluster(&disc(b, r, 0.04)).is_err()
    {
        exit_failure(out, b"unit cluster refused");
    }
    // Distances between centres: overlapping, touching, near, far.
    let spans = [0.03, 0.06, 0.061, 0.07, 0.1, 0.2];
    let gap = largest(64 * spans.len() as u32, |k| {
        let d = direction(k % 64, 64);
        let span = spans[(k / 64) as usize % spans.len()];
        let offset = [b[0] - a[0] + span * d[0], b[1] - a[1] + span * d[1]];
        black_box(unit::gap(black_box(&pair), 0, 1, offset));
    });
    // The clearance check's exact work per footprint: the pusher lowered around the second
    // disc (inside it, touching, near, far), facing it and turned 45° off, in 64 directions.
    let margin = planner.config().collision_margin;
    let pusher = largest(2 * 64 * spans.len() as u32, |k| {
        let d = direction(k % 64, 64);
        let span = spans[(k / 64) as usize % spans.len()] - 0.03;
        let start = [b[0] - span * d[0], b[1] - span * d[1]];
        let facing = if k / (64 * spans.len() as u32) == 0 {
            d
        } else {
            direction(8 * (k % 8) + 8, 64)
        };
        black_box(unit::pusher_pass(
            black_box(&pair),
            1,
            start,
            facing,
            margin,
        ));
    });
    let sweep = largest(256, |k| {
        black_box(unit::time_of_impact(
            black_box(&pair),
            0,
            1,
            direction(k, 256),
        ));
    });
    // The maximum-clearance policy's work per pair (a Minkowski difference walked by the
    // fan of the configured directions both ways): the discs overlapping, touching, near
    // and far (the spans up to 10 cm, which keep both in the tote), the second around the
    // first, at the tote's centre, in 16 directions.
    let fans = planner.config().clearance_directions;
    let (mid, near_spans) = ([0.25, 0.2], &spans[..5]);
    let mut fan = 0;
    for k in 0..16 * near_spans.len() as u32 {
        let d = direction(k % 16, 16);
        let span = near_spans[(k / 16) as usize % near_spans.len()];
        let there = [mid[0] + span * d[0], mid[1] + span * d[1]];
        let mut moved: Scene<2, P> = match Scene::new(Bin::TOTE, Pusher::default()) {
            Ok(s) => s,
            Err(_) => exit_failure(out, b"unit scene refused"),
        };
        if moved.add_cluster(&disc(mid, r, 0.04)).is_err()
            || moved.add_cluster(&disc(there, r, 0.04)).is_err()
        {
            exit_failure(out, b"unit cluster refused");
        }
        fan = fan.max(largest(1, |_| {
            black_box(unit::clearance_fan(black_box(&moved), 0, 1, fans));
        }));
    }
    let mut single: Scene<1, P> = match Scene::new(Bin::TOTE, Pusher::default()) {
        Ok(s) => s,
        Err(_) => exit_failure(out, b"unit scene refused"),
    };
    let c = [0.25, 0.2];
    if single.add_cluster(&disc(c, r, 0.04)).is_err() {
        exit_failure(out, b"unit cluster refused");
    }
    let config = planner.config();
    let check = largest(64, |k| {
        let d = direction(k, 64);
        let back = r + 0.02;
        let start = [c[0] - back * d[0], c[1] - back * d[1], 0.02];
        let end = [c[0] + 0.05 * d[0], c[1] + 0.05 * d[1], 0.02];
        let full = clearance::Strictness::Full;
        black_box(clearance::check(
            black_box(&single),
            config,
            0,
            start,
            end,
            full,
        ))
        .ok();
    });
    let search = largest(1, |_| {
        black_box(unit::free_space_point(black_box(&single), config, 0));
    });
    let (new, cluster, refusal) = build_costs(out);
    let mut l = Line::new();
    l.str("unit_build new ")
        .dec(new)
        .str(" cluster ")
        .dec(cluster)
        .str(" refusal ")
        .dec(refusal)
        .str(" records ")
        .dec(MAX_CLUSTERS as u64);
    out.line(&l);
    l.clear();
    l.str("unit gap ")
        .dec(gap)
        .str(" sweep ")
        .dec(sweep)
        .str(" fan ")
        .dec(fan)
        .str(" check ")
        .dec(check)
        .str(" pusher ")
        .dec(pusher)
        .str(" search ")
        .dec(search);
    out.line(&l);
    l.clear();
    l.str("config grid ")
        .dec(u64::from(config.free_space_grid))
        .str(" refinements ")
        .dec(u64::from(config.free_space_refinements))
        .str(" clearance_directions ")
        .dec(u64::from(config.clearance_directions))
        .str(" search_directions ")
        .dec(u64::from(config.search_directions))
        .str(" attempts ")
        .dec(u64::from(config.quasi_random_attempts));
    out.line(&l);
}

/// Bytes of a one-scene corpus holding one cluster of at most `MAX_POINTS` points.
const ONE_CLUSTER_BYTES: usize = 64 + 4 + 12 * MAX_POINTS;

/// The scene build's unit costs, as the corpus run measures a build (each cluster record
/// decoded, then added): `Scene::<K, P>::new`; one record of `P` points decoded and added,
/// the largest over clusters that take the build's every path (a disc whose filter gives
/// up, whose wrap fails after `HULL_CAPACITY + 1` passes over all points and whose support
/// polygon and contact extremes follow, with every point, half or an inner ring reaching
/// the push height; random points; a grid); one record decoded and refused, the largest
/// over refusals (`MAX_POINTS` points, a point outside the bin or not finite last, all
/// points at one spot, a full scene).
fn build_costs(out: &mut Out) -> (u64, u64, u64) {
    use budge::{Bin, Pusher, Scene};
    use core::hint::black_box;
    let new = largest(4, |_| {
        black_box(Scene::<K, P>::new(black_box(Bin::TOTE), Pusher::default())).ok();
    });
    let (c, r) = ([0.25, 0.2], 0.03);
    let mut points = [[0.0f32; 3]; MAX_POINTS];
    let mut seed = 0x2545_f491_u32;
    let mut uniform = move || {
        seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (seed >> 8) as f32 / (1u32 << 24) as f32
    };
    let (mut cluster, mut refusal) = (0, 0);
    // Accepted clusters (cases 0 to 7), then refused ones.
    for case in 0..13 {
        let count = if case == 8 { MAX_POINTS } else { P };
        let on_circle = |k: usize, radius: f32| {
            let a = k as f32 * core::f32::consts::TAU / count as f32;
            [c[0] + radius * libm::cosf(a), c[1] + radius * libm::sinf(a)]
        };
        // The filters scan every point before giving up: 191 points well inside, then 65
        // on the circle.
        let inside_first = |k: usize| {
            if k < P - 65 {
                on_circle(k, 0.5 * r * (k % 7 + 1) as f32 / 7.0)
            } else {
                on_circle(4 * (k - (P - 65)), r)
            }
        };
        for (k, p) in points.iter_mut().take(count).enumerate() {
            let [x, y] = on_circle(k, r);
            let low = |reach: bool| if reach { 0.04 } else { 0.01 };
            *p = match case {
                // Every point reaches the push height.
                0 | 8 | 9 | 10 | 12 => [x, y, 0.04],
                // Every other point reaches it: the contact part's own filter gives up too.
                1 => [x, y, low(k % 2 == 0)],
                // An inner ring of 43 points reaches it: the contact wrap over its
                // candidates fails and their extremes are taken.
                2 if k % 6 == 0 => {
                    let [x, y] = on_circle(k, 0.7 * r);
                    [x, y, 0.04]
                }
                2 => [x, y, 0.01],
                // All but one reach it: the contact part passes over 255 points again.
                3 => [x, y, low(k != 0)],
                // The same clockwise.
                4 => {
                    let [x, y] = on_circle(count - 1 - k, r);
                    [x, y, low(k != 0)]
                }
                5 => {
                    let [x, y] = inside_first(k);
                    [x, y, low(k != 0)]
                }
                6 => [
                    0.1 + 0.3 * uniform(),
                    0.05 + 0.3 * uniform(),
                    0.05 * uniform(),
                ],
                7 => [
                    0.2 + 0.005 * (k % 16) as f32,
                    0.15 + 0.005 * (k / 16) as f32,
                    0.03,
                ],
                // All at one spot: degenerate.
                _ => [c[0], c[1], 0.02],
            };
        }
        match case {
            9 => points[count - 1][0] = -1.0,
            10 => points[count - 1][2] = f32::NAN,
            _ => {}
        }
        // The cluster as a corpus record, so that its decode is the corpus run's.
        let mut bytes = [0u8; ONE_CLUSTER_BYTES];
        let mut len = 0;
        {
            let mut writer = Writer::new(
                |b: &[u8]| {
                    if let Some(slot) = bytes.get_mut(len..len + b.len()) {
                        slot.copy_from_slice(b);
                    }
                    len += b.len();
                },
                1,
            );
            let clusters: [&[[f32; 3]]; 1] = [&points[..count]];
            writer.scene(
                Kind::Degenerate,
                0,
                &Bin::TOTE,
                &Pusher::default(),
                &clusters,
            );
        }
        let record = Corpus::parse(&bytes[..len.min(ONE_CLUSTER_BYTES)])
            .ok()
            .and_then(|corpus| corpus.scenes().next())
            .and_then(|scene| scene.ok())
            .and_then(|scene| scene.clusters().next());
        let Some(record) = record else {
            exit_failure(out, b"unit record unreadable");
        };
        let mut scene = match Scene::<K, P>::new(Bin::TOTE, Pusher::default()) {
            Ok(s) => s,
            Err(_) => exit_failure(out, b"unit scene refused"),
        };
        // The last case: a scene already full.
        let full = case == 12;
        if full {
            let disc = disc(c, r, 0.04);
            for _ in 0..K {
                if scene.add_cluster(&disc).is_err() {
                    exit_failure(out, b"unit cluster refused");
                }
            }
        }
        let mut buf = [[0.0f32; 3]; MAX_POINTS];
        let mut added = false;
        let cost = largest(1, |_| {
            let decoded = record.decode(black_box(&mut buf));
            added = black_box(scene.add_cluster(decoded)).is_ok();
        });
        if added != (case < 8) {
            exit_failure(out, b"unit build case took the wrong path");
        }
        if added {
            cluster = cluster.max(cost);
        } else {
            refusal = refusal.max(cost);
        }
    }
    (new, cluster, refusal)
}
