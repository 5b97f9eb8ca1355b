//! A cluster reduced to what planning needs: centroid, height range and floor footprint.
//!
//! The footprint is the convex hull of the cluster's points projected on the floor, held in a
//! fixed capacity of [`HULL_CAPACITY`] vertices. It implements parry2d's [`SupportMap`], so
//! parry's GJK answers distance and time-of-impact queries on it without allocating.

use nalgebra::{Point2, Vector2};
use parry2d::shape::SupportMap;

use crate::geometry::{P2, V2};

/// Most vertices a [`Hull`] holds. A cluster whose exact hull has more is replaced by the
/// enclosing polygon of `HULL_CAPACITY` uniformly spaced supporting lines, which contains the
/// exact hull and exceeds it by at most `r * (1 / cos(pi / HULL_CAPACITY) - 1)`, about 0.5 % of
/// the cluster radius `r`: conservative for collision checking.
pub const HULL_CAPACITY: usize = 32;

/// Convex polygon in the floor plane, bin frame, metres; vertices counter-clockwise.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Hull {
    vertices: heapless::Vec<[f32; 2], HULL_CAPACITY>,
}

impl Hull {
    /// The vertices, counter-clockwise, at least two (a segment) and at most [`HULL_CAPACITY`].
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

    /// Builds the hull of `points` projected on the floor by gift wrapping (Jarvis march).
    ///
    /// Gift wrapping needs no buffer beyond the output and no sort, and is output-sensitive:
    /// at most `HULL_CAPACITY + 1` wrapping steps of `points.len()` each. If the exact hull
    /// does not close within that bound (more vertices, or rounding cycling on nearly
    /// collinear points) the enclosing support polygon is used instead; see [`HULL_CAPACITY`].
    /// Returns `None` when all points project within `1e-6` m of one another.
    pub(crate) fn from_points(points: &[[f32; 3]]) -> Option<Self> {
        let first = points.first()?;
        // Lowest-x (then lowest-y) point is always a hull vertex.
        let mut start = [first[0], first[1]];
        for p in points {
            if p[0] < start[0] || (p[0] == start[0] && p[1] < start[1]) {
                start = [p[0], p[1]];
            }
        }
        let far = points.iter().any(|p| {
            let (dx, dy) = (p[0] - start[0], p[1] - start[1]);
            dx * dx + dy * dy > 1.0e-12
        });
        if !far {
            return None;
        }
        Some(Self::wrap(points, start).unwrap_or_else(|| Self::support_polygon(points)))
    }

    fn wrap(points: &[[f32; 3]], start: [f32; 2]) -> Option<Self> {
        let mut vertices = heapless::Vec::new();
        let mut current = start;
        for _ in 0..=HULL_CAPACITY {
            vertices.push(current).ok()?;
            // Next vertex: every other point lies to the left of current -> next; among
            // collinear candidates take the farthest so collinear points are skipped.
            let mut next: Option<[f32; 2]> = None;
            for p in points {
                let q = [p[0], p[1]];
                if q == current {
                    continue;
                }
                let Some(n) = next else {
                    next = Some(q);
                    continue;
                };
                let (ax, ay) = (n[0] - current[0], n[1] - current[1]);
                let (bx, by) = (q[0] - current[0], q[1] - current[1]);
                let cross = ax * by - ay * bx;
                if cross < 0.0 || (cross == 0.0 && bx * bx + by * by > ax * ax + ay * ay) {
                    next = Some(q);
                }
            }
            let n = next?;
            if n == start {
                return Some(Self { vertices });
            }
            current = n;
        }
        None
    }

    /// Enclosing polygon of [`HULL_CAPACITY`] supporting lines at uniform angles.
    fn support_polygon(points: &[[f32; 3]]) -> Self {
        let step = core::f32::consts::TAU / HULL_CAPACITY as f32;
        let normal = |k: usize| crate::geometry::direction(step * k as f32);
        let support = |n: V2| {
            points
                .iter()
                .map(|p| p[0] * n.x + p[1] * n.y)
                .fold(f32::NEG_INFINITY, f32::max)
        };
        let det = libm::sinf(step);
        let mut vertices = heapless::Vec::new();
        for k in 0..HULL_CAPACITY {
            let (a, b) = (normal(k), normal(k + 1));
            let (sa, sb) = (support(a), support(b));
            // Corner where supporting lines k and k+1 meet: solve [a; b] v = [sa; sb].
            let v = [(sa * b.y - a.y * sb) / det, (a.x * sb - b.x * sa) / det];
            // Capacity equals the loop bound, so this push cannot fail.
            let _ = vertices.push(v);
        }
        Self { vertices }
    }
}

impl SupportMap for Hull {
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
    /// The hull's support values along -x, +x, -y, +y (m), kept because the wall distances
    /// of every free-space evaluation and carried target need them.
    axis_support: [f32; 4],
}

impl Footprint {
    /// Reduces validated, finite points (at least two) to a footprint; `None` if they all
    /// project to one floor location. Work: `O(points * HULL_CAPACITY)`.
    pub(crate) fn from_points(points: &[[f32; 3]]) -> Option<Self> {
        let hull = Hull::from_points(points)?;
        let mut sum = [0.0f32; 3];
        let mut bottom = f32::INFINITY;
        let mut top = f32::NEG_INFINITY;
        for p in points {
            sum[0] += p[0];
            sum[1] += p[1];
            sum[2] += p[2];
            bottom = bottom.min(p[2]);
            top = top.max(p[2]);
        }
        let n = points.len() as f32;
        let centroid = [sum[0] / n, sum[1] / n, sum[2] / n];
        let radius = hull
            .vertices()
            .iter()
            .map(|v| crate::geometry::norm(V2::new(v[0] - centroid[0], v[1] - centroid[1])))
            .fold(0.0, f32::max);
        Some(Self {
            centroid,
            bottom_height: bottom,
            top_height: top,
            radius,
            point_count: points.len() as u32,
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

    #[test]
    fn footprint_statistics() {
        let pts = [
            [0.0, 0.0, 0.01],
            [0.02, 0.0, 0.03],
            [0.02, 0.02, 0.02],
            [0.0, 0.02, 0.02],
        ];
        let f = Footprint::from_points(&pts).unwrap();
        assert_eq!(f.centroid, [0.01, 0.01, 0.02]);
        assert_eq!(f.bottom_height, 0.01);
        assert_eq!(f.top_height, 0.03);
        assert!((f.radius - libm::sqrtf(2.0) * 0.01).abs() < 1e-7);
        assert_eq!(f.hull.vertices().len(), 4);
    }
}
