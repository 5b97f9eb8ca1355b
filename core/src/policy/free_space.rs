//! §V-C, free space: push one of the two closest objects toward its free-space point.
//!
//! 1. Find the two objects with closest centres.
//! 2. Find each one's free-space point p.
//! 3. Draw the lines c p.
//! 4. Per object, take the admissible push through c closest in direction to c p, searched
//!    at ±k · 2π / `search_directions`.
//! 5. Of the two, return the push whose object is nearest its free-space point.
//!
//! The push travels the distance to p (within `min_push_travel` and `max_push_length`). A
//! scene of one object pushes that object toward its free-space point.

use super::{Best, Candidate, Context, PlanError, Policy, PushAction};
use crate::clearance::Strictness;
use crate::geometry::{clamp, rotate, unit, V2};

/// Work: `n²/2` distances, 2 free-space searches, at most `2 (search_directions + 1)`
/// candidates and checks.
pub(super) fn plan<const K: usize, const P: usize>(
    ctx: &Context<'_, K, P>,
) -> Result<PushAction, PlanError> {
    let objects: [Option<(usize, Option<usize>)>; 2] = match ctx.closest_pair() {
        Some((i, j)) => [Some((i, Some(j))), Some((j, Some(i)))],
        None => [Some((0, None)), None],
    };
    let mut candidates = 0u16;
    let mut checked = 0u16;
    // (candidate, distance to free-space point, travel to contact)
    let mut chosen: Option<(Candidate, f32, f32)> = None;
    for (object, other) in objects.into_iter().flatten() {
        let (ideal, distance, length) = match ctx.free_space_direction(object) {
            Some((d, dist)) => (
                d,
                dist,
                clamp(dist, ctx.config.min_push_travel, ctx.config.max_push_length),
            ),
            None => {
                // Already on its free-space point: push it away from its neighbour.
                let away = other.and_then(|o| {
                    let fs = ctx.scene.footprints();
                    unit(fs.get(object)?.centre() - fs.get(o)?.centre())
                });
                match away {
                    Some(d) => (d, 0.0, ctx.config.push_length),
                    None => continue,
                }
            }
        };
        let mut search = Best::new(Policy::FreeSpace);
        let step = core::f32::consts::TAU / f32::from(ctx.config.search_directions);
        // Step 4: offsets 0, +1, -1, +2, -2, ... steps, each of the `search_directions`
        // directions once; scores fall with each, so the first admissible is the closest.
        for m in 0..ctx.config.search_directions {
            let k = f32::from(m.div_ceil(2));
            let side = if m % 2 == 1 { 1.0 } else { -1.0 };
            let dir: V2 = rotate(ideal, side * k * step);
            let candidate = ctx.candidate(object, dir, length);
            if search.offer(ctx, candidate, -f32::from(m), Strictness::Full) {
                break;
            }
        }
        candidates = candidates.saturating_add(search.candidates);
        checked = checked.saturating_add(search.checked);
        if let Ok(push) = search.finish() {
            // Step 5: prefer the object nearest its free-space point; the first on ties.
            if chosen.is_none_or(|(_, d, _)| distance < d) {
                let c = Candidate {
                    target: push.target,
                    start: push.start,
                    end: push.end,
                };
                chosen = Some((c, distance, push.travel_to_contact));
            }
        }
    }
    let (c, distance, travel_to_contact) =
        chosen.ok_or(PlanError::NoAdmissiblePush { candidates })?;
    Ok(PushAction {
        policy: Policy::FreeSpace,
        target: c.target,
        start: c.start,
        end: c.end,
        score: distance,
        travel_to_contact,
        candidates,
        checked,
    })
}
