//! One closed-loop bin-clearing episode from a settled 10-object heap, per decision rule: the
//! issue's figures are ≤ 4 s wall for the threshold rule and ≤ 5× that for Ψ, on the 2-core
//! machine. The heaps are the first heaps of the paper-scale episodes run with 10 objects
//! (run seed 0), dropped once outside the timing; each iteration runs the whole episode
//! (oracle calls, grasps, pushes, settling) until the bin is empty or a stop rule fires.
//!
//! Before timing, each arm's episode is run once per heap to print its actions and picks, so
//! the timed work is visible. The episode itself runs on one thread (the oracle's trials and
//! the simulation are sequential inside an episode; runs parallelise over heaps).

use criterion::{criterion_group, criterion_main, Criterion};

use budge_sim::episodes::{
    run_episode, Arm, EpisodeConfig, EpisodeSettings, Rule, DEFAULT_ACTION_SECONDS,
    DEFAULT_MAX_FAILURES, DEFAULT_THRESHOLD,
};
use budge_sim::heap::{sample_heap, Heap, HeapParams};
use budge_sim::journal::Shard;
use budge_sim::objects::Library;
use budge_sim::study::heap_seed;
use budge_sim::study::rollout::Perception;

/// The policy every pushing arm uses here: cluster diffusion, the paper's best on ΔQ*.
const POLICY: &str = "cluster_diffusion";
/// Heaps per arm (heap indices 0..HEAPS of run seed 0).
const HEAPS: usize = 2;

fn config(arms: Vec<Arm>) -> EpisodeConfig {
    let settings = EpisodeSettings {
        seed: 0,
        heaps: HEAPS,
        objects: "library".into(),
        count: Some(10),
        arms,
        threshold: DEFAULT_THRESHOLD,
        max_actions: None,
        max_failures: DEFAULT_MAX_FAILURES,
        perception: Perception::Truth,
        grasp_seconds: DEFAULT_ACTION_SECONDS,
        push_seconds: DEFAULT_ACTION_SECONDS,
    };
    EpisodeConfig::new(settings, HeapParams::default(), Shard::WHOLE)
}

fn bench(c: &mut Criterion) {
    let lib = Library::bundled().expect("bundled meshes");
    let arms = [
        Arm::grasp_only(),
        Arm {
            rule: Rule::Threshold,
            policy: Some(POLICY.into()),
        },
        Arm {
            rule: Rule::Psi,
            policy: Some(POLICY.into()),
        },
        Arm {
            rule: Rule::PsiCore,
            policy: Some(POLICY.into()),
        },
    ];
    let config = config(arms.to_vec());
    config.check().expect("bench settings");
    let heaps: Vec<(u64, Heap)> = (0..HEAPS)
        .map(|i| {
            let seed = heap_seed(0, i);
            (seed, sample_heap(&lib, &config.heap, seed).expect("heap"))
        })
        .collect();
    let mut group = c.benchmark_group("episode");
    group.sample_size(10);
    for arm in &arms {
        for (seed, heap) in &heaps {
            let run = || {
                run_episode(heap.state.clone(), heap.shapes.clone(), arm, &config, *seed)
                    .expect("episode")
            };
            let e = run();
            println!(
                "episode/{}/heap {seed:#x}: {} objects, {} actions ({} pushes), {} picked, stop {:?}",
                arm.label(),
                e.objects,
                e.steps.len(),
                e.pushes(),
                e.picks(),
                e.stop
            );
            let id = match &arm.policy {
                Some(p) => format!("{}/{p}/{seed:x}", arm.rule.name()),
                None => format!("{}/{seed:x}", arm.rule.name()),
            };
            group.bench_function(id, |b| b.iter(run));
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
