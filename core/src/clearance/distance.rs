//! Exact queries between two footprint hulls, on their Minkowski difference (`sweep.rs`):
//! the gap between them and how far one travels before it meets the other. They replace
//! parry2d's GJK, which stops within a relative 1.1e-3 of a gap and whose ray cast can
//! report a miss once its bounds agree to `sqrt(eps)`.

use super::sweep::Difference;
use crate::footprint::Hull;
use crate::geometry::V2;
#[cfg(test)]
use crate::scene::Pusher;
#[cfg(test)]
use nalgebra::Isometry2;
#[cfg(test)]
use parry2d::query::gjk::{self, VoronoiSimplex};
#[cfg(test)]
use parry2d::shape::{Cuboid, SupportMap};

/// The pusher as a parry cuboid, local +x along the push: the tests compare the exact
/// rectangle of `pusher.rs` with GJK on it.
#[cfg(test)]
pub(super) fn pusher_shape(p: &Pusher) -> Cuboid {
    Cuboid::new(V2::new(0.5 * p.thickness, 0.5 * p.width))
}

/// Gap (m) between hull `a` moved by `offset` and hull `b`; 0 when they touch or overlap.
/// Work: one Minkowski difference (`|a| + |b|` merge steps) and one pass over its edges.
pub(crate) fn gap(a: &Hull, offset: V2, b: &Hull) -> f32 {
    let mut m = Difference::empty();
    m.set(a, b);
    m.distance(offset, f32::INFINITY)
}

/// Distance `a` travels along unit `dir` from `offset` before it touches `b`; 0 when it
/// already does, `None` when it never meets it. Work: one Minkowski difference and one clip
/// of the ray by its edges.
pub(crate) fn time_of_impact(a: &Hull, offset: V2, b: &Hull, dir: V2) -> Option<f32> {
    let mut m = Difference::empty();
    m.set(a, b);
    m.ray(offset, dir)
}

/// parry2d's GJK ray cast, which the checker used before `pusher.rs`: the tests compare the
/// two.
#[cfg(test)]
pub(super) fn gjk_time_of_impact<G1: SupportMap, G2: SupportMap>(
    pos12: &Isometry2<f32>,
    g1: &G1,
    g2: &G2,
    dir: V2,
) -> Option<f32> {
    let mut simplex = VoronoiSimplex::new();
    gjk::directional_distance(pos12, g1, g2, &-dir, &mut simplex)
        .map(|(t, _, _, _)| t)
        .filter(|t| t.is_finite())
}
