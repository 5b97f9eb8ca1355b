//! `budge-sim study` and `budge-sim study analyse`: parse the arguments and hand them to the
//! study driver ([`crate::study::run`]).

use core::sync::atomic::{AtomicUsize, Ordering};
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::time::Instant;

use super::args::{
    assets_object_set, count, probability, report_done, AnalyseFolders, JournalArgs,
};
use crate::error::{io_err, SimError};
use crate::heap::HeapParams;
use crate::study::analysis::StudySettings;
use crate::study::dataset::{DatasetParams, DEFAULT_MAX_FAILURES};
use crate::study::journal::Shard;
use crate::study::rollout::{Perception, ProximityModel, RolloutParams, MAX_ORACLE_REPEATS};
use crate::study::run::{
    gather_dataset, heap_line, merge, run, write_outputs, StudyConfig, StudyResult,
};
use crate::study::tables::signed;

pub use super::args::ObjectChoice;

/// Arguments of `budge-sim study`.
#[derive(Clone, Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct StudyArgs {
    /// `analyse`: rebuild the outputs from journals alone.
    #[command(subcommand)]
    pub action: Option<StudyAction>,
    /// Heaps to sample (Algorithm 1 runs), 1..=100000.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub heaps: u64,
    /// Study seed: heap i is sampled from a seed derived from (seed, i).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Objects of the heaps.
    #[arg(long, value_enum, default_value_t = ObjectChoice::Library)]
    pub objects: ObjectChoice,
    /// What the planner sees: ground-truth clusters, or the host's segmentation of a scan.
    #[arg(long, value_enum, default_value_t = Perception::Truth)]
    pub perception: Perception,
    /// A heap is recorded when its best grasp quality Q*_o is at or below this, in 0..=1.
    #[arg(long, default_value_t = crate::study::dataset::DEFAULT_THRESHOLD, value_parser = probability)]
    pub threshold: f64,
    /// A heap is recorded after this many failed grasps in a row, 1..=100.
    #[arg(long, default_value_t = DEFAULT_MAX_FAILURES as u64,
          value_parser = clap::value_parser!(u64).range(1..=100))]
    pub max_failures: u64,
    /// Independent oracle seeds whose mean Q* measures each state before and after a push,
    /// 1..=64.
    #[arg(long, default_value_t = 1,
          value_parser = clap::value_parser!(u64).range(1..=MAX_ORACLE_REPEATS as u64))]
    pub oracle_repeats: u64,
    /// The planner's distance model: gaps between footprints (default) or between centroids
    /// (the paper's model).
    #[arg(long, value_enum, default_value_t = ProximityModel::Footprint)]
    pub proximity: ProximityModel,
    /// `--shard` (a shard's folder also holds its dataset) and `--resume`.
    #[command(flatten)]
    pub journal: JournalArgs,
    /// Output folder: journal.jsonl, records.csv, report.json, report.md, fig2.png, fig3.png,
    /// fig4.png, fig5.png, dataset/.
    #[arg(long, default_value = "study")]
    pub out: PathBuf,
    /// Folder of OBJ meshes (default: the bundled assets): every `*.obj` in it or below it; a
    /// mesh the loader refuses is named in a warning and skipped.
    #[arg(long)]
    pub assets: Option<PathBuf>,
}

/// Subcommands of `budge-sim study`.
#[derive(Clone, Debug, clap::Subcommand)]
pub enum StudyAction {
    /// Rebuild records.csv, report.json, report.md, the figures and dataset/ from the journals
    /// of one study folder, or of every shard folder of one study (each exactly once).
    Analyse(AnalyseArgs),
}

/// Arguments of `budge-sim study analyse`.
#[derive(Clone, Debug, clap::Args)]
pub struct AnalyseArgs {
    /// The study folders and the output folder.
    #[command(flatten)]
    pub folders: AnalyseFolders,
    /// Analyse the finished shards given even if others of the split are missing (each given
    /// folder must still be finished); report.md says which shards it covers.
    #[arg(long)]
    pub partial: bool,
}

/// The configuration of `budge-sim study` with these arguments (default oracle and physics).
pub fn config_from_args(args: &StudyArgs) -> Result<StudyConfig, SimError> {
    let heaps = count(args.heaps, "heaps")?;
    let max_failures = count(args.max_failures, "max-failures")?;
    let oracle_repeats = count(args.oracle_repeats, "oracle-repeats")?;
    let dataset = DatasetParams {
        heap: HeapParams {
            objects: args.objects.object_set(),
            ..HeapParams::default()
        },
        threshold: args.threshold,
        max_failures,
        ..DatasetParams::default()
    };
    let rollout = RolloutParams {
        grasp: dataset.grasp,
        planner: args.proximity.planner(),
        perception: args.perception,
        oracle_repeats,
        ..RolloutParams::default()
    };
    let config = StudyConfig {
        settings: StudySettings {
            seed: args.seed,
            heaps,
            objects: args.objects.name().into(),
            perception: args.perception,
            threshold: args.threshold,
            max_failures,
            oracle_repeats,
            proximity: args.proximity,
        },
        dataset,
        rollout,
        shard: args.journal.shard(),
    };
    config.check()?;
    Ok(config)
}

/// Prints one line per heap in heap order and the final counts.
fn print_summary(
    result: &StudyResult,
    out: &mut dyn Write,
    dir: &std::path::Path,
) -> Result<(), SimError> {
    let err = io_err(dir);
    for line in result.lines.iter() {
        let line = line?;
        writeln!(out, "{}", heap_line(&line.heap, &line.records)).map_err(&err)?;
    }
    let c = &result.report.counts;
    writeln!(
        out,
        "{} heaps sampled: {} cleared, {} recorded ({} low quality, {} consecutive failures), \
         {} improvable, {} rejected; no push per policy: {}; escaped objects: {}; \
         selection bias of the recording seed: {}",
        c.heaps_sampled,
        c.cleared,
        c.recorded,
        c.recorded_low_quality,
        c.recorded_consecutive_failures,
        c.improvable,
        c.rejected,
        c.policies
            .iter()
            .map(|p| format!("{} {}", p.policy, p.no_push))
            .collect::<Vec<_>>()
            .join(", "),
        c.policies.iter().map(|p| p.escaped).sum::<usize>(),
        signed(result.report.selection_bias, 3)
    )
    .map_err(&err)?;
    Ok(())
}

/// Writes the outputs of `result` into `dir` and says which charts were skipped.
fn finish(
    result: &StudyResult,
    dir: &std::path::Path,
    out: &mut dyn Write,
) -> Result<(), SimError> {
    let skipped = write_outputs(result, dir)?;
    print_summary(result, out, dir)?;
    for s in skipped {
        writeln!(out, "{s}").map_err(io_err(dir))?;
    }
    Ok(())
}

/// Progress as heaps finish: on a terminal an indicatif bar with the ETA and running counts,
/// otherwise (CI, Slurm logs) one plain line per heap.
struct Progress {
    bar: indicatif::ProgressBar,
    tty: bool,
    done: AtomicUsize,
    recorded: AtomicUsize,
    improvable: AtomicUsize,
    grasps: AtomicUsize,
    total: usize,
}

impl Progress {
    fn new(total: usize, tty: bool) -> Self {
        let bar = if tty {
            let style = indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{bar:30}] {pos}/{len} heaps, ETA {eta} · {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
            indicatif::ProgressBar::new(total as u64).with_style(style)
        } else {
            indicatif::ProgressBar::hidden()
        };
        Self {
            bar,
            tty,
            done: AtomicUsize::new(0),
            recorded: AtomicUsize::new(0),
            improvable: AtomicUsize::new(0),
            grasps: AtomicUsize::new(0),
            total,
        }
    }

    fn heap(&self, line: &crate::study::journal::HeapLine) {
        let add = |c: &AtomicUsize, v: usize| c.fetch_add(v, Ordering::Relaxed) + v;
        let n = add(&self.done, 1);
        let recorded = add(&self.recorded, usize::from(line.heap.recorded.is_some()));
        let improved = line.records.iter().any(|r| r.gain.overall > 0.0);
        let improvable = add(&self.improvable, usize::from(improved));
        let grasps = add(&self.grasps, line.heap.grasp_attempts);
        if self.tty {
            self.bar.inc(1);
            self.bar.set_message(format!(
                "{recorded} recorded, {improvable} improvable, {grasps} grasps"
            ));
        } else {
            eprintln!(
                "[{n}/{}] {}",
                self.total,
                heap_line(&line.heap, &line.records)
            );
        }
    }
}

/// `budge-sim study`: runs the study (or a shard of it) with its journal and writes its
/// outputs, printing one line per heap (in heap order; progress goes to stderr as heaps
/// finish) and the final counts. `budge-sim study analyse` rebuilds the outputs from journals.
pub fn run_study(args: &StudyArgs, out: &mut dyn Write) -> Result<(), SimError> {
    if let Some(StudyAction::Analyse(a)) = &args.action {
        return run_analyse(a, out);
    }
    let mut config = config_from_args(args)?;
    let lib = super::library(args.assets.as_deref())?;
    if let (Some(dir), ObjectChoice::Library) = (&args.assets, args.objects) {
        config.dataset.heap.objects = assets_object_set(&lib, dir)?;
        // The folder is part of what the study is (a resume elsewhere is refused).
        config.settings.objects = format!("meshes in {}", dir.display());
    }
    let started = Instant::now();
    let total = (0..config.settings.heaps)
        .filter(|i| config.shard.contains(*i))
        .count();
    let progress = Progress::new(total, std::io::stderr().is_terminal());
    let result = run(&lib, &config, &args.out, args.journal.resume, &|line| {
        progress.heap(line);
    })?;
    progress.bar.finish_and_clear();
    if config.shard == Shard::WHOLE {
        finish(&result, &args.out, out)?;
    }
    let units = result.heaps.len();
    report_done(out, "study", config.shard, units, &args.out, started)
}

/// `budge-sim study analyse DIR... [--out OUT]`.
pub fn run_analyse(args: &AnalyseArgs, out: &mut dyn Write) -> Result<(), SimError> {
    let target = args.folders.target()?;
    let dirs = &args.folders.dirs;
    let (_, result) = merge(dirs, args.partial)?;
    gather_dataset(&result, dirs, &target)?;
    finish(&result, &target, out)?;
    writeln!(out, "wrote {}", target.display()).map_err(io_err(&target))
}
