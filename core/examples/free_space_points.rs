//! Where the free-space search (§V) ends for every object of the firmware corpus, and, given
//! another build's points, which of the two ends scores higher by an f64 brute force of its
//! objective (the least gap to the walls and the other footprints, minus `λ |p - c|²`). To
//! compare two commits: on the older,
//! `cargo run --release -p budge --features unit-costs --example free_space_points > old.txt`;
//! on the newer, `FSP_REF=old.txt cargo run ...` the same, which prints each object whose
//! point differs and a summary line.
use budge::{Config, Scene};
use budge_corpus::{Corpus, K, MAX_POINTS, P, SCENES_BIN};
#[path = "common/reference.rs"]
mod reference;
use reference::{reference_gap, D2};
fn main() {
    let corpus = Corpus::parse(SCENES_BIN).unwrap();
    let mut buf = [[0.0f32; 3]; MAX_POINTS];
    let config = Config::default();
    let reference: Option<Vec<(usize, usize, [f32; 2])>> = std::env::var("FSP_REF").ok().map(|p| {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .map(|l| {
                let w: Vec<&str> = l.split_whitespace().collect();
                let b = |s: &str| f32::from_bits(u32::from_str_radix(s, 16).unwrap());
                (
                    w[0].parse().unwrap(),
                    w[1].parse().unwrap(),
                    [b(w[2]), b(w[3])],
                )
            })
            .collect()
    });
    let (mut same, mut differ, mut better, mut worse, mut tie) = (0, 0, 0, 0, 0);
    let mut k = 0;
    for (s, record) in corpus.scenes().enumerate() {
        let record = record.unwrap();
        let Ok(mut scene) = Scene::<K, P>::new(record.bin, record.pusher) else {
            continue;
        };
        for c in record.clusters() {
            let _ = scene.add_cluster(c.decode(&mut buf));
        }
        for i in 0..scene.footprints().len() {
            let Some(p) = budge::unit::free_space_point(&scene, &config, i) else {
                continue;
            };
            match &reference {
                None => println!("{s} {i} {:08x} {:08x}", p[0].to_bits(), p[1].to_bits()),
                Some(r) => {
                    let (rs, ri, q) = r[k];
                    assert_eq!((rs, ri), (s, i));
                    if q == p {
                        same += 1
                    } else {
                        differ += 1;
                        let (a, b) = (
                            objective(&scene, &config, i, p),
                            objective(&scene, &config, i, q),
                        );
                        if a > b {
                            better += 1
                        } else if a < b {
                            worse += 1
                        } else {
                            tie += 1
                        }
                        println!("scene {s} object {i}: this {p:?} f64 objective {a:.9} | reference {q:?} {b:.9} | diff {:.3e}", a - b);
                    }
                }
            }
            k += 1;
        }
    }
    if reference.is_some() {
        println!("points equal {same}, differ {differ}: this one's f64 objective higher {better}, lower {worse}, equal {tie}");
    }
}
fn objective(scene: &Scene<K, P>, config: &Config, i: usize, p: [f32; 2]) -> f64 {
    let fs = scene.footprints();
    let f = &fs[i];
    let c = [f64::from(f.centroid[0]), f64::from(f.centroid[1])];
    let off = [f64::from(p[0]) - c[0], f64::from(p[1]) - c[1]];
    let a: Vec<D2> = f
        .hull
        .vertices()
        .iter()
        .map(|v| [f64::from(v[0]) + off[0], f64::from(v[1]) + off[1]])
        .collect();
    let bin = scene.bin();
    let mut clear = f64::INFINITY;
    for v in &a {
        clear = clear
            .min(v[0] - f64::from(bin.min[0]))
            .min(f64::from(bin.max[0]) - v[0])
            .min(v[1] - f64::from(bin.min[1]))
            .min(f64::from(bin.max[1]) - v[1]);
    }
    for (j, o) in fs.iter().enumerate() {
        if j == i {
            continue;
        }
        let b: Vec<D2> = o
            .hull
            .vertices()
            .iter()
            .map(|v| [f64::from(v[0]), f64::from(v[1])])
            .collect();
        clear = clear.min(reference_gap(&a, &b));
    }
    clear - f64::from(config.free_space_lambda) * (off[0] * off[0] + off[1] * off[1])
}
