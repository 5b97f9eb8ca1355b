//! Settling on a mesh set: fresh heaps (drop and settle), then every policy's push on each
//! heap (push and settle), counted; or single meshes dropped alone on the bare floor.
//!
//! ```sh
//! cargo run --release -p budge-sim --example settle_sweep -- heaps [--assets DIR] [--heaps N] [--objects K]
//! cargo run --release -p budge-sim --example settle_sweep -- drops [--assets DIR] [--drops N]
//! ```
//! `--still-tolerance M` and `--still-window STEPS` change the still-window rest rule
//! (`--still-window 0` turns it off).
//! Prints one line per unsettled heap or push and a summary with the process CPU seconds.

use std::path::PathBuf;

use budge_sim::episode::{run_policies, PolicyResult};
use budge_sim::heap::{sample_heap, HeapParams, ObjectSet};
use budge_sim::objects::Library;
use budge_sim::push::PushParams;

fn cpu_seconds() -> f64 {
    // utime + stime of this process, from /proc (Linux), in clock ticks of 1/100 s.
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}

fn main() -> Result<(), Box<dyn core::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let mut sim = budge_sim::world::SimParams::default();
    if let Some(t) = value("--still-tolerance") {
        sim.still_tolerance = t.parse()?;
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
                if h.report.settled {
                    heaps_settled += 1;
                } else {
                    println!("heap {seed}: {}", h.report);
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
