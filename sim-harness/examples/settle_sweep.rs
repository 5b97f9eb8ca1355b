//! Settling on a mesh set: fresh heaps (drop and settle), then every policy's push on each
//! heap (push and settle), counted; or single meshes dropped alone on the bare floor.
//!
//! ```sh
//! cargo run --release -p budge-sim --example settle_sweep -- heaps [--assets DIR] [--heaps N] [--objects K]
//! cargo run --release -p budge-sim --example settle_sweep -- drops [--assets DIR] [--drops N]
//! ```
//! `--still-tolerance M`, `--still-angle DEGREES` and `--still-window STEPS` change the still-window rest rule
//! (`--still-window 0` turns it off); `--contact-hz HZ` the contacts' natural frequency.
//! Prints one line per unsettled heap or push and a summary with the process CPU seconds.
//! `--diagnose` also prints, for each object named as still moving, what it is (mesh, convex
//! pieces), what it touches, and its speeds and displacement over one more rest window
//! stepped on from the state at the cap (a fresh world, so without the contacts' warm start).

use std::path::PathBuf;

use budge_sim::episode::{run_policies, PolicyResult};
use budge_sim::heap::{sample_heap, HeapParams, ObjectSet};
use budge_sim::objects::{Library, ObjectShape};
use budge_sim::push::PushParams;
use budge_sim::state::HeapState;
use budge_sim::world::{SimParams, World};

fn cpu_seconds() -> f64 {
    // utime + stime of this process, from /proc (Linux), in clock ticks of 1/100 s.
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}

/// One line per object of `ids`: its shape, convex pieces and contacts, and its largest
/// speeds, its centre's displacement and its rotation over `still_window_steps` more steps.
fn diagnose(state: &HeapState, shapes: &[ObjectShape], ids: &[u32], sim: SimParams) {
    let Ok(mut world) = World::from_state(state, shapes, sim) else {
        return;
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
                touches[k] = t
                    .iter()
                    .map(|t| match t {
                        budge_sim::world::Touched::Object(i) => format!("#{i}"),
                        budge_sim::world::Touched::Bin(p) => p.name().to_string(),
                    })
                    .collect::<Vec<_>>()
                    .join(",");
            }
        }
    }
    let end = world.object_states();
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
        println!(
            "  #{} {}: {} pieces, lowest {:.1} mm, touches [{}]; over {} steps peak {:.1} mm/s \
             {:.2} rad/s, centre moved {:.2} mm, turned {:.2} deg",
            o0.id,
            o0.shape.label(),
            shapes.get(k).map_or(0, |s| s.parts.len()),
            a0.mins.z * 1e3,
            touches[k],
            sim.still_window_steps,
            peak[k].0 * 1e3,
            peak[k].1,
            d * 1e3,
            turn
        );
    }
}

fn main() -> Result<(), Box<dyn core::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let mut sim = SimParams::default();
    let diagnosing = args.iter().any(|a| a == "--diagnose");
    if let Some(t) = value("--still-tolerance") {
        sim.still_tolerance = t.parse()?;
    }
    if let Some(hz) = value("--contact-hz") {
        sim.contact_frequency = hz.parse()?;
    }
    if let Some(deg) = value("--still-angle") {
        sim.still_angle = deg.parse::<f32>()?.to_radians();
    }
    if let Some(w) = value("--still-window") {
        sim.still_window_steps = w.parse()?;
    }
    let lib = match value("--assets") {
        Some(p) => Library::open(&PathBuf::from(p))?,
        None => Library::bundled()?,
    };
    match args.first().map(String::as_str) {
        Some("drops") => {
            let drops: u64 = value("--drops").map_or(Ok(3), |v| v.parse())?;
            let (mut total, mut unsettled, mut stilled) = (0, 0, 0);
            for name in lib.names() {
                for seed in 0..drops {
                    let p = HeapParams {
                        count: Some(1),
                        objects: ObjectSet::Named(vec![name.clone()]),
                        drop_height: 0.05,
                        sim,
                        ..HeapParams::default()
                    };
                    let h = sample_heap(&lib, &p, seed)?;
                    total += 1;
                    if !h.report.stilled.is_empty() {
                        stilled += 1;
                        println!("{name} seed {seed}: {}", h.report);
                    }
                    if !h.report.settled {
                        unsettled += 1;
                        println!("{name} seed {seed}: {}", h.report);
                    }
                }
            }
            println!(
                "drops: {} settled of {total} ({stilled} by the still window); {:.1} s CPU",
                total - unsettled,
                cpu_seconds()
            );
        }
        Some("heaps") => {
            let heaps: u64 = value("--heaps").map_or(Ok(100), |v| v.parse())?;
            let objects: usize = value("--objects").map_or(Ok(10), |v| v.parse())?;
            let (mut heaps_settled, mut heaps_stilled, mut lost_at_drop) = (0, 0, 0);
            let (mut pushes, mut pushes_settled, mut lost_in_push, mut crossed) = (0, 0, 0, 0);
            let (mut stalled, mut no_push) = (0, 0);
            for seed in 0..heaps {
                let p = HeapParams {
                    count: Some(objects),
                    sim,
                    ..HeapParams::default()
                };
                let h = sample_heap(&lib, &p, seed)?;
                lost_at_drop += h.report.escaped.len() + h.report.sunk.len();
                if !h.report.escaped.is_empty() || !h.report.sunk.is_empty() {
                    println!("heap {seed}: LOST at the drop {}", h.report);
                }
                if h.report.settled {
                    heaps_settled += 1;
                } else {
                    println!("heap {seed}: {}", h.report);
                    if diagnosing {
                        diagnose(&h.state, &h.shapes, &h.report.moving, sim);
                    }
                }
                if !h.report.stilled.is_empty() {
                    heaps_stilled += 1;
                }
                let runs = run_policies(
                    &h.state,
                    &h.shapes,
                    &budge::Policy::ALL,
                    seed,
                    &budge::Config::default(),
                    &PushParams::default(),
                )?;
                for (policy, r) in runs {
                    let PolicyResult::Pushed(run) = r else {
                        no_push += 1;
                        continue;
                    };
                    pushes += 1;
                    let rep = &run.outcome.report;
                    lost_in_push += rep.escaped.len() + rep.sunk.len();
                    if run.outcome.pusher_crossed_wall {
                        crossed += 1;
                    }
                    if run.outcome.stalled_at.is_some() {
                        stalled += 1;
                    }
                    if rep.settled {
                        pushes_settled += 1;
                    } else {
                        println!("heap {seed} {}: {rep}", policy.name());
                        if diagnosing {
                            let shapes = budge_sim::heap::kept_shapes(
                                &h.state,
                                &h.shapes,
                                &run.outcome.state,
                            );
                            diagnose(&run.outcome.state, &shapes, &rep.moving, sim);
                        }
                    }
                    if !rep.escaped.is_empty() || !rep.sunk.is_empty() {
                        println!("heap {seed} {}: LOST {rep}", policy.name());
                    }
                }
            }
            println!(
                "heaps: {heaps_settled} of {heaps} settled ({heaps_stilled} with objects at rest \
                 in place), {lost_at_drop} objects lost at the drop; pushes: {pushes_settled} of \
                 {pushes} settled, {lost_in_push} objects lost, {stalled} stalled, {crossed} \
                 crossed a wall, {no_push} policies found no push; {:.1} s CPU",
                cpu_seconds()
            );
        }
        _ => return Err("usage: settle_sweep heaps|drops [--assets DIR] ...".into()),
    }
    Ok(())
}
