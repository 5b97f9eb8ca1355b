//! `budge-sim validate` and `budge-sim validate analyse`: parse the arguments and hand them to
//! the validation run ([`crate::validate`]).

use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::time::Instant;

use super::args::{accepted_meshes, count, report_done, AnalyseFolders, JournalArgs};
use crate::error::{io_err, SimError};
use crate::heap::{HeapParams, ObjectSet};
use crate::journal::{merge, publish, Shard};
use crate::objects::Library;
use crate::study::rollout::Perception;
use crate::validate::report::{analyse, render_worst, report_markdown, ValidateReport};
use crate::validate::run::{run, HeapChecks, MeshSplit, ValidateConfig, ValidateSettings};

/// Arguments of `budge-sim validate`.
#[derive(Clone, Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct ValidateArgs {
    /// `analyse`: rebuild the report from journals alone.
    #[command(subcommand)]
    pub action: Option<ValidateAction>,
    /// Heaps to sample, 1..=100000.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub heaps: u64,
    /// Run seed: heap i is sampled from a seed derived from (seed, i), as in the study.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// What the planner sees: ground-truth clusters, or the host's segmentation of a scan.
    #[arg(long, value_enum, default_value_t = Perception::Truth)]
    pub perception: Perception,
    /// Which meshes heaps are drawn from: all, the seen 7 of every 8 (sorted names), or the
    /// held-out 1 of every 8.
    #[arg(long, value_enum, default_value_t = MeshSplit::All)]
    pub meshes: MeshSplit,
    /// Folder of OBJ meshes (default: the bundled assets); a mesh the loader refuses is named
    /// in a warning and skipped.
    #[arg(long)]
    pub assets: Option<PathBuf>,
    /// `--shard` and `--resume`.
    #[command(flatten)]
    pub journal: JournalArgs,
    /// Output folder: journal.jsonl, broken/ (each broken push's heap and push file),
    /// report.json, report.md, worst/ (pictures).
    #[arg(long, default_value = "validate")]
    pub out: PathBuf,
}

/// Subcommands of `budge-sim validate`.
#[derive(Clone, Debug, clap::Subcommand)]
pub enum ValidateAction {
    /// Rebuild report.json, report.md and worst/ from the journals of one run folder, or of
    /// every shard folder of one run (each exactly once).
    Analyse(ValidateAnalyseArgs),
}

/// Arguments of `budge-sim validate analyse`.
#[derive(Clone, Debug, clap::Args)]
pub struct ValidateAnalyseArgs {
    /// The run folders (each also with its broken/) and the output folder.
    #[command(flatten)]
    pub folders: AnalyseFolders,
    /// Folder of OBJ meshes the heaps were made from (default: the folder each heap records).
    #[arg(long)]
    pub assets: Option<PathBuf>,
    /// Report the heaps one unfinished run folder has journaled so far (the report says how
    /// many of how many), instead of refusing it.
    #[arg(long)]
    pub unfinished: bool,
}

/// The library and run configuration of these arguments (default planner and physics).
pub fn config_from_args(args: &ValidateArgs) -> Result<(Library, ValidateConfig), SimError> {
    let heaps = count(args.heaps, "heaps")?;
    let lib = super::library(args.assets.as_deref())?;
    let good = accepted_meshes(&lib);
    let names = args.meshes.select(&good);
    if names.is_empty() {
        return Err(SimError::InvalidParameter(format!(
            "--meshes {}: no usable mesh in {}",
            args.meshes.name(),
            args.assets
                .as_ref()
                .map_or("the bundled assets".into(), |p| p.display().to_string())
        )));
    }
    let folder = args.assets.as_ref().map_or("bundled meshes".into(), |p| {
        format!("meshes in {}", p.display())
    });
    let objects = format!(
        "{folder}, {} split ({} meshes)",
        args.meshes.name(),
        names.len()
    );
    let config = ValidateConfig {
        settings: ValidateSettings {
            seed: args.seed,
            heaps,
            perception: args.perception,
            objects,
        },
        heap: HeapParams {
            objects: ObjectSet::Named(names),
            ..HeapParams::default()
        },
        planner: budge::Config::default(),
        promised: budge::Config::default(),
        push: crate::push::PushParams::default(),
    };
    Ok((lib, config))
}

/// One line per heap: objects, clusters, and each policy's broken promises.
pub fn heap_line(l: &HeapChecks) -> String {
    let mut s = format!(
        "heap {} (seed {}): {} objects{}, {} clusters;",
        l.heap_index,
        l.seed,
        l.objects,
        if l.settled { "" } else { " (not settled)" },
        l.clusters
    );
    for c in &l.pushes {
        match &c.verdicts {
            None => s.push_str(&format!(" {} no-push", c.policy)),
            Some(v) if v.all_held() => s.push_str(&format!(" {} ok", c.policy)),
            Some(v) => {
                let names: Vec<&str> = v.broken().iter().map(|p| p.name()).collect();
                s.push_str(&format!(" {} BROKE {}", c.policy, names.join("+")));
            }
        }
    }
    s
}

/// Writes report.json and report.md into `dir` and renders the worst cases; prints the table.
fn finish(
    report: &ValidateReport,
    dirs: &[PathBuf],
    assets: Option<&std::path::Path>,
    dir: &std::path::Path,
    out: &mut dyn Write,
) -> Result<(), SimError> {
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let text = serde_json::to_string_pretty(report)
        .map_err(|e| SimError::Internal(format!("report to JSON: {e}")))?;
    publish(&dir.join("report.json"), text.as_bytes())?;
    let md = report_markdown(report);
    publish(&dir.join("report.md"), md.as_bytes())?;
    render_worst(report, dirs, assets, dir)?;
    write!(out, "{md}").map_err(io_err(dir))
}

/// `budge-sim validate`: runs the heaps (or a shard of them) with a journal, then writes the
/// report. `budge-sim validate analyse` rebuilds it from journals.
pub fn run_validate(args: &ValidateArgs, out: &mut dyn Write) -> Result<(), SimError> {
    if let Some(ValidateAction::Analyse(a)) = &args.action {
        return run_analyse(a, out);
    }
    let (lib, config) = config_from_args(args)?;
    let shard = args.journal.shard();
    let started = Instant::now();
    let tty = std::io::stderr().is_terminal();
    let done = core::sync::atomic::AtomicUsize::new(0);
    let total = shard.units(config.settings.heaps);
    let lines = run(&lib, &config, shard, &args.out, args.journal.resume, &|l| {
        let n = done.fetch_add(1, core::sync::atomic::Ordering::Relaxed) + 1;
        if tty {
            eprint!("\r[{n}/{total}] heaps checked");
        } else {
            eprintln!("[{n}/{total}] {}", heap_line(l));
        }
    })?;
    if tty {
        eprintln!();
    }
    if shard == Shard::WHOLE {
        let report = analyse(config.settings.clone(), &lines);
        finish(
            &report,
            core::slice::from_ref(&args.out),
            args.assets.as_deref(),
            &args.out,
            out,
        )?;
    }
    report_done(out, "validate", shard, lines.len(), &args.out, started)
}

/// `budge-sim validate analyse DIR... [--out OUT]`.
pub fn run_analyse(args: &ValidateAnalyseArgs, out: &mut dyn Write) -> Result<(), SimError> {
    let target = args.folders.target()?;
    let dirs = &args.folders.dirs;
    let (settings, lines) = if args.unfinished {
        let [dir] = dirs.as_slice() else {
            return Err(SimError::InvalidParameter(
                "--unfinished reports one run folder".into(),
            ));
        };
        let c = crate::journal::read::<ValidateSettings, HeapChecks>(
            &dir.join(crate::journal::JOURNAL_FILE),
        )?;
        (c.header.settings, c.lines.read_all()?)
    } else {
        let (header, lines) = merge::<ValidateSettings, HeapChecks>(dirs)?;
        (header.settings, lines.read_all()?)
    };
    let report = analyse(settings, &lines);
    finish(&report, dirs, args.assets.as_deref(), &target, out)
}
