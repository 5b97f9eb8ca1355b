//! Chunks: their fields, the most an uncompressed size can be, an uncompressed chunk's
//! records checked and listed, a compressed chunk decompressed.

use core::ops::Range;
use std::io::Read;

use mcap::read::ChannelAccumulator;
use mcap::records::op;

use super::records::{add_definition, found_message, records, u32_at, u64_at};
use super::{Found, StreamError};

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
pub(super) fn chunk_bound(compression: &[u8], compressed: u64) -> u64 {
    let ratio = match compression {
        b"" => 1,
        b"zstd" => ZSTD_MAX_RATIO,
        b"lz4" => LZ4_MAX_RATIO,
        _ => 0,
    };
    compressed.saturating_mul(ratio).min(MAX_CHUNK_BYTES)
}

/// One chunk record: where it is and how its records are stored.
#[derive(Clone, Debug)]
pub(super) struct Chunk {
    /// The chunk record's offset in the file.
    pub(super) at: usize,
    /// The compression's name (`zstd`, `lz4`; empty for none).
    pub(super) compression: String,
    /// The declared size of its records uncompressed.
    pub(super) uncompressed: u64,
    /// Its records, as stored, in the file.
    pub(super) stored: Range<usize>,
}

/// A chunk's fields: start and end time, uncompressed size, CRC, compression, stored size,
/// then the records. `None` when its fixed fields do not fit `body`; the stored records may
/// extend past `body` when the file is cut short (their declared range is returned).
pub(super) fn chunk_of(bytes: &[u8], at: usize, body: Range<usize>) -> Option<Chunk> {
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

/// Each record of an uncompressed chunk (those present in the file when it is cut short)
/// ends inside the chunk.
pub(super) fn check_plain(bytes: &[u8], c: &Chunk) -> Result<(), StreamError> {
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
pub(super) fn list_plain(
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
pub(super) fn decompress(bytes: &[u8], c: &Chunk) -> Result<Vec<u8>, StreamError> {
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
