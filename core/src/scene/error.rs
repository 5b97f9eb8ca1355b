//! Why a scene refused an input.

use core::fmt;

use super::limits::{COORDINATE_RESOLUTION, MAX_COORDINATE};
use crate::config::ConfigError;

/// Why an input was refused. Each variant names the offending cluster and point, where there
/// is one, by its index in the input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum SceneError {
    /// Bin corners or wall height non-finite, inverted, or outside
    /// [`MIN_DIMENSION`](super::MIN_DIMENSION)..=[`MAX_BIN_SIDE`](super::MAX_BIN_SIDE).
    DegenerateBin,
    /// A bin corner, grown by [`OUTSIDE_TOLERANCE`](super::OUTSIDE_TOLERANCE), at or beyond [`MAX_COORDINATE`](super::MAX_COORDINATE) from
    /// the origin, where `f32` spacing exceeds [`COORDINATE_RESOLUTION`](super::COORDINATE_RESOLUTION): express the scene in
    /// a frame near the bin.
    BinTooFarFromOrigin,
    /// Pusher dimensions non-finite or outside [`MIN_DIMENSION`](super::MIN_DIMENSION)..=[`MAX_BIN_SIDE`](super::MAX_BIN_SIDE).
    DegeneratePusher,
    /// The pusher is larger than the bin.
    PusherDoesNotFit,
    /// More clusters than the scene's capacity `K`.
    TooManyClusters {
        /// The scene's `K`.
        capacity: usize,
    },
    /// A cluster with more points than the scene's capacity `P`.
    TooManyPoints {
        /// Index the cluster would have had.
        cluster: usize,
        /// Points given.
        given: usize,
        /// The scene's `P`.
        capacity: usize,
    },
    /// A cluster with no points.
    EmptyCluster {
        /// Index the cluster would have had.
        cluster: usize,
    },
    /// A cluster with one point: no footprint.
    SinglePointCluster {
        /// Index the cluster would have had.
        cluster: usize,
    },
    /// A NaN or infinite coordinate.
    NonFiniteCoordinate {
        /// Index the cluster would have had.
        cluster: usize,
        /// Index of the point in the cluster.
        point: usize,
    },
    /// A point farther than [`OUTSIDE_TOLERANCE`](super::OUTSIDE_TOLERANCE) outside the bin, below the floor, or more
    /// than [`MAX_HEIGHT_ABOVE_WALLS`](super::MAX_HEIGHT_ABOVE_WALLS) above the walls.
    ClusterOutsideBin {
        /// Index the cluster would have had.
        cluster: usize,
        /// Index of the point in the cluster.
        point: usize,
    },
    /// All points of a cluster project to one floor location: no footprint.
    DegenerateCluster {
        /// Index the cluster would have had.
        cluster: usize,
    },
    /// The configuration given to [`Scene::with_config`](super::Scene::with_config) is refused; names the field.
    Config(ConfigError),
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::DegenerateBin => {
                f.write_str("bin corners or wall height are not finite, inverted, or out of range")
            }
            Self::BinTooFarFromOrigin => write!(
                f,
                "bin corner lies {MAX_COORDINATE} m or more from the origin, where f32 \
                 coordinates are coarser than {COORDINATE_RESOLUTION} m"
            ),
            Self::DegeneratePusher => {
                f.write_str("pusher dimensions are not finite or out of range")
            }
            Self::PusherDoesNotFit => f.write_str("pusher is larger than the bin"),
            Self::TooManyClusters { capacity } => {
                write!(f, "more than {capacity} clusters")
            }
            Self::TooManyPoints {
                cluster,
                given,
                capacity,
            } => write!(
                f,
                "cluster {cluster} has {given} points, more than the capacity of {capacity}"
            ),
            Self::EmptyCluster { cluster } => write!(f, "cluster {cluster} has no points"),
            Self::SinglePointCluster { cluster } => {
                write!(f, "cluster {cluster} has a single point")
            }
            Self::NonFiniteCoordinate { cluster, point } => {
                write!(
                    f,
                    "cluster {cluster} point {point} has a non-finite coordinate"
                )
            }
            Self::ClusterOutsideBin { cluster, point } => {
                write!(f, "cluster {cluster} point {point} lies outside the bin")
            }
            Self::DegenerateCluster { cluster } => write!(
                f,
                "cluster {cluster} has all its points over one floor location"
            ),
            Self::Config(e) => write!(f, "scene configuration refused: {e}"),
        }
    }
}

impl core::error::Error for SceneError {}
