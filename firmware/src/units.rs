//! The unit-cost image (`--features unit-costs`): the largest instruction counts of one GJK
//! gap, one sweep, one pair of the maximum-clearance fan, one clearance check, the check's
//! exact pusher tests against one footprint and one free-space search, behind the README's
//! analytic bounds.

use budge::Planner;
use budge_corpus::record::Line;
use budge_corpus::P;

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
    let mut l = Line::new();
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
