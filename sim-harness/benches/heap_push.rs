//! Drop-and-settle plus one push and settle again, for heaps of 5 and 10 objects of 4-8 cm
//! (the benchmark against pybullet 3.2.7: ~0.09 s per 5-object heap and ~0.25 s per
//! 10-object heap on this machine, dt 1/240, 50 solver iterations, one thread).
//!
//! Each iteration is a new heap (seed += 1). Before timing, 20 heaps per size are run once to
//! report the time step, iterations, any escaped, sunk or unsettled objects, and the process
//! CPU time per heap (from /proc/self/stat): the 2-core machine is shared, so wall time is
//! inflated whenever the load average exceeds the core count.

use criterion::{criterion_group, criterion_main, Criterion};

use budge_sim::heap::{sample_heap, HeapParams};
use budge_sim::objects::Library;
use budge_sim::push::{execute_push, PushParams, Segment};
use budge_sim::world::SimParams;

/// One heap: sample, drop, settle, push through object 0 along +x, settle.
fn heap_and_push(lib: &Library, n: usize, seed: u64) -> (usize, usize) {
    let params = HeapParams {
        count: Some(n),
        ..HeapParams::default()
    };
    let heap = sample_heap(lib, &params, seed).expect("heap");
    let mut lost = heap.report.escaped.len() + heap.report.sunk.len();
    let mut moving = heap.report.moving.len();
    if let Some(o) = heap.state.objects.first() {
        let [x, y, _] = o.translation;
        let seg = Segment {
            start: [x - 0.08, y, 0.01],
            end: [x + 0.08, y, 0.01],
        };
        let out = execute_push(
            &heap.state,
            &heap.shapes,
            seg,
            &budge::Pusher::default(),
            &PushParams::default(),
        )
        .expect("push");
        lost += out.report.escaped.len() + out.report.sunk.len();
        moving += out.report.moving.len();
    }
    (lost, moving)
}

/// User + system CPU time of this process, seconds (Linux /proc; None elsewhere).
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name (which may hold spaces) start after the last ')'.
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0) // USER_HZ is 100 on Linux
}

fn bench(c: &mut Criterion) {
    let lib = Library::bundled().expect("assets");
    let sim = SimParams::default();
    for n in [5usize, 10] {
        let (mut lost, mut moving) = (0, 0);
        let cpu0 = cpu_seconds();
        let mut walls = Vec::new();
        for seed in 0..20 {
            let t = std::time::Instant::now();
            let (l, m) = heap_and_push(&lib, n, 1000 + seed);
            walls.push(t.elapsed().as_secs_f64());
            lost += l;
            moving += m;
        }
        walls.sort_by(f64::total_cmp);
        let cpu = match (cpu0, cpu_seconds()) {
            (Some(a), Some(b)) => format!("{:.3} s", (b - a) / 20.0),
            _ => "n/a".into(),
        };
        println!(
            "heap_push/{n}: dt = 1/{:.0} s, {} solver iterations, Coulomb friction, sleep after \
             {} s at rest; over 20 \
             heaps: {lost} objects escaped or sank, {moving} still moving at the step cap; \
             median wall {:.3} s, mean CPU {cpu} per heap",
            1.0 / sim.dt,
            sim.solver_iterations,
            sim.sleep_time,
            walls[10]
        );
    }
    let mut g = c.benchmark_group("heap_push");
    g.sample_size(20);
    for n in [5usize, 10] {
        let mut seed = 0u64;
        g.bench_function(format!("{n}_objects"), |b| {
            b.iter(|| {
                seed += 1;
                heap_and_push(&lib, n, seed)
            });
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
