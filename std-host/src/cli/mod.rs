//! The `budge` command line, as a library so tests run exactly what the binary runs: the
//! arguments ([`args`]), and one file per subcommand that turns them into library calls and
//! prints the result.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};

use crate::io::bag::BagError;
use crate::io::config::ConfigError;
use crate::io::FileError;
use crate::overlay::OverlayError;
use crate::pipeline::SegmentError;
use crate::scan_source::SourceError;
use crate::scene_file::SceneFileError;

mod args;
mod bag_info;
mod plan;
mod scan;
mod segment;

pub use args::{BagInfoArgs, PlanArgs, ScanArgs, SegmentArgs};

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
    /// Plan pushes for a scene file or a scan and print them.
    Plan(PlanArgs),
    /// Segment a scan into clusters and write them as a scene JSON file.
    Segment(SegmentArgs),
    /// List the topics of a ROS 2 bag (.mcap file or rosbag2 folder): point cloud sizes,
    /// frames and fields, message counts.
    BagInfo(BagInfoArgs),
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
    /// A scan is unreadable or malformed.
    #[error(transparent)]
    Scan(#[from] FileError),
    /// A ROS 2 bag is unreadable or lacks what was asked.
    #[error(transparent)]
    Bag(#[from] BagError),
    /// A bin, extrinsics or intrinsics file is refused.
    #[error(transparent)]
    ConfigFile(#[from] ConfigError),
    /// Segmentation found nothing usable.
    #[error("{}: {source}", path.display())]
    Segment {
        /// The scan.
        path: PathBuf,
        /// What went wrong.
        source: SegmentError,
    },
    /// The picture could not be written.
    #[error(transparent)]
    Overlay(#[from] OverlayError),
    /// Arguments that do not go together.
    #[error("{0}")]
    Usage(String),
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

impl From<SourceError> for CliError {
    fn from(e: SourceError) -> Self {
        match e {
            SourceError::Scan(e) => Self::Scan(e),
            SourceError::Bag(e) => Self::Bag(e),
            SourceError::Config(e) => Self::ConfigFile(e),
        }
    }
}

/// Runs a parsed command line, printing results to `out` and warnings to `err`.
pub fn run(cli: Cli, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), CliError> {
    match cli.command {
        Command::Plan(args) => match &args.scene {
            Some(scene) => plan::run_plan_scene(scene, &args, out),
            None => plan::run_plan_cloud(&args, out, err),
        },
        Command::Segment(args) => segment::run_segment(&args, out, err),
        Command::BagInfo(args) => bag_info::run_bag_info(&args, out),
    }
}

fn write_json(out: &mut dyn Write, value: &impl serde::Serialize) -> Result<(), CliError> {
    serde_json::to_writer_pretty(&mut *out, value).map_err(std::io::Error::from)?;
    writeln!(out)?;
    Ok(())
}
