//! How far parry2d's GJK, which the core used for footprint gaps (free-space search,
//! footprint proximity, cluster links) and the chain's carries, is from an f64 brute force
//! over the firmware corpus, beside the exact gaps and sweeps that replaced it
//! (`budge::unit::gap`, `budge::unit::time_of_impact`). Gaps: every ordered pair of each
//! scene's footprints, the first moved to its free-space search's grid cells (16 x 16) and
//! not moved; sweeps: every pair along 64 directions. Run:
//! `cargo run --release -p budge --features unit-costs --example gap_error`.

use budge::{Footprint, Hull, Scene};
use budge_corpus::{Corpus, K, MAX_POINTS, P, SCENES_BIN};
use nalgebra::{Isometry2, Unit, Vector2};
use parry2d::query::gjk::{self, CSOPoint, GJKResult, VoronoiSimplex};

#[path = "common/reference.rs"]
mod reference;
use reference::{meet, reference_gap, sub, D2};

fn main() {
    let corpus = Corpus::parse(SCENES_BIN).expect("the committed corpus parses");
    let mut buf = [[0.0f32; 3]; MAX_POINTS];
    let mut gaps = Tally::default();
    let mut sweeps = Tally::default();
    let link = budge::Config::default().cluster_link_gap;
    let (mut link_wrong_gjk, mut link_wrong_exact, mut link_pairs) = (0, 0, 0);
    // Misses and false hits of sweeps: [clips, deeper].
    let (mut clips_gjk, mut clips_exact) = ([0usize; 2], [0usize; 2]);
    for record in corpus.scenes() {
        let record = record.expect("every committed scene parses");
        let Ok(mut scene) = Scene::<K, P>::new(record.bin, record.pusher) else {
            continue;
        };
        for c in record.clusters() {
            let _ = scene.add_cluster(c.decode(&mut buf));
        }
        let fs = scene.footprints();
        let bin = scene.bin();
        for (i, a) in fs.iter().enumerate() {
            let c = [a.centroid[0], a.centroid[1]];
            let mut offsets = vec![[0.0f32, 0.0]];
            let (sx, sy) = (bin.max[0] - bin.min[0], bin.max[1] - bin.min[1]);
            for u in 0..16 {
                for v in 0..16 {
                    let p = [
                        bin.min[0] + (u as f32 + 0.5) * sx / 16.0,
                        bin.min[1] + (v as f32 + 0.5) * sy / 16.0,
                    ];
                    offsets.push([p[0] - c[0], p[1] - c[1]]);
                }
            }
            for (j, b) in fs.iter().enumerate() {
                if j == i {
                    continue;
                }
                for (k, off) in offsets.iter().enumerate() {
                    let want = reference_gap(&moved(&a.hull, *off), &wide(&b.hull));
                    let old = gjk_gap(a, *off, b);
                    let new = budge::unit::gap(&scene, i, j, *off).unwrap();
                    gaps.add(old, new, Some(want));
                    if k == 0 && i < j {
                        link_pairs += 1;
                        let side = want < f64::from(link);
                        link_wrong_gjk += usize::from((old < link) != side);
                        link_wrong_exact += usize::from((new < link) != side);
                    }
                }
                for d in 0..64 {
                    let angle = core::f32::consts::TAU * d as f32 / 64.0;
                    let dir = [angle.cos(), angle.sin()];
                    let want = reference_sweep(&wide(&a.hull), &wide(&b.hull), dir);
                    let old = gjk_sweep(a, b, dir).unwrap_or(f32::INFINITY);
                    let new =
                        budge::unit::time_of_impact(&scene, i, j, dir).unwrap_or(f32::INFINITY);
                    sweeps.add(old, new, want);
                    // A miss or false hit: does the ray only clip the pair's Minkowski
                    // difference (inside it for under 0.1 mm of travel)?
                    let hb = wide(&b.hull);
                    for (got, clips) in [(old, &mut clips_gjk), (new, &mut clips_exact)] {
                        let t = match (got.is_finite(), want) {
                            (true, None) => f64::from(got),
                            (false, Some(w)) => w,
                            _ => continue,
                        };
                        let at = |s: f64| {
                            let by = [
                                (s * f64::from(dir[0])) as f32,
                                (s * f64::from(dir[1])) as f32,
                            ];
                            reference_gap(&moved(&a.hull, by), &hb)
                        };
                        let clip = at(t) <= 1e-6 && at(t + 1e-4) > 0.0;
                        clips[usize::from(!clip)] += 1;
                    }
                }
            }
        }
    }
    gaps.print("gaps (footprint i moved to each grid cell and not moved, against j)");
    sweeps.print("sweeps (footprint i along 64 directions toward j)");
    println!(
        "sweep misses or false hits where the ray is inside the difference for under 0.1 mm: \
         GJK {} (deeper {}), exact {} (deeper {})",
        clips_gjk[0], clips_gjk[1], clips_exact[0], clips_exact[1]
    );
    println!(
        "cluster links at {link} m: {link_pairs} pairs, GJK on the wrong side {link_wrong_gjk}, \
         exact {link_wrong_exact}"
    );
}

/// Errors against the f64 answer: how many are off by more than 1 um, the largest finite
/// error, and misses (one side finite, the other not).
#[derive(Default)]
struct Tally {
    count: usize,
    off_gjk: usize,
    off_exact: usize,
    worst_gjk: f64,
    worst_exact: f64,
    missed_gjk: usize,
    missed_exact: usize,
}

impl Tally {
    fn add(&mut self, old: f32, new: f32, want: Option<f64>) {
        self.count += 1;
        for (got, off, worst, missed) in [
            (
                old,
                &mut self.off_gjk,
                &mut self.worst_gjk,
                &mut self.missed_gjk,
            ),
            (
                new,
                &mut self.off_exact,
                &mut self.worst_exact,
                &mut self.missed_exact,
            ),
        ] {
            match want {
                Some(w) if got.is_finite() => {
                    let e = (f64::from(got) - w).abs();
                    *off += usize::from(e > 1e-6);
                    *worst = worst.max(e);
                }
                None if !got.is_finite() => {}
                _ => *missed += 1,
            }
        }
    }

    fn print(&self, what: &str) {
        println!(
            "{what}: {} queries; off by > 1 um: GJK {}, exact {}; largest error: GJK {:.3e} m, \
             exact {:.3e} m; misses or false hits: GJK {}, exact {}",
            self.count,
            self.off_gjk,
            self.off_exact,
            self.worst_gjk,
            self.worst_exact,
            self.missed_gjk,
            self.missed_exact
        );
    }
}

/// The core's former GJK gap (`clearance::gap` before the exact one), `a` moved by `offset`.
fn gjk_gap(a: &Footprint, offset: [f32; 2], b: &Footprint) -> f32 {
    let pos12 = Isometry2::translation(-offset[0], -offset[1]);
    let mut simplex = VoronoiSimplex::new();
    let t = -pos12.translation.vector;
    let dir = if t.norm() > 0.0 {
        t / t.norm()
    } else {
        Vector2::new(1.0, 0.0)
    };
    simplex.reset(CSOPoint::from_shapes(
        &pos12,
        &a.hull,
        &b.hull,
        &Unit::new_unchecked(dir),
    ));
    match gjk::closest_points(&pos12, &a.hull, &b.hull, f32::MAX, true, &mut simplex) {
        GJKResult::ClosestPoints(p1, p2, _) => (p2 - p1).norm(),
        _ => 0.0,
    }
}

/// The core's former GJK sweep (`clearance::time_of_impact`), from where `a` lies.
fn gjk_sweep(a: &Footprint, b: &Footprint, dir: [f32; 2]) -> Option<f32> {
    let mut simplex = VoronoiSimplex::new();
    let d = Vector2::new(-dir[0], -dir[1]);
    gjk::directional_distance(&Isometry2::identity(), &a.hull, &b.hull, &d, &mut simplex)
        .map(|(t, _, _, _)| t)
        .filter(|t| t.is_finite())
}

fn wide(h: &Hull) -> Vec<D2> {
    h.vertices()
        .iter()
        .map(|v| [f64::from(v[0]), f64::from(v[1])])
        .collect()
}

fn moved(h: &Hull, by: [f32; 2]) -> Vec<D2> {
    // The core moves the hull in f32 by its offset; the brute force takes the exact sum.
    h.vertices()
        .iter()
        .map(|v| {
            [
                f64::from(v[0]) + f64::from(by[0]),
                f64::from(v[1]) + f64::from(by[1]),
            ]
        })
        .collect()
}

fn cross(a: D2, b: D2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// f64: where the ray from `p` along `d` first meets segment `q r`.
fn ray_segment(p: D2, d: D2, q: D2, r: D2) -> Option<f64> {
    let (e, w) = (sub(r, q), sub(q, p));
    let den = cross(d, e);
    if den == 0.0 {
        if cross(w, d) != 0.0 {
            return None;
        }
        let along = |x: D2| {
            let v = sub(x, p);
            v[0] * d[0] + v[1] * d[1]
        };
        return [along(q), along(r)]
            .into_iter()
            .filter(|t| *t >= 0.0)
            .reduce(f64::min);
    }
    let (t, s) = (cross(w, e) / den, cross(w, d) / den);
    (t >= 0.0 && (0.0..=1.0).contains(&s)).then_some(t)
}

/// f64: 0 when they meet, else the earliest vertex-edge contact of `a` moving along `d`.
fn reference_sweep(a: &[D2], b: &[D2], d: [f32; 2]) -> Option<f64> {
    if meet(a, b) {
        return Some(0.0);
    }
    let d = [f64::from(d[0]), f64::from(d[1])];
    let back = [-d[0], -d[1]];
    let mut best: Option<f64> = None;
    for (p, poly, dir) in a
        .iter()
        .map(|p| (p, b, d))
        .chain(b.iter().map(|p| (p, a, back)))
    {
        for k in 0..poly.len() {
            if let Some(t) = ray_segment(*p, dir, poly[k], poly[(k + 1) % poly.len()]) {
                best = Some(best.map_or(t, |b: f64| b.min(t)));
            }
        }
    }
    best
}
