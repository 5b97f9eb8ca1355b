use super::distance::{gjk_time_of_impact, pusher_shape};
use super::height::{is_obstacle, MIN_FINGER_OVERLAP};
use super::pusher::Frame;
use super::walls::{chain_room, corners, footprint_room, max_travel};
use super::*;
use crate::config::{Config, TargetAtWall};
use crate::geometry::{norm, pose, unit, xy, LENGTH_EPS, V2};
use crate::scene::{Bin, Pusher, Scene};

const BIN: Bin = Bin::TOTE;

fn square(cx: f32, cy: f32, half: f32, top: f32) -> [[f32; 3]; 4] {
    [
        [cx - half, cy - half, top],
        [cx + half, cy - half, top],
        [cx + half, cy + half, top],
        [cx - half, cy + half, top],
    ]
}

fn scene(boxes: &[[[f32; 3]; 4]]) -> Scene<4, 16> {
    let mut s = Scene::new(BIN, Pusher::default()).unwrap();
    for b in boxes {
        s.add_cluster(b).unwrap();
    }
    s
}

#[test]
fn time_of_impact_is_the_gap_along_the_direction() {
    let s = scene(&[square(0.25, 0.2, 0.02, 0.04)]);
    let hull = &s.footprints()[0].hull;
    // Pusher centred 0.1 m left of the box centre, pushing +x: front face at 0.158,
    // box face at 0.23.
    let at = Frame::new(s.pusher(), V2::new(0.15, 0.2), V2::new(1.0, 0.0));
    let t = at.sweep(hull).unwrap();
    assert!((t - (0.23 - 0.158)).abs() < 1e-6, "{t}");
    // Pushing away never meets it.
    let away = Frame::new(s.pusher(), V2::new(0.15, 0.2), V2::new(-1.0, 0.0));
    assert!(away.sweep(hull).is_none());
    let g = at.distance(hull, f32::INFINITY);
    assert!((g - (0.23 - 0.158)).abs() < 1e-6, "{g}");
    // GJK agrees where it converges.
    let to_local = pose(V2::new(0.15, 0.2), V2::x()).inverse();
    let gjk = gjk_time_of_impact(&to_local, &pusher_shape(s.pusher()), hull, V2::x()).unwrap();
    assert!((gjk - t).abs() < 1e-5, "{gjk}");
}

#[test]
fn push_through_a_free_box_is_admissible() {
    let s = scene(&[square(0.25, 0.2, 0.02, 0.04)]);
    let c = Config::default();
    let z = push_height(&s.footprints()[0], &c).unwrap();
    assert_eq!(z, 0.02);
    let contact = check(&s, &c, 0, [0.15, 0.2, z], [0.25, 0.2, z], Strictness::Full).unwrap();
    assert!((contact.travel_to_contact - 0.072).abs() < 1e-5);
}

#[test]
fn each_reason_is_reported() {
    let c = Config::default();
    let s = scene(&[square(0.25, 0.2, 0.02, 0.04), square(0.35, 0.2, 0.02, 0.04)]);
    let z = 0.02;
    let full = Strictness::Full;
    assert_eq!(
        check(&s, &c, 5, [0.15, 0.2, z], [0.25, 0.2, z], full),
        Err(Inadmissible::NoSuchTarget)
    );
    assert_eq!(
        check(&s, &c, 0, [0.15, 0.2, z], [0.25, 0.2, 0.03], full),
        Err(Inadmissible::NotALinearPush)
    );
    assert_eq!(
        check(&s, &c, 0, [0.15, 0.2, 0.039], [0.25, 0.2, 0.039], full),
        Err(Inadmissible::TargetTooLow)
    );
    assert_eq!(
        check(&s, &c, 0, [0.005, 0.2, z], [0.25, 0.2, z], full),
        Err(Inadmissible::StartOutsideBin)
    );
    assert_eq!(
        check(&s, &c, 0, [0.15, 0.2, z], [0.499, 0.2, z], full),
        Err(Inadmissible::EndOutsideBin)
    );
    assert_eq!(
        check(&s, &c, 0, [0.24, 0.2, z], [0.3, 0.2, z], full),
        Err(Inadmissible::StartOverlaps { cluster: 0 })
    );
    assert_eq!(
        check(&s, &c, 0, [0.15, 0.1, z], [0.3, 0.1, z], full),
        Err(Inadmissible::MissesTarget)
    );
    assert_eq!(
        check(&s, &c, 0, [0.15, 0.2, z], [0.225, 0.2, z], full),
        Err(Inadmissible::TooShort)
    );
    // Pushing box 0 from the right meets box 1 first.
    assert_eq!(
        check(&s, &c, 0, [0.45, 0.2, z], [0.25, 0.2, z], full),
        Err(Inadmissible::FirstContact { cluster: 1 })
    );
    assert!(check(
        &s,
        &c,
        0,
        [0.45, 0.2, z],
        [0.25, 0.2, z],
        Strictness::Executable
    )
    .is_ok());
}

#[test]
fn each_reason_reads_as_a_sentence() {
    extern crate alloc;
    use alloc::string::ToString;
    let reasons = [
        (Inadmissible::NoSuchTarget, "the target names no cluster"),
        (
            Inadmissible::StartOverlaps { cluster: 3 },
            "the lowered pusher touches cluster 3",
        ),
        (
            Inadmissible::FirstContact { cluster: 2 },
            "the sweep meets cluster 2 before the target",
        ),
        (
            Inadmissible::TargetIntoWall,
            "the push carries the target into a wall",
        ),
        (
            Inadmissible::PushesIntoWall { cluster: 1 },
            "the target pushes cluster 1 into a wall",
        ),
    ];
    for (reason, text) in reasons {
        assert_eq!(reason.to_string(), text);
    }
}

#[test]
fn an_object_just_under_the_fingertips_is_an_obstacle() {
    let c = Config::default();
    // The flat box's top is 1 mm under the fingertips, inside the 3 mm margin.
    let s = scene(&[
        square(0.25, 0.2, 0.02, 0.06),
        square(0.15, 0.2, 0.02, 0.029),
    ]);
    let (start, end) = ([0.15, 0.2, 0.03], [0.26, 0.2, 0.03]);
    assert_eq!(
        check(&s, &c, 0, start, end, Strictness::Full),
        Err(Inadmissible::StartOverlaps { cluster: 1 })
    );
    let no_margin = Config {
        collision_margin: 0.0,
        ..c
    };
    assert!(check(&s, &no_margin, 0, start, end, Strictness::Full).is_ok());
}

#[test]
fn a_top_exactly_the_margin_under_the_fingertips_passes_under() {
    let c = Config::default();
    let z = 0.03;
    let s = scene(&[
        square(0.25, 0.2, 0.02, 0.06),
        square(0.15, 0.2, 0.02, z - c.collision_margin),
    ]);
    let (start, end) = ([0.15, 0.2, z], [0.26, 0.2, z]);
    assert!(check(&s, &c, 0, start, end, Strictness::Full).is_ok());
    assert!(!is_obstacle(&s.footprints()[1], z, c.collision_margin));
    let higher = f32::from_bits((z - c.collision_margin).to_bits() + 1);
    let s = scene(&[
        square(0.25, 0.2, 0.02, 0.06),
        square(0.15, 0.2, 0.02, higher),
    ]);
    assert_eq!(
        check(&s, &c, 0, start, end, Strictness::Full),
        Err(Inadmissible::StartOverlaps { cluster: 1 })
    );
}

#[test]
fn low_objects_pass_under_the_fingers() {
    let c = Config::default();
    let s = scene(&[
        square(0.25, 0.2, 0.02, 0.06),
        square(0.15, 0.2, 0.02, 0.005),
    ]);
    // Push height 0.03 for the tall box; the flat one (5 mm) under the start is no obstacle.
    assert!(check(
        &s,
        &c,
        0,
        [0.15, 0.2, 0.03],
        [0.26, 0.2, 0.03],
        Strictness::Full
    )
    .is_ok());
}

#[test]
fn push_height_keeps_six_millimetres_of_finger_overlap() {
    let c = Config::default();
    let top = |h: f32| scene(&[square(0.25, 0.2, 0.02, h)]).footprints()[0].clone();
    // Half of 1.55 cm is under the 1 cm floor, and at 1 cm the fingers overlap 5.5 mm only:
    // they would meet the object's top edge and pass over it.
    assert_eq!(push_height(&top(0.0155), &c), None);
    assert_eq!(push_height(&top(0.0165), &c), Some(0.01));
    assert_eq!(push_height(&top(0.08), &c), Some(0.04));
    assert_eq!(push_height(&top(0.2), &c), Some(0.05));
}

#[test]
fn the_lowest_push_height_is_admissible_and_below_it_is_not() {
    let c = Config::default();
    let s = scene(&[square(0.25, 0.2, 0.02, 0.04)]);
    let at = |z: f32| check(&s, &c, 0, [0.15, 0.2, z], [0.25, 0.2, z], Strictness::Full);
    assert!(at(c.min_push_height).is_ok());
    assert_eq!(at(0.009), Err(Inadmissible::TargetTooLow));
    assert!(at(0.033).is_ok());
    assert_eq!(at(0.035), Err(Inadmissible::TargetTooLow));
    // The highest: exactly the finger overlap under the top.
    assert!(at(0.04 - MIN_FINGER_OVERLAP).is_ok());
}

/// A square of half-diagonal `r` whose corner faces the lowered pusher's corner (push
/// along +x from `s`) across `gap`: the corners are the closest points, so the gap equals
/// the distance between the two bounding circles.
fn corner_to_corner(s: V2, gap: f32, r: f32) -> [[f32; 3]; 4] {
    let p = Pusher::default();
    let corner = V2::new(0.5 * p.thickness, 0.5 * p.width);
    let u = unit(corner).unwrap();
    let c = s + u * (norm(corner) + gap + r);
    let v = crate::geometry::perp(u);
    [c - u * r, c + v * r, c + u * r, c - v * r].map(|q| [q.x, q.y, 0.04])
}

#[test]
fn a_corner_within_the_margin_of_the_pushers_corner_overlaps() {
    let c = Config::default();
    let s = V2::new(0.2, 0.2);
    // 8 µm inside the margin: only the GJK tells, the bounding circles are 8 µm apart less.
    let near = scene(&[corner_to_corner(s, c.collision_margin - 8.0e-6, 0.02)]);
    let (start, end) = ([s.x, s.y, 0.02], [s.x + 0.1, s.y, 0.02]);
    assert_eq!(
        check(&near, &c, 0, start, end, Strictness::Full),
        Err(Inadmissible::StartOverlaps { cluster: 0 })
    );
    // A speck 0.2 mm across (a diamond) whose centre is 12.5 mm from the pusher's centre toward its
    // corner (12.8 mm away) lies under the pusher.
    let p = Pusher::default();
    let u = unit(V2::new(p.thickness, p.width)).unwrap();
    let speck = s + u * 0.0125;
    let specked = scene(&[diamond(speck.x, speck.y, 1.0e-4)]);
    assert_eq!(
        check(&specked, &c, 0, start, end, Strictness::Full),
        Err(Inadmissible::StartOverlaps { cluster: 0 })
    );
    // 8 µm outside it the pusher may be lowered (and then misses the box).
    let far = scene(&[corner_to_corner(s, c.collision_margin + 8.0e-6, 0.02)]);
    assert_eq!(
        check(&far, &c, 0, start, end, Strictness::Full),
        Err(Inadmissible::MissesTarget)
    );
}

#[test]
fn a_gap_of_exactly_the_margin_is_enough() {
    let s = scene(&[square(0.231, 0.2, 0.02, 0.04)]);
    let (start, end) = ([0.2, 0.2, 0.02], [0.3, 0.2, 0.02]);
    let g = Frame::new(s.pusher(), xy(start), V2::x()).distance(&s.footprints()[0].hull, 1.0);
    assert!((g - 0.003).abs() < 1e-6, "{g}");
    let at_gap = Config {
        collision_margin: g,
        ..Config::default()
    };
    assert!(check(&s, &at_gap, 0, start, end, Strictness::Full).is_ok());
    let above = Config {
        collision_margin: f32::from_bits(g.to_bits() + 1),
        ..at_gap
    };
    assert_eq!(
        check(&s, &above, 0, start, end, Strictness::Full),
        Err(Inadmissible::StartOverlaps { cluster: 0 })
    );
}

#[test]
fn a_push_of_exactly_the_minimum_travel_is_enough() {
    let s = scene(&[square(0.25, 0.2, 0.02, 0.04)]);
    let c = Config::default();
    let (start, end) = ([0.15, 0.2, 0.02], [0.25, 0.2, 0.02]);
    let past = check(&s, &c, 0, start, end, Strictness::Full)
        .unwrap()
        .travel_past_contact;
    // The least minimum travel whose tolerance equals the travel, found by its bits.
    let base = (past + LENGTH_EPS).to_bits();
    let exact = (base - 8..base + 8)
        .map(f32::from_bits)
        .find(|&m| m - LENGTH_EPS == past)
        .expect("a minimum travel exactly at the push's");
    let at = |min_push_travel: f32| {
        let config = Config {
            min_push_travel,
            ..c
        };
        check(&s, &config, 0, start, end, Strictness::Full)
    };
    assert!(at(exact).is_ok());
    let next = (exact.to_bits()..)
        .map(f32::from_bits)
        .find(|&m| m - LENGTH_EPS > past)
        .unwrap();
    assert_eq!(at(next), Err(Inadmissible::TooShort));
}

/// The paper's way with a target carried toward a wall: it is not stopped short.
fn paper() -> Config {
    Config {
        target_at_wall: TargetAtWall::Ignore,
        ..Config::default()
    }
}

/// Box 0's +x face 4 cm from the x = 0.5 wall, pushed 5 cm past contact toward it.
struct TowardTheWall {
    s: Scene<4, 16>,
    start: [f32; 3],
    end: [f32; 3],
}

impl TowardTheWall {
    fn new() -> Self {
        Self {
            s: scene(&[square(0.44, 0.2, 0.02, 0.04)]),
            start: [0.35, 0.2, 0.02],
            end: [0.452, 0.2, 0.02],
        }
    }

    fn check(&self, config: &Config) -> Result<Contact, Inadmissible> {
        check(&self.s, config, 0, self.start, self.end, Strictness::Full)
    }

    /// The travel past contact, the paper's way: the carry, which no margin changes.
    fn carry(&self) -> f32 {
        self.check(&paper()).unwrap().travel_past_contact
    }

    /// The target's own room toward the wall at `margin`.
    fn room(&self, margin: f32) -> f32 {
        footprint_room(&BIN, &self.s.footprints()[0], V2::x(), margin)
    }

    /// The wall margin that leaves the target exactly the tolerance more room than the
    /// carry, found by its bits, and the next wider margin, which leaves less.
    fn exact_and_wider_margins(&self) -> (f32, f32) {
        let past = self.carry();
        let guess = (0.5 - 0.46 - past + LENGTH_EPS).to_bits();
        let exact = (guess - 4000..guess + 4000)
            .map(f32::from_bits)
            .find(|&m| past == self.room(m) + LENGTH_EPS)
            .expect("a margin exactly at the carry");
        let wider = (exact.to_bits()..)
            .map(f32::from_bits)
            .find(|&m| past > self.room(m) + LENGTH_EPS)
            .unwrap();
        (exact, wider)
    }
}

#[test]
fn a_target_carried_to_exactly_the_wall_margin_is_admissible() {
    let push = TowardTheWall::new();
    let (exact, wider) = push.exact_and_wider_margins();
    let at = |collision_margin: f32| {
        push.check(&Config {
            collision_margin,
            ..Config::default()
        })
    };
    assert!(at(exact).is_ok());
    assert_eq!(at(wider), Err(Inadmissible::TargetIntoWall));
}

/// A diamond (square on its corner) of half-diagonal `r` centred at `(x, y)`.
fn diamond(x: f32, y: f32, r: f32) -> [[f32; 3]; 4] {
    [
        [x, y - r, 0.04],
        [x + r, y, 0.04],
        [x, y + r, 0.04],
        [x - r, y, 0.04],
    ]
}

#[test]
fn a_corner_reaching_just_into_the_swept_band_is_met_first() {
    let c = Config::default();
    let half_width = 0.5 * Pusher::default().width;
    let (start, end) = ([0.15, 0.2, 0.02], [0.292, 0.2, 0.02]);
    // The diamond's lowest corner 4 µm inside the band the pusher sweeps toward box 0,
    // and 4 µm outside it: its bounding circle meets the band's edge within the slack.
    let (r, reach) = (0.01, 4.0e-6);
    let inside = scene(&[
        square(0.30, 0.2, 0.02, 0.04),
        diamond(0.22, 0.2 + half_width + r - reach, r),
    ]);
    assert_eq!(
        check(&inside, &c, 0, start, end, Strictness::Full),
        Err(Inadmissible::FirstContact { cluster: 1 })
    );
    let outside = scene(&[
        square(0.30, 0.2, 0.02, 0.04),
        diamond(0.22, 0.2 + half_width + r + reach, r),
    ]);
    assert!(check(&outside, &c, 0, start, end, Strictness::Full).is_ok());
}

#[test]
fn a_neighbour_met_just_before_the_target_is_met_first() {
    let c = Config::default();
    let (start, end) = ([0.15, 0.2, 0.02], [0.292, 0.2, 0.02]);
    // A flat target in the lower half of the swept band, its -x face at 0.28, and a
    // diamond in the upper half whose -x corner is 5 µm ahead of that face, or behind it.
    let target = [
        [0.28, 0.191, 0.04],
        [0.32, 0.191, 0.04],
        [0.32, 0.199, 0.04],
        [0.28, 0.199, 0.04],
    ];
    let (r, lead) = (0.004, 5.0e-6);
    let ahead = scene(&[target, diamond(0.28 - lead + r, 0.205, r)]);
    assert_eq!(
        check(&ahead, &c, 0, start, end, Strictness::Full),
        Err(Inadmissible::FirstContact { cluster: 1 })
    );
    let behind = scene(&[target, diamond(0.28 + lead + r, 0.205, r)]);
    assert!(check(&behind, &c, 0, start, end, Strictness::Full).is_ok());
}

#[test]
fn the_pushers_corners_are_half_its_thickness_along_and_half_its_width_across() {
    let p = Pusher::default();
    let near = |a: V2, b: [f32; 2]| (a.x - b[0]).abs() < 1e-7 && (a.y - b[1]).abs() < 1e-7;
    // Facing +x: thickness (1.6 cm) along x, width (2 cm) along y.
    let c = corners(&p, V2::new(0.1, 0.2), V2::x());
    let expected = [[0.108, 0.21], [0.108, 0.19], [0.092, 0.21], [0.092, 0.19]];
    for (got, want) in c.iter().zip(expected) {
        assert!(near(*got, want), "{c:?}");
    }
    // Facing +y: the other way round.
    let c = corners(&p, V2::new(0.1, 0.2), V2::y());
    let expected = [[0.09, 0.208], [0.11, 0.208], [0.09, 0.192], [0.11, 0.192]];
    for (got, want) in c.iter().zip(expected) {
        assert!(near(*got, want), "{c:?}");
    }
}

#[test]
fn max_travel_stops_at_the_first_wall_in_every_direction() {
    let p = Pusher::default();
    let m = 0.003;
    let at =
        |x: f32, y: f32, dx: f32, dy: f32| max_travel(&BIN, &p, V2::new(x, y), V2::new(dx, dy), m);
    let close = |t: f32, want: f32| assert!((t - want).abs() < 1e-6, "{t} != {want}");
    // Front face 8 mm ahead of the centre; walls at x = 0, 0.5 and y = 0, 0.4.
    close(at(0.1, 0.2, -1.0, 0.0), 0.092 - m);
    close(at(0.1, 0.2, 0.0, 1.0), 0.4 - m - 0.208);
    close(at(0.1, 0.15, 0.0, -1.0), 0.142 - m);
    // Diagonally (0.6, 0.8) from (0.25, 0.2): the leading corner reaches y = 0.2124,
    // the +y wall limits the travel to (0.397 - 0.2124) / 0.8; and mirrored.
    close(at(0.25, 0.2, 0.6, 0.8), (0.4 - m - 0.2124) / 0.8);
    close(at(0.25, 0.2, -0.6, -0.8), (0.1876 - m) / 0.8);
    // Mostly along x: the x walls limit it.
    close(at(0.25, 0.2, 0.8, 0.6), (0.5 - m - 0.2624) / 0.8);
    close(at(0.25, 0.2, -0.8, -0.6), (0.2376 - m) / 0.8);
}

#[test]
fn footprint_room_is_the_travel_to_the_first_wall_margin() {
    // A 4 cm square centred at (0.25, 0.2): faces at x 0.23, 0.27 and y 0.18, 0.22.
    let s = scene(&[square(0.25, 0.2, 0.02, 0.04)]);
    let f = &s.footprints()[0];
    let m = 0.003;
    let room = |dx: f32, dy: f32| footprint_room(&BIN, f, V2::new(dx, dy), m);
    let close = |t: f32, want: f32| assert!((t - want).abs() < 1e-6, "{t} != {want}");
    close(room(1.0, 0.0), 0.5 - m - 0.27);
    close(room(-1.0, 0.0), 0.23 - m);
    close(room(0.0, 1.0), 0.4 - m - 0.22);
    close(room(0.0, -1.0), 0.18 - m);
    // Diagonals: the nearer wall along the direction, divided by that component.
    close(room(0.6, 0.8), (0.4 - m - 0.22) / 0.8);
    close(room(-0.6, -0.8), (0.18 - m) / 0.8);
    close(room(0.8, -0.6), (0.5 - m - 0.27) / 0.8);
    close(room(-0.8, 0.6), (0.23 - m) / 0.8);
    // Already inside the margin of a wall: negative.
    let at_wall = scene(&[square(0.021, 0.2, 0.02, 0.04)]);
    close(
        footprint_room(&BIN, &at_wall.footprints()[0], V2::new(-1.0, 0.0), m),
        0.001 - m,
    );
}

#[test]
fn max_travel_stops_at_the_wall() {
    let p = Pusher::default();
    let t = max_travel(&BIN, &p, V2::new(0.1, 0.2), V2::new(1.0, 0.0), 0.003);
    assert!((t - (0.5 - 0.003 - 0.008 - 0.1)).abs() < 1e-6, "{t}");
}

/// A 4 x 4 cm block 6 cm tall over x 0.22..0.26, y 0.18..0.22, with a flange 5 mm high
/// reaching 8 cm toward -x (to x 0.14) under the fingers of a push at 3 cm.
fn flanged() -> [[f32; 3]; 8] {
    [
        [0.22, 0.18, 0.06],
        [0.26, 0.18, 0.06],
        [0.26, 0.22, 0.06],
        [0.22, 0.22, 0.06],
        [0.14, 0.18, 0.005],
        [0.14, 0.22, 0.005],
        [0.26, 0.18, 0.0],
        [0.26, 0.22, 0.0],
    ]
}

fn flanged_scene(neighbour: Option<[[f32; 3]; 4]>) -> Scene<4, 16> {
    let mut s = Scene::new(BIN, Pusher::default()).unwrap();
    s.add_cluster(&flanged()).unwrap();
    if let Some(n) = neighbour {
        s.add_cluster(&n).unwrap();
    }
    s
}

#[test]
fn the_target_is_met_where_the_fingers_meet_it_not_over_its_low_flange() {
    let s = flanged_scene(None);
    let c = Config::default();
    let f = &s.footprints()[0];
    assert_eq!(push_height(f, &c), Some(0.03));
    assert_eq!(f.contact_height, 0.03);
    // The contact part is the block's top; the footprint reaches the flange's edge.
    assert_eq!(f.contact.support(-V2::x()), -0.22);
    assert_eq!(f.hull.support(-V2::x()), -0.14);
    // Fingers lowered 1 cm behind the flange (front face at 0.13) meet the block at 0.22.
    let (start, end) = ([0.122, 0.2, 0.03], [0.232, 0.2, 0.03]);
    let contact = check(&s, &c, 0, start, end, Strictness::Full).unwrap();
    assert!(
        (contact.travel_to_contact - 0.09).abs() < 1e-5,
        "{contact:?}"
    );
    assert!(
        (contact.travel_past_contact - 0.02).abs() < 1e-5,
        "{contact:?}"
    );
    // 5 mm past the block is too short, though 9 cm past the flange's edge.
    let short = [0.217, 0.2, 0.03];
    assert_eq!(
        check(&s, &c, 0, start, short, Strictness::Full),
        Err(Inadmissible::TooShort)
    );
}

#[test]
fn a_neighbour_over_the_targets_flange_is_met_first() {
    // A tall neighbour standing over the flange, in the swept band, before the block.
    let neighbour = square(0.185, 0.205, 0.01, 0.06);
    let s = flanged_scene(Some(neighbour));
    let c = Config::default();
    let (start, end) = ([0.122, 0.2, 0.03], [0.30, 0.2, 0.03]);
    assert_eq!(
        check(&s, &c, 0, start, end, Strictness::Full),
        Err(Inadmissible::FirstContact { cluster: 1 })
    );
    // The baseline's executable check does not ask for first contact.
    assert!(check(&s, &c, 0, start, end, Strictness::Executable).is_ok());
}

#[test]
fn a_push_above_the_scenes_push_height_is_met_on_the_whole_footprint() {
    let s = flanged_scene(None);
    let c = Config::default();
    let (start, end) = ([0.122, 0.2, 0.035], [0.232, 0.2, 0.035]);
    let contact = check(&s, &c, 0, start, end, Strictness::Full).unwrap();
    assert!(
        (contact.travel_to_contact - 0.01).abs() < 1e-5,
        "{contact:?}"
    );
    // Built for the planner's configuration, the scene's contact part is for 3.5 cm.
    let high = Config {
        push_height_fraction: 35.0 / 60.0,
        ..c
    };
    let mut built = Scene::<4, 16>::with_config(BIN, Pusher::default(), &high).unwrap();
    built.add_cluster(&flanged()).unwrap();
    let z = push_height(&built.footprints()[0], &high).unwrap();
    assert!((z - 0.035).abs() < 1e-6, "{z}");
    let (start, end) = ([0.122, 0.2, z], [0.232, 0.2, z]);
    let contact = check(&built, &high, 0, start, end, Strictness::Full).unwrap();
    assert!(
        (contact.travel_to_contact - 0.09).abs() < 1e-5,
        "{contact:?}"
    );
}

/// A 4 x 4 cm box, 4 cm tall, centred at `(x, 0.2)`.
fn box_at(x: f32) -> [[f32; 3]; 4] {
    square(x, 0.2, 0.02, 0.04)
}

#[test]
fn a_neighbour_lying_near_a_wall_ahead_of_the_target_stops_the_push() {
    // Target 0 spans x 0.38..0.42; box 1 lies 1 cm ahead of it, its far face 3 cm from the
    // x = 0.5 wall.
    let s = scene(&[box_at(0.40), box_at(0.45)]);
    let stop = Config {
        target_at_wall: TargetAtWall::StopChain,
        ..Config::default()
    };
    // Lowered 3 mm behind the target, pushed 5 cm: 4.7 cm of carry. The target alone has
    // 7.7 cm of room, the chain 1 cm + 3 cm - 3 mm = 3.7 cm.
    let (start, end) = ([0.369, 0.2, 0.02], [0.419, 0.2, 0.02]);
    let (room, by) = chain_room(&s, 0, V2::x(), stop.collision_margin, 1.0);
    assert!((room - 0.037).abs() < 1e-4, "{room}");
    assert_eq!(by, 1);
    assert_eq!(
        check(&s, &stop, 0, start, end, Strictness::Full),
        Err(Inadmissible::PushesIntoWall { cluster: 1 })
    );
    // The paper's way and the default (the target alone stopped short) admit it; so does
    // the push shortened to the chain's room.
    assert!(check(&s, &Config::default(), 0, start, end, Strictness::Full).is_ok());
    assert!(check(&s, &paper(), 0, start, end, Strictness::Full).is_ok());
    let short = [0.369 + 0.003 + 0.037 - 1e-4, 0.2, 0.02];
    assert!(check(&s, &stop, 0, start, short, Strictness::Full).is_ok());
    // Pushed away from the wall nothing is ahead: the target's own room, to x = 0.
    let (back, by) = chain_room(&s, 0, -V2::x(), stop.collision_margin, 1.0);
    assert!((back - (0.38 - 0.003)).abs() < 1e-4, "{back}");
    assert_eq!(by, 0);
}

#[test]
fn the_chain_passes_through_every_footprint_it_meets() {
    // Three boxes in a row toward the x = 0.5 wall, 5 mm apart, the last one's face 4.5 cm
    // from it: the chain has 5 mm + 5 mm + 4.5 cm - 3 mm = 5.2 cm.
    let s = scene(&[box_at(0.345), box_at(0.39), box_at(0.435)]);
    let (room, by) = chain_room(&s, 0, V2::x(), 0.003, 1.0);
    assert!((room - 0.052).abs() < 1e-4, "{room}");
    assert_eq!(by, 2);
    // Asked for less than the chain's room, it answers at least that much.
    let (enough, _) = chain_room(&s, 0, V2::x(), 0.003, 0.004);
    assert!(enough >= 0.004, "{enough}");
    // A box beside the target, 1 cm outside the band it sweeps, does not join.
    let beside = scene(&[box_at(0.345), square(0.435, 0.25, 0.02, 0.04)]);
    let (room, by) = chain_room(&beside, 0, V2::x(), 0.003, 1.0);
    assert!((room - (0.5 - 0.365 - 0.003)).abs() < 1e-4, "{room}");
    assert_eq!(by, 0);
}

#[test]
fn a_footprint_lying_on_the_target_does_not_join_its_chain() {
    // Box 1 overlaps the target by 1 cm along the push (it rests on it, or leans over it)
    // and reaches within 5 cm of the wall: the target carries it or slides under it.
    let s = scene(&[box_at(0.40), box_at(0.43)]);
    let (room, by) = chain_room(&s, 0, V2::x(), 0.003, 1.0);
    assert!((room - (0.5 - 0.42 - 0.003)).abs() < 1e-4, "{room}");
    assert_eq!(by, 0);
    // Overlapping by 4 mm, under `STACKED_OVERLAP`, the two touch side by side: it joins.
    let touching = scene(&[box_at(0.40), box_at(0.436)]);
    let (room, by) = chain_room(&touching, 0, V2::x(), 0.003, 1.0);
    assert!((room - (0.5 - 0.456 - 0.003)).abs() < 1e-4, "{room}");
    assert_eq!(by, 1);
}

#[test]
fn a_lone_target_pushed_as_a_chain_to_exactly_the_wall_margin_is_admissible() {
    // The exact-margin case above with TargetAtWall::StopChain: a chain of the target alone
    // has the target's own room (0 + footprint_room, exact), so the same margin passes and
    // the next wider one is refused for the target itself.
    let push = TowardTheWall::new();
    assert_eq!(
        chain_room(&push.s, 0, V2::x(), 0.002, push.carry()),
        (push.room(0.002), 0),
        "a lone target's chain room is its own"
    );
    let (exact, wider) = push.exact_and_wider_margins();
    let at = |collision_margin: f32| {
        push.check(&Config {
            collision_margin,
            target_at_wall: TargetAtWall::StopChain,
            ..Config::default()
        })
    };
    assert!(at(exact).is_ok());
    assert_eq!(at(wider), Err(Inadmissible::TargetIntoWall));
}

#[test]
fn a_chain_joins_footprints_by_the_carry_at_which_they_are_met_not_by_index() {
    // The three-box row above listed from the wall back, and a box out of the way listed
    // first: the target (index 3) meets box 2 first, then box 1: the same 5.2 cm, stopped by
    // the box nearest the wall.
    let s = scene(&[
        square(0.1, 0.1, 0.02, 0.04),
        box_at(0.435),
        box_at(0.39),
        box_at(0.345),
    ]);
    let (room, by) = chain_room(&s, 3, V2::x(), 0.003, 1.0);
    assert!((room - 0.052).abs() < 1e-4, "{room}");
    assert_eq!(by, 1);
}

#[test]
fn a_neighbour_off_the_push_line_but_in_the_targets_band_joins_its_chain() {
    // The near-wall neighbour of the case above moved 3 cm across the push: it still spans
    // 1 cm of the target's 4 cm band, farther across than the target's radius (2.8 cm) but
    // within both radii, so the chain meets it and stops 3.7 cm on.
    let s = scene(&[box_at(0.40), square(0.45, 0.23, 0.02, 0.04)]);
    let (room, by) = chain_room(&s, 0, V2::x(), 0.003, 1.0);
    assert!((room - 0.037).abs() < 1e-4, "{room}");
    assert_eq!(by, 1);
}

#[test]
fn of_two_footprints_met_together_the_first_listed_stops_the_chain() {
    // Two 2 cm boxes side by side, mirrored across the push line, 2 cm ahead of the target:
    // both join at the same carry with the same room (2 cm + 3.7 cm). Ties go to the first
    // listed, as everywhere in the planner (the same answer for the same input order).
    let s = scene(&[
        box_at(0.40),
        square(0.45, 0.21, 0.01, 0.04),
        square(0.45, 0.19, 0.01, 0.04),
    ]);
    let (room, by) = chain_room(&s, 0, V2::x(), 0.003, 1.0);
    assert!((room - 0.057).abs() < 1e-4, "{room}");
    assert_eq!(by, 1);
}

/// Firmware corpus scene `index` (a bin 2 m from the origin for scene 2), as the firmware
/// builds it.
fn corpus_scene(index: usize) -> Scene<16, 256> {
    let corpus = budge_corpus::Corpus::parse(budge_corpus::SCENES_BIN).unwrap();
    let r = corpus.scenes().nth(index).unwrap().unwrap();
    let bin = Bin {
        min: r.bin.min,
        max: r.bin.max,
        wall_height: r.bin.wall_height,
    };
    let pusher = Pusher {
        width: r.pusher.width,
        thickness: r.pusher.thickness,
        height: r.pusher.height,
    };
    let mut s = Scene::new(bin, pusher).unwrap();
    let mut buf = [[0.0f32; 3]; budge_corpus::MAX_POINTS];
    for c in r.clusters() {
        s.add_cluster(c.decode(&mut buf)).unwrap();
    }
    s
}

#[test]
fn a_neighbour_that_gjk_missed_is_met_first() {
    // Corpus scene 2, a max-clearance candidate on cluster 1: the pusher meets cluster 2 after
    // 3.94 mm, the target after 11.56 mm. parry2d 0.25.3's GJK ray cast reported a miss
    // for cluster 2 (its bounds met to a relative sqrt(eps) first), and the check admitted
    // the push.
    let s = corpus_scene(2);
    let config = Config::default();
    let (start, end) = (
        [1.294_133_5, 2.025_248, 0.017_509_23],
        [1.269_128_8, 2.037_789, 0.017_509_23],
    );
    let (o, d) = (xy(start), unit(xy(end) - xy(start)).unwrap());
    let rect = super::pusher::tests::rectangle(s.pusher(), o, d);
    extern crate alloc;
    let wide = |h: &[[f32; 2]]| -> alloc::vec::Vec<[f64; 2]> {
        h.iter()
            .map(|v| [f64::from(v[0]), f64::from(v[1])])
            .collect()
    };
    let met = |h: &[[f32; 2]]| super::pusher::tests::reference_sweep(&rect, &wide(h), d).unwrap();
    let (target, other) = (&s.footprints()[1], &s.footprints()[2]);
    assert!((met(target.contact.vertices()) - 0.011_56).abs() < 1e-5);
    assert!((met(other.hull.vertices()) - 0.003_94).abs() < 1e-5);
    assert!(other.top_height > start[2]);
    assert_eq!(
        check(&s, &config, 1, start, end, Strictness::Full),
        Err(Inadmissible::FirstContact { cluster: 2 })
    );
}

#[test]
fn the_target_is_met_where_it_stands_the_fingers_overlap_above_their_tips() {
    // A target rising in steps toward +x, 4 cm wide: a ledge 3 mm above the fingertips from
    // x 0.20, a step 7 mm above them from 0.23, its top (5 cm) from 0.26 to 0.28.
    let c = Config::default();
    let z = height_for_top(0.05, &c).unwrap();
    let mut points = heapless::Vec::<[f32; 3], 16>::new();
    for (x, h) in [
        (0.20, z + 0.003),
        (0.23, z + 0.007),
        (0.26, 0.05),
        (0.28, 0.05),
    ] {
        for y in [0.18, 0.22] {
            points.push([x, y, h]).unwrap();
        }
    }
    let mut s: Scene<4, 16> = Scene::new(BIN, Pusher::default()).unwrap();
    s.add_cluster(&points).unwrap();
    let f = &s.footprints()[0];
    assert_eq!(f.contact_height, z);
    assert_eq!(f.contact.support(-V2::x()), -0.23);
    // Front face at 0.192: the ledge is passed over, the step met 3.8 cm on.
    let (start, end) = ([0.184, 0.2, z], [0.25, 0.2, z]);
    let contact = check(&s, &c, 0, start, end, Strictness::Full).unwrap();
    assert!(
        (contact.travel_to_contact - 0.038).abs() < 1e-5,
        "{contact:?}"
    );
}

/// A 10 m square bin at the origin, the largest a scene takes.
const TEN_METRES: Bin = Bin {
    min: [0.0, 0.0],
    max: [10.0, 10.0],
    wall_height: 0.12,
};

#[test]
fn a_footprint_metres_across_within_the_margin_of_the_start_overlaps_it() {
    // A 4 m plate whose corner (3, 3) is 2.2 mm from the pusher's front-left corner: its
    // centre is 2 m off along both axes, where the squared distance (8.1 m²) is a sum, not
    // a product (16 m²), and its bounding circle (2.83 m) is wider than a metre.
    let mut s: Scene<4, 16> = Scene::new(TEN_METRES, Pusher::default()).unwrap();
    s.add_cluster(&square(5.0, 5.0, 2.0, 0.04)).unwrap();
    s.add_cluster(&square(3.3, 2.95, 0.02, 0.04)).unwrap();
    let c = Config::default();
    let z = push_height(&s.footprints()[1], &c).unwrap();
    let (start, end) = ([2.99, 2.989, z], [3.35, 2.989, z]);
    assert_eq!(
        check(&s, &c, 1, start, end, Strictness::Full),
        Err(Inadmissible::StartOverlaps { cluster: 0 })
    );
    // 1.2 cm farther from the corner along each axis, the start is clear of the plate.
    let (start, end) = ([2.98, 2.98, z], [3.35, 2.98, z]);
    assert!(!matches!(
        check(&s, &c, 1, start, end, Strictness::Full),
        Err(Inadmissible::StartOverlaps { .. })
    ));
}

#[test]
fn a_box_within_the_margin_of_a_two_metre_pushers_end_overlaps_it() {
    // The pusher's bounding circle is half its diagonal, 1 m: a box 2 mm beyond the end of
    // its width, 1.02 m from its centre, is within the 3 mm margin.
    let pusher = Pusher {
        width: 2.0,
        thickness: 0.016,
        height: 0.045,
    };
    let mut s: Scene<4, 16> = Scene::new(TEN_METRES, pusher).unwrap();
    s.add_cluster(&square(5.0, 6.022, 0.02, 0.04)).unwrap();
    s.add_cluster(&square(5.3, 5.0, 0.02, 0.04)).unwrap();
    let c = Config::default();
    let z = push_height(&s.footprints()[1], &c).unwrap();
    assert_eq!(
        check(&s, &c, 1, [5.0, 5.0, z], [5.35, 5.0, z], Strictness::Full),
        Err(Inadmissible::StartOverlaps { cluster: 0 })
    );
    // 2 mm farther out it is clear of the margin.
    let mut s: Scene<4, 16> = Scene::new(TEN_METRES, pusher).unwrap();
    s.add_cluster(&square(5.0, 6.026, 0.02, 0.04)).unwrap();
    s.add_cluster(&square(5.3, 5.0, 0.02, 0.04)).unwrap();
    assert!(!matches!(
        check(&s, &c, 1, [5.0, 5.0, z], [5.35, 5.0, z], Strictness::Full),
        Err(Inadmissible::StartOverlaps { .. })
    ));
}

#[test]
fn a_neighbour_on_the_push_line_is_met_first_in_every_direction() {
    // Sixteen directions about the bin's centre: a box on the line 4 cm from the start,
    // the target 9 cm out. The band prune must measure across the push in every one, not
    // only along the axes (x / dir.x is infinite along y).
    let c = Config::default();
    let centre = V2::new(0.25, 0.2);
    for k in 0..16 {
        let d = crate::geometry::direction(k as f32 * core::f32::consts::TAU / 16.0);
        let s = centre - 0.09 * d;
        let e = centre + 0.03 * d;
        let on = s + 0.04 * d;
        let target = square(centre.x, centre.y, 0.02, 0.04);
        let z = 0.02;
        let (start, end) = ([s.x, s.y, z], [e.x, e.y, z]);
        let blocked = scene(&[target, square(on.x, on.y, 0.008, 0.04)]);
        assert_eq!(
            check(&blocked, &c, 0, start, end, Strictness::Full),
            Err(Inadmissible::FirstContact { cluster: 1 }),
            "direction {k}"
        );
        assert!(
            check(&scene(&[target]), &c, 0, start, end, Strictness::Full).is_ok(),
            "{k}"
        );
    }
}

#[test]
fn a_neighbour_in_the_band_of_a_two_metre_pusher_is_met_first() {
    // A pusher 2 m wide, then one 2 m thick: a box 0.6 m off the push line, inside the
    // first one's 1 m half-width, and a box on the line just beyond the second one's
    // front, each met before the target. A band or front computed for a pusher under a
    // metre would skip them.
    let c = Config::default();
    let wide = Pusher {
        width: 2.0,
        thickness: 0.016,
        height: 0.045,
    };
    let mut s: Scene<4, 16> = Scene::new(TEN_METRES, wide).unwrap();
    s.add_cluster(&square(3.4, 5.0, 0.05, 0.04)).unwrap();
    s.add_cluster(&square(3.1, 5.6, 0.02, 0.04)).unwrap();
    let z = push_height(&s.footprints()[0], &c).unwrap();
    assert_eq!(
        check(&s, &c, 0, [3.0, 5.0, z], [3.6, 5.0, z], Strictness::Full),
        Err(Inadmissible::FirstContact { cluster: 1 })
    );
    let thick = Pusher {
        width: 0.02,
        thickness: 2.0,
        height: 0.045,
    };
    let mut s: Scene<4, 16> = Scene::new(TEN_METRES, thick).unwrap();
    s.add_cluster(&square(4.4, 5.0, 0.05, 0.04)).unwrap();
    s.add_cluster(&square(4.08, 5.0, 0.02, 0.04)).unwrap();
    assert_eq!(
        check(&s, &c, 0, [3.0, 5.0, z], [3.6, 5.0, z], Strictness::Full),
        Err(Inadmissible::FirstContact { cluster: 1 })
    );
}

#[test]
fn a_pusher_within_the_margin_of_a_wall_at_either_end_is_outside_the_bin() {
    // The pusher (16 mm thick, 20 mm wide) must stay `collision_margin` inside every wall at
    // both ends of the push: half a margin from a wall refuses the push, two margins do not.
    let s = scene(&[square(0.25, 0.2, 0.02, 0.04)]);
    let c = Config::default();
    let (m, z) = (c.collision_margin, 0.02);
    let full = Strictness::Full;
    let outside = |r: Result<Contact, Inadmissible>| {
        matches!(
            r,
            Err(Inadmissible::StartOutsideBin | Inadmissible::EndOutsideBin)
        )
    };
    for (off, refused) in [(0.5 * m, true), (2.0 * m, false)] {
        // Starts: the back face `off` from the x = 0 wall; a side `off` from y = 0 and from
        // y = 0.4; the back face `off` from x = 0.5, pushing -x.
        let starts = [
            ([0.008 + off, 0.2], [0.25, 0.2]),
            ([0.15, 0.010 + off], [0.25, 0.010 + off]),
            ([0.15, 0.39 - off], [0.25, 0.39 - off]),
            ([0.492 - off, 0.2], [0.25, 0.2]),
        ];
        for (s0, e0) in starts {
            let r = check(&s, &c, 0, [s0[0], s0[1], z], [e0[0], e0[1], z], full);
            assert_eq!(
                r == Err(Inadmissible::StartOutsideBin),
                refused,
                "{s0:?}: {r:?}"
            );
            assert!(refused || !outside(r), "{s0:?}: {r:?}");
        }
        // Ends: the front face `off` from the x = 0.5 wall, a side `off` from y = 0.
        let ends = [
            ([0.15, 0.2], [0.492 - off, 0.2]),
            ([0.15, 0.010 + 2.0 * m], [0.3, 0.010 + off]),
        ];
        for (s0, e0) in ends {
            let r = check(&s, &c, 0, [s0[0], s0[1], z], [e0[0], e0[1], z], full);
            assert_eq!(
                r == Err(Inadmissible::EndOutsideBin),
                refused,
                "{e0:?}: {r:?}"
            );
            assert!(refused || !outside(r), "{e0:?}: {r:?}");
        }
    }
}

#[test]
fn a_direction_within_length_eps_of_a_wall_runs_along_it() {
    // A direction component of at most `LENGTH_EPS` (1e-6) counts as none: the travel and
    // the room are the other walls', even from a pusher or footprint already within the
    // margin of the wall that component points at (which would otherwise give -2,000 m).
    let p = Pusher::default();
    let m = 0.003;
    let close = |t: f32, want: f32| assert!((t - want).abs() < 1e-5, "{t} != {want}");
    let e = LENGTH_EPS;
    // The pusher's back face (facing +y, its corners 10 mm across) 1 mm from x = 0 or
    // x = 0.5; pushed along y: the y walls limit it.
    let up = max_travel(&BIN, &p, V2::new(0.011, 0.2), V2::new(-e, 1.0), m);
    close(up, 0.4 - m - 0.208);
    let down = max_travel(&BIN, &p, V2::new(0.489, 0.2), V2::new(e, -1.0), m);
    close(down, 0.192 - m);
    // Facing +x with its sides 1 mm from y = 0 or y = 0.4, pushed along x.
    let right = max_travel(&BIN, &p, V2::new(0.1, 0.011), V2::new(1.0, -e), m);
    close(right, 0.5 - m - 0.108);
    let left = max_travel(&BIN, &p, V2::new(0.4, 0.389), V2::new(-1.0, e), m);
    close(left, 0.392 - m);
    // 4 cm squares 1 mm from a wall, moved along it.
    let room = |x: f32, y: f32, dir: V2| {
        let s = scene(&[square(x, y, 0.02, 0.04)]);
        footprint_room(&BIN, &s.footprints()[0], dir, m)
    };
    close(room(0.021, 0.2, V2::new(-e, 1.0)), 0.4 - m - 0.22);
    close(room(0.479, 0.2, V2::new(e, -1.0)), 0.18 - m);
    close(room(0.25, 0.021, V2::new(1.0, -e)), 0.5 - m - 0.27);
    close(room(0.25, 0.379, V2::new(-1.0, e)), 0.23 - m);
}

#[test]
fn a_footprint_whose_corner_just_reaches_into_the_carried_ones_band_joins_its_chain() {
    // A diamond 1 cm across its half diagonal carried +x; a 2 cm one ahead, its lowest
    // corner 4 µm below the target's top corner: the two meet after 3 cm of carry and the
    // big one, its front corner 4.7 cm short of the x = 0.5 wall's margin, stops the chain
    // at 7.7 cm (the target alone has 8.7 cm). 4 µm higher, they pass: the bounding circles meet the
    // band's edge within the slack either way.
    let (r, big, reach) = (0.01, 0.02, 4.0e-6);
    let met = scene(&[
        diamond(0.40, 0.2, r),
        diamond(0.43, 0.2 + r + big - reach, big),
    ]);
    let (room, by) = chain_room(&met, 0, V2::x(), 0.003, 1.0);
    assert!((room - 0.077).abs() < 1e-4, "{room}");
    assert_eq!(by, 1);
    let passes = scene(&[
        diamond(0.40, 0.2, r),
        diamond(0.43, 0.2 + r + big + reach, big),
    ]);
    let (room, by) = chain_room(&passes, 0, V2::x(), 0.003, 1.0);
    assert!((room - 0.087).abs() < 1e-4, "{room}");
    assert_eq!(by, 0);
}

#[test]
fn a_chain_carried_metres_in_a_ten_metre_bin_stops_at_its_last_footprint() {
    // 4 cm boxes at x = 1, 3 and 8 m of a 10 m bin: the target meets box 1 after 1.96 m
    // and box 1 meets box 2 4.96 m later; box 2's face is then 1.977 m from the wall's
    // margin, so the chain has 8.897 m (box 1 alone would leave 8.937 m, the target 8.977).
    let bin = Bin {
        min: [0.0, 0.0],
        max: [10.0, 0.4],
        wall_height: 0.12,
    };
    let mut s: Scene<4, 16> = Scene::new(bin, Pusher::default()).unwrap();
    for x in [1.0, 3.0, 8.0] {
        s.add_cluster(&square(x, 0.2, 0.02, 0.04)).unwrap();
    }
    let (room, by) = chain_room(&s, 0, V2::x(), 0.003, 20.0);
    assert!((room - 8.897).abs() < 1e-3, "{room}");
    assert_eq!(by, 2);
}
