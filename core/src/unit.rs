//! Single planning steps, public only so that the firmware can count the instructions of
//! each: the unit costs that the README's analytic bounds multiply by the loop bounds of
//! [`Planner::plan`](crate::Planner::plan). Behind the `unit-costs` feature; not a stable API.

use crate::clearance;
use crate::config::Config;
use crate::geometry::{shift, V2};
use crate::policy::Context;
use crate::scene::Scene;

/// GJK gap (m) between footprint `i` moved by `offset` and footprint `j`, as the free-space
/// search measures it; `None` for an index that names no cluster.
#[inline(never)]
pub fn gap<const K: usize, const P: usize>(
    scene: &Scene<K, P>,
    i: usize,
    j: usize,
    offset: [f32; 2],
) -> Option<f32> {
    let (a, b) = (scene.footprints().get(i)?, scene.footprints().get(j)?);
    let by = V2::new(offset[0], offset[1]);
    Some(clearance::gap(&shift(-by), &a.hull, &b.hull))
}

/// GJK sweep (m): how far footprint `i` travels along unit `dir` before touching `j`, as
/// the maximum-clearance policy measures it.
#[inline(never)]
pub fn time_of_impact<const K: usize, const P: usize>(
    scene: &Scene<K, P>,
    i: usize,
    j: usize,
    dir: [f32; 2],
) -> Option<f32> {
    let (a, b) = (scene.footprints().get(i)?, scene.footprints().get(j)?);
    let identity = nalgebra::Isometry2::identity();
    clearance::time_of_impact(&identity, &a.hull, &b.hull, V2::new(dir[0], dir[1]))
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
