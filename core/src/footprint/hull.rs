//! The convex polygon type of every footprint and contact part, and a footprint's hull: the
//! exact one by gift wrapping, or the enclosing support polygon when that does not fit.

use nalgebra::{Point2, Vector2};
use parry2d::shape::SupportMap;

use super::wrap::wrap_into;
use super::{Survey, CONTACT_CAPACITY, HULL_CAPACITY};
use crate::geometry::{P2, V2};

/// Convex polygon in the floor plane, bin frame, metres; vertices counter-clockwise. At most
/// `N` vertices: [`HULL_CAPACITY`] for a footprint,
/// [`CONTACT_CAPACITY`](super::CONTACT_CAPACITY) for its contact part.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Hull<const N: usize = HULL_CAPACITY> {
    pub(super) vertices: heapless::Vec<[f32; 2], N>,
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

    /// Whether `p` lies strictly left of every edge: inside the hull, off its boundary. A
    /// segment or a point holds nothing. Work: one pass over the edges, stopped at the first
    /// that `p` is not left of.
    pub(crate) fn holds_strictly(&self, p: V2) -> bool {
        let next = self.vertices.iter().cycle().skip(1);
        self.vertices.len() >= 3
            && self
                .vertices
                .iter()
                .zip(next)
                .all(|(a, b)| (b[0] - a[0]) * (p.y - a[1]) - (b[1] - a[1]) * (p.x - a[0]) > 0.0)
    }

    /// Support value `max_v v · dir` (m), the hull's extent along `dir`.
    pub(crate) fn support(&self, dir: V2) -> f32 {
        self.vertices
            .iter()
            .map(|v| v[0] * dir.x + v[1] * dir.y)
            .fold(f32::NEG_INFINITY, f32::max)
    }
}

impl<const N: usize> Hull<N> {
    /// No vertices: a slot for a build to write into.
    pub(super) const EMPTY: Self = Self {
        vertices: heapless::Vec::new(),
    };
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
        let (mut hull, mut part) = (Self::EMPTY, Hull::EMPTY);
        Self::from_survey_into(points, &Survey::of(points)?, false, &mut hull, &mut part)?;
        Some(hull)
    }

    /// [`Self::from_points`] given the survey of `points` (its lowest-x point and octagon),
    /// written into `hull`; `None` when the points are all at one location. With `contact`,
    /// every point reaches the push height, and the contact part is taken from this build
    /// into `part` where it can be: the contact part's points are the hull's, so what
    /// [`Hull::inner_of_points_above_into`] would compute again is at hand: the same filter,
    /// start and wrap, whose first `CONTACT_CAPACITY + 1` steps are the hull's. Returns
    /// whether `part` was written.
    ///
    /// Stack: the candidate list lives in [`Self::wrap_filtered`]'s frame, and the support
    /// polygon (the fallback) runs after that frame is gone; both polygons are written in
    /// place, never returned and copied.
    // Not inlined into the footprint build: the frames below it take stack only while it runs.
    #[inline(never)]
    pub(super) fn from_survey_into(
        points: &[[f32; 3]],
        survey: &Survey,
        contact: bool,
        hull: &mut Self,
        part: &mut Hull<CONTACT_CAPACITY>,
    ) -> Option<bool> {
        let start = survey.start;
        let far = points.iter().any(|p| {
            let (dx, dy) = (p[0] - start[0], p[1] - start[1]);
            dx * dx + dy * dy > 1.0e-12
        });
        if !far {
            return None;
        }
        let wrapped = Self::wrap_filtered(points, survey, contact, hull, part);
        if !wrapped.exact {
            Self::support_polygon_into(points, hull);
        }
        let taken = if !contact {
            false
        } else if wrapped.filtered && wrapped.exact && hull.vertices.len() <= CONTACT_CAPACITY {
            Hull::<CONTACT_CAPACITY>::narrowed_into(hull, part)
        } else if wrapped.filtered {
            wrapped.part_taken
        } else {
            Hull::extremes_into(points.iter().map(|p| [p[0], p[1]]), part)
        };
        Some(taken)
    }

    /// The octagon filter and the wrap of its candidates (or of every point when it gives
    /// up) into `hull`; with `contact`, when the wrap leaves no exact hull of at most
    /// `CONTACT_CAPACITY` vertices, the extremes of the candidates into `part`, while the
    /// list is at hand.
    #[inline(never)]
    fn wrap_filtered(
        points: &[[f32; 3]],
        survey: &Survey,
        contact: bool,
        hull: &mut Self,
        part: &mut Hull<CONTACT_CAPACITY>,
    ) -> Wrapped {
        let start = survey.start;
        let mut kept = heapless::Vec::new();
        let filtered = survey.octagon.candidates_into(points.iter(), &mut kept);
        let exact = if filtered {
            wrap_into(kept.iter().copied(), start, hull)
        } else {
            wrap_into(points.iter().map(|p| [p[0], p[1]]), start, hull)
        };
        let small = exact && hull.vertices.len() <= CONTACT_CAPACITY;
        let part_taken =
            contact && filtered && !small && Hull::extremes_into(kept.iter().copied(), part);
        Wrapped {
            filtered,
            exact,
            part_taken,
        }
    }

    /// [`Self::support_polygon_into`] as a value.
    #[cfg(test)]
    pub(super) fn support_polygon(points: &[[f32; 3]]) -> Self {
        let mut hull = Self::EMPTY;
        Self::support_polygon_into(points, &mut hull);
        hull
    }

    /// Enclosing polygon of [`HULL_CAPACITY`] supporting lines at uniform angles, written
    /// into `out`.
    // Not inlined into the footprint build: its buffers take stack only while it runs.
    #[inline(never)]
    pub(super) fn support_polygon_into(points: &[[f32; 3]], out: &mut Self) {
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
        let vertices = &mut out.vertices;
        vertices.clear();
        for k in 0..HULL_CAPACITY {
            let (a, b) = (normals[k], normals[k + 1]);
            let (sa, sb) = (supports[k], supports[k + 1]);
            // Corner where supporting lines k and k+1 meet: solve [a; b] v = [sa; sb].
            let v = [(sa * b.y - a.y * sb) / det, (a.x * sb - b.x * sa) / det];
            // Capacity equals the loop bound, so this push cannot fail.
            let _ = vertices.push(v);
        }
    }

    /// [`wrap`](super::wrap::wrap) into a footprint's capacity.
    #[cfg(test)]
    pub(super) fn wrap(
        points: impl Iterator<Item = [f32; 2]> + Clone,
        start: [f32; 2],
    ) -> Option<Self> {
        super::wrap::wrap(points, start)
    }
}

/// What [`Hull::wrap_filtered`] did.
struct Wrapped {
    /// The octagon filter kept its candidates (it did not give up).
    filtered: bool,
    /// The wrap closed: the hull is exact.
    exact: bool,
    /// The contact part was written from the candidates.
    part_taken: bool,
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
