//! The walk over an MCAP file's top-level records, from the magic to the footer.

use mcap::read::ChannelAccumulator;
use mcap::records::op;

use super::chunk::{check_plain, chunk_of, list_plain, Chunk};
use super::records::{add_definition, found_message, u16_at, u32_at, u64_at};
use super::{Found, StreamError};

/// Walks the top-level records after the magic to the footer: messages and uncompressed
/// chunks' messages are listed as found (their schemas and channels added), compressed
/// chunks with the message indexes that follow them, and the summary's schemas and channels
/// added. Stops at the first damage.
pub(super) fn walk(
    bytes: &[u8],
    channels: &mut ChannelAccumulator<'static>,
    found: &mut Vec<Found>,
    chunks: &mut Vec<Chunk>,
) -> Result<(), StreamError> {
    let mut at = crate::io::MCAP_MAGIC.len();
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
