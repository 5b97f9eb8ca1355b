//! Why a bag could not give what was asked.

use std::path::PathBuf;

use crate::io::ros::MessageError;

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
