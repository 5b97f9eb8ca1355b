//! Hand-built scenes whose right answer is geometrically obvious.

use super::*;
use crate::clearance::{check, Inadmissible, Strictness};
use crate::geometry::{rotate, unit};
use crate::scene::{Bin, Pusher};

const BIN: Bin = Bin::TOTE;

/// A box's top face as a 5 x 5 grid of points (what a depth camera sees of it).
fn box_points(cx: f32, cy: f32, hx: f32, hy: f32, top: f32) -> [[f32; 3]; 25] {
    let mut pts = [[0.0; 3]; 25];
    for (k, p) in pts.iter_mut().enumerate() {
        let (a, b) = ((k % 5) as f32 / 4.0, (k / 5) as f32 / 4.0);
        *p = [cx - hx + 2.0 * hx * a, cy - hy + 2.0 * hy * b, top];
    }
    pts
}

fn scene(boxes: &[[[f32; 3]; 25]]) -> Scene<8, 32> {
    let mut s = Scene::new(BIN, Pusher::default()).unwrap();
    for b in boxes {
        s.add_cluster(b).unwrap();
    }
    s
}

fn planner() -> Planner {
    Planner::new(Config::default()).unwrap()
}

fn dir(p: &PushAction) -> V2 {
    let d = p.direction();
    V2::new(d[0], d[1])
}

fn assert_admissible(s: &Scene<8, 32>, p: &PushAction, strictness: Strictness) {
    let r = check(s, planner().config(), p.target, p.start, p.end, strictness);
    assert!(r.is_ok(), "{p:?}: {r:?}");
}

/// Distance from the target's centroid to the push line (m).
fn offset_from_line(s: &Scene<8, 32>, p: &PushAction) -> f32 {
    let c = s.footprints()[p.target].centre();
    let d = dir(p);
    let rel = c - xy(p.start);
    (rel.x * d.y - rel.y * d.x).abs()
}

/// Two 4 cm boxes touching side by side along x, in the middle of the bin.
fn touching_pair() -> Scene<8, 32> {
    scene(&[
        box_points(0.23, 0.2, 0.02, 0.02, 0.04),
        box_points(0.27, 0.2, 0.02, 0.02, 0.04),
    ])
}

#[test]
fn boundary_shear_pushes_a_touching_pair_along_their_boundary() {
    let s = touching_pair();
    let p = planner().plan(&s, Policy::BoundaryShear, 0).unwrap();
    // The boundary is the y axis: the push is along ±y.
    assert!(dir(&p).y.abs() > 0.999, "{p:?}");
    assert!(offset_from_line(&s, &p) < 1e-4);
    assert_eq!(p.candidates, 4);
    assert_admissible(&s, &p, Strictness::Full);
}

#[test]
fn free_space_pushes_a_touching_pair_apart() {
    let s = touching_pair();
    let p = planner().plan(&s, Policy::FreeSpace, 0).unwrap();
    // The pushed box's free space lies away from its neighbour, not through it.
    let other = 1 - p.target;
    let away = unit(s.footprints()[p.target].centre() - s.footprints()[other].centre()).unwrap();
    assert!(dir(&p).dot(&away) > 0.0, "{p:?}");
    assert!(offset_from_line(&s, &p) < 1e-4);
    assert!(
        p.score > 0.05,
        "free-space point is far from a crowded centre: {p:?}"
    );
    assert_admissible(&s, &p, Strictness::Full);
}

#[test]
fn cluster_diffusion_pushes_a_pair_away_from_its_centre() {
    // Two boxes 4 cm apart: one cluster, with room for the pusher between them.
    let s = scene(&[
        box_points(0.20, 0.2, 0.02, 0.02, 0.04),
        box_points(0.28, 0.2, 0.02, 0.02, 0.04),
    ]);
    let p = planner().plan(&s, Policy::ClusterDiffusion, 0).unwrap();
    // The cluster centre is (0.24, 0.2): each box is pushed straight away from it, along x.
    let c = s.footprints()[p.target].centre();
    let expected = unit(c - V2::new(0.24, 0.2)).unwrap();
    assert!(dir(&p).dot(&expected) > 0.9999, "{p:?}");
    assert_admissible(&s, &p, Strictness::Full);
    // Touching, the pusher cannot get between them: no diffusion push exists.
    assert!(matches!(
        planner().plan(&touching_pair(), Policy::ClusterDiffusion, 0),
        Err(PlanError::NoAdmissiblePush { candidates: 2 })
    ));
}

#[test]
fn cluster_diffusion_on_three_in_a_row_pushes_an_end_outward() {
    let s = scene(&[
        box_points(0.17, 0.2, 0.02, 0.02, 0.04),
        box_points(0.25, 0.2, 0.02, 0.02, 0.04),
        box_points(0.33, 0.2, 0.02, 0.02, 0.04),
    ]);
    let p = planner().plan(&s, Policy::ClusterDiffusion, 0).unwrap();
    // The middle box sits on the cluster's centroid and has no outward direction; the
    // ends are pushed outward along x.
    assert_ne!(p.target, 1);
    let outward = if p.target == 0 { -1.0 } else { 1.0 };
    assert!(dir(&p).x * outward > 0.9999, "{p:?}");
    assert_admissible(&s, &p, Strictness::Full);
    // Two candidates (the ends), each checked before it is scored.
    assert_eq!((p.candidates, p.checked), (2, 2), "{p:?}");
}

#[test]
fn cluster_diffusion_scores_only_admissible_pushes() {
    // A pair 1 cm apart: pushing either box away from the pair's centre lowers the pusher
    // into that gap, so both candidates are checked, refused, and the plan reports both.
    let bin = crate::Bin {
        min: [0.0, 0.0],
        max: [0.12, 0.06],
        wall_height: 0.12,
    };
    let mut s: Scene<8, 32> = Scene::new(bin, crate::Pusher::default()).unwrap();
    s.add_cluster(&box_points(0.035, 0.03, 0.02, 0.02, 0.04))
        .unwrap();
    s.add_cluster(&box_points(0.085, 0.03, 0.02, 0.02, 0.04))
        .unwrap();
    assert_eq!(
        planner().plan(&s, Policy::ClusterDiffusion, 0),
        Err(PlanError::NoAdmissiblePush { candidates: 2 })
    );
}

#[test]
fn cluster_diffusion_splits_four_into_clusters_of_at_most_three() {
    // Four boxes in a row, gaps 4.0, 3.0 and 3.5 cm: links go smallest gap first, so
    // {1, 2}, then {1, 2, 3}; box 0 would make four and stays alone.
    let s = scene(&[
        box_points(0.09, 0.2, 0.02, 0.02, 0.04),
        box_points(0.17, 0.2, 0.02, 0.02, 0.04),
        box_points(0.24, 0.2, 0.02, 0.02, 0.04),
        box_points(0.315, 0.2, 0.02, 0.02, 0.04),
    ]);
    let config = Config::default();
    let ctx = Context {
        scene: &s,
        config: &config,
    };
    let labels = cluster_diffusion::cluster_labels(&ctx);
    assert_eq!(labels[..4], [0, 1, 1, 1]);
    let pairs = Config {
        max_cluster_size: 2,
        ..config
    };
    let ctx = Context {
        scene: &s,
        config: &pairs,
    };
    // Pairs: {1, 2} first, then {2, 3} is full, so {0} and {3} stay alone... unless they
    // link to each other, which their 18.5 cm gap forbids.
    assert_eq!(cluster_diffusion::cluster_labels(&ctx)[..4], [0, 1, 1, 3]);
    let p = planner().plan(&s, Policy::ClusterDiffusion, 0).unwrap();
    // Box 0, alone, is never pushed; the middle of {1, 2, 3} is its centroid's nearest.
    assert_ne!(p.target, 0, "{p:?}");
    assert!(dir(&p).x.abs() > 0.999, "{p:?}");
    assert_admissible(&s, &p, Strictness::Full);
}

#[test]
fn centroid_and_footprint_proximity_choose_different_pairs() {
    // Two long boxes 4 cm apart (centroids 6 cm), and two small ones 4.5 cm apart
    // (centroids 5.5 cm): footprints call the long pair closest, centroids the small pair.
    let s = scene(&[
        box_points(0.15, 0.20, 0.08, 0.01, 0.04),
        box_points(0.15, 0.26, 0.08, 0.01, 0.04),
        box_points(0.35, 0.10, 0.005, 0.005, 0.04),
        box_points(0.405, 0.10, 0.005, 0.005, 0.04),
    ]);
    let footprint = Config::default();
    let centroid = Config {
        proximity: Proximity::Centroid,
        ..footprint
    };
    let pair = |config: &Config| Context { scene: &s, config }.closest_pair();
    assert_eq!(pair(&footprint), Some((0, 1)));
    assert_eq!(pair(&centroid), Some((2, 3)));
    // The paper's model: centre-to-centre distance, whatever the extent.
    let ctx = Context {
        scene: &s,
        config: &centroid,
    };
    assert!(
        (ctx.distance(0, 1) - 0.06).abs() < 1e-6,
        "{}",
        ctx.distance(0, 1)
    );
    let ctx = Context {
        scene: &s,
        config: &footprint,
    };
    assert!(
        (ctx.distance(0, 1) - 0.04).abs() < 1e-3,
        "{}",
        ctx.distance(0, 1)
    );
    // Boundary shear acts on the pair its model calls closest.
    let shear = |config: Config| {
        Planner::new(config)
            .unwrap()
            .plan(&s, Policy::BoundaryShear, 0)
            .unwrap()
            .target
    };
    assert!(shear(footprint) <= 1);
    assert!(shear(centroid) >= 2);
}

#[test]
fn an_object_in_a_corner_is_pushed_out_of_it() {
    // A box alone in the (0, 0) corner, 1 cm from the y = 0 wall and 3.2 cm from the x = 0
    // one (just room for the lowered pusher behind it), so every policy pushes it.
    let s = scene(&[box_points(0.052, 0.03, 0.02, 0.02, 0.04)]);
    for policy in [Policy::FreeSpace, Policy::MaxClearance] {
        let p = planner().plan(&s, policy, 0).unwrap();
        assert_eq!(p.target, 0);
        assert_admissible(&s, &p, Strictness::Full);
        // The pusher cannot get between the box and the y = 0 wall, so it cannot push it
        // straight toward the centre; the admissible push leaves the corner along x.
        let d = dir(&p);
        assert!(d.x > 0.7 && d.y >= -1e-3, "{policy}: {p:?}");
    }
    let p = planner().plan(&s, Policy::MaxClearance, 0).unwrap();
    assert!(p.score > 1.0, "forward clearance exceeds backward: {p:?}");
}

#[test]
fn an_object_against_a_wall_is_pushed_along_it() {
    // A box touching the y = 0 wall, left of centre; alone in the bin.
    let s = scene(&[box_points(0.15, 0.022, 0.02, 0.02, 0.04)]);
    let p = planner().plan(&s, Policy::MaxClearance, 0).unwrap();
    assert_admissible(&s, &p, Strictness::Full);
    let d = dir(&p);
    // No pusher fits between box and wall, so no push leaves the wall; along the wall the
    // larger forward room lies toward +x.
    assert!(d.y.abs() < 0.5 && d.x > 0.0, "{p:?}");
}

#[test]
fn quasi_random_is_seeded_and_executable() {
    let s = touching_pair();
    let a = planner().plan(&s, Policy::QuasiRandom, 7).unwrap();
    let b = planner().plan(&s, Policy::QuasiRandom, 7).unwrap();
    assert_eq!(a, b);
    assert_admissible(&s, &a, Strictness::Executable);
    assert!(offset_from_line(&s, &a) < 1e-4);
    let seeds: heapless::Vec<PushAction, 8> = (0..8)
        .map(|seed| planner().plan(&s, Policy::QuasiRandom, seed).unwrap())
        .collect();
    assert!(
        seeds.iter().any(|p| p != &a),
        "different seeds give different pushes"
    );
}

#[test]
fn the_first_object_links_like_any_other() {
    // Boxes 0 and 1 are 3 cm apart (under the 5 cm link gap), box 2 is 20 cm from both:
    // {0, 1} and {2}. Object 0's pairs are read like every other object's.
    let s = scene(&[
        box_points(0.09, 0.2, 0.02, 0.02, 0.04),
        box_points(0.16, 0.2, 0.02, 0.02, 0.04),
        box_points(0.40, 0.2, 0.02, 0.02, 0.04),
    ]);
    let config = Config::default();
    let ctx = Context {
        scene: &s,
        config: &config,
    };
    assert_eq!(cluster_diffusion::cluster_labels(&ctx)[..3], [0, 0, 2]);
}

#[test]
fn quasi_random_draws_every_object_and_directions_all_round() {
    // Three small boxes far from each other and the walls: the first draw is executable for
    // any object and direction, so over 64 seeds each object is a target and the push
    // directions fall in all four quadrants (a uniform draw misses one with odds 4 (3/4)^64).
    let s = scene(&[
        box_points(0.12, 0.12, 0.01, 0.01, 0.04),
        box_points(0.38, 0.12, 0.01, 0.01, 0.04),
        box_points(0.25, 0.28, 0.01, 0.01, 0.04),
    ]);
    let (mut targets, mut quadrants) = ([false; 3], [false; 4]);
    for seed in 0..64 {
        let p = planner().plan(&s, Policy::QuasiRandom, seed).unwrap();
        targets[p.target] = true;
        let d = dir(&p);
        quadrants[usize::from(d.x < 0.0) + 2 * usize::from(d.y < 0.0)] = true;
    }
    assert_eq!(targets, [true; 3]);
    assert_eq!(quadrants, [true; 4]);
}

#[test]
fn every_push_passes_through_its_target_and_stays_level() {
    let s = scene(&[
        box_points(0.10, 0.10, 0.03, 0.02, 0.05),
        box_points(0.19, 0.12, 0.02, 0.02, 0.03),
        box_points(0.30, 0.25, 0.04, 0.02, 0.06),
    ]);
    for policy in Policy::ALL {
        let p = planner().plan(&s, policy, 3).unwrap();
        assert!(offset_from_line(&s, &p) < 1e-4, "{policy}: {p:?}");
        assert_eq!(p.start[2], p.end[2]);
        assert_eq!(p.policy, policy);
    }
}

#[test]
fn centroid_proximity_is_the_papers_model() {
    let config = Config {
        proximity: Proximity::Centroid,
        ..Config::default()
    };
    let planner = Planner::new(config).unwrap();
    let s = scene(&[
        box_points(0.20, 0.2, 0.02, 0.02, 0.04),
        box_points(0.28, 0.2, 0.02, 0.02, 0.04),
    ]);
    for policy in Policy::ALL {
        let p = planner.plan(&s, policy, 1).unwrap();
        let strictness = if policy == Policy::QuasiRandom {
            Strictness::Executable
        } else {
            Strictness::Full
        };
        assert!(check(&s, &config, p.target, p.start, p.end, strictness).is_ok());
    }
}

#[test]
fn plan_errors() {
    let empty: Scene<8, 32> = Scene::new(BIN, Pusher::default()).unwrap();
    assert_eq!(
        planner().plan(&empty, Policy::FreeSpace, 0),
        Err(PlanError::NoClusters)
    );
    let one = scene(&[box_points(0.25, 0.2, 0.02, 0.02, 0.04)]);
    assert_eq!(
        planner().plan(&one, Policy::BoundaryShear, 0),
        Err(PlanError::TooFewClusters {
            needed: 2,
            given: 1
        })
    );
    // Objects 5 mm tall cannot be pushed by fingers that stop 1 cm above the floor.
    let flat = scene(&[
        box_points(0.20, 0.2, 0.02, 0.02, 0.005),
        box_points(0.30, 0.2, 0.02, 0.02, 0.005),
    ]);
    for policy in Policy::ALL {
        assert!(
            matches!(
                planner().plan(&flat, policy, 0),
                Err(PlanError::NoAdmissiblePush { .. })
            ),
            "{policy}"
        );
    }
}

#[test]
fn names_round_trip() {
    for p in Policy::ALL {
        assert_eq!(Policy::from_name(p.name()), Some(p));
    }
    assert_eq!(Policy::from_name("random"), None);
}

/// How far past the walls' `collision_margin` the push carries its target's footprint (m);
/// at most 0 when the target stops short of every wall.
fn carried_past_margin(s: &Scene<8, 32>, p: &PushAction, margin: f32) -> f32 {
    let f = &s.footprints()[p.target];
    let past = norm(xy(p.end) - xy(p.start)) - p.travel_to_contact;
    past - clearance::footprint_room(s.bin(), f, dir(p), margin)
}

#[test]
fn a_push_toward_a_near_wall_stops_the_target_short_of_it() {
    // Box 0's +x face is 1.1 cm from the x = 0.5 wall; box 1 is far away.
    let s = scene(&[
        box_points(0.469, 0.2, 0.02, 0.02, 0.04),
        box_points(0.10, 0.30, 0.02, 0.02, 0.04),
    ]);
    let stop = Config::default();
    let paper = Config {
        target_at_wall: TargetAtWall::Ignore,
        ..stop
    };
    // A hand-made push carrying it 4 cm toward the wall: refused, unless the paper's way.
    let (start, end) = ([0.431, 0.2, 0.02], [0.481, 0.2, 0.02]);
    assert_eq!(
        check(&s, &stop, 0, start, end, Strictness::Full),
        Err(Inadmissible::TargetIntoWall)
    );
    assert!(check(&s, &paper, 0, start, end, Strictness::Full).is_ok());
    // The shortened candidate leaves 8 mm of carry, under min_push_travel: refused.
    let along_x = V2::new(1.0, 0.0);
    let shortened = Context {
        scene: &s,
        config: &stop,
    }
    .candidate(0, along_x, stop.push_length)
    .unwrap();
    assert!(
        (shortened.end[0] - shortened.start[0] - (stop.standoff + 0.008)).abs() < 1e-5,
        "{shortened:?}"
    );
    assert_eq!(
        check(
            &s,
            &stop,
            0,
            shortened.start,
            shortened.end,
            Strictness::Full
        ),
        Err(Inadmissible::TooShort)
    );
    // The paper's candidate runs until the pusher meets the wall margin.
    let clipped = Context {
        scene: &s,
        config: &paper,
    }
    .candidate(0, along_x, paper.push_length)
    .unwrap();
    assert!(
        (clipped.end[0] - (0.5 - 0.003 - 0.008)).abs() < 1e-5,
        "{clipped:?}"
    );
    assert!(check(&s, &paper, 0, clipped.start, clipped.end, Strictness::Full).is_ok());
}

#[test]
fn a_shortened_push_leaves_exactly_the_margin() {
    // Box 0's +x face 3 cm from the wall: the push carries it 2.7 cm, to 3 mm short.
    let s = scene(&[
        box_points(0.45, 0.2, 0.02, 0.02, 0.04),
        box_points(0.10, 0.30, 0.02, 0.02, 0.04),
    ]);
    let config = Config::default();
    let c = Context {
        scene: &s,
        config: &config,
    }
    .candidate(0, V2::new(1.0, 0.0), config.push_length)
    .unwrap();
    let contact = check(&s, &config, 0, c.start, c.end, Strictness::Full).unwrap();
    let face_at_end = 0.47 + contact.travel_past_contact;
    assert!(
        (face_at_end - (0.5 - config.collision_margin)).abs() < 1e-5,
        "{face_at_end}"
    );
}

#[test]
fn no_policy_carries_a_target_into_a_wall() {
    // Boxes near walls and corners, with room for the pusher behind each.
    let s = scene(&[
        box_points(0.462, 0.2, 0.02, 0.02, 0.04),
        box_points(0.2, 0.366, 0.03, 0.02, 0.05),
        box_points(0.05, 0.05, 0.02, 0.02, 0.04),
        box_points(0.25, 0.1, 0.02, 0.03, 0.06),
    ]);
    let margin = Config::default().collision_margin;
    for policy in Policy::ALL {
        for seed in 0..8 {
            let p = planner().plan(&s, policy, seed).unwrap();
            let past = carried_past_margin(&s, &p, margin);
            assert!(
                past <= 1e-5,
                "{policy} seed {seed}: {past} m into the margin: {p:?}"
            );
        }
    }
}

#[test]
fn clusters_link_below_the_gap_and_ties_go_to_the_first_pair() {
    // Two boxes whose gap is exactly the link gap do not link (strictly below links).
    let pair = scene(&[
        box_points(0.20, 0.2, 0.02, 0.02, 0.04),
        box_points(0.26, 0.2, 0.02, 0.02, 0.04),
    ]);
    let gap = footprint_gap(&pair.footprints()[0], &pair.footprints()[1]);
    let at_gap = Config {
        cluster_link_gap: gap,
        ..Config::default()
    };
    let labels = |s: &Scene<8, 32>, config: &Config| {
        cluster_diffusion::cluster_labels(&Context { scene: s, config })
    };
    assert_eq!(labels(&pair, &at_gap)[..2], [0, 1]);
    let above = Config {
        cluster_link_gap: f32::from_bits(gap.to_bits() + 1),
        ..at_gap
    };
    assert_eq!(labels(&pair, &above)[..2], [0, 0]);
    // Three identical boxes, every gap 0, pairs only: the first pair links, the third stays.
    let b = box_points(0.25, 0.2, 0.02, 0.02, 0.04);
    let triple = scene(&[b, b, b]);
    let pairs = Config {
        max_cluster_size: 2,
        ..Config::default()
    };
    assert_eq!(labels(&triple, &pairs)[..3], [0, 0, 2]);
}

#[test]
fn errors_and_policies_read_as_text() {
    extern crate alloc;
    use alloc::string::ToString;
    assert_eq!(
        PlanError::NoClusters.to_string(),
        "the scene has no clusters"
    );
    assert_eq!(
        PlanError::TooFewClusters {
            needed: 2,
            given: 1
        }
        .to_string(),
        "the policy needs 2 clusters, the scene has 1"
    );
    assert_eq!(
        PlanError::NoAdmissiblePush { candidates: 7 }.to_string(),
        "none of 7 candidate pushes is admissible"
    );
    for p in Policy::ALL {
        assert_eq!(p.to_string(), p.name());
    }
}

#[test]
fn a_push_direction_is_the_unit_vector_from_start_to_end() {
    let push = |start: [f32; 3], end: [f32; 3]| PushAction {
        policy: Policy::FreeSpace,
        target: 0,
        start,
        end,
        score: 0.0,
        travel_to_contact: 0.0,
        candidates: 1,
        checked: 1,
    };
    assert_eq!(
        push([0.1, 0.2, 0.02], [0.13, 0.24, 0.02]).direction(),
        [0.6, 0.8]
    );
    assert_eq!(
        push([0.1, 0.2, 0.02], [0.1, 0.2, 0.02]).direction(),
        [0.0, 0.0]
    );
}

#[test]
fn missing_clusters_are_infinitely_far_and_give_no_candidate() {
    let s = touching_pair();
    let config = Config::default();
    let ctx = Context {
        scene: &s,
        config: &config,
    };
    assert_eq!(ctx.distance(0, 2), f32::INFINITY);
    assert_eq!(ctx.distance(5, 1), f32::INFINITY);
    assert_eq!(ctx.distance(0, 1), 0.0);
    assert!(ctx.candidate(2, V2::new(1.0, 0.0), 0.05).is_none());
    // A target too low to push (5 mm) gives no candidate either.
    let flat = scene(&[box_points(0.25, 0.2, 0.02, 0.02, 0.005)]);
    let ctx = Context {
        scene: &flat,
        config: &config,
    };
    assert!(ctx.candidate(0, V2::new(1.0, 0.0), 0.05).is_none());
    // A wall margin that leaves the pusher no room ahead (20 cm: the pusher's front face at
    // 0.37 is already past 0.3) gives none either.
    let wide = Config {
        collision_margin: 0.2,
        target_at_wall: TargetAtWall::Ignore,
        ..config
    };
    let far = scene(&[box_points(0.4, 0.2, 0.02, 0.02, 0.04)]);
    let ctx = Context {
        scene: &far,
        config: &wide,
    };
    assert!(ctx.candidate(0, V2::new(1.0, 0.0), 0.05).is_none());
}

#[test]
fn a_candidate_starts_a_standoff_behind_the_target_and_travels_standoff_plus_length() {
    // A 4 cm box centred at (0.25, 0.2) pushed along +x: its rear face is at 0.23, the
    // pusher's front face a standoff (1 cm) behind it, the pusher's centre half its
    // thickness (8 mm) further; it travels the standoff and the push length (5 cm).
    let s = scene(&[box_points(0.25, 0.2, 0.02, 0.02, 0.04)]);
    let config = Config::default();
    let ctx = Context {
        scene: &s,
        config: &config,
    };
    let c = ctx.candidate(0, V2::new(1.0, 0.0), 0.05).unwrap();
    assert_eq!(c.target, 0);
    assert!((c.start[0] - (0.23 - 0.01 - 0.008)).abs() < 1e-6, "{c:?}");
    assert!((c.start[1] - 0.2).abs() < 1e-6, "{c:?}");
    assert!((c.end[0] - c.start[0] - 0.06).abs() < 1e-6, "{c:?}");
    assert_eq!((c.start[2], c.end[2]), (0.02, 0.02));
    // Toward the near x = 0.5 wall the pusher stops the margin short of it: the box's
    // +x face at 0.47 may move 2.7 cm, so the travel is the standoff and 2.7 cm.
    let near = scene(&[box_points(0.45, 0.2, 0.02, 0.02, 0.04)]);
    let ctx = Context {
        scene: &near,
        config: &config,
    };
    let c = ctx.candidate(0, V2::new(1.0, 0.0), 0.05).unwrap();
    assert!((c.end[0] - c.start[0] - 0.037).abs() < 1e-6, "{c:?}");
}

#[test]
fn the_best_candidate_keeps_the_first_of_equal_scores_and_counts_every_offer() {
    let s = touching_pair();
    let config = Config::default();
    let ctx = Context {
        scene: &s,
        config: &config,
    };
    let along = |sign: f32| ctx.candidate(0, V2::new(0.0, sign), 0.05);
    let mut best = Best::new(Policy::MaxClearance);
    assert_eq!(best.bar(), f32::NEG_INFINITY);
    assert!(best.offer(&ctx, along(1.0), 2.0, Strictness::Full));
    assert_eq!(best.bar(), 2.0);
    // A tie does not replace it (and is not checked), nor does a NaN or a missing candidate.
    assert!(!best.offer(&ctx, along(-1.0), 2.0, Strictness::Full));
    assert!(!best.offer(&ctx, along(-1.0), f32::NAN, Strictness::Full));
    assert!(!best.offer(&ctx, None, 9.0, Strictness::Full));
    let p = best.finish().unwrap();
    assert!(dir(&p).y > 0.999, "{p:?}");
    assert_eq!((p.candidates, p.checked, p.score), (4, 1, 2.0));
    // A better score replaces it.
    let mut best = Best::new(Policy::MaxClearance);
    best.offer(&ctx, along(1.0), 2.0, Strictness::Full);
    assert!(best.offer(&ctx, along(-1.0), 3.0, Strictness::Full));
    let p = best.finish().unwrap();
    assert!(dir(&p).y < -0.999, "{p:?}");
    assert_eq!((p.candidates, p.checked, p.score), (2, 2, 3.0));
    // Checked verdicts: refused ones are counted and never kept; scores are asked only of
    // admissible ones.
    let mut best = Best::new(Policy::ClusterDiffusion);
    let c = along(1.0).unwrap();
    best.offer_checked(c, Err(Inadmissible::TooShort), || unreachable!());
    assert_eq!(best.bar(), f32::NEG_INFINITY);
    let contact = check(&s, &config, 0, c.start, c.end, Strictness::Full).unwrap();
    best.offer_checked(c, Ok(contact), || 0.5);
    // A tie, a lower score and a NaN do not replace it.
    let other = along(-1.0).unwrap();
    let other_contact = check(&s, &config, 0, other.start, other.end, Strictness::Full).unwrap();
    best.offer_checked(other, Ok(other_contact), || 0.5);
    best.offer_checked(other, Ok(other_contact), || 0.25);
    best.offer_checked(other, Ok(other_contact), || f32::NAN);
    assert_eq!(best.bar(), 0.5);
    let p = best.finish().unwrap();
    assert!(dir(&p).y > 0.999, "{p:?}");
    assert_eq!((p.candidates, p.checked), (5, 5));
    assert_eq!(p.travel_to_contact, contact.travel_to_contact);
    assert_eq!(
        Best::new(Policy::FreeSpace).finish(),
        Err(PlanError::NoAdmissiblePush { candidates: 0 })
    );
}

#[test]
fn the_closest_pair_is_an_overlapping_one_found_after_pairs_apart() {
    // Box 0 lies 10 cm from the others; boxes 1 and 2 overlap (gap 0), box 3 touches none:
    // the search goes on past (0, 1) and stops at (1, 2), which nothing can beat.
    let s = scene(&[
        box_points(0.10, 0.10, 0.02, 0.02, 0.04),
        box_points(0.30, 0.10, 0.02, 0.02, 0.04),
        box_points(0.31, 0.11, 0.02, 0.02, 0.04),
        box_points(0.30, 0.30, 0.02, 0.02, 0.04),
    ]);
    for proximity in [Proximity::Footprint, Proximity::Centroid] {
        let config = Config {
            proximity,
            ..Config::default()
        };
        let ctx = Context {
            scene: &s,
            config: &config,
        };
        assert_eq!(ctx.closest_pair(), Some((1, 2)), "{proximity:?}");
    }
}

#[test]
fn the_closest_pair_is_the_first_of_equally_close_pairs() {
    let b = box_points(0.25, 0.2, 0.02, 0.02, 0.04);
    let triple = scene(&[b, b, b]);
    let config = Config::default();
    let ctx = Context {
        scene: &triple,
        config: &config,
    };
    assert_eq!(ctx.closest_pair(), Some((0, 1)));
    // Apart: three boxes in a row 6.25 cm apart, every coordinate dyadic, so both gaps are
    // exactly 1/16 m: (0, 1), not the later (1, 2).
    let h = 1.0 / 32.0;
    let row = scene(&[
        box_points(0.125, 0.25, h, h, 0.04),
        box_points(0.25, 0.25, h, h, 0.04),
        box_points(0.375, 0.25, h, h, 0.04),
    ]);
    let ctx = Context {
        scene: &row,
        config: &config,
    };
    assert_eq!(ctx.distance(0, 1), 0.0625);
    assert_eq!(ctx.distance(1, 2), 0.0625);
    assert_eq!(ctx.closest_pair(), Some((0, 1)));
    let one = scene(&[b]);
    let ctx = Context {
        scene: &one,
        config: &config,
    };
    assert_eq!(ctx.closest_pair(), None);
}

#[test]
fn max_clearance_scores_the_forward_to_backward_ratio() {
    // Pushes run along one of the 16 directions k · 22.5°.
    let on_a_direction = |p: &PushAction| {
        let d = dir(p);
        let k = libm::atan2f(d.y, d.x) / (core::f32::consts::TAU / 16.0);
        (k - libm::roundf(k)).abs() < 1e-3
    };
    // Alone at (0.4, 0.1): toward -x the box has 38 cm of room to the wall ahead and 8 cm
    // behind (157.5° gives the same), a ratio of 4.75, the largest of the 16 directions.
    let s = scene(&[box_points(0.4, 0.1, 0.02, 0.02, 0.04)]);
    let p = planner().plan(&s, Policy::MaxClearance, 0).unwrap();
    assert!((p.score - 4.75).abs() < 1e-3, "{p:?}");
    assert!(dir(&p).x < -0.9 && on_a_direction(&p), "{p:?}");
    assert_eq!(p.candidates, 16);
    // Three boxes: the middle one pushed +x has the wall 28 cm ahead (the third box, 6 cm
    // off its line, is not in the way) and its neighbour 4 cm behind: a ratio of 7, which
    // no other object and direction reaches.
    let s = scene(&[
        box_points(0.12, 0.2, 0.02, 0.02, 0.04),
        box_points(0.2, 0.2, 0.02, 0.02, 0.04),
        box_points(0.3, 0.26, 0.02, 0.02, 0.04),
    ]);
    let p = planner().plan(&s, Policy::MaxClearance, 0).unwrap();
    assert_eq!(p.target, 1, "{p:?}");
    assert!((p.score - 7.0).abs() < 1e-3, "{p:?}");
    assert!(dir(&p).x > 0.9 && on_a_direction(&p), "{p:?}");
    assert_eq!(p.candidates, 48);
    assert_admissible(&s, &p, Strictness::Full);
    // A box 3.5 cm off the lone box's -x path (their half widths add to 4 cm) blocks it
    // 16 cm ahead: the best is now 3.5, up the y room (90°, 112.5° and 135° tie).
    let s = scene(&[
        box_points(0.4, 0.1, 0.02, 0.02, 0.04),
        box_points(0.2, 0.135, 0.02, 0.02, 0.04),
    ]);
    let p = planner().plan(&s, Policy::MaxClearance, 0).unwrap();
    assert!((p.score - 3.5).abs() < 1e-3, "{p:?}");
    assert!(on_a_direction(&p), "{p:?}");
    assert_eq!((p.target, p.candidates), (0, 32), "{p:?}");
}

/// Like [`scene`], in another bin.
fn scene_in(bin: Bin, boxes: &[[[f32; 3]; 25]]) -> Scene<8, 32> {
    let mut s = Scene::new(bin, Pusher::default()).unwrap();
    for b in boxes {
        s.add_cluster(b).unwrap();
    }
    s
}

/// Cluster 0's free-space point under `config`.
fn free_space_point_of(s: &Scene<8, 32>, config: &Config) -> V2 {
    Context { scene: s, config }.free_space_point(0).unwrap()
}

#[test]
fn an_object_on_its_free_space_point_is_pushed_away_from_its_neighbour_and_preferred() {
    // A 60 x 30 cm bin. The box at the middle (cluster 1) has 13 cm to the long walls and
    // 16 cm to its neighbour: no point scores better than where it stands, so free space
    // pushes it straight away from the neighbour, and step 5 prefers it (0 from its
    // free-space point) to the neighbour, which has room to gain toward the middle.
    let bin = Bin {
        min: [0.0, 0.0],
        max: [0.6, 0.3],
        wall_height: 0.12,
    };
    let s = scene_in(
        bin,
        &[
            box_points(0.1, 0.15, 0.02, 0.02, 0.04),
            box_points(0.3, 0.15, 0.02, 0.02, 0.04),
        ],
    );
    let config = Config::default();
    let ctx = Context {
        scene: &s,
        config: &config,
    };
    assert_eq!(ctx.free_space_direction(1), None);
    assert!(ctx.free_space_direction(0).is_some());
    let p = planner().plan(&s, Policy::FreeSpace, 0).unwrap();
    assert_eq!((p.target, p.score), (1, 0.0), "{p:?}");
    assert!(dir(&p).x > 0.999, "{p:?}");
    assert_admissible(&s, &p, Strictness::Full);
}

#[test]
fn of_two_objects_as_near_their_free_space_points_free_space_pushes_the_first() {
    // Both boxes of an 80 x 30 cm bin stand on their free-space points (13 cm to the long
    // walls, 18 cm to the short ones, 36 cm apart): both are 0 from them, a tie, and the
    // first of the closest pair is pushed, away from the other.
    let bin = Bin {
        min: [0.0, 0.0],
        max: [0.8, 0.3],
        wall_height: 0.12,
    };
    let s = scene_in(
        bin,
        &[
            box_points(0.2, 0.15, 0.02, 0.02, 0.04),
            box_points(0.6, 0.15, 0.02, 0.02, 0.04),
        ],
    );
    let config = Config::default();
    let ctx = Context {
        scene: &s,
        config: &config,
    };
    assert_eq!(ctx.free_space_direction(0), None);
    assert_eq!(ctx.free_space_direction(1), None);
    let p = planner().plan(&s, Policy::FreeSpace, 0).unwrap();
    assert_eq!((p.target, p.score), (0, 0.0), "{p:?}");
    assert!(dir(&p).x < -0.999, "{p:?}");
}

#[test]
fn free_space_tries_the_counter_clockwise_neighbour_of_a_blocked_ideal_first() {
    // A box with a low one 1 cm to its left: too low to push itself, but tall enough to be
    // in the fingers' way, so the ideal push (away from it, the pusher lowered into the
    // 1 cm gap) is blocked. With four search directions the next are ±90°, both
    // admissible: the search takes +90° (offsets 0, +1, -1, ...).
    let s = scene(&[
        box_points(0.25, 0.2, 0.02, 0.02, 0.02),
        box_points(0.20, 0.2, 0.02, 0.02, 0.011),
    ]);
    let config = Config {
        search_directions: 4,
        ..Config::default()
    };
    let ctx = Context {
        scene: &s,
        config: &config,
    };
    let (ideal, _) = ctx.free_space_direction(0).unwrap();
    assert!(ideal.x > 0.9, "{ideal:?}");
    let admissible = |d: V2| {
        ctx.candidate(0, d, 0.05)
            .is_some_and(|c| check(&s, &config, 0, c.start, c.end, Strictness::Full).is_ok())
    };
    let quarter = core::f32::consts::FRAC_PI_2;
    assert!(!admissible(ideal));
    assert!(admissible(rotate(ideal, quarter)) && admissible(rotate(ideal, -quarter)));
    assert!(
        ctx.candidate(1, -ideal, 0.05).is_none(),
        "the low box cannot be pushed"
    );
    let p = Planner::new(config)
        .unwrap()
        .plan(&s, Policy::FreeSpace, 0)
        .unwrap();
    assert_eq!(p.target, 0);
    assert!(
        dir(&p).dot(&rotate(ideal, quarter)) > 0.999,
        "{p:?} {ideal:?}"
    );
}

#[test]
fn boundary_shear_takes_the_negative_boundary_direction_when_only_it_is_admissible() {
    // A touching pair along x, and a wide box 8 mm below both: every push along +y (the
    // perpendicular of the pair's line) lowers the pusher onto it, so only -y is left.
    let s = scene(&[
        box_points(0.23, 0.2, 0.02, 0.02, 0.04),
        box_points(0.27, 0.2, 0.02, 0.02, 0.04),
        box_points(0.25, 0.152, 0.06, 0.02, 0.04),
    ]);
    let p = planner().plan(&s, Policy::BoundaryShear, 0).unwrap();
    assert!(p.target < 2, "{p:?}");
    assert!(dir(&p).y < -0.999, "{p:?}");
    assert_admissible(&s, &p, Strictness::Full);
}

#[test]
fn the_free_space_point_of_a_lone_object_is_the_penalised_optimum() {
    // The paper's model (centroid proximity), one object at (0.1, 0.1) in the 50 x 40 cm
    // tote: the score min(x, 0.5 - x, y, 0.4 - y) - 0.5 |p - c|² peaks at (0.2, 0.2), where it
    // is 0.2 - 0.01 = 0.19. The 16 x 16 grid's best cell scores 0.178; the two refinements
    // must bring the point within their last spacing (2 mm) of the peak.
    let s = scene(&[box_points(0.1, 0.1, 0.02, 0.02, 0.04)]);
    let config = Config {
        proximity: Proximity::Centroid,
        ..Config::default()
    };
    let p = free_space_point_of(&s, &config);
    assert!((p - V2::new(0.2, 0.2)).norm() < 0.002, "{p:?}");
    let c = s.footprints()[0].centre();
    let score = p.x.min(0.5 - p.x).min(p.y).min(0.4 - p.y) - 0.5 * (p - c).norm_squared();
    assert!(score > 0.1895, "{p:?} {score}");
}

#[test]
fn the_free_space_point_of_a_lone_footprint_is_the_penalised_optimum_in_a_bin_off_the_origin() {
    // Footprint proximity, a 4 cm box at (-0.2, 0.3) in a 50 x 40 cm bin from (-0.3, 0.2):
    // the score is the moved footprint's least wall gap less 0.5 |p - c|², which peaks 10 cm
    // along both axes, at (-0.1, 0.4), where it is 0.18 - 0.01 = 0.17.
    let bin = Bin {
        min: [-0.3, 0.2],
        max: [0.2, 0.6],
        wall_height: 0.12,
    };
    let s = scene_in(bin, &[box_points(-0.2, 0.3, 0.02, 0.02, 0.04)]);
    let config = Config::default();
    let p = free_space_point_of(&s, &config);
    assert!((p - V2::new(-0.1, 0.4)).norm() < 0.002, "{p:?}");
}

#[test]
fn the_papers_free_space_point_in_a_bin_off_the_origin() {
    // As the lone-object case above, the whole scene moved by (-0.3, 0.2): the walls count
    // from the bin's corners, not the origin, so the peak moves with it, to (-0.1, 0.4).
    let bin = Bin {
        min: [-0.3, 0.2],
        max: [0.2, 0.6],
        wall_height: 0.12,
    };
    let s = scene_in(bin, &[box_points(-0.2, 0.3, 0.02, 0.02, 0.04)]);
    let config = Config {
        proximity: Proximity::Centroid,
        ..Config::default()
    };
    let p = free_space_point_of(&s, &config);
    assert!((p - V2::new(-0.1, 0.4)).norm() < 0.002, "{p:?}");
}

#[test]
fn the_free_space_grid_is_the_centres_of_g_by_g_equal_cells() {
    // Centroid proximity and no refinement, so the free-space point is a grid cell's centre.
    // 2 x 2 grid over the 50 x 40 cm tote: centres (0.125 | 0.375, 0.1 | 0.3). An object at
    // (0.4, 0.32) scores min(x, 0.5 - x, y, 0.4 - y) - 0.5 |p - c|²: 0.08 where it stands,
    // 0.0995 at (0.375, 0.3), at most 0.0755 at the other three centres.
    let grid = |g: u16| Config {
        proximity: Proximity::Centroid,
        free_space_grid: g,
        free_space_refinements: 0,
        ..Config::default()
    };
    let s = scene(&[box_points(0.4, 0.32, 0.02, 0.02, 0.04)]);
    let config = grid(2);
    let p = free_space_point_of(&s, &config);
    assert!((p - V2::new(0.375, 0.3)).norm() < 1e-6, "{p:?}");
    // 16 x 16 (cells 3.125 x 2.5 cm), the object at (0.1, 0.1): the peak (0.2, 0.2) falls
    // between cells; the best centre is cell (6, 7), (0.203125, 0.1875), scoring 0.1784
    // (its neighbours (0.171875, 0.1875) 0.1655 and (0.203125, 0.2125) 0.1759).
    let s = scene(&[box_points(0.1, 0.1, 0.02, 0.02, 0.04)]);
    let config = grid(16);
    let p = free_space_point_of(&s, &config);
    assert!((p - V2::new(0.203125, 0.1875)).norm() < 1e-6, "{p:?}");
}

#[test]
fn of_equally_free_points_the_search_keeps_the_first_it_meets() {
    // λ = 0 and centroid proximity: a lone object's score is its centroid's least wall
    // distance. In a 1 m x 20 cm bin with a 4 x 4 grid (cells 25 x 5 cm), the cells of a row
    // share one y-gap, below all their x-gaps, so they tie exactly: the grid keeps the first
    // (x = 0.125). Its refinement (offsets of 6.25 cm and 1.25 cm) reaches y = 0.1, where
    // x = 0.125, 0.1875 and 0.25 tie; it keeps x = 0.125, met first (offsets ascending).
    // Transposed, the same along y.
    let config = Config {
        proximity: Proximity::Centroid,
        free_space_grid: 4,
        free_space_refinements: 1,
        free_space_lambda: 0.0,
        ..Config::default()
    };
    let wide = Bin {
        min: [0.0, 0.0],
        max: [1.0, 0.2],
        wall_height: 0.12,
    };
    let s = scene_in(wide, &[box_points(0.5, 0.03, 0.02, 0.02, 0.04)]);
    let p = free_space_point_of(&s, &config);
    assert!((p - V2::new(0.125, 0.1)).norm() < 1e-6, "{p:?}");
    let tall = Bin {
        min: [0.0, 0.0],
        max: [0.2, 1.0],
        wall_height: 0.12,
    };
    let s = scene_in(tall, &[box_points(0.03, 0.5, 0.02, 0.02, 0.04)]);
    let p = free_space_point_of(&s, &config);
    assert!((p - V2::new(0.1, 0.125)).norm() < 1e-6, "{p:?}");
}

#[test]
fn the_free_space_point_of_a_lone_footprint_near_the_far_walls_is_the_penalised_optimum() {
    // The bin-off-the-origin case mirrored across x = -0.05: the 4 cm box at (0.1, 0.3), so
    // the +x wall binds where the score peaks, at (0.0, 0.4): gaps 0.18 to +x and to both y
    // walls, 0.28 to -x, score 0.18 - 0.5 (0.1² + 0.1²) = 0.17.
    let bin = Bin {
        min: [-0.3, 0.2],
        max: [0.2, 0.6],
        wall_height: 0.12,
    };
    let s = scene_in(bin, &[box_points(0.1, 0.3, 0.02, 0.02, 0.04)]);
    let config = Config::default();
    let p = free_space_point_of(&s, &config);
    assert!((p - V2::new(0.0, 0.4)).norm() < 0.002, "{p:?}");
}

#[test]
fn a_heavier_penalty_keeps_the_free_space_point_nearer_the_object() {
    // The paper's model, one object at (0.1, 0.1) in the tote, λ = 5: along the diagonal
    // the score t - 5 (2 t²) peaks at t = 1 / (4 λ) = 5 cm, short of the walls' kink at
    // (0.2, 0.2) where λ = 0.5 stops (the lone-object case above): (0.15, 0.15).
    let s = scene(&[box_points(0.1, 0.1, 0.02, 0.02, 0.04)]);
    let config = Config {
        proximity: Proximity::Centroid,
        free_space_lambda: 5.0,
        ..Config::default()
    };
    let p = free_space_point_of(&s, &config);
    assert!((p - V2::new(0.15, 0.15)).norm() < 0.003, "{p:?}");
}

#[test]
fn a_long_boxs_free_space_point_keeps_its_footprint_off_the_walls() {
    // An 8 x 2 cm box at (0.1, 0.1) in the tote. Footprint proximity: its gaps
    // min(x - 0.04, 0.46 - x, y - 0.01, 0.39 - y) level off at 0.19 for y = 0.2 and
    // x >= 0.23, so the penalty stops it at (0.23, 0.2). The paper's centroid model stops
    // at (0.2, 0.2), its centroid 0.2 from the near walls.
    let s = scene(&[box_points(0.1, 0.1, 0.04, 0.01, 0.04)]);
    let point = |proximity| {
        let config = Config {
            proximity,
            ..Config::default()
        };
        free_space_point_of(&s, &config)
    };
    let p = point(Proximity::Footprint);
    assert!((p - V2::new(0.23, 0.2)).norm() < 0.003, "{p:?}");
    let p = point(Proximity::Centroid);
    assert!((p - V2::new(0.2, 0.2)).norm() < 0.003, "{p:?}");
}

#[test]
fn an_object_exactly_a_millimetre_from_its_free_space_point_sits_on_it() {
    // Dyadic numbers, so every value below is exact in f32. The paper's model, λ = 0, a
    // 2 x 2 grid without refinement over a 50 cm bin from (-0.125, -0.125): cell centres at
    // 0 and 0.25 on each axis. A 2 mm x 12.5 cm plate centred at (-d, 0) scores its least
    // wall distance 0.125 - d; the cell (0, 0) scores 0.125, first of the three that tie, so
    // the free-space point is (0, 0), exactly d from the centroid. At d = 1 mm the object
    // sits on it (within 1 mm, inclusive); at 1.05 mm it is pushed toward +x.
    let bin = Bin {
        min: [-0.125, -0.125],
        max: [0.375, 0.375],
        wall_height: 0.12,
    };
    let config = Config {
        proximity: Proximity::Centroid,
        free_space_grid: 2,
        free_space_refinements: 0,
        free_space_lambda: 0.0,
        ..Config::default()
    };
    let direction = |d: f32| {
        let plate = [
            [-2.0 * d, -0.0625, 0.04],
            [0.0, -0.0625, 0.04],
            [-2.0 * d, 0.0625, 0.04],
            [0.0, 0.0625, 0.04],
        ];
        let mut s: Scene<8, 32> = Scene::new(bin, Pusher::default()).unwrap();
        s.add_cluster(&plate).unwrap();
        assert_eq!(s.footprints()[0].centre(), V2::new(-d, 0.0));
        assert_eq!(free_space_point_of(&s, &config), V2::new(0.0, 0.0));
        Context {
            scene: &s,
            config: &config,
        }
        .free_space_direction(0)
    };
    assert_eq!(direction(0.001), None);
    assert_eq!(direction(0.00105), Some((V2::new(1.0, 0.0), 0.00105)));
}

#[test]
fn clusters_link_by_their_gap_whatever_the_objects_sizes_order_or_place() {
    // The pair bounds that spare a link's gap must never keep a pair under the 5 cm link gap
    // apart. Three cases, each linked:
    let labels = |s: &Scene<8, 32>| {
        let config = Config::default();
        cluster_diffusion::cluster_labels(&Context {
            scene: s,
            config: &config,
        })
    };
    // Two touching boxes in a bin whose coordinates are all negative, where a box bound
    // with a support's sign lost reads the pair 0.66 m apart.
    let negative = Bin {
        min: [-0.6, -0.6],
        max: [-0.1, -0.2],
        wall_height: 0.12,
    };
    let s = scene_in(
        negative,
        &[
            box_points(-0.35, -0.4, 0.02, 0.02, 0.04),
            box_points(-0.31, -0.4, 0.02, 0.02, 0.04),
        ],
    );
    assert_eq!(labels(&s)[..2], [0, 0]);
    // A 4 cm box 4 cm from a 28 cm one: the circles' bound is the centre distance less both
    // radii (0.20 - 0.028 - 0.198 < 0), not less their ratio (0.20 - 0.14 = 0.06).
    let room = Bin {
        min: [0.0, 0.0],
        max: [1.0, 1.0],
        wall_height: 0.12,
    };
    let s = scene_in(
        room,
        &[
            box_points(0.3, 0.5, 0.02, 0.02, 0.04),
            box_points(0.5, 0.5, 0.14, 0.14, 0.04),
        ],
    );
    assert_eq!(labels(&s)[..2], [0, 0]);
    // Object 0 links to object 2 (3 cm), object 1 is 20 cm from both: {0, 2} and {1}.
    let s = scene(&[
        box_points(0.09, 0.2, 0.02, 0.02, 0.04),
        box_points(0.40, 0.2, 0.02, 0.02, 0.04),
        box_points(0.16, 0.2, 0.02, 0.02, 0.04),
    ]);
    assert_eq!(labels(&s)[..3], [0, 1, 0]);
}

#[test]
fn a_chain_push_is_not_shortened_by_a_footprint_it_never_reaches() {
    // TargetAtWall::StopChain. The target (x 0.28..0.32) is pushed 5 cm along +x; a long
    // box lies 5.2 cm ahead of it, its far face 0.5 mm from the wall, inside the 3 mm
    // margin (its own room -2.5 mm). The push stops 2 mm short of meeting it, so it does not
    // count: the candidate keeps its full standoff + 5 cm, and the chain for a 5 cm carry is
    // the target's own room. Asked for a 6 cm carry, the box joins and leaves 4.95 cm.
    let s = scene(&[
        box_points(0.30, 0.2, 0.02, 0.02, 0.04),
        box_points(0.43575, 0.2, 0.06375, 0.02, 0.04),
    ]);
    let config = Config {
        target_at_wall: TargetAtWall::StopChain,
        ..Config::default()
    };
    let c = Context {
        scene: &s,
        config: &config,
    }
    .candidate(0, V2::new(1.0, 0.0), config.push_length)
    .unwrap();
    let travel = c.end[0] - c.start[0];
    assert!((travel - 0.06).abs() < 1e-6, "{c:?}");
    let (room, by) = clearance::chain_room(&s, 0, V2::new(1.0, 0.0), 0.003, 0.05);
    assert!((room - (0.5 - 0.003 - 0.32)).abs() < 1e-4, "{room}");
    assert_eq!(by, 0);
    let (room, by) = clearance::chain_room(&s, 0, V2::new(1.0, 0.0), 0.003, 0.06);
    assert!((room - 0.0495).abs() < 1e-4, "{room}");
    assert_eq!(by, 1);
}
