//! The whole host path on synthetic PhoXi-like frames of ten boxes in a bin: PLY bytes ->
//! cloud -> segmentation -> five policies. `cargo bench -p budge-host --bench pipeline`.

use criterion::{criterion_group, criterion_main, Criterion};

use budge_host::io::ply::{read_ply, write_phoxi_ply, PlyEncoding};
use budge_host::pipeline::{segment_cloud, ClusterMethod, Timings};
use budge_host::plan::{plan_scene, PolicyChoice};
use budge_host::segment::SegmentParams;
use budge_host::synthetic::{phoxi_like, BIN};

fn bench(c: &mut Criterion) {
    let planner = budge::Planner::new(budge::Config::default()).expect("default config");
    let params = SegmentParams::default();
    for scale in [1usize, 2] {
        let s = phoxi_like(scale, 0);
        let name = format!("{}x{}", s.cloud.width, s.cloud.height);
        let mut bytes = Vec::new();
        write_phoxi_ply(&mut bytes, &s.cloud, PlyEncoding::BinaryLittleEndian).expect("write");
        let mut g = c.benchmark_group(format!("host_{name}"));
        g.sample_size(10);
        g.bench_function("read_ply", |b| b.iter(|| read_ply(&bytes).expect("read")));
        let cloud = read_ply(&bytes).expect("read");
        let segment = |method| {
            let mut t = Timings::default();
            segment_cloud(&cloud, &s.camera_to_bin, &BIN, &params, method, &mut t).expect("segment")
        };
        g.bench_function("segment_grid", |b| b.iter(|| segment(ClusterMethod::Auto)));
        g.bench_function("segment_organised", |b| {
            b.iter(|| segment(ClusterMethod::Organised))
        });
        g.bench_function("segment_kdtree", |b| {
            b.iter(|| segment(ClusterMethod::Kdtree))
        });
        let scene = segment(ClusterMethod::Auto)
            .to_scene_file(BIN, None)
            .to_scene()
            .expect("scene");
        g.bench_function("plan_all_policies", |b| {
            b.iter(|| plan_scene(&planner, &scene, PolicyChoice::All, 1))
        });
        g.bench_function("whole_path", |b| {
            b.iter(|| {
                let cloud = read_ply(&bytes).expect("read");
                let mut t = Timings::default();
                let seg = segment_cloud(
                    &cloud,
                    &s.camera_to_bin,
                    &BIN,
                    &params,
                    ClusterMethod::Auto,
                    &mut t,
                )
                .expect("segment");
                let scene = seg.to_scene_file(BIN, None).to_scene().expect("scene");
                plan_scene(&planner, &scene, PolicyChoice::All, 1)
            })
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
