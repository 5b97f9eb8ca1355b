//! `budge-sim episodes` and `budge-sim episodes analyse`: parse the arguments and hand them to
//! the episodes driver ([`crate::episodes`]).

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use super::args::{
    assets_object_set, count, probability, report_done, AnalyseFolders, JournalArgs, ObjectChoice,
};
use crate::episodes::{
    merge, run, write_outputs, Arm, EpisodeConfig, EpisodeSettings, Rule, DEFAULT_ACTION_SECONDS,
    DEFAULT_MAX_FAILURES, DEFAULT_THRESHOLD,
};
use crate::error::{io_err, SimError};
use crate::heap::HeapParams;
use crate::journal::Shard;
use crate::study::rollout::Perception;

fn seconds(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .parse()
        .map_err(|e| format!("`{s}` is not a number: {e}"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("{v} is not a positive number of seconds"))
    }
}

/// Arguments of `budge-sim episodes`.
#[derive(Clone, Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct EpisodesArgs {
    /// `analyse`: rebuild the outputs from journals alone.
    #[command(subcommand)]
    pub action: Option<EpisodesAction>,
    /// Starting heaps, each run under every arm, 1..=100000.
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub heaps: u64,
    /// Run seed: heap i is sampled from a seed derived from (seed, i), as in the study.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Push policy of the grasp-or-push arms: `none` (grasp-only alone), a policy name, or
    /// `all`. Grasp-only always runs, as the arm the others are paired against.
    #[arg(long, default_value = "all")]
    pub policy: String,
    /// Decision rule of the push arms: threshold, psi (simulated lookahead: an oracle upper
    /// bound) or psi-core (the core's Ψ, predicted without simulation).
    #[arg(long, default_value = "threshold", value_parser = Rule::parse)]
    pub rule: Rule,
    /// τ of the threshold rule: push when Q*_o <= τ, in 0..=1.
    #[arg(long, default_value_t = DEFAULT_THRESHOLD, value_parser = probability)]
    pub threshold: f64,
    /// Most actions per episode (default: 3 × the objects in the bin at the start).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    pub max_actions: Option<u64>,
    /// An episode ends after this many failed actions in a row, 1..=100.
    #[arg(long, default_value_t = DEFAULT_MAX_FAILURES as u64,
          value_parser = clap::value_parser!(u64).range(1..=100))]
    pub max_failures: u64,
    /// Objects of the heaps.
    #[arg(long, value_enum, default_value_t = ObjectChoice::Library)]
    pub objects: ObjectChoice,
    /// Objects dropped per heap, 1..=30 (default: drawn from 3..=10).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=30))]
    pub count: Option<u64>,
    /// What the push planner sees.
    #[arg(long, value_enum, default_value_t = Perception::Truth)]
    pub perception: Perception,
    /// Seconds per grasp for picks per hour (default 12 s: Dex-Net 4.0's reported 300+ mean
    /// picks per hour).
    #[arg(long, default_value_t = DEFAULT_ACTION_SECONDS, value_parser = seconds)]
    pub grasp_seconds: f64,
    /// Seconds per push (default: as a grasp, the paper's constant action time of Eq. 1).
    #[arg(long, default_value_t = DEFAULT_ACTION_SECONDS, value_parser = seconds)]
    pub push_seconds: f64,
    /// Folder of OBJ meshes (default: the bundled assets); refused meshes are skipped.
    #[arg(long)]
    pub assets: Option<PathBuf>,
    /// `--shard` and `--resume`.
    #[command(flatten)]
    pub journal: JournalArgs,
    /// Output folder: journal.jsonl, episodes.csv, report.json, report.md and two charts.
    #[arg(long, default_value = "episodes")]
    pub out: PathBuf,
}

/// Subcommands of `budge-sim episodes`.
#[derive(Clone, Debug, clap::Subcommand)]
pub enum EpisodesAction {
    /// Rebuild the outputs from the journals of one run folder, or of every shard of one.
    Analyse(AnalyseArgs),
}

/// Arguments of `budge-sim episodes analyse`.
#[derive(Clone, Debug, clap::Args)]
pub struct AnalyseArgs {
    /// The run folders and the output folder.
    #[command(flatten)]
    pub folders: AnalyseFolders,
    /// Analyse the heaps one unfinished run folder has journaled so far (the report says how
    /// many of how many); a run still going on keeps appending.
    #[arg(long)]
    pub partial: bool,
}

/// The run's settings and configuration from the arguments (the mesh folder, if any, named).
pub fn config_from_args(args: &EpisodesArgs) -> Result<EpisodeConfig, SimError> {
    let mut arms = vec![Arm::grasp_only()];
    if args.policy != "none" {
        for p in crate::episode::policies(&args.policy)? {
            arms.push(Arm {
                rule: args.rule,
                policy: Some(p.name().into()),
            });
        }
    }
    let settings = EpisodeSettings {
        seed: args.seed,
        heaps: count(args.heaps, "heaps")?,
        objects: match (&args.assets, args.objects) {
            (Some(dir), ObjectChoice::Library) => format!("meshes in {}", dir.display()),
            (_, ObjectChoice::Library) => "library".into(),
            (_, ObjectChoice::Procedural) => "procedural".into(),
        },
        count: args.count.map(|c| count(c, "count")).transpose()?,
        arms,
        threshold: args.threshold,
        max_actions: args
            .max_actions
            .map(|a| count(a, "max-actions"))
            .transpose()?,
        max_failures: count(args.max_failures, "max-failures")?,
        perception: args.perception,
        grasp_seconds: args.grasp_seconds,
        push_seconds: args.push_seconds,
    };
    let heap = HeapParams {
        objects: args.objects.object_set(),
        ..HeapParams::default()
    };
    let config = EpisodeConfig::new(settings, heap, args.journal.shard());
    config.check()?;
    Ok(config)
}

/// `budge-sim episodes`: runs the episodes (or a shard) with the journal and writes the
/// outputs; `budge-sim episodes analyse` rebuilds them from journals.
pub fn run_episodes(args: &EpisodesArgs, out: &mut dyn Write) -> Result<(), SimError> {
    if let Some(EpisodesAction::Analyse(a)) = &args.action {
        return run_analyse(a, out);
    }
    let mut config = config_from_args(args)?;
    let lib = super::library(args.assets.as_deref())?;
    if let (Some(dir), ObjectChoice::Library) = (&args.assets, args.objects) {
        config.heap.objects = assets_object_set(&lib, dir)?;
    }
    let started = Instant::now();
    let total = config.shard.units(config.settings.heaps);
    let done = core::sync::atomic::AtomicUsize::new(0);
    let heaps = run(&lib, &config, &args.out, args.journal.resume, &|h| {
        let n = done.fetch_add(1, core::sync::atomic::Ordering::Relaxed) + 1;
        let picks: Vec<String> = h
            .episodes
            .iter()
            .map(|e| format!("{} {}/{}", e.arm.label(), e.picks(), e.objects))
            .collect();
        eprintln!(
            "[{n}/{total}] heap {} (seed {}): picked {}",
            h.heap_index,
            h.heap_seed,
            picks.join(", ")
        );
    })?;
    if config.shard == Shard::WHOLE {
        finish(&config.settings, &heaps, &args.out, out)?;
    }
    report_done(
        out,
        "episodes",
        config.shard,
        heaps.len(),
        &args.out,
        started,
    )
}

fn finish(
    settings: &EpisodeSettings,
    heaps: &[crate::episodes::HeapEpisodes],
    dir: &std::path::Path,
    out: &mut dyn Write,
) -> Result<(), SimError> {
    let report = write_outputs(settings, heaps, dir)?;
    let err = io_err(dir);
    for a in &report.arms {
        writeln!(
            out,
            "{}: {} episodes, {:.2} picks, {:.0} % cleared, {:.1} picks/hour, {:.2} pushes",
            a.arm,
            a.episodes,
            a.picks.mean,
            100.0 * a.cleared.mean,
            a.picks_per_hour.mean,
            a.pushes.mean
        )
        .map_err(&err)?;
    }
    Ok(())
}

/// `budge-sim episodes analyse DIR... [--out OUT]`.
pub fn run_analyse(args: &AnalyseArgs, out: &mut dyn Write) -> Result<(), SimError> {
    let target = args.folders.target()?;
    let (settings, heaps) = if args.partial {
        let [dir] = args.folders.dirs.as_slice() else {
            return Err(SimError::InvalidParameter(
                "--partial analyses one run folder".into(),
            ));
        };
        let contents = crate::journal::read::<EpisodeSettings, crate::episodes::HeapEpisodes>(
            &dir.join(crate::journal::JOURNAL_FILE),
        )?;
        let mut heaps = contents.lines.read_all()?;
        heaps.sort_by_key(|h| h.heap_index);
        (contents.header.settings, heaps)
    } else {
        merge(&args.folders.dirs)?
    };
    finish(&settings, &heaps, &target, out)?;
    writeln!(out, "wrote {}", target.display()).map_err(io_err(&target))
}
