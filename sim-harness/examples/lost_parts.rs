//! Where the scan pipeline loses the part a pusher was lowered onto, and what joining pieces
//! below the minimum cluster size to the cluster beside them (`SegmentParams::fragment_reach`)
//! changes, side by side on the same heaps and renders: for every push of
//! validate's scan runs (same heaps, mesh split, cameras and seeds) that broke `lowered_clear`
//! on an object the segmentation did see (validate's cause "part lost from a footprint"), the
//! render's pixels of that object are traced through the host's stages.
//!
//! ```sh
//! cargo run --release -p budge-sim --example lost_parts -- --heaps 200 --seed 2 \
//!     --meshes held-out --reaches 0,0.01
//! ```
//! The pusher's lowered rectangle (`thickness` along the push, `width` across, widened by
//! `collision_margin`) is where the part was. A push is counted under the first of:
//! - `seen, cropped`: pixels of the object there, at or above the push height less the
//!   margin, lie outside the host's crop box (wall margin);
//! - `seen, in no cluster`: such pixels exist inside the crop and no kept cluster's floor hull
//!   covers them (a piece below the minimum cluster size, or a cluster past the 16 kept);
//! - `seen, cluster below push`: a kept cluster's hull covers them, but its top is lower than
//!   the push height less the margin, so the core does not count it as an obstacle;
//! - `seen, in a footprint`: covered by an obstacle's hull (the planner had it);
//! - `unseen, own shadow`: no pixel of the object there; the shadow of its own seen pixels
//!   (the camera ray from each on down to the push height less the margin) crosses the
//!   rectangle: a part the object hides from the camera (its far, lower side);
//! - `unseen, other's shadow`: the shadow of another object's or the floor's pixels crosses it
//!   (hidden under a neighbour);
//! - `unseen, no shadow`: neither.

use budge_host::hull::hull_points;
use budge_host::segment::{CropBox, SegmentParams};
use budge_sim::camera::{Camera, PixelLabel};
use budge_sim::heap::{sample_heap, HeapParams, ObjectSet};
use budge_sim::objects::Library;
use budge_sim::scan::scan_and_segment;
use budge_sim::study::run::usable_meshes;
use budge_sim::study::{heap_seed, seed_for, Stream};
use budge_sim::truth::TruthCluster;
use budge_sim::validate::report::ScanCause;
use budge_sim::validate::run::{check_pushes, MeshSplit, ValidateConfig, ValidateSettings};
use budge_sim::validate::{Promise, Verdict};
use clap::Parser;
use rayon::prelude::*;

#[derive(Parser)]
struct Args {
    /// Heaps to sample.
    #[arg(long, default_value_t = 100)]
    heaps: usize,
    /// Run seed (validate's: heap i from `heap_seed(seed, i)`).
    #[arg(long, default_value_t = 2)]
    seed: u64,
    /// Mesh split.
    #[arg(long, value_enum, default_value_t = MeshSplit::HeldOut)]
    meshes: MeshSplit,
    /// Fragment reaches to compare side by side on the same heaps and renders, m
    /// (`SegmentParams::fragment_reach`; 0: pieces below the minimum size dropped, as PCL).
    #[arg(long, value_delimiter = ',', default_value = "0,0.01")]
    reaches: Vec<f32>,
    /// Segmentation settings to compare instead of `--reaches`, separated by `;`, each as
    /// the host's segmentation flags (`""` is the defaults), e.g.
    /// `--variants ';--crease-angle 60 --crease-near-jump 0.004'`.
    #[arg(long, value_delimiter = ';')]
    variants: Vec<String>,
}

/// One setting's flags, parsed as `budge segment` parses them.
#[derive(Parser)]
struct Variant {
    #[command(flatten)]
    params: SegmentParams,
}

const CLASSES: [&str; 7] = [
    "seen, cropped",
    "seen, in no cluster",
    "seen, cluster below push",
    "seen, in a footprint",
    "unseen, own shadow",
    "unseen, other's shadow",
    "unseen, no shadow",
];

/// The lowered pusher's rectangle: centre, unit push direction, half extents along and across.
struct Rect {
    centre: [f32; 2],
    dir: [f32; 2],
    half: [f32; 2],
}

impl Rect {
    fn local(&self, p: [f32; 2]) -> [f32; 2] {
        let d = [p[0] - self.centre[0], p[1] - self.centre[1]];
        [
            d[0] * self.dir[0] + d[1] * self.dir[1],
            -d[0] * self.dir[1] + d[1] * self.dir[0],
        ]
    }

    fn contains(&self, p: [f32; 2]) -> bool {
        let l = self.local(p);
        l[0].abs() <= self.half[0] && l[1].abs() <= self.half[1]
    }

    /// Whether the segment a-b crosses the rectangle (Liang-Barsky clipping).
    fn crossed_by(&self, a: [f32; 2], b: [f32; 2]) -> bool {
        let (a, b) = (self.local(a), self.local(b));
        let (mut t0, mut t1) = (0.0f32, 1.0f32);
        for k in 0..2 {
            let d = b[k] - a[k];
            for (p, q) in [(-d, a[k] + self.half[k]), (d, self.half[k] - a[k])] {
                if p == 0.0 {
                    if q < 0.0 {
                        return false;
                    }
                } else {
                    let r = q / p;
                    if p < 0.0 {
                        t0 = t0.max(r);
                    } else {
                        t1 = t1.min(r);
                    }
                }
            }
        }
        t0 <= t1
    }
}

/// Whether `p` lies in the counter-clockwise polygon `hull` (a point or segment hull: never).
fn in_hull(hull: &[[f32; 2]], p: [f32; 2]) -> bool {
    hull.len() >= 3
        && (0..hull.len()).all(|i| {
            let (a, b) = (hull[i], hull[(i + 1) % hull.len()]);
            (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) >= -1e-9
        })
}

fn main() -> Result<(), Box<dyn core::error::Error>> {
    let args = Args::parse();
    let lib = Library::bundled()?;
    let (good, _) = usable_meshes(&lib);
    let heap = HeapParams {
        objects: ObjectSet::Named(args.meshes.select(&good)),
        ..HeapParams::default()
    };
    let mut config = ValidateConfig::new(ValidateSettings {
        seed: args.seed,
        heaps: args.heaps,
        perception: budge_sim::study::rollout::Perception::Scan,
        objects: args.meshes.name().into(),
    });
    config.heap = heap.clone();
    let settings: Vec<(String, SegmentParams)> = if args.variants.is_empty() {
        args.reaches
            .iter()
            .map(|&fragment_reach| {
                let params = SegmentParams {
                    fragment_reach,
                    ..SegmentParams::default()
                };
                (format!("fragment reach {fragment_reach} m"), params)
            })
            .collect()
    } else {
        args.variants
            .iter()
            .map(|v| {
                let flags = core::iter::once("variant").chain(v.split_whitespace());
                Variant::try_parse_from(flags)
                    .map(|p| (format!("[{v}]"), p.params))
                    .map_err(|e| format!("variant {v:?}: {e}"))
            })
            .collect::<Result<_, _>>()?
    };
    // Heaps in parallel, each one's settings in order; the sums do not depend on the order.
    let per_heap: Vec<Vec<Tally>> = (0..args.heaps)
        .into_par_iter()
        .map(|i| -> Result<Vec<Tally>, String> {
            let seed = heap_seed(args.seed, i);
            let h = sample_heap(&lib, &heap, seed).map_err(|e| e.to_string())?;
            let camera = Camera::sample(&h.state.bin, seed_for(seed, Stream::Camera, 0));
            settings
                .iter()
                .map(|(_, params)| {
                    let mut t = Tally::default();
                    heap_tally(&h, &camera, params, &config, i, seed, &mut t)
                        .map_err(|e| e.to_string())?;
                    Ok(t)
                })
                .collect()
        })
        .collect::<Result<_, _>>()?;
    let mut tallies = vec![Tally::default(); settings.len()];
    for heap in &per_heap {
        for (sum, t) in tallies.iter_mut().zip(heap) {
            sum.add(t);
        }
    }
    println!(
        "{} heaps, seed {}, {} meshes",
        args.heaps,
        args.seed,
        args.meshes.name()
    );
    for (t, (name, _)) in tallies.iter().zip(&settings) {
        #[allow(clippy::cast_precision_loss)]
        let pct = 100.0 * t.kept_all as f64 / t.pushes.max(1) as f64;
        println!(
            "{name}: {} pushes, {} kept every promise ({pct:.2} %); broken: lowered_clear {}, first contact {}, travel {}, wall {}; causes: {}; lowered onto a part lost: {}",
            t.pushes,
            t.kept_all,
            t.broken[0],
            t.broken[1],
            t.broken[3],
            t.broken[2],
            ScanCause::ALL
                .iter()
                .zip(t.causes)
                .map(|(c, n)| format!("{} {n}", c.name()))
                .collect::<Vec<_>>()
                .join(", "),
            t.part_lost
        );
        for (name, n) in CLASSES.iter().zip(t.classes) {
            println!("  {name:26} {n}");
        }
    }
    Ok(())
}

/// One setting's counts over the heaps.
#[derive(Clone, Copy, Default)]
struct Tally {
    pushes: usize,
    kept_all: usize,
    /// Per promise, `Promise::ALL` order.
    broken: [usize; 4],
    causes: [usize; 5],
    part_lost: usize,
    classes: [usize; CLASSES.len()],
}

impl Tally {
    fn add(&mut self, o: &Self) {
        self.pushes += o.pushes;
        self.kept_all += o.kept_all;
        self.part_lost += o.part_lost;
        for (a, b) in self.broken.iter_mut().zip(o.broken) {
            *a += b;
        }
        for (a, b) in self.causes.iter_mut().zip(o.causes) {
            *a += b;
        }
        for (a, b) in self.classes.iter_mut().zip(o.classes) {
            *a += b;
        }
    }
}

/// Segments heap `h` as `camera` sees it with `params`, checks every policy's push and
/// traces each lowered_clear break on a part lost from a footprint.
fn heap_tally(
    h: &budge_sim::heap::Heap,
    camera: &Camera,
    params: &SegmentParams,
    config: &ValidateConfig,
    i: usize,
    seed: u64,
    t: &mut Tally,
) -> Result<(), Box<dyn core::error::Error>> {
    let margin = config.planner.collision_margin;
    let pusher = budge::Pusher::default();
    let Ok(scan) = scan_and_segment(&h.state, &h.shapes, camera, params) else {
        return Ok(());
    };
    let clusters: Vec<TruthCluster> = scan
        .majority_objects()
        .into_iter()
        .zip(scan.segmented.seg.reduced.iter().cloned())
        .map(|(id, points)| TruthCluster { id, points })
        .collect();
    let checked = check_pushes(
        &h.state,
        &h.shapes,
        &clusters,
        &scan.cluster_objects,
        config,
        seed_for(seed, Stream::Baseline, 0),
    )?;
    let hulls: Vec<(Vec<[f32; 2]>, f32)> = clusters
        .iter()
        .map(|c| {
            let xy: Vec<[f32; 2]> = c.points.iter().map(|p| [p[0], p[1]]).collect();
            let top = c.points.iter().map(|p| p[2]).fold(f32::MIN, f32::max);
            (hull_points(&xy), top)
        })
        .collect();
    let crop = CropBox::new(&h.state.bin, params);
    let eye = camera.pose.translation.vector;
    let eye = [eye.x, eye.y, eye.z];
    for c in checked.iter().map(|c| &c.check) {
        let Some(v) = &c.verdicts else { continue };
        t.pushes += 1;
        t.kept_all += usize::from(v.all_held());
        for (k, p) in Promise::ALL.iter().enumerate() {
            t.broken[k] += usize::from(v.get(*p).is_broken());
        }
        let cause = ScanCause::of(c, &scan.cluster_objects);
        if let Some(k) = ScanCause::ALL.iter().position(|&x| Some(x) == cause) {
            t.causes[k] += 1;
        }
        let Verdict::Broken {
            object: Some(j), ..
        } = v.lowered_clear
        else {
            continue;
        };
        if cause != Some(ScanCause::PartLost) {
            continue;
        }
        t.part_lost += 1;
        let (Some(s), Some(e)) = (c.start, c.end) else {
            continue;
        };
        let (dx, dy) = (e[0] - s[0], e[1] - s[1]);
        let len = (dx * dx + dy * dy).sqrt().max(1e-9);
        let rect = Rect {
            centre: [s[0], s[1]],
            dir: [dx / len, dy / len],
            half: [0.5 * pusher.thickness + margin, 0.5 * pusher.width + margin],
        };
        let low = s[2] - margin;
        let object_pixels = || {
            scan.render
                .points_bin
                .iter()
                .zip(&scan.render.labels)
                .filter_map(move |(p, l)| p.filter(|_| *l == PixelLabel::Object(j)))
        };
        let in_way: Vec<[f32; 3]> = object_pixels()
            .filter(|p| p[2] >= low && rect.contains([p[0], p[1]]))
            .collect();
        let shadow_crosses = |p: &[f32; 3]| {
            if p[2] <= low || eye[2] <= p[2] {
                return false;
            }
            let k = (p[2] - low) / (eye[2] - p[2]);
            let q = [p[0] + (p[0] - eye[0]) * k, p[1] + (p[1] - eye[1]) * k];
            rect.crossed_by([p[0], p[1]], q)
        };
        let class = if in_way.iter().any(|p| !crop.contains(p)) {
            0
        } else if !in_way.is_empty() {
            let covering: Vec<f32> = hulls
                .iter()
                .filter(|(hull, _)| in_way.iter().any(|p| in_hull(hull, [p[0], p[1]])))
                .map(|&(_, top)| top)
                .collect();
            if covering.is_empty() {
                1
            } else if covering.iter().all(|&top| top < low) {
                2
            } else {
                3
            }
        } else if object_pixels().any(|p| shadow_crosses(&p)) {
            4
        } else if scan.render.points_bin.iter().flatten().any(shadow_crosses) {
            5
        } else {
            6
        };
        t.classes[class] += 1;
        eprintln!(
            "heap {i} (seed {seed}) reach {} {}: lowered onto object {j} at z {:.1} mm: {} ({} pixels in the way)",
            params.fragment_reach,
            c.policy,
            1000.0 * s[2],
            CLASSES[class],
            in_way.len()
        );
    }
    Ok(())
}
