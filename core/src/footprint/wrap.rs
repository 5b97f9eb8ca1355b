//! Gift wrapping (Jarvis march) and the Akl-Toussaint octagon filter that leaves it only the
//! points near the hull's boundary to visit.

use super::Hull;

/// Gift wrapping from the hull vertex `start` into `out`: true when the exact hull of
/// `points` closes within `N` vertices, else false (and `out` holds a partial wrap). At most
/// `N + 1` passes over `points`. Written into the caller's hull, so no polygon is returned
/// and copied.
// Not inlined into the footprint build: its state takes stack only while it runs.
#[inline(never)]
pub(super) fn wrap_into<const N: usize>(
    points: impl Iterator<Item = [f32; 2]> + Clone,
    start: [f32; 2],
    out: &mut Hull<N>,
) -> bool {
    let vertices = &mut out.vertices;
    vertices.clear();
    let mut current = start;
    for _ in 0..=N {
        if vertices.push(current).is_err() {
            return false;
        }
        // Next vertex: every other point lies to the left of current -> next; among
        // collinear candidates take the farthest so collinear points are skipped.
        let mut rest = points.clone();
        let Some(mut next) = rest.by_ref().find(|&q| q != current) else {
            return false;
        };
        // `next - current`, kept rather than recomputed per point (the same values).
        let (mut ax, mut ay) = (next[0] - current[0], next[1] - current[1]);
        for q in rest {
            let (bx, by) = (q[0] - current[0], q[1] - current[1]);
            let cross = ax * by - ay * bx;
            // A point equal to `current` has cross 0 and length 0, so it is never
            // taken: the same as skipping it, without a comparison per point.
            if cross < 0.0 || (cross == 0.0 && bx * bx + by * by > ax * ax + ay * ay) {
                (next, ax, ay) = (q, bx, by);
            }
        }
        if next == start {
            return true;
        }
        current = next;
    }
    false
}

/// [`wrap_into`] as a value: the exact hull, or `None`.
#[cfg(test)]
pub(super) fn wrap<const N: usize>(
    points: impl Iterator<Item = [f32; 2]> + Clone,
    start: [f32; 2],
) -> Option<Hull<N>> {
    let mut hull = Hull::EMPTY;
    wrap_into(points, start, &mut hull).then_some(hull)
}

/// Most points [`wrap_candidates`] keeps: 512 B of stack. A cluster with more points outside
/// its octagon is wrapped over all its points.
pub(super) const CANDIDATE_CAPACITY: usize = 64;

/// How far (m) inside the octagon a point must lie to be dropped: well above the rounding of
/// the edge tests, so no point on or near the hull's boundary is dropped.
const CANDIDATE_MARGIN: f32 = 1.0e-5;

/// The points that can be hull vertices, when at most [`CANDIDATE_CAPACITY`]: those not
/// deeper than [`CANDIDATE_MARGIN`] inside the octagon of the extreme points along the eight
/// directions at multiples of 45°, in input order (Akl-Toussaint). The octagon's corners are
/// input points, so a point left of each of its edges is inside the hull (the edges wind round
/// it) and never a vertex: gift wrapping then visits, per vertex, the few points near the
/// boundary (32 of a 256-point disc) instead of all. `None` when the octagon has fewer than
/// three distinct corners or too many points lie outside it. Work: two passes over `points`.
#[cfg(test)]
pub(super) fn wrap_candidates(
    points: &[[f32; 3]],
) -> Option<heapless::Vec<[f32; 2], CANDIDATE_CAPACITY>> {
    wrap_candidates_of(points.iter())
}

/// [`wrap_candidates`] over any pass-again iterator of points (the contact part's filter).
#[cfg(test)]
pub(super) fn wrap_candidates_of<'a>(
    points: impl Iterator<Item = &'a [f32; 3]> + Clone,
) -> Option<heapless::Vec<[f32; 2], CANDIDATE_CAPACITY>> {
    let mut octagon = Octagon::of(points.clone().next()?);
    for p in points.clone() {
        octagon.add(p);
    }
    octagon.candidates(points)
}

/// The extreme points of a point set along (1, 0), (1, 1), (0, 1), (-1, 1), ... (1, -1),
/// counter-clockwise; the first point wins ties.
#[derive(Clone, Copy, Debug)]
pub(super) struct Octagon {
    best: [f32; 8],
    // The corners' x and y apart, and updated without branches below, so that the host
    // compiler can keep all eight lanes in vector registers.
    corner_x: [f32; 8],
    corner_y: [f32; 8],
}

impl Octagon {
    /// Extents along the eight directions, unnormalised.
    fn extents(p: &[f32; 3]) -> [f32; 8] {
        let (x, y) = (p[0], p[1]);
        [x, x + y, y, y - x, -x, -x - y, -y, x - y]
    }

    /// The octagon of `first` alone.
    pub(super) fn of(first: &[f32; 3]) -> Self {
        Self {
            best: Self::extents(first),
            corner_x: [first[0]; 8],
            corner_y: [first[1]; 8],
        }
    }

    // Inlined into each pass that surveys points, so its eight lanes stay in registers
    // across the pass instead of a call per point.
    #[inline(always)]
    pub(super) fn add(&mut self, p: &[f32; 3]) {
        let lanes = self
            .best
            .iter_mut()
            .zip(&mut self.corner_x)
            .zip(&mut self.corner_y);
        for (((b, x), y), e) in lanes.zip(Self::extents(p)) {
            let better = e > *b;
            *b = if better { e } else { *b };
            *x = if better { p[0] } else { *x };
            *y = if better { p[1] } else { *y };
        }
    }

    /// The points of `points` (those the octagon was built from) not deeper than
    /// [`CANDIDATE_MARGIN`] inside it, in order: see [`wrap_candidates`]. One pass.
    #[cfg(test)]
    pub(super) fn candidates<'a>(
        &self,
        points: impl Iterator<Item = &'a [f32; 3]>,
    ) -> Option<heapless::Vec<[f32; 2], CANDIDATE_CAPACITY>> {
        let mut kept = heapless::Vec::new();
        self.candidates_into(points, &mut kept).then_some(kept)
    }

    /// [`Self::candidates`] written into `kept` (emptied first), which the caller owns, so
    /// the 512-byte list is not copied out: false when the filter gives up.
    pub(super) fn candidates_into<'a>(
        &self,
        points: impl Iterator<Item = &'a [f32; 3]>,
        kept: &mut heapless::Vec<[f32; 2], CANDIDATE_CAPACITY>,
    ) -> bool {
        kept.clear();
        // An edge shorter than the margin has no direction to measure depth by: merge its
        // ends.
        let apart = |a: &[f32; 2], b: &[f32; 2]| {
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            dx * dx + dy * dy > CANDIDATE_MARGIN * CANDIDATE_MARGIN
        };
        let mut octagon: heapless::Vec<[f32; 2], 8> = heapless::Vec::new();
        for c in self
            .corner_x
            .into_iter()
            .zip(self.corner_y)
            .map(|(x, y)| [x, y])
        {
            if octagon.last().is_none_or(|last| apart(last, &c)) {
                let _ = octagon.push(c);
            }
        }
        let last_meets_first =
            |o: &[[f32; 2]]| o.first().zip(o.last()).is_some_and(|(f, l)| !apart(f, l));
        while octagon.len() > 1 && last_meets_first(&octagon) {
            octagon.pop();
        }
        if octagon.len() < 3 {
            return false;
        }
        // Edge a -> b by its left normal n (its length |b - a|) and the margin times that
        // length: p is inside by the margin when n . (p - a) > depth. Measured from a, not the
        // origin, so the rounding is relative to the cluster's extent (at most 3.5e-6 |n| over
        // a 10 m bin diagonal), not to the coordinates' magnitude.
        // Eight edges always, by lanes as the corners; missing ones (merged corners) have a
        // zero normal and a negative depth, so every point is inside them.
        let mut edges = Edges {
            from_x: [0.0; 8],
            from_y: [0.0; 8],
            normal_x: [0.0; 8],
            normal_y: [0.0; 8],
            depth: [-1.0; 8],
        };
        let ends = octagon.iter().skip(1).chain(octagon.first());
        for (k, (a, b)) in octagon.iter().zip(ends).enumerate().take(8) {
            let n = [a[1] - b[1], b[0] - a[0]];
            let length = libm::sqrtf(n[0] * n[0] + n[1] * n[1]);
            edges.set(k, *a, n, CANDIDATE_MARGIN * length);
        }
        for p in points {
            if !edges.inside(p) && kept.push([p[0], p[1]]).is_err() {
                return false;
            }
        }
        true
    }
}

/// The octagon's edges `a -> b` as lanes: start `a`, left normal `n` (of length `|b - a|`)
/// and the margin times that length.
struct Edges {
    from_x: [f32; 8],
    from_y: [f32; 8],
    normal_x: [f32; 8],
    normal_y: [f32; 8],
    depth: [f32; 8],
}

impl Edges {
    fn set(&mut self, k: usize, a: [f32; 2], n: [f32; 2], depth: f32) {
        let lanes = [
            (&mut self.from_x, a[0]),
            (&mut self.from_y, a[1]),
            (&mut self.normal_x, n[0]),
            (&mut self.normal_y, n[1]),
            (&mut self.depth, depth),
        ];
        for (lane, v) in lanes {
            if let Some(x) = lane.get_mut(k) {
                *x = v;
            }
        }
    }

    /// Whether `p` is inside every edge by its depth: `n . (p - a) > depth`. All eight
    /// tested, no early exit: the loop has no branch, so the host vectorises it.
    fn inside(&self, p: &[f32; 3]) -> bool {
        let mut inside = true;
        for k in 0..8 {
            let along = self.normal_x[k] * (p[0] - self.from_x[k])
                + self.normal_y[k] * (p[1] - self.from_y[k]);
            inside &= along > self.depth[k];
        }
        inside
    }
}
