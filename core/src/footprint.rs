//! A cluster reduced to what planning needs: centroid, height range and floor footprint.
//!
//! The footprint is the convex hull of the cluster's points projected on the floor, held in a
//! fixed capacity of [`HULL_CAPACITY`] vertices. It implements parry2d's [`SupportMap`], so
//! parry's GJK answers distance and time-of-impact queries on it without allocating.
//!
//! Beside it each footprint keeps its contact part ([`Footprint::contact`]): a polygon inside
//! the floor projection of the points at or above the cluster's push height, the part the
//! lowered fingers can meet. The clearance checker finds the target's first contact on it.

use nalgebra::{Point2, Vector2};
use parry2d::shape::SupportMap;

use crate::config::Config;
use crate::geometry::{P2, V2};

/// Most vertices a [`Hull`] holds. A cluster whose exact hull has more is replaced by the
/// enclosing polygon of `HULL_CAPACITY` uniformly spaced supporting lines, which contains the
/// exact hull and exceeds it by at most `r * (1 / cos(pi / HULL_CAPACITY) - 1)`, about 0.5 % of
/// the cluster radius `r`: conservative for collision checking.
pub const HULL_CAPACITY: usize = 32;

/// Most vertices a contact polygon ([`Footprint::contact`]) holds. The polygon is the exact
/// hull of its points when that fits, else lies inside it (see
/// [`Hull::inner_of_points_above`]): a contact found on it comes no earlier than on the exact
/// hull.
pub const CONTACT_CAPACITY: usize = 16;
const _: () = assert!(
    CONTACT_CAPACITY <= HULL_CAPACITY,
    "a contact part fits a footprint's"
);

/// Convex polygon in the floor plane, bin frame, metres; vertices counter-clockwise. At most
/// `N` vertices: [`HULL_CAPACITY`] for a footprint, [`CONTACT_CAPACITY`] for its contact part.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Hull<const N: usize = HULL_CAPACITY> {
    vertices: heapless::Vec<[f32; 2], N>,
}

impl<const N: usize> Hull<N> {
    /// The vertices, counter-clockwise, at least one (a contact part may be a point) and at
    /// most `N`; a footprint's hull has at least two (a segment).
    pub fn vertices(&self) -> &[[f32; 2]] {
        &self.vertices
    }

    /// Signed area (m²), positive for counter-clockwise vertices; zero for a segment.
    pub fn area(&self) -> f32 {
        let next = self.vertices.iter().cycle().skip(1);
        let twice: f32 = self
            .vertices
            .iter()
            .zip(next)
            .map(|(a, b)| a[0] * b[1] - b[0] * a[1])
            .sum();
        0.5 * twice
    }

    /// Support value `max_v v · dir` (m), the hull's extent along `dir`.
    pub(crate) fn support(&self, dir: V2) -> f32 {
        self.vertices
            .iter()
            .map(|v| v[0] * dir.x + v[1] * dir.y)
            .fold(f32::NEG_INFINITY, f32::max)
    }
}

impl Hull<CONTACT_CAPACITY> {
    /// The exact hull of the floor projection of the points at or above `height` when it has
    /// at most [`CONTACT_CAPACITY`] vertices, else the polygon of their extremes along that
    /// many directions at uniform angles ([`Self::extremes`]); both have input points as
    /// corners, so they lie inside the exact hull. A single location is a point. `None` when
    /// no point reaches `height`. Gift wrapping visits only the points outside their octagon
    /// ([`wrap_candidates`]), and the extremes only those; with more than 64 of them the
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
    fn extremes(points: impl Iterator<Item = [f32; 2]>) -> Option<Self> {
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
    fn narrowed(hull: &Hull) -> Option<Self> {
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

impl Hull {
    /// Builds the hull of `points` projected on the floor by gift wrapping (Jarvis march).
    ///
    /// Gift wrapping needs no buffer beyond the output and no sort, and is output-sensitive:
    /// at most `HULL_CAPACITY + 1` wrapping steps of `points.len()` each. If the exact hull
    /// does not close within that bound (more vertices, or rounding cycling on nearly
    /// collinear points) the enclosing support polygon is used instead; see [`HULL_CAPACITY`].
    /// Returns `None` when all points project within `1e-6` m of one another.
    #[cfg(test)]
    pub(crate) fn from_points(points: &[[f32; 3]]) -> Option<Self> {
        Self::from_survey(points, &Survey::of(points)?).map(|built| built.hull)
    }

    /// [`Self::from_points`] given the survey of `points` (its lowest-x point and octagon),
    /// keeping how the hull was built for the contact part.
    fn from_survey(points: &[[f32; 3]], survey: &Survey) -> Option<HullBuild> {
        let start = survey.start;
        let far = points.iter().any(|p| {
            let (dx, dy) = (p[0] - start[0], p[1] - start[1]);
            dx * dx + dy * dy > 1.0e-12
        });
        if !far {
            return None;
        }
        let candidates = survey.octagon.candidates(points.iter());
        let wrapped = match &candidates {
            Some(c) => Self::wrap(c.iter().copied(), start),
            None => Self::wrap(points.iter().map(|p| [p[0], p[1]]), start),
        };
        let exact = wrapped.is_some();
        let hull = wrapped.unwrap_or_else(|| Self::support_polygon(points));
        Some(HullBuild {
            hull,
            exact,
            candidates,
        })
    }

    fn wrap(points: impl Iterator<Item = [f32; 2]> + Clone, start: [f32; 2]) -> Option<Self> {
        wrap(points, start)
    }

    /// Enclosing polygon of [`HULL_CAPACITY`] supporting lines at uniform angles.
    // Not inlined into the footprint build: its buffers take stack only while it runs.
    #[inline(never)]
    fn support_polygon(points: &[[f32; 3]]) -> Self {
        let step = core::f32::consts::TAU / HULL_CAPACITY as f32;
        // Line k + 1 of the last corner is at angle `step * HULL_CAPACITY`, not bitwise line 0
        // (f32 TAU is not 2 pi): HULL_CAPACITY + 1 lines, each support computed once.
        let mut normals = [V2::zeros(); HULL_CAPACITY + 1];
        let mut supports = [f32::NEG_INFINITY; HULL_CAPACITY + 1];
        for (k, n) in normals.iter_mut().enumerate() {
            *n = crate::geometry::direction(step * k as f32);
        }
        for p in points {
            for (n, s) in normals.iter().zip(supports.iter_mut()) {
                *s = s.max(p[0] * n.x + p[1] * n.y);
            }
        }
        let det = libm::sinf(step);
        let mut vertices = heapless::Vec::new();
        for k in 0..HULL_CAPACITY {
            let (a, b) = (normals[k], normals[k + 1]);
            let (sa, sb) = (supports[k], supports[k + 1]);
            // Corner where supporting lines k and k+1 meet: solve [a; b] v = [sa; sb].
            let v = [(sa * b.y - a.y * sb) / det, (a.x * sb - b.x * sa) / det];
            // Capacity equals the loop bound, so this push cannot fail.
            let _ = vertices.push(v);
        }
        Self { vertices }
    }
}

/// Gift wrapping from the hull vertex `start`: the exact hull of `points` when it closes
/// within `N` vertices, else `None`. At most `N + 1` passes over `points`.
fn wrap<const N: usize>(
    points: impl Iterator<Item = [f32; 2]> + Clone,
    start: [f32; 2],
) -> Option<Hull<N>> {
    let mut vertices = heapless::Vec::new();
    let mut current = start;
    for _ in 0..=N {
        vertices.push(current).ok()?;
        // Next vertex: every other point lies to the left of current -> next; among
        // collinear candidates take the farthest so collinear points are skipped.
        let mut rest = points.clone();
        let mut next = rest.by_ref().find(|&q| q != current)?;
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
            return Some(Hull { vertices });
        }
        current = next;
    }
    None
}

/// Most points [`wrap_candidates`] keeps: 512 B of stack. A cluster with more points outside
/// its octagon is wrapped over all its points.
const CANDIDATE_CAPACITY: usize = 64;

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
fn wrap_candidates(points: &[[f32; 3]]) -> Option<heapless::Vec<[f32; 2], CANDIDATE_CAPACITY>> {
    wrap_candidates_of(points.iter())
}

/// [`wrap_candidates`] over any pass-again iterator of points (the contact part's filter).
fn wrap_candidates_of<'a>(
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
struct Octagon {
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
    fn of(first: &[f32; 3]) -> Self {
        Self {
            best: Self::extents(first),
            corner_x: [first[0]; 8],
            corner_y: [first[1]; 8],
        }
    }

    fn add(&mut self, p: &[f32; 3]) {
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
    fn candidates<'a>(
        &self,
        points: impl Iterator<Item = &'a [f32; 3]>,
    ) -> Option<heapless::Vec<[f32; 2], CANDIDATE_CAPACITY>> {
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
            return None;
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
        let mut candidates = heapless::Vec::new();
        for p in points {
            if !edges.inside(p) {
                candidates.push([p[0], p[1]]).ok()?;
            }
        }
        Some(candidates)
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

/// What one pass over a cluster's points gathers for its footprint.
struct Survey {
    /// Sums of x, y and z, in input order.
    sum: [f32; 3],
    /// Lowest and highest z.
    bottom: f32,
    top: f32,
    /// The lowest-x (then lowest-y) point: always a hull vertex.
    start: [f32; 2],
    octagon: Octagon,
}

impl Survey {
    /// One pass over `points`; `None` when there are none.
    fn of(points: &[[f32; 3]]) -> Option<Self> {
        let first = points.first()?;
        let mut survey = Self {
            sum: [0.0; 3],
            bottom: f32::INFINITY,
            top: f32::NEG_INFINITY,
            start: [first[0], first[1]],
            octagon: Octagon::of(first),
        };
        for p in points {
            survey.sum[0] += p[0];
            survey.sum[1] += p[1];
            survey.sum[2] += p[2];
            survey.bottom = survey.bottom.min(p[2]);
            survey.top = survey.top.max(p[2]);
            let start = survey.start;
            if p[0] < start[0] || (p[0] == start[0] && p[1] < start[1]) {
                survey.start = [p[0], p[1]];
            }
            survey.octagon.add(p);
        }
        Some(survey)
    }
}

/// A footprint's hull and how it was built, which its contact part reuses when every point
/// reaches the push height.
struct HullBuild {
    hull: Hull,
    /// Whether `hull` is the exact hull (the wrap closed), not the support polygon.
    exact: bool,
    /// The octagon filter's candidates the wrap ran over; `None`: it ran over every point.
    candidates: Option<heapless::Vec<[f32; 2], CANDIDATE_CAPACITY>>,
}

impl<const N: usize> SupportMap for Hull<N> {
    fn local_support_point(&self, dir: &Vector2<f32>) -> Point2<f32> {
        let mut best = P2::origin();
        let mut best_dot = f32::NEG_INFINITY;
        for v in &self.vertices {
            let d = v[0] * dir.x + v[1] * dir.y;
            if d > best_dot {
                best_dot = d;
                best = P2::new(v[0], v[1]);
            }
        }
        best
    }
}

/// One cluster as the planner sees it (bin frame, metres).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Footprint {
    /// Mean of the cluster's points: the paper's centre-of-mass estimate (§V, §VII).
    pub centroid: [f32; 3],
    /// Lowest point's height above the floor (m).
    pub bottom_height: f32,
    /// Highest point's height above the floor (m).
    pub top_height: f32,
    /// Largest distance from the centroid's floor projection to a hull vertex (m).
    pub radius: f32,
    /// Number of points the footprint was built from.
    pub point_count: u32,
    /// Convex hull of the floor projection.
    pub hull: Hull,
    /// The push height this footprint's contact part is for (m): the one
    /// [`push_height`](crate::clearance::push_height) gives it under the scene's
    /// configuration, or its top when it is too low to push.
    pub contact_height: f32,
    /// The contact part: a polygon inside the floor projection of the points at or above
    /// `contact_height` ([`Hull::inner_of_points_above`]'s corners are points). Fingers with
    /// their tips at `contact_height` or lower meet the object no later than this polygon.
    pub contact: Hull<CONTACT_CAPACITY>,
    /// The hull's support values along -x, +x, -y, +y (m), kept because the wall distances
    /// of every free-space evaluation and carried target need them.
    axis_support: [f32; 4],
}

impl Footprint {
    /// Reduces validated, finite points (at least two) to a footprint whose contact part is
    /// for the push height `config` gives it; `None` if they all project to one floor
    /// location. Work: one pass gathering sums, heights, the wrap's start and the octagon,
    /// one filtering pass, the far-point test, and the wrap (at most `HULL_CAPACITY + 1`
    /// passes over the filter's candidates, or over every point when it gives up); when every
    /// point reaches the push height the contact part reuses them (at most 16 passes over
    /// the candidates more), else [`Hull::inner_of_points_above`] passes again. At most
    /// `O(points * (HULL_CAPACITY + CONTACT_CAPACITY))`.
    pub(crate) fn from_points(points: &[[f32; 3]], config: &Config) -> Option<Self> {
        let survey = Survey::of(points)?;
        let built = Hull::from_survey(points, &survey)?;
        let (sum, bottom, top) = (survey.sum, survey.bottom, survey.top);
        let n = points.len() as f32;
        let centroid = [sum[0] / n, sum[1] / n, sum[2] / n];
        let hull = built.hull;
        let radius = hull
            .vertices()
            .iter()
            .map(|v| crate::geometry::norm(V2::new(v[0] - centroid[0], v[1] - centroid[1])))
            .fold(0.0, f32::max);
        let contact_height = crate::clearance::height_for_top(top, config).unwrap_or(top);
        let contact = if bottom >= contact_height {
            // Every point reaches the push height (a top face, the usual segment): the
            // contact part's points are the hull's, so what `inner_of_points_above` would
            // compute again is at hand: the same filter, start and wrap, whose first
            // `CONTACT_CAPACITY + 1` steps are the hull's.
            match &built.candidates {
                Some(_) if built.exact && hull.vertices.len() <= CONTACT_CAPACITY => {
                    Hull::<CONTACT_CAPACITY>::narrowed(&hull)
                }
                Some(c) => Hull::extremes(c.iter().copied()),
                None => Hull::extremes(points.iter().map(|p| [p[0], p[1]])),
            }
        } else {
            // The highest point is at or above `contact_height` (at most `top`), so it exists.
            Hull::inner_of_points_above(points, contact_height)
        }?;
        Some(Self {
            centroid,
            bottom_height: bottom,
            top_height: top,
            radius,
            point_count: points.len() as u32,
            contact_height,
            contact,
            axis_support: [
                hull.support(V2::new(-1.0, 0.0)),
                hull.support(V2::new(1.0, 0.0)),
                hull.support(V2::new(0.0, -1.0)),
                hull.support(V2::new(0.0, 1.0)),
            ],
            hull,
        })
    }

    /// The hull's support values `[-x, +x, -y, +y]` (m): `-min x`, `max x`, `-min y`, `max y`.
    pub(crate) fn axis_support(&self) -> [f32; 4] {
        self.axis_support
    }

    /// Floor projection of the centroid.
    pub(crate) fn centre(&self) -> V2 {
        crate::geometry::xy(self.centroid)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(n: usize) -> heapless::Vec<[f32; 3], 4096> {
        // n x n grid over the unit square at 0.01 m spacing, plus heights.
        let mut pts = heapless::Vec::new();
        for i in 0..n {
            for j in 0..n {
                let _ = pts.push([i as f32 * 0.01, j as f32 * 0.01, 0.02]);
            }
        }
        pts
    }

    #[test]
    fn hull_of_grid_is_its_four_corners() {
        let pts = square(10);
        let hull = Hull::from_points(&pts).unwrap();
        assert_eq!(hull.vertices().len(), 4);
        assert!((hull.area() - 0.09 * 0.09).abs() < 1e-7);
    }

    #[test]
    fn collinear_points_give_a_segment() {
        let pts = [[0.0, 0.0, 0.0], [0.01, 0.0, 0.0], [0.02, 0.0, 0.0]];
        let hull = Hull::from_points(&pts).unwrap();
        assert_eq!(hull.vertices(), &[[0.0, 0.0], [0.02, 0.0]]);
        assert_eq!(hull.area(), 0.0);
    }

    #[test]
    fn coincident_points_have_no_hull() {
        let pts = [[0.1, 0.1, 0.0], [0.1, 0.1, 0.05]];
        assert!(Hull::from_points(&pts).is_none());
    }

    #[test]
    fn circle_with_many_vertices_falls_back_to_an_enclosing_polygon() {
        let mut pts: heapless::Vec<[f32; 3], 256> = heapless::Vec::new();
        for k in 0..200 {
            let a = k as f32 * core::f32::consts::TAU / 200.0;
            let _ = pts.push([0.05 * libm::cosf(a), 0.05 * libm::sinf(a), 0.0]);
        }
        let hull = Hull::from_points(&pts).unwrap();
        assert_eq!(hull.vertices().len(), HULL_CAPACITY);
        // Encloses every point, and exceeds the circle by less than 1 %.
        for p in &pts {
            for k in 0..64 {
                let n = crate::geometry::direction(k as f32 * 0.1);
                assert!(hull.support(n) >= p[0] * n.x + p[1] * n.y - 1e-7);
            }
        }
        for v in hull.vertices() {
            assert!(libm::sqrtf(v[0] * v[0] + v[1] * v[1]) < 0.0505);
        }
    }

    fn xy(points: &[[f32; 3]]) -> impl Iterator<Item = [f32; 2]> + Clone + '_ {
        points.iter().map(|p| [p[0], p[1]])
    }

    fn start(points: &[[f32; 3]]) -> [f32; 2] {
        let min = |a: [f32; 2], b: [f32; 2]| if (b[0], b[1]) < (a[0], a[1]) { b } else { a };
        xy(points).fold([f32::INFINITY; 2], min)
    }

    /// `n` points on a circle of radius `r` about `centre`, then `rings` inner rings of `n`.
    fn disc(centre: [f32; 2], r: f32, n: usize, rings: usize) -> heapless::Vec<[f32; 3], 256> {
        let mut pts = heapless::Vec::new();
        for ring in 0..=rings {
            let radius = r * (rings + 1 - ring) as f32 / (rings + 1) as f32;
            for k in 0..n {
                let t = (k as f32 + 0.37 * ring as f32) * core::f32::consts::TAU / n as f32;
                let p = [
                    centre[0] + radius * libm::cosf(t),
                    centre[1] + radius * libm::sinf(t),
                ];
                let _ = pts.push([p[0], p[1], 0.03]);
            }
        }
        pts
    }

    #[test]
    fn the_octagon_filter_keeps_a_grids_boundary_and_drops_its_inside() {
        // 10 x 10 grid: the octagon is the square of its corners; the 8 x 8 points off the
        // boundary lie at least 0.01 m inside it.
        let pts = square(10);
        let kept = wrap_candidates(&pts).unwrap();
        assert_eq!(kept.len(), 36);
        for p in &pts {
            let boundary = [p[0], p[1]].iter().any(|v| *v == 0.0 || *v == 9.0 * 0.01);
            assert_eq!(kept.contains(&[p[0], p[1]]), boundary, "{p:?}");
        }
    }

    #[test]
    fn the_octagon_filter_keeps_a_discs_rim_alone() {
        // The octagon of a circle's points is inscribed in it: its edges lie at least
        // r cos(22.5 deg) = 0.924 r from the centre, so the rings at 7/8 r and less are dropped.
        let pts = disc([0.2, 0.15], 0.04, 32, 7);
        let kept = wrap_candidates(&pts).unwrap();
        assert_eq!(
            &kept[..],
            &pts[..32]
                .iter()
                .map(|p| [p[0], p[1]])
                .collect::<heapless::Vec<_, 32>>()[..]
        );
        let filtered = Hull::wrap(kept.iter().copied(), start(&pts)).unwrap();
        assert_eq!(filtered, Hull::wrap(xy(&pts), start(&pts)).unwrap());
        assert_eq!(filtered.vertices().len(), 32);
    }

    #[test]
    fn the_octagon_filter_gives_up_when_it_keeps_too_many_or_has_no_inside() {
        // 100 points on a circle: all of them on the hull, more than the filter holds.
        assert_eq!(wrap_candidates(&disc([0.2, 0.2], 0.05, 100, 0)), None);
        // Collinear points: the octagon has two corners, no inside.
        let line = [[0.1, 0.1, 0.0], [0.15, 0.1, 0.0], [0.2, 0.1, 0.0]];
        assert_eq!(wrap_candidates(&line), None);
        // A point within the margin of a corner is merged with it: a triangle's two corners
        // 5 um apart leave two distinct corners, no inside.
        let sliver = [[0.1, 0.1, 0.0], [0.3, 0.1, 0.0], [0.3, 0.100005, 0.0]];
        assert_eq!(wrap_candidates(&sliver), None);
    }

    #[test]
    fn a_point_within_the_margin_inside_the_octagon_is_kept() {
        // Square 0.1 m, one point 5 um inside its bottom edge (kept), one 20 um (dropped).
        let pts = [
            [0.0, 0.0, 0.0],
            [0.1, 0.0, 0.0],
            [0.1, 0.1, 0.0],
            [0.0, 0.1, 0.0],
            [0.05, 0.000005, 0.0],
            [0.05, 0.00002, 0.0],
        ];
        let kept = wrap_candidates(&pts).unwrap();
        assert_eq!(
            &kept[..],
            &[
                [0.0, 0.0],
                [0.1, 0.0],
                [0.1, 0.1],
                [0.0, 0.1],
                [0.05, 0.000005]
            ]
        );
    }

    #[test]
    fn the_filtered_wrap_finds_the_hull_of_all_points() {
        // Random clouds (uniform squares, discs, thin slivers, far from the origin): the hull
        // over the kept points is the hull over all points, and every dropped point is
        // strictly inside it.
        use rand_core::{RngCore, SeedableRng};
        let mut rng = rand_pcg::Pcg32::seed_from_u64(18);
        let mut unit = move || (rng.next_u32() >> 8) as f32 / (1u32 << 24) as f32;
        let mut filtered = 0;
        for case in 0..400 {
            let n = 3 + (unit() * 250.0) as usize;
            let origin = if case % 4 == 3 {
                [120.0, -90.0]
            } else {
                [0.2, 0.1]
            };
            let (sx, sy) = (0.01 + 0.2 * unit(), [0.0001, 0.01, 0.2][case % 3]);
            let round = case % 2 == 0;
            let mut pts: heapless::Vec<[f32; 3], 256> = heapless::Vec::new();
            for _ in 0..n {
                let (u, v) = (unit() - 0.5, unit() - 0.5);
                let (u, v) = if round && u * u + v * v > 0.25 {
                    (0.5 * u, 0.5 * v)
                } else {
                    (u, v)
                };
                let _ = pts.push([origin[0] + sx * u, origin[1] + sy * v, 0.02]);
            }
            let all = Hull::wrap(xy(&pts), start(&pts));
            let Some(kept) = wrap_candidates(&pts) else {
                continue;
            };
            filtered += 1;
            assert_eq!(
                Hull::wrap(kept.iter().copied(), start(&pts)),
                all,
                "case {case}"
            );
            if let Some(hull) = all {
                let v = hull.vertices();
                for p in pts.iter().filter(|p| !kept.contains(&[p[0], p[1]])) {
                    for (i, a) in v.iter().enumerate() {
                        let b = v[(i + 1) % v.len()];
                        let cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
                        assert!(cross > 0.0, "case {case}: dropped {p:?} not inside");
                    }
                }
            }
        }
        assert!(filtered > 200, "{filtered}");
    }

    #[test]
    fn the_support_polygon_has_its_corners_on_the_supporting_lines() {
        // 64 points on a circle of radius 0.05, every other one on a supporting line's
        // normal: each corner lies where lines k and k + 1 at angles k tau / 32 meet,
        // r / cos(pi / 32) from the centre, at angle (k + 1/2) tau / 32.
        let pts = disc([0.0, 0.0], 0.05, 64, 0);
        let hull = Hull::support_polygon(&pts);
        let step = core::f32::consts::TAU / HULL_CAPACITY as f32;
        let corner = 0.05 / libm::cosf(0.5 * step);
        for (k, v) in hull.vertices().iter().enumerate() {
            let t = (k as f32 + 0.5) * step;
            let expected = [corner * libm::cosf(t), corner * libm::sinf(t)];
            let error = libm::hypotf(v[0] - expected[0], v[1] - expected[1]);
            assert!(error < 1e-6, "corner {k}: {v:?} against {expected:?}");
        }
    }

    #[test]
    fn footprint_statistics() {
        let pts = [
            [0.0, 0.0, 0.01],
            [0.02, 0.0, 0.03],
            [0.02, 0.02, 0.02],
            [0.0, 0.02, 0.02],
        ];
        let f = Footprint::from_points(&pts, &Config::default()).unwrap();
        assert_eq!(f.centroid, [0.01, 0.01, 0.02]);
        assert_eq!(f.bottom_height, 0.01);
        assert_eq!(f.top_height, 0.03);
        assert!((f.radius - libm::sqrtf(2.0) * 0.01).abs() < 1e-7);
        assert_eq!(f.hull.vertices().len(), 4);
    }

    #[test]
    fn the_contact_part_is_inside_the_hull_of_the_points_at_or_above_its_height() {
        // A cone of rings of 24 points: radius shrinks with height. Each contact part (24
        // vertices, more than fit: the extremes along 16 directions) has its corners among
        // the points at or above its height, and falls short of their hull by at most
        // r (1 - cos 15 deg) = 3.4 % of their radius (chosen corners at most 30 deg apart).
        let mut pts: heapless::Vec<[f32; 3], 256> = heapless::Vec::new();
        for ring in 0..8 {
            let (r, z) = (0.05 - 0.005 * ring as f32, 0.01 * ring as f32);
            for k in 0..24 {
                let t = (k as f32 + 0.3 * ring as f32) * core::f32::consts::TAU / 24.0;
                let _ = pts.push([0.2 + r * libm::cosf(t), 0.2 + r * libm::sinf(t), z]);
            }
        }
        for height in [0.0, 0.025, 0.045, 0.065] {
            let part = Hull::inner_of_points_above(&pts, height).unwrap();
            let above: heapless::Vec<[f32; 3], 256> =
                pts.iter().copied().filter(|p| p[2] >= height).collect();
            let r = 0.05 - 0.5 * libm::ceilf(height / 0.01 - 1e-4) * 0.01;
            for v in part.vertices() {
                assert!(above.iter().any(|p| [p[0], p[1]] == *v), "{v:?}");
            }
            for k in 0..64 {
                let n = crate::geometry::direction(k as f32 * 0.1);
                let exact = above
                    .iter()
                    .map(|p| p[0] * n.x + p[1] * n.y)
                    .fold(f32::NEG_INFINITY, f32::max);
                let s = part.support(n);
                assert!(s <= exact + 1e-7 && s >= exact - 0.035 * r, "{height} {k}");
            }
        }
        assert_eq!(Hull::inner_of_points_above(&pts, 0.08), None);
        // One point at the top: a point.
        let peak = [[0.1, 0.1, 0.0], [0.2, 0.1, 0.0], [0.15, 0.15, 0.05]];
        let part = Hull::inner_of_points_above(&peak, 0.03).unwrap();
        assert_eq!(part.vertices(), &[[0.15, 0.15]]);
    }

    #[test]
    fn a_contact_part_taken_from_the_hull_build_is_the_one_built_from_its_points() {
        // Every point at or above the push height: the footprint reuses its hull's filter and
        // wrap for the contact part. It must be what the filtered build gives, on boxes
        // (hulls of at most 16 vertices), noisy discs (more: the extremes) and rims of more
        // points than the octagon filter keeps (no filter: extremes over every point).
        use rand_core::{RngCore, SeedableRng};
        let mut rng = rand_pcg::Pcg32::seed_from_u64(16);
        let mut unit = move || (rng.next_u32() >> 8) as f32 / (1u32 << 24) as f32;
        let config = Config::default();
        let mut shapes = [0usize; 3];
        for case in 0..120 {
            let mut pts: heapless::Vec<[f32; 3], 256> = heapless::Vec::new();
            let centre = [0.1 + 0.3 * unit(), 0.1 + 0.2 * unit()];
            let noise = [0.0, 1.0e-4, 1.0e-3][case % 3];
            let top = 0.03 + 0.05 * unit();
            let n = match case % 4 {
                0 | 1 => 100 + (unit() * 156.0) as usize,
                _ => 256,
            };
            for k in 0..n {
                let (u, v) = match case % 4 {
                    // A rotated box's top grid.
                    0 | 1 => (unit() - 0.5, unit() - 0.5),
                    // Rings of 32 (a disc), or one rim of 256 points.
                    2 => {
                        let (ring, at) = ((k / 32) as f32 + 1.0, (k % 32) as f32);
                        let t = (at + 0.37 * ring) * core::f32::consts::TAU / 32.0;
                        (0.0625 * ring * libm::cosf(t), 0.0625 * ring * libm::sinf(t))
                    }
                    _ => {
                        let t = k as f32 * core::f32::consts::TAU / 256.0;
                        (0.5 * libm::cosf(t), 0.5 * libm::sinf(t))
                    }
                };
                let jitter = |unit: &mut dyn FnMut() -> f32| noise * (2.0 * unit() - 1.0);
                let (dx, dy) = (jitter(&mut unit), jitter(&mut unit));
                let dz = jitter(&mut unit);
                let _ = pts.push([
                    centre[0] + 0.06 * u + dx,
                    centre[1] + 0.04 * v + dy,
                    top + dz,
                ]);
            }
            let f = Footprint::from_points(&pts, &config).unwrap();
            assert!(f.bottom_height >= f.contact_height, "case {case}");
            let built = Hull::inner_of_points_above(&pts, f.contact_height).unwrap();
            assert_eq!(f.contact, built, "case {case}");
            let wrapped = wrap_candidates(&pts).is_some();
            let index = if !wrapped {
                2
            } else {
                usize::from(f.hull.vertices().len() > CONTACT_CAPACITY)
            };
            shapes[index] += 1;
        }
        // Each of the three ways the contact part is taken is exercised.
        assert!(shapes.iter().all(|&s| s > 5), "{shapes:?}");
    }

    #[test]
    fn a_footprints_contact_part_is_for_its_push_height() {
        // Box 4 cm tall with its top at 4 cm and a flange at 5 mm: push height 2 cm.
        let pts = [
            [0.10, 0.10, 0.04],
            [0.14, 0.10, 0.04],
            [0.14, 0.14, 0.04],
            [0.10, 0.14, 0.04],
            [0.02, 0.10, 0.005],
            [0.02, 0.14, 0.005],
        ];
        let f = Footprint::from_points(&pts, &Config::default()).unwrap();
        assert_eq!(f.contact_height, 0.02);
        assert_eq!(f.contact.vertices().len(), 4);
        assert!((f.contact.area() - 0.04 * 0.04).abs() < 1e-7);
        assert!((f.hull.area() - 0.12 * 0.04).abs() < 1e-7);
        // Too low to push (top 1 cm): the contact part is its top.
        let low = [[0.1, 0.1, 0.0], [0.2, 0.1, 0.01], [0.2, 0.2, 0.01]];
        let f = Footprint::from_points(&low, &Config::default()).unwrap();
        assert_eq!(f.contact_height, 0.01);
        assert_eq!(f.contact.vertices(), &[[0.2, 0.1], [0.2, 0.2]]);
    }
}
