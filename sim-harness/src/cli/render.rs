//! `budge-sim render`: draw a heap, a push and the state after it, optionally with grasps.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::args::SavedHeap;
use super::io_err;
use crate::episode::PushFile;
use crate::error::SimError;
use crate::objects::Library;
use crate::picture::{grasp_marks, render_pair, render_state, Arrow, GraspMarks};
use crate::state::HeapState;

/// Arguments of `budge-sim render`.
#[derive(Clone, Debug, clap::Args)]
pub struct RenderArgs {
    /// The heap to draw (the "before" state when `--after` is given) and its meshes.
    #[command(flatten)]
    pub heap: SavedHeap,
    /// A push file (from `budge-sim push`) drawn as an arrow, tail at start, head at end.
    #[arg(long)]
    pub push: Option<PathBuf>,
    /// The state after the push, drawn beside the first.
    #[arg(long)]
    pub after: Option<PathBuf>,
    /// PNG to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Also draw the grasp oracle's best grasps (each object's thin, the heap's best
    /// parallel-jaw and suction grasps thick, qualities in the legend).
    #[arg(long)]
    pub grasps: bool,
    /// Seed of the grasp oracle with `--grasps` (default: each heap's seed).
    #[arg(long)]
    pub grasp_seed: Option<u64>,
}

/// `budge-sim render`: top and side views, with an optional push arrow and after-state.
pub fn run_render(args: &RenderArgs, out: &mut dyn Write) -> Result<(), SimError> {
    let (state, lib) = args.heap.load()?;
    let arrow = match &args.push {
        Some(p) => {
            let f = PushFile::load(p)?;
            Some(Arrow {
                start: f.start,
                end: f.end,
            })
        }
        None => None,
    };
    let mut marks = |s: &HeapState, path: &Path| -> Result<Option<GraspMarks>, SimError> {
        if !args.grasps {
            return Ok(None);
        }
        let m = grasp_marks(&lib, s, args.grasp_seed.unwrap_or(s.seed), path)?;
        let on = |q: Option<(f64, u32)>| {
            q.map_or("none".to_string(), |(q, id)| {
                format!("{q:.2} on object {id}")
            })
        };
        writeln!(
            out,
            "{}: best parallel-jaw {}, best suction {}",
            path.display(),
            on(m.best_jaw.map(|j| (j.quality, j.object_id))),
            on(m.best_suction.map(|c| (c.quality, c.object_id)))
        )
        .map_err(io_err(path))?;
        Ok(Some(m))
    };
    match &args.after {
        Some(a) => {
            let after = HeapState::load(a)?;
            // The same meshes as the first state: checked against the after-state's record too.
            Library::for_state(Some(lib.root()), &after)?;
            let m0 = marks(&state, &args.heap.heap)?;
            let m1 = marks(&after, a)?;
            render_pair(
                &lib,
                &state,
                arrow,
                &after,
                [m0.as_ref(), m1.as_ref()],
                &args.out,
            )?;
        }
        None => {
            let m = marks(&state, &args.heap.heap)?;
            render_state(&lib, &state, arrow, m.as_ref(), &args.out)?;
        }
    }
    writeln!(out, "wrote {}", args.out.display()).map_err(io_err(&args.out))?;
    Ok(())
}
