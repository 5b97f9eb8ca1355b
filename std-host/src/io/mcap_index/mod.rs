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
//!
//! By concern: this file the listed messages ([`FileIndex`], [`Entry`], [`MessageData`]);
//! `error.rs` [`StreamError`]; `records.rs` reading records and their fields; `chunk.rs`
//! chunks (bounds, uncompressed listing, decompression); `walk.rs` the walk over the file.

use alloc::sync::Arc;
use core::ops::{Deref, Range};

use mcap::read::ChannelAccumulator;
use mcap::records::op;
use mcap::Channel;

mod chunk;
mod error;
mod records;
mod walk;

pub use chunk::MAX_CHUNK_BYTES;
pub use error::StreamError;

use chunk::{decompress, Chunk};
use records::{add_definition, message_header, records};
use walk::walk;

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

#[cfg(test)]
mod tests {
    use super::chunk::chunk_bound;
    use super::records::fields_fit;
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
