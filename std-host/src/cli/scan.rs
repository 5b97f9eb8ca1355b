//! The part `plan --cloud` and `segment` share: the scan arguments as a [`ScanSource`], read
//! and segmented, the warnings printed.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use super::{CliError, ScanArgs};
use crate::io::bag::Selection;
use crate::io::config::read_bin_file;
use crate::io::tiff::Pinhole;
use crate::io::ScanOptions;
use crate::pipeline::{segment_scan_for, SegmentedScan, Timings};
use crate::scan_source::{IntrinsicsFrom, ScanSource, TransformFrom};

/// A scan segmented into a scene the planner accepts, its warnings already printed.
pub(super) struct ScanScene {
    pub path: PathBuf,
    pub segmented: SegmentedScan,
    /// Stage times so far (read, frame, crop, ...).
    pub timings: Timings,
}

/// `--camera fx,fy,cx,cy` as an ideal pinhole.
fn camera(scan: &ScanArgs) -> Result<Option<Pinhole>, CliError> {
    match scan.camera.as_deref() {
        None => Ok(None),
        Some(&[fx, fy, cx, cy]) => Ok(Some(Pinhole::ideal(fx, fy, cx, cy))),
        Some(v) => Err(CliError::Usage(format!(
            "--camera takes 4 values fx,fy,cx,cy (pixels), {} given",
            v.len()
        ))),
    }
}

impl ScanArgs {
    /// The scan these arguments name: `--bag` with `--topic`, else `--cloud`.
    pub fn source(&self) -> Result<ScanSource, CliError> {
        let camera = camera(self)?;
        if let Some(bag) = &self.bag {
            let topic = self
                .topic
                .clone()
                .ok_or_else(|| CliError::Usage("--bag needs --topic TOPIC".into()))?;
            let selection = match (self.index, self.time, self.stamp) {
                (_, _, Some(ns)) => Selection::Nearest(ns),
                (_, Some(t), None) => Selection::Time(t),
                (i, None, None) => Selection::Index(i.unwrap_or(0)),
            };
            let intrinsics = match (&self.camera_info, &self.intrinsics, camera) {
                (Some(info), _, _) => IntrinsicsFrom::CameraInfo(info.clone()),
                (None, Some(p), _) => IntrinsicsFrom::File(p.clone()),
                (None, None, Some(k)) => IntrinsicsFrom::Pinhole(k),
                (None, None, None) => IntrinsicsFrom::None,
            };
            let transform = match (&self.bin_frame, &self.extrinsics) {
                (Some(name), _) => TransformFrom::BagFrame(name.clone()),
                (None, Some(p)) => TransformFrom::File(p.clone()),
                (None, None) => TransformFrom::Identity,
            };
            return Ok(ScanSource::Bag {
                path: bag.clone(),
                topic,
                selection,
                units: self.units,
                intrinsics,
                transform,
            });
        }
        let path = self.cloud.clone().ok_or_else(|| {
            CliError::Usage(
                "give --cloud SCAN or --bag BAG --topic TOPIC (or --scene for `plan`)".into(),
            )
        })?;
        Ok(ScanSource::File {
            path,
            options: ScanOptions {
                units: self.units,
                depth_scale: self.depth_scale,
                pinhole: camera,
                confidence: self.confidence.clone().zip(self.min_confidence),
            },
            intrinsics_file: self.intrinsics.clone(),
            extrinsics_file: self.extrinsics.clone(),
        })
    }
}

/// Reads the bin and the scan, segments it into a scene for the planner configured by
/// `config`, prints the warnings.
pub(super) fn read_and_segment(
    scan: &ScanArgs,
    config: &budge::Config,
    err: &mut dyn Write,
) -> Result<ScanScene, CliError> {
    let bin_path = scan.bin.as_ref().ok_or_else(|| {
        CliError::Usage("--cloud and --bag need --bin BIN.toml (the bin geometry)".into())
    })?;
    let bin = read_bin_file(bin_path)?;
    let source = scan.source()?;
    let mut timings = Timings::default();
    let t = Instant::now();
    let (cloud, camera_to_bin) = source.read()?;
    timings.lap("read", t);
    let path = source.path().to_path_buf();
    let segmented = segment_scan_for(
        config,
        &cloud,
        &camera_to_bin,
        bin.bin,
        bin.pusher,
        &scan.segment,
        scan.method,
        &mut timings,
    )
    .map_err(|source| CliError::Segment {
        path: path.clone(),
        source,
    })?;
    for w in &segmented.seg.warnings {
        writeln!(err, "warning: {}: {w}", path.display())?;
    }
    Ok(ScanScene {
        path,
        segmented,
        timings,
    })
}
