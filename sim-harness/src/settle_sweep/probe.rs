//! What the contacts' softness trades, on hand-built scenes: how far a 5 g tile under a 100 g
//! cube rests inside the floor (settled, and after the cube is pushed into the wall it stands
//! 1.1 cm from), whether a 4 cm box pushed into a wall at 1 cm height stops upright at the wall
//! and whether pushes 6 cm into a wall at 0.5, 1 and 3 cm stall without tipping or sinking it,
//! and how many drops of the bundled cylinder alone (seeds 0-5) and procedural 8-object heaps
//! of boxes and cylinders (seeds 0-9) settle before the cap.

use parry3d::math::Vector;

use super::sweep::settled_heaps;
use crate::error::SimError;
use crate::heap::{kept_shapes, HeapParams, ObjectSet, SINK_TOLERANCE};
use crate::objects::{Library, ObjectShape, ShapeSpec};
use crate::push::{execute_push, PushParams, Segment};
use crate::state::{BinSpec, HeapState, ObjectState};
use crate::world::{SimParams, World};

/// A settled box of half extents `half` and density `density` at (x, 0.2) in the default bin,
/// optionally on a 5 g tile (4 x 4 x 0.4 cm) that is then object 0.
fn box_at(
    lib: &Library,
    x: f32,
    half: f32,
    density: f32,
    on_tile: bool,
    sim: SimParams,
) -> Result<(HeapState, Vec<ObjectShape>), SimError> {
    let mut state = HeapState::new(BinSpec::default(), 1);
    let mut shapes = Vec::new();
    let mut z = 0.0;
    if on_tile {
        let tile = ShapeSpec::Cuboid {
            half_extents: [0.02, 0.02, 0.002],
        };
        shapes.push(lib.build(&tile)?);
        state.objects.push(ObjectState::placed(
            0,
            tile,
            800.0,
            0.5,
            [x, 0.2, 0.0021],
            [0.0, 0.0, 0.0, 1.0],
        ));
        z = 0.0042;
    }
    let cube = ShapeSpec::Cuboid {
        half_extents: [half; 3],
    };
    shapes.push(lib.build(&cube)?);
    let id = u32::from(on_tile);
    state.objects.push(ObjectState::placed(
        id,
        cube,
        density,
        0.5,
        [x, 0.2, z + half + 0.001],
        [0.0, 0.0, 0.0, 1.0],
    ));
    let mut w = World::from_state(&state, &shapes, sim)?;
    if !w.settle().at_rest {
        return Err(SimError::InvalidParameter(format!(
            "a lone {:.0} mm box does not settle with {sim:?}",
            2e3 * half
        )));
    }
    Ok((w.state(), shapes))
}

/// The box's tilt from upright, degrees (the angle of its local z axis from the vertical).
fn tilt_deg(o: &ObjectState) -> f32 {
    let up = o.pose().rotation * Vector::z();
    up.z.clamp(-1.0, 1.0).acos().to_degrees()
}

/// Runs the probes of the module doc with `params` (their physics in `params.sim`), one
/// `line` per probe; with `diagnosing`, each object of a heap left moving gets a line too.
pub fn contacts_probe(
    lib: &Library,
    params: &PushParams,
    diagnosing: bool,
    line: &mut dyn FnMut(&str),
) -> Result<(), SimError> {
    let bin = BinSpec::default();
    let pusher = budge::Pusher::default();
    let sim = params.sim;
    let lowest = |state: &HeapState, shapes: &[ObjectShape]| -> Result<f32, SimError> {
        let w = World::from_state(state, shapes, sim)?;
        Ok(w.object_states()[0].1.mins.z)
    };
    line(&format!(
        "contacts {} Hz, damping ratio {}, floor stiffening <= {}, dt {:.5} s, \
         {} substeps of {} PGS passes, back-off on stall {}",
        sim.contact_frequency,
        sim.contact_damping_ratio,
        sim.floor_max_stiffening,
        sim.dt,
        sim.solver_iterations,
        sim.pgs_iterations,
        params.back_off_on_stall
    ));
    // A 5 g tile under a 100 g cube 1.1 cm from the wall, the cube pushed 6 cm into it.
    let x = bin.max[0] - 0.011 - 0.025;
    let (state, shapes) = box_at(lib, x, 0.025, 800.0, true, sim)?;
    let settled = lowest(&state, &shapes)?;
    let back = x - 0.025 - 0.5 * pusher.thickness;
    let seg = Segment {
        start: [back - 0.02, 0.2, 0.02],
        end: [back + 0.06, 0.2, 0.02],
    };
    let out = execute_push(&state, &shapes, seg, &pusher, params)?;
    let kept = kept_shapes(&state, &shapes, &out.state);
    let pushed = if out.state.objects.iter().any(|o| o.id == 0) {
        format!("{:.2} mm", lowest(&out.state, &kept)? * 1e3)
    } else {
        "LOST".into()
    };
    let tile = &state.objects[0];
    line(&format!(
        "  tile under cube: centre {:.2} mm (2 mm resting on the floor), tilt {:.2} deg, lowest point {:.2} mm settled, {pushed} after the push{} (sunk below {:.0} mm)",
        tile.translation[2] * 1e3,
        tilt_deg(tile),
        settled * 1e3,
        if out.stalled_at.is_some() { " (stalled)" } else { " (NOT stalled)" },
        -SINK_TOLERANCE * 1e3
    ));
    // A 4 cm box pushed into a wall at 1 cm, to 1 mm past where it would meet the wall.
    let (state, shapes) = box_at(lib, 0.35, 0.02, 500.0, false, sim)?;
    let end = bin.max[0] - 0.04 - 0.5 * pusher.thickness + 0.001;
    let seg = Segment {
        start: [0.25, 0.2, 0.01],
        end: [end, 0.2, 0.01],
    };
    let out = execute_push(&state, &shapes, seg, &pusher, params)?;
    line(&match out.state.objects.first() {
        Some(o) => format!(
            "  box into a wall at 1 cm: front {:+.2} mm from the wall, tilt {:.1} deg, {}",
            (o.translation[0] + 0.02 - bin.max[0]) * 1e3,
            tilt_deg(o),
            out.report
        ),
        None => format!("  box into a wall at 1 cm: LOST, {}", out.report),
    });
    // Pushes planned 6 cm into a wall the box stands 1.1 cm from.
    let (state, shapes) = box_at(lib, bin.max[0] - 0.011 - 0.02, 0.02, 500.0, false, sim)?;
    let back = state.objects[0].translation[0] - 0.02 - 0.5 * pusher.thickness;
    for z in [0.005, 0.01, 0.03] {
        let seg = Segment {
            start: [back - 0.02, 0.2, z],
            end: [back + 0.06, 0.2, z],
        };
        let out = execute_push(&state, &shapes, seg, &pusher, params)?;
        line(&match out.state.objects.first() {
            Some(o) => format!(
                "  box 6 cm into a wall at {:.1} cm: {}, front {:+.2} mm, tilt {:.1} deg, centre height {:.2} mm",
                z * 1e2,
                if out.stalled_at.is_some() { "stalled" } else { "NOT stalled" },
                (o.translation[0] + 0.02 - bin.max[0]) * 1e3,
                tilt_deg(o),
                o.translation[2] * 1e3
            ),
            None => format!("  box 6 cm into a wall at {:.1} cm: LOST", z * 1e2),
        });
    }
    let cylinder = HeapParams {
        count: Some(1),
        objects: ObjectSet::Named(vec!["named/cylinder".into()]),
        drop_height: 0.05,
        sim,
        ..HeapParams::default()
    };
    let settled = settled_heaps(lib, &cylinder, 6, "cylinder", diagnosing, line)?;
    line(&format!(
        "  the bundled cylinder dropped alone: {settled} of 6 settled"
    ));
    let procedural = HeapParams {
        count: Some(8),
        objects: ObjectSet::Procedural,
        sim,
        ..HeapParams::default()
    };
    let settled = settled_heaps(lib, &procedural, 10, "procedural heap", diagnosing, line)?;
    line(&format!(
        "  procedural 8-object heaps: {settled} of 10 settled"
    ));
    Ok(())
}
