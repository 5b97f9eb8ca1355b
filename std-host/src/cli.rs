//! The `budge` command line, as a library so tests run exactly what the binary runs.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::{Args, Parser, Subcommand};

use crate::plan::{plan_scene, PlanOutput, PolicyChoice};
use crate::scene_file::{SceneFile, SceneFileError};

/// Push planning for robot bin picking (Danielczuk et al., linear push policies).
#[derive(Debug, Parser)]
#[command(name = "budge", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Plan pushes for a scene file and print them as JSON.
    Plan(PlanArgs),
}

/// Arguments of `budge plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// Scene JSON (bin, optional pusher, clusters; bin frame, metres).
    #[arg(long, value_name = "SCENE.json")]
    pub scene: PathBuf,
    /// A policy name or `all`.
    #[arg(long, default_value = "all", value_parser = PolicyChoice::parse)]
    pub policy: PolicyChoice,
    /// Seed of the quasi-random policy; same seed, same push.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// Why a command failed: one sentence, naming the file where there is one.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CliError {
    /// A scene file is unreadable or invalid.
    #[error("{}: {source}", path.display())]
    Scene {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        source: SceneFileError,
    },
    /// The planner's configuration is refused by the core.
    #[error("planner configuration refused: {0}")]
    Config(budge::ConfigError),
    /// Writing the result failed.
    #[error("cannot write the output: {0}")]
    Output(#[from] std::io::Error),
}

fn scene_err(path: &Path) -> impl FnOnce(SceneFileError) -> CliError + '_ {
    move |source| CliError::Scene {
        path: path.to_path_buf(),
        source,
    }
}

/// Runs a parsed command line, printing results to `out`.
pub fn run(cli: Cli, out: &mut dyn Write) -> Result<(), CliError> {
    match cli.command {
        Command::Plan(args) => run_plan(&args, out),
    }
}

fn run_plan(args: &PlanArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let file = SceneFile::read(&args.scene).map_err(scene_err(&args.scene))?;
    let scene = file.to_scene().map_err(scene_err(&args.scene))?;
    let planner = budge::Planner::new(budge::Config::default()).map_err(CliError::Config)?;
    let output = PlanOutput {
        pushes: plan_scene(&planner, &scene, args.policy, args.seed),
    };
    write_json(out, &output)
}

fn write_json(out: &mut dyn Write, value: &impl serde::Serialize) -> Result<(), CliError> {
    serde_json::to_writer_pretty(&mut *out, value).map_err(std::io::Error::from)?;
    writeln!(out)?;
    Ok(())
}
