//! Why the messages of an MCAP file could not be listed or fetched.

use mcap::McapError;

/// Why the messages of an MCAP file could not be listed or fetched.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StreamError {
    /// The mcap crate refused a schema or channel record, or its link.
    #[error(transparent)]
    Mcap(#[from] McapError),
    /// A record that runs past the end of the file.
    #[error("the record at byte {at} (opcode {opcode:#04x}) needs {declared} bytes where the file has {left} (truncated?)")]
    Truncated {
        /// The record's offset in the file.
        at: usize,
        /// Its opcode.
        opcode: u8,
        /// Its size with opcode and length.
        declared: u64,
        /// The file's bytes left at it.
        left: u64,
    },
    /// The file ends between records, before its footer.
    #[error("the file ends after {0} bytes without a footer record (truncated?)")]
    NoFooter(usize),
    /// A record inside a chunk that runs past the chunk's end.
    #[error("the chunk at byte {chunk} holds a record of {declared} bytes where {left} remain")]
    ChunkOverrun {
        /// The chunk record's offset in the file.
        chunk: usize,
        /// The inner record's size with its opcode and length (9 bytes when cut short).
        declared: u64,
        /// The chunk's bytes left at the record.
        left: u64,
    },
    /// A chunk, message or message index record too short for its fixed fields.
    #[error("the {record} record at byte {at} is too short for its fields")]
    Short {
        /// `chunk`, `message` or `message index`.
        record: &'static str,
        /// Its offset in the file (or in its chunk's uncompressed records).
        at: usize,
    },
    /// A schema or channel record whose field is longer than the record.
    #[error("a {record} record declares a field of {declared} bytes where {left} remain")]
    FieldTooLong {
        /// `schema` or `channel`.
        record: &'static str,
        /// The field's declared length.
        declared: u64,
        /// The record's bytes after the length.
        left: usize,
    },
    /// A chunk whose uncompressed size its compressed bytes cannot hold.
    #[error("the chunk at byte {chunk} declares {declared} uncompressed bytes, more than its {compression} data can hold ({bound})")]
    ChunkTooLarge {
        /// The chunk record's offset.
        chunk: usize,
        /// `zstd`, `lz4`, or the name given.
        compression: String,
        /// Its declared uncompressed size.
        declared: u64,
        /// The most its compressed bytes can encode (see [`super::MAX_CHUNK_BYTES`]).
        bound: u64,
    },
    /// A chunk whose compression is unknown or whose bytes do not decompress to its size.
    #[error("the chunk at byte {chunk} does not decompress: {message}")]
    Decompress {
        /// The chunk record's offset.
        chunk: usize,
        /// What went wrong.
        message: String,
    },
    /// A message on a channel no channel record defines.
    #[error("message {sequence} is on channel {channel}, which no channel record defines")]
    UnknownChannel {
        /// The message's sequence number (0 when listed from an index).
        sequence: u32,
        /// Its channel ID.
        channel: u16,
    },
    /// A message index entry that does not point at the message it lists.
    #[error("the message index of the chunk at byte {chunk} lists a message of channel {channel} at offset {offset}, which holds none")]
    BadIndex {
        /// The chunk record's offset.
        chunk: usize,
        /// The channel indexed.
        channel: u16,
        /// The offset into the chunk's uncompressed records.
        offset: u64,
    },
}
