//! Records: the little-endian fields, the (opcode, length, body) records of a byte range
//! each checked to end inside it, schema and channel records checked and added, message
//! records' headers.

use core::ops::Range;

use mcap::read::ChannelAccumulator;
use mcap::records::{op, Record};

use super::{Found, StreamError};

/// The little-endian u16 at `at` of `b`, if it is there.
pub(super) fn u16_at(b: &[u8], at: usize) -> Option<u16> {
    let s = b.get(at..at.checked_add(2)?)?;
    Some(u16::from_le_bytes(s.try_into().ok()?))
}

/// The little-endian u32 at `at` of `b`, if it is there.
pub(super) fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    let s = b.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes(s.try_into().ok()?))
}

/// The little-endian u64 at `at` of `b`, if it is there.
pub(super) fn u64_at(b: &[u8], at: usize) -> Option<u64> {
    let s = b.get(at..at.checked_add(8)?)?;
    Some(u64::from_le_bytes(s.try_into().ok()?))
}

/// The records (opcode, u64 length, body) of `bytes[start..end]`, each checked to end
/// inside; `Err((declared, left))` for one that does not (a header cut short counts 9).
pub(super) fn records(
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
pub(super) fn fields_fit(opcode: u8, body: &[u8]) -> Result<(), StreamError> {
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
pub(super) fn add_definition(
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
pub(super) fn message_header(
    bytes: &[u8],
    body: Range<usize>,
) -> Option<(u16, u32, u64, Range<usize>)> {
    let b = bytes.get(body.clone())?;
    let data = body.start.checked_add(22)?..body.end;
    (b.len() >= 22).then_some((u16_at(b, 0)?, u32_at(b, 2)?, u64_at(b, 6)?, data))
}

/// The message record at `at` with its body at `body` of `bytes`, as found by the walk.
pub(super) fn found_message(
    bytes: &[u8],
    at: usize,
    body: Range<usize>,
) -> Result<Found, StreamError> {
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
