//! GJK queries on footprint hulls: distance and time of impact.

use nalgebra::Isometry2;
use parry2d::query::gjk::{self, GJKResult, VoronoiSimplex};
#[cfg(test)]
use parry2d::shape::Cuboid;
use parry2d::shape::SupportMap;

use crate::geometry::{norm, unit, V2};
#[cfg(test)]
use crate::scene::Pusher;

/// The pusher as a parry cuboid, local +x along the push: the tests compare the exact
/// rectangle of `pusher.rs` with GJK on it.
#[cfg(test)]
pub(super) fn pusher_shape(p: &Pusher) -> Cuboid {
    Cuboid::new(V2::new(0.5 * p.thickness, 0.5 * p.width))
}

/// GJK distance between `g1` (in its local frame) and `g2` placed by `pos12` (m); 0 when
/// they overlap. Written over `gjk::closest_points` rather than parry's wrapper, whose
/// "cannot happen" branch is an `unreachable!`.
pub(crate) fn gap<G1: SupportMap, G2: SupportMap>(pos12: &Isometry2<f32>, g1: &G1, g2: &G2) -> f32 {
    let mut simplex = VoronoiSimplex::new();
    let dir = unit(-pos12.translation.vector).unwrap_or_else(|| V2::new(1.0, 0.0));
    simplex.reset(gjk::CSOPoint::from_shapes(
        pos12,
        g1,
        g2,
        &nalgebra::Unit::new_unchecked(dir),
    ));
    match gjk::closest_points(pos12, g1, g2, f32::MAX, true, &mut simplex) {
        GJKResult::ClosestPoints(p1, p2, _) => norm(p2 - p1),
        // Overlap, or no convergence within parry's 100 iterations: treat as touching,
        // which is the conservative answer for collision checking.
        _ => 0.0,
    }
}

/// Distance `g1` travels along `dir` (unit, `g1`'s local frame) before touching `g2` placed
/// by `pos12`; 0 when they already overlap, `None` when they never meet.
pub(crate) fn time_of_impact<G1: SupportMap, G2: SupportMap>(
    pos12: &Isometry2<f32>,
    g1: &G1,
    g2: &G2,
    dir: V2,
) -> Option<f32> {
    let mut simplex = VoronoiSimplex::new();
    // parry casts its ray on the Minkowski difference g1 - g2, which answers how far g2
    // travels along the ray before touching g1: moving g1 along `dir` is g2 moving along -dir.
    gjk::directional_distance(pos12, g1, g2, &-dir, &mut simplex)
        .map(|(t, _, _, _)| t)
        .filter(|t| t.is_finite())
}
