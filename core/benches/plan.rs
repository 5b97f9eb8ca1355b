//! Planning time per policy on a cluttered 10-object tote, on full-capacity heaps (16
//! clusters of exactly 256 points) and on each full-capacity scene of the firmware corpus
//! (its adversarial cases and its random full heaps), host build. Run:
//! `cargo bench -p budge --bench plan`; figures in the root README's "Measured".

use budge::{Bin, Config, Planner, Policy, Pusher, Scene};
use budge_corpus::{Corpus, Kind, SCENES_BIN};

fn main() {
    divan::main();
}

/// Ten boxes of 3-8 cm, some touching, in a 0.5 x 0.4 m tote; each cluster a 16 x 16 grid
/// of top-face points (256 points, what a PhoXi sees of a 5 cm box at 1032 x 772).
fn tote() -> Scene<16, 256> {
    let bin = Bin {
        min: [0.0, 0.0],
        max: [0.5, 0.4],
        wall_height: 0.12,
    };
    let boxes: [([f32; 2], [f32; 2], f32, f32); 10] = [
        ([0.10, 0.10], [0.02, 0.03], 0.3, 0.05),
        ([0.15, 0.13], [0.015, 0.02], 0.0, 0.04),
        ([0.26, 0.20], [0.04, 0.02], 1.1, 0.06),
        ([0.32, 0.22], [0.02, 0.02], 0.2, 0.03),
        ([0.40, 0.10], [0.03, 0.015], 0.7, 0.07),
        ([0.44, 0.33], [0.02, 0.02], 0.0, 0.05),
        ([0.08, 0.32], [0.025, 0.025], 0.5, 0.04),
        ([0.20, 0.33], [0.02, 0.035], 0.9, 0.08),
        ([0.33, 0.07], [0.02, 0.02], 0.1, 0.03),
        ([0.25, 0.10], [0.03, 0.02], 1.4, 0.05),
    ];
    let mut scene = Scene::new(bin, Pusher::default()).unwrap();
    for (c, h, angle, top) in boxes {
        scene.add_cluster(&box_grid(c, h, angle, top)).unwrap();
    }
    scene
}

#[divan::bench(args = Policy::ALL.map(|p| p.name()))]
fn plan(bencher: divan::Bencher, name: &str) {
    let scene = tote();
    let planner = Planner::new(Config::default()).unwrap();
    let policy = Policy::from_name(name).unwrap();
    bencher.bench(|| planner.plan(divan::black_box(&scene), policy, 42));
}

#[divan::bench]
fn build_scene(bencher: divan::Bencher) {
    bencher.bench(tote);
}

/// A box's top face as a 16 x 16 grid (256 points): centre `c`, half-extents `h`, turned by
/// `angle` (rad), at height `top`.
fn box_grid(c: [f32; 2], h: [f32; 2], angle: f32, top: f32) -> Vec<[f32; 3]> {
    let (s, co) = angle.sin_cos();
    let mut pts = Vec::with_capacity(256);
    for i in 0..16 {
        for j in 0..16 {
            let a = (i as f32 / 7.5 - 1.0) * h[0];
            let b = (j as f32 / 7.5 - 1.0) * h[1];
            pts.push([c[0] + co * a - s * b, c[1] + s * a + co * b, top]);
        }
    }
    pts
}

/// A full-capacity heap: 16 boxes of 2-5 cm, each a 16 x 16 top grid (256 points), placed
/// by a fixed xorshift stream anywhere in the tote, overlapping and touching.
fn full_heap_points(seed: u32) -> Vec<Vec<[f32; 3]>> {
    let mut state = seed.max(1);
    let mut unit = move || {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        (state >> 8) as f32 / 16_777_216.0
    };
    (0..16)
        .map(|_| {
            let h = [0.01 + 0.015 * unit(), 0.01 + 0.015 * unit()];
            let c = [0.04 + 0.42 * unit(), 0.04 + 0.32 * unit()];
            let angle = 3.0 * unit();
            let top = 0.02 + 0.06 * unit();
            box_grid(c, h, angle, top)
        })
        .collect()
}

fn full_heap(points: &[Vec<[f32; 3]>]) -> Scene<16, 256> {
    let mut scene = Scene::new(Bin::TOTE, Pusher::default()).unwrap();
    for c in points {
        scene.add_cluster(c).unwrap();
    }
    scene
}

/// Median over eight full-capacity heaps (one per iteration, cycled).
#[divan::bench(args = Policy::ALL.map(|p| p.name()))]
fn plan_full_capacity(bencher: divan::Bencher, name: &str) {
    let scenes: Vec<_> = (1..=8).map(|s| full_heap(&full_heap_points(s))).collect();
    let planner = Planner::new(Config::default()).unwrap();
    let policy = Policy::from_name(name).unwrap();
    let mut k = 0;
    bencher.bench_local(|| {
        k = (k + 1) % scenes.len();
        planner.plan(divan::black_box(&scenes[k]), policy, 42)
    });
}

#[divan::bench]
fn build_full_capacity_scene(bencher: divan::Bencher) {
    let points = full_heap_points(1);
    bencher.bench(|| full_heap(divan::black_box(&points)));
}

/// The firmware corpus' full-capacity scenes in generator order (`firmware/corpus/src/generate/`,
/// `full_capacity`): five adversarial cases, then random full heaps.
const CORPUS_FULL: [&str; 12] = [
    "stacked_boxes",
    "stacked_discs",
    "packed_grid",
    "one_cluster",
    "walled_in",
    "random_5",
    "random_6",
    "random_7",
    "random_8",
    "random_9",
    "random_10",
    "random_11",
];

/// Bin, pusher, seed and decoded clusters of corpus full-capacity scene `name`.
fn corpus_full(name: &str) -> (Bin, Pusher, u64, Vec<Vec<[f32; 3]>>) {
    let at = CORPUS_FULL.iter().position(|n| *n == name).unwrap();
    let corpus = Corpus::parse(SCENES_BIN).unwrap();
    let record = corpus
        .scenes()
        .map(Result::unwrap)
        .filter(|r| r.kind == Kind::FullCapacity)
        .nth(at)
        .unwrap();
    let mut buf = [[0.0f32; 3]; budge_corpus::MAX_POINTS];
    let clusters = record
        .clusters()
        .map(|c| c.decode(&mut buf).to_vec())
        .collect();
    (record.bin, record.pusher, record.seed, clusters)
}

fn corpus_scene(bin: Bin, pusher: Pusher, clusters: &[Vec<[f32; 3]>]) -> Scene<16, 256> {
    let mut scene = Scene::new(bin, pusher).unwrap();
    for c in clusters {
        scene.add_cluster(c).unwrap();
    }
    scene
}

/// Every policy on every corpus full-capacity scene, one bench each: `policy/scene`.
fn corpus_cases() -> Vec<String> {
    Policy::ALL
        .iter()
        .flat_map(|p| CORPUS_FULL.map(|s| format!("{}/{s}", p.name())))
        .collect()
}

#[divan::bench(args = corpus_cases())]
fn plan_corpus_full_capacity(bencher: divan::Bencher, case: &str) {
    let (policy, name) = case.split_once('/').unwrap();
    let (bin, pusher, seed, clusters) = corpus_full(name);
    let scene = corpus_scene(bin, pusher, &clusters);
    let planner = Planner::new(Config::default()).unwrap();
    let policy = Policy::from_name(policy).unwrap();
    bencher.bench(|| planner.plan(divan::black_box(&scene), policy, seed));
}

#[divan::bench(args = CORPUS_FULL)]
fn build_corpus_full_capacity_scene(bencher: divan::Bencher, name: &str) {
    let (bin, pusher, _, clusters) = corpus_full(name);
    bencher.bench(|| corpus_scene(bin, pusher, divan::black_box(&clusters)));
}
