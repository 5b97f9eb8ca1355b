//! The arguments of the `budge` subcommands (clap derives the parsing).

use std::path::PathBuf;

use clap::Args;

use crate::io::Units;
use crate::pipeline::ClusterMethod;
use crate::plan::PolicyChoice;
use crate::segment::SegmentParams;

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
    /// With --bag: the message logged nearest this absolute time, seconds since the epoch
    /// with up to 9 decimals (as `budge bag-info` prints log times, `SECONDS.NANOSECONDS`).
    #[arg(long, value_name = "SECONDS", value_parser = parse_stamp, requires = "bag", conflicts_with_all = ["time", "index"])]
    pub stamp: Option<u64>,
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

/// An absolute time `SECONDS[.FRACTION]` (up to 9 fraction digits) as nanoseconds, exactly
/// (no float rounding of a 19-digit stamp).
pub fn parse_stamp(text: &str) -> Result<u64, String> {
    let bad = || format!("`{text}` is not a time in seconds like 1703372400.123456789");
    let (whole, fraction) = text.split_once('.').unwrap_or((text, ""));
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    if !digits(whole) || !(fraction.is_empty() || digits(fraction)) || fraction.len() > 9 {
        return Err(bad());
    }
    let seconds: u64 = whole.parse().map_err(|_| bad())?;
    let nanos: u64 = format!("{fraction:0<9}").parse().map_err(|_| bad())?;
    seconds
        .checked_mul(1_000_000_000)
        .and_then(|ns| ns.checked_add(nanos))
        .ok_or_else(bad)
}

#[cfg(test)]
mod tests {
    use super::parse_stamp;

    #[test]
    fn stamps_parse_exactly_to_nanoseconds() {
        assert_eq!(
            parse_stamp("1703372400.123456789"),
            Ok(1_703_372_400_123_456_789)
        );
        assert_eq!(parse_stamp("1703372400.5"), Ok(1_703_372_400_500_000_000));
        assert_eq!(parse_stamp("12"), Ok(12_000_000_000));
        for bad in [
            "",
            ".5",
            "1.2.3",
            "-1",
            "1e9",
            "1.1234567891",
            "18446744074",
        ] {
            assert!(parse_stamp(bad).is_err(), "{bad}");
        }
    }
}
