//! `budge segment`: a scan's clusters written as a scene file.

use std::io::Write;

use super::scan::{read_and_segment, ScanScene};
use super::{CliError, SegmentArgs};
use crate::io::FileError;
use crate::overlay::write_overlay;
use crate::pipeline::SegmentedScan;

pub(super) fn run_segment(
    args: &SegmentArgs,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<(), CliError> {
    let ScanScene {
        path,
        segmented: SegmentedScan { seg, file, .. },
        timings,
    } = read_and_segment(&args.scan, &budge::Config::default(), err)?;
    if let Some(png) = &args.scan.overlay {
        write_overlay(png, &file.bin, &seg.reduced, &[])?;
    }
    let json = file.to_json();
    match &args.out {
        Some(p) => std::fs::write(p, json + "\n").map_err(|source| {
            CliError::Scan(FileError::Io {
                path: p.clone(),
                source,
            })
        })?,
        None => writeln!(out, "{json}")?,
    }
    let stages: Vec<String> = timings
        .0
        .iter()
        .map(|s| format!("{} {:.1}", s.stage, s.ms))
        .collect();
    writeln!(
        err,
        "{}: {} clusters ({} neighbour search); time (ms): {}",
        path.display(),
        seg.clusters.len(),
        seg.method,
        stages.join(", ")
    )?;
    Ok(())
}
