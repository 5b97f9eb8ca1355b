//! `budge-sim push`: every selected policy's push from the identical saved heap.

use std::io::Write;
use std::path::PathBuf;

use super::args::SavedHeap;
use super::io_err;
use crate::episode::{policies, run_policies, PolicyResult};
use crate::error::SimError;
use crate::heap::build_shapes;
use crate::picture::{render_policy_grid, Arrow};
use crate::push::PushParams;

/// Arguments of `budge-sim push`.
#[derive(Clone, Debug, clap::Args)]
pub struct PushArgs {
    /// The heap to push from (every policy starts from this identical state) and its meshes.
    #[command(flatten)]
    pub heap: SavedHeap,
    /// Policy name (quasi_random, boundary_shear, free_space, max_clearance,
    /// cluster_diffusion) or `all`.
    #[arg(long, default_value = "all")]
    pub policy: String,
    /// Folder for the results: POLICY.heap.json, POLICY.push.json, and pushes.png
    /// (default: HEAP without extension, plus `.push`).
    #[arg(long)]
    pub out_dir: Option<PathBuf>,
    /// Seed of the quasi-random policy (default: the heap's seed).
    #[arg(long)]
    pub seed: Option<u64>,
}

/// `budge-sim push`: every selected policy's push from the identical saved state.
pub fn run_push(args: &PushArgs, out: &mut dyn Write) -> Result<(), SimError> {
    let (state, lib) = args.heap.load()?;
    let selected = policies(&args.policy)?;
    let dir = args.out_dir.clone().unwrap_or_else(|| {
        let mut d = args.heap.heap.clone();
        d.set_extension("push");
        d
    });
    std::fs::create_dir_all(&dir).map_err(io_err(&dir))?;
    let seed = args.seed.unwrap_or(state.seed);
    // Built once, shared by every policy's run.
    let shapes = build_shapes(&lib, &state)?;
    let results = run_policies(
        &state,
        &shapes,
        &selected,
        seed,
        &budge::Config::default(),
        &PushParams::default(),
    )?;
    let mut panels = Vec::new();
    for (policy, result) in results {
        let name = policy.name();
        match result {
            PolicyResult::Pushed(run) => {
                run.outcome
                    .state
                    .save(&dir.join(format!("{name}.heap.json")))?;
                run.push.save(&dir.join(format!("{name}.push.json")))?;
                let moved = run
                    .outcome
                    .displacement
                    .iter()
                    .map(|(_, d)| *d)
                    .fold(0.0f32, f32::max);
                writeln!(
                    out,
                    "{name}: object {} pushed {:.1} cm{}; largest move {:.1} cm; {}{}",
                    run.push.target_id,
                    100.0 * run.push.length(),
                    run.outcome.stalled_at.map_or(String::new(), |p| format!(
                        " (STALLED at the force limit after {:.1} cm)",
                        100.0 * (p[0] - run.push.start[0]).hypot(p[1] - run.push.start[1])
                    )),
                    100.0 * moved,
                    run.outcome.report,
                    if run.outcome.pusher_crossed_wall {
                        "; WARNING: the pusher's path crossed a wall"
                    } else {
                        ""
                    }
                )
                .map_err(io_err(&dir))?;
                let arrow = Arrow {
                    start: run.push.start,
                    end: run.push.end,
                };
                panels.push((name.to_owned(), Some(arrow), Some(run.outcome.state)));
            }
            PolicyResult::NoPush(msg) => {
                writeln!(out, "{name}: no push ({msg})").map_err(io_err(&dir))?;
                panels.push((name.to_owned(), None, None));
            }
        }
    }
    let png = dir.join("pushes.png");
    render_policy_grid(&lib, &state, &panels, &png)?;
    writeln!(out, "wrote {} and {}", dir.display(), png.display()).map_err(io_err(&dir))?;
    Ok(())
}
