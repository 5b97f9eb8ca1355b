//! Reading journals: every line checked once, then read back one at a time from where it is.

use core::marker::PhantomData;
use std::fs::File;
use std::path::{Path, PathBuf};

use super::header::FormatTag;
use super::{Header, Line, Settings};
use crate::error::{io_err, SimError};

pub(super) fn corrupt(path: &Path, line: usize, message: &str) -> SimError {
    SimError::BadFile {
        path: path.to_path_buf(),
        message: format!("line {line}: {message}"),
    }
}

/// Where one unit's line is: which file of a [`Lines`], which line of it, at which byte.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct LineAt {
    unit: usize,
    file: usize,
    line: usize,
    offset: u64,
    len: usize,
}

/// The unit lines of one or more journal files, each checked once when the files were read,
/// then read back one at a time in unit order: what stays in memory is where each line is
/// (a few numbers per unit), never the lines, so a run's outputs are written in memory flat
/// in the number of units.
#[derive(Clone, Debug, PartialEq)]
pub struct Lines<L> {
    files: Vec<PathBuf>,
    at: Vec<LineAt>,
    line: PhantomData<fn() -> L>,
}

impl<L: Line> Lines<L> {
    /// Lines of several journals as one (a merge of shards), sorted by unit index.
    pub(super) fn concat(parts: Vec<Self>) -> Self {
        let mut files = Vec::new();
        let mut at = Vec::new();
        for part in parts {
            let base = files.len();
            files.extend(part.files);
            at.extend(part.at.into_iter().map(|a| LineAt {
                file: a.file + base,
                ..a
            }));
        }
        at.sort_by_key(|a| a.unit);
        Self {
            files,
            at,
            line: PhantomData,
        }
    }

    /// How many units.
    pub fn len(&self) -> usize {
        self.at.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.at.is_empty()
    }

    /// The unit indices, in the order [`Lines::iter`] gives them.
    pub fn units(&self) -> impl Iterator<Item = usize> + '_ {
        self.at.iter().map(|a| a.unit)
    }

    /// Every line, read back from its file one at a time: in unit order after a run or a
    /// merge, in file order as [`read`] found them.
    pub fn iter(&self) -> LineReader<'_, L> {
        LineReader {
            lines: self,
            next: 0,
            open: Vec::new(),
            buf: Vec::new(),
        }
    }

    /// The line of unit `unit`, if it is among these.
    pub fn get(&self, unit: usize) -> Result<Option<L>, SimError> {
        let Some(i) = self.at.iter().position(|a| a.unit == unit) else {
            return Ok(None);
        };
        let mut reader = LineReader {
            lines: self,
            next: i,
            open: Vec::new(),
            buf: Vec::new(),
        };
        reader.next().transpose()
    }

    /// Every line in memory at once, in the order of [`Lines::iter`] (for runs whose
    /// analysis needs them all).
    pub fn read_all(&self) -> Result<Vec<L>, SimError> {
        self.iter().collect()
    }

    pub(super) fn sort(&mut self) {
        self.at.sort_by_key(|a| a.unit);
    }
}

/// Reads the lines of a [`Lines`] back one at a time ([`Lines::iter`]).
#[derive(Debug)]
pub struct LineReader<'a, L> {
    lines: &'a Lines<L>,
    next: usize,
    open: Vec<Option<File>>,
    buf: Vec<u8>,
}

impl<L: Line> LineReader<'_, L> {
    fn read(&mut self, at: LineAt) -> Result<L, SimError> {
        use std::io::{Read, Seek, SeekFrom};
        let path = &self.lines.files[at.file];
        if self.open.len() <= at.file {
            self.open.resize_with(at.file + 1, || None);
        }
        let file = match &mut self.open[at.file] {
            Some(f) => f,
            slot => slot.insert(File::open(path).map_err(io_err(path))?),
        };
        self.buf.resize(at.len, 0);
        file.seek(SeekFrom::Start(at.offset))
            .and_then(|_| file.read_exact(&mut self.buf))
            .map_err(io_err(path))?;
        let line: L = serde_json::from_slice(&self.buf)
            .map_err(|e| corrupt(path, at.line, &format!("changed since it was read: {e}")))?;
        if line.index() != at.unit {
            return Err(corrupt(path, at.line, "changed since it was read"));
        }
        Ok(line)
    }
}

impl<L: Line> Iterator for LineReader<'_, L> {
    type Item = Result<L, SimError>;

    fn next(&mut self) -> Option<Self::Item> {
        let at = *self.lines.at.get(self.next)?;
        self.next += 1;
        Some(self.read(at))
    }
}

/// What a journal file holds.
#[derive(Clone, Debug, PartialEq)]
pub struct Contents<S, L> {
    /// The header.
    pub header: Header<S>,
    /// Every complete unit line, in file order.
    pub lines: Lines<L>,
    /// Bytes of the file up to the end of the last complete line.
    pub complete_len: u64,
    /// Whether a torn last line follows them.
    pub torn: bool,
}

/// Reads the journal `path` line by line, checking every line and keeping where it is: a
/// torn last line (no newline) is reported, not an error; any other unreadable line, a
/// journal of another kind or version, or a unit journaled twice, is.
pub fn read<S: Settings, L: Line>(path: &Path) -> Result<Contents<S, L>, SimError> {
    use std::io::BufRead;
    let file = File::open(path).map_err(io_err(path))?;
    let mut reader = std::io::BufReader::new(file);
    let mut header: Option<Header<S>> = None;
    let mut at = Vec::new();
    let mut seen = alloc::collections::BTreeSet::new();
    let mut offset = 0u64;
    let mut n = 0usize;
    let mut torn = false;
    let mut buf = Vec::new();
    loop {
        buf.clear();
        let read = reader.read_until(b'\n', &mut buf).map_err(io_err(path))?;
        if read == 0 {
            break;
        }
        if buf.last() != Some(&b'\n') {
            torn = true;
            break;
        }
        n += 1;
        let text = core::str::from_utf8(&buf[..buf.len() - 1])
            .map_err(|e| corrupt(path, n, &format!("not UTF-8: {e}")))?;
        if header.is_none() {
            let not_header =
                |e: serde_json::Error| corrupt(path, n, &format!("not a journal header: {e}"));
            let tag: FormatTag = serde_json::from_str(text).map_err(not_header)?;
            if tag.format != S::FORMAT || tag.version != S::VERSION {
                return Err(corrupt(
                    path,
                    n,
                    &format!(
                        "not a {} version {} journal (format `{}`, version {})",
                        S::FORMAT,
                        S::VERSION,
                        tag.format,
                        tag.version
                    ),
                ));
            }
            header = Some(serde_json::from_str(text).map_err(not_header)?);
        } else {
            let line: L = serde_json::from_str(text)
                .map_err(|e| corrupt(path, n, &format!("not a {} line: {e}", S::UNIT)))?;
            if !seen.insert(line.index()) {
                return Err(corrupt(
                    path,
                    n,
                    &format!("{} {} is journaled twice", S::UNIT, line.index()),
                ));
            }
            at.push(LineAt {
                unit: line.index(),
                file: 0,
                line: n,
                offset,
                len: buf.len() - 1,
            });
        }
        offset += read as u64;
    }
    let Some(header) = header else {
        return Err(SimError::BadFile {
            path: path.to_path_buf(),
            message: format!(
                "no complete header line (the {} was stopped before its first write; remove \
                 the folder and start again)",
                S::KIND
            ),
        });
    };
    Ok(Contents {
        header,
        lines: Lines {
            files: vec![path.to_path_buf()],
            at,
            line: PhantomData,
        },
        complete_len: offset,
        torn,
    })
}
