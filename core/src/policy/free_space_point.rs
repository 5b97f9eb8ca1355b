//! §V's free-space point, shared by boundary shear, free space and cluster diffusion: the
//! point p_i of the bin that maximises the clearance of object `i` minus `λ |p - c_i|²`.

use super::Context;
use crate::clearance;
use crate::config::Proximity;
use crate::geometry::{clamp, norm, shift, V2};

impl<const K: usize, const P: usize> Context<'_, K, P> {
    /// §V: the free-space point p_i of cluster `i`, maximising the minimum distance from the
    /// object to the other objects and the walls minus `λ |p - c_i|²`.
    ///
    /// Search: a `G x G` grid of cell centres over the bin, then `R` refinements of 5 x 5
    /// points around the best at a quarter of the previous spacing: `G² + 25 R` evaluations,
    /// each at most `n` distances (GJKs in footprint mode, pruned by bounding circles).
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
        let mut best = (c, self.free_space_score(i, c, f32::NEG_INFINITY));
        for a in 0..g {
            for b in 0..g {
                let p = cell(a, b);
                let s = self.free_space_score(i, p, best.1);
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
                    let s = self.free_space_score(i, p, best.1);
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
    /// In footprint mode two bounds spare GJKs without changing a result: the gap to another
    /// object is at most the distance between the centroids (each lies in its hull), so the
    /// nearest centroid bounds the score from above before any GJK; and a GJK is skipped when
    /// the bounding circles or the axis-aligned boxes already keep the gap at or above the
    /// clearance. The nearest object is measured first, as it lowers the clearance most.
    fn free_space_score(&self, i: usize, p: V2, bar: f32) -> f32 {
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
        // GJK stops within a relative 1.1e-3 of the gap; 1 % more bounds its answer too.
        let above = libm::sqrtf(d2) * GJK_UPPER_FACTOR + PRUNE_SLACK;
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
            clear = clear.min(clearance::gap(&shift(-offset), &f.hull, &o.hull));
        }
        clear - penalty
    }
}

/// Slack (m) on the bounds that skip a GJK, above the rounding of the bounds themselves.
const PRUNE_SLACK: f32 = 1.0e-5;

/// Factor on a centroid distance that keeps it above the GJK gap it bounds.
const GJK_UPPER_FACTOR: f32 = 1.01;
