//! The study driver: the configuration, Algorithm 1 and the rollouts over every heap of a
//! shard, journaled as they finish ([`super::journal`]), the merge of journals, and the output
//! files.
//!
//! Every output is built from journal lines read back from disk, sorted by heap index, so an
//! uninterrupted run, a resumed one and a merge of shards give the same bytes. Memory stays
//! flat in the number of heaps: a finished heap's state, shapes and grasps leave memory once it
//! is journaled, and the outputs stream the lines back one at a time (`records.csv` is written
//! row by row); what stays per heap is its summary and the few numbers per policy the
//! statistics need ([`RecordStats`]).

use std::path::{Path, PathBuf};

use super::analysis::{analyse, Coverage, RecordStats, StudyReport, StudySettings};
use super::dataset::{generate, DatasetParams, Outcome};
use super::figures::write_figures;
use super::grids::write_grids;
use super::heap_seed;
use super::journal::{publish, publish_entry, HeapLine, HeapSummary, JournalHeader, Shard};
use super::rollout::{rollout, PolicyRecord, RolloutParams};
use super::tables::{csv_row, report_markdown, signed, CSV_HEADER};
use crate::error::{io_err, SimError};
use crate::journal::{publish_with, Lines};
use crate::objects::Library;

/// Everything a study needs besides the mesh library.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyConfig {
    /// Seed, heap count and the other arguments, as reported.
    pub settings: StudySettings,
    /// Algorithm 1's parameters.
    pub dataset: DatasetParams,
    /// The rollout's parameters.
    pub rollout: RolloutParams,
    /// The heaps this process runs.
    pub shard: Shard,
}

impl StudyConfig {
    /// Checks the parameters (at least one heap; threshold and failures via the dataset; the
    /// repeats and the planner via the rollout, both equal to the reported ones; a shard below
    /// its count).
    pub fn check(&self) -> Result<(), SimError> {
        if self.settings.heaps == 0 {
            return Err(SimError::InvalidParameter(
                "a study needs at least one heap".into(),
            ));
        }
        if !self.shard.is_valid() {
            return Err(SimError::InvalidParameter(format!(
                "shard {}: the index must be below the count",
                self.shard
            )));
        }
        if self.settings.oracle_repeats != self.rollout.oracle_repeats {
            return Err(SimError::InvalidParameter(format!(
                "oracle repeats: settings say {}, the rollout {}",
                self.settings.oracle_repeats, self.rollout.oracle_repeats
            )));
        }
        if self.settings.proximity.planner().proximity != self.rollout.planner.proximity {
            return Err(SimError::InvalidParameter(format!(
                "proximity: settings say {:?}, the planner {:?}",
                self.settings.proximity, self.rollout.planner.proximity
            )));
        }
        self.rollout.check()?;
        self.dataset.check()
    }

    /// The journal header of this study.
    pub fn header(&self) -> JournalHeader {
        JournalHeader::new(self.settings.clone(), self.shard)
    }
}

/// A study's heaps in heap order, where their records are, and the analysis.
#[derive(Clone, Debug)]
pub struct StudyResult {
    /// The journal lines (every heap's summary and records), read back one at a time.
    pub lines: Lines<HeapLine>,
    /// One per heap sampled.
    pub heaps: Vec<HeapSummary>,
    /// The statistics' numbers of each record, one per recorded heap and policy.
    pub stats: Vec<RecordStats>,
    /// Counts and statistics.
    pub report: StudyReport,
}

impl StudyResult {
    /// The result of the journal lines (sorted by heap index) of a study with `settings`.
    pub fn of_lines(settings: StudySettings, lines: Lines<HeapLine>) -> Result<Self, SimError> {
        let mut heaps = Vec::with_capacity(lines.len());
        let mut stats = Vec::with_capacity(lines.len() * budge::Policy::ALL.len());
        for l in lines.iter() {
            let l = l?;
            stats.extend(l.records.iter().map(RecordStats::of));
            heaps.push(l.heap);
        }
        let report = analyse(settings, &heaps, &stats);
        Ok(Self {
            lines,
            heaps,
            stats,
            report,
        })
    }

    /// Every record in heap order, all in memory at once (for small studies and tests; the
    /// outputs stream them).
    pub fn records(&self) -> Result<Vec<PolicyRecord>, SimError> {
        let mut out = Vec::with_capacity(self.stats.len());
        for l in self.lines.iter() {
            out.extend(l?.records);
        }
        Ok(out)
    }
}

/// Runs heap `heap_index` of the study: Algorithm 1, then every policy if it was recorded; the
/// recorded heap's files are published into `dataset`.
fn run_heap(
    lib: &Library,
    config: &StudyConfig,
    heap_index: usize,
    dataset: &Path,
) -> Result<HeapLine, SimError> {
    let seed = heap_seed(config.settings.seed, heap_index);
    let heap_run = generate(lib, &config.dataset, heap_index, seed)?;
    let records = match &heap_run.outcome {
        Outcome::Recorded { entry, shapes } => {
            let records = rollout(entry, shapes, &config.rollout)?;
            publish_entry(entry, dataset)?;
            records
        }
        Outcome::Cleared => Vec::new(),
    };
    Ok(HeapLine {
        heap: HeapSummary::of(&heap_run),
        records,
    })
}

/// Runs the study's shard into `dir`: heaps in parallel (rayon), each journaled as it
/// finishes; with `resume`, continues the journal already in `dir` (refused if it was started
/// with other arguments), else refuses a folder that holds one. `progress` is called once per
/// heap run now, as it finishes (in any order). Returns every heap of the shard, read back from
/// the journal, in heap order; the result does not depend on the thread count or on how often
/// the run was interrupted.
pub fn run(
    lib: &Library,
    config: &StudyConfig,
    dir: &Path,
    resume: bool,
    progress: &(dyn Fn(&HeapLine) + Sync),
) -> Result<StudyResult, SimError> {
    config.check()?;
    let dataset = dir.join("dataset");
    std::fs::create_dir_all(&dataset).map_err(io_err(&dataset))?;
    let lines = crate::journal::run_units(
        dir,
        &config.header(),
        resume,
        |i| run_heap(lib, config, i, &dataset),
        progress,
    )?;
    StudyResult::of_lines(config.settings.clone(), lines)
}

/// Merges the journals of `dirs` (one whole study, or every shard of one exactly once):
/// refuses journals of different studies, a shard given twice or missing, and an unfinished
/// journal, each by folder name. Returns the settings, the merged result, and the folders.
///
/// With `partial`, missing shards are allowed (each given shard must still be finished): the
/// result is the study on those shards' heaps, and its report says which ([`Coverage`]).
pub fn merge(dirs: &[PathBuf], partial: bool) -> Result<(JournalHeader, StudyResult), SimError> {
    let crate::journal::Merged {
        header,
        lines,
        shards,
    } = crate::journal::merge_shards::<StudySettings, HeapLine>(dirs, partial)?;
    let heaps = lines.len();
    let mut result = StudyResult::of_lines(header.settings.clone(), lines)?;
    if partial {
        result.report.partial = Some(Coverage {
            shards,
            shard_count: header.shard.count,
            heaps,
        });
    }
    Ok((header, result))
}

/// The meshes of `lib` the loader accepts, and each it refuses with why (every mesh is built
/// once, at a typical size), so a study on any folder of meshes skips the bad ones instead of
/// failing when a heap first draws one.
pub fn usable_meshes(lib: &Library) -> (Vec<String>, Vec<(String, SimError)>) {
    let mut good = Vec::new();
    let mut refused = Vec::new();
    for name in lib.names() {
        let spec = crate::objects::ShapeSpec::Mesh {
            name: name.clone(),
            size: 0.06,
        };
        match lib.build(&spec) {
            Ok(_) => good.push(name.clone()),
            Err(e) => refused.push((name.clone(), e)),
        }
    }
    (good, refused)
}

/// One line per heap: what Algorithm 1 did, and each policy's ΔQ*_o.
pub fn heap_line(heap: &HeapSummary, records: &[PolicyRecord]) -> String {
    let q0 = heap
        .start
        .initial_quality
        .map_or("-".to_string(), |q| format!("{:.2}", q.overall));
    let mut line = format!(
        "heap {} (seed {}): {} objects, friction {:.3}, Q*_o {q0} at drop; {} grasps ({} ok); ",
        heap.start.heap_index,
        heap.start.seed,
        heap.start.dropped - heap.start.lost_in_drop,
        heap.start.friction,
        heap.grasp_attempts,
        heap.grasp_successes,
    );
    match &heap.recorded {
        None => line.push_str("cleared"),
        Some(e) => {
            let measured = records.first().map_or("-".to_string(), |r| {
                format!("{:.2}", r.quality_before.overall)
            });
            line.push_str(&format!(
                "recorded ({}) with {} objects, Q*_o {:.2} (measured {measured}); ΔQ*_o",
                e.reason.name(),
                e.objects,
                e.quality.overall
            ));
            for r in records {
                if r.pushed {
                    line.push_str(&format!(" {} {}", r.policy, signed(r.gain.overall, 2)));
                } else {
                    line.push_str(&format!(" {} no-push", r.policy));
                }
            }
        }
    }
    line
}

/// Writes `records.csv`, `report.json`, `report.md`, `fig2.png`, `fig3.png` and the Fig. 4/5
/// grids (`fig4.png`, `fig5.png`, drawn from `dir/dataset`) into `dir`; returns a message per
/// figure skipped (statistics missing, or no heap to show).
pub fn write_outputs(result: &StudyResult, dir: &Path) -> Result<Vec<String>, SimError> {
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    // The CSV streams from the journal; a journal read error is kept to be returned as
    // itself, not as the write error that stops the file.
    let lines = &result.lines;
    let mut failed = None;
    let written = publish_with(&dir.join("records.csv"), &mut |w| {
        writeln!(w, "{CSV_HEADER}")?;
        for line in lines.iter() {
            match line {
                Ok(l) => {
                    for r in &l.records {
                        w.write_all(csv_row(r).as_bytes())?;
                    }
                }
                Err(e) => {
                    failed = Some(e);
                    return Err(std::io::Error::other("reading the journal"));
                }
            }
        }
        Ok(())
    });
    written.map_err(|e| failed.take().unwrap_or(e))?;
    let text = serde_json::to_string_pretty(&result.report)
        .map_err(|e| SimError::Internal(format!("report to JSON: {e}")))?;
    publish(&dir.join("report.json"), text.as_bytes())?;
    publish(
        &dir.join("report.md"),
        report_markdown(&result.report).as_bytes(),
    )?;
    let mut skipped: Vec<String> = write_figures(&result.report, dir)?
        .into_iter()
        .map(|f| format!("{f} not drawn: too few improvable heaps for its statistics"))
        .collect();
    skipped.extend(write_grids(
        &result.report,
        &result.stats,
        &result.lines,
        dir,
    )?);
    Ok(skipped)
}

/// Copies the dataset files of every recorded heap of `result` from the folders `dirs` into
/// `out/dataset` (skipping a folder that is `out`).
pub fn gather_dataset(result: &StudyResult, dirs: &[PathBuf], out: &Path) -> Result<(), SimError> {
    let target = out.join("dataset");
    std::fs::create_dir_all(&target).map_err(io_err(&target))?;
    let same = |d: &Path| std::fs::canonicalize(d).ok() == std::fs::canonicalize(out).ok();
    for h in result.heaps.iter().filter(|h| h.recorded.is_some()) {
        for name in [
            format!("heap-{}.json", h.start.seed),
            format!("heap-{}.entry.json", h.start.seed),
        ] {
            let found = dirs
                .iter()
                .map(|d| (d, d.join("dataset").join(&name)))
                .find(|(_, p)| p.exists());
            let Some((dir, from)) = found else {
                return Err(SimError::InvalidParameter(format!(
                    "dataset/{name} is in none of the study folders"
                )));
            };
            if !same(dir) {
                let bytes = std::fs::read(&from).map_err(io_err(&from))?;
                publish(&target.join(&name), &bytes)?;
            }
        }
    }
    Ok(())
}
