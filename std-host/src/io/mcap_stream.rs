//! MCAP messages in file order from bytes in memory, through the `mcap` crate's sans-io
//! record reader with every length the crate would allocate by checked first.
//!
//! The crate sizes buffers from lengths read out of the file before it reads what they
//! describe, and its `MessageStream` bounds none of them, so one lying length aborts the
//! process. Two kinds are bounded here:
//! - a record inside a chunk: the reader's record length limit is the file's size or the
//!   largest uncompressed size a chunk of the file can truly hold, whichever is larger; a
//!   record claiming more is refused by the crate as too large;
//! - a string or byte field in a schema or channel record: its u32 length must fit in the
//!   record before the crate parses the record. Other records (header, indexes, statistics,
//!   metadata, attachments, the summary's copies) are not parsed at all: messages need
//!   only schemas and channels.

use alloc::borrow::Cow;

use mcap::read::ChannelAccumulator;
use mcap::records::{op, Record};
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use mcap::{McapError, Message};

/// Why the messages of an MCAP file could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StreamError {
    /// The mcap crate refused the structure.
    #[error(transparent)]
    Mcap(#[from] McapError),
    /// A record inside an uncompressed chunk that runs past the chunk's end (the crate would
    /// underflow its count of the chunk's remaining bytes).
    #[error("the chunk at byte {chunk} holds a record of {declared} bytes where {left} remain")]
    ChunkOverrun {
        /// The chunk record's offset in the file.
        chunk: usize,
        /// The inner record's size with its opcode and length (9 bytes when cut short).
        declared: u64,
        /// The chunk's bytes left at the record.
        left: u64,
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
/// the compression's densest encoding and [`MAX_CHUNK_BYTES`]. Unknown compressions are
/// refused by the crate later, before any allocation by their sizes.
fn chunk_bound(compression: &[u8], compressed: u64, declared: u64) -> u64 {
    let ratio = match compression {
        b"" => 1,
        b"zstd" => ZSTD_MAX_RATIO,
        b"lz4" => LZ4_MAX_RATIO,
        _ => 0,
    };
    declared
        .min(compressed.saturating_mul(ratio))
        .min(MAX_CHUNK_BYTES)
}

fn u64_at(b: &[u8], at: usize) -> Option<u64> {
    let s = b.get(at..at.checked_add(8)?)?;
    Some(u64::from_le_bytes(s.try_into().ok()?))
}

fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    let s = b.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes(s.try_into().ok()?))
}

/// The largest truthful chunk size of the data section: walks the top-level records
/// (opcode, u64 length, body) from after the magic and reads each chunk's header
/// (start and end time, uncompressed size, CRC, compression, compressed size); the records
/// of an uncompressed chunk must tile it. Written by hand because the crate's record reader
/// copies every chunk it yields. The walk stops at the first top-level record that runs past
/// the file's end, where the crate's own reader reports the damage, after checking the
/// records present of a chunk cut short: the crate streams a chunk's records as they arrive,
/// so it counts them down before it finds the file truncated.
fn scan_chunks(bytes: &[u8]) -> Result<u64, StreamError> {
    let mut at = super::MCAP_MAGIC.len();
    let mut largest = 0;
    while let (Some(&opcode), Some(len)) = (bytes.get(at), u64_at(bytes, at + 1)) {
        let body = at + 9;
        let end = usize::try_from(len).ok().and_then(|l| body.checked_add(l));
        let whole = end.filter(|&e| e <= bytes.len());
        if opcode == op::FOOTER {
            break;
        }
        if opcode == op::CHUNK {
            // The chunk's bytes present in the file, all of them when it fits.
            let chunk = &bytes[body.min(bytes.len())..whole.unwrap_or(bytes.len())];
            let header = (|| {
                let declared = u64_at(chunk, 16)?;
                let name_len = usize::try_from(u32_at(chunk, 28)?).ok()?;
                let name = chunk.get(32..32usize.checked_add(name_len)?)?;
                let compressed = u64_at(chunk, 32 + name_len)?;
                let records = chunk.get(40 + name_len..)?;
                // The crate refuses a compressed size past the chunk's declared end itself.
                let room = len.checked_sub(u64::try_from(40 + name_len).ok()?)?;
                Some((name, compressed, declared, records, compressed <= room))
            })();
            if let Some((name, compressed, declared, records, fits)) = header {
                largest = largest.max(chunk_bound(name, compressed, declared));
                if name.is_empty() && fits {
                    check_tiling(records, compressed).map_err(|(declared, left)| {
                        StreamError::ChunkOverrun {
                            chunk: at,
                            declared,
                            left,
                        }
                    })?;
                }
            }
        }
        match whole {
            Some(end) => at = end,
            None => break,
        }
    }
    Ok(largest)
}

/// Each record (opcode, u64 length, body) of an uncompressed chunk's `size` bytes ends
/// within them; else the record's declared size and the bytes left. `records` are the
/// chunk's bytes present in the file, `size` or fewer when the file is cut short: the walk
/// ends at the first record not wholly present, which the crate reports as truncated
/// before it counts it.
fn check_tiling(records: &[u8], size: u64) -> Result<(), (u64, u64)> {
    let mut at = 0u64;
    while at < size {
        let left = size - at;
        let Some(start) = usize::try_from(at).ok().filter(|&a| a < records.len()) else {
            return Ok(());
        };
        let declared = match u64_at(records, start + 1) {
            Some(l) => l.saturating_add(9),
            // A header cut short by the chunk's end is read on into what follows.
            None if left < 9 => 9,
            None => return Ok(()),
        };
        if declared > left {
            return Err((declared, left));
        }
        at += declared;
    }
    Ok(())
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

/// The messages of one MCAP file in file order, each linked to its channel and schema (the
/// crate's checks: schema ID 0 is invalid, a redefinition must match, a channel's schema
/// must come first), with every length bounded (see the module notes).
pub struct Messages<'a> {
    /// A chunk found broken before reading, reported first.
    pending: Option<StreamError>,
    reader: LinearReader,
    channels: ChannelAccumulator<'static>,
    rest: &'a [u8],
    done: bool,
}

impl<'a> Messages<'a> {
    /// Reads `bytes`, a whole MCAP file (magic included).
    #[must_use]
    pub fn new(bytes: &'a [u8]) -> Self {
        let (largest, pending) = match scan_chunks(bytes) {
            Ok(n) => (n, None),
            Err(e) => (0, Some(e)),
        };
        let limit = u64::try_from(bytes.len()).unwrap_or(u64::MAX).max(largest);
        let limit = usize::try_from(limit).unwrap_or(usize::MAX);
        Self {
            pending,
            reader: LinearReader::new_with_options(
                LinearReaderOptions::default().with_record_length_limit(limit),
            ),
            channels: ChannelAccumulator::default(),
            rest: bytes,
            done: false,
        }
    }
}

impl core::fmt::Debug for Messages<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Messages")
            .field("unread_bytes", &self.rest.len())
            .field("done", &self.done)
            .finish_non_exhaustive()
    }
}

impl Iterator for Messages<'_> {
    type Item = Result<Message<'static>, StreamError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        if let Some(e) = self.pending.take() {
            self.done = true;
            return Some(Err(e));
        }
        loop {
            let need = match self.reader.next_event() {
                None => {
                    self.done = true;
                    return None;
                }
                Some(Err(e)) => {
                    self.done = true;
                    return Some(Err(e.into()));
                }
                Some(Ok(LinearReadEvent::ReadRequest(need))) => need,
                Some(Ok(LinearReadEvent::Record { opcode, data })) => {
                    if !matches!(opcode, op::SCHEMA | op::CHANNEL | op::MESSAGE) {
                        continue;
                    }
                    let linked = fields_fit(opcode, data)
                        .and_then(|()| Ok(mcap::parse_record(opcode, data)?))
                        .and_then(|record| {
                            Ok(match record {
                                Record::Schema { header, data } => {
                                    self.channels
                                        .add_schema(header, Cow::Owned(data.into_owned()))?;
                                    None
                                }
                                Record::Channel(c) => {
                                    self.channels.add_channel(c)?;
                                    None
                                }
                                Record::Message { header, data } => {
                                    let channel = self.channels.get(header.channel_id).ok_or(
                                        McapError::UnknownChannel(
                                            header.sequence,
                                            header.channel_id,
                                        ),
                                    )?;
                                    Some(Message {
                                        channel,
                                        sequence: header.sequence,
                                        log_time: header.log_time,
                                        publish_time: header.publish_time,
                                        data: Cow::Owned(data.into_owned()),
                                    })
                                }
                                _ => None,
                            })
                        });
                    match linked {
                        Ok(None) => continue,
                        Ok(Some(m)) => return Some(Ok(m)),
                        Err(e) => {
                            self.done = true;
                            return Some(Err(e));
                        }
                    }
                }
            };
            let n = need.min(self.rest.len());
            self.reader.insert(n).copy_from_slice(&self.rest[..n]);
            self.reader.notify_read(n);
            self.rest = &self.rest[n..];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunk_bounds_follow_the_compression() {
        assert_eq!(chunk_bound(b"", 100, 1 << 40), 100);
        assert_eq!(chunk_bound(b"lz4", 100, 1 << 40), 25_500);
        assert_eq!(chunk_bound(b"zstd", 100, 1 << 40), 3_276_800);
        assert_eq!(chunk_bound(b"zstd", 100, 5_000), 5_000);
        assert_eq!(chunk_bound(b"zstd", 1 << 40, 1 << 40), MAX_CHUNK_BYTES);
        assert_eq!(chunk_bound(b"brotli", 100, 1 << 40), 0);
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
        assert_eq!(scan_chunks(&b).unwrap(), 0);
        b.truncate(10);
        assert_eq!(scan_chunks(&b).unwrap(), 0);
    }

    #[test]
    fn a_chunk_cut_short_is_checked_on_the_records_present() {
        // An uncompressed chunk declaring 5 record bytes that holds a 9-byte record, in a
        // file that ends before the chunk's declared end.
        let mut b = super::super::MCAP_MAGIC.to_vec();
        b.push(op::CHUNK);
        b.extend_from_slice(&1000u64.to_le_bytes());
        for field in [0u64, 0, 5] {
            b.extend_from_slice(&field.to_le_bytes());
        }
        b.extend_from_slice(&[0; 8]); // CRC and an empty compression name
        b.extend_from_slice(&5u64.to_le_bytes());
        b.push(op::MESSAGE);
        b.extend_from_slice(&0u64.to_le_bytes());
        let e = scan_chunks(&b).unwrap_err().to_string();
        assert_eq!(
            e,
            "the chunk at byte 8 holds a record of 9 bytes where 5 remain"
        );
        // The same chunk declaring 9 record bytes holds its record exactly.
        b[8 + 9 + 32..8 + 9 + 40].copy_from_slice(&9u64.to_le_bytes());
        assert_eq!(scan_chunks(&b).unwrap(), 5);
    }

    #[test]
    fn records_of_an_uncompressed_chunk_must_end_inside_it() {
        let record = |len: u64| {
            let mut r = vec![op::MESSAGE];
            r.extend_from_slice(&len.to_le_bytes());
            r.extend(core::iter::repeat_n(0u8, usize::try_from(len).unwrap()));
            r
        };
        let two = [record(3), record(5)].concat();
        assert_eq!(check_tiling(&two, 26), Ok(()));
        // The chunk says 25 bytes: the second record's 14 overrun the 13 left.
        assert_eq!(check_tiling(&two, 25), Err((14, 13)));
        // The second record's header read on past the chunk's 16 bytes.
        assert_eq!(check_tiling(&two, 16), Err((14, 4)));
        // A record header cut short by the chunk's end.
        assert_eq!(check_tiling(&two[..14], 16), Err((9, 4)));
        // A file cut short inside a record or its header: the crate reports the truncation.
        assert_eq!(check_tiling(&two[..20], 26), Ok(()));
        assert_eq!(check_tiling(&two[..15], 26), Ok(()));
        // A file cut short after a record that overruns the chunk: the crate would count it.
        assert_eq!(check_tiling(&record(0), 5), Err((9, 5)));
        let mut lying = record(0);
        lying[1..9].copy_from_slice(&u64::MAX.to_le_bytes());
        assert_eq!(check_tiling(&lying, 9), Err((u64::MAX, 9)));
    }
}
