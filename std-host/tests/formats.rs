//! Files as other tools write them: depth PNGs (Open3D, librealsense, OpenCV: 16-bit grey,
//! `depth_scale` units per metre), float TIFFs in metres, PCL's organised PLY (`obj_info
//! num_cols / num_rows` and a `range_grid`), and formats recognised by their magic bytes
//! whatever the file is called.

use std::io::Cursor;

use budge_host::cloud::Cloud;
use budge_host::io::pcd::{write_pcd, PcdEncoding};
use budge_host::io::png::write_gray16_png;
use budge_host::io::tiff::{write_gray_f32_tiff, Pinhole};
use budge_host::io::{read_scan, read_scan_bytes, ReadError, ScanFormat, ScanOptions, Units};

const PINHOLE: Pinhole = Pinhole::ideal(50.0, 52.0, 7.5, 4.5);
const W: usize = 16;
const H: usize = 10;

/// Depth of pixel (u, v), metres: a tilted plane about 1.1 m away; every 7th pixel is a hole.
fn depth_m(u: usize, v: usize) -> Option<f64> {
    ((v * W + u) % 7 != 3).then_some(1.1 + 0.002 * u as f64 - 0.001 * v as f64)
}

fn options() -> ScanOptions {
    ScanOptions {
        pinhole: Some(PINHOLE),
        ..ScanOptions::default()
    }
}

/// The deprojected point of pixel (u, v) at depth z.
fn expected_point(u: usize, v: usize, z: f64) -> [f64; 3] {
    [
        (u as f64 - PINHOLE.cx) * z / PINHOLE.fx,
        (v as f64 - PINHOLE.cy) * z / PINHOLE.fy,
        z,
    ]
}

fn assert_plane(cloud: &Cloud, tol: f64) {
    assert_eq!((cloud.width, cloud.height), (W, H));
    for v in 0..H {
        for u in 0..W {
            let p = cloud.points_cam[v * W + u];
            match (depth_m(u, v), p) {
                (None, None) => {}
                (Some(z), Some(p)) => {
                    let e = expected_point(u, v, z);
                    for k in 0..3 {
                        assert!(
                            (f64::from(p[k]) - e[k]).abs() <= tol,
                            "pixel ({u}, {v}): {p:?} vs {e:?}"
                        );
                    }
                }
                (z, p) => panic!("pixel ({u}, {v}): expected {z:?}, read {p:?}"),
            }
        }
    }
}

fn png_depth(units_per_m: f64) -> Vec<u8> {
    let mut values = Vec::new();
    for v in 0..H {
        for u in 0..W {
            values.push(depth_m(u, v).map_or(0, |z| (z * units_per_m).round() as u16));
        }
    }
    let mut bytes = Vec::new();
    write_gray16_png(&mut bytes, W, H, &values).unwrap();
    bytes
}

#[test]
fn a_16_bit_depth_png_in_millimetres_deprojects_like_a_tiff() {
    let cloud = read_scan_bytes(&png_depth(1000.0), None, &options()).unwrap();
    // Millimetre quantisation: half a millimetre in z, scaled into x and y.
    assert_plane(&cloud, 6e-4);
    assert!(cloud.intrinsics.is_some());
}

#[test]
fn depth_scale_sets_the_units_per_metre_of_integer_images() {
    // RealSense L515 style: quarter millimetres.
    let bytes = png_depth(4000.0);
    let o = ScanOptions {
        depth_scale: Some(4000.0),
        ..options()
    };
    assert_plane(&read_scan_bytes(&bytes, None, &o).unwrap(), 2e-4);
    // Read as millimetres it is four times too far: the scale is not guessed.
    let far = read_scan_bytes(&bytes, None, &options()).unwrap();
    let z = far.points_cam.iter().flatten().next().unwrap()[2];
    assert!(z > 4.0, "{z}");
    let bad = ScanOptions {
        depth_scale: Some(0.0),
        ..options()
    };
    let e = read_scan_bytes(&bytes, None, &bad).unwrap_err();
    assert!(e.to_string().contains("depth scale 0"), "{e}");
}

fn float_tiff(scale: f64) -> Vec<u8> {
    let mut values = Vec::new();
    for v in 0..H {
        for u in 0..W {
            values.push(depth_m(u, v).map_or(0.0, |z| (z * scale) as f32));
        }
    }
    let mut c = Cursor::new(Vec::new());
    write_gray_f32_tiff(&mut c, W, H, &values).unwrap();
    c.into_inner()
}

#[test]
fn float_tiffs_in_metres_or_millimetres_are_read_with_units_or_by_the_median() {
    for (scale, units) in [
        (1.0, Units::Metres),
        (1.0, Units::Auto),
        (1000.0, Units::Millimetres),
        (1000.0, Units::Auto),
    ] {
        let o = ScanOptions { units, ..options() };
        let cloud = read_scan_bytes(&float_tiff(scale), None, &o).unwrap();
        assert_plane(&cloud, 1e-5);
    }
    // A metre TIFF forced to millimetres is a thousand times too near: units are honoured.
    let o = ScanOptions {
        units: Units::Millimetres,
        ..options()
    };
    let near = read_scan_bytes(&float_tiff(1.0), None, &o).unwrap();
    assert!(near.points_cam.iter().flatten().all(|p| p[2] < 0.01));
}

/// PCL's organised PLY as `pcl::PLYWriter` writes it without a camera element: valid points
/// only as vertices, the raster in `obj_info`, one `range_grid` cell per pixel.
fn pcl_organised_ply() -> String {
    let mut vertices = Vec::new();
    let mut grid = Vec::new();
    for v in 0..H {
        for u in 0..W {
            match depth_m(u, v) {
                Some(z) => {
                    let p = expected_point(u, v, z);
                    grid.push(format!("1 {}", vertices.len()));
                    vertices.push(format!("{} {} {} 128", p[0], p[1], p[2]));
                }
                None => grid.push("0".to_owned()),
            }
        }
    }
    format!(
        "ply\nformat ascii 1.0\ncomment PCL generated\nobj_info is_cyberware_data 0\nobj_info is_mesh 0\nobj_info is_warped 0\nobj_info is_interlaced 0\nobj_info num_cols {W}\nobj_info num_rows {H}\nobj_info echo_rgb_offset_x 0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nproperty uchar intensity\nelement face 0\nproperty list uchar int vertex_indices\nelement range_grid {}\nproperty list uchar int vertex_indices\nend_header\n{}\n{}\n",
        vertices.len(),
        W * H,
        vertices.join("\n"),
        grid.join("\n")
    )
}

#[test]
fn pcl_organised_ply_keeps_its_raster() {
    let text = pcl_organised_ply();
    let cloud = read_scan_bytes(text.as_bytes(), None, &ScanOptions::default()).unwrap();
    assert!(cloud.is_organised());
    assert_plane(&cloud, 1e-5);
    // With intrinsics it is an organised scan the image-window search can use.
    let cloud = read_scan_bytes(text.as_bytes(), None, &options()).unwrap();
    assert_eq!(
        cloud.intrinsics.map(|k| (k.width, k.height)),
        Some((16, 10))
    );
    // A grid cell naming a vertex that does not exist is refused.
    let bad = text.replacen("\n1 0\n", "\n1 999\n", 1);
    let e = read_scan_bytes(bad.as_bytes(), None, &ScanOptions::default()).unwrap_err();
    assert!(e.to_string().contains("names vertex 999"), "{e}");
}

#[test]
fn the_format_comes_from_the_magic_bytes_not_the_name() {
    let dir = tempfile::tempdir().unwrap();
    let cloud = Cloud {
        width: 3,
        height: 1,
        points_cam: vec![
            Some([0.1, 0.2, 1.0]),
            Some([0.2, 0.2, 1.0]),
            Some([0.3, 0.2, 1.1]),
        ],
        ..Cloud::default()
    };
    let mut c = Cursor::new(Vec::new());
    write_pcd(&mut c, &cloud, PcdEncoding::Binary).unwrap();
    let pcd = c.into_inner();
    assert_eq!(ScanFormat::sniff(&pcd), Some(ScanFormat::Pcd));
    // A PCD named .ply reads as the PCD it is.
    let named_ply = dir.path().join("scan.ply");
    std::fs::write(&named_ply, &pcd).unwrap();
    let read = read_scan(&named_ply, &ScanOptions::default()).unwrap();
    assert_eq!(read.points_cam, cloud.points_cam);
    // A broken PCD named .ply: the error names both formats.
    std::fs::write(&named_ply, &pcd[..pcd.len() - 5]).unwrap();
    let e = read_scan(&named_ply, &ScanOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("scan.ply") && e.contains("content is PCD although its name says PLY"),
        "{e}"
    );
    // A PNG named .tif is a PNG.
    let named_tif = dir.path().join("depth.tif");
    std::fs::write(&named_tif, png_depth(1000.0)).unwrap();
    assert_plane(&read_scan(&named_tif, &options()).unwrap(), 6e-4);
    // Bytes of no known format: named by their start.
    let e = read_scan_bytes(b"\x00\x01garbage", None, &options()).unwrap_err();
    assert!(matches!(e, ReadError::UnknownFormat { .. }));
    assert!(e.to_string().contains(r"`\x00\x01garbag`"), "{e}");
    // An MCAP bag is pointed to --bag.
    let e = read_scan_bytes(b"\x89MCAP0\r\n....", None, &options()).unwrap_err();
    assert!(e.to_string().contains("--bag"), "{e}");
    // A depth image without intrinsics says what it needs.
    let e = read_scan_bytes(&png_depth(1000.0), None, &ScanOptions::default()).unwrap_err();
    assert!(matches!(e, ReadError::NeedsIntrinsics), "{e}");
    // PCD headers that start with VERSION (no comment line) are PCD too.
    assert_eq!(
        ScanFormat::sniff(b"VERSION 0.7\nFIELDS x y z\n"),
        Some(ScanFormat::Pcd)
    );
    assert_eq!(
        ScanFormat::sniff(b"MM\x00*...."),
        Some(ScanFormat::DepthTiff)
    );
}
