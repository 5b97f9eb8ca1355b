//! Per-object world-frame geometry of a heap for the grasp oracle: surface triangles, convex
//! pieces, mass and centre of mass (from the same rapier bodies the simulation uses), pose.
//!
//! Bin frame, metres, kg. The surface is the union of the convex pieces' hulls with the
//! triangles that lie inside another piece removed, so sampled surface points are on the outside
//! (the seams where pieces cross are left open: a few mm² per object).

use std::path::Path;

use crate::error::SimError;
use crate::grasp::{evaluate, BinBox, GraspConfig, GraspObject, GraspScene, SceneQuality};
use crate::heap::build_shapes;
use crate::objects::{Library, ObjectShape, ShapeSpec};
use crate::state::{BinSpec, HeapState, ObjectState};
use crate::truth::to_bin;
use crate::world::{SimParams, World};

/// One object's geometry in the bin frame.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectGeometry {
    /// The object's id in the heap.
    pub id: u32,
    /// Pose: translation (metres) and unit quaternion (x, y, z, w), local to bin frame.
    pub translation: [f32; 3],
    /// See `translation`.
    pub rotation: [f32; 4],
    /// Surface vertices, bin frame, metres.
    pub vertices: Vec<[f32; 3]>,
    /// Outward (counter-clockwise) surface triangles, indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
    /// Convex pieces: hull vertices, bin frame, metres.
    pub convex_pieces: Vec<Vec<[f32; 3]>>,
    /// Mass, kg (rapier's, from the pieces and the object's density).
    pub mass: f32,
    /// Centre of mass, bin frame, metres.
    pub com: [f32; 3],
}

impl ObjectGeometry {
    /// The grasp oracle's input for this object.
    pub fn to_grasp(&self) -> GraspObject {
        GraspObject {
            id: self.id,
            vertices: self.vertices.clone(),
            triangles: self.triangles.clone(),
            convex_pieces: self.convex_pieces.clone(),
            mass: self.mass,
            com: self.com,
        }
    }
}

/// The grasp oracle's view of a bin (the oracle crate depends on no planner crate, so it has
/// its own bin box).
pub fn grasp_bin(bin: &BinSpec) -> BinBox {
    BinBox {
        min: bin.min,
        max: bin.max,
        wall_height: bin.wall_height,
    }
}

/// Strictly inside a convex hull given by its vertices and outward triangles (by `margin` m).
fn inside_hull(p: [f32; 3], verts: &[[f32; 3]], tris: &[[u32; 3]], margin: f32) -> bool {
    tris.iter().all(|t| {
        let [a, b, c] = t.map(|i| verts[i as usize]);
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if len <= 0.0 {
            return true; // a degenerate triangle constrains nothing
        }
        let d = (n[0] * (p[0] - a[0]) + n[1] * (p[1] - a[1]) + n[2] * (p[2] - a[2])) / len;
        d < -margin
    })
}

/// Geometry of every object of `state` (whose built shapes are `shapes`), in state order.
pub fn object_geometry(
    state: &HeapState,
    shapes: &[ObjectShape],
) -> Result<Vec<ObjectGeometry>, SimError> {
    let world = World::from_state(state, shapes, SimParams::default())?;
    let mut out = Vec::with_capacity(state.objects.len());
    for (o, s) in state.objects.iter().zip(shapes) {
        let (mass, com) = world
            .mass_properties(o.id)
            .ok_or_else(|| SimError::Internal(format!("object {} has no body", o.id)))?;
        let pieces: Vec<Vec<[f32; 3]>> = s
            .pieces
            .iter()
            .map(|p| p.iter().map(|v| to_bin(o, *v)).collect())
            .collect();
        let mut vertices = Vec::new();
        let mut triangles = Vec::new();
        for (k, (piece, tris)) in pieces.iter().zip(&s.piece_triangles).enumerate() {
            let base =
                u32::try_from(vertices.len()).map_err(|e| SimError::Internal(e.to_string()))?;
            vertices.extend_from_slice(piece);
            for t in tris {
                let [a, b, c] = t.map(|i| piece[i as usize]);
                let centroid = [
                    (a[0] + b[0] + c[0]) / 3.0,
                    (a[1] + b[1] + c[1]) / 3.0,
                    (a[2] + b[2] + c[2]) / 3.0,
                ];
                let hidden = pieces
                    .iter()
                    .zip(&s.piece_triangles)
                    .enumerate()
                    .any(|(j, (pv, pt))| j != k && inside_hull(centroid, pv, pt, 1e-5));
                if !hidden {
                    triangles.push([t[0] + base, t[1] + base, t[2] + base]);
                }
            }
        }
        out.push(ObjectGeometry {
            id: o.id,
            translation: o.translation,
            rotation: o.rotation,
            vertices,
            triangles,
            convex_pieces: pieces,
            mass,
            com,
        });
    }
    Ok(out)
}

/// The grasp oracle's objects for a heap (see [`object_geometry`]).
pub fn grasp_objects(
    state: &HeapState,
    shapes: &[ObjectShape],
) -> Result<Vec<GraspObject>, SimError> {
    Ok(object_geometry(state, shapes)?
        .iter()
        .map(ObjectGeometry::to_grasp)
        .collect())
}

/// The grasp oracle's scene of a saved heap, its shapes built from `lib` (`path` names the
/// heap in errors).
pub fn heap_scene(state: &HeapState, lib: &Library, path: &Path) -> Result<GraspScene, SimError> {
    let shapes = build_shapes(lib, state)?;
    let objects = grasp_objects(state, &shapes)?;
    GraspScene::new(&objects, grasp_bin(&state.bin)).map_err(|e| SimError::BadFile {
        path: path.to_path_buf(),
        message: format!("grasp oracle: {e}"),
    })
}

/// A heap of one library mesh `name`, scaled so its longest bounding-box side is `size`
/// metres, turned by the unit quaternion `rotation` (x, y, z, w) and resting with its lowest
/// point on the floor at the centre of `bin`: the scene `budge-sim quality --mesh` scores.
pub fn single_mesh_state(
    lib: &Library,
    name: &str,
    size: f32,
    rotation: [f32; 4],
    bin: BinSpec,
    density: f32,
) -> Result<HeapState, SimError> {
    let q = parry3d::na::Quaternion::new(rotation[3], rotation[0], rotation[1], rotation[2]);
    if !(rotation.iter().all(|v| v.is_finite()) && q.norm() > 1e-6) {
        return Err(SimError::InvalidParameter(format!(
            "pose: the rotation {rotation:?} is not a finite, non-zero quaternion (x, y, z, w)"
        )));
    }
    let rot = parry3d::na::UnitQuaternion::from_quaternion(q);
    let spec = ShapeSpec::Mesh {
        name: name.to_owned(),
        size,
    };
    let shape = lib.build(&spec)?;
    let lowest = shape
        .pieces
        .iter()
        .flatten()
        .map(|p| (rot * parry3d::na::Vector3::from(*p)).z)
        .fold(f32::INFINITY, f32::min);
    if !lowest.is_finite() {
        return Err(SimError::InvalidShape(format!(
            "mesh `{name}` has no vertices"
        )));
    }
    let centre = [
        0.5 * (bin.min[0] + bin.max[0]),
        0.5 * (bin.min[1] + bin.max[1]),
        -lowest,
    ];
    let r = rot.into_inner().coords;
    let mut state = HeapState::new(bin, 0);
    state.objects.push(ObjectState::placed(
        0,
        spec,
        density,
        GraspConfig::default().contact.friction,
        centre,
        [r.x, r.y, r.z, r.w],
    ));
    Ok(state)
}

/// Grasp quality of a saved heap under `cfg` and `seed` (`path` names the heap in errors).
pub fn heap_quality(
    state: &HeapState,
    lib: &Library,
    cfg: &GraspConfig,
    seed: u64,
    path: &Path,
) -> Result<SceneQuality, SimError> {
    let scene = heap_scene(state, lib, path)?;
    evaluate(&scene, cfg, seed).map_err(|e| SimError::BadFile {
        path: path.to_path_buf(),
        message: format!("grasp oracle: {e}"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::objects::{Library, ShapeSpec};

    use crate::state::ObjectState;

    #[test]
    fn box_geometry_has_its_mass_and_pose() {
        let lib = Library::bundled().unwrap();
        let mut state = HeapState::new(BinSpec::default(), 0);
        let spec = ShapeSpec::Cuboid {
            half_extents: [0.02, 0.01, 0.005],
        };
        state.objects.push(ObjectState::placed(
            7,
            spec.clone(),
            1000.0,
            0.5,
            [0.2, 0.1, 0.005],
            [0.0, 0.0, 0.0, 1.0],
        ));
        let shapes = vec![lib.build(&spec).unwrap()];
        let g = object_geometry(&state, &shapes).unwrap();
        assert_eq!(g.len(), 1);
        // 4 x 2 x 1 cm of water: 8 g.
        assert!((g[0].mass - 0.008).abs() < 1e-5, "{}", g[0].mass);
        assert!((g[0].com[0] - 0.2).abs() < 1e-6 && (g[0].com[2] - 0.005).abs() < 1e-6);
        assert_eq!(g[0].triangles.len(), 12);
        let zmax = g[0].vertices.iter().map(|v| v[2]).fold(f32::MIN, f32::max);
        assert!((zmax - 0.01).abs() < 1e-6);
    }

    #[test]
    fn interior_faces_of_overlapping_pieces_are_dropped() {
        use parry3d::math::Isometry;
        use parry3d::shape::{Cuboid, SharedShape};
        // Two 2 cm cubes overlapping by 1 cm along x: each has one face inside the other.
        let cube = Cuboid::new([0.01; 3].into());
        let (v, t) = cube.to_trimesh();
        let piece = |dx: f32| -> Vec<[f32; 3]> { v.iter().map(|p| [p.x + dx, p.y, p.z]).collect() };
        let shape = crate::objects::ObjectShape {
            shape: SharedShape::new(cube),
            parts: vec![
                (Isometry::translation(0.0, 0.0, 0.0), SharedShape::new(cube)),
                (
                    Isometry::translation(0.01, 0.0, 0.0),
                    SharedShape::new(cube),
                ),
            ],
            pieces: vec![piece(0.0), piece(0.01)],
            piece_triangles: vec![t.clone(), t],
        };
        let mut state = HeapState::new(BinSpec::default(), 0);
        let spec = ShapeSpec::Cuboid {
            half_extents: [0.015, 0.01, 0.01],
        };
        state.objects.push(ObjectState::placed(
            0,
            spec,
            1000.0,
            0.5,
            [0.2, 0.2, 0.05],
            [0.0, 0.0, 0.0, 1.0],
        ));
        let g = &object_geometry(&state, &[shape]).unwrap()[0];
        assert_eq!(g.triangles.len(), 24 - 4);
        assert_eq!(g.convex_pieces.len(), 2);
        assert!((g.convex_pieces[1][0][0] - g.convex_pieces[0][0][0] - 0.01).abs() < 1e-6);
    }
}
