//! Scan file kinds, recognised by their names and their first bytes.

use std::path::Path;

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
    /// MCAP (ROS 2 bag storage): read through [`super::bag`], not as a single scan.
    Mcap,
}

const PNG_MAGIC: &[u8] = b"\x89PNG\r\n\x1a\n";
/// The most leading bytes [`ScanFormat::sniff`] looks at.
pub(super) const SNIFF_BYTES: usize = 4096;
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
pub(super) fn leading_bytes(bytes: &[u8]) -> String {
    if bytes.is_empty() {
        return "nothing (empty file)".into();
    }
    let head = &bytes[..bytes.len().min(8)];
    format!("`{}`", head.escape_ascii())
}
