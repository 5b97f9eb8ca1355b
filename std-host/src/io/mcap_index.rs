//! The messages of an MCAP file in file order, found without copying a byte of message
//! data: one walk over the file's records (a hand-written reader over the file's bytes)
//! lists each message with its channel, log time and where its data lie; the data are
//! fetched only for the messages asked for.
//!
//! - A message outside chunks or in an uncompressed chunk is a slice of the file.
//! - A compressed chunk (zstd, lz4) is listed from the message index records that follow
//!   it, when every channel they name is known (from the file's records before or from the
//!   summary section's copies), and decompressed only when one of its messages is fetched;
//!   a chunk without message indexes is decompressed while listing. A message index that
//!   leaves out messages of its chunk hides them (the index is trusted for what it lists,
//!   and each message it points at is checked when fetched).
//!
//! Written by hand, not with the `mcap` crate's readers, because those copy every chunk and
//! message they yield, and size buffers by lengths read from the file before reading what
//! they describe (one lying length aborted the process: the fuzz findings in
//! `fuzz/seeds/bag`). Here every length is checked against the bytes present first: a
//! record inside a chunk must end inside it, a schema or channel field inside its record, a
//! chunk's uncompressed size within what its compressed bytes can encode. Schema and channel
//! records are parsed by the crate once their fields are known to fit, and linked by its
//! `ChannelAccumulator` (schema ID 0 is invalid, a redefinition must match, a channel's
//! schema must come first). Header, statistics, attachments, metadata and the summary's
//! indexes are skipped: messages need only schemas and channels.

use alloc::sync::Arc;
use core::ops::{Deref, Range};
use std::io::Read;

use mcap::read::ChannelAccumulator;
use mcap::records::{op, Record};
use mcap::{Channel, McapError};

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
        /// The most its compressed bytes can encode (see [`MAX_CHUNK_BYTES`]).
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

/// The most bytes one zstd input byte can stand for: an RLE block is 4 bytes (a 3-byte
/// header and the byte) for at most 128 KiB of output (RFC 8878 §3.1.1.2), the densest
/// any zstd block encodes.
const ZSTD_MAX_RATIO: u64 = 128 * 1024 / 4;
/// LZ4's densest sequence spends one more byte per 255 bytes of match length.
const LZ4_MAX_RATIO: u64 = 255;
/// No message of a point cloud bag comes near this (a 4096 x 3000 cloud of 32-byte points
/// is 393 MB); a chunk declaring more is not trusted with an allocation.
pub const MAX_CHUNK_BYTES: u64 = 1 << 30;

/// The largest uncompressed size a chunk can hold given its compressed size: bounded by
/// the compression's densest encoding and [`MAX_CHUNK_BYTES`]; 0 for an unknown
/// compression.
fn chunk_bound(compression: &[u8], compressed: u64) -> u64 {
    let ratio = match compression {
        b"" => 1,
        b"zstd" => ZSTD_MAX_RATIO,
        b"lz4" => LZ4_MAX_RATIO,
        _ => 0,
    };
    compressed.saturating_mul(ratio).min(MAX_CHUNK_BYTES)
}

fn u16_at(b: &[u8], at: usize) -> Option<u16> {
    let s = b.get(at..at.checked_add(2)?)?;
    Some(u16::from_le_bytes(s.try_into().ok()?))
}

fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    let s = b.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes(s.try_into().ok()?))
}

fn u64_at(b: &[u8], at: usize) -> Option<u64> {
    let s = b.get(at..at.checked_add(8)?)?;
    Some(u64::from_le_bytes(s.try_into().ok()?))
}

/// The records (opcode, u64 length, body) of `bytes[start..end]`, each checked to end
/// inside; `Err((declared, left))` for one that does not (a header cut short counts 9).
fn records(
    bytes: &[u8],
    start: usize,
    end: usize,
) -> impl Iterator<Item = Result<(usize, u8, Range<usize>), (u64, u64)>> + '_ {
    let mut at = start;
    core::iter::from_fn(move || {
        if at >= end {
            return None;
        }
        let left = (end - at) as u64;
        let Some(len) = u64_at(bytes, at + 1).filter(|_| left >= 9) else {
            at = end;
            return Some(Err((9, left)));
        };
        let declared = len.saturating_add(9);
        if declared > left {
            at = end;
            return Some(Err((declared, left)));
        }
        let record = (at, bytes[at], at + 9..at + 9 + len as usize);
        at += declared as usize;
        Some(Ok(record))
    })
}

/// Checks that each length-prefixed field of a schema (name, encoding, data) or channel
/// (topic, message encoding, metadata map and its strings) record fits in the record.
fn fields_fit(opcode: u8, body: &[u8]) -> Result<(), StreamError> {
    let (record, mut at, fields) = match opcode {
        op::SCHEMA => ("schema", 2, 3),
        op::CHANNEL => ("channel", 4, 2),
        _ => return Ok(()),
    };
    let field = |at: usize| -> Result<(usize, usize), StreamError> {
        let left = body.len().saturating_sub(at + 4);
        let declared = u32_at(body, at).map_or(u64::MAX, u64::from);
        match usize::try_from(declared).ok().filter(|&n| n <= left) {
            Some(n) => Ok((at + 4, at + 4 + n)),
            None => Err(StreamError::FieldTooLong {
                record,
                declared,
                left,
            }),
        }
    };
    for _ in 0..fields {
        at = field(at)?.1;
    }
    if opcode == op::CHANNEL {
        // The metadata map: a byte length, then key and value strings.
        let (mut entry, end) = field(at)?;
        while entry < end {
            entry = field(field(entry)?.1)?.1;
        }
    }
    Ok(())
}

/// Adds a schema or channel record's body to the accumulator, its fields checked first.
fn add_definition(
    channels: &mut ChannelAccumulator<'static>,
    opcode: u8,
    body: &[u8],
) -> Result<(), StreamError> {
    fields_fit(opcode, body)?;
    match mcap::parse_record(opcode, body)? {
        Record::Schema { header, data } => channels.add_schema_from_slice(header, &data)?,
        Record::Channel(c) => channels.add_channel(c)?,
        _ => {}
    }
    Ok(())
}

/// A message record's channel ID, sequence, log time and data (publish time skipped), from
/// its body at `body` of `bytes`.
fn message_header(bytes: &[u8], body: Range<usize>) -> Option<(u16, u32, u64, Range<usize>)> {
    let b = bytes.get(body.clone())?;
    let data = body.start.checked_add(22)?..body.end;
    (b.len() >= 22).then_some((u16_at(b, 0)?, u32_at(b, 2)?, u64_at(b, 6)?, data))
}

/// The message record at `at` with its body at `body` of `bytes`, as found by the walk.
fn found_message(bytes: &[u8], at: usize, body: Range<usize>) -> Result<Found, StreamError> {
    let (channel, sequence, log_time, data) =
        message_header(bytes, body).ok_or(StreamError::Short {
            record: "message",
            at,
        })?;
    Ok(Found::Message {
        channel,
        sequence,
        log_time,
        data,
    })
}

/// One chunk record: where it is and how its records are stored.
#[derive(Clone, Debug)]
struct Chunk {
    /// The chunk record's offset in the file.
    at: usize,
    /// The compression's name (`zstd`, `lz4`; empty for none).
    compression: String,
    /// The declared size of its records uncompressed.
    uncompressed: u64,
    /// Its records, as stored, in the file.
    stored: Range<usize>,
}

/// A chunk's fields: start and end time, uncompressed size, CRC, compression, stored size,
/// then the records. `None` when its fixed fields do not fit `body`; the stored records may
/// extend past `body` when the file is cut short (their declared range is returned).
fn chunk_of(bytes: &[u8], at: usize, body: Range<usize>) -> Option<Chunk> {
    let b = bytes.get(body.start..body.end.min(bytes.len()))?;
    let uncompressed = u64_at(b, 16)?;
    let name_len = usize::try_from(u32_at(b, 28)?).ok()?;
    let name = b.get(32..32usize.checked_add(name_len)?)?;
    let stored_len = usize::try_from(u64_at(b, 32 + name_len)?).ok()?;
    let start = body.start + 40 + name_len;
    let end = start.checked_add(stored_len)?;
    Some(Chunk {
        at,
        compression: String::from_utf8_lossy(name).into_owned(),
        uncompressed,
        stored: start..end,
    })
}

/// Where a message's data are.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Location {
    /// Bytes of the file.
    Plain { start: usize, end: usize },
    /// The message record at `offset` of chunk `chunk`'s uncompressed records.
    Compressed { chunk: usize, offset: u64 },
}

/// One message of the file: its channel (topic, schema, encodings), log time (ns) and
/// where its data are ([`FileIndex::data`] fetches them).
#[derive(Clone, Debug)]
pub struct Entry {
    /// The message's channel, linked to its schema.
    pub channel: Arc<Channel<'static>>,
    /// Log time, ns.
    pub log_time: u64,
    at: Location,
}

/// A message's data: a slice of the file, or of its decompressed chunk.
#[derive(Debug)]
pub enum MessageData<'a> {
    /// Borrowed from the file.
    Borrowed(&'a [u8]),
    /// Part of a decompressed chunk.
    InChunk {
        /// The chunk's records, decompressed.
        records: Vec<u8>,
        /// The message's data among them.
        data: Range<usize>,
    },
}

impl Deref for MessageData<'_> {
    type Target = [u8];

    fn deref(&self) -> &[u8] {
        match self {
            Self::Borrowed(b) => b,
            Self::InChunk { records, data } => &records[data.clone()],
        }
    }
}

/// What the walk over the top-level records found, in file order, before channels are
/// linked.
enum Found {
    /// A message outside a compressed chunk.
    Message {
        channel: u16,
        sequence: u32,
        log_time: u64,
        data: Range<usize>,
    },
    /// A compressed chunk and the (log time, offset, channel) of its message indexes.
    Chunk {
        chunk: usize,
        indexed: Option<Vec<(u64, u64, u16)>>,
    },
}

/// The messages of one MCAP file in file order: every message before the first damage,
/// then the damage, if any (so a message before a truncation can still be read).
#[derive(Debug)]
pub struct FileIndex {
    /// The messages listed.
    pub entries: Vec<Entry>,
    /// What stopped the listing before the file's footer.
    pub damage: Option<StreamError>,
    chunks: Vec<Chunk>,
}

impl FileIndex {
    /// Lists the messages of `bytes`, a whole MCAP file (magic included).
    #[must_use]
    pub fn new(bytes: &[u8]) -> Self {
        let mut channels = ChannelAccumulator::default();
        let mut found = Vec::new();
        let mut chunks = Vec::new();
        let walked = walk(bytes, &mut channels, &mut found, &mut chunks);
        let mut index = Self {
            entries: Vec::with_capacity(found.len()),
            damage: None,
            chunks,
        };
        let linked = index.link(bytes, &mut channels, found);
        // The first damage in file order: a message that cannot be linked comes before the
        // walk's stop, which ended the list of what was found.
        index.damage = linked.err().or(walked.err());
        index
    }

    /// Turns what the walk found into entries, decompressing the compressed chunks without
    /// a usable message index.
    fn link(
        &mut self,
        bytes: &[u8],
        channels: &mut ChannelAccumulator<'static>,
        found: Vec<Found>,
    ) -> Result<(), StreamError> {
        for f in found {
            match f {
                Found::Message {
                    channel,
                    sequence,
                    log_time,
                    data,
                } => {
                    let channel = channels
                        .get(channel)
                        .ok_or(StreamError::UnknownChannel { sequence, channel })?;
                    self.entries.push(Entry {
                        channel,
                        log_time,
                        at: Location::Plain {
                            start: data.start,
                            end: data.end,
                        },
                    });
                }
                Found::Chunk { chunk, indexed } => {
                    let known =
                        indexed.filter(|ix| ix.iter().all(|&(_, _, c)| channels.get(c).is_some()));
                    if let Some(mut ix) = known {
                        ix.sort_by_key(|&(_, offset, _)| offset);
                        for (log_time, offset, c) in ix {
                            if let Some(channel) = channels.get(c) {
                                self.entries.push(Entry {
                                    channel,
                                    log_time,
                                    at: Location::Compressed { chunk, offset },
                                });
                            }
                        }
                        continue;
                    }
                    let records = decompress(bytes, &self.chunks[chunk])?;
                    let at = self.chunks[chunk].at;
                    for r in self::records(&records, 0, records.len()) {
                        let (offset, opcode, body) =
                            r.map_err(|(declared, left)| StreamError::ChunkOverrun {
                                chunk: at,
                                declared,
                                left,
                            })?;
                        match opcode {
                            op::SCHEMA | op::CHANNEL => {
                                add_definition(channels, opcode, &records[body])?;
                            }
                            op::MESSAGE => {
                                let (c, sequence, log_time, _) = message_header(&records, body)
                                    .ok_or(StreamError::Short {
                                        record: "message",
                                        at: offset,
                                    })?;
                                let channel =
                                    channels.get(c).ok_or(StreamError::UnknownChannel {
                                        sequence,
                                        channel: c,
                                    })?;
                                self.entries.push(Entry {
                                    channel,
                                    log_time,
                                    at: Location::Compressed {
                                        chunk,
                                        offset: offset as u64,
                                    },
                                });
                            }
                            _ => {}
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// The data of a listed message of the file `bytes` (the file this index was made of):
    /// a slice of it, or of its chunk decompressed (each of whose records must end inside
    /// it, and whose record at the indexed offset must be a message of the entry's channel
    /// logged at its time).
    pub fn data<'a>(&self, bytes: &'a [u8], entry: &Entry) -> Result<MessageData<'a>, StreamError> {
        match entry.at {
            Location::Plain { start, end } => Ok(MessageData::Borrowed(&bytes[start..end])),
            Location::Compressed { chunk, offset } => {
                let c = &self.chunks[chunk];
                let records = decompress(bytes, c)?;
                let mut data = None;
                for r in self::records(&records, 0, records.len()) {
                    let (at, opcode, body) =
                        r.map_err(|(declared, left)| StreamError::ChunkOverrun {
                            chunk: c.at,
                            declared,
                            left,
                        })?;
                    if at as u64 == offset && opcode == op::MESSAGE {
                        data = message_header(&records, body)
                            .filter(|&(ch, _, t, _)| ch == entry.channel.id && t == entry.log_time)
                            .map(|(_, _, _, d)| d);
                    }
                }
                let data = data.ok_or(StreamError::BadIndex {
                    chunk: c.at,
                    channel: entry.channel.id,
                    offset,
                })?;
                Ok(MessageData::InChunk { records, data })
            }
        }
    }
}

/// Walks the top-level records after the magic to the footer: messages and uncompressed
/// chunks' messages are listed as found (their schemas and channels added), compressed
/// chunks with the message indexes that follow them, and the summary's schemas and channels
/// added. Stops at the first damage.
fn walk(
    bytes: &[u8],
    channels: &mut ChannelAccumulator<'static>,
    found: &mut Vec<Found>,
    chunks: &mut Vec<Chunk>,
) -> Result<(), StreamError> {
    let mut at = super::MCAP_MAGIC.len();
    loop {
        if at >= bytes.len() {
            return Err(StreamError::NoFooter(bytes.len()));
        }
        let left = (bytes.len() - at) as u64;
        let opcode = bytes[at];
        let declared = u64_at(bytes, at + 1).map_or(9, |l| l.saturating_add(9));
        if declared > left {
            // A chunk cut short: its records present are checked first, so an overrunning
            // record is reported as such rather than as the truncation.
            if opcode == op::CHUNK {
                if let Some(c) = chunk_of(bytes, at, at + 9..bytes.len()) {
                    if c.compression.is_empty() {
                        check_plain(bytes, &c)?;
                    }
                }
            }
            return Err(StreamError::Truncated {
                at,
                opcode,
                declared,
                left,
            });
        }
        let body = at + 9..at + declared as usize;
        match opcode {
            op::FOOTER => return Ok(()),
            op::SCHEMA | op::CHANNEL => add_definition(channels, opcode, &bytes[body.clone()])?,
            op::MESSAGE => found.push(found_message(bytes, at, body.clone())?),
            op::CHUNK => {
                let c = chunk_of(bytes, at, body.clone())
                    .filter(|c| c.stored.end <= body.end)
                    .ok_or(StreamError::Short {
                        record: "chunk",
                        at,
                    })?;
                if c.compression.is_empty() {
                    check_plain(bytes, &c)?;
                    list_plain(bytes, &c, channels, found)?;
                } else {
                    found.push(Found::Chunk {
                        chunk: chunks.len(),
                        indexed: None,
                    });
                    chunks.push(c);
                }
            }
            op::MESSAGE_INDEX => {
                if let Some(Found::Chunk { indexed, .. }) = found.last_mut() {
                    let b = &bytes[body.clone()];
                    // Channel ID, then a u32 byte length of (log time, offset) pairs.
                    let pairs = u16_at(b, 0)
                        .zip(u32_at(b, 2))
                        .and_then(|(c, n)| Some((c, b.get(6..6usize.checked_add(n as usize)?)?)));
                    let (channel, pairs) = pairs.ok_or(StreamError::Short {
                        record: "message index",
                        at,
                    })?;
                    let list = indexed.get_or_insert_with(Vec::new);
                    for pair in pairs.chunks_exact(16) {
                        let t = u64_at(pair, 0).unwrap_or_default();
                        let offset = u64_at(pair, 8).unwrap_or_default();
                        list.push((t, offset, channel));
                    }
                }
            }
            _ => {}
        }
        at = body.end;
    }
}

/// Each record of an uncompressed chunk (those present in the file when it is cut short)
/// ends inside the chunk.
fn check_plain(bytes: &[u8], c: &Chunk) -> Result<(), StreamError> {
    let present = c.stored.start.min(bytes.len())..c.stored.end.min(bytes.len());
    let mut at = present.start;
    while at < present.end {
        let left = (c.stored.end - at) as u64;
        let declared = match u64_at(bytes, at + 1) {
            Some(l) if at + 9 <= present.end || left < 9 => l.saturating_add(9),
            // A header cut short by the chunk's end.
            _ if left < 9 => 9,
            // A header cut short by the file's end: the truncation is reported.
            _ => return Ok(()),
        };
        if declared > left {
            return Err(StreamError::ChunkOverrun {
                chunk: c.at,
                declared,
                left,
            });
        }
        at += declared as usize;
    }
    Ok(())
}

/// Lists an uncompressed chunk's messages (slices of the file) and adds its schemas and
/// channels; its records are known to tile it.
fn list_plain(
    bytes: &[u8],
    c: &Chunk,
    channels: &mut ChannelAccumulator<'static>,
    found: &mut Vec<Found>,
) -> Result<(), StreamError> {
    for r in records(bytes, c.stored.start, c.stored.end) {
        let (at, opcode, body) = r.map_err(|(declared, left)| StreamError::ChunkOverrun {
            chunk: c.at,
            declared,
            left,
        })?;
        match opcode {
            op::SCHEMA | op::CHANNEL => add_definition(channels, opcode, &bytes[body])?,
            op::MESSAGE => found.push(found_message(bytes, at, body)?),
            _ => {}
        }
    }
    Ok(())
}

/// A compressed chunk's records, decompressed: its declared size bounded by what its stored
/// bytes can encode, then checked against what they decode to.
fn decompress(bytes: &[u8], c: &Chunk) -> Result<Vec<u8>, StreamError> {
    let stored = &bytes[c.stored.clone()];
    let bound = chunk_bound(c.compression.as_bytes(), stored.len() as u64);
    let fail = |message: String| StreamError::Decompress {
        chunk: c.at,
        message,
    };
    if !matches!(c.compression.as_str(), "zstd" | "lz4") {
        return Err(fail(format!(
            "unknown compression `{}` (zstd and lz4 are read)",
            c.compression
        )));
    }
    if c.uncompressed > bound {
        return Err(StreamError::ChunkTooLarge {
            chunk: c.at,
            compression: c.compression.clone(),
            declared: c.uncompressed,
            bound,
        });
    }
    let size = usize::try_from(c.uncompressed).map_err(|e| fail(e.to_string()))?;
    let out = if c.compression == "zstd" {
        zstd::bulk::decompress(stored, size).map_err(|e| fail(format!("zstd: {e}")))?
    } else {
        let mut out = Vec::with_capacity(size);
        lz4::Decoder::new(stored)
            .and_then(|d| d.take(c.uncompressed + 1).read_to_end(&mut out))
            .map_err(|e| fail(format!("lz4: {e}")))?;
        out
    };
    if out.len() != size {
        return Err(fail(format!(
            "{} bytes decompressed where the chunk declares {size}",
            out.len()
        )));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunk_bounds_follow_the_compression() {
        assert_eq!(chunk_bound(b"", 100), 100);
        assert_eq!(chunk_bound(b"lz4", 100), 25_500);
        assert_eq!(chunk_bound(b"zstd", 100), 3_276_800);
        assert_eq!(chunk_bound(b"zstd", 1 << 40), MAX_CHUNK_BYTES);
        assert_eq!(chunk_bound(b"brotli", 100), 0);
    }

    #[test]
    fn schema_and_channel_fields_must_fit_their_record() {
        let string = |s: &str| {
            let mut b = u32::try_from(s.len()).unwrap().to_le_bytes().to_vec();
            b.extend_from_slice(s.as_bytes());
            b
        };
        let mut schema = 1u16.to_le_bytes().to_vec();
        for f in ["sensor_msgs/msg/PointCloud2", "ros2msg", "uint32 height"] {
            schema.extend(string(f));
        }
        assert!(fields_fit(op::SCHEMA, &schema).is_ok());
        assert!(mcap::parse_record(op::SCHEMA, &schema).is_ok());
        let mut lying = schema.clone();
        lying[2..6].copy_from_slice(&u32::MAX.to_le_bytes());
        let e = fields_fit(op::SCHEMA, &lying).unwrap_err().to_string();
        assert!(
            e.contains("schema record declares a field of 4294967295 bytes"),
            "{e}"
        );
        let mut channel = [1u16.to_le_bytes(), 1u16.to_le_bytes()].concat();
        channel.extend(string("/points"));
        channel.extend(string("cdr"));
        let map = [string("offered_qos_profiles"), string("")].concat();
        channel.extend(string(""));
        let n = channel.len();
        channel.truncate(n - 4);
        channel.extend(u32::try_from(map.len()).unwrap().to_le_bytes());
        channel.extend(&map);
        assert!(fields_fit(op::CHANNEL, &channel).is_ok());
        assert!(mcap::parse_record(op::CHANNEL, &channel).is_ok());
        // A map value claiming more than the record holds.
        let at = channel.len() - 4;
        channel[at..].copy_from_slice(&1000u32.to_le_bytes());
        assert!(fields_fit(op::CHANNEL, &channel).is_err());
    }

    #[test]
    fn a_truncated_walk_stops_without_reading_past_the_end() {
        let mut b = super::super::MCAP_MAGIC.to_vec();
        b.push(op::CHUNK);
        b.extend_from_slice(&u64::MAX.to_le_bytes());
        let e = FileIndex::new(&b).damage.unwrap().to_string();
        assert!(e.contains("the record at byte 8 (opcode 0x06)"), "{e}");
        b.truncate(10);
        let e = FileIndex::new(&b).damage.unwrap().to_string();
        assert!(e.contains("needs 9 bytes where the file has 2"), "{e}");
        let e = FileIndex::new(&b[..8]).damage.unwrap().to_string();
        assert!(e.contains("ends after 8 bytes without a footer"), "{e}");
    }

    /// An uncompressed chunk declaring `size` record bytes holding `records`, in a chunk
    /// record of `len` bytes.
    fn plain_chunk(len: u64, size: u64, records: &[u8]) -> Vec<u8> {
        let mut b = super::super::MCAP_MAGIC.to_vec();
        b.push(op::CHUNK);
        b.extend_from_slice(&len.to_le_bytes());
        for field in [0u64, 0, size] {
            b.extend_from_slice(&field.to_le_bytes());
        }
        b.extend_from_slice(&[0; 8]); // CRC and an empty compression name
        b.extend_from_slice(&size.to_le_bytes());
        b.extend_from_slice(records);
        b
    }

    #[test]
    fn a_chunk_cut_short_is_checked_on_the_records_present() {
        // An uncompressed chunk declaring 5 record bytes that holds a 9-byte record, in a
        // file that ends before the chunk's declared end.
        let message = [&[op::MESSAGE][..], &0u64.to_le_bytes()].concat();
        let b = plain_chunk(1000, 5, &message);
        let e = FileIndex::new(&b).damage.unwrap().to_string();
        assert_eq!(
            e,
            "the chunk at byte 8 holds a record of 9 bytes where 5 remain"
        );
        // The same chunk declaring 9 record bytes holds its record exactly: only the
        // truncation is reported.
        let b = plain_chunk(1000, 9, &message);
        let e = FileIndex::new(&b).damage.unwrap().to_string();
        assert!(e.contains("(truncated?)"), "{e}");
    }

    #[test]
    fn records_of_an_uncompressed_chunk_must_end_inside_it() {
        let record = |len: u64| {
            let mut r = vec![op::SCHEMA];
            r.extend_from_slice(&len.to_le_bytes());
            r.extend(core::iter::repeat_n(0u8, usize::try_from(len).unwrap()));
            r
        };
        let two = [record(3), record(5)].concat();
        let overrun = |size: u64, recs: &[u8]| {
            let len = 40 + size;
            // Records past the chunk's declared size stay in the file after it.
            let mut b = plain_chunk(len, size, recs);
            b.resize(b.len().max(8 + 9 + len as usize), 0);
            match FileIndex::new(&b).damage {
                Some(StreamError::ChunkOverrun { declared, left, .. }) => Some((declared, left)),
                _ => None,
            }
        };
        assert_eq!(overrun(26, &two), None);
        // The chunk says 25 bytes: the second record's 14 overrun the 13 left.
        assert_eq!(overrun(25, &two), Some((14, 13)));
        // The second record's header read on past the chunk's 16 bytes.
        assert_eq!(overrun(16, &two), Some((14, 4)));
        let mut lying = record(0);
        lying[1..9].copy_from_slice(&u64::MAX.to_le_bytes());
        assert_eq!(overrun(9, &lying), Some((u64::MAX, 9)));
    }
}
