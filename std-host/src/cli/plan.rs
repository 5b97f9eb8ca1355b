//! `budge plan`: pushes planned on a scene file, or on a scan segmented first.

use std::io::Write;
use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use super::scan::{read_and_segment, ScanScene};
use super::{scene_err, write_json, CliError, PlanArgs};
use crate::overlay::write_overlay;
use crate::pipeline::{ClusterSummary, Segmentation, SegmentedScan, StageTime, Timings};
use crate::plan::{plan_scene, PlanOutput, PushReport};
use crate::scene_file::SceneFile;

/// The planner; scenes are built for its configuration.
fn planner() -> Result<budge::Planner, CliError> {
    budge::Planner::new(budge::Config::default()).map_err(CliError::Config)
}

pub(super) fn run_plan_scene(
    path: &Path,
    args: &PlanArgs,
    out: &mut dyn Write,
) -> Result<(), CliError> {
    let s = &args.scan;
    if s.bin.is_some()
        || s.bag.is_some()
        || s.extrinsics.is_some()
        || s.intrinsics.is_some()
        || s.camera.is_some()
        || s.confidence.is_some()
    {
        return Err(CliError::Usage(format!(
            "{}: a scene file already holds its bin and clusters; --bin, --extrinsics, --intrinsics, --camera and --confidence go with --cloud",
            path.display()
        )));
    }
    let file = SceneFile::read(path).map_err(scene_err(path))?;
    let planner = planner()?;
    let scene = file
        .to_scene_for(planner.config())
        .map_err(scene_err(path))?;
    let pushes = plan_scene(&planner, &scene, args.policy, args.seed);
    if let Some(png) = &args.scan.overlay {
        let clusters: Vec<Vec<[f32; 3]>> = file.clusters.iter().map(|c| c.points.clone()).collect();
        write_overlay(png, &file.bin, &clusters, &pushes)?;
    }
    write_json(out, &PlanOutput { pushes })
}

/// JSON printed by `budge plan --cloud ... --json`.
#[derive(Debug, Serialize)]
struct CloudPlanOutput<'a> {
    pushes: &'a [PushReport],
    clusters: &'a [ClusterSummary],
    dropped: &'a [ClusterSummary],
    method: &'static str,
    counts: &'a [(&'static str, usize)],
    warnings: &'a [String],
    timings_ms: &'a [StageTime],
}

pub(super) fn run_plan_cloud(
    args: &PlanArgs,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<(), CliError> {
    let planner = planner()?;
    let ScanScene {
        path,
        segmented: SegmentedScan { seg, file, scene },
        mut timings,
    } = read_and_segment(&args.scan, planner.config(), err)?;
    let t = Instant::now();
    let pushes = plan_scene(&planner, &scene, args.policy, args.seed);
    let t = timings.lap("plan", t);
    if let Some(png) = &args.scan.overlay {
        write_overlay(png, &file.bin, &seg.reduced, &pushes)?;
        timings.lap("overlay", t);
    }
    if args.json {
        write_json(
            out,
            &CloudPlanOutput {
                pushes: &pushes,
                clusters: &seg.clusters,
                dropped: &seg.dropped,
                method: seg.method,
                counts: &seg.counts,
                warnings: &seg.warnings,
                timings_ms: &timings.0,
            },
        )
    } else {
        write_summary(out, &path, &seg, &pushes, &timings)
    }
}

fn write_summary(
    out: &mut dyn Write,
    path: &Path,
    seg: &Segmentation,
    pushes: &[PushReport],
    timings: &Timings,
) -> Result<(), CliError> {
    writeln!(
        out,
        "{}: {} clusters ({} neighbour search)",
        path.display(),
        seg.clusters.len(),
        seg.method
    )?;
    for (i, c) in seg.clusters.iter().enumerate() {
        writeln!(
            out,
            "  cluster {i}: {} points ({} kept), centroid ({:.3}, {:.3}, {:.3}) m, top {:.3} m",
            c.points, c.kept, c.centroid[0], c.centroid[1], c.centroid[2], c.top
        )?;
    }
    writeln!(out, "pushes (bin frame, m):")?;
    for p in pushes {
        match (p.push(), p.target, &p.error) {
            (Some((s, e)), Some(t), _) => writeln!(
                out,
                "  {:<17} cluster {t}: ({:.3}, {:.3}) -> ({:.3}, {:.3}) at z {:.3}",
                p.policy, s[0], s[1], e[0], e[1], s[2]
            )?,
            (_, _, Some(e)) => writeln!(out, "  {:<17} none: {e}", p.policy)?,
            _ => writeln!(out, "  {:<17} none", p.policy)?,
        }
    }
    let total: f64 = timings.0.iter().map(|s| s.ms).sum();
    let stages: Vec<String> = timings
        .0
        .iter()
        .map(|s| format!("{} {:.1}", s.stage, s.ms))
        .collect();
    writeln!(out, "time (ms): {}; total {total:.1}", stages.join(", "))?;
    Ok(())
}
