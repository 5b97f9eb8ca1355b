//! The scene JSON file: a bin, an optional pusher and segmented clusters, bin frame, metres.
//!
//! Schema (format version 1; `version` may be omitted and then means 1):
//! `{"version": 1, "bin": {"min": [x, y], "max": [x, y], "wall_height": h, "wall_thickness": t},
//!   "pusher": {"width": w, "thickness": t, "height": h},
//!   "clusters": [{"points": [[x, y, z], ...]}, ...]}`.
//! (`wall_thickness` may be omitted.) Unknown fields are refused so a misspelt key is not
//! silently ignored.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::capacity::HostScene;

/// The scene file format version this build reads and writes.
pub const SCENE_FORMAT_VERSION: u32 = 1;

/// Bin geometry as it appears in files (bin, scene and heap files): inner rectangle, wall height
/// and wall thickness, bin frame, metres. Each value is written as the f64 holding the f32, so a
/// file restores to the same bits, and a decimal a person writes (`0.4`) reads as the nearest
/// f32 ([`crate::exact`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BinSpec {
    /// Inner rectangle lower corner (x, y), metres.
    #[serde(with = "crate::exact::array")]
    pub min: [f32; 2],
    /// Inner rectangle upper corner (x, y), metres.
    #[serde(with = "crate::exact::array")]
    pub max: [f32; 2],
    /// Wall height above the floor (z = 0), metres.
    #[serde(with = "crate::exact::scalar")]
    pub wall_height: f32,
    /// Wall thickness outside the inner rectangle, metres: the simulator's walls and the
    /// pictures use it; the planner does not (it plans inside the inner rectangle). Optional in
    /// files, [`DEFAULT_WALL_THICKNESS`] when absent.
    #[serde(with = "crate::exact::scalar", default = "default_wall_thickness")]
    pub wall_thickness: f32,
}

/// Wall thickness of a bin file that gives none, metres.
pub const DEFAULT_WALL_THICKNESS: f32 = 0.02;

fn default_wall_thickness() -> f32 {
    DEFAULT_WALL_THICKNESS
}

impl Default for BinSpec {
    /// A picking tote: 0.50 x 0.40 m inside, 0.12 m walls 2 cm thick.
    fn default() -> Self {
        Self {
            min: [0.0, 0.0],
            max: [0.50, 0.40],
            wall_height: 0.12,
            wall_thickness: DEFAULT_WALL_THICKNESS,
        }
    }
}

impl BinSpec {
    /// A bin with the default wall thickness.
    pub const fn new(min: [f32; 2], max: [f32; 2], wall_height: f32) -> Self {
        Self {
            min,
            max,
            wall_height,
            wall_thickness: DEFAULT_WALL_THICKNESS,
        }
    }

    /// Checks that every length is finite, the inner rectangle wider than 2 cm in x and y and
    /// the walls positive; the refusal names the bin.
    pub fn check(&self) -> Result<(), String> {
        let all = [
            self.min[0],
            self.min[1],
            self.max[0],
            self.max[1],
            self.wall_height,
            self.wall_thickness,
        ];
        if all.iter().all(|v| v.is_finite())
            && self.max[0] - self.min[0] > 0.02
            && self.max[1] - self.min[1] > 0.02
            && self.wall_height > 0.0
            && self.wall_thickness > 0.0
        {
            Ok(())
        } else {
            Err(format!(
                "bin {self:?}: lengths must be finite, the inner rectangle wider than 2 cm, \
                 walls positive"
            ))
        }
    }

    /// Centre of the floor, bin frame, metres.
    pub fn centre(&self) -> [f32; 3] {
        [
            0.5 * (self.min[0] + self.max[0]),
            0.5 * (self.min[1] + self.max[1]),
            0.0,
        ]
    }
}

impl From<BinSpec> for budge::Bin {
    fn from(b: BinSpec) -> Self {
        budge::Bin {
            min: b.min,
            max: b.max,
            wall_height: b.wall_height,
        }
    }
}

impl From<budge::Bin> for BinSpec {
    /// The core's bin, with the default wall thickness (the core has none).
    fn from(b: budge::Bin) -> Self {
        BinSpec::new(b.min, b.max, b.wall_height)
    }
}

/// Closed parallel-jaw gripper used as a pusher, metres.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PusherSpec {
    /// Extent across the push direction, metres.
    pub width: f32,
    /// Extent along the push direction, metres.
    pub thickness: f32,
    /// Finger length (how far below the wrist the pusher reaches), metres.
    pub height: f32,
}

impl From<PusherSpec> for budge::Pusher {
    fn from(p: PusherSpec) -> Self {
        budge::Pusher {
            width: p.width,
            thickness: p.thickness,
            height: p.height,
        }
    }
}

impl From<budge::Pusher> for PusherSpec {
    fn from(p: budge::Pusher) -> Self {
        PusherSpec {
            width: p.width,
            thickness: p.thickness,
            height: p.height,
        }
    }
}

/// One segmented cluster: its points in the bin frame, metres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClusterSpec {
    /// Points (x, y, z), bin frame, metres.
    pub points: Vec<[f32; 3]>,
}

/// A whole scene file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Format version; absent means 1.
    #[serde(default = "default_version")]
    pub version: u32,
    /// The bin.
    pub bin: BinSpec,
    /// The pusher; absent means `budge::Pusher::default()`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pusher: Option<PusherSpec>,
    /// Clusters in input order; a push's `target` indexes this list.
    pub clusters: Vec<ClusterSpec>,
}

fn default_version() -> u32 {
    SCENE_FORMAT_VERSION
}

/// Why a scene file could not become a scene.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SceneFileError {
    /// The file could not be read.
    #[error("cannot read the file: {0}")]
    Io(#[from] std::io::Error),
    /// The text is not valid scene JSON (syntax, missing or unknown field, wrong type).
    #[error("not a valid scene JSON file: {0}")]
    Json(#[from] serde_json::Error),
    /// The file declares a format version this build does not know.
    #[error("scene format version {found} is not supported (this build reads version {SCENE_FORMAT_VERSION})")]
    Version {
        /// The version in the file.
        found: u32,
    },
    /// The bin or pusher is rejected by the planner core.
    #[error("bad bin or pusher: {0}")]
    Geometry(budge::SceneError),
    /// A cluster is rejected by the planner core.
    #[error("cluster {index} (of {count}) is rejected: {source}")]
    Cluster {
        /// Index of the cluster in the file.
        index: usize,
        /// Number of clusters in the file.
        count: usize,
        /// The core's reason.
        source: budge::SceneError,
    },
}

impl SceneFile {
    /// Parses scene JSON text, checking the format version.
    pub fn from_json(text: &str) -> Result<Self, SceneFileError> {
        let file: SceneFile = serde_json::from_str(text)?;
        if file.version != SCENE_FORMAT_VERSION {
            return Err(SceneFileError::Version {
                found: file.version,
            });
        }
        Ok(file)
    }

    /// Reads and parses a scene file.
    pub fn read(path: &Path) -> Result<Self, SceneFileError> {
        let text = std::fs::read_to_string(path)?;
        Self::from_json(&text)
    }

    /// Pretty JSON text of this scene (always with its version).
    pub fn to_json(&self) -> String {
        // Serialising plain structs of numbers and vectors cannot fail; an empty string would
        // only appear if serde_json changed that contract.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The pusher this scene uses (the file's, or the core's default).
    pub fn pusher(&self) -> budge::Pusher {
        self.pusher.map(Into::into).unwrap_or_default()
    }

    /// Builds the core's validated scene for the default planner configuration; every
    /// geometric check happens in the core.
    pub fn to_scene(&self) -> Result<HostScene, SceneFileError> {
        self.to_scene_for(&budge::Config::default())
    }

    /// Builds the core's validated scene for the planner configured by `config`: its
    /// footprints' contact parts are for the push heights `config` gives (a scene built for
    /// other heights plans with whole footprints).
    pub fn to_scene_for(&self, config: &budge::Config) -> Result<HostScene, SceneFileError> {
        let mut scene = HostScene::with_config(self.bin.into(), self.pusher(), config)
            .map_err(SceneFileError::Geometry)?;
        let count = self.clusters.len();
        for (index, c) in self.clusters.iter().enumerate() {
            scene
                .add_cluster(&c.points)
                .map_err(|source| SceneFileError::Cluster {
                    index,
                    count,
                    source,
                })?;
        }
        Ok(scene)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"{"bin": {"min": [0, 0], "max": [0.5, 0.4], "wall_height": 0.1},
        "clusters": [{"points": [[0.1, 0.1, 0.0], [0.12, 0.1, 0.02], [0.1, 0.13, 0.03]]}]}"#;

    #[test]
    fn version_defaults_to_one_and_round_trips() {
        let f = SceneFile::from_json(MINIMAL).unwrap();
        assert_eq!(f.version, 1);
        assert!(f.pusher.is_none());
        let again = SceneFile::from_json(&f.to_json()).unwrap();
        assert_eq!(f, again);
    }

    #[test]
    fn unknown_version_is_refused() {
        let text = MINIMAL.replacen('{', "{\"version\": 7, ", 1);
        assert!(matches!(
            SceneFile::from_json(&text),
            Err(SceneFileError::Version { found: 7 })
        ));
    }

    #[test]
    fn misspelt_field_is_refused() {
        let text = MINIMAL.replace("wall_height", "wall_hieght");
        let err = SceneFile::from_json(&text).unwrap_err();
        assert!(err.to_string().contains("wall_hieght"), "{err}");
    }

    #[test]
    fn truncated_json_is_refused() {
        let err = SceneFile::from_json(&MINIMAL[..40]).unwrap_err();
        assert!(matches!(err, SceneFileError::Json(_)));
    }
}
