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

mod header;
mod merge;
mod read;
mod shard;

use core::marker::PhantomData;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use rayon::prelude::*;

pub use self::header::{Differences, Header, Line, Settings};
pub use self::merge::{merge, merge_shards, Merged};
pub use self::read::{read, Contents, LineReader, Lines};
pub use self::shard::Shard;
use crate::error::{io_err, SimError};

/// The journal's file name inside an output folder.
pub const JOURNAL_FILE: &str = "journal.jsonl";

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

#[cfg(test)]
mod tests {
    use serde::{Deserialize, Serialize};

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
