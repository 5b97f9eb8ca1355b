//! Hand-built scenes whose right answer is geometrically obvious.

use super::*;
use crate::clearance::{check, Strictness};
use crate::geometry::unit;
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
}

#[test]
fn cluster_diffusion_splits_four_into_clusters_of_at_most_three() {
    // Four boxes in a row, 4 cm apart: clusters of at most three, so the row splits and an
    // end of a cluster is pushed outward along x.
    let s = scene(&[
        box_points(0.09, 0.2, 0.02, 0.02, 0.04),
        box_points(0.17, 0.2, 0.02, 0.02, 0.04),
        box_points(0.25, 0.2, 0.02, 0.02, 0.04),
        box_points(0.33, 0.2, 0.02, 0.02, 0.04),
    ]);
    let p = planner().plan(&s, Policy::ClusterDiffusion, 0).unwrap();
    assert!(dir(&p).x.abs() > 0.999, "{p:?}");
    assert_admissible(&s, &p, Strictness::Full);
}

#[test]
fn an_object_in_a_corner_is_pushed_out_of_it() {
    // A box in the (0, 0) corner, 1 cm from both walls; a second box far away.
    let s = scene(&[
        box_points(0.03, 0.03, 0.02, 0.02, 0.04),
        box_points(0.40, 0.30, 0.02, 0.02, 0.04),
    ]);
    let p = planner().plan(&s, Policy::FreeSpace, 0).unwrap();
    assert_admissible(&s, &p, Strictness::Full);
    if p.target == 0 {
        // The pusher cannot get between the box and the walls, so it cannot push it straight
        // toward the centre; the admissible push nearest that direction runs along a wall,
        // away from the corner.
        let d = dir(&p);
        assert!(d.x >= -1e-3 && d.y >= -1e-3, "{p:?}");
    }
    let p = planner().plan(&s, Policy::MaxClearance, 0).unwrap();
    assert_admissible(&s, &p, Strictness::Full);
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
