//! Single planning steps, public only so that the firmware can count the instructions of
//! each: the unit costs that the README's analytic bounds multiply by the loop bounds of
//! [`Planner::plan`](crate::Planner::plan). Behind the `unit-costs` feature; not a stable API.

use crate::clearance;
use crate::config::Config;
use crate::geometry::V2;
use crate::policy::Context;
use crate::scene::Scene;

/// Exact gap (m) between footprint `i` moved by `offset` and footprint `j`, as the free-space
/// search and the footprint proximity measure it (their Minkowski difference and the point's
/// distance to it); `None` for an index that names no cluster.
#[inline(never)]
pub fn gap<const K: usize, const P: usize>(
    scene: &Scene<K, P>,
    i: usize,
    j: usize,
    offset: [f32; 2],
) -> Option<f32> {
    let (a, b) = (scene.footprints().get(i)?, scene.footprints().get(j)?);
    Some(clearance::gap(
        &a.hull,
        V2::new(offset[0], offset[1]),
        &b.hull,
    ))
}

/// Exact sweep (m): how far footprint `i` travels along unit `dir` before touching `j`, as
/// the chain of `TargetAtWall::StopChain` measures it (their Minkowski difference entered by
/// a ray).
#[inline(never)]
pub fn time_of_impact<const K: usize, const P: usize>(
    scene: &Scene<K, P>,
    i: usize,
    j: usize,
    dir: [f32; 2],
) -> Option<f32> {
    let (a, b) = (scene.footprints().get(i)?, scene.footprints().get(j)?);
    clearance::time_of_impact(&a.hull, V2::zeros(), &b.hull, V2::new(dir[0], dir[1]))
}

/// The clearance check's work per footprint near the pusher: whether the pusher lowered at
/// `start` (facing unit `dir`) is within `margin` of footprint `j`, and how far it travels
/// before meeting it, exactly (`clearance/pusher.rs`); `None` for an index that names no
/// cluster.
#[inline(never)]
pub fn pusher_pass<const K: usize, const P: usize>(
    scene: &Scene<K, P>,
    j: usize,
    start: [f32; 2],
    dir: [f32; 2],
    margin: f32,
) -> Option<(bool, Option<f32>)> {
    let f = scene.footprints().get(j)?;
    let frame = clearance::Frame::new(
        scene.pusher(),
        V2::new(start[0], start[1]),
        V2::new(dir[0], dir[1]),
    );
    Some((frame.within(&f.hull, margin), frame.sweep(&f.hull)))
}

/// The maximum-clearance policy's work for one pair: the Minkowski difference of footprint
/// `j` less footprint `i`, walked by the fan of the first (at most 32) of `count` uniform
/// directions, forward and backward. The smallest time of impact either way (m), infinite
/// when no ray meets it.
#[inline(never)]
pub fn clearance_fan<const K: usize, const P: usize>(
    scene: &Scene<K, P>,
    i: usize,
    j: usize,
    count: u16,
) -> Option<f32> {
    let (a, b) = (scene.footprints().get(i)?, scene.footprints().get(j)?);
    let step = core::f32::consts::TAU / f32::from(count.max(1));
    let mut rays: heapless::Vec<V2, { clearance::FAN_CAPACITY }> = heapless::Vec::new();
    for k in (0..count).take(clearance::FAN_CAPACITY) {
        let _ = rays.push(crate::geometry::direction(f32::from(k) * step));
    }
    let mut forward = [f32::INFINITY; clearance::FAN_CAPACITY];
    let mut backward = [f32::INFINITY; clearance::FAN_CAPACITY];
    let m = clearance::Difference::of(&a.hull, &b.hull);
    m.lower_fan(&rays, false, &mut forward);
    m.lower_fan(&rays, true, &mut backward);
    Some(
        forward
            .iter()
            .chain(&backward)
            .fold(f32::INFINITY, |t, &u| t.min(u)),
    )
}

/// One whole free-space point search (§V) for cluster `i`.
#[inline(never)]
pub fn free_space_point<const K: usize, const P: usize>(
    scene: &Scene<K, P>,
    config: &Config,
    i: usize,
) -> Option<[f32; 2]> {
    let ctx = Context { scene, config };
    ctx.free_space_point(i).map(|p| [p.x, p.y])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Bin, Pusher};

    /// Two 4 cm squares 16 cm apart along x in the tote.
    fn pair() -> Scene<2, 32> {
        let square = |cx: f32| {
            core::array::from_fn::<_, 25, _>(|k| {
                let (a, b) = ((k % 5) as f32 / 4.0, (k / 5) as f32 / 4.0);
                [cx - 0.02 + 0.04 * a, 0.18 + 0.04 * b, 0.04]
            })
        };
        let mut s = Scene::new(Bin::TOTE, Pusher::default()).unwrap();
        s.add_cluster(&square(0.1)).unwrap();
        s.add_cluster(&square(0.3)).unwrap();
        s
    }

    #[test]
    fn the_fan_measures_every_direction_not_only_the_first() {
        // The second square 16 cm straight above the first: met along direction 4 of 16
        // (+y) after exactly its gap, and, the fan's rays being uniform, along no ray nearer
        // than that. One direction (+x, and -x backward) never meets it.
        let mut s = Scene::<2, 32>::new(Bin::TOTE, Pusher::default()).unwrap();
        for cy in [0.1, 0.3] {
            let square: [[f32; 3]; 25] = core::array::from_fn(|k| {
                let (a, b) = ((k % 5) as f32 / 4.0, (k / 5) as f32 / 4.0);
                [0.23 + 0.04 * a, cy - 0.02 + 0.04 * b, 0.04]
            });
            s.add_cluster(&square).unwrap();
        }
        let fan = clearance_fan(&s, 0, 1, 16).unwrap();
        assert!((fan - 0.16).abs() < 1e-6, "{fan}");
        assert_eq!(clearance_fan(&s, 0, 1, 1), Some(f32::INFINITY));
    }

    #[test]
    fn each_step_measures_what_the_planner_does() {
        let s = pair();
        let near = |v: Option<f32>, want: f32| v.is_some_and(|v| (v - want).abs() < 1e-4);
        assert!(near(gap(&s, 0, 1, [0.0, 0.0]), 0.16));
        // The first square moved 5 cm toward the second.
        assert!(near(gap(&s, 0, 1, [0.05, 0.0]), 0.11));
        assert_eq!(gap(&s, 0, 2, [0.0, 0.0]), None);
        assert!(near(time_of_impact(&s, 0, 1, [1.0, 0.0]), 0.16));
        assert_eq!(time_of_impact(&s, 0, 1, [-1.0, 0.0]), None);
        assert_eq!(time_of_impact(&s, 2, 1, [1.0, 0.0]), None);
        // The fan's nearest meeting is along +x (direction 0 of 16), 16 cm ahead.
        assert!(near(clearance_fan(&s, 0, 1, 16), 0.16));
        assert_eq!(clearance_fan(&s, 0, 2, 16), None);
        // The pusher 5 cm left of the second square's face, pushing +x: met after 5 cm less
        // its half thickness, within 6 cm of it but not 4.
        let at = [0.23, 0.2];
        let (within, met) = pusher_pass(&s, 1, at, [1.0, 0.0], 0.06).unwrap();
        assert!(within && near(met, 0.05 - 0.008));
        assert!(!pusher_pass(&s, 1, at, [1.0, 0.0], 0.04).unwrap().0);
        assert_eq!(
            pusher_pass(&s, 1, at, [-1.0, 0.0], 0.04),
            Some((false, None))
        );
        assert_eq!(pusher_pass(&s, 2, at, [1.0, 0.0], 0.04), None);
        let config = Config::default();
        let ctx = Context {
            scene: &s,
            config: &config,
        };
        let p = ctx.free_space_point(0).unwrap();
        assert_eq!(free_space_point(&s, &config, 0), Some([p.x, p.y]));
        assert!(p.x > 0.0 && p.y > 0.0 && p.x < 0.5 && p.y < 0.4, "{p:?}");
        assert_eq!(free_space_point(&s, &config, 2), None);
    }
}
