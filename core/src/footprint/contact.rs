//! The contact part's polygon: inside the floor projection of a cluster's points at or above
//! its push height, so a contact found on it comes no earlier than on the exact hull.

use super::wrap::{wrap, wrap_candidates_of};
use super::{Hull, CONTACT_CAPACITY};
use crate::geometry::V2;

impl Hull<CONTACT_CAPACITY> {
    /// The exact hull of the floor projection of the points at or above `height` when it has
    /// at most [`CONTACT_CAPACITY`] vertices, else the polygon of their extremes along that
    /// many directions at uniform angles ([`Self::extremes`]); both have input points as
    /// corners, so they lie inside the exact hull. A single location is a point. `None` when
    /// no point reaches `height`. Gift wrapping visits only the points outside their octagon
    /// ([`wrap_candidates`](super::wrap::wrap_candidates)), and the extremes only those; with more than 64 of them the
    /// extremes of all are taken. Work: at most `points * (CONTACT_CAPACITY + 3) + 64 * (2 *
    /// CONTACT_CAPACITY + 1)` point visits.
    // Not inlined into the footprint build: its buffers take stack only while it runs.
    #[inline(never)]
    pub(crate) fn inner_of_points_above(points: &[[f32; 3]], height: f32) -> Option<Self> {
        let above = points.iter().filter(move |p| p[2] >= height);
        let mut start = [f32::INFINITY; 2];
        for p in above.clone() {
            if p[0] < start[0] || (p[0] == start[0] && p[1] < start[1]) {
                start = [p[0], p[1]];
            }
        }
        if !start[0].is_finite() {
            return None;
        }
        // Every hull vertex, so every extreme point, is a candidate. More than 64 points
        // outside the octagon: more than 16 hull vertices, most likely, so no wrap.
        match wrap_candidates_of(above.clone()) {
            Some(c) => wrap(c.iter().copied(), start).or_else(|| Self::extremes(c.iter().copied())),
            None => Self::extremes(above.map(|p| [p[0], p[1]])),
        }
    }

    /// The polygon of the extremes of `points` (at least one) along [`CONTACT_CAPACITY`]
    /// uniformly spaced directions, in counter-clockwise order, consecutive equal corners
    /// merged. It lies inside their exact hull, by at most `r * (1 - cos(pi / 16))` (1.9 %)
    /// on a circle of radius `r`; on points that are extreme along none of the directions
    /// the gap is wider (at most `2 sin(pi / 32) d`, 0.2 d, for a part of diameter `d`).
    // Not inlined into the footprint build: its buffers take stack only while it runs.
    #[inline(never)]
    pub(super) fn extremes(points: impl Iterator<Item = [f32; 2]>) -> Option<Self> {
        let step = core::f32::consts::TAU / CONTACT_CAPACITY as f32;
        let mut normals = [V2::zeros(); CONTACT_CAPACITY];
        for (k, n) in normals.iter_mut().enumerate() {
            *n = crate::geometry::direction(step * k as f32);
        }
        let mut best = [f32::NEG_INFINITY; CONTACT_CAPACITY];
        let mut corners = [[0.0f32; 2]; CONTACT_CAPACITY];
        let mut any = false;
        for p in points {
            any = true;
            for ((n, b), c) in normals.iter().zip(best.iter_mut()).zip(corners.iter_mut()) {
                let d = p[0] * n.x + p[1] * n.y;
                if d > *b {
                    (*b, *c) = (d, p);
                }
            }
        }
        if !any {
            return None;
        }
        // The extremes along directions in counter-clockwise order are hull vertices in
        // counter-clockwise order (one vertex may be extreme along several directions).
        let mut vertices: heapless::Vec<[f32; 2], CONTACT_CAPACITY> = heapless::Vec::new();
        for c in corners {
            if vertices.last() != Some(&c) {
                // At most one corner per direction, so this push cannot fail.
                let _ = vertices.push(c);
            }
        }
        while vertices.len() > 1 && vertices.first() == vertices.last() {
            vertices.pop();
        }
        Some(Self { vertices })
    }

    /// A hull of at most [`CONTACT_CAPACITY`] vertices in a contact part's capacity; `None`
    /// when it has more.
    pub(super) fn narrowed(hull: &Hull) -> Option<Self> {
        let mut vertices = heapless::Vec::new();
        for v in &hull.vertices {
            vertices.push(*v).ok()?;
        }
        Some(Self { vertices })
    }

    /// The same polygon in a footprint's capacity, so the clearance checker's GJK runs on one
    /// shape type (one instance of parry's code in flash, not two).
    pub(crate) fn widened(&self) -> Hull {
        let mut vertices = heapless::Vec::new();
        for v in &self.vertices {
            // CONTACT_CAPACITY <= HULL_CAPACITY, so this push cannot fail.
            let _ = vertices.push(*v);
        }
        Hull { vertices }
    }
}
