//! The admissibility test: conditions 1-5 of the module's list, each on the exact geometry of
//! the pusher's rectangle (`pusher.rs`), with bounding-circle tests that skip footprints whose
//! answer could not matter.

use super::height::{is_obstacle, MIN_FINGER_OVERLAP};
use super::pusher::Frame;
use super::walls::{chain_room, footprint_room, pusher_inside};
use super::{Contact, Inadmissible, Strictness};
use crate::config::{Config, TargetAtWall};
use crate::geometry::{norm, unit, xy, LENGTH_EPS, V2};
use crate::scene::Scene;

/// Slack (m) on bounding-circle tests that skip an exact test: wide enough for the rounding
/// of radii and centres, so a skipped test could not have changed the answer.
const PRUNE_SLACK: f32 = 1.0e-5;

/// Checks one push (bin frame, metres) against a scene. Work: per footprint the bounding
/// circle, and where it could matter one pass along the push and, near the pusher, two more
/// over the hull's vertices; one band-clipped pass for the target's contact and one per
/// obstacle in the swept band up to it.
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
    let margin = config.collision_margin;
    if !pusher_inside(scene.bin(), scene.pusher(), s, dir, margin) {
        return Err(Inadmissible::StartOutsideBin);
    }
    if !pusher_inside(scene.bin(), scene.pusher(), e, dir, margin) {
        return Err(Inadmissible::EndOutsideBin);
    }
    let pusher = scene.pusher();
    let frame = Frame::new(pusher, s, dir);
    // Bounding circles skip the exact tests that cannot matter: a footprint whose circle is
    // farther than the margin from the pusher's, or that the sweep cannot reach by first
    // contact.
    let pusher_radius = 0.5 * norm(V2::new(pusher.width, pusher.thickness));
    for (j, f) in footprints.iter().enumerate() {
        // The circles are apart by `margin` when the centres are `reach` apart (squared: no
        // root per footprint; `PRUNE_SLACK` spares the rounding).
        let reach = margin + f.radius + pusher_radius + PRUNE_SLACK;
        let rel = f.centre() - s;
        let near = rel.x * rel.x + rel.y * rel.y < reach * reach;
        if is_obstacle(f, z, margin) && near && frame.within(&f.hull, margin) {
            return Err(Inadmissible::StartOverlaps { cluster: j });
        }
    }
    // The target is met where the fingers meet its contact part (its points at or above
    // the push height), not where they pass over a lower part of its footprint; above the
    // height the part was built for, only the whole footprint is known.
    let met = if z <= goal.contact_height {
        frame.sweep(&goal.contact)
    } else {
        frame.sweep(&goal.hull)
    };
    let contact = met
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
            if frame.sweep(&f.hull).is_some_and(|t| t <= contact) {
                return Err(Inadmissible::FirstContact { cluster: j });
            }
        }
    }
    Ok(Contact {
        travel_to_contact: contact,
        travel_past_contact: length - contact,
    })
}
