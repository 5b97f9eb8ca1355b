//! Prepared object geometry: a ray-castable mesh with outward normals and an area table.

use parry3d::bounding_volume::Aabb;
use parry3d::math::{Isometry, Point, Vector};
use parry3d::query::{Ray, RayCullingMode};
use parry3d::shape::{ConvexPolyhedron, Shape, TriMesh};
use rand::Rng;

use super::{GraspError, GraspObject};

/// Triangles smaller than this (m²) carry no sampling weight and no normal.
const MIN_TRIANGLE_AREA: f64 = 1e-14;

/// One object ready for queries, world (bin) frame, metres.
#[derive(Debug, Clone)]
pub(crate) struct PreparedObject {
    pub id: u32,
    pub mesh: TriMesh,
    /// Outward unit normal of each triangle (zero for degenerate ones).
    pub normals: Vec<Vector<f32>>,
    /// Cumulative triangle areas, m², for area-weighted sampling.
    pub area_cdf: Vec<f64>,
    pub pieces: Vec<ConvexPolyhedron>,
    pub piece_aabbs: Vec<Aabb>,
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
        let mesh = TriMesh::new(verts.clone(), obj.triangles.clone())
            .map_err(|_| bad("parry refused the triangle mesh"))?;
        let mut pieces = Vec::with_capacity(obj.convex_pieces.len());
        let mut piece_aabbs = Vec::with_capacity(obj.convex_pieces.len());
        for piece in &obj.convex_pieces {
            if !piece.iter().all(finite3) {
                return Err(bad("a convex-piece point is not finite or beyond 1 km"));
            }
            let pts: Vec<Point<f32>> = piece.iter().map(|v| Point::from(*v)).collect();
            let hull = ConvexPolyhedron::from_convex_hull(&pts)
                .ok_or_else(|| bad("a convex piece is degenerate (flat or fewer than 4 points)"))?;
            // parry builds a hull of coplanar points too; it has no volume to collide with.
            if hull.mass_properties(1.0).mass() <= MIN_PIECE_VOLUME {
                return Err(bad("a convex piece is flat (no volume)"));
            }
            piece_aabbs.push(Aabb::from_points(pts.iter().copied()));
            pieces.push(hull);
        }
        let com = Point::from(obj.com);
        let length_scale = verts
            .iter()
            .map(|v| (v - com).norm())
            .fold(0.0_f32, f32::max)
            .max(1e-3);
        Ok(Self {
            id: obj.id,
            mesh,
            normals,
            area_cdf,
            pieces,
            piece_aabbs,
            mass: obj.mass,
            com,
            length_scale,
        })
    }

    /// An area-weighted random surface point and its outward normal.
    pub fn sample_surface(&self, rng: &mut impl Rng) -> (Point<f32>, Vector<f32>) {
        let total = self.area_cdf.last().copied().unwrap_or(0.0);
        let u = rng.random::<f64>() * total;
        // First triangle whose cumulative area exceeds u (degenerate ones have zero width).
        let i = self
            .area_cdf
            .partition_point(|&c| c <= u)
            .min(self.area_cdf.len() - 1);
        let tri = self.mesh.triangle(i as u32);
        let (mut s, mut t) = (rng.random::<f32>(), rng.random::<f32>());
        if s + t > 1.0 {
            s = 1.0 - s;
            t = 1.0 - t;
        }
        let p = tri.a + (tri.b - tri.a) * s + (tri.c - tri.a) * t;
        (p, self.normals[i])
    }

    /// First hit of a ray on the faces that look towards it (`front = true`: entering the
    /// object) or away from it (`front = false`: leaving it). `dir` must be unit length.
    pub fn cast(
        &self,
        origin: Point<f32>,
        dir: Vector<f32>,
        max_toi: f32,
        front: bool,
    ) -> Option<SurfaceHit> {
        let culling = if front {
            RayCullingMode::IgnoreBackfaces
        } else {
            RayCullingMode::IgnoreFrontfaces
        };
        let ray = Ray::new(origin, dir);
        let hit = self
            .mesh
            .cast_ray_with_culling(&Isometry::identity(), &ray, max_toi, culling)?;
        let tri = match hit.feature {
            parry3d::shape::FeatureId::Face(f) => f as usize % self.normals.len(),
            _ => return None,
        };
        let normal = self.normals[tri];
        if normal == Vector::zeros() {
            return None;
        }
        Some(SurfaceHit {
            toi: hit.time_of_impact,
            point: ray.point_at(hit.time_of_impact),
            normal,
        })
    }
}

impl PreparedObject {
    /// First hit of a ray on any face, and whether the ray enters the object there
    /// (`false`: it leaves, so the origin is inside). `dir` must be unit length.
    pub fn cast_any(
        &self,
        origin: Point<f32>,
        dir: Vector<f32>,
        max_toi: f32,
    ) -> Option<(SurfaceHit, bool)> {
        use parry3d::query::RayCast;
        let ray = Ray::new(origin, dir);
        let hit = self
            .mesh
            .cast_local_ray_and_get_normal(&ray, max_toi, false)?;
        let n = self.normals.len();
        let parry3d::shape::FeatureId::Face(f) = hit.feature else {
            return None;
        };
        let (tri, front) = (f as usize % n, (f as usize) < n);
        let normal = self.normals[tri];
        if normal == Vector::zeros() {
            return None;
        }
        let hit = SurfaceHit {
            toi: hit.time_of_impact,
            point: ray.point_at(hit.time_of_impact),
            normal,
        };
        Some((hit, front))
    }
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
