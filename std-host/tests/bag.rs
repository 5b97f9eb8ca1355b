//! ROS 2 bags written as rosbag2 writes them (MCAP, schema encoding `ros2msg` with the real
//! message definitions, message encoding `cdr`), by the `mcap` crate's writer and the `cdr`
//! crate's serializer (an encoder independent of the host's decoder): point clouds in every
//! layout the issue names, /tf_static, CameraInfo, and each bad bag a user can meet.

extern crate alloc;

use alloc::collections::BTreeMap;
use std::io::Cursor;
use std::path::Path;

use budge_host::cli::{run, Cli};
use budge_host::cloud::Cloud;
use budge_host::io::bag::{Bag, Selection};
use budge_host::io::ply::{write_phoxi_ply_file, PlyEncoding};
use budge_host::io::Units;
use budge_host::synthetic::{render, ten_boxes, SyntheticScan, BIN};
use clap::Parser;
use serde::Serialize;

const POINT_CLOUD2_DEF: &str = "# This message holds a collection of N-dimensional points, which may\n# contain additional information such as normals, intensity, etc.\n\nstd_msgs/Header header\n\nuint32 height\nuint32 width\n\nPointField[] fields\n\nbool    is_bigendian\nuint32  point_step\nuint32  row_step\nuint8[] data\n\nbool is_dense\n\n================================================================================\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n\n================================================================================\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n\n================================================================================\nMSG: sensor_msgs/PointField\nuint8 INT8    = 1\nuint8 UINT8   = 2\nuint8 INT16   = 3\nuint8 UINT16  = 4\nuint8 INT32   = 5\nuint8 UINT32  = 6\nuint8 FLOAT32 = 7\nuint8 FLOAT64 = 8\n\nstring name\nuint32 offset\nuint8  datatype\nuint32 count\n";
const TF_DEF: &str = "geometry_msgs/TransformStamped[] transforms\n\n================================================================================\nMSG: geometry_msgs/TransformStamped\nstd_msgs/Header header\nstring child_frame_id\nTransform transform\n";
const CAMERA_INFO_DEF: &str = "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\nfloat64[] d\nfloat64[9]  k\nfloat64[9]  r\nfloat64[12] p\nuint32 binning_x\nuint32 binning_y\nRegionOfInterest roi\n";

#[derive(Serialize)]
struct Time {
    sec: i32,
    nanosec: u32,
}
#[derive(Serialize)]
struct Header {
    stamp: Time,
    frame_id: String,
}
#[derive(Serialize)]
struct PointField {
    name: String,
    offset: u32,
    datatype: u8,
    count: u32,
}
#[derive(Serialize)]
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
#[derive(Serialize)]
struct Vector3 {
    x: f64,
    y: f64,
    z: f64,
}
#[derive(Serialize)]
struct Quaternion {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}
#[derive(Serialize)]
struct TransformStamped {
    header: Header,
    child_frame_id: String,
    translation: Vector3,
    rotation: Quaternion,
}
#[derive(Serialize)]
struct TfMessage {
    transforms: Vec<TransformStamped>,
}
#[derive(Serialize)]
struct Roi {
    x_offset: u32,
    y_offset: u32,
    height: u32,
    width: u32,
    do_rectify: bool,
}
#[derive(Serialize)]
struct CameraInfo {
    header: Header,
    height: u32,
    width: u32,
    distortion_model: String,
    d: Vec<f64>,
    k: [f64; 9],
    r: [f64; 9],
    p: [f64; 12],
    binning_x: u32,
    binning_y: u32,
    roi: Roi,
}

fn header(frame: &str) -> Header {
    Header {
        stamp: Time {
            sec: 1_700_000_000,
            nanosec: 5,
        },
        frame_id: frame.into(),
    }
}

fn cdr_le<T: Serialize>(v: &T) -> Vec<u8> {
    cdr::serialize::<_, _, cdr::CdrLe>(v, cdr::Infinite).unwrap()
}
fn cdr_be<T: Serialize>(v: &T) -> Vec<u8> {
    cdr::serialize::<_, _, cdr::CdrBe>(v, cdr::Infinite).unwrap()
}

/// How a cloud is laid out in a PointCloud2.
#[derive(Clone, Copy)]
struct Layout {
    float64: bool,
    big_endian: bool,
    millimetres: bool,
    organised: bool,
}

const PLAIN: Layout = Layout {
    float64: false,
    big_endian: false,
    millimetres: false,
    organised: true,
};

/// A PointCloud2 of the cloud: fields z, intensity, x, y (any order, an extra field),
/// 4 padding bytes per point and 8 per row, NaN for missing pixels.
fn point_cloud2(cloud: &Cloud, layout: Layout) -> Vec<u8> {
    let size = if layout.float64 { 8 } else { 4 };
    let (oz, oi, ox, oy) = (0, size, size + 4, 2 * size + 4);
    let point_step = 3 * size + 4 + 4;
    let (w, h) = if layout.organised {
        (cloud.width, cloud.height)
    } else {
        (cloud.points_cam.len(), 1)
    };
    let row_step = w * point_step + 8;
    let mut data = vec![0u8; row_step * h];
    let scale = if layout.millimetres { 1000.0 } else { 1.0 };
    for (i, p) in cloud.points_cam.iter().enumerate() {
        let (r, c) = (i / w, i % w);
        let base = r * row_step + c * point_step;
        let v = p.map_or([f64::NAN; 3], |p| p.map(|x| f64::from(x) * scale));
        for (off, x) in [(ox, v[0]), (oy, v[1]), (oz, v[2])] {
            let bytes: Vec<u8> = match (layout.float64, layout.big_endian) {
                (true, true) => x.to_be_bytes().to_vec(),
                (true, false) => x.to_le_bytes().to_vec(),
                #[allow(clippy::cast_possible_truncation)]
                (false, true) => (x as f32).to_be_bytes().to_vec(),
                #[allow(clippy::cast_possible_truncation)]
                (false, false) => (x as f32).to_le_bytes().to_vec(),
            };
            data[base + off..base + off + size].copy_from_slice(&bytes);
        }
        data[base + oi..base + oi + 4].copy_from_slice(&7.5f32.to_le_bytes());
    }
    let datatype = if layout.float64 { 8 } else { 7 };
    let field = |name: &str, offset: usize, datatype: u8| PointField {
        name: name.into(),
        offset: offset as u32,
        datatype,
        count: 1,
    };
    let msg = PointCloud2 {
        header: header("phoxi_camera"),
        height: h as u32,
        width: w as u32,
        fields: vec![
            field("z", oz, datatype),
            field("intensity", oi, 7),
            field("x", ox, datatype),
            field("y", oy, datatype),
        ],
        is_bigendian: layout.big_endian,
        point_step: point_step as u32,
        row_step: row_step as u32,
        data,
        is_dense: false,
    };
    if layout.big_endian {
        cdr_be(&msg)
    } else {
        cdr_le(&msg)
    }
}

/// The camera's pose in the bin frame as a /tf_static message: bin -> phoxi_camera, through
/// an intermediate `bin_corner` frame so the chain has two links.
fn tf_static(s: &SyntheticScan) -> Vec<u8> {
    tf_message(s, 0.0)
}

/// [`tf_static`]'s transforms with `bin_corner` moved `dx` m along the bin's x axis (the
/// camera's pose in the bin moves with it).
fn tf_message(s: &SyntheticScan, dx: f64) -> Vec<u8> {
    let m = s.camera_to_bin.matrix;
    // Rotation matrix to quaternion (the synthetic camera looks straight down: trace path
    // or the x-dominant path suffice for these matrices).
    let (x, y, z, w) = {
        let t = m[0][0] + m[1][1] + m[2][2];
        if t > 0.0 {
            let s = 0.5 / (t + 1.0).sqrt();
            (
                (m[2][1] - m[1][2]) * s,
                (m[0][2] - m[2][0]) * s,
                (m[1][0] - m[0][1]) * s,
                0.25 / s,
            )
        } else {
            let s = 2.0 * (1.0 + m[0][0] - m[1][1] - m[2][2]).sqrt();
            (
                0.25 * s,
                (m[0][1] + m[1][0]) / s,
                (m[0][2] + m[2][0]) / s,
                (m[2][1] - m[1][2]) / s,
            )
        }
    };
    let msg = TfMessage {
        transforms: vec![
            TransformStamped {
                header: header("bin"),
                child_frame_id: "bin_corner".into(),
                translation: Vector3 {
                    x: 0.1 + dx,
                    y: -0.05,
                    z: 0.0,
                },
                rotation: Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                    w: 1.0,
                },
            },
            TransformStamped {
                header: header("bin_corner"),
                child_frame_id: "phoxi_camera".into(),
                translation: Vector3 {
                    x: m[0][3] - 0.1,
                    y: m[1][3] + 0.05,
                    z: m[2][3],
                },
                rotation: Quaternion { x, y, z, w },
            },
        ],
    };
    cdr_le(&msg)
}

fn camera_info(s: &SyntheticScan) -> Vec<u8> {
    let k = s.cloud.intrinsics.unwrap();
    cdr_le(&CameraInfo {
        header: header("phoxi_camera"),
        height: k.height,
        width: k.width,
        distortion_model: "plumb_bob".into(),
        d: vec![0.0; 5],
        k: [k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0],
        r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        p: [
            k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0,
        ],
        binning_x: 0,
        binning_y: 0,
        roi: Roi {
            x_offset: 0,
            y_offset: 0,
            height: 0,
            width: 0,
            do_rectify: false,
        },
    })
}

/// Writes an MCAP bag of (topic, schema name, definition, messages), rosbag2's profile,
/// the messages logged 0.1 s apart in the order given.
fn write_bag(
    compression: Option<mcap::Compression>,
    topics: &[(&str, &str, &str, Vec<Vec<u8>>)],
) -> Vec<u8> {
    let mut t = 0u64;
    let timed: Vec<_> = topics
        .iter()
        .map(|(topic, schema, def, messages)| {
            let messages = messages
                .iter()
                .map(|m| {
                    t += 100_000_000;
                    (t, m.clone())
                })
                .collect();
            (*topic, *schema, *def, messages)
        })
        .collect();
    write_bag_at(compression, &timed)
}

/// A topic's name, schema name, definition and (log time ns, message) pairs.
type TimedTopic<'a> = (&'a str, &'a str, &'a str, Vec<(u64, Vec<u8>)>);

/// Writes an MCAP bag of timed topics, rosbag2's profile.
fn write_bag_at(compression: Option<mcap::Compression>, topics: &[TimedTopic<'_>]) -> Vec<u8> {
    write_bag_with(
        mcap::WriteOptions::new()
            .compression(compression)
            .chunk_size(Some(64 << 10)),
        topics,
    )
}

/// Writes an MCAP bag of timed topics with the writer's options, rosbag2's profile.
fn write_bag_with(options: mcap::WriteOptions, topics: &[TimedTopic<'_>]) -> Vec<u8> {
    let mut w = options
        .profile("ros2")
        .create(Cursor::new(Vec::new()))
        .unwrap();
    for (topic, schema, def, messages) in topics {
        let sid = w.add_schema(schema, "ros2msg", def.as_bytes()).unwrap();
        let mut meta = BTreeMap::new();
        meta.insert("offered_qos_profiles".to_owned(), String::new());
        let cid = w.add_channel(sid, topic, "cdr", &meta).unwrap();
        for (seq, (t, data)) in messages.iter().enumerate() {
            let t = *t;
            w.write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: cid,
                    sequence: seq as u32,
                    log_time: t,
                    publish_time: t,
                },
                data,
            )
            .unwrap();
        }
    }
    w.finish().unwrap();
    w.into_inner().into_inner()
}

fn scan() -> SyntheticScan {
    render(&ten_boxes(), BIN, 258, 193, 280.5, 1.0, 0.0002, 1)
}

fn bag_of(
    s: &SyntheticScan,
    layouts: &[Layout],
    compression: Option<mcap::Compression>,
) -> Vec<u8> {
    write_bag(
        compression,
        &[
            (
                "/tf_static",
                "tf2_msgs/msg/TFMessage",
                TF_DEF,
                vec![tf_static(s)],
            ),
            (
                "/phoxi_camera/camera_info",
                "sensor_msgs/msg/CameraInfo",
                CAMERA_INFO_DEF,
                vec![camera_info(s)],
            ),
            (
                "/phoxi_camera/pointcloud",
                "sensor_msgs/msg/PointCloud2",
                POINT_CLOUD2_DEF,
                layouts.iter().map(|l| point_cloud2(&s.cloud, *l)).collect(),
            ),
        ],
    )
}

fn assert_same_points(a: &Cloud, b: &Cloud, tol: f32) {
    assert_eq!((a.width, a.height), (b.width, b.height));
    for (i, (p, q)) in a.points_cam.iter().zip(&b.points_cam).enumerate() {
        match (p, q) {
            (None, None) => {}
            (Some(p), Some(q)) => {
                for k in 0..3 {
                    assert!((p[k] - q[k]).abs() <= tol, "point {i}: {p:?} vs {q:?}");
                }
            }
            _ => panic!("validity differs at {i}: {p:?} vs {q:?}"),
        }
    }
}

fn open(bytes: Vec<u8>) -> Bag {
    Bag::from_files("test.mcap".into(), vec![("test.mcap".into(), bytes)]).unwrap()
}

#[test]
fn every_point_cloud_layout_reads_back_the_same_cloud() {
    let s = scan();
    let layouts = [
        PLAIN,
        Layout {
            float64: true,
            ..PLAIN
        },
        Layout {
            big_endian: true,
            ..PLAIN
        },
        Layout {
            float64: true,
            big_endian: true,
            ..PLAIN
        },
        Layout {
            millimetres: true,
            ..PLAIN
        },
        Layout {
            organised: false,
            ..PLAIN
        },
    ];
    for compression in [
        None,
        Some(mcap::Compression::Zstd),
        Some(mcap::Compression::Lz4),
    ] {
        let bag = open(bag_of(&s, &layouts, compression));
        for (i, l) in layouts.iter().enumerate() {
            let (cloud, frame, _) = bag
                .point_cloud("/phoxi_camera/pointcloud", Selection::Index(i), Units::Auto)
                .unwrap();
            assert_eq!(frame, "phoxi_camera");
            if l.organised {
                assert_same_points(&cloud, &s.cloud, 1e-6);
            } else {
                let valid: Vec<_> = s
                    .cloud
                    .points_cam
                    .iter()
                    .filter(|p| p.is_some())
                    .copied()
                    .collect();
                assert_eq!(cloud.points_cam, valid);
            }
        }
        // --time: the fourth point cloud is logged 0.6 s after the bag's first message
        // (tf_static at 0.1 s, camera_info at 0.2 s, clouds from 0.3 s).
        let (by_time, _, logged) = bag
            .point_cloud(
                "/phoxi_camera/pointcloud",
                Selection::Time(0.55),
                Units::Auto,
            )
            .unwrap();
        assert_same_points(&by_time, &s.cloud, 1e-6);
        assert_eq!(
            logged, 700_000_000,
            "0.6 s after the first message, at 0.1 s"
        );
    }
}

#[test]
fn camera_info_is_the_message_logged_nearest_the_cloud() {
    let s = scan();
    let info = |fx: f64| {
        let mut t = s.clone();
        t.cloud.intrinsics.as_mut().unwrap().fx = fx;
        camera_info(&t)
    };
    let second = 1_000_000_000u64;
    let bytes = write_bag_at(
        None,
        &[
            (
                "/phoxi_camera/pointcloud",
                "sensor_msgs/msg/PointCloud2",
                POINT_CLOUD2_DEF,
                (1..=3)
                    .map(|i| (i * second, point_cloud2(&s.cloud, PLAIN)))
                    .collect(),
            ),
            (
                "/phoxi_camera/camera_info",
                "sensor_msgs/msg/CameraInfo",
                CAMERA_INFO_DEF,
                vec![
                    (second * 9 / 10, info(270.0)),
                    (second * 22 / 10, info(280.0)),
                    (second * 28 / 10, info(290.0)),
                ],
            ),
        ],
    );
    let bag = open(bytes);
    for (cloud, fx) in [(0, 270.0), (1, 280.0), (2, 290.0)] {
        let (_, _, logged) = bag
            .point_cloud(
                "/phoxi_camera/pointcloud",
                Selection::Index(cloud),
                Units::Auto,
            )
            .unwrap();
        let (k, _, _) = bag
            .camera_info("/phoxi_camera/camera_info", Selection::Nearest(logged))
            .unwrap();
        assert_eq!(k.fx, fx, "cloud {cloud} at {logged} ns");
    }
    // Two as near: the earlier.
    let (k, _, _) = bag
        .camera_info(
            "/phoxi_camera/camera_info",
            Selection::Nearest(second * 25 / 10),
        )
        .unwrap();
    assert_eq!(k.fx, 280.0);
}

fn assert_near(t: &budge_host::cloud::CameraToBin, want: &[[f64; 4]; 4]) {
    for r in 0..4 {
        for c in 0..4 {
            assert!(
                (t.matrix[r][c] - want[r][c]).abs() < 1e-9,
                "{t:?} vs {want:?}"
            );
        }
    }
}

/// `/tf` gives the frames `/tf_static` does not, each from the message logged nearest the
/// cloud; a frame in both is `/tf_static`'s.
#[test]
fn tf_gives_the_transform_logged_nearest_the_cloud() {
    let s = scan();
    let tf = |t: u64, dx: f64| (t * 100_000_000, tf_message(&s, dx));
    let bytes = write_bag_at(
        None,
        &[(
            "/tf",
            "tf2_msgs/msg/TFMessage",
            TF_DEF,
            vec![tf(10, 0.2), tf(30, 0.0), tf(50, -0.1)],
        )],
    );
    let bag = open(bytes);
    let moved = |dx: f64| {
        let mut m = s.camera_to_bin.matrix;
        m[0][3] += dx;
        m
    };
    assert_near(
        &bag.transform("phoxi_camera", "bin", 2_900_000_000).unwrap(),
        &moved(0.0),
    );
    assert_near(
        &bag.transform("phoxi_camera", "bin", 1_200_000_000).unwrap(),
        &moved(0.2),
    );
    // Of two as near, the earlier; past the last, the last.
    assert_near(
        &bag.transform("phoxi_camera", "bin", 2_000_000_000).unwrap(),
        &moved(0.2),
    );
    assert_near(
        &bag.transform("phoxi_camera", "bin", 9_000_000_000).unwrap(),
        &moved(-0.1),
    );
    let e = bag
        .static_transform("phoxi_camera", "bin")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("no chain of transforms in /tf_static from"),
        "{e}"
    );
    // With /tf_static holding the frames too, its transforms are taken.
    let both = open(write_bag_at(
        None,
        &[
            (
                "/tf_static",
                "tf2_msgs/msg/TFMessage",
                TF_DEF,
                vec![(1, tf_static(&s))],
            ),
            ("/tf", "tf2_msgs/msg/TFMessage", TF_DEF, vec![tf(30, 0.3)]),
        ],
    ));
    assert_near(
        &both
            .transform("phoxi_camera", "bin", 3_000_000_000)
            .unwrap(),
        &moved(0.0),
    );
}

#[test]
fn tf_static_and_camera_info_give_the_extrinsics_and_intrinsics() {
    let s = scan();
    let bag = open(bag_of(&s, &[PLAIN], None));
    let t = bag.static_transform("phoxi_camera", "bin").unwrap();
    for r in 0..4 {
        for c in 0..4 {
            assert!(
                (t.matrix[r][c] - s.camera_to_bin.matrix[r][c]).abs() < 1e-9,
                "{t:?}"
            );
        }
    }
    let e = bag
        .static_transform("phoxi_camera", "world")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("phoxi_camera -> bin_corner -> bin") && e.contains("`world`"),
        "{e}"
    );
    let (k, w, h) = bag
        .camera_info("/phoxi_camera/camera_info", Selection::Index(0))
        .unwrap();
    let want = s.cloud.intrinsics.unwrap();
    assert_eq!(
        (k.fx, k.fy, k.cx, k.cy, w, h),
        (want.fx, want.fy, want.cx, want.cy, want.width, want.height)
    );
}

fn budge(args: &[&str]) -> Result<(String, String), String> {
    let cli = Cli::try_parse_from(core::iter::once("budge").chain(args.iter().copied()))
        .map_err(|e| e.to_string())?;
    let (mut out, mut err) = (Vec::new(), Vec::new());
    run(cli, &mut out, &mut err).map_err(|e| e.to_string())?;
    Ok((
        String::from_utf8(out).unwrap(),
        String::from_utf8(err).unwrap(),
    ))
}

fn write_files(dir: &Path, s: &SyntheticScan) {
    std::fs::write(
        dir.join("bin.toml"),
        "version = 1\n[bin]\nmin = [0.0, 0.0]\nmax = [0.6, 0.4]\nwall_height = 0.15\n",
    )
    .unwrap();
    let m = s.camera_to_bin.matrix;
    std::fs::write(dir.join("t.toml"), format!("version = 1\nmatrix = {m:?}\n")).unwrap();
    write_phoxi_ply_file(
        &dir.join("scan.ply"),
        &s.cloud,
        PlyEncoding::BinaryLittleEndian,
    )
    .unwrap();
}

#[test]
fn plan_from_a_bag_finds_the_clusters_the_ply_gives() {
    let s = scan();
    let dir = tempfile::tempdir().unwrap();
    write_files(dir.path(), &s);
    // A rosbag2 folder: metadata.yaml beside two split files, the cloud in the second.
    let bag_dir = dir.path().join("bag");
    std::fs::create_dir(&bag_dir).unwrap();
    std::fs::write(
        bag_dir.join("metadata.yaml"),
        "rosbag2_bagfile_information:\n  version: 9\n  storage_identifier: mcap\n",
    )
    .unwrap();
    std::fs::write(
        bag_dir.join("bag_0.mcap"),
        write_bag(
            None,
            &[(
                "/tf_static",
                "tf2_msgs/msg/TFMessage",
                TF_DEF,
                vec![tf_static(&s)],
            )],
        ),
    )
    .unwrap();
    std::fs::write(
        bag_dir.join("bag_1.mcap"),
        bag_of(&s, &[PLAIN], Some(mcap::Compression::Zstd)),
    )
    .unwrap();
    let p = |n: &str| dir.path().join(n).display().to_string();
    let (from_ply, _) = budge(&[
        "segment",
        "--cloud",
        &p("scan.ply"),
        "--bin",
        &p("bin.toml"),
        "--extrinsics",
        &p("t.toml"),
        "--camera",
        "280.5,280.5,128.5,96",
    ])
    .unwrap();
    let bag = bag_dir.display().to_string();
    let (from_bag, err) = budge(&[
        "segment",
        "--bag",
        &bag,
        "--topic",
        "/phoxi_camera/pointcloud",
        "--bin",
        &p("bin.toml"),
        "--bin-frame",
        "bin",
        "--camera-info",
        "/phoxi_camera/camera_info",
        // The image windows run only with intrinsics: the CameraInfo's reached the cloud.
        "--method",
        "organised",
    ])
    .unwrap();
    assert!(err.contains("organised neighbour search"), "{err}");
    let a: serde_json::Value = serde_json::from_str(&from_ply).unwrap();
    let b: serde_json::Value = serde_json::from_str(&from_bag).unwrap();
    assert_eq!(
        a["clusters"].as_array().unwrap().len(),
        b["clusters"].as_array().unwrap().len()
    );
    assert!(!a["clusters"].as_array().unwrap().is_empty());
    // The pushes too, with --extrinsics instead of the bag's /tf_static.
    let (plan, _) = budge(&[
        "plan",
        "--bag",
        &bag,
        "--topic",
        "/phoxi_camera/pointcloud",
        "--bin",
        &p("bin.toml"),
        "--extrinsics",
        &p("t.toml"),
        "--policy",
        "free_space",
    ])
    .unwrap();
    assert!(
        plan.contains("free_space") && plan.contains("cluster 0"),
        "{plan}"
    );
    // bag-info lists the topics with counts, sizes, frames and log times, which --stamp takes.
    let (info, _) = budge(&["bag-info", &bag]).unwrap();
    let logged = info
        .lines()
        .find(|l| l.contains("/phoxi_camera/pointcloud"))
        .and_then(|l| l.split("logged ").nth(1))
        .and_then(|l| l.split(' ').next())
        .unwrap();
    assert_eq!(logged, "0.300000000", "{info}");
    let (at_stamp, _) = budge(&[
        "plan",
        "--bag",
        &bag,
        "--topic",
        "/phoxi_camera/pointcloud",
        "--stamp",
        "0.31",
        "--bin",
        &p("bin.toml"),
        "--extrinsics",
        &p("t.toml"),
        "--policy",
        "free_space",
    ])
    .unwrap();
    let untimed = |s: &str| -> String {
        s.lines()
            .filter(|l| !l.starts_with("time (ms)"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(untimed(&at_stamp), untimed(&plan));
    assert!(
        info.contains("/phoxi_camera/pointcloud (sensor_msgs/msg/PointCloud2, cdr): 1 messages"),
        "{info}"
    );
    assert!(
        info.contains(
            "258 x 193, point_step 20, frame `phoxi_camera`, fields z, intensity, x, y, not dense"
        ),
        "{info}"
    );
    assert!(
        info.contains("/tf_static (tf2_msgs/msg/TFMessage, cdr): 2 messages"),
        "{info}"
    );
}

#[test]
fn bad_bags_name_the_file_the_topic_and_the_message() {
    let s = scan();
    let good = bag_of(&s, &[PLAIN, PLAIN], None);
    let bag = open(good.clone());
    let read = |b: &Bag, topic: &str, i: usize| {
        b.point_cloud(topic, Selection::Index(i), Units::Auto)
            .map(|_| ())
            .unwrap_err()
            .to_string()
    };
    let e = read(&bag, "/nope", 0);
    assert!(
        e.starts_with("test.mcap: no topic `/nope`") && e.contains("/phoxi_camera/pointcloud"),
        "{e}"
    );
    let e = read(&bag, "/phoxi_camera/camera_info", 0);
    assert!(e.contains("carries `sensor_msgs/msg/CameraInfo`"), "{e}");
    let e = read(&bag, "/phoxi_camera/pointcloud", 5);
    assert!(e.contains("has 2 messages; --index 5"), "{e}");
    // A message that lies about its sizes: row_step beyond the data.
    let mut lying = point_cloud2(&s.cloud, PLAIN);
    let data_len = s.cloud.width * 20 + 8;
    // row_step is the u32 right before the data's length; find it by value.
    let needle = (data_len as u32).to_le_bytes();
    let at = lying.windows(4).position(|w| w == needle).unwrap();
    lying[at..at + 4].copy_from_slice(&(data_len as u32 * 2).to_le_bytes());
    let b = open(write_bag(
        None,
        &[(
            "/pc",
            "sensor_msgs/msg/PointCloud2",
            POINT_CLOUD2_DEF,
            vec![point_cloud2(&s.cloud, PLAIN), lying],
        )],
    ));
    let e = read(&b, "/pc", 1);
    assert!(
        e.starts_with("test.mcap: topic `/pc` message 1: ") && e.contains("rows of row_step"),
        "{e}"
    );
    // A message cut short.
    let short = point_cloud2(&s.cloud, PLAIN)[..1000].to_vec();
    let b = open(write_bag(
        None,
        &[(
            "/pc",
            "sensor_msgs/msg/PointCloud2",
            POINT_CLOUD2_DEF,
            vec![short],
        )],
    ));
    let e = read(&b, "/pc", 0);
    assert!(e.contains("message 0: the message ends after"), "{e}");
    // A truncated chunk (the file cut in the middle of the data).
    let compressed = bag_of(&s, &[PLAIN, PLAIN], Some(mcap::Compression::Zstd));
    let b = open(compressed[..compressed.len() / 2].to_vec());
    let e = read(&b, "/phoxi_camera/pointcloud", 1);
    assert!(e.contains("malformed MCAP"), "{e}");
    // Not a bag at all.
    let e = Bag::from_files("x.mcap".into(), vec![("x.mcap".into(), b"ply\n".to_vec())])
        .unwrap_err()
        .to_string();
    assert!(e.contains("x.mcap: not an MCAP file"), "{e}");
}

/// The top-level records of an MCAP file: (offset, opcode, body range).
fn top_level_records(b: &[u8]) -> Vec<(usize, u8, core::ops::Range<usize>)> {
    let mut at = 8;
    let mut out = Vec::new();
    while at + 9 <= b.len() {
        let len = u64::from_le_bytes(b[at + 1..at + 9].try_into().unwrap()) as usize;
        out.push((at, b[at], at + 9..at + 9 + len));
        at += 9 + len;
    }
    out
}

/// Three clouds, each in its own zstd chunk, for the compressed-chunk tests.
fn three_zstd_clouds(s: &SyntheticScan) -> Vec<u8> {
    write_bag(
        Some(mcap::Compression::Zstd),
        &[(
            "/pc",
            "sensor_msgs/msg/PointCloud2",
            POINT_CLOUD2_DEF,
            vec![point_cloud2(&s.cloud, PLAIN); 3],
        )],
    )
}

/// A compressed chunk is decompressed only when one of its messages is read: the clouds
/// are listed from the message indexes after their chunks, so a bag whose middle chunk is
/// damaged still gives the first and the last cloud, and reading the middle one names the
/// file, the topic, the message and the chunk.
#[test]
fn only_the_chunk_of_the_message_read_is_decompressed() {
    let s = scan();
    let mut bytes = three_zstd_clouds(&s);
    let chunks: Vec<_> = top_level_records(&bytes)
        .into_iter()
        .filter(|r| r.1 == 0x06)
        .collect();
    assert_eq!(chunks.len(), 3, "one chunk per cloud");
    // The middle chunk's records start with the zstd frame magic: break it.
    let (at, _, body) = chunks[1].clone();
    let name_len = u32::from_le_bytes(bytes[body.start + 28..body.start + 32].try_into().unwrap());
    let stored = body.start + 40 + name_len as usize;
    assert_eq!(bytes[stored..stored + 4], [0x28, 0xb5, 0x2f, 0xfd]);
    bytes[stored..stored + 4].copy_from_slice(b"BAD!");
    let bag = open(bytes);
    for i in [0, 2] {
        let (cloud, _, _) = bag
            .point_cloud("/pc", Selection::Index(i), Units::Auto)
            .unwrap();
        assert_same_points(&cloud, &s.cloud, 0.0);
    }
    let e = bag
        .point_cloud("/pc", Selection::Index(1), Units::Auto)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with(&format!(
            "test.mcap: topic `/pc` message 1: malformed MCAP: the chunk at byte {at} does not decompress: zstd:"
        )),
        "{e}"
    );
}

/// A message index that points past its message is refused when the message is read,
/// naming the chunk, the channel and the offset; the other messages still read.
#[test]
fn a_message_index_pointing_at_no_message_is_refused() {
    let s = scan();
    let mut bytes = three_zstd_clouds(&s);
    let records = top_level_records(&bytes);
    let last_chunk = records.iter().rposition(|r| r.1 == 0x06).unwrap();
    let (_, opcode, index) = records[last_chunk + 1].clone();
    assert_eq!(opcode, 0x07, "a message index follows its chunk");
    // Channel ID, byte length, then (log time, offset): move the offset by one byte.
    let offset_at = index.start + 6 + 8;
    let offset = u64::from_le_bytes(bytes[offset_at..offset_at + 8].try_into().unwrap());
    bytes[offset_at..offset_at + 8].copy_from_slice(&(offset + 1).to_le_bytes());
    let bag = open(bytes);
    assert!(bag
        .point_cloud("/pc", Selection::Index(1), Units::Auto)
        .is_ok());
    let e = bag
        .point_cloud("/pc", Selection::Index(2), Units::Auto)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(&format!(
            "message 2: malformed MCAP: the message index of the chunk at byte {} lists a message of channel 1 at offset {}, which holds none",
            records[last_chunk].0,
            offset + 1
        )),
        "{e}"
    );
}

/// Bags written without message indexes or summary (a recorder that died, or a writer that
/// writes none): each compressed chunk is decompressed while listing, its channels read from
/// inside it; the clouds and the topic list are the same as from the indexed bag.
#[test]
fn compressed_bags_without_indexes_list_their_chunks_by_decompressing() {
    let s = scan();
    for compression in [mcap::Compression::Zstd, mcap::Compression::Lz4] {
        let topics = [(
            "/pc",
            "sensor_msgs/msg/PointCloud2",
            POINT_CLOUD2_DEF,
            vec![
                (1, point_cloud2(&s.cloud, PLAIN)),
                (2, point_cloud2(&s.cloud, PLAIN)),
            ],
        )];
        let plain = write_bag_with(
            mcap::WriteOptions::new()
                .compression(Some(compression))
                .chunk_size(Some(64 << 10))
                .emit_message_indexes(false)
                .emit_summary_records(false)
                .emit_summary_offsets(false),
            &topics,
        );
        let ids = top_level_records(&plain);
        assert!(
            ids.iter().all(|r| r.1 != 0x07 && r.1 != 0x04),
            "no index, no summary channel"
        );
        let bag = open(plain);
        let info = bag.info().unwrap();
        assert_eq!(info.len(), 1);
        assert_eq!(info[0].count, 2);
        let (cloud, _, logged) = bag
            .point_cloud("/pc", Selection::Index(1), Units::Auto)
            .unwrap();
        assert_eq!(logged, 2);
        assert_same_points(&cloud, &s.cloud, 0.0);
    }
}

/// The fuzz target's first finding (`fuzz/seeds/bag/zstd-record-claims-exabytes.mcap`): a
/// zstd chunk whose first record declares a length of about 8 EB. The mcap crate sized its
/// buffer by it before decompressing and the process aborted; now the chunk is decompressed
/// to its declared size (bounded by what its compressed bytes can hold) and the record
/// refused against the bytes the chunk holds.
#[test]
fn a_record_claiming_more_than_its_chunk_can_hold_is_refused() {
    let bytes = include_bytes!("../../fuzz/seeds/bag/zstd-record-claims-exabytes.mcap");
    let e = budge_host::io::bag::read_point_cloud_bytes(bytes, "/points", 0)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bag.mcap: topic `/points` message 0: malformed MCAP: the chunk at byte 45 holds a record of 8070454032646275088 bytes where 6473 remain"),
        "{e}"
    );
}

/// The fuzz target's second finding (`fuzz/seeds/bag/header-string-claims-3gb.mcap`): a
/// header record whose profile string declares 3.2 GB, which the mcap crate reserved before
/// reading it. Only schema, channel and message records are parsed now, their fields
/// checked against the record first.
#[test]
fn a_record_string_longer_than_its_record_is_not_allocated() {
    let bytes = include_bytes!("../../fuzz/seeds/bag/header-string-claims-3gb.mcap");
    let e = budge_host::io::bag::read_point_cloud_bytes(bytes, "/points", 0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("bag.mcap: "), "{e}");
    assert!(e.contains("malformed MCAP"), "{e}");
}

/// The fuzz target's third finding (`fuzz/seeds/bag/plain-chunk-record-overruns.mcap`): an
/// uncompressed chunk whose record runs past the chunk's end, which underflowed the mcap
/// crate's count of the chunk's bytes; the chunk is refused, naming its offset.
#[test]
fn a_record_running_past_its_uncompressed_chunk_is_refused() {
    let bytes = include_bytes!("../../fuzz/seeds/bag/plain-chunk-record-overruns.mcap");
    let e = budge_host::io::bag::read_point_cloud_bytes(bytes, "/points", 0)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bag.mcap: ") && e.contains("malformed MCAP: the chunk at byte "),
        "{e}"
    );
}

/// The fuzz target's fourth finding (`fuzz/seeds/bag/truncated-chunk-record-overruns.mcap`):
/// the third finding's underflow in a file that ends inside the chunk. The crate streams a
/// chunk's records before it finds the file short, so it counted a 9-byte record against
/// the chunk's 5 declared bytes; the records present of a chunk cut short are checked too.
#[test]
fn a_record_running_past_a_truncated_uncompressed_chunk_is_refused() {
    let bytes = include_bytes!("../../fuzz/seeds/bag/truncated-chunk-record-overruns.mcap");
    let e = budge_host::io::bag::read_point_cloud_bytes(bytes, "/points", 0)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bag.mcap: ")
            && e.contains(
                "malformed MCAP: the chunk at byte 45 holds a record of 9 bytes where 5 remain"
            ),
        "{e}"
    );
}

/// Small bags for the fuzz target's seeds (`fuzz/seeds/bag`), topic `/points`; written only
/// when `BUDGE_FUZZ_SEEDS` names the folder:
/// `BUDGE_FUZZ_SEEDS=fuzz/seeds/bag cargo test --release -p budge-host --test bag`.
#[test]
fn fuzz_seed_bags() {
    let s = render(&ten_boxes(), BIN, 16, 12, 17.0, 1.0, 0.0002, 3);
    let bags = [
        ("plain.mcap", None, PLAIN),
        (
            "zstd-float64.mcap",
            Some(mcap::Compression::Zstd),
            Layout {
                float64: true,
                ..PLAIN
            },
        ),
        (
            "lz4-bigendian.mcap",
            Some(mcap::Compression::Lz4),
            Layout {
                big_endian: true,
                ..PLAIN
            },
        ),
    ];
    for (name, compression, layout) in bags {
        let bytes = write_bag(
            compression,
            &[(
                "/points",
                "sensor_msgs/msg/PointCloud2",
                POINT_CLOUD2_DEF,
                vec![point_cloud2(&s.cloud, layout)],
            )],
        );
        // Each seed reads: the fuzz target starts from valid bags.
        budge_host::io::bag::read_point_cloud_bytes(&bytes, "/points", 0).unwrap();
        if let Ok(dir) = std::env::var("BUDGE_FUZZ_SEEDS") {
            std::fs::write(Path::new(&dir).join(name), &bytes).unwrap();
        }
    }
}
