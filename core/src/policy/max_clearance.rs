//! §V-D, maximum clearance ratio (after Chang, Smith and Fox).
//!
//! 1. For each object and `clearance_directions` uniform directions over [0, 2π), measure
//!    the clearance in front of and behind it: how far its footprint translates that way
//!    before meeting another footprint or a wall.
//! 2. Return the admissible push with the largest ratio of forward to backward clearance
//!    (backward floored at `min_backward_clearance`).

use super::{Best, Context, PlanError, Policy, PushAction};
use crate::clearance::{footprint_room, Difference, Strictness, FAN_CAPACITY};
use crate::geometry::{direction, norm, V2};

/// Work: `n · clearance_directions` candidates; for each object and each fan of at most
/// [`FAN_CAPACITY`] consecutive directions, one [`Difference`] with each of the other `n − 1`
/// footprints (`2 H` merge steps) walked by the fan forward and backward (each one pass over
/// the difference's near chain and two over the fan); a candidate is checked only when its
/// ratio beats the best admissible one so far. With the paper's 16 directions that is
/// `n (n − 1)` differences in all.
// Not inlined into `Planner::plan`: the fan and its rooms take stack only in this policy.
#[inline(never)]
pub(super) fn plan<const K: usize, const P: usize>(
    ctx: &Context<'_, K, P>,
) -> Result<PushAction, PlanError> {
    let count = ctx.config.clearance_directions;
    let step = core::f32::consts::TAU / f32::from(count);
    let mut best = Best::new(Policy::MaxClearance);
    let min_back = ctx.config.min_backward_clearance;
    let mut fan = Fan::new(0, count, step);
    for object in 0..ctx.scene.len() {
        let mut first = 0;
        while first < count {
            if fan.first != first {
                fan = Fan::new(first, count, step);
            }
            let room = Room::of(ctx, object, &fan);
            for (k, dir) in fan.rays().iter().enumerate() {
                let (forward, backward) = room.along(k);
                // No room ahead: the ratio is 0 whatever the backward clearance.
                let ratio = forward / backward.max(min_back);
                // A candidate that cannot beat the best is counted, not built.
                let candidate = if ratio > best.bar() {
                    ctx.candidate(object, *dir, ctx.config.push_length)
                } else {
                    None
                };
                best.offer(ctx, candidate, ratio, Strictness::Full);
            }
            first = first.saturating_add(FAN_CAPACITY as u16);
        }
    }
    best.finish()
}

/// Directions `first..first + FAN_CAPACITY` (up to `count`) at `k · step`, counter-clockwise.
struct Fan {
    first: u16,
    rays: heapless::Vec<V2, FAN_CAPACITY>,
}

impl Fan {
    fn new(first: u16, count: u16, step: f32) -> Self {
        let last = first.saturating_add(FAN_CAPACITY as u16).min(count);
        let mut rays = heapless::Vec::new();
        for k in first..last {
            // At most FAN_CAPACITY directions: each push fits (no `collect`, which panics
            // past capacity).
            let _ = rays.push(direction(f32::from(k) * step));
        }
        Self { first, rays }
    }

    fn rays(&self) -> &[V2] {
        &self.rays
    }
}

/// How far (m) one object's footprint translates along each direction of a fan, and against
/// it, before it meets another footprint or a wall; 0 when it already touches or overlaps one.
struct Room {
    forward: [f32; FAN_CAPACITY],
    backward: [f32; FAN_CAPACITY],
}

impl Room {
    /// The walls' room along each ray, lowered by the exact sweep past every other footprint
    /// that could be met sooner, nearest first. A footprint is swept only when its bounding
    /// circle lies, for some ray, in the band the object's circle sweeps, not wholly behind
    /// it, and could be met before the room found so far that way ([`PRUNE_SLACK`] spares the
    /// rounding of radii); any other cannot lower the room. Work: a sort of the `n − 1` others
    /// by distance, and per other one pass over the fan, and at most one [`Difference`].
    // Not inlined: the differences take stack only while the rooms are found, not during the
    // candidates' clearance checks.
    #[inline(never)]
    fn of<const K: usize, const P: usize>(
        ctx: &Context<'_, K, P>,
        object: usize,
        fan: &Fan,
    ) -> Self {
        let mut room = Self {
            forward: [0.0; FAN_CAPACITY],
            backward: [0.0; FAN_CAPACITY],
        };
        let fs = ctx.scene.footprints();
        let Some(f) = fs.get(object) else {
            return room;
        };
        let rays = fan.rays();
        let bin = ctx.scene.bin();
        for ((dir, ahead), behind) in rays.iter().zip(&mut room.forward).zip(&mut room.backward) {
            *ahead = footprint_room(bin, f, *dir, 0.0);
            *behind = footprint_room(bin, f, -*dir, 0.0);
        }
        // The others by how near their bounding circles come, nearest first, so the rooms
        // fall early and farther footprints are skipped. Ties in any order: the rooms are
        // minima.
        let mut others: heapless::Vec<(f32, u16), K> = heapless::Vec::new();
        for (j, o) in fs.iter().enumerate() {
            if j != object {
                let near = norm(o.centre() - f.centre()) - f.radius - o.radius;
                let at = others
                    .iter()
                    .position(|&(d, _)| d > near)
                    .unwrap_or(others.len());
                let _ = others.insert(at, (near, j as u16));
            }
        }
        let mut reach = room.reach(rays.len());
        let mut m = Difference::empty();
        for &(near, j) in &others {
            if reach <= 0.0 || near - PRUNE_SLACK >= reach {
                // No room left along any ray, or this one and every later one lie beyond it.
                break;
            }
            let Some(o) = fs.get(usize::from(j)) else {
                continue;
            };
            let rel = o.centre() - f.centre();
            if !room.could_lower(rays, rel, f.radius + o.radius + PRUNE_SLACK) {
                continue;
            }
            m.set(&f.hull, &o.hull);
            m.lower_fan(rays, false, &mut room.forward);
            m.lower_fan(rays, true, &mut room.backward);
            reach = room.reach(rays.len());
        }
        room
    }

    /// Whether a footprint within `radius` of `rel` (from the object's centre) could be met,
    /// along some ray or against it, sooner than the room found so far.
    fn could_lower(&self, rays: &[V2], rel: V2, radius: f32) -> bool {
        let forward = self.forward.iter();
        let backward = self.backward.iter();
        rays.iter()
            .zip(forward)
            .zip(backward)
            .any(|((d, &ahead), &behind)| {
                let along = rel.dot(d);
                let across = (rel.x * d.y - rel.y * d.x).abs();
                across <= radius
                    && ((along >= -radius && along - radius < ahead)
                        || (-along >= -radius && -along - radius < behind))
            })
    }

    /// The largest room along the first `count` rays, either way.
    fn reach(&self, count: usize) -> f32 {
        self.forward
            .iter()
            .take(count)
            .chain(self.backward.iter().take(count))
            .fold(f32::NEG_INFINITY, |a, &b| a.max(b))
    }

    /// Forward and backward room along ray `k`, at least 0.
    fn along(&self, k: usize) -> (f32, f32) {
        let at = |t: &[f32; FAN_CAPACITY]| t.get(k).map_or(0.0, |v| v.max(0.0));
        (at(&self.forward), at(&self.backward))
    }
}

/// Slack (m) on the bounding-circle test, wide enough for the rounding of radii and centres.
const PRUNE_SLACK: f32 = 1.0e-5;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Bin, Config, Pusher, Scene};

    /// A square's top face as a 5 x 5 grid, turned by `yaw` about its centre.
    fn square(c: [f32; 2], half: f32, yaw: f32) -> [[f32; 3]; 25] {
        let (s, co) = (libm::sinf(yaw), libm::cosf(yaw));
        core::array::from_fn(|k| {
            let a = half * ((k % 5) as f32 / 2.0 - 1.0);
            let b = half * ((k / 5) as f32 / 2.0 - 1.0);
            [c[0] + co * a - s * b, c[1] + s * a + co * b, 0.04]
        })
    }

    /// The clearance of cluster 0 along `dir` among `squares`, in the 50 x 40 cm tote.
    fn clearance_of_first(squares: &[[[f32; 3]; 25]], dir: V2) -> f32 {
        let mut s: Scene<4, 32> = Scene::new(Bin::TOTE, Pusher::default()).unwrap();
        for q in squares {
            s.add_cluster(q).unwrap();
        }
        let config = Config::default();
        let ctx = Context {
            scene: &s,
            config: &config,
        };
        let fan = Fan {
            first: 0,
            rays: [dir].into_iter().collect(),
        };
        let room = Room::of(&ctx, 0, &fan);
        let (forward, _) = room.along(0);
        let (backward, _) = Room::of(
            &ctx,
            0,
            &Fan {
                first: 0,
                rays: [-dir].into_iter().collect(),
            },
        )
        .along(0);
        // Backward along -dir is forward along dir.
        assert_eq!(room.along(0).1, backward);
        forward
    }

    #[test]
    fn every_footprint_in_the_swept_band_bounds_the_clearance() {
        let x = V2::x();
        let alone = clearance_of_first(&[square([0.2, 0.2], 0.02, 0.0)], x);
        assert!((alone - 0.28).abs() < 1e-5, "{alone}");
        // A neighbour 1 cm ahead, its centre nearer than the two bounding radii.
        let near = [
            square([0.2, 0.2], 0.02, 0.0),
            square([0.25, 0.2], 0.02, 0.0),
        ];
        let c = clearance_of_first(&near, x);
        assert!((c - 0.01).abs() < 1e-5, "{c}");
        // A neighbour 20 cm ahead, within its bounding radii of the wall room (28 cm).
        let by_the_wall = [
            square([0.2, 0.2], 0.02, 0.0),
            square([0.44, 0.2], 0.02, 0.0),
        ];
        let c = clearance_of_first(&by_the_wall, x);
        assert!((c - 0.2).abs() < 1e-5, "{c}");
        // Along (0.6, 0.8), a neighbour straight ahead 10 cm off: the squares meet when the
        // y gap (8 cm between centres) closes to 4 cm, after 5 cm; the wall room is 22.5 cm.
        let diagonal = V2::new(0.6, 0.8);
        let ahead = [
            square([0.2, 0.2], 0.02, 0.0),
            square([0.26, 0.28], 0.02, 0.0),
        ];
        let c = clearance_of_first(&ahead, diagonal);
        assert!((c - 0.05).abs() < 1e-5, "{c}");
    }

    #[test]
    fn a_small_neighbour_by_the_wall_bounds_a_large_objects_clearance() {
        // A 10 cm square (bounding radius 7.1 cm) with 25 cm of wall room along +x, and a
        // 2 cm square 19 cm ahead of it near the wall: the neighbour's bounding circle comes
        // within 17.4 cm, under the wall room, so it is swept and bounds the clearance.
        let pair = [
            square([0.2, 0.2], 0.05, 0.0),
            square([0.45, 0.2], 0.01, 0.0),
        ];
        let c = clearance_of_first(&pair, V2::x());
        assert!((c - 0.19).abs() < 1e-5, "{c}");
    }

    #[test]
    fn near_footprints_are_swept_before_a_far_one_ends_the_search() {
        // Along +y the first square has 33 cm of wall room and a neighbour 6 cm ahead; a
        // third square across the bin lies 44 cm off, beyond every room: the search stops at
        // it only after the nearer one, in either listing order.
        let (a, b, far) = (
            square([0.05, 0.05], 0.02, 0.0),
            square([0.05, 0.15], 0.02, 0.0),
            square([0.45, 0.35], 0.02, 0.0),
        );
        for squares in [[a, b, far], [a, far, b]] {
            let c = clearance_of_first(&squares, V2::y());
            assert!((c - 0.06).abs() < 1e-5, "{c}");
        }
    }

    #[test]
    fn a_long_plate_whose_end_is_near_is_swept_before_a_farther_small_box() {
        // Along +x from a 2 cm square: a 30 cm plate's end 6 cm ahead (its bounding radius
        // 15 cm, so its circle comes within 5.6 cm) across the upper half of the band, and a
        // small box 8 cm ahead across the lower half. The plate bounds the clearance.
        let rect = |c: [f32; 2], hx: f32, hy: f32| -> [[f32; 3]; 25] {
            core::array::from_fn(|k| {
                let (a, b) = ((k % 5) as f32 / 2.0 - 1.0, (k / 5) as f32 / 2.0 - 1.0);
                [c[0] + hx * a, c[1] + hy * b, 0.04]
            })
        };
        let scene = [
            square([0.05, 0.2], 0.01, 0.0),
            rect([0.27, 0.21], 0.15, 0.01),
            rect([0.15, 0.19], 0.01, 0.009),
        ];
        let c = clearance_of_first(&scene, V2::x());
        assert!((c - 0.06).abs() < 1e-5, "{c}");
    }

    #[test]
    fn a_neighbour_behind_bounds_the_backward_clearance() {
        // A neighbour 16 cm behind the first square (along -x), 3 cm from the x = 0 wall:
        // the backward room along +x is that gap, not the wall's 23 cm, and equals the
        // forward room along -x (`clearance_of_first` checks that).
        let pair = [
            square([0.25, 0.2], 0.02, 0.0),
            square([0.05, 0.2], 0.02, 0.0),
        ];
        let forward = clearance_of_first(&pair, V2::x());
        assert!((forward - 0.23).abs() < 1e-5, "{forward}");
        let backward = clearance_of_first(&pair, -V2::x());
        assert!((backward - 0.16).abs() < 1e-5, "{backward}");
    }

    #[test]
    fn every_fan_of_more_than_thirty_two_directions_is_measured() {
        // A square 8 cm under the far wall (y = 0.4) of the tote: its best ratios point away
        // from that wall (28 cm or so ahead, 8 or so behind), directions between 180° and
        // 360°, all in the second fan of 32; the first fan's point along +y or sideways.
        let mut s: Scene<4, 32> = Scene::new(Bin::TOTE, Pusher::default()).unwrap();
        s.add_cluster(&square([0.25, 0.3], 0.02, 0.0)).unwrap();
        let config = Config {
            clearance_directions: 64,
            ..Config::default()
        };
        let ctx = Context {
            scene: &s,
            config: &config,
        };
        let push = plan(&ctx).unwrap();
        let [dx, dy] = push.direction();
        assert!(dy < -0.5, "{dx} {dy}");
    }

    #[test]
    fn a_footprint_grazing_the_swept_band_by_five_micrometres_is_met() {
        // Two squares turned 45°: their corners lie on their bounding circles (2.83 cm), and
        // the second sits 10 cm ahead and 5 µm less than the two radii to the side, so the
        // first's top corner passes under the second's bottom corner with 5 µm to spare
        // laterally: they meet after about 10 cm, well before the wall room.
        let half = 0.02;
        let r = half * core::f32::consts::SQRT_2;
        let turn = core::f32::consts::FRAC_PI_4;
        let graze = [
            square([0.2, 0.2], half, turn),
            square([0.3, 0.2 + 2.0 * r - 5.0e-6], half, turn),
        ];
        let c = clearance_of_first(&graze, V2::x());
        assert!(c < 0.1 + 1e-4, "{c}");
    }

    #[test]
    fn every_room_is_the_exact_sweep_in_a_crowded_heap() {
        // Sixteen clusters of 256 points, overlapping and touching: discs, whose hulls are
        // the enclosing 32-gon, and turned boxes, at random in the tote.
        let mut state = 0x2545_f491_u32;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            (state >> 8) as f32 / 16_777_216.0
        };
        let mut s: Scene<16, 256> = Scene::new(Bin::TOTE, Pusher::default()).unwrap();
        for c in 0..16 {
            let centre = [0.04 + 0.42 * next(), 0.04 + 0.32 * next()];
            let (r, w, turn) = (0.01 + 0.02 * next(), 0.005 + 0.02 * next(), 3.0 * next());
            let points: [[f32; 3]; 256] = core::array::from_fn(|k| {
                let (x, y) = if c % 2 == 0 {
                    let a = k as f32 * core::f32::consts::TAU / 256.0;
                    (r * libm::cosf(a), r * libm::sinf(a))
                } else {
                    (
                        r * ((k % 16) as f32 / 7.5 - 1.0),
                        w * ((k / 16) as f32 / 7.5 - 1.0),
                    )
                };
                let (sn, cs) = (libm::sinf(turn), libm::cosf(turn));
                [
                    centre[0] + cs * x - sn * y,
                    centre[1] + sn * x + cs * y,
                    0.04,
                ]
            });
            s.add_cluster(&points).unwrap();
        }
        let config = Config::default();
        let ctx = Context {
            scene: &s,
            config: &config,
        };
        let fan = Fan::new(0, 16, core::f32::consts::TAU / 16.0);
        let fs = s.footprints();
        let (mut met, mut free) = (0, 0);
        for object in 0..s.len() {
            let room = Room::of(&ctx, object, &fan);
            for (k, d) in fan.rays().iter().enumerate() {
                let (forward, backward) = room.along(k);
                for (dir, got) in [(*d, forward), (-*d, backward)] {
                    let f = &fs[object];
                    let walls = f64::from(footprint_room(s.bin(), f, dir, 0.0));
                    let want = (0..s.len())
                        .filter(|&j| j != object)
                        .filter_map(|j| {
                            crate::clearance::sweep::tests::reference(&f.hull, &fs[j].hull, dir)
                        })
                        .fold(walls, f64::min)
                        .max(0.0);
                    assert!(
                        (f64::from(got) - want).abs() < 1e-6,
                        "{object} {k}: {got} vs {want}"
                    );
                    if want == 0.0 {
                        met += 1;
                    } else if want < walls {
                        free += 1;
                    }
                }
            }
        }
        // Both kinds occur: rooms closed by an overlap and rooms ended by a neighbour.
        assert!(met > 50 && free > 50, "{met} {free}");
    }
}
