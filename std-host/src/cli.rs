//! The `budge` command line, as a library so tests run exactly what the binary runs.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Args, Parser, Subcommand};
use serde::Serialize;

use crate::cloud::CameraToBin;
use crate::io::bag::{attach_intrinsics, Bag, BagError, Selection};
use crate::io::config::{read_bin_file, read_extrinsics_file, read_intrinsics_file, ConfigError};
use crate::io::tiff::Pinhole;
use crate::io::{read_scan, FileError, ScanOptions, Units};
use crate::overlay::{write_overlay, OverlayError};
use crate::pipeline::{
    segment_scan, ClusterMethod, ClusterSummary, SegmentError, Segmentation, SegmentedScan,
    StageTime, Timings,
};
use crate::plan::{plan_scene, PlanOutput, PolicyChoice, PushReport};
use crate::scene_file::{SceneFile, SceneFileError};
use crate::segment::SegmentParams;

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

/// Arguments of `budge bag-info`.
#[derive(Debug, Args)]
pub struct BagInfoArgs {
    /// The bag: a .mcap file or a rosbag2 folder (metadata.yaml beside .mcap files).
    #[arg(value_name = "BAG")]
    pub bag: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Where a scan comes from and how to read it.
#[derive(Debug, Args)]
pub struct ScanArgs {
    /// Scan file: PhoXi, PCL or plain PLY, PCD, or a depth TIFF or PNG (needs intrinsics);
    /// the format is read from the file's first bytes.
    #[arg(long, value_name = "SCAN.(ply|pcd|tif|png)", conflicts_with = "bag")]
    pub cloud: Option<PathBuf>,
    /// ROS 2 bag to read the scan from: a .mcap file or a rosbag2 folder (needs --topic).
    #[arg(long, value_name = "BAG", requires = "topic")]
    pub bag: Option<PathBuf>,
    /// With --bag: the sensor_msgs/msg/PointCloud2 topic.
    #[arg(long, value_name = "TOPIC")]
    pub topic: Option<String>,
    /// With --bag: the message's index on the topic, from 0 (default 0).
    #[arg(long, value_name = "N", conflicts_with = "time", requires = "bag")]
    pub index: Option<usize>,
    /// With --bag: the first message logged at least T seconds after the bag's first message.
    #[arg(long, value_name = "T", requires = "bag")]
    pub time: Option<f64>,
    /// With --bag: a sensor_msgs/msg/CameraInfo topic giving the intrinsics (k, d): its
    /// message logged nearest the cloud.
    #[arg(long, value_name = "TOPIC", requires = "bag", conflicts_with_all = ["intrinsics", "camera"])]
    pub camera_info: Option<String>,
    /// With --bag: the bin's frame in the bag's /tf_static; the camera-to-bin transform is
    /// the chain from the cloud's frame to it (instead of --extrinsics).
    #[arg(
        long,
        value_name = "NAME",
        requires = "bag",
        conflicts_with = "extrinsics"
    )]
    pub bin_frame: Option<String>,
    /// Bin geometry (TOML or JSON; bin frame, metres).
    #[arg(long, value_name = "BIN.toml")]
    pub bin: Option<PathBuf>,
    /// Camera-to-bin extrinsics (4x4 matrix, or translation + quaternion); default identity.
    #[arg(long, value_name = "T.toml")]
    pub extrinsics: Option<PathBuf>,
    /// Camera intrinsics file (fx, fy, cx, cy in pixels) for depth TIFFs or organised clouds.
    #[arg(long, value_name = "I.toml", conflicts_with = "camera")]
    pub intrinsics: Option<PathBuf>,
    /// Camera intrinsics on the command line: fx,fy,cx,cy in pixels (commas or spaces).
    #[arg(long, value_name = "FX,FY,CX,CY", value_delimiter = ',', num_args = 1..=4)]
    pub camera: Option<Vec<f64>>,
    /// Confidence TIFF of the same size as a depth TIFF; pixels below --min-confidence are dropped.
    #[arg(long, value_name = "CONF.tif", requires = "min_confidence")]
    pub confidence: Option<PathBuf>,
    /// Threshold for --confidence.
    #[arg(long)]
    pub min_confidence: Option<f32>,
    /// Units of PLY/PCD coordinates and float depth images (PhoXi PLY files are
    /// millimetres; auto: millimetres when the median range exceeds 20 units).
    #[arg(long, value_enum, default_value_t = Units::Auto)]
    pub units: Units,
    /// Depth-image units per metre: 1000 for millimetres (the default for 16-bit PNG and
    /// integer TIFF), e.g. 4000 for a RealSense L515's quarter millimetres.
    #[arg(long, value_name = "UNITS_PER_M")]
    pub depth_scale: Option<f64>,
    /// Neighbour search for clustering.
    #[arg(long, value_enum, default_value_t = ClusterMethod::Auto)]
    pub method: ClusterMethod,
    /// Segmentation parameters.
    #[command(flatten)]
    pub segment: SegmentParams,
    /// Draw a top-down picture of the bin, clusters and pushes into this PNG.
    #[arg(long, value_name = "OUT.png")]
    pub overlay: Option<PathBuf>,
}

/// Arguments of `budge plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// Scene JSON (bin, optional pusher, clusters; bin frame, metres).
    #[arg(
        long,
        value_name = "SCENE.json",
        conflicts_with_all = ["cloud", "bag"],
        required_unless_present_any = ["cloud", "bag"]
    )]
    pub scene: Option<PathBuf>,
    /// The scan to segment and plan on.
    #[command(flatten)]
    pub scan: ScanArgs,
    /// A policy name or `all`.
    #[arg(long, default_value = "all", value_parser = PolicyChoice::parse)]
    pub policy: PolicyChoice,
    /// Seed of the quasi-random policy; same seed, same push.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// With --cloud: print JSON (pushes, clusters, stage times) instead of a summary.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `budge segment`.
#[derive(Debug, Args)]
pub struct SegmentArgs {
    /// The scan to segment.
    #[command(flatten)]
    pub scan: ScanArgs,
    /// Scene JSON to write; standard output if absent.
    #[arg(long, value_name = "SCENE.json")]
    pub out: Option<PathBuf>,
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

/// Runs a parsed command line, printing results to `out` and warnings to `err`.
pub fn run(cli: Cli, out: &mut dyn Write, err: &mut dyn Write) -> Result<(), CliError> {
    match cli.command {
        Command::Plan(args) => match &args.scene {
            Some(scene) => run_plan_scene(scene, &args, out),
            None => run_plan_cloud(&args, out, err),
        },
        Command::Segment(args) => run_segment(&args, out, err),
        Command::BagInfo(args) => run_bag_info(&args, out),
    }
}

fn run_bag_info(args: &BagInfoArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let bag = Bag::open(&args.bag)?;
    let topics = bag.info()?;
    if args.json {
        return write_json(out, &topics);
    }
    writeln!(
        out,
        "{}: {} files, {} topics",
        args.bag.display(),
        bag.files.len(),
        topics.len()
    )?;
    for t in &topics {
        #[allow(clippy::cast_precision_loss)]
        let span = (t.last_time_ns - t.first_time_ns) as f64 * 1e-9;
        writeln!(
            out,
            "  {} ({}, {}): {} messages over {span:.3} s",
            t.topic, t.schema, t.message_encoding, t.count
        )?;
        if let Some(first) = &t.first {
            writeln!(out, "    first: {first}")?;
        }
    }
    Ok(())
}

fn planner() -> Result<budge::Planner, CliError> {
    budge::Planner::new(budge::Config::default()).map_err(CliError::Config)
}

fn run_plan_scene(path: &Path, args: &PlanArgs, out: &mut dyn Write) -> Result<(), CliError> {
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
    let scene = file.to_scene().map_err(scene_err(path))?;
    let pushes = plan_scene(&planner()?, &scene, args.policy, args.seed);
    if let Some(png) = &args.scan.overlay {
        let clusters: Vec<Vec<[f32; 3]>> = file.clusters.iter().map(|c| c.points.clone()).collect();
        write_overlay(png, &file.bin, &clusters, &pushes)?;
    }
    write_json(out, &PlanOutput { pushes })
}

fn pinhole(scan: &ScanArgs) -> Result<Option<Pinhole>, CliError> {
    if let Some(p) = &scan.intrinsics {
        return Ok(Some(read_intrinsics_file(p)?));
    }
    match scan.camera.as_deref() {
        None => Ok(None),
        Some(&[fx, fy, cx, cy]) => Ok(Some(Pinhole::ideal(fx, fy, cx, cy))),
        Some(v) => Err(CliError::Usage(format!(
            "--camera takes 4 values fx,fy,cx,cy (pixels), {} given",
            v.len()
        ))),
    }
}

/// A scan segmented into a scene the planner accepts, its warnings already printed.
struct ScanScene {
    path: PathBuf,
    segmented: SegmentedScan,
    /// Stage times so far (read, frame, crop, ...).
    timings: Timings,
}

/// The part `plan --cloud` and `segment` share: read the files, segment, print the warnings.
fn read_and_segment(scan: &ScanArgs, err: &mut dyn Write) -> Result<ScanScene, CliError> {
    let bin_path = scan.bin.as_ref().ok_or_else(|| {
        CliError::Usage("--cloud and --bag need --bin BIN.toml (the bin geometry)".into())
    })?;
    let bin = read_bin_file(bin_path)?;
    let mut timings = Timings::default();
    let (path, cloud, camera_to_bin) = if let Some(bag_path) = &scan.bag {
        let topic = scan
            .topic
            .as_deref()
            .ok_or_else(|| CliError::Usage("--bag needs --topic TOPIC".into()))?;
        let selection = match (scan.index, scan.time) {
            (_, Some(t)) => Selection::Time(t),
            (i, None) => Selection::Index(i.unwrap_or(0)),
        };
        let t = Instant::now();
        let bag = Bag::open(bag_path)?;
        let (mut cloud, frame, logged) = bag.point_cloud(topic, selection, scan.units)?;
        let pinhole = match &scan.camera_info {
            Some(info) => Some(bag.camera_info(info, Selection::Nearest(logged))?.0),
            None => pinhole(scan)?,
        };
        if let Some(k) = &pinhole {
            attach_intrinsics(&mut cloud, k);
        }
        let camera_to_bin = match (&scan.bin_frame, &scan.extrinsics) {
            (Some(name), _) => bag.static_transform(&frame, name)?,
            (None, Some(p)) => read_extrinsics_file(p)?,
            (None, None) => CameraToBin::IDENTITY,
        };
        timings.lap("read", t);
        (bag_path.clone(), cloud, camera_to_bin)
    } else {
        let path = scan.cloud.clone().ok_or_else(|| {
            CliError::Usage(
                "give --cloud SCAN or --bag BAG --topic TOPIC (or --scene for `plan`)".into(),
            )
        })?;
        let camera_to_bin = match &scan.extrinsics {
            Some(p) => read_extrinsics_file(p)?,
            None => CameraToBin::IDENTITY,
        };
        let options = ScanOptions {
            units: scan.units,
            depth_scale: scan.depth_scale,
            pinhole: pinhole(scan)?,
            confidence: scan.confidence.clone().zip(scan.min_confidence),
        };
        let t = Instant::now();
        let cloud = read_scan(&path, &options)?;
        timings.lap("read", t);
        (path, cloud, camera_to_bin)
    };
    let segmented = segment_scan(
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

fn run_plan_cloud(
    args: &PlanArgs,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<(), CliError> {
    let ScanScene {
        path,
        segmented: SegmentedScan { seg, file, scene },
        mut timings,
    } = read_and_segment(&args.scan, err)?;
    let t = Instant::now();
    let pushes = plan_scene(&planner()?, &scene, args.policy, args.seed);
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

fn run_segment(
    args: &SegmentArgs,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<(), CliError> {
    let ScanScene {
        path,
        segmented: SegmentedScan { seg, file, .. },
        timings,
    } = read_and_segment(&args.scan, err)?;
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

fn write_json(out: &mut dyn Write, value: &impl serde::Serialize) -> Result<(), CliError> {
    serde_json::to_writer_pretty(&mut *out, value).map_err(std::io::Error::from)?;
    writeln!(out)?;
    Ok(())
}
