//! Round trips through the writers and readers on files the test writes itself, and one
//! malformed file per error the readers promise.

use std::io::Cursor;

use budge_host::cloud::{Cloud, Intrinsics};
use budge_host::io::pcd::{read_pcd, write_pcd, PcdEncoding};
use budge_host::io::ply::{read_ply, write_phoxi_ply, PlyEncoding};
use budge_host::io::tiff::{read_depth_tiff, write_depth_tiff, Pinhole};
use budge_host::io::{ReadError, Units};

const PINHOLE: Pinhole = Pinhole::ideal(50.0, 52.0, 7.5, 4.5);

/// An organised 16 x 10 cloud rendered from a tilted plane 1.1 m away, every 7th pixel invalid.
fn organised() -> Cloud {
    let (w, h) = (16, 10);
    let mut pts = Vec::new();
    for v in 0..h {
        for u in 0..w {
            if (v * w + u) % 7 == 3 {
                pts.push(None);
                continue;
            }
            let z = 1.1 + 0.002 * u as f64 - 0.001 * v as f64;
            let x = (u as f64 - PINHOLE.cx) * z / PINHOLE.fx;
            let y = (v as f64 - PINHOLE.cy) * z / PINHOLE.fy;
            pts.push(Some([x as f32, y as f32, z as f32]));
        }
    }
    Cloud {
        width: w,
        height: h,
        normals_cam: Some(vec![[0.0, 0.0, -1.0]; w * h]),
        confidence: Some((0..w * h).map(|i| i as f32 * 0.5).collect()),
        points_cam: pts,
        intrinsics: Some(Intrinsics {
            width: w as u32,
            height: h as u32,
            fx: PINHOLE.fx,
            fy: PINHOLE.fy,
            cx: PINHOLE.cx,
            cy: PINHOLE.cy,
        }),
    }
}

fn assert_close(a: &Cloud, b: &Cloud, tol: f32) {
    assert_eq!((a.width, a.height), (b.width, b.height));
    assert_eq!(a.points_cam.len(), b.points_cam.len());
    for (i, (p, q)) in a.points_cam.iter().zip(&b.points_cam).enumerate() {
        match (p, q) {
            (None, None) => {}
            (Some(p), Some(q)) => {
                for k in 0..3 {
                    assert!((p[k] - q[k]).abs() <= tol, "point {i}: {p:?} vs {q:?}");
                }
            }
            _ => panic!("validity differs at pixel {i}: {p:?} vs {q:?}"),
        }
    }
}

#[test]
fn phoxi_ply_round_trips_in_both_encodings() {
    let c = organised();
    for enc in [PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian] {
        let mut buf = Vec::new();
        write_phoxi_ply(&mut buf, &c, enc).unwrap();
        let text_head = String::from_utf8_lossy(&buf[..200]);
        assert!(text_head.contains("Photoneo PLY PointCloud ( Width = 16; Height = 10)"));
        let back = read_ply(&buf).unwrap();
        // mm -> m -> mm in f32: within a micrometre.
        assert_close(&c, &back, 1e-6);
        assert_eq!(back.intrinsics, c.intrinsics);
        assert_eq!(back.normals_cam, c.normals_cam);
        assert_eq!(back.confidence, c.confidence);
        assert_eq!(back.valid_count(), c.valid_count());
    }
}

#[test]
fn plain_ply_is_unorganised_and_units_are_guessed() {
    let text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n\
                100 200 1000\n0 0 0\n-100 50 1200\n";
    let c = read_ply(text.as_bytes()).unwrap();
    assert_eq!((c.width, c.height), (2, 1), "the (0,0,0) point is dropped");
    assert_eq!(c.points_cam[0], Some([0.1, 0.2, 1.0]));
    let metres = text
        .replace("100 200 1000", "0.1 0.2 1.0")
        .replace("-100 50 1200", "-0.1 0.05 1.2");
    let c = read_ply(metres.as_bytes()).unwrap();
    assert_eq!(c.points_cam[1], Some([-0.1, 0.05, 1.2]));
    let c = budge_host::io::ply::read_ply_with_units(text.as_bytes(), Units::Metres).unwrap();
    assert_eq!(c.points_cam[0], Some([100.0, 200.0, 1000.0]));
}

#[test]
fn pcd_round_trips_in_all_three_encodings() {
    let c = organised();
    for enc in [
        PcdEncoding::Ascii,
        PcdEncoding::Binary,
        PcdEncoding::BinaryCompressed,
    ] {
        let mut buf = Cursor::new(Vec::new());
        write_pcd(&mut buf, &c, enc).unwrap();
        let back = budge_host::io::pcd::read_pcd_with_units(buf.get_ref(), Units::Metres)
            .unwrap_or_else(|e| panic!("{enc:?}: {e}"));
        let tol = if enc == PcdEncoding::Ascii { 1e-6 } else { 0.0 };
        assert_close(&c, &back, tol);
    }
}

#[test]
fn depth_tiff_round_trips_through_deprojection() {
    let c = organised();
    let mut buf = Cursor::new(Vec::new());
    write_depth_tiff(&mut buf, &c).unwrap();
    let back = read_depth_tiff(buf.get_ref(), &PINHOLE).unwrap();
    assert_close(&c, &back, 2e-6);
    assert_eq!(back.intrinsics, c.intrinsics);
}

fn binary_ply() -> Vec<u8> {
    let mut buf = Vec::new();
    write_phoxi_ply(&mut buf, &organised(), PlyEncoding::BinaryLittleEndian).unwrap();
    buf
}

#[test]
fn truncated_binary_ply_says_the_header_lies() {
    let buf = binary_ply();
    let err = read_ply(&buf[..buf.len() - 40]).unwrap_err();
    assert!(matches!(err, ReadError::Truncated { .. }), "{err}");
    assert!(err.to_string().contains("lies about its size"), "{err}");
}

#[test]
fn truncated_ascii_ply_is_malformed() {
    let mut buf = Vec::new();
    write_phoxi_ply(&mut buf, &organised(), PlyEncoding::Ascii).unwrap();
    let err = read_ply(&buf[..buf.len() / 2]).unwrap_err();
    assert!(matches!(err, ReadError::Ply(_)), "{err}");
}

#[test]
fn ply_raster_comment_that_disagrees_with_the_vertex_count_is_refused() {
    let text = "ply\nformat ascii 1.0\ncomment Photoneo PLY PointCloud ( Width = 4; Height = 4)\n\
                element vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n4 5 6\n";
    let err = read_ply(text.as_bytes()).unwrap_err();
    assert!(
        matches!(
            err,
            ReadError::RasterMismatch {
                expected: 16,
                found: 2,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn ply_without_z_is_refused() {
    let text = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n";
    let err = read_ply(text.as_bytes()).unwrap_err();
    assert!(err.to_string().contains("`z`"), "{err}");
}

#[test]
fn ply_of_only_invalid_pixels_is_empty() {
    let text = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n0 0 0\n";
    assert!(matches!(read_ply(text.as_bytes()), Err(ReadError::Empty)));
}

#[test]
fn not_a_ply_is_malformed() {
    assert!(matches!(
        read_ply(b"solid cube\nfacet"),
        Err(ReadError::Ply(_))
    ));
    assert!(matches!(read_ply(b""), Err(ReadError::Ply(_))));
}

fn pcd_bytes(enc: PcdEncoding) -> Vec<u8> {
    let mut buf = Cursor::new(Vec::new());
    write_pcd(&mut buf, &organised(), enc).unwrap();
    buf.into_inner()
}

#[test]
fn truncated_binary_pcd_says_the_header_lies() {
    let buf = pcd_bytes(PcdEncoding::Binary);
    let err = read_pcd(&buf[..buf.len() - 5]).unwrap_err();
    assert!(matches!(err, ReadError::Truncated { .. }), "{err}");
}

#[test]
fn compressed_pcd_with_a_lying_size_is_refused() {
    let mut buf = pcd_bytes(PcdEncoding::BinaryCompressed);
    let data = buf
        .windows(22)
        .position(|w| w == b"DATA binary_compressed")
        .unwrap()
        + 23;
    // Uncompressed size field: claim one byte more than the points need.
    let mut size = u32::from_le_bytes(buf[data + 4..data + 8].try_into().unwrap());
    size += 1;
    buf[data + 4..data + 8].copy_from_slice(&size.to_le_bytes());
    let err = read_pcd(&buf).unwrap_err();
    assert!(matches!(err, ReadError::Invalid(_)), "{err}");
    // Compressed size larger than the file.
    let mut buf = pcd_bytes(PcdEncoding::BinaryCompressed);
    buf[data..data + 4].copy_from_slice(&u32::MAX.to_le_bytes());
    let err = read_pcd(&buf).unwrap_err();
    assert!(matches!(err, ReadError::Truncated { .. }), "{err}");
}

#[test]
fn pcd_header_with_more_points_than_lines_is_refused() {
    let text = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 100000\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 100000\nDATA ascii\n1 2 3\n";
    let err = read_pcd(text.as_bytes()).unwrap_err();
    assert!(matches!(err, ReadError::Truncated { .. }), "{err}");
}

#[test]
fn pcd_without_z_is_refused() {
    let text = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2\n";
    let err = read_pcd(text.as_bytes()).unwrap_err();
    assert!(err.to_string().contains("`z`"), "{err}");
}

#[test]
fn garbage_and_truncated_tiff_are_malformed() {
    assert!(matches!(
        read_depth_tiff(b"II*\0garbage", &PINHOLE),
        Err(ReadError::Tiff(_))
    ));
    let mut buf = Cursor::new(Vec::new());
    write_depth_tiff(&mut buf, &organised()).unwrap();
    let bytes = buf.into_inner();
    assert!(read_depth_tiff(&bytes[..bytes.len() / 3], &PINHOLE).is_err());
}

#[test]
fn bad_intrinsics_are_refused() {
    let mut buf = Cursor::new(Vec::new());
    write_depth_tiff(&mut buf, &organised()).unwrap();
    let bad = Pinhole { fx: 0.0, ..PINHOLE };
    assert!(matches!(
        read_depth_tiff(buf.get_ref(), &bad),
        Err(ReadError::Invalid(_))
    ));
}

#[test]
fn confidence_map_drops_weak_pixels() {
    use budge_host::io::tiff::{apply_confidence, read_gray_tiff, write_gray_f32_tiff};
    let mut c = organised();
    let (w, h) = (c.width, c.height);
    let conf: Vec<f32> = (0..w * h)
        .map(|i| if i % 5 == 0 { 0.1 } else { 0.9 })
        .collect();
    let mut buf = Cursor::new(Vec::new());
    write_gray_f32_tiff(&mut buf, w, h, &conf).unwrap();
    let (rw, rh, back) = read_gray_tiff(buf.get_ref()).unwrap();
    assert_eq!((rw, rh), (w, h));
    assert_eq!(back, conf);
    let valid_weak = c
        .points_cam
        .iter()
        .enumerate()
        .filter(|(i, p)| p.is_some() && i % 5 == 0)
        .count();
    let before = c.valid_count();
    let dropped = apply_confidence(&mut c, rw, rh, back, 0.5).unwrap();
    assert_eq!(dropped, valid_weak);
    assert_eq!(c.valid_count(), before - valid_weak);
    let mut small = organised();
    assert!(matches!(
        apply_confidence(&mut small, 3, 3, vec![1.0; 9], 0.5),
        Err(ReadError::RasterMismatch { .. })
    ));
}

/// Regression (tiff fuzz target): a one-row depth map with an invalid pixel read as an
/// unorganised cloud holding a hole, against `Cloud`'s invariant. It is refused now.
#[test]
fn a_one_row_depth_map_is_refused() {
    let mut bytes = Cursor::new(Vec::new());
    budge_host::io::tiff::write_gray_f32_tiff(&mut bytes, 3, 1, &[800.0, 0.0, 810.0]).unwrap();
    let pinhole = Pinhole::ideal(1000.0, 1000.0, 1.0, 0.0);
    assert!(matches!(
        read_depth_tiff(bytes.get_ref(), &pinhole),
        Err(ReadError::Unsupported(_))
    ));
}

/// A file is read as it is decoded, a block of rows at a time: it reads as its bytes do,
/// rasters over several blocks with normals and confidence or without, binary or ASCII,
/// and a truncated file still says its header lies.
#[test]
fn ply_files_read_as_their_bytes_do() {
    use budge_host::io::ply::{read_ply_file, read_ply_with_units};
    use budge_host::io::{read_scan, ScanOptions};
    let (w, h) = (130, 90); // 11 700 pixels: more than one block of 8192 rows
    let mut cloud = Cloud {
        width: w,
        height: h,
        points_cam: (0..w * h)
            .map(|i| (i % 11 != 4).then(|| [i as f32 * 1e-4, -0.01, 1.0 + i as f32 * 1e-6]))
            .collect(),
        normals_cam: Some(vec![[0.0, 0.6, -0.8]; w * h]),
        confidence: Some((0..w * h).map(|i| (i % 13) as f32).collect()),
        intrinsics: None,
    };
    let dir = tempfile::tempdir().unwrap();
    for with_channels in [true, false] {
        if !with_channels {
            cloud.normals_cam = None;
            cloud.confidence = None;
        }
        for enc in [PlyEncoding::BinaryLittleEndian, PlyEncoding::Ascii] {
            let mut bytes = Vec::new();
            write_phoxi_ply(&mut bytes, &cloud, enc).unwrap();
            let path = dir.path().join("scan.ply");
            std::fs::write(&path, &bytes).unwrap();
            let from_bytes = read_ply_with_units(&bytes, Units::Auto).unwrap();
            assert_eq!(read_ply_file(&path, Units::Auto).unwrap(), from_bytes);
            assert_eq!(
                read_scan(&path, &ScanOptions::default()).unwrap(),
                from_bytes
            );
            assert_eq!(from_bytes.points_cam.len(), w * h);
            if enc == PlyEncoding::BinaryLittleEndian {
                std::fs::write(&path, &bytes[..bytes.len() - 100]).unwrap();
                let err = read_scan(&path, &ScanOptions::default())
                    .unwrap_err()
                    .to_string();
                assert!(
                    err.contains("scan.ply") && err.contains("declares"),
                    "{err}"
                );
            }
        }
    }
}
