//! The contact part's polygon: inside the floor projection of a cluster's points at or above
//! its push height, so a contact found on it comes no earlier than on the exact hull.

use super::wrap::{wrap_into, Octagon};
use super::{Hull, CONTACT_CAPACITY};
use crate::geometry::V2;

impl Hull<CONTACT_CAPACITY> {
    /// [`Self::inner_of_points_above_into`] as a value.
    #[cfg(test)]
    pub(crate) fn inner_of_points_above(points: &[[f32; 3]], height: f32) -> Option<Self> {
        let mut part = Self::EMPTY;
        Self::inner_of_points_above_into(points, height, &mut part).then_some(part)
    }

    /// Writes into `out` the exact hull of the floor projection of the points at or above
    /// `height` when it has at most [`CONTACT_CAPACITY`] vertices, else the polygon of their
    /// extremes along that many directions at uniform angles ([`Self::extremes_into`]); both
    /// have input points as corners, so they lie inside the exact hull. A single location is
    /// a point. False when no point reaches `height`. Gift wrapping visits only the points
    /// outside their octagon ([`wrap_candidates`](super::wrap::wrap_candidates)), and the
    /// extremes only those; with more than 64 of them the extremes of all are taken. Work: at
    /// most `points * (CONTACT_CAPACITY + 3) + 64 * (2 * CONTACT_CAPACITY + 1)` point visits.
    // Not inlined into the footprint build: its buffers take stack only while it runs.
    #[inline(never)]
    pub(super) fn inner_of_points_above_into(
        points: &[[f32; 3]],
        height: f32,
        out: &mut Self,
    ) -> bool {
        let above = points.iter().filter(move |p| p[2] >= height);
        let Some(first) = above.clone().next() else {
            return false;
        };
        // One pass for the wrap's start (lowest x, then lowest y) and the octagon.
        let mut start = [f32::INFINITY; 2];
        let mut octagon = Octagon::of(first);
        for p in above.clone() {
            if p[0] < start[0] || (p[0] == start[0] && p[1] < start[1]) {
                start = [p[0], p[1]];
            }
            octagon.add(p);
        }
        // Every hull vertex, so every extreme point, is a candidate. More than 64 points
        // outside the octagon: more than 16 hull vertices, most likely, so no wrap.
        let mut kept = heapless::Vec::new();
        if octagon.candidates_into(above.clone(), &mut kept) {
            wrap_into(kept.iter().copied(), start, out)
                || Self::extremes_into(kept.iter().copied(), out)
        } else {
            Self::extremes_into(above.map(|p| [p[0], p[1]]), out)
        }
    }

    /// The polygon of the extremes of `points` along [`CONTACT_CAPACITY`] uniformly spaced
    /// directions, in counter-clockwise order, consecutive equal corners merged, written
    /// into `out`; false (and `out` untouched) when there are no points. It lies inside their
    /// exact hull, by at most `r * (1 - cos(pi / 16))` (1.9 %) on a circle of radius `r`; on
    /// points that are extreme along none of the directions the gap is wider (at most `2
    /// sin(pi / 32) d`, 0.2 d, for a part of diameter `d`).
    // Not inlined into the footprint build: its buffers take stack only while it runs.
    #[inline(never)]
    pub(super) fn extremes_into(points: impl Iterator<Item = [f32; 2]>, out: &mut Self) -> bool {
        let step = core::f32::consts::TAU / CONTACT_CAPACITY as f32;
        let mut normals = [V2::zeros(); CONTACT_CAPACITY];
        for (k, n) in normals.iter_mut().enumerate() {
            *n = crate::geometry::direction(step * k as f32);
        }
        // Directions and corners as lanes (x apart from y), updated without branches, so the
        // host compiler keeps the 16 directions in vector registers: the same products and
        // the same strict `>` (first point wins ties) as one direction at a time.
        let normal_x = normals.map(|n| n.x);
        let normal_y = normals.map(|n| n.y);
        let mut best = [f32::NEG_INFINITY; CONTACT_CAPACITY];
        let mut corner_x = [0.0f32; CONTACT_CAPACITY];
        let mut corner_y = [0.0f32; CONTACT_CAPACITY];
        let mut any = false;
        for p in points {
            any = true;
            for k in 0..CONTACT_CAPACITY {
                let d = p[0] * normal_x[k] + p[1] * normal_y[k];
                let better = d > best[k];
                best[k] = if better { d } else { best[k] };
                corner_x[k] = if better { p[0] } else { corner_x[k] };
                corner_y[k] = if better { p[1] } else { corner_y[k] };
            }
        }
        if !any {
            return false;
        }
        // The extremes along directions in counter-clockwise order are hull vertices in
        // counter-clockwise order (one vertex may be extreme along several directions).
        let vertices = &mut out.vertices;
        vertices.clear();
        for c in corner_x.into_iter().zip(corner_y).map(|(x, y)| [x, y]) {
            if vertices.last() != Some(&c) {
                // At most one corner per direction, so this push cannot fail.
                let _ = vertices.push(c);
            }
        }
        while vertices.len() > 1 && vertices.first() == vertices.last() {
            vertices.pop();
        }
        true
    }

    /// A hull of at most [`CONTACT_CAPACITY`] vertices copied into `out`, a contact part's
    /// capacity; false when it has more.
    pub(super) fn narrowed_into(hull: &Hull, out: &mut Self) -> bool {
        out.vertices.clear();
        hull.vertices.iter().all(|v| out.vertices.push(*v).is_ok())
    }
}
