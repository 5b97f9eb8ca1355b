//! A reader's error ([`ReadError`]) and the same with the file it concerns ([`FileError`]),
//! with the file-access helpers that name the file.

use std::path::{Path, PathBuf};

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
