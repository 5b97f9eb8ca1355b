//! §V-B, boundary shear (after Hermans et al.): separate the two closest objects by pushing
//! one of them along the boundary between them.
//!
//! 1. Find the two closest objects, centroids c_i and c_j.
//! 2. Take the line c_i c_j and its perpendicular, which approximates their boundary.
//! 3. Build four pushes, two per object, through each centroid along ± the perpendicular.
//! 4. Return the admissible one closest in angle to its object's free-space direction.

use super::{Best, Context, PlanError, Policy, PushAction};
use crate::clearance::Strictness;
use crate::geometry::{cosine, perp, unit, V2};

/// Work: `n²/2` distances, 2 free-space searches, 4 candidates and at most 4 checks.
pub(super) fn plan<const K: usize, const P: usize>(
    ctx: &Context<'_, K, P>,
) -> Result<PushAction, PlanError> {
    let (i, j) = ctx.closest_pair().ok_or(PlanError::TooFewClusters {
        needed: 2,
        given: ctx.scene.len(),
    })?;
    let fs = ctx.scene.footprints();
    let (Some(a), Some(b)) = (fs.get(i), fs.get(j)) else {
        return Err(PlanError::NoClusters);
    };
    // Stacked objects have no line between them; any boundary direction is as good.
    let line = unit(b.centre() - a.centre()).unwrap_or_else(V2::x);
    let boundary = perp(line);
    let mut best = Best::new(Policy::BoundaryShear);
    for object in [i, j] {
        let free = ctx.free_space_direction(object).map(|(d, _)| d);
        for dir in [boundary, -boundary] {
            // Step 4: closest to the free-space direction; no direction scores 0 for both.
            let score = free.map_or(0.0, |f| cosine(dir, f));
            let candidate = ctx.candidate(object, dir, ctx.config.push_length);
            best.offer(ctx, candidate, score, Strictness::Full);
        }
    }
    best.finish()
}
