//! File formats: readers from byte slices (fuzzable) with path wrappers that name the file,
//! and writers for the formats the simulator exports.
//!
//! Every reader converts to metres once, here at the edge; nothing past `io` sees millimetres.

pub mod bag;
pub mod config;
pub mod lens;
pub mod mcap_index;
pub mod pcd;
pub mod ply;
pub mod png;
pub mod ros;
pub mod tiff;

use std::path::{Path, PathBuf};

use crate::cloud::{Cloud, Intrinsics};
use tiff::Pinhole;

/// Length unit of coordinates in a file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Units {
    /// Millimetres (PhoXi exports).
    Millimetres,
    /// Metres.
    Metres,
    /// PhoXi PLY files are millimetres; for other files and float depth images,
    /// millimetres when the median distance of the valid points from the camera exceeds
    /// 20 units (a bin camera sees nothing 20 m away), else metres.
    #[default]
    Auto,
}

/// A scene seen from a bin camera is within a few metres; a median range above this many
/// file units means the file is in millimetres.
pub const AUTO_MM_THRESHOLD: f32 = 20.0;

impl Units {
    /// Scale from file units to metres, resolving `Auto` from the points given.
    pub(crate) fn scale_for(self, points: impl Iterator<Item = [f32; 3]>) -> f32 {
        match self {
            Units::Millimetres => 1e-3,
            Units::Metres => 1.0,
            Units::Auto => {
                // The median of n finite ranges (the element at n / 2 in sorted order)
                // exceeds the threshold exactly when at least n - n / 2 of them do: a count,
                // with no copy or selection of the ranges.
                let (mut finite, mut above) = (0usize, 0usize);
                for p in points {
                    let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                    if r.is_finite() {
                        finite += 1;
                        above += usize::from(r > AUTO_MM_THRESHOLD);
                    }
                }
                if finite > 0 && above >= finite - finite / 2 {
                    1e-3
                } else {
                    1.0
                }
            }
        }
    }
}

/// Why bytes could not be read as a cloud. Each message reads after "FILE: ".
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReadError {
    /// The PLY parser refused the bytes.
    #[error("malformed PLY: {0}")]
    Ply(String),
    /// The PCD parser refused the bytes.
    #[error("malformed PCD: {0}")]
    Pcd(String),
    /// The TIFF decoder refused the bytes.
    #[error("malformed TIFF: {0}")]
    Tiff(String),
    /// The PNG decoder refused the bytes.
    #[error("malformed PNG: {0}")]
    Png(String),
    /// The header promises more data than the file holds.
    #[error("the header declares {declared} bytes of {what} but only {available} bytes follow it (truncated file or a header that lies about its size)")]
    Truncated {
        /// What is short.
        what: String,
        /// Bytes the header implies.
        declared: u64,
        /// Bytes present.
        available: u64,
    },
    /// A required element or property is absent.
    #[error("missing {0}")]
    Missing(String),
    /// The raster size disagrees with the number of points.
    #[error(
        "the raster is {width} x {height} = {expected} pixels but the file holds {found} points"
    )]
    RasterMismatch {
        /// Raster width, pixels.
        width: usize,
        /// Raster height, pixels.
        height: usize,
        /// width * height.
        expected: u64,
        /// Points actually declared.
        found: u64,
    },
    /// No valid point at all.
    #[error("the file holds no valid point")]
    Empty,
    /// A feature of the format that this reader does not handle.
    #[error("unsupported: {0}")]
    Unsupported(String),
    /// A value that cannot be right (non-finite intrinsics, zero size...).
    #[error("invalid value: {0}")]
    Invalid(String),
    /// The file is of no scan format this reader knows, by its first bytes.
    #[error("unknown scan format: the file starts with {start} (expected PLY `ply`, PCD `# .PCD` or `VERSION`, TIFF `II*` or `MM*`, PNG or MCAP magic bytes)")]
    UnknownFormat {
        /// The first bytes, escaped.
        start: String,
    },
    /// A depth image without the camera intrinsics that turn it into points.
    #[error("a depth image needs --intrinsics I.toml or --camera fx,fy,cx,cy (the pinhole that deprojects it)")]
    NeedsIntrinsics,
    /// A ROS 2 bag given where a single scan file is expected.
    #[error("this is an MCAP bag, not a single scan: read it with --bag BAG --topic TOPIC (`budge bag-info BAG` lists its topics)")]
    IsBag,
    /// A reader's error on a file whose name promises another format.
    #[error("{source} (the file's content is {detected} although its name says {named})")]
    Mismatch {
        /// Format found from the magic bytes.
        detected: &'static str,
        /// Format its extension names.
        named: &'static str,
        /// The reader's error.
        source: Box<ReadError>,
    },
}

/// A reader or writer error with the file it concerns: one sentence naming the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FileError {
    /// The file could not be opened, read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file's contents are wrong.
    #[error("{}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        source: ReadError,
    },
}

/// Reads a whole file, naming it in the error.
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>, FileError> {
    std::fs::read(path).map_err(|source| FileError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Opens a file for reading and says its length, naming it in the error.
pub(crate) fn open_file(path: &Path) -> Result<(std::fs::File, u64), FileError> {
    let io = |source| FileError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let len = file.metadata().map_err(io)?.len();
    Ok((file, len))
}

/// Attaches a path to a content error.
pub(crate) fn at(path: &Path) -> impl FnOnce(ReadError) -> FileError + '_ {
    move |source| FileError::Read {
        path: path.to_path_buf(),
        source,
    }
}

/// Scan file kinds the host reads, recognised by their first bytes ([`ScanFormat::sniff`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScanFormat {
    /// `ply`: PhoXi export, PCL organised PLY or plain point cloud.
    Ply,
    /// `# .PCD` / `VERSION`: PCL point cloud.
    Pcd,
    /// TIFF depth map (needs intrinsics).
    DepthTiff,
    /// PNG depth map, 8 or 16 bits (needs intrinsics).
    DepthPng,
    /// MCAP (ROS 2 bag storage): read through [`bag`], not as a single scan.
    Mcap,
}

const PNG_MAGIC: &[u8] = b"\x89PNG\r\n\x1a\n";
/// The most leading bytes [`ScanFormat::sniff`] looks at.
const SNIFF_BYTES: usize = 4096;
/// MCAP's magic (`\x89MCAP0\r\n`), the same as the `mcap` crate checks.
pub const MCAP_MAGIC: &[u8] = b"\x89MCAP0\r\n";

impl ScanFormat {
    /// The format a path's extension names, case-insensitively.
    pub fn of(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "ply" => Some(Self::Ply),
            "pcd" => Some(Self::Pcd),
            "tif" | "tiff" => Some(Self::DepthTiff),
            "png" => Some(Self::DepthPng),
            "mcap" => Some(Self::Mcap),
            _ => None,
        }
    }

    /// The format of a file's contents, from its magic bytes: `ply` and a line end, PCD's
    /// `# .PCD` comment or (comments skipped) its `VERSION` line, TIFF's `II*\0` / `MM\0*`
    /// (and BigTIFF's `+`), PNG's and MCAP's signatures.
    pub fn sniff(bytes: &[u8]) -> Option<Self> {
        if bytes.starts_with(b"ply\n") || bytes.starts_with(b"ply\r\n") {
            return Some(Self::Ply);
        }
        if [b"II*\0", b"MM\0*", b"II+\0", b"MM\0+"]
            .iter()
            .any(|m| bytes.starts_with(*m))
        {
            return Some(Self::DepthTiff);
        }
        if bytes.starts_with(PNG_MAGIC) {
            return Some(Self::DepthPng);
        }
        if bytes.starts_with(MCAP_MAGIC) {
            return Some(Self::Mcap);
        }
        // PCD: comment lines (PCL writes `# .PCD v0.7 - Point Cloud Data file format`),
        // then the `VERSION` line. Only the first 4 KiB are looked at.
        let head = &bytes[..bytes.len().min(SNIFF_BYTES)];
        for line in head.split(|&b| b == b'\n') {
            let line = line.strip_suffix(b"\r").unwrap_or(line);
            if line.starts_with(b"# .PCD") || line.starts_with(b"VERSION") {
                return Some(Self::Pcd);
            }
            if !(line.starts_with(b"#") || line.iter().all(u8::is_ascii_whitespace)) {
                break;
            }
        }
        None
    }

    /// The format's name in messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ply => "PLY",
            Self::Pcd => "PCD",
            Self::DepthTiff => "TIFF",
            Self::DepthPng => "PNG",
            Self::Mcap => "MCAP",
        }
    }
}

/// The first bytes of a file, escaped for a message.
fn leading_bytes(bytes: &[u8]) -> String {
    if bytes.is_empty() {
        return "nothing (empty file)".into();
    }
    let head = &bytes[..bytes.len().min(8)];
    format!("`{}`", head.escape_ascii())
}

/// How depth-image samples become metres.
///
/// Integer samples (8/16-bit PNG, uint8/uint16 TIFF) are `depth_scale` units per metre,
/// 1000 (millimetres) unless given, as Open3D, librealsense and OpenCV write them. Float
/// samples (float32/64 TIFF) are `depth_scale` units per metre when it is given, else in
/// `units` ([`Units::Auto`]: millimetres when the median depth exceeds 20, else metres).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DepthUnits {
    /// Units of float samples without `depth_scale`.
    pub units: Units,
    /// Sample units per metre (1000 for millimetres).
    pub depth_scale: Option<f64>,
}

/// Integer depth images' default units per metre: millimetres.
pub const DEFAULT_DEPTH_SCALE: f64 = 1000.0;

impl DepthUnits {
    /// Metres per sample for a depth image's samples.
    pub fn metres_per_sample(&self, samples: &[f32], integer: bool) -> Result<f64, ReadError> {
        if let Some(s) = self.depth_scale {
            if !(s.is_finite() && s > 0.0) {
                return Err(ReadError::Invalid(format!(
                    "depth scale {s} (units per metre must be positive and finite)"
                )));
            }
            return Ok(1.0 / s);
        }
        if integer {
            return Ok(1.0 / DEFAULT_DEPTH_SCALE);
        }
        // Depth along the optical axis stands in for the range: the same 20-unit rule.
        let depths = samples
            .iter()
            .filter(|d| d.is_finite() && **d > 0.0)
            .map(|&d| [0.0, 0.0, d]);
        Ok(f64::from(self.units.scale_for(depths)))
    }
}

/// Marks `(0, 0, 0)` (PhoXi's invalid pixel) and non-finite points as missing and scales the
/// rest to metres.
pub(crate) fn to_metres(raw: [f32; 3], scale: f32) -> Option<[f32; 3]> {
    if !(raw[0].is_finite() && raw[1].is_finite() && raw[2].is_finite()) {
        return None;
    }
    if raw == [0.0, 0.0, 0.0] {
        return None;
    }
    Some([raw[0] * scale, raw[1] * scale, raw[2] * scale])
}

/// Attaches a pinhole's intrinsics to an organised cloud of the same size (an unorganised
/// cloud has no raster for them).
pub fn attach_intrinsics(cloud: &mut Cloud, k: &Pinhole) {
    if cloud.is_organised() {
        cloud.intrinsics = Some(Intrinsics {
            width: u32::try_from(cloud.width).unwrap_or(u32::MAX),
            height: u32::try_from(cloud.height).unwrap_or(u32::MAX),
            fx: k.fx,
            fy: k.fy,
            cx: k.cx,
            cy: k.cy,
        });
    }
}

/// The `u32` sides of a `width` x `height` raster of `values` samples, for the image
/// writers; refused when the count does not match or a side does not fit.
pub(crate) fn raster_sides(
    values: usize,
    width: usize,
    height: usize,
) -> std::io::Result<(u32, u32)> {
    if values != width * height {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("{values} values for a {width} x {height} raster"),
        ));
    }
    Ok((
        u32::try_from(width).map_err(std::io::Error::other)?,
        u32::try_from(height).map_err(std::io::Error::other)?,
    ))
}

/// Drops missing points from an unorganised cloud (its contract: no `None` entries).
pub(crate) fn compact_unorganised(cloud: &mut Cloud) {
    if cloud.height > 1 {
        return;
    }
    let keep: Vec<bool> = cloud.points_cam.iter().map(Option::is_some).collect();
    let mut i = 0;
    cloud.points_cam.retain(|_| {
        i += 1;
        keep[i - 1]
    });
    if let Some(n) = cloud.normals_cam.as_mut() {
        let mut i = 0;
        n.retain(|_| {
            i += 1;
            keep[i - 1]
        });
    }
    if let Some(c) = cloud.confidence.as_mut() {
        let mut i = 0;
        c.retain(|_| {
            i += 1;
            keep[i - 1]
        });
    }
    cloud.width = cloud.points_cam.len();
}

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

#[cfg(test)]
mod tests {
    use super::*;

    /// The counting rule decides as the median of the ranges does, at and around the
    /// threshold, for odd and even counts, with non-finite points left out.
    #[test]
    fn auto_units_follow_the_median_range() {
        let median_rule = |ranges: &[f32]| {
            let mut r: Vec<f32> = ranges.iter().copied().filter(|r| r.is_finite()).collect();
            if r.is_empty() {
                return 1.0;
            }
            let mid = r.len() / 2;
            r.sort_by(f32::total_cmp);
            if r[mid] > AUTO_MM_THRESHOLD {
                1e-3
            } else {
                1.0
            }
        };
        let t = AUTO_MM_THRESHOLD;
        let cases: [&[f32]; 9] = [
            &[],
            &[f32::NAN],
            &[t],
            &[t * 1.01],
            &[1.0, t * 2.0],
            &[1.0, t, t * 2.0],
            &[1.0, 2.0, t * 2.0, t * 3.0],
            &[1.0, t * 2.0, t * 3.0, f32::INFINITY, f32::NAN],
            &[900.0, 850.0, 0.9, 870.0, 0.8, 0.85],
        ];
        for ranges in cases {
            let points = ranges.iter().map(|&r| [0.0, 0.0, r]);
            assert_eq!(
                Units::Auto.scale_for(points),
                median_rule(ranges),
                "{ranges:?}"
            );
        }
    }
}
