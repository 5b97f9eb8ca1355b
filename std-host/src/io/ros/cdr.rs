//! A cursor over CDR bytes: every length checked against the bytes left before it is used.

use super::MessageError;

/// A cursor over CDR bytes after the encapsulation header.
pub(super) struct Cdr<'a> {
    body: &'a [u8],
    pos: usize,
    big_endian: bool,
}

impl<'a> Cdr<'a> {
    /// A cursor after `bytes`' encapsulation header, in the byte order it names.
    pub(super) fn new(bytes: &'a [u8]) -> Result<Self, MessageError> {
        if bytes.len() < 4 {
            return Err(MessageError::Truncated {
                what: "the CDR header",
                at: bytes.len(),
            });
        }
        let big_endian = match [bytes[0], bytes[1]] {
            [0, 0] => true,
            [0, 1] => false,
            other => return Err(MessageError::Encapsulation(other)),
        };
        Ok(Self {
            body: &bytes[4..],
            pos: 0,
            big_endian,
        })
    }

    /// The next `n` bytes, after padding to `align` (counted from the end of the header).
    pub(super) fn take(
        &mut self,
        n: usize,
        align: usize,
        what: &'static str,
    ) -> Result<&'a [u8], MessageError> {
        let start = self.pos.next_multiple_of(align);
        let end = start
            .checked_add(n)
            .filter(|&e| e <= self.body.len())
            .ok_or(MessageError::Truncated {
                what,
                at: 4 + self.pos,
            })?;
        self.pos = end;
        Ok(&self.body[start..end])
    }

    /// One byte.
    pub(super) fn u8(&mut self, what: &'static str) -> Result<u8, MessageError> {
        Ok(self.take(1, 1, what)?[0])
    }

    /// An aligned u32 in the message's byte order.
    pub(super) fn u32(&mut self, what: &'static str) -> Result<u32, MessageError> {
        let b: [u8; 4] = self.take(4, 4, what)?.try_into().unwrap_or_default();
        Ok(if self.big_endian {
            u32::from_be_bytes(b)
        } else {
            u32::from_le_bytes(b)
        })
    }

    /// An aligned f64 in the message's byte order.
    pub(super) fn f64(&mut self, what: &'static str) -> Result<f64, MessageError> {
        let b: [u8; 8] = self.take(8, 8, what)?.try_into().unwrap_or_default();
        Ok(if self.big_endian {
            f64::from_be_bytes(b)
        } else {
            f64::from_le_bytes(b)
        })
    }

    /// A string: a u32 length including the NUL, the bytes, the NUL.
    pub(super) fn string(&mut self, what: &'static str) -> Result<String, MessageError> {
        let n = self.u32(what)? as usize;
        let b = self.take(n, 1, what)?;
        match b.split_last() {
            Some((0, s)) => core::str::from_utf8(s)
                .map(str::to_owned)
                .map_err(|_| MessageError::BadString(what)),
            // An empty string may be written with length 0 by some writers.
            None => Ok(String::new()),
            _ => Err(MessageError::BadString(what)),
        }
    }

    /// A sequence count, checked against the bytes left at `min_element` bytes each.
    pub(super) fn count(
        &mut self,
        min_element: usize,
        what: &'static str,
    ) -> Result<usize, MessageError> {
        let n = self.u32(what)? as usize;
        if n.saturating_mul(min_element) > self.body.len().saturating_sub(self.pos) {
            return Err(MessageError::Truncated {
                what,
                at: 4 + self.pos,
            });
        }
        Ok(n)
    }

    /// A fixed array of `N` f64s (no count).
    pub(super) fn f64s<const N: usize>(
        &mut self,
        what: &'static str,
    ) -> Result<[f64; N], MessageError> {
        let mut out = [0.0; N];
        for v in &mut out {
            *v = self.f64(what)?;
        }
        Ok(out)
    }
}
