//! What an object left moving is and how it moves: its shape, convex pieces, mass and
//! contacts, and its speeds and displacement over one more rest window.

use crate::objects::ObjectShape;
use crate::state::HeapState;
use crate::world::{SimParams, Touched, World};

/// Names a touched body (`#3`, `wall x max`).
pub fn touched_name(t: &Touched) -> String {
    match t {
        Touched::Object(i) => format!("#{i}"),
        Touched::Bin(p) => p.name().to_string(),
    }
}

/// One line per object of `ids`: its shape, convex pieces and contacts, and its largest
/// speeds, its centre's displacement and its rotation over `still_window_steps` more steps,
/// stepped on from `state` in a fresh world (so without the contacts' warm start). No lines
/// when the world cannot be built.
pub fn diagnose(
    state: &HeapState,
    shapes: &[ObjectShape],
    ids: &[u32],
    sim: SimParams,
) -> Vec<String> {
    let Ok(mut world) = World::from_state(state, shapes, sim) else {
        return Vec::new();
    };
    let start = world.object_states();
    let mut peak: Vec<(f32, f32)> = vec![(0.0, 0.0); start.len()];
    let mut touches = vec![String::new(); start.len()];
    for step in 0..sim.still_window_steps.max(1) {
        world.step();
        for (k, (o, _)) in world.object_states().iter().enumerate() {
            let norm = |v: [f32; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            peak[k].0 = peak[k].0.max(norm(o.linvel));
            peak[k].1 = peak[k].1.max(norm(o.angvel));
            if step == 0 {
                let t = world.object_touching(o.id, 0.0).unwrap_or_default();
                touches[k] = t.iter().map(touched_name).collect::<Vec<_>>().join(",");
            }
        }
    }
    let end = world.object_states();
    let mut lines = Vec::new();
    for (k, ((o0, a0), (o1, _))) in start.iter().zip(&end).enumerate() {
        if !ids.contains(&o0.id) {
            continue;
        }
        let d: f32 = (0..3)
            .map(|i| (o1.translation[i] - o0.translation[i]).powi(2))
            .sum::<f32>()
            .sqrt();
        let q0 = o0.rotation;
        let q1 = o1.rotation;
        let dot: f32 = (0..4).map(|i| q0[i] * q1[i]).sum::<f32>().abs().min(1.0);
        let turn = 2.0 * dot.acos().to_degrees();
        lines.push(format!(
            "  #{} {}: {:.1} g, {} pieces, lowest {:.1} mm, touches [{}]; over {} steps peak \
             {:.1} mm/s {:.2} rad/s, centre moved {:.2} mm, turned {:.2} deg",
            o0.id,
            o0.shape.label(),
            world.mass_properties(o0.id).map_or(0.0, |(m, _)| m * 1e3),
            shapes.get(k).map_or(0, |s| s.parts.len()),
            a0.mins.z * 1e3,
            touches[k],
            sim.still_window_steps,
            peak[k].0 * 1e3,
            peak[k].1,
            d * 1e3,
            turn
        ));
    }
    lines
}
