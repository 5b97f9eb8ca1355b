//! The heap state: bin, objects and their poses, as a value and as a versioned JSON file.
//!
//! Bin frame throughout: metres, z up, floor at z = 0, the bin's inner rectangle `min..max` in
//! x and y. Floats are stored so that `load(save(s)) == s` bit for bit ([`crate::exact`]).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::grasp::GraspConfig;

/// What an object is made of, as saved in a heap file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ShapeSpec {
    /// A mesh of the library, by name (`random/011`, `named/duck_vhacd`), scaled so that the
    /// longest side of its bounding box is `size` metres.
    Mesh {
        /// Library name: the path under `assets/` without `.obj`.
        name: String,
        /// Longest bounding-box side, metres.
        #[serde(with = "crate::exact::scalar")]
        size: f32,
    },
    /// A box with these half extents, metres, along its local x, y, z.
    Cuboid {
        /// Half extents, metres.
        #[serde(with = "crate::exact::array")]
        half_extents: [f32; 3],
    },
    /// A solid cylinder whose axis is its local z.
    Cylinder {
        /// Radius, metres.
        #[serde(with = "crate::exact::scalar")]
        radius: f32,
        /// Half of the length along the axis, metres.
        #[serde(with = "crate::exact::scalar")]
        half_height: f32,
    },
}

impl ShapeSpec {
    /// A short human name for reports.
    pub fn label(&self) -> String {
        match self {
            Self::Mesh { name, size } => format!("{name} ({:.1} cm)", size * 100.0),
            Self::Cuboid { half_extents: h } => format!(
                "box {:.1}x{:.1}x{:.1} cm",
                h[0] * 200.0,
                h[1] * 200.0,
                h[2] * 200.0
            ),
            Self::Cylinder {
                radius,
                half_height,
            } => format!(
                "cylinder r {:.1} cm, h {:.1} cm",
                radius * 100.0,
                half_height * 200.0
            ),
        }
    }

    pub(crate) fn check(&self) -> Result<(), SimError> {
        let ok = |v: f32| v.is_finite() && v > 1e-4 && v < 2.0;
        let good = match self {
            Self::Mesh { size, .. } => ok(*size),
            Self::Cuboid { half_extents } => half_extents.iter().all(|v| ok(*v)),
            Self::Cylinder {
                radius,
                half_height,
            } => ok(*radius) && ok(*half_height),
        };
        if good {
            Ok(())
        } else {
            Err(SimError::InvalidShape(format!(
                "{self:?}: every length must be finite and between 0.1 mm and 2 m"
            )))
        }
    }
}

/// Where a heap's meshes came from: the asset folder (`None`: the bundled assets) and the
/// SHA-256 of each mesh file the heap uses, so a replay finds the same meshes or names the one
/// that is missing or changed.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct MeshSource {
    /// The `--assets` folder the heap was made from (absolute); `None` for the bundled
    /// assets (found wherever this program is built).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub folder: Option<String>,
    /// Mesh name to the lowercase hex SHA-256 of its OBJ file.
    pub meshes: alloc::collections::BTreeMap<String, String>,
}

/// Name written in every heap file, so a reader can tell it from other JSON.
pub const HEAP_FORMAT: &str = "budge-sim-heap";
/// Version of the heap file layout; a reader refuses any other.
pub const HEAP_FORMAT_VERSION: u32 = 3;

/// Older versions this program still reads: version 1 had no `asleep` flag (read as awake);
/// versions 1 and 2 had no heap `friction` (read as the first object's, which every object of
/// a sampled heap shares). A file without `mesh_source` has its meshes looked up by name only.
pub const HEAP_FORMAT_READS: [u32; 3] = [1, 2, HEAP_FORMAT_VERSION];

/// The bin, as the host's files describe it (inner rectangle, wall height and thickness).
pub use budge_host::scene_file::BinSpec;

/// One object of a heap: what it is, what it is made of, where it is and how it moves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObjectState {
    /// Stable id within the heap (kept across pushes; the camera's labels use it).
    pub id: u32,
    /// Geometry.
    pub shape: ShapeSpec,
    /// Density, kg/m^3.
    #[serde(with = "crate::exact::scalar")]
    pub density: f32,
    /// Coulomb friction coefficient.
    #[serde(with = "crate::exact::scalar")]
    pub friction: f32,
    /// Position of the local frame's origin, bin frame, metres.
    #[serde(with = "crate::exact::array")]
    pub translation: [f32; 3],
    /// Orientation, unit quaternion (x, y, z, w), local to bin frame.
    #[serde(with = "crate::exact::array")]
    pub rotation: [f32; 4],
    /// Linear velocity, bin frame, m/s.
    #[serde(with = "crate::exact::array")]
    pub linvel: [f32; 3],
    /// Angular velocity, bin frame, rad/s.
    #[serde(with = "crate::exact::array")]
    pub angvel: [f32; 3],
    /// Asleep in the solver (at rest, so not simulated until something touches it). Saved so
    /// that a restored heap steps like the one it was saved from.
    #[serde(default)]
    pub asleep: bool,
}

impl ObjectState {
    /// An object placed at a pose, not moving and awake (a drop, or a hand-built scene).
    pub fn placed(
        id: u32,
        shape: ShapeSpec,
        density: f32,
        friction: f32,
        translation: [f32; 3],
        rotation: [f32; 4],
    ) -> Self {
        Self {
            id,
            shape,
            density,
            friction,
            translation,
            rotation,
            linvel: [0.0; 3],
            angvel: [0.0; 3],
            asleep: false,
        }
    }

    /// The object's pose, local to bin frame, as an isometry (the rotation normalised).
    pub fn pose(&self) -> rapier3d::na::Isometry3<f32> {
        let [x, y, z, w] = self.rotation;
        let rot =
            rapier3d::na::UnitQuaternion::new_normalize(rapier3d::na::Quaternion::new(w, x, y, z));
        rapier3d::na::Isometry3::from_parts(self.translation.into(), rot)
    }

    fn check(&self) -> Result<(), String> {
        let finite = self
            .translation
            .iter()
            .chain(&self.rotation)
            .chain(&self.linvel)
            .chain(&self.angvel)
            .chain([&self.density, &self.friction])
            .all(|v| v.is_finite());
        let q = self.rotation;
        let norm = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
        if !finite {
            Err(format!("object {}: a value is not finite", self.id))
        } else if (norm - 1.0).abs() > 1e-3 {
            Err(format!(
                "object {}: rotation quaternion has norm {norm}, not 1",
                self.id
            ))
        } else if self.density.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater)
            || !(0.0..=2.0).contains(&self.friction)
        {
            Err(format!(
                "object {}: density must be > 0 kg/m^3 and friction within 0..2",
                self.id
            ))
        } else {
            Ok(())
        }
    }
}

/// A heap: the bin and its objects at one instant (normally settled).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeapState {
    /// Always [`HEAP_FORMAT`].
    pub format: String,
    /// Always [`HEAP_FORMAT_VERSION`] when written by this program.
    pub version: u32,
    /// The seed the heap was sampled from (kept for provenance).
    pub seed: u64,
    /// The bin.
    pub bin: BinSpec,
    /// The heap's friction coefficient μ, which every object was sampled with and the grasp
    /// oracle takes as its nominal μ ([`HeapState::grasp_config`]); `null` for a hand-built
    /// heap, which the oracle scores with its configured μ.
    #[serde(default, with = "crate::exact::optional")]
    pub friction: Option<f32>,
    /// Where the meshes came from (absent for procedural and hand-written heaps).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh_source: Option<MeshSource>,
    /// Objects inside the bin, in id order.
    pub objects: Vec<ObjectState>,
}

impl HeapState {
    /// An empty heap in `bin`.
    pub fn new(bin: BinSpec, seed: u64) -> Self {
        Self {
            format: HEAP_FORMAT.into(),
            version: HEAP_FORMAT_VERSION,
            seed,
            bin,
            friction: None,
            mesh_source: None,
            objects: Vec::new(),
        }
    }

    /// The grasp oracle's configuration for this heap: `base` with the heap's friction as the
    /// nominal μ (each robust sample still draws μ around it), when the heap has one.
    pub fn grasp_config(&self, base: &GraspConfig) -> GraspConfig {
        let mut cfg = *base;
        if let Some(mu) = self.friction {
            cfg.contact.friction = mu;
        }
        cfg
    }

    /// Checks the bin and every object (finite values, unit quaternions, unique ids).
    pub fn check(&self) -> Result<(), String> {
        self.bin.check()?;
        if let Some(mu) = self.friction {
            if !(0.0..=2.0).contains(&mu) {
                return Err(format!("heap friction {mu} must be within 0..2"));
            }
        }
        let mut ids: Vec<u32> = self.objects.iter().map(|o| o.id).collect();
        ids.sort_unstable();
        if ids.windows(2).any(|w| w[0] == w[1]) {
            return Err("two objects share an id".into());
        }
        self.objects.iter().try_for_each(ObjectState::check)
    }

    /// The JSON text of the file.
    pub fn to_json(&self) -> Result<String, SimError> {
        serde_json::to_string_pretty(self).map_err(|e| SimError::Internal(e.to_string()))
    }

    /// Parses a heap file's text; refuses another format or version.
    pub fn from_json(text: &str, path: &Path) -> Result<Self, SimError> {
        let bad = |message: String| SimError::BadFile {
            path: path.to_path_buf(),
            message,
        };
        // Read the version first so an old or new file gets that message, not a field error.
        #[derive(Deserialize)]
        struct Head {
            format: Option<String>,
            version: Option<u32>,
        }
        let head: Head = serde_json::from_str(text).map_err(|e| bad(format!("not JSON: {e}")))?;
        if head.format.as_deref() != Some(HEAP_FORMAT) {
            return Err(bad(format!(
                "not a heap file (format is not `{HEAP_FORMAT}`)"
            )));
        }
        if !head.version.is_some_and(|v| HEAP_FORMAT_READS.contains(&v)) {
            return Err(bad(format!(
                "heap file version {:?}, this program reads versions {HEAP_FORMAT_READS:?}",
                head.version
            )));
        }
        let mut state: Self = serde_json::from_str(text).map_err(|e| bad(e.to_string()))?;
        if head.version != Some(HEAP_FORMAT_VERSION) {
            state.friction = state.objects.first().map(|o| o.friction);
        }
        state.check().map_err(bad)?;
        state.version = HEAP_FORMAT_VERSION;
        Ok(state)
    }

    /// Writes the heap file.
    pub fn save(&self, path: &Path) -> Result<(), SimError> {
        let text = self.to_json()?;
        std::fs::write(path, text).map_err(|source| SimError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Reads a heap file.
    pub fn load(path: &Path) -> Result<Self, SimError> {
        let text = std::fs::read_to_string(path).map_err(|source| SimError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_json(&text, path)
    }
}
