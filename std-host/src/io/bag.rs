//! ROS 2 bags: rosbag2's MCAP storage (the default since ROS 2 Iron), a `.mcap` file or a
//! rosbag2 folder (`metadata.yaml` beside one or more `.mcap` files, as `ros2 bag record`
//! writes it), read through the `mcap` crate (zstd and lz4 chunks); messages decoded by
//! [`super::ros`]. No ROS installation is needed.

use alloc::collections::BTreeMap;
use core::cell::Cell;
use std::path::{Path, PathBuf};

use super::mcap_index::{Entry, FileIndex, MessageData};
use super::ros::{
    decode_camera_info, decode_point_cloud2, decode_tf_message, MessageError, Transform,
};
use super::tiff::{Distortion, Pinhole};
use super::{ReadError, Units};
use crate::cloud::{CameraToBin, Cloud};

/// The rosbag2 schema names and encodings the reader expects.
pub const POINT_CLOUD2: &str = "sensor_msgs/msg/PointCloud2";
/// CameraInfo's schema name.
pub const CAMERA_INFO: &str = "sensor_msgs/msg/CameraInfo";
/// TFMessage's schema name (`/tf_static`, `/tf`).
pub const TF_MESSAGE: &str = "tf2_msgs/msg/TFMessage";

/// Why a bag could not give what was asked; one sentence after "BAG: ".
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BagError {
    /// A file of the bag could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Not a bag: no MCAP magic, or a folder without `metadata.yaml` and `.mcap` files.
    #[error("{}: {message}", path.display())]
    NotABag {
        /// The file or folder.
        path: PathBuf,
        /// What is missing.
        message: String,
    },
    /// The MCAP structure is broken (truncated chunk, bad record, bad compression).
    #[error("{}: {after}: malformed MCAP: {message}", path.display())]
    Mcap {
        /// The file.
        path: PathBuf,
        /// Where: after which message of the topic.
        after: String,
        /// The mcap crate's words.
        message: String,
    },
    /// The topic is not in the bag.
    #[error("{}: no topic `{topic}` in the bag (point cloud topics: {available})", path.display())]
    NoTopic {
        /// The bag.
        path: PathBuf,
        /// The topic asked for.
        topic: String,
        /// Topics that hold point clouds.
        available: String,
    },
    /// The topic's schema is not the expected message type or encoding.
    #[error("{}: topic `{topic}` carries `{found}`, expected {expected}", path.display())]
    WrongSchema {
        /// The bag.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// Schema name and encodings found.
        found: String,
        /// What was expected.
        expected: String,
    },
    /// Fewer messages than the index asked for, or none after the time.
    #[error("{}: topic `{topic}` has {count} messages; {asked}", path.display())]
    NoSuchMessage {
        /// The bag.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// Messages it has.
        count: usize,
        /// What was asked.
        asked: String,
    },
    /// A message that does not decode or lies about its sizes.
    #[error("{}: topic `{topic}` message {index}: {source}", path.display())]
    Message {
        /// The bag.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// The message's index in the topic, from 0.
        index: usize,
        /// What is wrong.
        source: MessageError,
    },
    /// A frame chain that `/tf_static` does not hold.
    #[error("{}: {message}", path.display())]
    Transform {
        /// The bag.
        path: PathBuf,
        /// What is missing.
        message: String,
    },
}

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

    /// Every topic with its schema name and message count, and for point clouds the size,
    /// frame and fields of the first message.
    pub fn info(&self) -> Result<Vec<TopicInfo>, BagError> {
        let mut topics: BTreeMap<String, TopicInfo> = BTreeMap::new();
        let n = Cell::new(0usize);
        self.for_each_message(
            |f, m| {
                n.set(n.get() + 1);
                let schema = m.channel.schema.as_ref().map_or("", |s| s.name.as_str());
                let t = topics
                    .entry(m.channel.topic.clone())
                    .or_insert_with(|| TopicInfo {
                        topic: m.channel.topic.clone(),
                        schema: schema.to_owned(),
                        message_encoding: m.channel.message_encoding.clone(),
                        count: 0,
                        first: None,
                        first_time_ns: m.log_time,
                        last_time_ns: m.log_time,
                    });
                if t.count == 0 && schema == POINT_CLOUD2 {
                    let data = self.data(f, m, &m.channel.topic, 0);
                    let decoded = data.as_ref().map(|d| decode_point_cloud2(d));
                    t.first = Some(match decoded {
                        Err(e) => format!("first message does not read: {e}"),
                        Ok(Ok(c)) => format!(
                            "{} x {}, point_step {}, frame `{}`, fields {}{}",
                            c.width,
                            c.height,
                            c.point_step,
                            c.header.frame_id,
                            c.field_names(),
                            if c.is_dense { "" } else { ", not dense" }
                        ),
                        Ok(Err(e)) => format!("first message does not decode: {e}"),
                    });
                }
                t.count += 1;
                t.first_time_ns = t.first_time_ns.min(m.log_time);
                t.last_time_ns = t.last_time_ns.max(m.log_time);
                Ok(true)
            },
            || format!("after message {} of the bag", n.get()),
        )?;
        Ok(topics.into_values().collect())
    }

    /// The schema name, schema encoding and message encoding of the topic's first message.
    fn schema_of(&self, topic: &str) -> Result<Option<(String, String, String)>, BagError> {
        let mut found = None;
        self.for_each_message(
            |_, m| {
                if m.channel.topic == topic {
                    let (name, enc) = m
                        .channel
                        .schema
                        .as_ref()
                        .map_or((String::new(), String::new()), |s| {
                            (s.name.clone(), s.encoding.clone())
                        });
                    found = Some((name, enc, m.channel.message_encoding.clone()));
                    return Ok(false);
                }
                Ok(true)
            },
            || "while looking for the topic".into(),
        )?;
        Ok(found)
    }

    fn check_topic(&self, topic: &str, expected: &str) -> Result<(), BagError> {
        match self.schema_of(topic)? {
            None => {
                let clouds: Vec<String> = self
                    .info()?
                    .into_iter()
                    .filter(|t| t.schema == POINT_CLOUD2)
                    .map(|t| t.topic)
                    .collect();
                Err(BagError::NoTopic {
                    path: self.path.clone(),
                    topic: topic.to_owned(),
                    available: if clouds.is_empty() {
                        "none".into()
                    } else {
                        clouds.join(", ")
                    },
                })
            }
            Some((name, enc, msg_enc))
                if name != expected || enc != "ros2msg" || msg_enc != "cdr" =>
            {
                Err(BagError::WrongSchema {
                    path: self.path.clone(),
                    topic: topic.to_owned(),
                    found: format!(
                        "{name}` (schema encoding `{enc}`, message encoding `{msg_enc}`)"
                    ),
                    expected: format!("`{expected}` in `ros2msg` / `cdr`"),
                })
            }
            Some(_) => Ok(()),
        }
    }

    /// The selected message's bytes on a topic of the expected schema, with its index and
    /// log time (ns).
    fn message(
        &self,
        topic: &str,
        expected: &str,
        selection: Selection,
    ) -> Result<(usize, u64, MessageData<'_>), BagError> {
        self.check_topic(topic, expected)?;
        let mut start: Option<u64> = None;
        let index = Cell::new(0usize);
        let mut found = None;
        // With Nearest: (distance, index, file, entry) of the nearest so far.
        let mut nearest: Option<(u64, usize, &BagFile, &Entry)> = None;
        self.for_each_message(
            |f, m| {
                let t0 = *start.get_or_insert(m.log_time);
                if m.channel.topic != topic {
                    return Ok(true);
                }
                let hit = match selection {
                    Selection::Index(n) => index.get() == n,
                    #[allow(clippy::cast_precision_loss)]
                    Selection::Time(s) => (m.log_time.saturating_sub(t0)) as f64 * 1e-9 >= s,
                    Selection::Nearest(at) => {
                        let d = m.log_time.abs_diff(at);
                        if nearest
                            .as_ref()
                            .is_none_or(|b| d < b.0 || (d == b.0 && m.log_time < b.3.log_time))
                        {
                            nearest = Some((d, index.get(), f, m));
                        }
                        false
                    }
                };
                if hit {
                    found = Some((index.get(), f, m));
                    return Ok(false);
                }
                index.set(index.get() + 1);
                Ok(true)
            },
            || format!("topic `{topic}` after message {}", index.get()),
        )?;
        let (i, f, m) = found
            .or(nearest.map(|(_, i, f, m)| (i, f, m)))
            .ok_or_else(|| BagError::NoSuchMessage {
                path: self.path.clone(),
                topic: topic.to_owned(),
                count: index.get(),
                asked: match selection {
                    Selection::Index(n) => {
                        format!("--index {n} asks for message {n} (counting from 0)")
                    }
                    Selection::Time(s) => {
                        format!("none is logged {s} s or later after the bag's first message")
                    }
                    Selection::Nearest(_) => "the topic has no message".to_owned(),
                },
            })?;
        Ok((i, m.log_time, self.data(f, m, topic, i)?))
    }

    /// Reads one point cloud of `topic` into a camera-frame cloud in metres, with its frame
    /// and its log time (ns).
    pub fn point_cloud(
        &self,
        topic: &str,
        selection: Selection,
        units: Units,
    ) -> Result<(Cloud, String, u64), BagError> {
        let (index, logged, data) = self.message(topic, POINT_CLOUD2, selection)?;
        let err = |source| BagError::Message {
            path: self.path.clone(),
            topic: topic.to_owned(),
            index,
            source,
        };
        let msg = decode_point_cloud2(&data).map_err(err)?;
        let cloud = msg.to_cloud(units).map_err(err)?;
        Ok((cloud, msg.header.frame_id, logged))
    }

    /// The pinhole of the selected message of a CameraInfo topic (`k`, and `d` for the
    /// `plumb_bob` and `rational_polynomial` models).
    pub fn camera_info(
        &self,
        topic: &str,
        selection: Selection,
    ) -> Result<(Pinhole, u32, u32), BagError> {
        let (index, _, data) = self.message(topic, CAMERA_INFO, selection)?;
        let err = |source| BagError::Message {
            path: self.path.clone(),
            topic: topic.to_owned(),
            index,
            source,
        };
        let info = decode_camera_info(&data).map_err(err)?;
        let k = info.k;
        let distortion = if info.d.iter().all(|&d| d == 0.0) {
            Distortion::NONE
        } else {
            match info.distortion_model.as_str() {
                "plumb_bob" | "rational_polynomial" => Distortion::from_opencv(&info.d)
                    .map_err(|e| err(MessageError::Invalid(format!("distortion `d`: {e}"))))?,
                other => {
                    return Err(err(MessageError::Invalid(format!(
                        "distortion model `{other}` (plumb_bob and rational_polynomial are read)"
                    ))))
                }
            }
        };
        let pinhole = Pinhole {
            distortion,
            ..Pinhole::ideal(k[0], k[4], k[2], k[5])
        };
        if !(k[0].is_finite() && k[0] > 0.0 && k[4].is_finite() && k[4] > 0.0) {
            return Err(err(MessageError::Invalid(format!(
                "camera matrix k = {k:?} has no positive focal lengths"
            ))));
        }
        Ok((pinhole, info.width, info.height))
    }

    /// Visits each transform of a `tf2_msgs/msg/TFMessage` topic with its message's log
    /// time, in file order; a topic the bag lacks has none.
    fn read_transforms(
        &self,
        topic: &str,
        mut visit: impl FnMut(u64, Transform),
    ) -> Result<(), BagError> {
        if self.schema_of(topic)?.is_none() {
            return Ok(());
        }
        self.check_topic(topic, TF_MESSAGE)?;
        let index = Cell::new(0usize);
        self.for_each_message(
            |f, m| {
                if m.channel.topic == topic {
                    let data = self.data(f, m, topic, index.get())?;
                    let tfs = decode_tf_message(&data).map_err(|source| BagError::Message {
                        path: self.path.clone(),
                        topic: topic.to_owned(),
                        index: index.get(),
                        source,
                    })?;
                    for t in tfs {
                        visit(m.log_time, t);
                    }
                    index.set(index.get() + 1);
                }
                Ok(true)
            },
            || format!("topic `{topic}` after message {}", index.get()),
        )
    }

    /// The transform from `frame` to `bin_frame` from the bag's `/tf_static`, chaining
    /// child-to-parent transforms (each `TransformStamped` is the child's pose in its parent).
    pub fn static_transform(&self, frame: &str, bin_frame: &str) -> Result<CameraToBin, BagError> {
        let mut parents: BTreeMap<String, Transform> = BTreeMap::new();
        self.read_transforms("/tf_static", |_, t| {
            parents.insert(t.child.clone(), t);
        })?;
        self.chain(&parents, frame, bin_frame, "/tf_static")
    }

    /// The transform from `frame` to `bin_frame` at log time `at` (ns): `/tf_static`'s
    /// transforms, and for each frame `/tf` gives but `/tf_static` does not, the one of the
    /// `/tf` message logged nearest `at` (of two as near, the earlier), chained as in
    /// [`Self::static_transform`]. A moving camera or bin is read at the cloud's time.
    pub fn transform(
        &self,
        frame: &str,
        bin_frame: &str,
        at: u64,
    ) -> Result<CameraToBin, BagError> {
        let mut parents: BTreeMap<String, Transform> = BTreeMap::new();
        self.read_transforms("/tf_static", |_, t| {
            parents.insert(t.child.clone(), t);
        })?;
        let mut moving: BTreeMap<String, (u64, Transform)> = BTreeMap::new();
        self.read_transforms("/tf", |logged, t| {
            let d = logged.abs_diff(at);
            if moving.get(&t.child).is_none_or(|(best, _)| d < *best) {
                moving.insert(t.child.clone(), (d, t));
            }
        })?;
        for (child, (_, t)) in moving {
            parents.entry(child).or_insert(t);
        }
        self.chain(&parents, frame, bin_frame, "/tf_static and /tf")
    }

    /// Chains child-to-parent transforms from `frame` up to `bin_frame`.
    fn chain(
        &self,
        parents: &BTreeMap<String, Transform>,
        frame: &str,
        bin_frame: &str,
        topics: &str,
    ) -> Result<CameraToBin, BagError> {
        let mut m = CameraToBin::IDENTITY.matrix;
        let mut at = frame.to_owned();
        let mut chain = vec![at.clone()];
        // A frame tree is shallow; the bound stops a cycle.
        for _ in 0..64 {
            if at == bin_frame {
                return Ok(CameraToBin { matrix: m });
            }
            let Some(t) = parents.get(&at) else { break };
            m = compose(&transform_matrix(t), &m);
            at.clone_from(&t.parent);
            chain.push(at.clone());
        }
        Err(BagError::Transform {
            path: self.path.clone(),
            message: format!(
                "no chain of transforms in {topics} from the cloud's frame `{frame}` to --bin-frame `{bin_frame}` (followed {}; {} frames with a parent in the bag)",
                chain.join(" -> "),
                parents.len()
            ),
        })
    }
}

fn transform_matrix(t: &Transform) -> [[f64; 4]; 4] {
    let [x, y, z, w] = t.rotation_xyzw;
    let n = (x * x + y * y + z * z + w * w).sqrt();
    let (x, y, z, w) = if n > 0.0 {
        (x / n, y / n, z / n, w / n)
    } else {
        (0.0, 0.0, 0.0, 1.0)
    };
    let tr = t.translation;
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
            tr[0],
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
            tr[1],
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
            tr[2],
        ],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

fn compose(a: &[[f64; 4]; 4], b: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut out = [[0.0; 4]; 4];
    for r in 0..4 {
        for c in 0..4 {
            out[r][c] = (0..4).map(|k| a[r][k] * b[k][c]).sum();
        }
    }
    out
}

/// One topic of a bag, as `budge bag-info` lists it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TopicInfo {
    /// Topic name.
    pub topic: String,
    /// Schema name (`sensor_msgs/msg/PointCloud2`, ...).
    pub schema: String,
    /// Message encoding (`cdr`).
    pub message_encoding: String,
    /// Messages on the topic.
    pub count: usize,
    /// For point clouds: size, point step, frame and fields of the first message.
    pub first: Option<String>,
    /// First log time, ns.
    pub first_time_ns: u64,
    /// Last log time, ns.
    pub last_time_ns: u64,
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
