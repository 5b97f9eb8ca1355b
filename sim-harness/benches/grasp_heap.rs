//! Grasp quality of a 10-object heap with the default oracle: 100 grasps per object per
//! gripper, 25 perturbed trials each under Dex-Net's noise, collisions checked in every trial
//! (target: at most 0.5 s on a 2-core machine), for boxes and cylinders and for a settled heap
//! of the bundled meshes.
//!
//! `cargo bench -p budge-sim --bench grasp_heap`

use budge_sim::geometry::grasp_objects;
use budge_sim::grasp::shapes::{cuboid, cylinder};
use budge_sim::grasp::{evaluate, BinBox, GraspConfig, GraspObject, GraspScene};
use budge_sim::heap::{build_shapes, sample_heap, HeapParams};
use budge_sim::objects::Library;
use core::hint::black_box;
use criterion::{criterion_group, criterion_main, Criterion};

/// Ten boxes and cylinders of 4–8 cm on the floor of a 0.5 × 0.4 m bin, some touching
/// each other or a wall, as a settled heap would leave them.
fn heap() -> GraspScene {
    let d = 1000.0;
    let objects: Vec<GraspObject> = vec![
        cuboid(0, [0.02, 0.02, 0.02], [0.02, 0.02, 0.02], 0.0, d),
        cuboid(1, [0.06, 0.02, 0.02], [0.02, 0.02, 0.02], 0.0, d),
        cuboid(2, [0.25, 0.2, 0.015], [0.04, 0.025, 0.015], 0.5, d),
        cylinder(3, [0.15, 0.3, 0.02], 0.02, 0.035, [1.0, 0.2, 0.0], 48, d),
        cylinder(4, [0.38, 0.1, 0.04], 0.025, 0.04, [0.0, 0.0, 1.0], 48, d),
        cuboid(5, [0.44, 0.34, 0.025], [0.03, 0.03, 0.025], 0.2, d),
        cuboid(6, [0.1, 0.15, 0.02], [0.03, 0.02, 0.02], -0.3, d),
        cylinder(7, [0.33, 0.25, 0.018], 0.018, 0.03, [0.3, 1.0, 0.0], 48, d),
        cuboid(8, [0.2, 0.08, 0.03], [0.025, 0.02, 0.03], 1.0, d),
        cuboid(9, [0.47, 0.2, 0.02], [0.02, 0.035, 0.02], 0.0, d),
    ];
    let bin = BinBox {
        min: [0.0, 0.0],
        max: [0.5, 0.4],
        wall_height: 0.12,
    };
    GraspScene::new(&objects, bin).expect("benchmark heap is valid")
}

/// A settled 10-object heap of the bundled meshes (seed 3), as `budge-sim heap` makes it.
fn mesh_heap() -> GraspScene {
    let lib = Library::bundled().expect("bundled meshes");
    let params = HeapParams {
        count: Some(10),
        ..HeapParams::default()
    };
    let heap = sample_heap(&lib, &params, 3).expect("heap");
    let shapes = build_shapes(&lib, &heap.state).expect("shapes");
    let objects = grasp_objects(&heap.state, &shapes).expect("geometry");
    GraspScene::new(&objects, budge_sim::geometry::grasp_bin(&heap.state.bin)).expect("valid heap")
}

fn report(name: &str, scene: &GraspScene, cfg: &GraspConfig) {
    let q = evaluate(scene, cfg, 1).expect("valid");
    let kept: usize = q
        .objects
        .iter()
        .map(|o| o.parallel_jaw.kept + o.suction.kept)
        .sum();
    let sampled: usize = q
        .objects
        .iter()
        .map(|o| o.parallel_jaw.sampled + o.suction.sampled)
        .sum();
    eprintln!(
        "{name}: {} objects, {sampled} grasps sampled, {kept} kept, Q*_j {:.2} Q*_s {:.2} Q*_o {:.2}",
        q.objects.len(),
        q.q_jaw,
        q.q_suction,
        q.q_overall
    );
}

fn bench(c: &mut Criterion) {
    let cfg = GraspConfig::default();
    let scene = heap();
    let meshes = mesh_heap();
    report("boxes_and_cylinders", &scene, &cfg);
    report("mesh_heap", &meshes, &cfg);
    let mut g = c.benchmark_group("grasp_quality");
    g.sample_size(10);
    g.bench_function("heap_10_objects", |b| {
        b.iter(|| evaluate(black_box(&scene), &cfg, 1).expect("valid"))
    });
    g.bench_function("mesh_heap_10_objects", |b| {
        b.iter(|| evaluate(black_box(&meshes), &cfg, 1).expect("valid"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
