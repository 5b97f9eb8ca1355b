//! The study's journal ([`crate::journal`]): `journal.jsonl` in the output folder, one JSON
//! line per finished heap after a header line with the arguments, so an interrupted study
//! resumes, a sharded one merges, and every output is rebuilt from journals alone. A heap's
//! dataset files are published before its line is appended (the line is the commit).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::analysis::StudySettings;
use super::dataset::{DatasetEntry, HeapRun, HeapStart, RecordReason};
use super::rollout::PolicyRecord;
use super::Qualities;
use crate::error::SimError;
use crate::journal::Differences;
pub use crate::journal::{publish, Shard, JOURNAL_FILE};

/// Name written in the journal's header line.
pub const JOURNAL_FORMAT: &str = "budge-sim-study-journal";
/// Version of the journal layout.
pub const JOURNAL_FORMAT_VERSION: u32 = 1;

/// The journal's first line: what the study is (everything that decides its numbers) and
/// which shard of it this folder holds.
pub type JournalHeader = crate::journal::Header<StudySettings>;

impl crate::journal::Settings for StudySettings {
    const FORMAT: &'static str = JOURNAL_FORMAT;
    const VERSION: u32 = JOURNAL_FORMAT_VERSION;
    const KIND: &'static str = "study";
    const UNIT: &'static str = "heap";

    fn units(&self) -> usize {
        self.heaps
    }

    fn differences(&self, b: &Self) -> Vec<String> {
        let a = self;
        Differences::default()
            .shown("seed", &a.seed, &b.seed)
            .shown("heaps", &a.heaps, &b.heaps)
            .shown("objects", &a.objects, &b.objects)
            .debugged("perception", &a.perception, &b.perception)
            .shown("threshold", &a.threshold, &b.threshold)
            .shown("max-failures", &a.max_failures, &b.max_failures)
            .shown("oracle-repeats", &a.oracle_repeats, &b.oracle_repeats)
            .debugged("proximity", &a.proximity, &b.proximity)
            .finish(
                a != b,
                "the study's settings (oracle or physics parameters)",
            )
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
    /// The heap it started on (its fields inline in the journal line).
    #[serde(flatten)]
    pub start: HeapStart,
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
            start: run.start,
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

impl crate::journal::Line for HeapLine {
    fn index(&self) -> usize {
        self.heap.start.heap_index
    }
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

/// What a study journal file holds.
pub type JournalContents = crate::journal::Contents<StudySettings, HeapLine>;

/// Reads the study journal `path` ([`crate::journal::read`]).
pub fn read_journal(path: &Path) -> Result<JournalContents, SimError> {
    crate::journal::read(path)
}

/// The study's open journal.
pub type Journal = crate::journal::Journal<HeapLine>;
