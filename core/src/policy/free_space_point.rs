//! §V's free-space point, shared by boundary shear, free space and cluster diffusion: the
//! point p_i of the bin that maximises the clearance of object `i` minus `λ |p - c_i|²`.

use super::Context;
use crate::clearance::Nearby;
use crate::config::Proximity;
use crate::geometry::{clamp, norm, LENGTH_EPS, V2};
use parry2d::shape::SupportMap;

impl<const K: usize, const P: usize> Context<'_, K, P> {
    /// §V: the free-space point p_i of cluster `i`, maximising the minimum distance from the
    /// object to the other objects and the walls minus `λ |p - c_i|²`.
    ///
    /// Search: a `G x G` grid of cell centres over the bin, then `R` refinements of 5 x 5
    /// points around the best at a quarter of the previous spacing: `G² + 25 R` evaluations,
    /// each at most `n` distances (in footprint mode exact gaps, each a Minkowski difference
    /// unless the last one measured is the same pair's, and a pass over its edges; pruned by
    /// bounding circles, boxes and the centre line).
    pub(crate) fn free_space_point(&self, i: usize) -> Option<V2> {
        let f = self.scene.footprints().get(i)?;
        let bin = self.scene.bin();
        let c = f.centre();
        let g = self.config.free_space_grid;
        let [sx, sy] = bin.size();
        let (mut step_x, mut step_y) = (sx / f32::from(g), sy / f32::from(g));
        let cell = |a: u16, b: u16| {
            V2::new(
                bin.min[0] + (f32::from(a) + 0.5) * step_x,
                bin.min[1] + (f32::from(b) + 0.5) * step_y,
            )
        };
        let mut near = Nearby::EMPTY;
        near.set(&f.hull);
        let mut best = (c, self.free_space_score(i, c, f32::NEG_INFINITY, &mut near));
        for a in 0..g {
            for b in 0..g {
                let p = cell(a, b);
                let s = self.free_space_score(i, p, best.1, &mut near);
                if s > best.1 {
                    best = (p, s);
                }
            }
        }
        for _ in 0..self.config.free_space_refinements {
            step_x *= 0.25;
            step_y *= 0.25;
            let centre = best.0;
            for a in -2i16..=2 {
                for b in -2i16..=2 {
                    let p = V2::new(
                        clamp(centre.x + f32::from(a) * step_x, bin.min[0], bin.max[0]),
                        clamp(centre.y + f32::from(b) * step_y, bin.min[1], bin.max[1]),
                    );
                    let s = self.free_space_score(i, p, best.1, &mut near);
                    if s > best.1 {
                        best = (p, s);
                    }
                }
            }
        }
        Some(best.0)
    }

    /// Unit vector from cluster `i`'s centroid toward its free-space point, and the distance
    /// to it; `None` when the object already sits on its free-space point (within 1 mm).
    pub(crate) fn free_space_direction(&self, i: usize) -> Option<(V2, f32)> {
        let c = self.scene.footprints().get(i)?.centre();
        let p = self.free_space_point(i)?;
        let d = norm(p - c);
        (d > 0.001).then(|| ((p - c) / d, d))
    }

    /// Gap (m) between footprint `f` moved by `offset` and the nearest wall.
    fn wall_clearance(&self, f: &crate::Footprint, offset: V2) -> f32 {
        let bin = self.scene.bin();
        let [lo_x, hi_x, lo_y, hi_y] = f.axis_support();
        (-lo_x + offset.x - bin.min[0])
            .min(bin.max[0] - hi_x - offset.x)
            .min(-lo_y + offset.y - bin.min[1])
            .min(bin.max[1] - hi_y - offset.y)
    }

    /// `clearance(p) - λ |p - c_i|²`, the objective of the free-space point; or, as soon as
    /// the score cannot exceed `bar`, a value at most `bar`. The clearance only falls as
    /// objects are visited, so stopping early never changes which point wins (the search
    /// keeps a point only when it beats the best strictly), and the winner's score is
    /// computed in full.
    ///
    /// In footprint mode two bounds spare gaps without changing a result: the gap to another
    /// object is at most the distance between the centroids (each lies in its hull), so the
    /// nearest centroid bounds the score from above before any gap; and a gap is skipped when
    /// the bounding circles or the axis-aligned boxes already keep it at or above the
    /// clearance, or when the two hulls' separation along the line between their centres
    /// does (a gap is never below any separation). The nearest object is measured first, as
    /// it lowers the clearance most. `near` keeps the last few pairs' Minkowski differences.
    fn free_space_score(&self, i: usize, p: V2, bar: f32, near: &mut Nearby) -> f32 {
        let fs = self.scene.footprints();
        let Some(f) = fs.get(i) else {
            return f32::NEG_INFINITY;
        };
        let bin = self.scene.bin();
        let offset = p - f.centre();
        let penalty = self.config.free_space_lambda * offset.norm_squared();
        if self.config.proximity == Proximity::Centroid {
            // The paper: the object is a point at its centre of mass.
            let mut clear = (p.x - bin.min[0])
                .min(bin.max[0] - p.x)
                .min(p.y - bin.min[1])
                .min(bin.max[1] - p.y);
            for (j, o) in fs.iter().enumerate() {
                if j == i {
                    continue;
                }
                if clear - penalty <= bar {
                    return clear - penalty;
                }
                clear = clear.min(norm(p - o.centre()));
            }
            return clear - penalty;
        }
        // The object's footprint moved to p: its gap to each wall.
        let [lo_x, hi_x, lo_y, hi_y] = f.axis_support();
        let mut clear = self.wall_clearance(f, offset);
        if clear - penalty <= bar {
            return clear - penalty;
        }
        let mut nearest: Option<(usize, f32)> = None;
        for (j, o) in fs.iter().enumerate() {
            let d2 = (p - o.centre()).norm_squared();
            if j != i && nearest.is_none_or(|(_, b)| d2 < b) {
                nearest = Some((j, d2));
            }
        }
        let Some((first, d2)) = nearest else {
            return clear - penalty;
        };
        let above = libm::sqrtf(d2) + PRUNE_SLACK;
        if above.min(clear) - penalty <= bar {
            return above.min(clear) - penalty;
        }
        // The footprint's box at p, [min x, max x, min y, max y].
        let moved = [
            -lo_x + offset.x,
            hi_x + offset.x,
            -lo_y + offset.y,
            hi_y + offset.y,
        ];
        let others = core::iter::once(first).chain((0..fs.len()).filter(|&j| j != i && j != first));
        for j in others {
            let Some(o) = fs.get(j) else { continue };
            if clear - penalty <= bar {
                return clear - penalty;
            }
            let between = norm(p - o.centre());
            if between - f.radius - o.radius >= clear {
                continue;
            }
            let [o_lo_x, o_hi_x, o_lo_y, o_hi_y] = o.axis_support();
            let box_gap = (-o_lo_x - moved[1])
                .max(moved[0] - o_hi_x)
                .max(-o_lo_y - moved[3])
                .max(moved[2] - o_hi_y);
            if box_gap - PRUNE_SLACK >= clear {
                continue;
            }
            // And the two hulls' extreme points along the line between the centres: their
            // separation along it (exact for the hulls: nearly the gap itself for round
            // footprints, where circles and boxes leave every gap of a stacked heap to run)
            // bounds the gap from below, and their distance from above (both are points of
            // the shapes), so the score may fall to the bar without a gap.
            if between > LENGTH_EPS {
                let axis = (o.centre() - p) / between;
                let front = f.hull.local_support_point(&axis).coords + offset;
                let rear = o.hull.local_support_point(&-axis).coords;
                let apart = rear - front;
                if apart.dot(&axis) - PRUNE_SLACK >= clear {
                    continue;
                }
                let above = (norm(apart) + PRUNE_SLACK).min(clear);
                if above - penalty <= bar {
                    return above - penalty;
                }
            }
            clear = clear.min(near.distance(j, &o.hull, offset, clear));
        }
        clear - penalty
    }
}

/// Slack (m) on the bounds that skip a gap, above the rounding of the bounds and the gaps.
const PRUNE_SLACK: f32 = 1.0e-5;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::scene::{Bin, Pusher, Scene};

    /// An axis-aligned box's top face, 5 x 5 points: its footprint is the rectangle.
    fn rect(c: [f32; 2], h: [f32; 2]) -> [[f32; 3]; 25] {
        let mut pts = [[0.0; 3]; 25];
        for (k, p) in pts.iter_mut().enumerate() {
            let (a, b) = ((k % 5) as f32 / 4.0, (k / 5) as f32 / 4.0);
            *p = [
                c[0] - h[0] + 2.0 * h[0] * a,
                c[1] - h[1] + 2.0 * h[1] * b,
                0.04,
            ];
        }
        pts
    }

    /// The objective by hand: boxes `(centre, half sizes)`, object `i` moved to `p`; its
    /// footprint (or, in centroid mode, its centroid) against the walls and the others.
    fn by_hand(bin: &Bin, boxes: &[([f32; 2], [f32; 2])], i: usize, p: V2, c: &Config) -> f32 {
        let h = if c.proximity == Proximity::Centroid {
            [0.0, 0.0]
        } else {
            boxes[i].1
        };
        let mut clear = (p.x - h[0] - bin.min[0])
            .min(bin.max[0] - h[0] - p.x)
            .min(p.y - h[1] - bin.min[1])
            .min(bin.max[1] - h[1] - p.y);
        for (_, (o, oh)) in boxes.iter().enumerate().filter(|(j, _)| *j != i) {
            let (ox, oy) = if c.proximity == Proximity::Centroid {
                (0.0, 0.0)
            } else {
                (oh[0], oh[1])
            };
            let dx = ((p.x - o[0]).abs() - h[0] - ox).max(0.0);
            let dy = ((p.y - o[1]).abs() - h[1] - oy).max(0.0);
            clear = clear.min(libm::sqrtf(dx * dx + dy * dy));
        }
        let c0 = V2::new(boxes[i].0[0], boxes[i].0[1]);
        clear - c.free_space_lambda * (p - c0).norm_squared()
    }

    /// At each point: the score with no bar is the objective by hand (to rounding), and
    /// with a bar it is that same value, bit for bit, when it beats the bar, else at most the
    /// bar (what the search relies on to stop early).
    fn scores_keep_their_contract(
        bin: Bin,
        boxes: &[([f32; 2], [f32; 2])],
        points: &[V2],
        config: &Config,
    ) {
        let mut s: Scene<8, 32> = Scene::new(bin, Pusher::default()).unwrap();
        for (c, h) in boxes {
            s.add_cluster(&rect(*c, *h)).unwrap();
        }
        let ctx = Context { scene: &s, config };
        for (i, _) in boxes.iter().enumerate() {
            for &p in points {
                let full = ctx.free_space_score(
                    i,
                    p,
                    f32::NEG_INFINITY,
                    &mut Nearby::of(&s.footprints()[i].hull),
                );
                let expected = by_hand(&bin, boxes, i, p, config);
                assert!(
                    (full - expected).abs() < 1e-6,
                    "{i} at {p:?}: {full} against {expected}"
                );
                let near = [
                    -0.2, -0.05, -0.01, -1e-3, -1e-4, -1e-6, 0.0, 1e-6, 1e-4, 1e-3, 0.01, 0.05, 0.2,
                ];
                let bars = near.map(|d| full + d);
                for bar in bars
                    .into_iter()
                    .chain([-3.0, -1.0, 0.0, 0.5, 1.0, 1.54, 1.6, 1.7, 2.0, 3.0])
                {
                    let s =
                        ctx.free_space_score(i, p, bar, &mut Nearby::of(&s.footprints()[i].hull));
                    if full > bar {
                        assert_eq!(s, full, "{i} at {p:?}, bar {bar}");
                    } else {
                        assert!(s <= bar, "{i} at {p:?}: {s} above bar {bar} (full {full})");
                    }
                }
            }
        }
    }

    #[test]
    fn a_score_is_exact_above_its_bar_and_at_most_the_bar_below_it() {
        // A bin about the origin (so p + c differs from p - c in either sign), three boxes
        // and two thin parallel plates, whose gap (centroids 10 cm apart, gap 9.96 cm) is
        // within 1 % of their centroid distance; the points include each object's
        // mirror image through the origin and points far from every object.
        let bin = Bin {
            min: [-0.5, -0.2],
            max: [0.5, 0.2],
            wall_height: 0.12,
        };
        let boxes = [
            ([-0.45, -0.15], [0.02, 0.02]),
            ([0.3, 0.0], [0.02, 0.02]),
            ([0.0, 0.1], [0.04, 0.01]),
            ([-0.2, 0.05], [0.05, 0.0001]),
            ([-0.2, -0.05], [0.05, 0.0001]),
        ];
        let mut points = heapless::Vec::<V2, 32>::new();
        for (c, _) in &boxes {
            let _ = points.push(V2::new(c[0], c[1]));
            let _ = points.push(V2::new(-c[0], -c[1]));
        }
        for p in [
            [-0.3, 0.0],
            [0.1, -0.1],
            [0.4, 0.15],
            [-0.2, 0.0],
            [0.0, 0.0],
            [0.45, -0.17],
        ] {
            let _ = points.push(V2::new(p[0], p[1]));
        }
        // At (0, 0) a small box's nearest centroid is a box's 12 cm away (gap 8 cm), but
        // its nearest footprint a long plate's end (gap 3 cm, centroid 25 cm away).
        let plate = [
            ([0.3, -0.15], [0.02, 0.02]),
            ([0.25, 0.0], [0.2, 0.005]),
            ([-0.12, 0.0], [0.02, 0.02]),
        ];
        let plate_points = [[0.0, 0.0], [0.3, -0.15], [-0.3, 0.1]].map(|p| V2::new(p[0], p[1]));
        for proximity in [Proximity::Footprint, Proximity::Centroid] {
            for lambda in [0.0, 0.5, 5.0] {
                let config = Config {
                    proximity,
                    free_space_lambda: lambda,
                    ..Config::default()
                };
                scores_keep_their_contract(bin, &boxes, &points, &config);
                scores_keep_their_contract(bin, &plate, &plate_points, &config);
            }
        }
    }

    #[test]
    fn a_gap_a_few_micrometres_under_a_bound_is_still_measured() {
        // The bounds that spare a gap keep `PRUNE_SLACK` (10 um) on the safe side: a box 8 cm
        // from a wall with a neighbour 5 um nearer than that, beside it (the boxes' gap is
        // their x gap) and corner to corner along the diagonal (the line between the centres
        // meets both corners); and two plates 4 um thick 10 cm apart, whose gap is 4 um under
        // their centroid distance.
        let bin = Bin::TOTE;
        let gap = 0.08 - 5.0e-6;
        let beside = [
            ([0.1, 0.2], [0.02, 0.02]),
            ([0.14 + gap, 0.2], [0.02, 0.02]),
        ];
        let across = 0.02 + gap * core::f32::consts::FRAC_1_SQRT_2;
        let diagonal = [
            ([0.1, 0.2], [0.02, 0.02]),
            ([0.12 + across, 0.22 + across], [0.02, 0.02]),
        ];
        let plates = [
            ([0.25, 0.15], [0.05, 2.0e-6]),
            ([0.25, 0.25], [0.05, 2.0e-6]),
        ];
        for boxes in [beside, diagonal, plates] {
            let points = boxes.map(|(c, _)| V2::new(c[0], c[1]));
            for lambda in [0.0, 0.5] {
                let config = Config {
                    free_space_lambda: lambda,
                    ..Config::default()
                };
                scores_keep_their_contract(bin, &boxes, &points, &config);
            }
        }
    }

    #[test]
    fn a_score_in_a_ten_metre_bin_keeps_its_contract() {
        // Clearances of metres and penalties above 1 (λ = 0.1, the object 5.7 m from the
        // point): a ratio of clearance to penalty is no longer below every bar a difference
        // is below.
        let bin = Bin {
            min: [0.0, 0.0],
            max: [10.0, 10.0],
            wall_height: 0.12,
        };
        // Two neighbours of the point (5, 5): 0.5 m away, and 4.8 m away (then the bound
        // from the centroid distance, 4.85 m, is a clearance too).
        let near = [([1.0, 1.0], [0.02, 0.02]), ([5.5, 5.0], [0.02, 0.02])];
        let far = [([1.0, 1.0], [0.02, 0.02]), ([9.8, 5.0], [0.02, 0.02])];
        let points = [[5.0, 5.0], [4.0, 4.0], [6.0, 6.0], [1.0, 1.0], [9.0, 9.0]];
        for boxes in [near, far] {
            for proximity in [Proximity::Footprint, Proximity::Centroid] {
                let config = Config {
                    proximity,
                    free_space_lambda: 0.1,
                    ..Config::default()
                };
                scores_keep_their_contract(
                    bin,
                    &boxes,
                    &points.map(|p| V2::new(p[0], p[1])),
                    &config,
                );
            }
        }
    }
}
