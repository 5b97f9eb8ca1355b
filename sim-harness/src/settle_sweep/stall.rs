//! Where a stalled push stopped and why: while lowering, what lay in the box the pusher still
//! had to sweep down to the push height (an object there stops a robot's guarded move as
//! well); while pushing, whether an object the pusher touched ends against a wall.

use parry3d::math::{Isometry, Vector};
use parry3d::shape::Cuboid;

use super::diagnose::touched_name;
use crate::episode::PolicyRun;
use crate::heap::kept_shapes;
use crate::objects::ObjectShape;
use crate::push::Phase;
use crate::state::HeapState;
use crate::world::{BinPart, SimParams, Touched, World};

/// One line on where `run`'s push (on the heap `state` with `shapes`) stalled and why, with
/// what the pusher touched; `None` for a push that ran to its end. A stall while lowering with
/// nothing in the pusher's way is marked `ARTEFACT?`.
pub fn stall_line(
    state: &HeapState,
    shapes: &[ObjectShape],
    run: &PolicyRun,
    sim: SimParams,
) -> Option<String> {
    let stop = run.outcome.stalled_at?;
    let out = &run.outcome;
    let [sx, sy, z] = run.push.start;
    let [ex, ey, _] = run.push.end;
    let length = ((ex - sx).powi(2) + (ey - sy).powi(2)).sqrt();
    let touched: Vec<String> = out
        .contacts
        .iter()
        .map(|c| {
            format!(
                "{}{}",
                touched_name(&c.body),
                match c.phase {
                    Phase::Lowering => " (lowering)",
                    Phase::Pushing => "",
                    Phase::Raising => " (raising)",
                }
            )
        })
        .collect();
    let pusher = budge::Pusher::default();
    if stop[2] > z + 1e-6 {
        // The box the fingertips still had to sweep: from the push height up to where they stopped.
        let above = stop[2] - z;
        let yaw = (ey - sy).atan2(ex - sx);
        let half = Vector::new(0.5 * pusher.thickness, 0.5 * pusher.width, 0.5 * above);
        let pose = Isometry::new(
            Vector::new(sx, sy, z + 0.5 * above),
            Vector::new(0.0, 0.0, yaw),
        );
        let in_way: Vec<String> = state
            .objects
            .iter()
            .zip(shapes)
            .filter(|(o, s)| {
                parry3d::query::intersection_test(
                    &pose,
                    &Cuboid::new(half),
                    &o.pose(),
                    s.shape.as_ref(),
                )
                .unwrap_or(false)
            })
            .map(|(o, _)| format!("#{}", o.id))
            .collect();
        return Some(format!(
            "lowering, {:.1} mm above the push height; touched [{}]; in the way before the push [{}]{}",
            above * 1e3,
            touched.join(", "),
            in_way.join(", "),
            if in_way.is_empty() { " ARTEFACT?" } else { "" }
        ));
    }
    let travel = ((stop[0] - sx).powi(2) + (stop[1] - sy).powi(2)).sqrt();
    let kept = kept_shapes(state, shapes, &out.state);
    let at_wall = World::from_state(&out.state, &kept, sim)
        .ok()
        .is_some_and(|w| {
            out.contacts.iter().any(|c| {
                let Touched::Object(id) = c.body else {
                    return false;
                };
                w.object_touching(id, 0.0)
                    .unwrap_or_default()
                    .iter()
                    .any(|t| matches!(t, Touched::Bin(p) if *p != BinPart::Floor))
            })
        });
    Some(format!(
        "pushing, {:.1} of {:.1} cm along; touched [{}]; {}",
        travel * 1e2,
        length * 1e2,
        touched.join(", "),
        if at_wall {
            "a touched object ends against a wall"
        } else {
            "no touched object against a wall (wedged in the heap)"
        }
    ))
}
