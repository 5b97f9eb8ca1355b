//! Crash-safe journals of long runs over numbered units (the study's heaps, the episodes'
//! starting heaps): `journal.jsonl` in the output folder, a header line with the run's
//! settings and shard, then one JSON line per finished unit, appended durably as units finish,
//! so an interrupted run resumes, a sharded one merges, and every output is rebuilt from
//! journals alone.
//!
//! Durability: a unit's side files are published first ([`publish`]: a temporary name,
//! fsynced, renamed), then its line is appended and fsynced; the line is the commit. A line is
//! written in one piece ending in a newline, so a crash can only leave the last line without
//! its newline: [`Journal::open`] cuts such a torn line off and its unit is run again. Any
//! other unreadable line is a corrupt journal, named by file and line.

use core::marker::PhantomData;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use rayon::prelude::*;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::error::{io_err, SimError};

/// The journal's file name inside an output folder.
pub const JOURNAL_FILE: &str = "journal.jsonl";

/// Which units a process runs: those whose index is `index` modulo `count` (unit i goes to
/// shard i mod N, so every shard gets an even share of any unit count).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, `0..count`.
    pub index: usize,
    /// Shards in all, at least 1.
    pub count: usize,
}

impl Shard {
    /// One process runs every unit.
    pub const WHOLE: Self = Self { index: 0, count: 1 };

    /// Whether unit `unit_index` is this shard's.
    pub fn contains(self, unit_index: usize) -> bool {
        unit_index % self.count == self.index
    }

    /// Whether the index is below the count (a count of zero holds nothing).
    pub fn is_valid(self) -> bool {
        self.count > 0 && self.index < self.count
    }

    /// The units of `0..units` this shard runs.
    pub fn units(self, units: usize) -> usize {
        (0..units).filter(|i| self.contains(*i)).count()
    }

    /// Parses `I/N` (`0 <= I < N`).
    pub fn parse(s: &str) -> Result<Self, String> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| format!("`{s}` is not I/N (e.g. 0/4)"))?;
        let index: usize = i
            .trim()
            .parse()
            .map_err(|e| format!("shard index `{i}`: {e}"))?;
        let count: usize = n
            .trim()
            .parse()
            .map_err(|e| format!("shard count `{n}`: {e}"))?;
        if count == 0 || index >= count {
            return Err(format!(
                "shard {index}/{count}: the index must be below the count (0/{count}..{}/{count})",
                count.saturating_sub(1)
            ));
        }
        Ok(Self { index, count })
    }
}

impl core::fmt::Display for Shard {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The settings of a journaled run: everything that decides its numbers, written in the
/// header so a resume or a merge of other settings is refused.
pub trait Settings: Serialize + DeserializeOwned + Clone + PartialEq {
    /// Name written in the header's `format` field.
    const FORMAT: &'static str;
    /// Version of the journal layout.
    const VERSION: u32;
    /// What a run is called in messages ("study").
    const KIND: &'static str;
    /// What a unit is called in messages ("heap").
    const UNIT: &'static str;

    /// Units in the whole run (before sharding).
    fn units(&self) -> usize;

    /// The arguments that differ between `self` (a journal's) and `other` (this run's), each as
    /// `--name: journal X, now Y`; not empty when the settings differ.
    fn differences(&self, other: &Self) -> Vec<String>;
}

/// Builds [`Settings::differences`]: one `--name: journal X, now Y` line per argument whose
/// shown value differs (compared as shown, so the line never reads `journal X, now X`).
#[derive(Debug, Default)]
pub struct Differences(Vec<String>);

impl Differences {
    /// Compares an argument shown with `Display`.
    pub fn shown<T: core::fmt::Display>(&mut self, name: &str, journal: &T, now: &T) -> &mut Self {
        self.push(name, journal.to_string(), now.to_string())
    }

    /// Compares an argument shown with `Debug` (options, enums).
    pub fn debugged<T: core::fmt::Debug>(&mut self, name: &str, journal: &T, now: &T) -> &mut Self {
        self.push(name, format!("{journal:?}"), format!("{now:?}"))
    }

    fn push(&mut self, name: &str, journal: String, now: String) -> &mut Self {
        if journal != now {
            self.0
                .push(format!("--{name}: journal {journal}, now {now}"));
        }
        self
    }

    /// The lines; when no argument differs but the settings do (`settings_differ`), one line
    /// naming `rest`, the settings no argument shows.
    pub fn finish(&mut self, settings_differ: bool, rest: &str) -> Vec<String> {
        if self.0.is_empty() && settings_differ {
            self.0.push(rest.into());
        }
        core::mem::take(&mut self.0)
    }
}

/// One journal line: a finished unit.
pub trait Line: Serialize + DeserializeOwned {
    /// The unit's index in the run.
    fn index(&self) -> usize;
}

/// The journal's first line: what the run is and which shard of it this folder holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header<S> {
    /// Always `S::FORMAT`.
    pub format: String,
    /// Always `S::VERSION`.
    pub version: u32,
    /// The run's arguments.
    pub settings: S,
    /// The units this folder runs.
    pub shard: Shard,
}

/// The format fields alone, read before the settings so a journal of another kind is named as
/// such instead of failing on its settings.
#[derive(Deserialize)]
struct FormatTag {
    format: String,
    version: u32,
}

impl<S: Settings> Header<S> {
    /// The header of a run with these settings and shard.
    pub fn new(settings: S, shard: Shard) -> Self {
        Self {
            format: S::FORMAT.into(),
            version: S::VERSION,
            settings,
            shard,
        }
    }

    /// The arguments that differ between `self` (a journal) and `other` (this run), the shard
    /// included.
    pub fn differences(&self, other: &Self) -> Vec<String> {
        let mut out = self.settings.differences(&other.settings);
        if self.shard != other.shard {
            out.push(format!(
                "--shard: journal {}, now {}",
                self.shard, other.shard
            ));
        }
        out
    }
}

fn corrupt(path: &Path, line: usize, message: &str) -> SimError {
    SimError::BadFile {
        path: path.to_path_buf(),
        message: format!("line {line}: {message}"),
    }
}

/// Writes `path` whole or not at all: a temporary file beside it, fsynced, then renamed.
pub fn publish(path: &Path, bytes: &[u8]) -> Result<(), SimError> {
    publish_with(path, &mut |w| w.write_all(bytes))
}

/// [`publish`] of what `write` writes, as it writes it (buffered), so a large output is
/// never held in memory whole.
pub fn publish_with(
    path: &Path,
    write: &mut dyn FnMut(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), SimError> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let f = File::create(&tmp).map_err(io_err(&tmp))?;
    let mut w = std::io::BufWriter::new(f);
    write(&mut w).map_err(io_err(&tmp))?;
    let f = w.into_inner().map_err(|e| io_err(&tmp)(e.into_error()))?;
    f.sync_all().map_err(io_err(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io_err(path))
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
    fn concat(parts: Vec<Self>) -> Self {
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

    fn sort(&mut self) {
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

/// An open journal that finished units (lines of type `L`) are appended to.
#[derive(Debug)]
pub struct Journal<L> {
    path: PathBuf,
    file: Mutex<File>,
    line: PhantomData<fn(&L)>,
}

impl<L: Line> Journal<L> {
    /// Starts a new journal in `dir` with `header`; refuses a folder that already holds one.
    pub fn create<S: Settings>(dir: &Path, header: &Header<S>) -> Result<Self, SimError> {
        let path = dir.join(JOURNAL_FILE);
        if path.exists() {
            return Err(SimError::InvalidParameter(format!(
                "{} already holds a {} journal: continue it with --resume, or choose another \
                 --out",
                dir.display(),
                S::KIND
            )));
        }
        let mut text = serde_json::to_string(header)
            .map_err(|e| SimError::Internal(format!("journal header to JSON: {e}")))?;
        text.push('\n');
        publish(&path, text.as_bytes())?;
        Self::append_to(path)
    }

    /// Opens the journal in `dir` to continue the run `header` describes: refuses a journal
    /// of other arguments (naming each that differs), cuts off a torn last line, and returns
    /// the unit lines already done.
    pub fn open<S: Settings>(dir: &Path, header: &Header<S>) -> Result<(Self, Lines<L>), SimError> {
        let path = dir.join(JOURNAL_FILE);
        let contents = read::<S, L>(&path)?;
        let diff = contents.header.differences(header);
        if !diff.is_empty() {
            return Err(SimError::InvalidParameter(format!(
                "{} was started with other arguments; --resume needs the same ones: {}",
                path.display(),
                diff.join("; ")
            )));
        }
        if contents.torn {
            let f = OpenOptions::new()
                .write(true)
                .open(&path)
                .map_err(io_err(&path))?;
            f.set_len(contents.complete_len).map_err(io_err(&path))?;
            f.sync_all().map_err(io_err(&path))?;
        }
        Ok((Self::append_to(path)?, contents.lines))
    }

    fn append_to(path: PathBuf) -> Result<Self, SimError> {
        let file = OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(io_err(&path))?;
        Ok(Self {
            path,
            file: Mutex::new(file),
            line: PhantomData,
        })
    }

    /// Appends one finished unit durably (written in one piece, then fsynced).
    pub fn append(&self, line: &L) -> Result<(), SimError> {
        let mut text = serde_json::to_string(line)
            .map_err(|e| SimError::Internal(format!("journal line to JSON: {e}")))?;
        text.push('\n');
        let mut f = self
            .file
            .lock()
            .map_err(|_| SimError::Internal("journal lock poisoned".into()))?;
        f.write_all(text.as_bytes()).map_err(io_err(&self.path))?;
        f.sync_data().map_err(io_err(&self.path))
    }
}

/// Runs the units of `header`'s shard into `dir`, in parallel (rayon), each journaled as it
/// finishes: `run_unit(i)` computes unit i's line (publishing any side files itself first),
/// `progress` sees each line run now, in any order. With `resume`, continues the journal
/// already in `dir` (refused if it was started with other arguments), else refuses a folder
/// that holds one. Returns every line of the shard as in the journal, sorted by index, so
/// what is read from it depends neither on the thread count nor on interruptions.
pub fn run_units<S, L, F>(
    dir: &Path,
    header: &Header<S>,
    resume: bool,
    run_unit: F,
    progress: &(dyn Fn(&L) + Sync),
) -> Result<Lines<L>, SimError>
where
    S: Settings,
    L: Line + Send,
    F: Fn(usize) -> Result<L, SimError> + Sync,
{
    if !header.shard.is_valid() {
        return Err(SimError::InvalidParameter(format!(
            "shard {}: the index must be below the count",
            header.shard
        )));
    }
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let (journal, done) = if resume && dir.join(JOURNAL_FILE).exists() {
        Journal::open(dir, header)?
    } else {
        (
            Journal::<L>::create(dir, header)?,
            Lines::concat(Vec::new()),
        )
    };
    let done: alloc::collections::BTreeSet<usize> = done.units().collect();
    let pending: Vec<usize> = (0..header.settings.units())
        .filter(|i| header.shard.contains(*i) && !done.contains(i))
        .collect();
    pending.into_par_iter().try_for_each(|i| {
        let line = run_unit(i)?;
        journal.append(&line)?;
        progress(&line);
        Ok::<(), SimError>(())
    })?;
    drop(journal);
    let mut lines = read::<S, L>(&dir.join(JOURNAL_FILE))?.lines;
    lines.sort();
    Ok(lines)
}

/// Merges the journals of `dirs` (one whole run, or every shard of one exactly once): refuses
/// journals of different runs, a shard given twice or missing, and an unfinished journal, each
/// by folder name. Returns the first header and every line, sorted by index.
pub fn merge<S: Settings, L: Line>(dirs: &[PathBuf]) -> Result<(Header<S>, Lines<L>), SimError> {
    merge_shards(dirs, false).map(|m| (m.header, m.lines))
}

/// What [`merge_shards`] gathered.
#[derive(Clone, Debug)]
pub struct Merged<S, L> {
    /// The first folder's header.
    pub header: Header<S>,
    /// Every line, sorted by index.
    pub lines: Lines<L>,
    /// The shard indices given, ascending.
    pub shards: Vec<usize>,
}

/// [`merge`], with `allow_missing` also of some shards of a split only (each given shard must
/// still be finished).
pub fn merge_shards<S: Settings, L: Line>(
    dirs: &[PathBuf],
    allow_missing: bool,
) -> Result<Merged<S, L>, SimError> {
    let refuse = |m: String| Err(SimError::InvalidParameter(m));
    let Some(first_dir) = dirs.first() else {
        return refuse(format!("analyse needs at least one {} folder", S::KIND));
    };
    let mut first: Option<Header<S>> = None;
    let mut by_shard: alloc::collections::BTreeMap<usize, &Path> = Default::default();
    let mut parts = Vec::new();
    for dir in dirs {
        let contents = read::<S, L>(&dir.join(JOURNAL_FILE))?;
        let h = &contents.header;
        if let Some(f) = &first {
            let diff = f.settings.differences(&h.settings);
            if !diff.is_empty() {
                return refuse(format!(
                    "{} is another {} than {}: {}",
                    dir.display(),
                    S::KIND,
                    first_dir.display(),
                    diff.join("; ")
                ));
            }
            if h.shard.count != f.shard.count {
                return refuse(format!(
                    "{} is shard {} but {} is shard {}: shards of one split only",
                    dir.display(),
                    h.shard,
                    first_dir.display(),
                    f.shard
                ));
            }
        } else {
            first = Some(h.clone());
        }
        if let Some(other) = by_shard.insert(h.shard.index, dir) {
            return refuse(format!(
                "shard {} is given twice: {} and {}",
                h.shard,
                other.display(),
                dir.display()
            ));
        }
        let units = h.settings.units();
        let want = h.shard.units(units);
        if contents.lines.len() != want
            || contents
                .lines
                .units()
                .any(|i| !h.shard.contains(i) || i >= units)
        {
            return refuse(format!(
                "{} (shard {}) holds {} of its {want} {}s: finish it with --resume",
                dir.display(),
                h.shard,
                contents.lines.len(),
                S::UNIT
            ));
        }
        parts.push(contents.lines);
    }
    let Some(header) = first else {
        return refuse(format!("analyse needs at least one {} folder", S::KIND));
    };
    let missing: Vec<String> = (0..header.shard.count)
        .filter(|i| !by_shard.contains_key(i))
        .map(|i| format!("{i}/{}", header.shard.count))
        .collect();
    if !missing.is_empty() && !allow_missing {
        return refuse(format!(
            "shard(s) {} missing (given: {})",
            missing.join(", "),
            dirs.iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    Ok(Merged {
        header,
        lines: Lines::concat(parts),
        shards: by_shard.into_keys().collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    struct Count {
        units: usize,
    }

    impl Settings for Count {
        const FORMAT: &'static str = "test-journal";
        const VERSION: u32 = 1;
        const KIND: &'static str = "count";
        const UNIT: &'static str = "unit";
        fn units(&self) -> usize {
            self.units
        }
        fn differences(&self, other: &Self) -> Vec<String> {
            if self == other {
                Vec::new()
            } else {
                vec![format!(
                    "--units: journal {}, now {}",
                    self.units, other.units
                )]
            }
        }
    }

    #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
    struct Square {
        i: usize,
        square: usize,
    }

    impl Line for Square {
        fn index(&self) -> usize {
            self.i
        }
    }

    fn square(i: usize) -> Result<Square, SimError> {
        Ok(Square { i, square: i * i })
    }

    fn header(units: usize, shard: Shard) -> Header<Count> {
        Header::new(Count { units }, shard)
    }

    #[test]
    fn runs_resumes_cuts_torn_lines_and_merges_shards() {
        let tmp = tempfile::tempdir().unwrap();
        let whole = tmp.path().join("whole");
        let lines = run_units(&whole, &header(7, Shard::WHOLE), false, square, &|_| {})
            .unwrap()
            .read_all()
            .unwrap();
        assert_eq!(
            lines,
            (0..7).map(|i| square(i).unwrap()).collect::<Vec<_>>()
        );
        // Without --resume the folder is refused; with other settings too, naming them.
        assert!(run_units(&whole, &header(7, Shard::WHOLE), false, square, &|_| {}).is_err());
        let e = run_units(&whole, &header(8, Shard::WHOLE), true, square, &|_| {})
            .unwrap_err()
            .to_string();
        assert!(e.contains("--units: journal 7, now 8"), "{e}");

        // A torn last line is cut off and its unit run again.
        let path = whole.join(JOURNAL_FILE);
        let text = std::fs::read_to_string(&path).unwrap();
        let keep = text.len() - 5;
        std::fs::write(&path, &text[..keep]).unwrap();
        let contents = read::<Count, Square>(&path).unwrap();
        assert!(contents.torn);
        assert_eq!(contents.lines.len(), 6);
        let again = run_units(&whole, &header(7, Shard::WHOLE), true, square, &|_| {}).unwrap();
        assert_eq!(again.read_all().unwrap(), lines);
        assert_eq!(again.get(3).unwrap(), Some(square(3).unwrap()));
        assert_eq!(again.get(7).unwrap(), None);

        // A doubled line and a journal of another kind are named by file and line.
        let doubled = tmp.path().join("doubled.jsonl");
        let first_two: String = text.split_inclusive('\n').take(2).collect();
        let dup = text.split_inclusive('\n').nth(1).unwrap();
        std::fs::write(&doubled, format!("{first_two}{dup}")).unwrap();
        let e = read::<Count, Square>(&doubled).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("twice"), "{e}");
        let foreign = tmp.path().join("foreign.jsonl");
        std::fs::write(&foreign, "{\"format\":\"other\",\"version\":1}\n").unwrap();
        let e = read::<Count, Square>(&foreign).unwrap_err().to_string();
        assert!(e.contains("line 1") && e.contains("`other`"), "{e}");

        // Shards merged equal the whole run; a missing or doubled one is refused.
        let shards: Vec<PathBuf> = (0..3)
            .map(|i| {
                let d = tmp.path().join(format!("s{i}"));
                let h = header(7, Shard { index: i, count: 3 });
                run_units(&d, &h, false, square, &|_| {}).unwrap();
                d
            })
            .collect();
        let (_, merged) =
            merge::<Count, Square>(&[shards[2].clone(), shards[0].clone(), shards[1].clone()])
                .unwrap();
        assert_eq!(merged.read_all().unwrap(), lines);
        let e = merge::<Count, Square>(&shards[..2])
            .unwrap_err()
            .to_string();
        assert!(e.contains("2/3") && e.contains("missing"), "{e}");
        let twice = [shards[0].clone(), shards[1].clone(), shards[1].clone()];
        let e = merge::<Count, Square>(&twice).unwrap_err().to_string();
        assert!(e.contains("given twice"), "{e}");
        let e = merge::<Count, Square>(&[shards[0].clone(), whole])
            .unwrap_err()
            .to_string();
        assert!(e.contains("shards of one split only"), "{e}");
    }
}
