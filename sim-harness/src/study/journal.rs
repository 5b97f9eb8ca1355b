//! The study's journal: `journal.jsonl` in the output folder, one JSON line per finished heap
//! after a header line with the arguments, appended durably as heaps finish, so an interrupted
//! study resumes, a sharded one merges, and every output is rebuilt from journals alone.
//!
//! Durability: a heap's dataset files are published first (written to a temporary name,
//! fsynced, renamed), then its line is appended and fsynced; the line is the commit. A line is
//! written in one piece ending in a newline, so a crash can only leave the last line without
//! its newline: [`Journal::open`] cuts such a torn line off and its heap is run again. Any
//! other unreadable line is a corrupt journal, named by file and line.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use super::analysis::StudySettings;
use super::dataset::{DatasetEntry, HeapRun, RecordReason};
use super::rollout::PolicyRecord;
use super::Qualities;
use crate::error::{io_err, SimError};

/// The journal's file name inside an output folder.
pub const JOURNAL_FILE: &str = "journal.jsonl";
/// Name written in the journal's header line.
pub const JOURNAL_FORMAT: &str = "budge-sim-study-journal";
/// Version of the journal layout.
pub const JOURNAL_FORMAT_VERSION: u32 = 1;

/// Which heaps a process runs: those whose index is `index` modulo `count` (heap i goes to
/// shard i mod N, so every shard gets an even share of any heap count).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, `0..count`.
    pub index: usize,
    /// Shards in all, at least 1.
    pub count: usize,
}

impl Shard {
    /// One process runs every heap.
    pub const WHOLE: Self = Self { index: 0, count: 1 };

    /// Whether heap `heap_index` is this shard's.
    pub fn contains(self, heap_index: usize) -> bool {
        heap_index % self.count == self.index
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

/// The journal's first line: what the study is (everything that decides its numbers) and
/// which shard of it this folder holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JournalHeader {
    /// Always [`JOURNAL_FORMAT`].
    pub format: String,
    /// Always [`JOURNAL_FORMAT_VERSION`].
    pub version: u32,
    /// The study's arguments.
    pub settings: StudySettings,
    /// The heaps this folder runs.
    pub shard: Shard,
}

impl JournalHeader {
    /// The header of a study with these settings and shard.
    pub fn new(settings: StudySettings, shard: Shard) -> Self {
        Self {
            format: JOURNAL_FORMAT.into(),
            version: JOURNAL_FORMAT_VERSION,
            settings,
            shard,
        }
    }

    /// The arguments that differ between `self` (a journal) and `other` (this run), each as
    /// `--name: journal X, now Y`.
    pub fn differences(&self, other: &Self) -> Vec<String> {
        let (a, b) = (&self.settings, &other.settings);
        let mut out = Vec::new();
        let mut cmp = |name: &str, x: String, y: String| {
            if x != y {
                out.push(format!("--{name}: journal {x}, now {y}"));
            }
        };
        cmp("seed", a.seed.to_string(), b.seed.to_string());
        cmp("heaps", a.heaps.to_string(), b.heaps.to_string());
        cmp("objects", a.objects.clone(), b.objects.clone());
        cmp(
            "perception",
            format!("{:?}", a.perception),
            format!("{:?}", b.perception),
        );
        cmp(
            "threshold",
            a.threshold.to_string(),
            b.threshold.to_string(),
        );
        cmp(
            "max-failures",
            a.max_failures.to_string(),
            b.max_failures.to_string(),
        );
        cmp(
            "oracle-repeats",
            a.oracle_repeats.to_string(),
            b.oracle_repeats.to_string(),
        );
        cmp(
            "proximity",
            format!("{:?}", a.proximity),
            format!("{:?}", b.proximity),
        );
        cmp("shard", self.shard.to_string(), other.shard.to_string());
        if out.is_empty() && self != other {
            out.push("the study's settings (oracle or physics parameters)".into());
        }
        out
    }
}

/// What the recorded heap was when Algorithm 1 stopped.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RecordedHeap {
    /// Why it was recorded.
    pub reason: RecordReason,
    /// Objects left.
    pub objects: usize,
    /// Q*_j, Q*_s, Q*_o with the recording seed (the one that selected it).
    pub quality: Qualities,
}

/// One heap's Algorithm 1 run, as much of it as the analysis needs (the full entry, with the
/// state and every grasp, is the dataset's `heap-SEED.entry.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeapSummary {
    /// Index of the heap in the study.
    pub heap_index: usize,
    /// Its seed.
    pub seed: u64,
    /// Objects dropped.
    pub dropped: usize,
    /// Objects lost while dropping.
    pub lost_in_drop: usize,
    /// The heap's friction.
    pub friction: f32,
    /// Q* of the freshly settled heap, `None` if nothing was left in the bin.
    pub initial_quality: Option<Qualities>,
    /// Grasps executed.
    pub grasp_attempts: usize,
    /// ... of which succeeded.
    pub grasp_successes: usize,
    /// The recorded heap, `None` if it was cleared.
    pub recorded: Option<RecordedHeap>,
}

impl HeapSummary {
    /// The summary of a run.
    pub fn of(run: &HeapRun) -> Self {
        Self {
            heap_index: run.heap_index,
            seed: run.seed,
            dropped: run.dropped,
            lost_in_drop: run.lost_in_drop,
            friction: run.friction,
            initial_quality: run.initial_quality,
            grasp_attempts: run.attempts.len(),
            grasp_successes: run.attempts.iter().filter(|a| a.succeeded).count(),
            recorded: run.entry().map(|e| RecordedHeap {
                reason: e.reason,
                objects: e.objects,
                quality: e.quality,
            }),
        }
    }
}

/// One journal line: a finished heap and its rollout records (none if it was cleared).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeapLine {
    /// Algorithm 1's run.
    pub heap: HeapSummary,
    /// One per policy, in `Policy::ALL` order.
    pub records: Vec<PolicyRecord>,
}

fn corrupt(path: &Path, line: usize, message: &str) -> SimError {
    SimError::BadFile {
        path: path.to_path_buf(),
        message: format!("line {line}: {message}"),
    }
}

/// Writes `path` whole or not at all: a temporary file beside it, fsynced, then renamed.
pub fn publish(path: &Path, bytes: &[u8]) -> Result<(), SimError> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let mut f = File::create(&tmp).map_err(io_err(&tmp))?;
    f.write_all(bytes).map_err(io_err(&tmp))?;
    f.sync_all().map_err(io_err(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io_err(path))
}

/// Publishes a recorded heap's `heap-SEED.json` and `heap-SEED.entry.json` into `dataset`.
pub fn publish_entry(entry: &DatasetEntry, dataset: &Path) -> Result<(), SimError> {
    let heap = dataset.join(format!("heap-{}.json", entry.seed));
    publish(&heap, entry.state.to_json()?.as_bytes())?;
    let path = dataset.join(format!("heap-{}.entry.json", entry.seed));
    let text = serde_json::to_string_pretty(entry)
        .map_err(|e| SimError::Internal(format!("entry to JSON: {e}")))?;
    publish(&path, text.as_bytes())
}

/// What a journal file holds.
#[derive(Clone, Debug, PartialEq)]
pub struct JournalContents {
    /// The header.
    pub header: JournalHeader,
    /// Every complete heap line, in file order.
    pub lines: Vec<HeapLine>,
    /// Bytes of the file up to the end of the last complete line.
    pub complete_len: u64,
    /// Whether a torn last line follows them.
    pub torn: bool,
}

/// Reads the journal `path`: a torn last line (no newline) is reported, not an error; any
/// other unreadable line, or a heap journaled twice, is.
pub fn read_journal(path: &Path) -> Result<JournalContents, SimError> {
    let bytes = std::fs::read(path).map_err(io_err(path))?;
    let mut header = None;
    let mut lines = Vec::new();
    let mut seen = alloc::collections::BTreeSet::new();
    let mut at = 0usize;
    let mut n = 0usize;
    while let Some(end) = bytes[at..].iter().position(|b| *b == b'\n') {
        n += 1;
        let text = core::str::from_utf8(&bytes[at..at + end])
            .map_err(|e| corrupt(path, n, &format!("not UTF-8: {e}")))?;
        if header.is_none() {
            let h: JournalHeader = serde_json::from_str(text)
                .map_err(|e| corrupt(path, n, &format!("not a journal header: {e}")))?;
            if h.format != JOURNAL_FORMAT || h.version != JOURNAL_FORMAT_VERSION {
                return Err(corrupt(
                    path,
                    n,
                    &format!(
                        "not a {JOURNAL_FORMAT} version {JOURNAL_FORMAT_VERSION} journal \
                         (format `{}`, version {})",
                        h.format, h.version
                    ),
                ));
            }
            header = Some(h);
        } else {
            let line: HeapLine = serde_json::from_str(text)
                .map_err(|e| corrupt(path, n, &format!("not a heap line: {e}")))?;
            if !seen.insert(line.heap.heap_index) {
                return Err(corrupt(
                    path,
                    n,
                    &format!("heap {} is journaled twice", line.heap.heap_index),
                ));
            }
            lines.push(line);
        }
        at += end + 1;
    }
    let Some(header) = header else {
        return Err(SimError::BadFile {
            path: path.to_path_buf(),
            message: "no complete header line (the study was stopped before its first write; \
                      remove the folder and start again)"
                .into(),
        });
    };
    Ok(JournalContents {
        header,
        lines,
        complete_len: at as u64,
        torn: at < bytes.len(),
    })
}

/// An open journal that finished heaps are appended to.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: Mutex<File>,
}

impl Journal {
    /// Starts a new journal in `dir` with `header`; refuses a folder that already holds one.
    pub fn create(dir: &Path, header: &JournalHeader) -> Result<Self, SimError> {
        let path = dir.join(JOURNAL_FILE);
        if path.exists() {
            return Err(SimError::InvalidParameter(format!(
                "{} already holds a study journal: continue it with --resume, or choose another \
                 --out",
                dir.display()
            )));
        }
        let mut text = serde_json::to_string(header)
            .map_err(|e| SimError::Internal(format!("journal header to JSON: {e}")))?;
        text.push('\n');
        publish(&path, text.as_bytes())?;
        Self::append_to(path)
    }

    /// Opens the journal in `dir` to continue the study `header` describes: refuses a journal
    /// of other arguments (naming each that differs), cuts off a torn last line, and returns
    /// the heap lines already done.
    pub fn open(dir: &Path, header: &JournalHeader) -> Result<(Self, Vec<HeapLine>), SimError> {
        let path = dir.join(JOURNAL_FILE);
        let contents = read_journal(&path)?;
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
        })
    }

    /// Appends one finished heap durably (written in one piece, then fsynced).
    pub fn append(&self, line: &HeapLine) -> Result<(), SimError> {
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
