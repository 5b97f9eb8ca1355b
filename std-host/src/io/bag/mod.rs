//! ROS 2 bags: rosbag2's MCAP storage (the default since ROS 2 Iron), a `.mcap` file or a
//! rosbag2 folder (`metadata.yaml` beside one or more `.mcap` files, as `ros2 bag record`
//! writes it), read through the `mcap` crate (zstd and lz4 chunks); messages decoded by
//! [`super::ros`]. No ROS installation is needed.
//!
//! By concern: this file the bag's files and their message lists; `error.rs` [`BagError`];
//! `topics.rs` listing topics and selecting a message; `messages.rs` decoding a cloud and a
//! camera's intrinsics; `frames.rs` the `/tf_static` and `/tf` frame chains.

use std::path::{Path, PathBuf};

use super::mcap_index::{Entry, FileIndex, MessageData};
use super::ros::MessageError;
use super::{ReadError, Units};
use crate::cloud::Cloud;

mod error;
mod frames;
mod messages;
mod topics;

pub use error::BagError;
pub use topics::TopicInfo;

/// The rosbag2 schema names and encodings the reader expects.
pub const POINT_CLOUD2: &str = "sensor_msgs/msg/PointCloud2";
/// CameraInfo's schema name.
pub const CAMERA_INFO: &str = "sensor_msgs/msg/CameraInfo";
/// TFMessage's schema name (`/tf_static`, `/tf`).
pub const TF_MESSAGE: &str = "tf2_msgs/msg/TFMessage";

/// Which message of a topic.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Selection {
    /// The N-th message of the topic, from 0.
    Index(usize),
    /// The first message logged at or after this many seconds from the bag's first message.
    Time(f64),
    /// The message logged nearest this log time (ns, the bag's clock); of two as near, the
    /// earlier.
    Nearest(u64),
}

/// A bag's files in order, each mapped (or in memory) and its messages listed.
#[derive(Debug)]
pub struct Bag {
    /// The path given (file or folder), for messages.
    pub path: PathBuf,
    /// Each `.mcap` file.
    pub files: Vec<BagFile>,
}

/// One `.mcap` file of a bag: its bytes and the list of its messages.
#[derive(Debug)]
pub struct BagFile {
    /// The file.
    pub path: PathBuf,
    bytes: FileBytes,
    index: FileIndex,
}

/// A file's bytes: mapped from disk, or given in memory.
#[derive(Debug)]
enum FileBytes {
    Mapped(memmap2::Mmap),
    Owned(Vec<u8>),
}

impl FileBytes {
    fn as_slice(&self) -> &[u8] {
        match self {
            Self::Mapped(m) => m,
            Self::Owned(v) => v,
        }
    }
}

/// Maps a file read-only. A bag's clouds are read in place (no copy of the file, none of a
/// message), and only the pages of what is read are loaded.
#[allow(unsafe_code)]
fn map(file: &std::fs::File) -> std::io::Result<memmap2::Mmap> {
    // SAFETY: the map is read-only and private to this process; its bytes are only read
    // through bounds-checked slices. A bag recorder truncating the file while it is read
    // could end the process with SIGBUS: bags are read after they are recorded.
    unsafe { memmap2::Mmap::map(file) }
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> BagError + '_ {
    move |source| BagError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Orders `NAME_2.mcap` before `NAME_10.mcap` (rosbag2's split files), then by name.
fn split_index(p: &Path) -> (u64, String) {
    let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    let n = stem
        .rsplit('_')
        .next()
        .and_then(|d| d.parse().ok())
        .unwrap_or(0);
    (n, stem.to_owned())
}

impl Bag {
    /// Opens a `.mcap` file or a rosbag2 folder (its `.mcap` files in split order).
    pub fn open(path: &Path) -> Result<Self, BagError> {
        let meta = std::fs::metadata(path).map_err(io(path))?;
        let paths = if meta.is_dir() {
            if !path.join("metadata.yaml").is_file() {
                return Err(BagError::NotABag {
                    path: path.to_path_buf(),
                    message: "a folder without metadata.yaml is not a rosbag2 bag".into(),
                });
            }
            let mut v: Vec<PathBuf> = std::fs::read_dir(path)
                .map_err(io(path))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.extension()
                        .and_then(|e| e.to_str())
                        .is_some_and(|e| e.eq_ignore_ascii_case("mcap"))
                })
                .collect();
            v.sort_by_key(|p| split_index(p));
            if v.is_empty() {
                return Err(BagError::NotABag {
                    path: path.to_path_buf(),
                    message: "the rosbag2 folder holds no .mcap file (only MCAP storage is read; a .db3 bag can be converted with `ros2 bag convert`)".into(),
                });
            }
            v
        } else {
            vec![path.to_path_buf()]
        };
        let mut files = Vec::with_capacity(paths.len());
        for p in paths {
            let bytes = std::fs::File::open(&p)
                .and_then(|f| map(&f))
                .map_err(io(&p))?;
            files.push((p, FileBytes::Mapped(bytes)));
        }
        Self::from_bytes(path.to_path_buf(), files)
    }

    /// A bag of files already in memory (tests, fuzzing).
    pub fn from_files(path: PathBuf, files: Vec<(PathBuf, Vec<u8>)>) -> Result<Self, BagError> {
        let files = files
            .into_iter()
            .map(|(p, b)| (p, FileBytes::Owned(b)))
            .collect();
        Self::from_bytes(path, files)
    }

    fn from_bytes(path: PathBuf, files: Vec<(PathBuf, FileBytes)>) -> Result<Self, BagError> {
        let mut listed = Vec::with_capacity(files.len());
        for (p, bytes) in files {
            if !bytes.as_slice().starts_with(super::MCAP_MAGIC) {
                return Err(BagError::NotABag {
                    path: p,
                    message: "not an MCAP file (no MCAP magic bytes at the start)".into(),
                });
            }
            let index = FileIndex::new(bytes.as_slice());
            listed.push(BagFile {
                path: p,
                bytes,
                index,
            });
        }
        Ok(Self {
            path,
            files: listed,
        })
    }

    /// Visits every message of the bag in file order (its file and entry: channel, log
    /// time); `visit` returns false to stop. A file's damage is reported where its list
    /// ends, with `counted`'s words for where.
    fn for_each_message<'b>(
        &'b self,
        mut visit: impl FnMut(&'b BagFile, &'b Entry) -> Result<bool, BagError>,
        mut counted: impl FnMut() -> String,
    ) -> Result<(), BagError> {
        for f in &self.files {
            for e in &f.index.entries {
                if !visit(f, e)? {
                    return Ok(());
                }
            }
            if let Some(e) = &f.index.damage {
                return Err(BagError::Mcap {
                    path: f.path.clone(),
                    after: counted(),
                    message: e.to_string(),
                });
            }
        }
        Ok(())
    }

    /// Names message `index` of `topic` in a decoding error: `.map_err(self.message_error(..))`.
    fn message_error<'e>(
        &'e self,
        topic: &'e str,
        index: usize,
    ) -> impl Fn(MessageError) -> BagError + Copy + 'e {
        move |source| BagError::Message {
            path: self.path.clone(),
            topic: topic.to_owned(),
            index,
            source,
        }
    }

    /// The data of a listed message: a slice of its file, or of its chunk decompressed.
    fn data<'b>(
        &'b self,
        file: &'b BagFile,
        entry: &Entry,
        topic: &str,
        index: usize,
    ) -> Result<MessageData<'b>, BagError> {
        file.index
            .data(file.bytes.as_slice(), entry)
            .map_err(|e| BagError::Mcap {
                path: file.path.clone(),
                after: format!("topic `{topic}` message {index}"),
                message: e.to_string(),
            })
    }
}

/// Reads one point cloud from bag bytes (one MCAP file), for the fuzz target: every input
/// gives a cloud or a typed error.
pub fn read_point_cloud_bytes(bytes: &[u8], topic: &str, index: usize) -> Result<Cloud, ReadError> {
    let bag = Bag::from_files(
        PathBuf::from("bag.mcap"),
        vec![(PathBuf::from("bag.mcap"), bytes.to_vec())],
    )
    .map_err(|e| ReadError::Invalid(e.to_string()))?;
    bag.point_cloud(topic, Selection::Index(index), Units::Auto)
        .map(|(c, _, _)| c)
        .map_err(|e| ReadError::Invalid(e.to_string()))
}
