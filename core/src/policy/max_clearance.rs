//! §V-D, maximum clearance ratio (after Chang, Smith and Fox).
//!
//! 1. For each object and `clearance_directions` uniform directions over [0, 2π), measure
//!    the clearance in front of and behind it: how far its footprint translates that way
//!    before meeting another footprint or a wall.
//! 2. Return the admissible push with the largest ratio of forward to backward clearance
//!    (backward floored at `min_backward_clearance`).

use super::{Best, Context, PlanError, Policy, PushAction};
use crate::clearance::{footprint_room, time_of_impact, Strictness};
use crate::geometry::{direction, V2};

/// Work: `n · clearance_directions` candidates, each two sweeps of `n` GJKs; a candidate
/// is checked only when its ratio beats the best admissible one so far.
pub(super) fn plan<const K: usize, const P: usize>(
    ctx: &Context<'_, K, P>,
) -> Result<PushAction, PlanError> {
    let count = ctx.config.clearance_directions;
    let step = core::f32::consts::TAU / f32::from(count);
    let mut best = Best::new(Policy::MaxClearance);
    let min_back = ctx.config.min_backward_clearance;
    for object in 0..ctx.scene.len() {
        for k in 0..count {
            let dir = direction(f32::from(k) * step);
            // The backward clearance is at least `min_back`, so the ratio is at most
            // forward / min_back: once that cannot beat the best, the candidate loses
            // (counted, not checked, as before), and the sweeps stop.
            let bar = best.bar();
            let Some(forward) = clearance(ctx, object, dir, 0.0, |free| free / min_back <= bar)
            else {
                best.offer(ctx, None, f32::NEG_INFINITY, Strictness::Full);
                continue;
            };
            // No room ahead: the ratio is 0 whatever the backward clearance.
            let backward = if forward == 0.0 {
                min_back
            } else {
                clearance(ctx, object, -dir, min_back, |_| false)
                    .unwrap_or(0.0)
                    .max(min_back)
            };
            let ratio = forward / backward;
            let candidate = ctx.candidate(object, dir, ctx.config.push_length);
            best.offer(ctx, candidate, ratio, Strictness::Full);
        }
    }
    best.finish()
}

/// How far (m) the footprint of `object` translates along unit `dir` before it meets another
/// footprint or a wall; 0 when it already touches one that way. `None` as soon as `give_up`
/// holds for the clearance found so far (it only falls as footprints are visited). Once the
/// clearance is at most `floor` it is returned as it stands: the caller raises it to `floor`.
///
/// A footprint is swept only when its bounding circle lies in the band the object's circle
/// sweeps, not wholly behind it, and could be met before the clearance found so far; any
/// other cannot lower the clearance (checked with [`PRUNE_SLACK`] to spare rounding).
fn clearance<const K: usize, const P: usize>(
    ctx: &Context<'_, K, P>,
    object: usize,
    dir: V2,
    floor: f32,
    give_up: impl Fn(f32) -> bool,
) -> Option<f32> {
    let fs = ctx.scene.footprints();
    let Some(f) = fs.get(object) else {
        return Some(0.0);
    };
    let mut free = footprint_room(ctx.scene.bin(), f, dir, 0.0);
    let identity = nalgebra::Isometry2::identity();
    for (j, o) in fs.iter().enumerate() {
        if j == object {
            continue;
        }
        if give_up(free.max(0.0)) {
            return None;
        }
        if free <= floor.max(0.0) {
            // Touching already, or at the floor: no footprint can change the answer.
            break;
        }
        let rel = o.centre() - f.centre();
        let reach = f.radius + o.radius + PRUNE_SLACK;
        let along = rel.dot(&dir);
        if (rel.x * dir.y - rel.y * dir.x).abs() > reach || along < -reach || along - reach >= free
        {
            continue;
        }
        if let Some(t) = time_of_impact(&identity, &f.hull, &o.hull, dir) {
            free = free.min(t);
        }
    }
    Some(free.max(0.0))
}

/// Slack (m) on the bounding-circle tests, wide enough for their rounding and GJK's.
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
        clearance(&ctx, 0, dir, 0.0, |_| false).unwrap()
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
}
