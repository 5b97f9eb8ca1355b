//! Lens distortion: OpenCV's model checked against OpenCV 5.1's own numbers, depth-map
//! deprojection through it, and the intrinsics file's `distortion` entry.

use budge_host::io::config::read_intrinsics_file;
use budge_host::io::lens::Distortion;
use budge_host::io::tiff::{deproject, Pinhole};

const FX: f64 = 1122.0;
const CX: f64 = 516.0;
const CY: f64 = 386.0;
const FIVE: [f64; 5] = [-0.08, 0.11, 4e-4, -2e-4, -0.03];
const TWELVE: [f64; 12] = [
    -0.08, 0.11, 4e-4, -2e-4, -0.03, 0.01, -0.02, 0.005, 1e-3, -2e-3, 5e-4, 1e-4,
];
const POINTS: [(f64, f64); 3] = [(0.3, -0.2), (-0.41, 0.33), (0.05, 0.02)];

/// `cv2.projectPoints` of POINTS (z = 1) with K = [1122 0 516; 0 1122 386; 0 0 1].
const OPENCV_FIVE: [(f64, f64); 3] = [
    (849.579494094, 163.652566604),
    (62.32565666395976, 751.2268075924226),
    (572.0861614970634, 408.4360264228253),
];
const OPENCV_TWELVE: [(f64, f64); 3] = [
    (849.3630581735324, 163.94364099764505),
    (63.07179829115154, 750.9018280348732),
    (572.087779374583, 408.4370074462512),
];

#[test]
fn the_forward_model_matches_opencv_and_undistortion_inverts_it() {
    for (coeffs, opencv) in [(&FIVE[..], OPENCV_FIVE), (&TWELVE[..], OPENCV_TWELVE)] {
        let d = Distortion::from_opencv(coeffs).unwrap();
        for ((x, y), (u, v)) in POINTS.into_iter().zip(opencv) {
            let (xd, yd) = d.distort(x, y);
            let (pu, pv) = (CX + FX * xd, CY + FX * yd);
            assert!(
                (pu - u).abs() < 1e-6 && (pv - v).abs() < 1e-6,
                "{coeffs:?}: ({x}, {y}) -> ({pu}, {pv}), OpenCV ({u}, {v})"
            );
            let (ux, uy) = d.undistort((u - CX) / FX, (v - CY) / FX).unwrap();
            assert!(
                (ux - x).abs() < 1e-9 && (uy - y).abs() < 1e-9,
                "({ux}, {uy})"
            );
        }
    }
}

#[test]
fn a_distorted_depth_map_deprojects_to_points_that_reproject_onto_their_pixels() {
    let (w, h) = (64usize, 48usize);
    // A 64 x 48 sensor with a wide field (fx = 40 px): corners at |x| ~ 0.8, strong distortion.
    let pinhole = Pinhole {
        distortion: Distortion::from_opencv(&FIVE).unwrap(),
        ..Pinhole::ideal(40.0, 40.0, 31.5, 23.5)
    };
    let depth: Vec<f32> = (0..w * h).map(|i| 900.0 + (i % 7) as f32).collect();
    let cloud = deproject(w, h, &depth, &pinhole).unwrap();
    let ideal = deproject(w, h, &depth, &Pinhole::ideal(40.0, 40.0, 31.5, 23.5)).unwrap();
    let mut moved = 0;
    for (i, p) in cloud.points_cam.iter().enumerate() {
        let p = p.expect("every pixel inverts within this field");
        let (u, v) = ((i % w) as f64, (i / w) as f64);
        let z = f64::from(p[2]);
        assert_eq!(
            p[2],
            (f64::from(depth[i]) * 1e-3) as f32,
            "depth along the axis is kept"
        );
        let (xd, yd) = pinhole
            .distortion
            .distort(f64::from(p[0]) / z, f64::from(p[1]) / z);
        let (pu, pv) = (31.5 + 40.0 * xd, 23.5 + 40.0 * yd);
        // f32 output: 1e-7 relative of ~1 m is well under 1e-4 px here.
        assert!(
            (pu - u).abs() < 1e-4 && (pv - v).abs() < 1e-4,
            "pixel ({u}, {v}) -> ({pu}, {pv})"
        );
        if ideal.points_cam[i] != Some(p) {
            moved += 1;
        }
    }
    assert!(moved > w * h / 2, "distortion changed only {moved} points");
}

#[test]
fn an_ideal_pinhole_deprojects_by_the_plain_formula() {
    let (w, h) = (5usize, 3usize);
    let depth: Vec<f32> = (0..w * h).map(|i| 1000.0 + i as f32).collect();
    let k = Pinhole::ideal(1122.0, 1121.0, 2.0, 1.0);
    let cloud = deproject(w, h, &depth, &k).unwrap();
    for (i, p) in cloud.points_cam.iter().enumerate() {
        let z = f64::from(depth[i]) * 1e-3;
        let x = ((i % w) as f64 - 2.0) / 1122.0 * z;
        let y = ((i / w) as f64 - 1.0) / 1121.0 * z;
        assert_eq!(*p, Some([x as f32, y as f32, z as f32]));
    }
}

#[test]
fn undistortion_refuses_where_the_model_folds() {
    // Strong barrel distortion folds over: beyond the fold no undistorted point maps there.
    let d = Distortion::from_opencv(&[-0.5, 0.0, 0.0, 0.0]).unwrap();
    assert!(d.undistort(2.0, 0.0).is_none());
    assert!(d.undistort(0.1, 0.0).is_some());
}

fn intrinsics(text: &str) -> Result<Pinhole, String> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("intrinsics.toml");
    std::fs::write(&path, text).unwrap();
    read_intrinsics_file(&path).map_err(|e| e.to_string())
}

#[test]
fn the_intrinsics_file_reads_distortion_in_opencv_order_and_refuses_bad_vectors() {
    let head = "version = 1\nfx = 1122.0\nfy = 1122.0\ncx = 516.0\ncy = 386.0\n";
    let k = intrinsics(head).unwrap();
    assert!(k.distortion.is_none());
    let k = intrinsics(&format!(
        "{head}distortion = [-0.08, 0.11, 0.0004, -0.0002, -0.03]\n"
    ))
    .unwrap();
    assert_eq!(k.distortion.k, [-0.08, 0.11, -0.03, 0.0, 0.0, 0.0]);
    assert_eq!(k.distortion.p, [4e-4, -2e-4]);
    for (bad, says) in [
        ("[0.1, 0.2, 0.3]", "3 distortion coefficients"),
        (
            "[0.1, 0.2, 0.0, 0.0, 0.0, 0.0]",
            "6 distortion coefficients",
        ),
        ("[nan, 0.0, 0.0, 0.0]", "not finite"),
        (
            "[0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.01, 0.0]",
            "tilted-sensor",
        ),
    ] {
        let e = intrinsics(&format!("{head}distortion = {bad}\n")).unwrap_err();
        assert!(
            e.contains(says) && e.contains("intrinsics.toml"),
            "{bad}: {e}"
        );
    }
}
