//! Prepared object geometry: the surface triangles (for area-weighted sampling) and the
//! solid as the union of its convex pieces (for rays and collisions).
//!
//! Rays are cast on the union of the pieces, not on the surface mesh: the pieces are the
//! solid rapier simulates, and a heap's surface mesh (piece hulls with interior faces
//! removed) has holes where pieces cross, which rays would fall through.

use parry3d::bounding_volume::Aabb;
use parry3d::math::{Point, Vector};
use parry3d::shape::{ConvexPolyhedron, Shape};
use rand::Rng;

use crate::{GraspError, GraspObject};

/// Triangles smaller than this (m²) carry no sampling weight and no normal.
const MIN_TRIANGLE_AREA: f64 = 1e-14;

/// One object ready for queries, world (bin) frame, metres.
#[derive(Debug, Clone)]
pub(crate) struct PreparedObject {
    pub id: u32,
    /// Corners of each surface triangle.
    pub triangles: Vec<[Point<f32>; 3]>,
    /// Outward unit normal of each triangle (zero for degenerate ones).
    pub normals: Vec<Vector<f32>>,
    /// Cumulative triangle areas, m², for area-weighted sampling.
    pub area_cdf: Vec<f64>,
    pub pieces: Vec<ConvexPolyhedron>,
    pub piece_aabbs: Vec<Aabb>,
    /// Each piece as half-spaces `n·x ≤ d` (outward unit n).
    pub piece_planes: Vec<Vec<(Vector<f32>, f32)>>,
    /// Mass, kg.
    pub mass: f32,
    /// Centre of mass, world frame.
    pub com: Point<f32>,
    /// Characteristic length ρ (largest vertex distance from the centre of mass), metres;
    /// torques are divided by it so wrench residuals are in newtons.
    pub length_scale: f32,
}

/// A ray hit on an object's surface.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SurfaceHit {
    /// Distance along the (unit) ray, metres.
    pub toi: f32,
    pub point: Point<f32>,
    /// Outward unit normal of the hit triangle.
    pub normal: Vector<f32>,
}

/// Depth below a piece's faces (metres) from which a point counts as inside it: above
/// f32 rounding on bin-sized coordinates, far below any feature of an object.
pub(crate) const INSIDE_MARGIN: f32 = 1e-5;

/// Largest coordinate accepted, metres: far beyond any bin, small enough that areas and
/// distances stay finite in f32.
const MAX_COORD: f32 = 1.0e3;

/// Convex pieces smaller than this (m³, a 0.1 mm cube) are refused as flat.
const MIN_PIECE_VOLUME: f32 = 1e-12;

fn finite3(p: &[f32; 3]) -> bool {
    p.iter().all(|v| v.is_finite() && v.abs() <= MAX_COORD)
}

impl PreparedObject {
    pub fn new(obj: &GraspObject) -> Result<Self, GraspError> {
        let bad = |what: &'static str| GraspError::BadObject { id: obj.id, what };
        if obj.vertices.len() < 4 || obj.triangles.len() < 4 {
            return Err(bad(
                "a closed mesh needs at least 4 vertices and 4 triangles",
            ));
        }
        if !obj.vertices.iter().all(finite3) {
            return Err(bad("a vertex is not finite or beyond 1 km"));
        }
        let n = obj.vertices.len();
        if obj.triangles.iter().flatten().any(|&i| i as usize >= n) {
            return Err(bad("a triangle index is out of range"));
        }
        if !(obj.mass.is_finite() && obj.mass > 0.0) {
            return Err(bad("mass must be finite and > 0"));
        }
        if !finite3(&obj.com) {
            return Err(bad("centre of mass is not finite or beyond 1 km"));
        }
        if obj.convex_pieces.is_empty() {
            return Err(bad("at least one convex piece is needed for collisions"));
        }
        let verts: Vec<Point<f32>> = obj.vertices.iter().map(|v| Point::from(*v)).collect();
        let mut normals = Vec::with_capacity(obj.triangles.len());
        let mut area_cdf = Vec::with_capacity(obj.triangles.len());
        let mut total = 0.0_f64;
        for t in &obj.triangles {
            let [a, b, c] = t.map(|i| verts[i as usize]);
            let cross = (b - a).cross(&(c - a));
            let area = 0.5 * f64::from(cross.norm());
            if area > MIN_TRIANGLE_AREA {
                normals.push(cross.normalize());
                total += area;
            } else {
                normals.push(Vector::zeros());
            }
            area_cdf.push(total);
        }
        if total <= MIN_TRIANGLE_AREA {
            return Err(bad("mesh has no area"));
        }
        let triangles = obj
            .triangles
            .iter()
            .map(|t| t.map(|i| verts[i as usize]))
            .collect();
        let mut piece_planes = Vec::with_capacity(obj.convex_pieces.len());
        let mut pieces = Vec::with_capacity(obj.convex_pieces.len());
        let mut piece_aabbs = Vec::with_capacity(obj.convex_pieces.len());
        for piece in &obj.convex_pieces {
            if !piece.iter().all(finite3) {
                return Err(bad("a convex-piece point is not finite or beyond 1 km"));
            }
            let pts: Vec<Point<f32>> = piece.iter().map(|v| Point::from(*v)).collect();
            // A piece without volume (flat, fewer than 4 distinct points, or a sliver whose
            // hull f32 rounding of the posed points breaks) has nothing to collide with: it is
            // left out, as the simulator's collider builder leaves it out. parry builds a
            // hull of coplanar points too, hence the volume check.
            let Some(hull) = ConvexPolyhedron::from_convex_hull(&pts)
                .filter(|h| h.mass_properties(1.0).mass() > MIN_PIECE_VOLUME)
            else {
                continue;
            };
            piece_aabbs.push(Aabb::from_points(pts.iter().copied()));
            let adj = hull.vertices_adj_to_face();
            let planes = hull
                .faces()
                .iter()
                .filter_map(|f| {
                    let v = hull
                        .points()
                        .get(*adj.get(f.first_vertex_or_edge as usize)? as usize)?;
                    Some((f.normal.into_inner(), f.normal.dot(&v.coords)))
                })
                .collect();
            piece_planes.push(planes);
            pieces.push(hull);
        }
        if pieces.is_empty() {
            return Err(bad(
                "no convex piece has volume (each is flat or has fewer than 4 distinct points)",
            ));
        }
        let com = Point::from(obj.com);
        let length_scale = verts
            .iter()
            .map(|v| (v - com).norm())
            .fold(0.0_f32, f32::max)
            .max(1e-3);
        Ok(Self {
            id: obj.id,
            triangles,
            normals,
            area_cdf,
            pieces,
            piece_aabbs,
            piece_planes,
            mass: obj.mass,
            com,
            length_scale,
        })
    }

    /// An area-weighted random surface point and its outward normal, or `None` when the
    /// point drawn lies inside one of the convex pieces (a surface triangle of one piece
    /// that runs into another is not surface there); callers count it as a failed attempt.
    pub fn sample_surface(&self, rng: &mut impl Rng) -> Option<(Point<f32>, Vector<f32>)> {
        let total = self.area_cdf.last().copied().unwrap_or(0.0);
        let u = rng.random::<f64>() * total;
        // First triangle whose cumulative area exceeds u (degenerate ones have zero width).
        let i = self
            .area_cdf
            .partition_point(|&c| c <= u)
            .min(self.area_cdf.len() - 1);
        let [a, b, c] = self.triangles[i];
        let (mut s, mut t) = (rng.random::<f32>(), rng.random::<f32>());
        if s + t > 1.0 {
            s = 1.0 - s;
            t = 1.0 - t;
        }
        let p = a + (b - a) * s + (c - a) * t;
        (!self.strictly_inside(&p)).then_some((p, self.normals[i]))
    }

    /// Whether `p` lies inside some convex piece by more than [`INSIDE_MARGIN`].
    pub fn strictly_inside(&self, p: &Point<f32>) -> bool {
        self.piece_aabbs
            .iter()
            .zip(&self.piece_planes)
            .any(|(aabb, planes)| {
                aabb.contains_local_point(p)
                    && planes
                        .iter()
                        .all(|(n, d)| n.dot(&p.coords) < d - INSIDE_MARGIN)
            })
    }

    /// Where the ray `origin + t·dir` (unit `dir`) is inside piece `k`: the interval
    /// (t_in, t_out) with the outward normals of the planes bounding it, or `None` if the
    /// line misses the piece. Hand-written slab clipping on the piece's planes because it
    /// gives entry, exit and the inside test in one pass (parry's ray cast gives one hit).
    fn clip(&self, k: usize, origin: &Point<f32>, dir: &Vector<f32>) -> Option<Span> {
        let mut span = Span {
            t_in: f32::NEG_INFINITY,
            n_in: Vector::zeros(),
            t_out: f32::INFINITY,
            n_out: Vector::zeros(),
        };
        for (n, d) in &self.piece_planes[k] {
            let along = n.dot(dir);
            let gap = d - n.dot(&origin.coords);
            if along.abs() < 1e-12 {
                if gap < 0.0 {
                    return None;
                }
            } else {
                let t = gap / along;
                if along < 0.0 {
                    if t > span.t_in {
                        span.t_in = t;
                        span.n_in = *n;
                    }
                } else if t < span.t_out {
                    span.t_out = t;
                    span.n_out = *n;
                }
            }
        }
        (span.t_in < span.t_out).then_some(span)
    }

    /// First hit of a ray on the object, and whether the ray enters the object there:
    /// `false` when the origin is already inside a piece (the returned hit is the origin).
    /// `dir` must be unit length. Hits farther than `max_toi` are ignored.
    pub fn cast_any(
        &self,
        origin: Point<f32>,
        dir: Vector<f32>,
        max_toi: f32,
    ) -> Option<(SurfaceHit, bool)> {
        let mut best: Option<SurfaceHit> = None;
        for k in 0..self.pieces.len() {
            let Some(span) = self.clip(k, &origin, &dir) else {
                continue;
            };
            if span.t_in <= 0.0 && span.t_out > 0.0 {
                let hit = SurfaceHit {
                    toi: 0.0,
                    point: origin,
                    normal: Vector::zeros(),
                };
                return Some((hit, false));
            }
            if span.t_in > 0.0 && span.t_in <= max_toi && best.is_none_or(|b| span.t_in < b.toi) {
                best = Some(SurfaceHit {
                    toi: span.t_in,
                    point: origin + dir * span.t_in,
                    normal: span.n_in,
                });
            }
        }
        best.map(|b| (b, true))
    }

    /// Where a ray starting inside the object leaves it (the union of its pieces), with
    /// the outward normal there; `None` if the origin is in no piece or the exit is
    /// farther than `max_toi`. At most one step per piece.
    pub fn exit(&self, origin: Point<f32>, dir: Vector<f32>, max_toi: f32) -> Option<SurfaceHit> {
        let mut t = 0.0_f32;
        let mut normal = None;
        for _ in 0..self.pieces.len() {
            let p = origin + dir * t;
            // The farthest exit among the pieces containing the current point.
            let mut next: Option<(f32, Vector<f32>)> = None;
            for k in 0..self.pieces.len() {
                if let Some(span) = self.clip(k, &p, &dir) {
                    if span.t_in <= 0.0 && span.t_out > 0.0 && next.is_none_or(|n| span.t_out > n.0)
                    {
                        next = Some((span.t_out, span.n_out));
                    }
                }
            }
            let Some((dt, n)) = next else {
                break;
            };
            // Step just past the exit so a piece ending there does not hold the point.
            t += dt + 1e-6;
            normal = Some(n);
        }
        let normal = normal?;
        (t <= max_toi).then(|| SurfaceHit {
            toi: t,
            point: origin + dir * t,
            normal,
        })
    }
}

/// The part of a ray inside one convex piece.
#[derive(Debug, Clone, Copy)]
struct Span {
    t_in: f32,
    n_in: Vector<f32>,
    t_out: f32,
    n_out: Vector<f32>,
}

/// Two unit vectors completing `z` to a right-handed orthonormal frame (x, y, z),
/// chosen by a fixed rule so the same `z` always gives the same frame.
pub(crate) fn complete_frame(z: &Vector<f32>) -> (Vector<f32>, Vector<f32>) {
    // Cross with the world axis least aligned with z.
    let helper = if z.x.abs() <= z.y.abs() && z.x.abs() <= z.z.abs() {
        Vector::x()
    } else if z.y.abs() <= z.z.abs() {
        Vector::y()
    } else {
        Vector::z()
    };
    let x = helper.cross(z).normalize();
    let y = z.cross(&x);
    (x, y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::cuboid;
    use rand::SeedableRng;

    /// Two 2 cm cubes overlapping by half: the faces of each inside the other are not
    /// surface, and no sample may land there.
    #[test]
    fn surface_samples_inside_another_piece_are_refused() {
        let a = cuboid(0, [0.10, 0.10, 0.01], [0.01; 3], 0.0, 1000.0);
        let b = cuboid(0, [0.11, 0.10, 0.01], [0.01; 3], 0.0, 1000.0);
        let base = a.vertices.len() as u32;
        let union = GraspObject {
            id: 0,
            vertices: [a.vertices.clone(), b.vertices.clone()].concat(),
            triangles: a
                .triangles
                .iter()
                .copied()
                .chain(b.triangles.iter().map(|t| t.map(|k| k + base)))
                .collect(),
            convex_pieces: vec![a.vertices, b.vertices],
            mass: 0.012,
            com: [0.105, 0.10, 0.01],
        };
        let obj = PreparedObject::new(&union).unwrap();
        // Strictly inside either cube, by an independent box test.
        let inside_box = |p: &Point<f32>, cx: f32| {
            (p.x - cx).abs() < 0.01 - 1e-4
                && (p.y - 0.10).abs() < 0.01 - 1e-4
                && (p.z - 0.01).abs() < 0.01 - 1e-4
        };
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let (mut kept, mut refused) = (0, 0);
        for _ in 0..4000 {
            match obj.sample_surface(&mut rng) {
                Some((p, _)) => {
                    kept += 1;
                    assert!(!inside_box(&p, 0.10) && !inside_box(&p, 0.11), "{p:?}");
                }
                None => refused += 1,
            }
        }
        // The +x face of one cube and the −x face of the other lie inside the other cube:
        // 2 of the 12 equal faces. (The side faces of both lie on common planes, on the
        // boundary, and are kept.) 4000 draws: σ = 0.006.
        let share = f64::from(refused) / 4000.0;
        assert!(
            (share - 1.0 / 6.0).abs() < 0.03,
            "{kept} kept, {refused} refused"
        );
    }
}
