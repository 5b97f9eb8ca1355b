//! What separates the two objects of a merged cluster in the scan, and how often the same
//! cue appears inside single objects: on validate's heaps (same seeds, mesh split and
//! cameras), segmented with the default parameters.
//!
//! ```sh
//! cargo run --release -p budge-sim --example merge_seams -- --heaps 60 --seed 2 --meshes held-out
//! ```
//! Every rendered object pixel takes the cluster of its nearest kept (reduced) cluster point
//! within `--assign` m. For each merged cluster (validate's rule) and each object of it beside
//! the majority one, the raster-neighbour pixel pairs of the two objects inside the cluster
//! are classed by their 3D gap and by the angle between the two pixels' normals (each normal
//! from its own object's pixels two steps to either side). The same angles are tallied over
//! neighbour pairs of one object inside one cluster, the cue's cost. Per cluster it also
//! prints the footprint's solidity (occupied 2 mm cells seen from above over its hull's area).

extern crate alloc;

use alloc::collections::BTreeSet;

use budge_host::segment::SegmentParams;
use budge_sim::camera::{Camera, PixelLabel};
use budge_sim::heap::{sample_heap, HeapParams, ObjectSet};
use budge_sim::objects::Library;
use budge_sim::scan::scan_and_segment;
use budge_sim::study::run::usable_meshes;
use budge_sim::study::{heap_seed, seed_for, Stream};
use budge_sim::validate::promise::cluster_members;
use budge_sim::validate::run::MeshSplit;
use clap::Parser;
use kiddo::{ImmutableKdTree, SquaredEuclidean};

#[derive(Parser)]
struct Args {
    /// Heaps to sample.
    #[arg(long, default_value_t = 60)]
    heaps: usize,
    /// Run seed (validate's: heap i from `heap_seed(seed, i)`).
    #[arg(long, default_value_t = 2)]
    seed: u64,
    /// Mesh split.
    #[arg(long, value_enum, default_value_t = MeshSplit::HeldOut)]
    meshes: MeshSplit,
    /// A pixel belongs to the cluster of its nearest kept point within this, m.
    #[arg(long, default_value_t = 0.003)]
    assign: f32,
}

const ANGLES: [f32; 6] = [10.0, 20.0, 30.0, 45.0, 60.0, 90.0];

fn bucket(angle: f32) -> usize {
    ANGLES
        .iter()
        .position(|&a| angle < a)
        .unwrap_or(ANGLES.len())
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm(a: [f32; 3]) -> f32 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

#[allow(clippy::too_many_lines)]
fn main() -> Result<(), Box<dyn core::error::Error>> {
    let args = Args::parse();
    let lib = Library::bundled()?;
    let (good, _) = usable_meshes(&lib);
    let heap = HeapParams {
        objects: ObjectSet::Named(args.meshes.select(&good)),
        ..HeapParams::default()
    };
    let params = SegmentParams::default();
    let mut seam_hist = [0usize; ANGLES.len() + 1];
    let mut own_hist = [0usize; ANGLES.len() + 1];
    let (mut merges, mut no_seam, mut seam_far, mut seam_near) = (0, 0, 0, 0);
    let mut solidity: Vec<(bool, f32)> = Vec::new();
    for i in 0..args.heaps {
        let seed = heap_seed(args.seed, i);
        let h = sample_heap(&lib, &heap, seed)?;
        let camera = Camera::sample(&h.state.bin, seed_for(seed, Stream::Camera, 0));
        let Ok(scan) = scan_and_segment(&h.state, &h.shapes, &camera, &params) else {
            continue;
        };
        let render = &scan.render;
        let (w, hgt) = (render.cloud.width, render.cloud.height);
        let mut pts = Vec::new();
        let mut owner = Vec::new();
        for (c, r) in scan.segmented.seg.reduced.iter().enumerate() {
            for p in r {
                pts.push(*p);
                owner.push(c);
            }
        }
        let Ok(tree) = ImmutableKdTree::<f32, 3>::new_from_slice(&pts) else {
            continue;
        };
        // Pixel -> (object, cluster).
        let obj_of = |k: usize| match render.labels[k] {
            PixelLabel::Object(id) => Some(id),
            _ => None,
        };
        let cluster_of: Vec<Option<usize>> = (0..w * hgt)
            .map(|k| {
                let p = render.points_bin[k]?;
                obj_of(k)?;
                let near = tree
                    .query(&p)
                    .nearest_one::<SquaredEuclidean<f32>>()
                    .execute();
                (near.distance <= args.assign * args.assign).then(|| owner[near.item as usize])
            })
            .collect();
        let at = |u: isize, v: isize| -> Option<usize> {
            (u >= 0 && v >= 0 && (u as usize) < w && (v as usize) < hgt)
                .then(|| v as usize * w + u as usize)
        };
        // A pixel's normal from its own object's pixels two steps to either side.
        let normal = |k: usize| -> Option<[f32; 3]> {
            let id = obj_of(k)?;
            let (u, v) = ((k % w) as isize, (k / w) as isize);
            let get = |du: isize, dv: isize| {
                let j = at(u + du, v + dv)?;
                (obj_of(j) == Some(id)).then_some(())?;
                render.points_bin[j]
            };
            let here = render.points_bin[k]?;
            // One-sided where the other side is another object's.
            let tangent = |du: isize, dv: isize| match (get(du, dv), get(-du, -dv)) {
                (Some(a), Some(b)) => Some(sub(a, b)),
                (Some(a), None) => Some(sub(a, here)),
                (None, Some(b)) => Some(sub(here, b)),
                (None, None) => None,
            };
            let n = cross(tangent(2, 0)?, tangent(0, 2)?);
            let l = norm(n);
            (l > 0.0).then(|| {
                let s = if n[2] < 0.0 { -1.0 / l } else { 1.0 / l };
                [n[0] * s, n[1] * s, n[2] * s]
            })
        };
        let angle = |a: [f32; 3], b: [f32; 3]| {
            let d = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]).clamp(-1.0, 1.0);
            d.acos().to_degrees()
        };
        let members: Vec<Vec<u32>> = scan
            .cluster_objects
            .iter()
            .map(|c| cluster_members(c))
            .collect();
        // Per cluster: pairs between its majority object and each other member.
        let mut pairs: Vec<Vec<(f32, Option<f32>)>> = vec![Vec::new(); members.len()];
        for k in 0..w * hgt {
            let (Some(c), Some(id)) = (cluster_of[k], obj_of(k)) else {
                continue;
            };
            for j in [
                at((k % w) as isize + 1, (k / w) as isize),
                at((k % w) as isize, (k / w) as isize + 1),
            ]
            .into_iter()
            .flatten()
            {
                if cluster_of[j] != Some(c) {
                    continue;
                }
                let Some(jd) = obj_of(j) else { continue };
                let (Some(p), Some(q)) = (render.points_bin[k], render.points_bin[j]) else {
                    continue;
                };
                let gap = norm(sub(p, q));
                let ang = normal(k).zip(normal(j)).map(|(a, b)| angle(a, b));
                if jd == id {
                    if let Some(a) = ang {
                        own_hist[bucket(a)] += 1;
                    }
                } else if members[c].len() > 1 {
                    pairs[c].push((gap, ang));
                }
            }
        }
        for (c, m) in members.iter().enumerate() {
            // Solidity of the cluster's footprint: 2 mm cells over hull area.
            let cells: BTreeSet<(i32, i32)> = (0..w * hgt)
                .filter(|&k| cluster_of[k] == Some(c))
                .filter_map(|k| render.points_bin[k])
                .map(|p| ((p[0] / 0.002).floor() as i32, (p[1] / 0.002).floor() as i32))
                .collect();
            let xy: Vec<[f32; 2]> = cells
                .iter()
                .map(|&(x, y)| [(x as f32 + 0.5) * 0.002, (y as f32 + 0.5) * 0.002])
                .collect();
            let hull = budge_host::hull::hull_points(&xy);
            let mut area = 0.0f32;
            for e in 0..hull.len() {
                let (a, b) = (hull[e], hull[(e + 1) % hull.len()]);
                area += a[0] * b[1] - a[1] * b[0];
            }
            let hull_area = area.abs() / 2.0 + 0.002 * 0.002 * hull.len() as f32;
            let solid = cells.len() as f32 * 4e-6 / hull_area.max(1e-9);
            solidity.push((m.len() > 1, solid));
            if m.len() < 2 {
                continue;
            }
            merges += 1;
            let p = &pairs[c];
            let near = p
                .iter()
                .filter(|(g, _)| *g <= params.cluster_tolerance)
                .count();
            let mut hist = [0usize; ANGLES.len() + 1];
            for (_, a) in p.iter().filter(|(g, _)| *g <= params.cluster_tolerance) {
                if let Some(a) = a {
                    hist[bucket(*a)] += 1;
                    seam_hist[bucket(*a)] += 1;
                }
            }
            if p.is_empty() {
                no_seam += 1;
            } else if near == 0 {
                seam_far += 1;
            } else {
                seam_near += 1;
            }
            let counts: Vec<String> = scan.cluster_objects[c]
                .iter()
                .map(|(id, n)| format!("{id}:{n}"))
                .collect();
            println!(
                "heap {i} cluster {c}: objects [{}], min {} pts, pairs {} (within tol {near}), seam angles <10/20/30/45/60/90/+: {:?}, solidity {solid:.2}",
                counts.join(" "),
                scan.segmented.seg.min_points,
                p.len(),
                hist
            );
        }
    }
    println!("merged clusters {merges}: no A-B raster pair {no_seam}, pairs only beyond tolerance {seam_far}, pairs within tolerance {seam_near}");
    println!("normal angles across seams (within tol), <10/20/30/45/60/90/+: {seam_hist:?}");
    println!("normal angles inside one object, <10/20/30/45/60/90/+: {own_hist:?}");
    for merged in [false, true] {
        let mut s: Vec<f32> = solidity
            .iter()
            .filter(|(m, _)| *m == merged)
            .map(|(_, s)| *s)
            .collect();
        s.sort_by(f32::total_cmp);
        let q = |f: f32| {
            s.get(((s.len() as f32 - 1.0) * f) as usize)
                .copied()
                .unwrap_or(0.0)
        };
        println!(
            "solidity, merged {merged}: {} clusters, 10/25/50/75/90 %: {:.2} {:.2} {:.2} {:.2} {:.2}",
            s.len(),
            q(0.1),
            q(0.25),
            q(0.5),
            q(0.75),
            q(0.9)
        );
    }
    Ok(())
}
