//! Reading a scan of any format the host knows into a camera-frame cloud in metres.

use std::path::{Path, PathBuf};

use super::format::{leading_bytes, SNIFF_BYTES};
use super::tiff::Pinhole;
use super::{
    at, attach_intrinsics, open_file, pcd, ply, png, tiff, DepthUnits, FileError, ReadError,
    ScanFormat, Units,
};
use crate::cloud::Cloud;

/// How to read a scan file: what [`read_scan`] cannot tell from the file itself.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ScanOptions {
    /// Units of PLY/PCD coordinates and of float depth images.
    pub units: Units,
    /// Units per metre of depth-image samples (see [`DepthUnits`]); `None`: 1000 for
    /// integer images, `units` for float ones.
    pub depth_scale: Option<f64>,
    /// The camera's pinhole: needed by depth images, attached to organised clouds (for the
    /// organised neighbour search).
    pub pinhole: Option<Pinhole>,
    /// A confidence image of a depth image's size and the threshold below which its pixels
    /// are dropped.
    pub confidence: Option<(PathBuf, f32)>,
}

/// Reads a scan from bytes of any format the host knows (by its magic bytes) into a
/// camera-frame cloud in metres. `named` is the format the file's name promises, for the
/// message when the contents are another format and fail to read.
pub fn read_scan_bytes(
    bytes: &[u8],
    named: Option<ScanFormat>,
    options: &ScanOptions,
) -> Result<Cloud, ReadError> {
    let format = ScanFormat::sniff(bytes).ok_or_else(|| ReadError::UnknownFormat {
        start: leading_bytes(bytes),
    })?;
    let depth_units = DepthUnits {
        units: options.units,
        depth_scale: options.depth_scale,
    };
    let result = match format {
        ScanFormat::Ply => ply::read_ply_with_units(bytes, options.units),
        ScanFormat::Pcd => pcd::read_pcd_with_units(bytes, options.units),
        ScanFormat::DepthTiff | ScanFormat::DepthPng => {
            let k = options.pinhole.as_ref().ok_or(ReadError::NeedsIntrinsics)?;
            if format == ScanFormat::DepthTiff {
                tiff::read_depth_tiff_with(bytes, k, depth_units)
            } else {
                png::read_depth_png(bytes, k, depth_units)
            }
        }
        ScanFormat::Mcap => Err(ReadError::IsBag),
    };
    finish_scan(format, result, named, options)
}

/// A reader's result as [`read_scan_bytes`] returns it: an error on a file whose name
/// promises another format names both, and an organised point cloud takes the given
/// pinhole (for the organised neighbour search).
fn finish_scan(
    format: ScanFormat,
    result: Result<Cloud, ReadError>,
    named: Option<ScanFormat>,
    options: &ScanOptions,
) -> Result<Cloud, ReadError> {
    let mut cloud = match (result, named) {
        (Ok(c), _) => c,
        (Err(e @ ReadError::IsBag), _) => return Err(e),
        (Err(e), Some(n)) if n != format => {
            return Err(ReadError::Mismatch {
                detected: format.name(),
                named: n.name(),
                source: Box::new(e),
            })
        }
        (Err(e), _) => return Err(e),
    };
    if !matches!(format, ScanFormat::DepthTiff | ScanFormat::DepthPng) {
        if let Some(k) = &options.pinhole {
            attach_intrinsics(&mut cloud, k);
        }
    }
    Ok(cloud)
}

/// Reads a scan file of any format the host knows (recognised by its magic bytes, not its
/// name) into a camera-frame cloud in metres, naming the file in every error.
pub fn read_scan(path: &Path, options: &ScanOptions) -> Result<Cloud, FileError> {
    let io = |source| FileError::Io {
        path: path.to_path_buf(),
        source,
    };
    let (file, len) = open_file(path)?;
    let mut input = std::io::BufReader::with_capacity(SNIFF_BYTES.max(64 << 10), file);
    let head = std::io::BufRead::fill_buf(&mut input).map_err(io)?;
    let named = ScanFormat::of(path);
    let mut cloud = if ScanFormat::sniff(head) == Some(ScanFormat::Ply) {
        // PLY rows are decoded as they are read: the file is never held whole.
        let result = ply::read_ply_from(input, len, options.units);
        finish_scan(ScanFormat::Ply, result, named, options).map_err(at(path))?
    } else {
        let mut bytes = Vec::with_capacity(usize::try_from(len).unwrap_or(0));
        std::io::Read::read_to_end(&mut input, &mut bytes).map_err(io)?;
        read_scan_bytes(&bytes, named, options).map_err(at(path))?
    };
    if let Some((conf_path, min)) = &options.confidence {
        if !cloud.is_organised() {
            return Err(at(path)(ReadError::Unsupported(
                "--confidence needs an organised scan (a depth image)".into(),
            )));
        }
        let (w, h, conf) = tiff::read_confidence_tiff_file(conf_path)?;
        tiff::apply_confidence(&mut cloud, w, h, conf, *min).map_err(at(conf_path))?;
    }
    Ok(cloud)
}
