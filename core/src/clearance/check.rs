//! The admissibility test: conditions 1-5 of the module's list, with bounding-circle and
//! extent tests that skip GJKs whose answer could not matter.

use super::distance::{gap, pusher_shape, time_of_impact};
use super::height::{is_obstacle, MIN_FINGER_OVERLAP};
use super::walls::{chain_room, footprint_room, pusher_inside};
use super::{Contact, Inadmissible, Strictness};
use crate::config::{Config, TargetAtWall};
use crate::footprint::Footprint;
use crate::geometry::{norm, perp, pose, unit, xy, LENGTH_EPS, V2};
use crate::scene::Scene;

/// Slack (m) on bounding-circle tests that skip a GJK: wide enough for the rounding of radii
/// and GJK results, so a skipped GJK could not have changed the answer.
const PRUNE_SLACK: f32 = 1.0e-5;

/// Slack (m) on the tests by exact extents that skip a GJK. GJK's answers are within a
/// relative 1.1e-3 and, far from the origin, off by tens of micrometres (a time of impact
/// 55 µm short of its exact 1 cm was seen 1.7 m out): a GJK is skipped only when the
/// extents keep its answer a millimetre clear of mattering.
const EXTENT_SLACK: f32 = 1.0e-3;

/// Checks one push (bin frame, metres) against a scene. Work: one GJK distance and one GJK
/// time of impact per cluster, each at most 100 iterations over `HULL_CAPACITY` vertices.
pub fn check<const K: usize, const P: usize>(
    scene: &Scene<K, P>,
    config: &Config,
    target: usize,
    start: [f32; 3],
    end: [f32; 3],
    strictness: Strictness,
) -> Result<Contact, Inadmissible> {
    let footprints = scene.footprints();
    let goal = footprints.get(target).ok_or(Inadmissible::NoSuchTarget)?;
    let z = start[2];
    if start.iter().chain(&end).any(|v| !v.is_finite()) || start[2] != end[2] {
        return Err(Inadmissible::NotALinearPush);
    }
    if z < config.min_push_height || z > goal.top_height - MIN_FINGER_OVERLAP {
        return Err(Inadmissible::TargetTooLow);
    }
    let (s, e) = (xy(start), xy(end));
    let length = norm(e - s);
    let dir = unit(e - s).ok_or(Inadmissible::NotALinearPush)?;
    let shape = pusher_shape(scene.pusher());
    let margin = config.collision_margin;
    if !pusher_inside(scene.bin(), scene.pusher(), s, dir, margin) {
        return Err(Inadmissible::StartOutsideBin);
    }
    if !pusher_inside(scene.bin(), scene.pusher(), e, dir, margin) {
        return Err(Inadmissible::EndOutsideBin);
    }
    let at_start = pose(s, dir);
    let to_local = at_start.inverse();
    let pusher = scene.pusher();
    // Bounding circles skip the GJKs that cannot matter: a footprint whose circle is farther
    // than the margin from the pusher's, or that the sweep cannot reach by first contact.
    let pusher_radius = 0.5 * norm(V2::new(pusher.width, pusher.thickness));
    let side = perp(dir);
    // The pusher's extent along the push and across it, [min, max] (m).
    let along_pusher = span(s.dot(&dir), 0.5 * pusher.thickness);
    let across_pusher = span(s.dot(&side), 0.5 * pusher.width);
    for (j, f) in footprints.iter().enumerate() {
        let apart = norm(f.centre() - s) - f.radius - pusher_radius - PRUNE_SLACK;
        // A gap is at least the separation of the two shapes' extents along any axis: along
        // the pusher's own two axes this is exact for its rectangle and tighter than circles.
        if is_obstacle(f, z, margin)
            && apart < margin
            && separation(along_pusher, extent(f, dir)) - EXTENT_SLACK < margin
            && separation(across_pusher, extent(f, side)) - EXTENT_SLACK < margin
            && gap(&to_local, &shape, &f.hull) < margin
        {
            return Err(Inadmissible::StartOverlaps { cluster: j });
        }
    }
    // The pusher's local +x is the push direction.
    let forward = V2::new(1.0, 0.0);
    // The target is met where the fingers meet its contact part (its points at or above
    // the push height), not where they pass over a lower part of its footprint; above the
    // height the part was built for, only the whole footprint is known.
    let contact_part;
    let met = if z <= goal.contact_height {
        contact_part = goal.contact.widened();
        &contact_part
    } else {
        &goal.hull
    };
    let contact = time_of_impact(&to_local, &shape, met, forward)
        .filter(|&t| t <= length)
        .ok_or(Inadmissible::MissesTarget)?;
    if length - contact < config.min_push_travel - LENGTH_EPS {
        return Err(Inadmissible::TooShort);
    }
    let past = length - contact;
    if config.target_at_wall == TargetAtWall::Stop
        && past > footprint_room(scene.bin(), goal, dir, margin) + LENGTH_EPS
    {
        return Err(Inadmissible::TargetIntoWall);
    }
    if config.target_at_wall == TargetAtWall::StopChain {
        let (room, stopped_by) = chain_room(scene, target, dir, margin, past);
        if past > room + LENGTH_EPS {
            return Err(if stopped_by == target {
                Inadmissible::TargetIntoWall
            } else {
                Inadmissible::PushesIntoWall {
                    cluster: stopped_by,
                }
            });
        }
    }
    if strictness == Strictness::Full {
        for (j, f) in footprints.iter().enumerate() {
            if j == target || !is_obstacle(f, z, margin) {
                continue;
            }
            let rel = f.centre() - s;
            let across = (rel.x * dir.y - rel.y * dir.x).abs() - f.radius - PRUNE_SLACK;
            let ahead = rel.dot(&dir) - f.radius - 0.5 * pusher.thickness - PRUNE_SLACK;
            if across > 0.5 * pusher.width || ahead > contact {
                // Outside the swept band, or met only after the target.
                continue;
            }
            // The same two tests on the exact extents across and along the push.
            if separation(across_pusher, extent(f, side)) > EXTENT_SLACK
                || extent(f, dir)[0] - along_pusher[1] - EXTENT_SLACK > contact
            {
                continue;
            }
            if let Some(t) = time_of_impact(&to_local, &shape, &f.hull, forward) {
                if t <= contact {
                    return Err(Inadmissible::FirstContact { cluster: j });
                }
            }
        }
    }
    Ok(Contact {
        travel_to_contact: contact,
        travel_past_contact: length - contact,
    })
}

/// `[centre - half, centre + half]`.
fn span(centre: f32, half: f32) -> [f32; 2] {
    [centre - half, centre + half]
}

/// The footprint's extent `[min, max]` along unit `axis` (m).
fn extent(f: &Footprint, axis: V2) -> [f32; 2] {
    [-f.hull.support(-axis), f.hull.support(axis)]
}

/// How far apart two extents on one axis are (m); negative when they overlap. Two convex
/// shapes are at least this far apart.
fn separation(a: [f32; 2], b: [f32; 2]) -> f32 {
    (b[0] - a[1]).max(a[0] - b[1])
}
