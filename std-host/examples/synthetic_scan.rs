//! Writes a synthetic PhoXi-like scan of ten boxes in a bin, with the bin, extrinsics and
//! intrinsics files `budge plan --cloud` needs, and the object points as PCD for comparing
//! with PCL's `pcl_cluster_extraction`.
//!
//! `cargo run --release -p budge-host --example synthetic_scan -- OUT_DIR [SCALE] [SEED]
//! [NOISE_M DROPOUT]` (SCALE 1: 1032 x 772, 2: 2064 x 1544). NOISE_M adds isotropic sensor
//! noise, uniform in +-NOISE_M metres on each camera axis, on top of the frame's 0.2 mm
//! depth noise; DROPOUT is the fraction of valid pixels turned into missing ones (the
//! issue's frames: `0.0003 0.01`).
//!
//! Also writes the scan as a ROS 2 bag, `scan.mcap` (rosbag2's MCAP profile, one
//! uncompressed chunk, as `ros2 bag record --storage-preset-profile fastwrite` writes it):
//! one `sensor_msgs/msg/PointCloud2` on `/phoxi/pointcloud` as the Photoneo driver
//! publishes it, organised, `x y z` float32 in metres, NaN for missing pixels, 16-byte
//! points (PCL's `PointXYZ` layout), holding the points `scan.ply` reads back as.

extern crate alloc;

use alloc::collections::BTreeMap;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use budge_host::cloud::Cloud;
use budge_host::frame::to_bin_frame;
use budge_host::io::pcd::{write_pcd, PcdEncoding};
use budge_host::io::ply::{read_ply_file, write_phoxi_ply_file, PlyEncoding};
use budge_host::io::tiff::write_depth_tiff_file;
use budge_host::io::Units;
use budge_host::segment::{crop, remove_floor, SegmentParams};
use budge_host::synthetic::phoxi_like;
use rand_core::{RngCore, SeedableRng};

/// A uniform draw in [0, 1).
#[allow(clippy::cast_precision_loss)]
fn unit(rng: &mut impl RngCore) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// Isotropic noise and dropouts over the valid points, deterministic in `seed`.
#[allow(clippy::cast_possible_truncation)]
fn degrade(cloud: &mut Cloud, noise: f64, dropout: f64, seed: u64) {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed ^ 0x5eed_d20b);
    for p in cloud.points_cam.iter_mut() {
        let Some(q) = p else { continue };
        if unit(&mut rng) < dropout {
            *p = None;
            continue;
        }
        for c in q.iter_mut() {
            *c += (noise * (unit(&mut rng) * 2.0 - 1.0)) as f32;
        }
    }
}

/// `sensor_msgs/msg/PointCloud2`'s definition as rosbag2 records it.
const POINT_CLOUD2_DEF: &str = "std_msgs/Header header\nuint32 height\nuint32 width\nPointField[] fields\nbool    is_bigendian\nuint32  point_step\nuint32  row_step\nuint8[] data\nbool is_dense\n================================================================================\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n================================================================================\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n================================================================================\nMSG: sensor_msgs/PointField\nuint8 INT8    = 1\nuint8 UINT8   = 2\nuint8 INT16   = 3\nuint8 UINT16  = 4\nuint8 INT32   = 5\nuint8 UINT32  = 6\nuint8 FLOAT32 = 7\nuint8 FLOAT64 = 8\nstring name\nuint32 offset\nuint8  datatype\nuint32 count\n";

#[derive(serde::Serialize)]
struct Time {
    sec: i32,
    nanosec: u32,
}
#[derive(serde::Serialize)]
struct Header {
    stamp: Time,
    frame_id: String,
}
#[derive(serde::Serialize)]
struct PointField {
    name: String,
    offset: u32,
    datatype: u8,
    count: u32,
}
#[derive(serde::Serialize)]
struct PointCloud2 {
    header: Header,
    height: u32,
    width: u32,
    fields: Vec<PointField>,
    is_bigendian: bool,
    point_step: u32,
    row_step: u32,
    data: Vec<u8>,
    is_dense: bool,
}

/// Writes the cloud as a one-message rosbag2 MCAP file (see the module doc).
#[allow(clippy::cast_possible_truncation)]
fn write_bag(path: &Path, cloud: &Cloud) -> Result<(), Box<dyn core::error::Error>> {
    const POINT_STEP: usize = 16;
    let mut data = Vec::with_capacity(cloud.points_cam.len() * POINT_STEP);
    for p in &cloud.points_cam {
        for v in p.unwrap_or([f32::NAN; 3]).iter().chain(&[0.0]) {
            data.extend_from_slice(&v.to_le_bytes());
        }
    }
    let field = |name: &str, offset: u32| PointField {
        name: name.into(),
        offset,
        datatype: 7,
        count: 1,
    };
    let msg = PointCloud2 {
        header: Header {
            stamp: Time {
                sec: 1_700_000_000,
                nanosec: 0,
            },
            frame_id: "phoxi_camera".into(),
        },
        height: cloud.height as u32,
        width: cloud.width as u32,
        fields: vec![field("x", 0), field("y", 4), field("z", 8)],
        is_bigendian: false,
        point_step: POINT_STEP as u32,
        row_step: (cloud.width * POINT_STEP) as u32,
        data,
        is_dense: false,
    };
    let bytes = cdr::serialize::<_, _, cdr::CdrLe>(&msg, cdr::Infinite)?;
    let mut w = mcap::WriteOptions::new()
        .profile("ros2")
        .compression(None)
        .create(BufWriter::new(std::fs::File::create(path)?))?;
    let schema = w.add_schema(
        "sensor_msgs/msg/PointCloud2",
        "ros2msg",
        POINT_CLOUD2_DEF.as_bytes(),
    )?;
    let mut meta = BTreeMap::new();
    meta.insert("offered_qos_profiles".to_owned(), String::new());
    let channel = w.add_channel(schema, "/phoxi/pointcloud", "cdr", &meta)?;
    let t = 1_700_000_000_000_000_000;
    w.write_to_known_channel(
        &mcap::records::MessageHeader {
            channel_id: channel,
            sequence: 0,
            log_time: t,
            publish_time: t,
        },
        &bytes,
    )?;
    w.finish()?;
    Ok(())
}

fn main() -> Result<(), Box<dyn core::error::Error>> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(
        args.next()
            .ok_or("usage: synthetic_scan OUT_DIR [SCALE] [SEED]")?,
    );
    let scale: usize = args.next().map_or(Ok(1), |s| s.parse())?;
    let seed: u64 = args.next().map_or(Ok(0), |s| s.parse())?;
    let noise: f64 = args.next().map_or(Ok(0.0), |s| s.parse())?;
    let dropout: f64 = args.next().map_or(Ok(0.0), |s| s.parse())?;
    std::fs::create_dir_all(&dir)?;
    let mut s = phoxi_like(scale, seed);
    if noise > 0.0 || dropout > 0.0 {
        degrade(&mut s.cloud, noise, dropout, seed);
    }
    write_phoxi_ply_file(
        &dir.join("scan.ply"),
        &s.cloud,
        PlyEncoding::BinaryLittleEndian,
    )?;
    write_depth_tiff_file(&dir.join("depth.tif"), &s.cloud)?;
    // The bag holds the points the PLY reads back as, so both give the same clusters.
    let from_ply = read_ply_file(&dir.join("scan.ply"), Units::Auto)?;
    write_bag(&dir.join("scan.mcap"), &from_ply)?;
    let b = s.bin;
    std::fs::write(
        dir.join("bin.toml"),
        format!(
            "version = 1\n[bin]\nmin = {:?}\nmax = {:?}\nwall_height = {}\n",
            b.min, b.max, b.wall_height
        ),
    )?;
    std::fs::write(
        dir.join("extrinsics.toml"),
        format!("version = 1\nmatrix = {:?}\n", s.camera_to_bin.matrix),
    )?;
    let k = s.cloud.intrinsics.ok_or("no intrinsics")?;
    std::fs::write(
        dir.join("intrinsics.toml"),
        format!(
            "version = 1\nfx = {}\nfy = {}\ncx = {}\ncy = {}\n",
            k.fx, k.fy, k.cx, k.cy
        ),
    )?;
    // The object points the clustering step sees (bin frame), as an unorganised PCD.
    let params = SegmentParams::default();
    let mut pts = to_bin_frame(&s.cloud, &s.camera_to_bin);
    crop(&mut pts, &b, &params);
    remove_floor(&mut pts, &params);
    let objects = Cloud {
        width: pts.len(),
        height: 1,
        points_cam: pts.points_bin.iter().map(|p| Some(*p)).collect(),
        ..Cloud::default()
    };
    let f = std::fs::File::create(dir.join("objects.pcd"))?;
    write_pcd(BufWriter::new(f), &objects, PcdEncoding::Binary)?;
    println!(
        "{}: {} x {} scan, {} object points",
        dir.display(),
        s.cloud.width,
        s.cloud.height,
        pts.len()
    );
    Ok(())
}
