//! How often the host's segmentation merges touching objects into one cluster and splits one
//! object into several, against the render's per-pixel object labels, on validate's heaps
//! (same seeds, mesh split and cameras), for several crease angles, jump ratios and small-seed
//! rules side by side (`SegmentParams::crease_angle`, `crease_jump`, `crease_small_seed`,
//! `crease_seam_step`).
//!
//! ```sh
//! cargo run --release -p budge-sim --example segment_rates -- --heaps 100 --seed 1 \
//!     --meshes seen --angles 0,40,70 --jumps 0,2,3 --small-seeds 0,0.25 --seam-steps 0.3,0.6
//! ```
//! A cluster is merged when a second object holds at least `MERGED_SHARE` (10 %) of its
//! points (validate's rule); an object is split when it is the majority object of two or
//! more clusters. Each heap is sampled and settled once and rendered once; every angle
//! segments the same render.

use budge_host::segment::SegmentParams;
use budge_sim::camera::Camera;
use budge_sim::heap::{sample_heap, HeapParams, ObjectSet};
use budge_sim::objects::Library;
use budge_sim::scan::scan_and_segment;
use budge_sim::study::run::usable_meshes;
use budge_sim::study::{heap_seed, seed_for, Stream};
use budge_sim::validate::promise::cluster_members;
use budge_sim::validate::run::MeshSplit;
use clap::Parser;

#[derive(Parser)]
struct Args {
    /// Heaps to sample.
    #[arg(long, default_value_t = 50)]
    heaps: usize,
    /// Run seed (validate's: heap i from `heap_seed(seed, i)`).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Mesh split.
    #[arg(long, value_enum, default_value_t = MeshSplit::Seen)]
    meshes: MeshSplit,
    /// Crease angles to compare, degrees (0: Euclidean clusters only).
    #[arg(long, value_delimiter = ',', default_value = "0")]
    angles: Vec<f32>,
    /// Jump ratios to compare, one run per (angle, jump) pair (0: no jump test).
    #[arg(long, value_delimiter = ',', default_value = "0,2")]
    jumps: Vec<f32>,
    /// Small-seed shares of the minimum cluster size to compare (0: full-size seeds only).
    #[arg(long, value_delimiter = ',', default_value = "0")]
    small_seeds: Vec<f32>,
    /// Seam step shares to compare, for each small-seed share above 0.
    #[arg(long, value_delimiter = ',', default_value = "0.5")]
    seam_steps: Vec<f32>,
    /// Distances from a jump within which the angle test acts, m (0: everywhere).
    #[arg(long, value_delimiter = ',', default_value = "0")]
    near_jumps: Vec<f32>,
    /// Fold angles to compare, degrees (`SegmentParams::crease_fold`; 0: off).
    #[arg(long, value_delimiter = ',', default_value = "0")]
    folds: Vec<f32>,
    /// Crease reach, m.
    #[arg(long, default_value_t = budge_host::segment::DEFAULT_CREASE_REACH)]
    reach: f32,
}

/// One segmentation setting compared.
#[derive(Clone, Copy)]
struct Setting {
    angle: f32,
    jump: f32,
    small: f32,
    seam: f32,
    near: f32,
    fold: f32,
}

impl core::fmt::Display for Setting {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "{}/{}/{}/{}/{}/{}",
            self.angle, self.jump, self.small, self.seam, self.near, self.fold
        )
    }
}

#[derive(Clone, Copy, Default)]
struct Tally {
    clusters: usize,
    merged: usize,
    objects: usize,
    split: usize,
    failed: usize,
}

fn main() -> Result<(), Box<dyn core::error::Error>> {
    let args = Args::parse();
    let lib = Library::bundled()?;
    let (good, _) = usable_meshes(&lib);
    let heap = HeapParams {
        objects: ObjectSet::Named(args.meshes.select(&good)),
        ..HeapParams::default()
    };
    let mut settings: Vec<Setting> = Vec::new();
    for &angle in &args.angles {
        for &jump in &args.jumps {
            for &small in &args.small_seeds {
                let seams: &[f32] = if small > 0.0 {
                    &args.seam_steps
                } else {
                    &[0.0]
                };
                for &seam in seams {
                    for &near in &args.near_jumps {
                        for &fold in &args.folds {
                            settings.push(Setting {
                                angle,
                                jump,
                                small,
                                seam,
                                near,
                                fold,
                            });
                        }
                    }
                }
            }
        }
    }
    let mut tallies = vec![Tally::default(); settings.len()];
    for i in 0..args.heaps {
        let seed = heap_seed(args.seed, i);
        let h = sample_heap(&lib, &heap, seed)?;
        let camera = Camera::sample(&h.state.bin, seed_for(seed, Stream::Camera, 0));
        let mut line = format!("heap {i}:");
        for (t, setting) in tallies.iter_mut().zip(&settings) {
            let params = SegmentParams {
                crease_angle: setting.angle,
                crease_jump: setting.jump,
                crease_small_seed: setting.small,
                crease_seam_step: setting.seam,
                crease_near_jump: setting.near,
                crease_fold: setting.fold,
                crease_reach: args.reach,
                ..SegmentParams::default()
            };
            let Ok(scan) = scan_and_segment(&h.state, &h.shapes, &camera, &params) else {
                t.failed += 1;
                continue;
            };
            let objects = &scan.cluster_objects;
            let merged = objects
                .iter()
                .filter(|c| cluster_members(c).len() > 1)
                .count();
            let mut majority: Vec<u32> = objects
                .iter()
                .filter_map(|c| c.first().map(|&(id, _)| id))
                .collect();
            majority.sort_unstable();
            let seen = {
                let mut m = majority.clone();
                m.dedup();
                m.len()
            };
            let split = majority
                .chunk_by(|a, b| a == b)
                .filter(|run| run.len() > 1)
                .count();
            t.clusters += objects.len();
            t.merged += merged;
            t.objects += seen;
            t.split += split;
            line.push_str(&format!(
                " [{setting}: {} clusters, {merged} merged, {split} split]",
                objects.len()
            ));
        }
        eprintln!("{line}");
    }
    println!(
        "angle/jump/small/seam/near/fold  clusters  merged (rate)  objects  split (rate)  failed"
    );
    for (t, setting) in tallies.iter().zip(&settings) {
        #[allow(clippy::cast_precision_loss)]
        let pct = |a: usize, b: usize| 100.0 * a as f64 / b.max(1) as f64;
        println!(
            "{:21}  {:8}  {:6} ({:5.2} %)  {:7}  {:5} ({:5.2} %)  {}",
            setting.to_string(),
            t.clusters,
            t.merged,
            pct(t.merged, t.clusters),
            t.objects,
            t.split,
            pct(t.split, t.objects),
            t.failed
        );
    }
    Ok(())
}
