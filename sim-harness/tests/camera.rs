//! The overhead camera on a known box: depth, footprint, labels, and the host reading the files.

use budge_sim::camera::{write_scan, Camera, PixelLabel, PHOXI_INTRINSICS};
use budge_sim::objects::{Library, ShapeSpec};
use budge_sim::state::{BinSpec, HeapState, ObjectState};

const CAM_HEIGHT: f32 = 0.8;
const HALF: [f32; 3] = [0.03, 0.02, 0.015];

fn box_heap() -> (HeapState, Vec<budge_sim::objects::ObjectShape>) {
    let lib = Library::bundled().unwrap();
    let spec = ShapeSpec::Cuboid { half_extents: HALF };
    let mut state = HeapState::new(BinSpec::default(), 0);
    state.objects.push(ObjectState::placed(
        3,
        spec.clone(),
        800.0,
        0.5,
        [0.25, 0.2, HALF[2]],
        [0.0, 0.0, 0.0, 1.0],
    ));
    (state, vec![lib.build(&spec).unwrap()])
}

#[test]
fn a_known_box_renders_at_the_right_depth_with_the_right_footprint() {
    let (state, shapes) = box_heap();
    let cam = Camera::overhead(&state.bin, CAM_HEIGHT, PHOXI_INTRINSICS);
    let r = cam.render(&state, &shapes).unwrap();
    let (w, h) = (r.cloud.width, r.cloud.height);
    assert_eq!((w, h), (1032, 772));
    // The principal point looks straight down at the box's top face.
    let centre = 386 * w + 516;
    assert_eq!(r.labels[centre], PixelLabel::Object(3));
    let depth = r.cloud.points_cam[centre].unwrap()[2];
    let top = 2.0 * HALF[2];
    assert!((depth - (CAM_HEIGHT - top)).abs() < 1e-4, "depth {depth}");
    // Footprint: the top face's area in pixels at that depth.
    let pixels = r
        .labels
        .iter()
        .filter(|l| **l == PixelLabel::Object(3))
        .count() as f32;
    let f = PHOXI_INTRINSICS.fx as f32 / (CAM_HEIGHT - top);
    let expected = (2.0 * HALF[0] * f) * (2.0 * HALF[1] * f);
    assert!(
        (pixels - expected).abs() / expected < 0.03,
        "{pixels} pixels, expected {expected}"
    );
    // Floor pixels are at z = 0 in the bin frame, the box top at its height.
    let floor = 300 * w + 516;
    assert_eq!(r.labels[floor], PixelLabel::Bin);
    assert!(r.points_bin[floor].unwrap()[2].abs() < 1e-4);
    assert!((r.points_bin[centre].unwrap()[2] - top).abs() < 1e-4);
}

#[test]
fn the_host_reads_the_scan_files_back() {
    let (state, shapes) = box_heap();
    let cam = Camera::sample(&state.bin, 5);
    let mut small = cam;
    small.intrinsics = budge_host::cloud::Intrinsics {
        width: 258,
        height: 193,
        fx: 280.5,
        fy: 280.5,
        cx: 129.0,
        cy: 96.5,
    };
    let r = small.render(&state, &shapes).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let ply = dir.path().join("scan.ply");
    let files = write_scan(&small, &r, &state.bin, &ply).unwrap();
    let cloud = budge_host::io::ply::read_ply_file(&ply, budge_host::io::Units::Auto).unwrap();
    assert_eq!(cloud.valid_count(), r.cloud.valid_count());
    let (a, b) = (
        cloud.points_cam.iter().flatten().next().unwrap(),
        r.cloud.points_cam.iter().flatten().next().unwrap(),
    );
    for k in 0..3 {
        assert!((a[k] - b[k]).abs() < 1e-6);
    }
    let extr = budge_host::io::config::read_extrinsics_file(&files.extrinsics).unwrap();
    assert_eq!(extr, small.camera_to_bin());
    let intr = budge_host::io::config::read_intrinsics_file(&files.intrinsics).unwrap();
    assert_eq!(intr.fx, 280.5);
    let tif = dir.path().join("scan.tif");
    write_scan(&small, &r, &state.bin, &tif).unwrap();
    let depth = budge_host::io::tiff::read_depth_tiff_file(&tif, &intr).unwrap();
    assert_eq!(depth.valid_count(), r.cloud.valid_count());
    assert!(write_scan(&small, &r, &state.bin, &dir.path().join("scan.xyz")).is_err());
    let bin = budge_host::io::config::read_bin_file(&files.bin).unwrap();
    assert_eq!(bin.bin.max, [0.5, 0.4]);
}

#[test]
fn the_sampled_camera_sees_the_whole_bin_floor() {
    let bin = BinSpec::default();
    for seed in 0..20 {
        let cam = Camera::sample(&bin, seed);
        let h = cam.pose.translation.vector.z;
        assert!((0.75..=0.85).contains(&h));
        let k = cam.intrinsics;
        for corner in [
            [bin.min[0], bin.min[1]],
            [bin.max[0], bin.min[1]],
            [bin.max[0], bin.max[1]],
            [bin.min[0], bin.max[1]],
        ] {
            let p = cam
                .pose
                .inverse_transform_point(&[corner[0], corner[1], 0.0].into());
            let u = k.fx * f64::from(p.x / p.z) + k.cx;
            let v = k.fy * f64::from(p.y / p.z) + k.cy;
            assert!(
                u > 0.0 && u < f64::from(k.width) && v > 0.0 && v < f64::from(k.height),
                "seed {seed}: corner {corner:?} at pixel ({u}, {v})"
            );
        }
    }
}

#[test]
fn render_clusters_give_the_core_one_cluster_per_visible_object() {
    let (state, shapes) = box_heap();
    let cam = Camera::overhead(&state.bin, CAM_HEIGHT, PHOXI_INTRINSICS);
    let r = cam.render(&state, &shapes).unwrap();
    let clusters = budge_sim::truth::render_clusters(&state, &r, 10);
    assert_eq!(clusters.len(), 1);
    assert_eq!(clusters[0].id, 3);
    // Only the top face is visible from straight above.
    assert!(clusters[0]
        .points
        .iter()
        .all(|p| (p[2] - 2.0 * HALF[2]).abs() < 1e-4));
    let (scene, ids) = budge_sim::truth::core_scene(
        &state,
        &clusters,
        budge::Pusher::default(),
        &budge::Config::default(),
    )
    .unwrap();
    assert_eq!(ids, vec![3]);
    assert_eq!(scene.len(), 1);
}
