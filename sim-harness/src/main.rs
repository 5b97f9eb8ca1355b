//! The `budge-sim` binary: parses arguments and hands each subcommand to its library function
//! in [`budge_sim::cli`].

use std::process::ExitCode;

use budge_sim::cli;
use clap::{Parser, Subcommand};

/// Simulated heaps in a bin for the budge push planner (rapier3d).
#[derive(Debug, Parser)]
#[command(name = "budge-sim", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Sample, drop and settle one heap; write it as a heap file.
    Heap(cli::HeapArgs),
    /// Plan each policy's push on a saved heap, execute it from the identical state, write the
    /// resulting states.
    Push(cli::PushArgs),
    /// Render a heap with the overhead depth camera; write a PhoXi-style PLY or a depth TIFF.
    Scan(cli::ScanArgs),
    /// Draw a heap (top and side views), a push arrow and the state after it.
    Render(cli::RenderArgs),
    /// Score a heap with the robust grasp-quality oracle: per object the grasps sampled and
    /// kept and the best parallel-jaw, suction and overall quality; then Q*_j, Q*_s, Q*_o.
    Quality(budge_sim::cli::quality::QualityArgs),
    /// The paper's §VI study: Algorithm 1 on N heaps, every policy rolled out on each
    /// recorded heap, improvable heaps, statistics, records.csv, report.json/.md, Fig. 2 and 3.
    Study(budge_sim::cli::study::StudyArgs),
    /// Closed-loop bin clearing: whole episodes from freshly dropped heaps, grasp-only
    /// against grasp-or-push under the threshold or Ψ rule, paired by heap; episodes.csv,
    /// report.json/.md and two charts.
    Episodes(budge_sim::cli::episodes::EpisodesArgs),
    /// Check the planner's promises in physics: sample heaps, plan every policy, execute each
    /// push and classify it against each promise of the clearance checker; rates per policy
    /// and promise, the worst cases drawn.
    Validate(budge_sim::cli::validate::ValidateArgs),
}

fn main() -> ExitCode {
    let args = Cli::parse();
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    let result = match &args.command {
        Command::Heap(a) => cli::run_heap(a, &mut out),
        Command::Push(a) => cli::run_push(a, &mut out),
        Command::Scan(a) => cli::run_scan(a, &mut out),
        Command::Render(a) => cli::run_render(a, &mut out),
        Command::Quality(a) => budge_sim::cli::quality::run_quality(a, &mut out),
        Command::Study(a) => budge_sim::cli::study::run_study(a, &mut out),
        Command::Episodes(a) => budge_sim::cli::episodes::run_episodes(a, &mut out),
        Command::Validate(a) => budge_sim::cli::validate::run_validate(a, &mut out),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // Bad arguments are usage errors, like clap's (exit code 2); every other failure is 1.
        Err(e @ budge_sim::SimError::InvalidParameter(_)) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
