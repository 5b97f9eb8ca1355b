//! Where a scan comes from, as `budge plan` and `budge segment` name it: a scan file, or a
//! PointCloud2 message of a ROS 2 bag, each read with its intrinsics and its camera-to-bin
//! transform. The command line only turns its arguments into a [`ScanSource`].

use std::path::{Path, PathBuf};

use crate::cloud::{CameraToBin, Cloud};
use crate::io::bag::{Bag, BagError, Selection};
use crate::io::config::{read_extrinsics_file, read_intrinsics_file, ConfigError};
use crate::io::tiff::Pinhole;
use crate::io::{attach_intrinsics, read_scan, FileError, ScanOptions, Units};

/// Where the intrinsics of a bag's cloud come from.
#[derive(Clone, Debug, PartialEq)]
pub enum IntrinsicsFrom {
    /// None given.
    None,
    /// An intrinsics file (fx, fy, cx, cy in pixels).
    File(PathBuf),
    /// Given directly.
    Pinhole(Pinhole),
    /// A bag's sensor_msgs/msg/CameraInfo topic: its message logged nearest the cloud.
    CameraInfo(String),
}

/// Where the camera-to-bin transform of a bag's cloud comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum TransformFrom {
    /// The camera frame is the bin frame.
    Identity,
    /// An extrinsics file (4x4 matrix, or translation + quaternion).
    File(PathBuf),
    /// The chain in a bag's /tf_static and /tf (at the cloud's log time) from the cloud's
    /// frame to this bin frame.
    BagFrame(String),
}

/// A scan to read.
#[derive(Clone, Debug)]
pub enum ScanSource {
    /// A scan file: PLY, PCD, depth TIFF or PNG (the format from its first bytes).
    File {
        /// The file.
        path: PathBuf,
        /// How to read it; an intrinsics file, when named, replaces `options.pinhole`.
        options: ScanOptions,
        /// An intrinsics file (fx, fy, cx, cy in pixels).
        intrinsics_file: Option<PathBuf>,
        /// An extrinsics file (4x4 matrix, or translation + quaternion); default identity.
        extrinsics_file: Option<PathBuf>,
    },
    /// A sensor_msgs/msg/PointCloud2 message of a ROS 2 bag (.mcap file or rosbag2 folder).
    Bag {
        /// The bag.
        path: PathBuf,
        /// The point cloud topic.
        topic: String,
        /// Which of its messages.
        selection: Selection,
        /// Units of its coordinates.
        units: Units,
        /// Its intrinsics.
        intrinsics: IntrinsicsFrom,
        /// Its camera-to-bin transform.
        transform: TransformFrom,
    },
}

/// Why a scan could not be read: the file's, the bag's or a configuration file's error,
/// each naming its file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SourceError {
    /// The scan file is unreadable or malformed.
    #[error(transparent)]
    Scan(#[from] FileError),
    /// The bag is unreadable or lacks what was asked.
    #[error(transparent)]
    Bag(#[from] BagError),
    /// An intrinsics or extrinsics file is refused.
    #[error(transparent)]
    Config(#[from] ConfigError),
}

impl ScanSource {
    /// The scan file or the bag: what messages about this scan name.
    pub fn path(&self) -> &Path {
        match self {
            Self::File { path, .. } | Self::Bag { path, .. } => path,
        }
    }

    /// Reads the cloud (camera frame, metres) and its camera-to-bin transform.
    pub fn read(&self) -> Result<(Cloud, CameraToBin), SourceError> {
        match self {
            Self::File {
                path,
                options,
                intrinsics_file,
                extrinsics_file,
            } => {
                let camera_to_bin = match extrinsics_file {
                    Some(p) => read_extrinsics_file(p)?,
                    None => CameraToBin::IDENTITY,
                };
                let mut options = options.clone();
                if let Some(p) = intrinsics_file {
                    options.pinhole = Some(read_intrinsics_file(p)?);
                }
                Ok((read_scan(path, &options)?, camera_to_bin))
            }
            Self::Bag {
                path,
                topic,
                selection,
                units,
                intrinsics,
                transform,
            } => {
                let bag = Bag::open(path)?;
                let (mut cloud, frame, logged) = bag.point_cloud(topic, *selection, *units)?;
                let pinhole = match intrinsics {
                    IntrinsicsFrom::CameraInfo(info) => {
                        Some(bag.camera_info(info, Selection::Nearest(logged))?.0)
                    }
                    IntrinsicsFrom::File(p) => Some(read_intrinsics_file(p)?),
                    IntrinsicsFrom::Pinhole(k) => Some(*k),
                    IntrinsicsFrom::None => None,
                };
                if let Some(k) = &pinhole {
                    attach_intrinsics(&mut cloud, k);
                }
                let camera_to_bin = match transform {
                    TransformFrom::BagFrame(name) => bag.transform(&frame, name, logged)?,
                    TransformFrom::File(p) => read_extrinsics_file(p)?,
                    TransformFrom::Identity => CameraToBin::IDENTITY,
                };
                Ok((cloud, camera_to_bin))
            }
        }
    }
}
