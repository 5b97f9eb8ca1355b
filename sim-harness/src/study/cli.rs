//! `budge-sim study`: Algorithm 1 on N heaps, every policy rolled out on each recorded heap,
//! the analysis, and the output files.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;

use super::dataset::{generate, DatasetParams, HeapRun, Outcome, DEFAULT_MAX_FAILURES};
use super::heap_seed;
use super::report::{
    analyse, records_csv, report_markdown, write_figures, StudyReport, StudySettings,
};
use super::rollout::{rollout, Perception, PolicyRecord, RolloutParams};
use crate::error::SimError;
use crate::heap::{HeapParams, ObjectSet};
use crate::objects::Library;

/// Which objects heaps are drawn from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum ObjectChoice {
    /// Boxes and cylinders.
    Procedural,
    /// The bundled meshes.
    #[default]
    Library,
}

impl ObjectChoice {
    fn name(self) -> &'static str {
        match self {
            Self::Procedural => "procedural",
            Self::Library => "library",
        }
    }
}

fn threshold(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .parse()
        .map_err(|e| format!("`{s}` is not a number: {e}"))?;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!(
            "{v} is outside 0..=1 (a grasp success probability)"
        ))
    }
}

/// Arguments of `budge-sim study`.
#[derive(Clone, Debug, clap::Args)]
pub struct StudyArgs {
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
    #[arg(long, default_value_t = super::dataset::DEFAULT_THRESHOLD, value_parser = threshold)]
    pub threshold: f64,
    /// A heap is recorded after this many failed grasps in a row, 1..=100.
    #[arg(long, default_value_t = DEFAULT_MAX_FAILURES as u64,
          value_parser = clap::value_parser!(u64).range(1..=100))]
    pub max_failures: u64,
    /// Output folder: records.csv, report.json, report.md, fig2.png, fig3.png, dataset/.
    #[arg(long, default_value = "study")]
    pub out: PathBuf,
    /// Folder of meshes (default: the bundled assets).
    #[arg(long)]
    pub assets: Option<PathBuf>,
}

/// Everything a study needs besides the mesh library.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyConfig {
    /// Seed, heap count and the other arguments, as reported.
    pub settings: StudySettings,
    /// Algorithm 1's parameters.
    pub dataset: DatasetParams,
    /// The rollout's parameters.
    pub rollout: RolloutParams,
}

impl StudyConfig {
    /// The configuration of `budge-sim study` with these arguments (default oracle and physics).
    pub fn from_args(args: &StudyArgs) -> Result<Self, SimError> {
        let heaps = usize::try_from(args.heaps)
            .map_err(|e| SimError::InvalidParameter(format!("--heaps: {e}")))?;
        let max_failures = usize::try_from(args.max_failures)
            .map_err(|e| SimError::InvalidParameter(format!("--max-failures: {e}")))?;
        let dataset = DatasetParams {
            heap: HeapParams {
                objects: match args.objects {
                    ObjectChoice::Procedural => ObjectSet::Procedural,
                    ObjectChoice::Library => ObjectSet::Library,
                },
                ..HeapParams::default()
            },
            threshold: args.threshold,
            max_failures,
            ..DatasetParams::default()
        };
        let rollout = RolloutParams {
            grasp: dataset.grasp,
            perception: args.perception,
            ..RolloutParams::default()
        };
        let config = Self {
            settings: StudySettings {
                seed: args.seed,
                heaps,
                objects: args.objects.name().into(),
                perception: args.perception,
                threshold: args.threshold,
                max_failures,
            },
            dataset,
            rollout,
        };
        config.check()?;
        Ok(config)
    }

    /// Checks the parameters (at least one heap; threshold and failures via the dataset).
    pub fn check(&self) -> Result<(), SimError> {
        if self.settings.heaps == 0 {
            return Err(SimError::InvalidParameter(
                "a study needs at least one heap".into(),
            ));
        }
        self.dataset.check()
    }
}

/// A finished study: Algorithm 1 runs and rollout records in heap order, and the analysis.
#[derive(Clone, Debug)]
pub struct StudyResult {
    /// One per heap sampled.
    pub runs: Vec<HeapRun>,
    /// One per recorded heap and policy.
    pub records: Vec<PolicyRecord>,
    /// Counts and statistics.
    pub report: StudyReport,
}

/// Runs the study: heaps in parallel (rayon), results collected in heap order, so the result
/// does not depend on the thread count. `progress` is called once per heap as it finishes
/// (in any order) with a one-line summary.
pub fn run(
    lib: &Library,
    config: &StudyConfig,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<StudyResult, SimError> {
    config.check()?;
    let per_heap: Vec<(HeapRun, Vec<PolicyRecord>)> = (0..config.settings.heaps)
        .into_par_iter()
        .map(|i| {
            let seed = heap_seed(config.settings.seed, i);
            let heap_run = generate(lib, &config.dataset, i, seed)?;
            let records = match &heap_run.outcome {
                Outcome::Recorded { entry, shapes } => rollout(entry, shapes, &config.rollout)?,
                Outcome::Cleared => Vec::new(),
            };
            progress(&heap_line(&heap_run, &records));
            Ok((heap_run, records))
        })
        .collect::<Result<_, SimError>>()?;
    let (runs, records): (Vec<HeapRun>, Vec<Vec<PolicyRecord>>) = per_heap.into_iter().unzip();
    let records: Vec<PolicyRecord> = records.into_iter().flatten().collect();
    let report = analyse(config.settings.clone(), &runs, &records);
    Ok(StudyResult {
        runs,
        records,
        report,
    })
}

/// One line per heap: what Algorithm 1 did, and each policy's ΔQ*_o.
pub fn heap_line(run: &HeapRun, records: &[PolicyRecord]) -> String {
    let ok = run.attempts.iter().filter(|a| a.succeeded).count();
    let q0 = run
        .initial_quality
        .map_or("-".to_string(), |q| format!("{:.2}", q.overall));
    let mut line = format!(
        "heap {} (seed {}): {} objects, friction {:.3}, Q*_o {q0} at drop; {} grasps ({ok} ok); ",
        run.heap_index,
        run.seed,
        run.dropped - run.lost_in_drop,
        run.friction,
        run.attempts.len(),
    );
    match run.entry() {
        None => line.push_str("cleared"),
        Some(e) => {
            line.push_str(&format!(
                "recorded ({}) with {} objects, Q*_o {:.2}; ΔQ*_o",
                e.reason.name(),
                e.objects,
                e.quality.overall
            ));
            for r in records {
                if r.pushed {
                    line.push_str(&format!(" {} {:+.2}", r.policy, r.gain.overall));
                } else {
                    line.push_str(&format!(" {} no-push", r.policy));
                }
            }
        }
    }
    line
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> SimError + '_ {
    move |source| SimError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `records.csv`, `report.json`, `report.md`, `fig2.png`, `fig3.png` and
/// `dataset/heap-SEED.json` + `dataset/heap-SEED.entry.json` into `dir`; returns the charts
/// skipped because their statistics are missing.
pub fn write_outputs(result: &StudyResult, dir: &Path) -> Result<Vec<String>, SimError> {
    let dataset = dir.join("dataset");
    std::fs::create_dir_all(&dataset).map_err(io_err(&dataset))?;
    for entry in result.runs.iter().filter_map(HeapRun::entry) {
        entry.save(&dataset)?;
    }
    let csv = dir.join("records.csv");
    std::fs::write(&csv, records_csv(&result.records)).map_err(io_err(&csv))?;
    let json = dir.join("report.json");
    let text = serde_json::to_string_pretty(&result.report)
        .map_err(|e| SimError::Internal(format!("report to JSON: {e}")))?;
    std::fs::write(&json, text).map_err(io_err(&json))?;
    let md = dir.join("report.md");
    std::fs::write(&md, report_markdown(&result.report)).map_err(io_err(&md))?;
    write_figures(&result.report, dir)
}

/// `budge-sim study`: runs the study and writes its outputs, printing one line per heap (in
/// heap order; progress goes to stderr as heaps finish) and the final counts.
pub fn run_study(args: &StudyArgs, out: &mut dyn Write) -> Result<(), SimError> {
    let config = StudyConfig::from_args(args)?;
    let lib = match args.assets.as_deref() {
        Some(p) => Library::open(p)?,
        None => Library::bundled()?,
    };
    let started = Instant::now();
    let done = core::sync::atomic::AtomicUsize::new(0);
    let total = config.settings.heaps;
    let progress = |line: &str| {
        let n = done.fetch_add(1, core::sync::atomic::Ordering::Relaxed) + 1;
        eprintln!("[{n}/{total}] {line}");
    };
    let result = run(&lib, &config, &progress)?;
    let skipped = write_outputs(&result, &args.out)?;
    let err = io_err(&args.out);
    for r in &result.runs {
        let mine: Vec<PolicyRecord> = result
            .records
            .iter()
            .filter(|x| x.heap_index == r.heap_index)
            .cloned()
            .collect();
        writeln!(out, "{}", heap_line(r, &mine)).map_err(&err)?;
    }
    let c = &result.report.counts;
    writeln!(
        out,
        "{} heaps sampled: {} cleared, {} recorded ({} low quality, {} consecutive failures), \
         {} improvable, {} rejected; no push per policy: {}; escaped objects: {}",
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
        c.policies.iter().map(|p| p.escaped).sum::<usize>()
    )
    .map_err(&err)?;
    for s in skipped {
        writeln!(
            out,
            "{s} not drawn: too few improvable heaps for its statistics"
        )
        .map_err(&err)?;
    }
    writeln!(
        out,
        "wrote {} in {:.1} s",
        args.out.display(),
        started.elapsed().as_secs_f64()
    )
    .map_err(&err)?;
    Ok(())
}
