//! `budge-sim scan`: render a heap with a sampled camera; write the scan files.

use std::io::Write;
use std::path::PathBuf;

use super::args::SavedHeap;
use super::io_err;
use crate::camera::{write_scan, Camera};
use crate::error::SimError;
use crate::heap::build_shapes;

/// Arguments of `budge-sim scan`.
#[derive(Clone, Debug, clap::Args)]
pub struct ScanArgs {
    /// The heap to render and its meshes.
    #[command(flatten)]
    pub heap: SavedHeap,
    /// SCAN.ply (PhoXi-style, mm) or SCAN.tif (float depth, mm); SCAN.intrinsics.toml,
    /// SCAN.extrinsics.toml and SCAN.labels.png are written beside it.
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of the camera pose (default: the heap's seed).
    #[arg(long)]
    pub camera_seed: Option<u64>,
}

/// `budge-sim scan`: renders the heap with a sampled camera and writes the scan files.
pub fn run_scan(args: &ScanArgs, out: &mut dyn Write) -> Result<(), SimError> {
    let (state, lib) = args.heap.load()?;
    let shapes = build_shapes(&lib, &state)?;
    let camera = Camera::sample(&state.bin, args.camera_seed.unwrap_or(state.seed));
    let render = camera.render(&state, &shapes)?;
    let files = write_scan(&camera, &render, &state.bin, &args.out)?;
    writeln!(
        out,
        "{}: {} x {} pixels, {} valid; wrote {}, {}, {}, {}",
        files.scan.display(),
        render.cloud.width,
        render.cloud.height,
        render.cloud.valid_count(),
        files.intrinsics.display(),
        files.extrinsics.display(),
        files.bin.display(),
        files.labels.display()
    )
    .map_err(io_err(&args.out))?;
    Ok(())
}
