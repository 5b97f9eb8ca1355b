//! Objects: meshes from `assets/` split into convex pieces, and procedural boxes and cylinders.
//!
//! Every shape has a local frame (metres) whose origin is the centre of its bounding box. Meshes
//! are normalised once to a unit longest side; an instance is that mesh scaled by its sampled size.
//! The convex pieces are computed once per mesh ([`Library`] caches them) and the rapier shape
//! is built once per (mesh, size) and shared ([`SharedShape`] is an `Arc`).

use alloc::collections::BTreeMap;
use std::path::{Path, PathBuf};

use parry3d::math::Point;
use parry3d::shape::SharedShape;
use sha2::Digest;

use crate::error::SimError;
pub use crate::state::ShapeSpec;
use crate::state::{HeapState, MeshSource};

/// One object's geometry in its local frame (metres): convex pieces, each with its hull's
/// vertices and triangles (outward, counter-clockwise), and the rapier shapes built from them.
#[derive(Clone)]
pub struct ObjectShape {
    /// The whole shape for queries (ray casts): the single part, or a compound of the parts.
    pub shape: SharedShape,
    /// The physics colliders, one per convex part, in the local frame. One rapier collider per
    /// part rather than one compound collider: on this rapier (0.31) a compound resting on the
    /// floor stays sunk by up to ~8 mm, separate colliders on one body by < 0.5 mm.
    pub parts: Vec<(parry3d::math::Isometry<f32>, SharedShape)>,
    /// Convex pieces: hull vertices (metres, local frame).
    pub pieces: Vec<Vec<[f32; 3]>>,
    /// Triangles of each piece's hull, indices into that piece's vertices.
    pub piece_triangles: Vec<Vec<[u32; 3]>>,
}

impl core::fmt::Debug for ObjectShape {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("ObjectShape")
            .field("pieces", &self.pieces.len())
            .finish_non_exhaustive()
    }
}

/// A mesh of the library, normalised: bounding box centred on the origin, longest side 1.
#[derive(Clone, Debug)]
struct UnitMesh {
    pieces: Vec<Vec<[f32; 3]>>,
    /// Lowercase hex SHA-256 of the OBJ file.
    hash: String,
}

/// The meshes of an assets folder, loaded and split into convex pieces once.
#[derive(Debug)]
pub struct Library {
    root: PathBuf,
    names: Vec<String>,
    meshes: std::sync::Mutex<BTreeMap<String, UnitMesh>>,
}

/// Side length range used when sampling mesh sizes, metres (longest bounding-box side).
///
/// 4-8 cm: the objects of the paper's benchmark heaps, and with the pieces' shortest sides mostly
/// under 5 cm, most fit the YuMi's 5 cm parallel-jaw opening.
pub const DEFAULT_SIZE_RANGE: [f32; 2] = [0.04, 0.08];

impl Library {
    /// The assets shipped with this crate (`sim-harness/assets`).
    pub fn bundled() -> Result<Self, SimError> {
        Self::open(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets"))
    }

    /// Opens a folder of OBJ meshes: every `*.obj` file in it or in any folder below it is a
    /// mesh, named by its path under `root` without `.obj` (`random/011`, `938/938`, `duck`).
    pub fn open(root: &Path) -> Result<Self, SimError> {
        let mut names = Vec::new();
        // walkdir: a recursive listing that reports the failing path (symlinks not followed).
        for e in walkdir::WalkDir::new(root) {
            let e = e.map_err(|e| SimError::Io {
                path: e.path().unwrap_or(root).to_path_buf(),
                source: e.into(),
            })?;
            let p = e.path();
            if !e.file_type().is_file() || p.extension().is_none_or(|x| x != "obj") {
                continue;
            }
            let rel = p.strip_prefix(root).unwrap_or(p).with_extension("");
            let parts: Option<Vec<&str>> = rel.iter().map(|c| c.to_str()).collect();
            match parts {
                Some(parts) => names.push(parts.join("/")),
                None => {
                    return Err(SimError::Mesh {
                        path: p.to_path_buf(),
                        message: "the file name is not UTF-8".into(),
                    })
                }
            }
        }
        // Sorted so that a seed picks the same mesh whatever order the OS lists files in.
        names.sort();
        if names.is_empty() {
            return Err(SimError::InvalidShape(format!(
                "{}: no .obj meshes in this folder or below it",
                root.display()
            )));
        }
        Ok(Self {
            root: root.to_path_buf(),
            names,
            meshes: std::sync::Mutex::new(BTreeMap::new()),
        })
    }

    /// The folder the meshes are read from.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Opens `assets` when given, else the folder `state` records, else the bundled assets;
    /// then checks that every mesh `state` uses is there with the content it recorded, naming
    /// the first one that is missing or changed.
    pub fn for_state(assets: Option<&Path>, state: &HeapState) -> Result<Self, SimError> {
        let source = state.mesh_source.as_ref();
        let lib = match (assets, source.and_then(|s| s.folder.as_deref())) {
            (Some(p), _) => Self::open(p)?,
            (None, Some(folder)) => Self::open(Path::new(folder)).map_err(|e| {
                SimError::InvalidShape(format!(
                    "the heap's meshes came from `{folder}`, which cannot be opened ({e}); \
                     give the folder with --assets"
                ))
            })?,
            (None, None) => Self::bundled()?,
        };
        for o in &state.objects {
            let ShapeSpec::Mesh { name, .. } = &o.shape else {
                continue;
            };
            if !lib.names.iter().any(|n| n == name) {
                return Err(SimError::InvalidShape(format!(
                    "object {}: mesh `{name}` is missing from {} (no {})",
                    o.id,
                    lib.root.display(),
                    lib.root.join(format!("{name}.obj")).display()
                )));
            }
            let Some(want) = source.and_then(|s| s.meshes.get(name)) else {
                continue;
            };
            let have = lib.unit_mesh(name)?.hash;
            if &have != want {
                return Err(SimError::InvalidShape(format!(
                    "object {}: mesh `{name}` in {} changed since the heap was made \
                     (SHA-256 {have}, the heap file records {want})",
                    o.id,
                    lib.root.display()
                )));
            }
        }
        Ok(lib)
    }

    /// The source record of the meshes named in `specs`: this library's folder (`None` when
    /// it is the bundled one) and each mesh's content hash.
    pub fn mesh_source<'a>(
        &self,
        specs: impl IntoIterator<Item = &'a ShapeSpec>,
    ) -> Result<MeshSource, SimError> {
        let bundled = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
        // Absolute, so a replay from another working folder finds it.
        let folder = (self.root != bundled).then(|| {
            std::fs::canonicalize(&self.root)
                .unwrap_or_else(|_| self.root.clone())
                .display()
                .to_string()
        });
        let mut meshes = BTreeMap::new();
        for spec in specs {
            if let ShapeSpec::Mesh { name, .. } = spec {
                meshes.insert(name.clone(), self.unit_mesh(name)?.hash);
            }
        }
        Ok(MeshSource { folder, meshes })
    }

    /// Mesh names, sorted.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    fn unit_mesh(&self, name: &str) -> Result<UnitMesh, SimError> {
        let mut cache = self
            .meshes
            .lock()
            .map_err(|_| SimError::Internal("mesh cache lock poisoned".into()))?;
        if let Some(m) = cache.get(name) {
            return Ok(m.clone());
        }
        if !self.names.iter().any(|n| n == name) {
            return Err(SimError::InvalidShape(format!(
                "no mesh named `{name}` in {}",
                self.root.display()
            )));
        }
        let path = self.root.join(format!("{name}.obj"));
        let m = load_unit_mesh(&path)?;
        cache.insert(name.to_owned(), m.clone());
        Ok(m)
    }

    /// Builds the geometry and collider of a shape (metres, local frame).
    pub fn build(&self, spec: &ShapeSpec) -> Result<ObjectShape, SimError> {
        spec.check()?;
        match spec {
            ShapeSpec::Mesh { name, size } => {
                let unit = self.unit_mesh(name)?;
                let mut pieces = Vec::new();
                let mut piece_triangles = Vec::new();
                let mut parts = Vec::new();
                for piece in &unit.pieces {
                    let pts: Vec<Point<f32>> = piece
                        .iter()
                        .map(|p| Point::new(p[0] * size, p[1] * size, p[2] * size))
                        .collect();
                    let Some(hull) = SharedShape::convex_hull(&pts) else {
                        continue; // a flat or degenerate piece has no volume to collide with
                    };
                    let (v, t) = hull_mesh(&hull)?;
                    pieces.push(v);
                    piece_triangles.push(t);
                    parts.push((parry3d::math::Isometry::identity(), hull));
                }
                if parts.is_empty() {
                    return Err(SimError::InvalidShape(format!(
                        "mesh `{name}` has no piece with volume"
                    )));
                }
                let shape = if parts.len() == 1 {
                    parts[0].1.clone()
                } else {
                    SharedShape::compound(parts.clone())
                };
                Ok(ObjectShape {
                    shape,
                    parts,
                    pieces,
                    piece_triangles,
                })
            }
            ShapeSpec::Cuboid { half_extents: h } => {
                let cuboid = parry3d::shape::Cuboid::new([h[0], h[1], h[2]].into());
                let (v, t) = cuboid.to_trimesh();
                let shape = SharedShape::new(cuboid);
                Ok(ObjectShape {
                    parts: vec![(parry3d::math::Isometry::identity(), shape.clone())],
                    shape,
                    pieces: vec![v.iter().map(|p| [p.x, p.y, p.z]).collect()],
                    piece_triangles: vec![t],
                })
            }
            ShapeSpec::Cylinder {
                radius,
                half_height,
            } => {
                // parry's cylinder axis is local y; it is rotated so the saved axis is local z,
                // which keeps "standing on the floor" the identity rotation.
                let rot = parry3d::math::Isometry::rotation(
                    parry3d::math::Vector::x() * core::f32::consts::FRAC_PI_2,
                );
                let cyl = parry3d::shape::Cylinder::new(*half_height, *radius);
                let (v, t) = cyl.to_trimesh(32);
                let v: Vec<[f32; 3]> = v
                    .iter()
                    .map(|p| {
                        let q = rot * p;
                        [q.x, q.y, q.z]
                    })
                    .collect();
                let part = SharedShape::new(cyl);
                Ok(ObjectShape {
                    shape: SharedShape::compound(vec![(rot, part.clone())]),
                    parts: vec![(rot, part)],
                    pieces: vec![v],
                    piece_triangles: vec![t],
                })
            }
        }
    }
}

/// A piece's hull: vertices and triangles.
type HullMesh = (Vec<[f32; 3]>, Vec<[u32; 3]>);

fn hull_mesh(shape: &SharedShape) -> Result<HullMesh, SimError> {
    let poly = shape
        .as_convex_polyhedron()
        .ok_or_else(|| SimError::Internal("convex hull is not a polyhedron".into()))?;
    let (v, t) = poly.to_trimesh();
    Ok((v.iter().map(|p| [p.x, p.y, p.z]).collect(), t))
}

/// Loads an OBJ whose `o`/`g` groups are convex pieces, centres its bounding box on the origin
/// and scales its longest side to 1.
fn load_unit_mesh(path: &Path) -> Result<UnitMesh, SimError> {
    let opts = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, _materials) = tobj::load_obj(path, &opts).map_err(|e| SimError::Mesh {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let mut pieces: Vec<Vec<[f32; 3]>> = models
        .iter()
        .map(|m| {
            m.mesh
                .positions
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect::<Vec<_>>()
        })
        .filter(|p| p.len() >= 4)
        .collect();
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in pieces.iter().flatten() {
        for k in 0..3 {
            if !p[k].is_finite() {
                return Err(SimError::Mesh {
                    path: path.to_path_buf(),
                    message: "a vertex is not finite".into(),
                });
            }
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let longest = (0..3).map(|k| hi[k] - lo[k]).fold(0.0f32, f32::max);
    let bytes = std::fs::read(path).map_err(|source| SimError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let hash = sha2::Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    if pieces.is_empty() || longest.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
        return Err(SimError::Mesh {
            path: path.to_path_buf(),
            message: "no piece with at least 4 vertices and a non-zero extent".into(),
        });
    }
    let centre = [
        0.5 * (lo[0] + hi[0]),
        0.5 * (lo[1] + hi[1]),
        0.5 * (lo[2] + hi[2]),
    ];
    for p in pieces.iter_mut().flatten() {
        for k in 0..3 {
            p[k] = (p[k] - centre[k]) / longest;
        }
    }
    Ok(UnitMesh { pieces, hash })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_bundled_mesh_loads_with_unit_longest_side() {
        let lib = Library::bundled().unwrap();
        assert!(lib.names().len() >= 80);
        for name in lib.names() {
            let s = lib
                .build(&ShapeSpec::Mesh {
                    name: name.clone(),
                    size: 0.06,
                })
                .unwrap();
            let aabb = s.shape.compute_local_aabb();
            let ext = aabb.extents();
            let longest = ext.x.max(ext.y).max(ext.z);
            assert!((longest - 0.06).abs() < 1e-3, "{name}: longest {longest}");
        }
    }

    #[test]
    fn bad_sizes_are_refused() {
        let lib = Library::bundled().unwrap();
        for size in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            let r = lib.build(&ShapeSpec::Mesh {
                name: "named/cube".into(),
                size,
            });
            assert!(matches!(r, Err(SimError::InvalidShape(_))));
        }
        assert!(lib
            .build(&ShapeSpec::Mesh {
                name: "nope".into(),
                size: 0.05
            })
            .is_err());
    }
}
