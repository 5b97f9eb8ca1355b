//! A synthetic organised scan of ten known boxes, rendered from the geometry, goes through
//! the whole host path: it must segment into ten clusters with the right centroids, the
//! grid, organised and kd-tree searches must agree, and the core must plan admissible pushes.

use budge_host::cluster::{grid_clusters, kdtree_clusters, organised_clusters};
use budge_host::frame::to_bin_frame;
use budge_host::pipeline::{segment_cloud, ClusterMethod, Segmentation, Timings};
use budge_host::plan::{plan_scene, PolicyChoice};
use budge_host::segment::{crop, remove_floor, SegmentParams};
use budge_host::synthetic::{render, render_view, ten_boxes, BoxObject, SyntheticScan, View, BIN};

/// Half a PhoXi M frame (516 x 386, f = 561 px) from 1 m: about 1.8 mm between pixels.
fn scan() -> SyntheticScan {
    render(&ten_boxes(), BIN, 516, 386, 561.0, 1.0, 0.0002, 7)
}

#[test]
fn ten_boxes_give_ten_clusters_at_the_right_centroids() {
    let s = scan();
    let params = SegmentParams::default();
    let mut timings = Timings::default();
    let seg = segment_cloud(
        &s.cloud,
        &s.camera_to_bin,
        &BIN,
        &params,
        ClusterMethod::Auto,
        &mut timings,
    )
    .unwrap();
    assert_eq!(seg.method, "grid");
    assert_eq!(seg.clusters.len(), 10, "{:?}", seg.clusters);
    assert!(seg.dropped.is_empty());
    let stages: Vec<&str> = timings.0.iter().map(|t| t.stage).collect();
    assert_eq!(
        stages,
        ["frame", "floor", "cluster", "crease", "fragments", "reduce"]
    );

    let boxes = ten_boxes();
    let mut matched = vec![false; boxes.len()];
    for c in &seg.clusters {
        // The nearest box by footprint centre.
        let (b, d) = boxes
            .iter()
            .enumerate()
            .map(|(i, b)| {
                let dx = f64::from(c.centroid[0]) - b.centre[0];
                let dy = f64::from(c.centroid[1]) - b.centre[1];
                (i, (dx * dx + dy * dy).sqrt())
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        // Stated tolerance: 1 cm in x and y from the footprint centre. The visible top and
        // the outer sides the camera sees pull the centroid of visible points off-centre.
        assert!(
            d < 0.01,
            "cluster at {:?} is {d} m from box {b}",
            c.centroid
        );
        assert!(!matched[b], "box {b} matched twice");
        matched[b] = true;
        assert!(
            (f64::from(c.top) - boxes[b].height).abs() < 0.001,
            "top {} vs {}",
            c.top,
            boxes[b].height
        );
    }

    // Reduction keeps the centroid within 2 mm and the top exactly.
    for (c, r) in seg.clusters.iter().zip(&seg.reduced) {
        assert!(r.len() <= budge_host::capacity::MAX_POINTS);
        let n = r.len() as f32;
        let m = r.iter().fold([0.0f32; 3], |s, p| {
            [s[0] + p[0] / n, s[1] + p[1] / n, s[2] + p[2] / n]
        });
        for a in 0..2 {
            assert!(
                (m[a] - c.centroid[a]).abs() < 0.002,
                "reduced centroid {m:?} vs {:?}",
                c.centroid
            );
        }
        assert_eq!(r.iter().map(|p| p[2]).fold(f32::MIN, f32::max), c.top);
    }

    // The core plans on the segmented scene; every push it returns lies inside the bin.
    let scene = seg.to_scene_file(BIN, None).to_scene().unwrap();
    let planner = budge::Planner::new(budge::Config::default()).unwrap();
    let pushes = plan_scene(&planner, &scene, PolicyChoice::All, 3);
    assert_eq!(pushes.len(), 5);
    let found = pushes.iter().filter(|p| p.push().is_some()).count();
    assert!(found >= 3, "{pushes:?}");
    for p in &pushes {
        if let Some((a, b)) = p.push() {
            for q in [a, b] {
                assert!(
                    q[0] >= BIN.min[0]
                        && q[0] <= BIN.max[0]
                        && q[1] >= BIN.min[1]
                        && q[1] <= BIN.max[1],
                    "{p:?}"
                );
            }
            assert_eq!(a[2], b[2]);
            assert!(p.target.unwrap() < 10);
        }
    }
    assert_eq!(
        pushes,
        plan_scene(&planner, &scene, PolicyChoice::All, 3),
        "same seed, same bits"
    );
}

#[test]
fn grid_organised_and_kdtree_searches_find_identical_clusters() {
    let s = scan();
    let params = SegmentParams::default();
    let mut pts = to_bin_frame(&s.cloud, &s.camera_to_bin);
    crop(&mut pts, &BIN, &params);
    remove_floor(&mut pts, &params);
    let t = params.cluster_tolerance;
    let a = organised_clusters(&pts, &s.cloud, t, 2, usize::MAX).unwrap();
    let b = kdtree_clusters(&pts.points_bin, t, 2, usize::MAX);
    assert_eq!(a, b);
    assert_eq!(grid_clusters(&pts.points_bin, t, 2, usize::MAX).unwrap(), b);
    // Every cluster is pure: all its pixels saw the same box (steep box sides break into
    // fragments at this pixel spacing, as they do for PCL, but never mix boxes).
    for c in &a {
        let first = s.hit[pts.pixel[c[0] as usize] as usize];
        assert!(first.is_some());
        assert!(c
            .iter()
            .all(|&i| s.hit[pts.pixel[i as usize] as usize] == first));
    }
    // A tolerance well above the pixel spacing joins the boxes that are close together.
    let a = organised_clusters(&pts, &s.cloud, 0.06, 100, usize::MAX).unwrap();
    let b = kdtree_clusters(&pts.points_bin, 0.06, 100, usize::MAX);
    assert_eq!(a, b);
    assert_eq!(
        grid_clusters(&pts.points_bin, 0.06, 100, usize::MAX).unwrap(),
        b
    );
    assert!(a.len() < 10, "{}", a.len());
}

#[test]
fn cluster_size_limits_drop_not_split() {
    let s = scan();
    let params = SegmentParams::default();
    let mut pts = to_bin_frame(&s.cloud, &s.camera_to_bin);
    crop(&mut pts, &BIN, &params);
    remove_floor(&mut pts, &params);
    let all = kdtree_clusters(&pts.points_bin, 0.004, 2, usize::MAX);
    let sizes: Vec<usize> = all.iter().map(Vec::len).collect();
    let cut = sizes[4];
    let some = kdtree_clusters(&pts.points_bin, 0.004, 2, cut);
    assert_eq!(
        some.iter().map(Vec::len).collect::<Vec<_>>(),
        sizes[4..].to_vec()
    );
}

#[test]
fn segmentation_is_deterministic_and_search_independent() {
    let s = scan();
    let run = |method| segmentation(&s, method);
    let a = run(ClusterMethod::Auto);
    let b = run(ClusterMethod::Auto);
    assert_eq!(a, b);
    assert_eq!(a.method, "grid");
    for (method, name) in [
        (ClusterMethod::Kdtree, "kdtree"),
        (ClusterMethod::Organised, "organised"),
    ] {
        let mut other = run(method);
        assert_eq!(other.method, name);
        other.method = a.method;
        assert_eq!(
            a, other,
            "the grid and the {name} search must give the same scene"
        );
    }
}

/// How many of the ten boxes have a cluster among the ten largest whose centroid is within
/// 1 cm (x, y) of the box's footprint centre.
fn boxes_among_the_ten_largest(seg: &budge_host::pipeline::Segmentation) -> usize {
    ten_boxes()
        .iter()
        .filter(|b| {
            seg.clusters.iter().take(10).any(|c| {
                let dx = f64::from(c.centroid[0]) - b.centre[0];
                let dy = f64::from(c.centroid[1]) - b.centre[1];
                (dx * dx + dy * dy).sqrt() < 0.01
            })
        })
        .count()
}

fn segment_with(
    params: &SegmentParams,
) -> Result<budge_host::pipeline::Segmentation, budge_host::pipeline::SegmentError> {
    let s = scan();
    let mut t = Timings::default();
    segment_cloud(
        &s.cloud,
        &s.camera_to_bin,
        &BIN,
        params,
        ClusterMethod::Auto,
        &mut t,
    )
}

#[test]
fn voxel_downsampling_keeps_the_ten_boxes() {
    // The minimum is an area (4 cm² seen from above) at the measured density, so the boxes
    // survive downsampling at the default settings; a fixed point count (500) lost them.
    for (voxel, tolerance) in [(0.003, 0.004), (0.004, 0.007)] {
        let params = SegmentParams {
            voxel,
            cluster_tolerance: tolerance,
            ..SegmentParams::default()
        };
        let seg = segment_with(&params).unwrap();
        assert_eq!(seg.method, "grid");
        assert_eq!(
            boxes_among_the_ten_largest(&seg),
            10,
            "voxel {voxel}: {:?}",
            seg.clusters
        );
        let voxels = seg.counts.iter().find(|c| c.0 == "voxels").unwrap().1;
        let above = seg.counts.iter().find(|c| c.0 == "above_floor").unwrap().1;
        assert!(voxels < above, "{voxels} voxels from {above} points");
        // 4 cm² at one point per voxel face: about 4e-4 / voxel² points.
        let expected = 4e-4 / (voxel * voxel);
        assert!(
            (f64::from(seg.min_points as u32) / f64::from(expected)) > 0.5
                && (f64::from(seg.min_points as u32) / f64::from(expected)) < 2.0,
            "min {} points at voxel {voxel}, expected about {expected}",
            seg.min_points
        );
    }
}

#[test]
fn a_voxel_larger_than_the_tolerance_is_named_when_nothing_is_found() {
    let params = SegmentParams {
        voxel: 0.005,
        ..SegmentParams::default()
    };
    match segment_with(&params) {
        Err(e) => {
            let m = e.to_string();
            assert!(m.contains("below the voxel size 0.005 m"), "{m}");
            assert!(m.contains("the largest of"), "{m}");
        }
        Ok(seg) => assert!(
            seg.warnings
                .iter()
                .any(|w| w.contains("below the voxel size")),
            "{:?}",
            seg.warnings
        ),
    }
}

#[test]
fn an_object_sized_component_below_the_minimum_is_named_in_a_warning() {
    // A 10 cm² minimum drops the smaller box tops that stand apart from the kept ones.
    let params = SegmentParams {
        min_cluster_size: Some(1300),
        ..SegmentParams::default()
    };
    let seg = segment_with(&params).unwrap();
    assert!(seg.clusters.len() < 10);
    let w = seg
        .warnings
        .iter()
        .find(|w| w.contains("object-sized components"))
        .unwrap_or_else(|| panic!("{:?}", seg.warnings));
    assert!(w.contains("1300 points (--min-cluster-size)"), "{w}");
    // The default run warns of none: the dropped side fragments surround their boxes.
    let seg = segment_with(&SegmentParams::default()).unwrap();
    assert!(seg.warnings.is_empty(), "{:?}", seg.warnings);
}

#[test]
fn outliers_off_their_pixel_keep_the_organised_search_and_its_clusters_exact() {
    // 0.3 mm isotropic noise on every point and, on every 50th pixel, a point moved 6 mm
    // sideways (a filtered or mis-registered pixel: it reprojects several pixels off).
    let mut s = scan();
    let mut state = 0x2545_f491_u64;
    let mut noise = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % 2001) as f32 / 1000.0 - 1.0
    };
    for (i, p) in s.cloud.points_cam.iter_mut().enumerate() {
        if let Some(p) = p {
            for v in p.iter_mut() {
                *v += 3e-4 * noise();
            }
            if i % 50 == 7 {
                p[0] += 0.006;
            }
        }
    }
    let params = SegmentParams::default();
    let mut pts = to_bin_frame(&s.cloud, &s.camera_to_bin);
    crop(&mut pts, &BIN, &params);
    remove_floor(&mut pts, &params);
    for t in [0.004, 0.01] {
        let a = organised_clusters(&pts, &s.cloud, t, 2, usize::MAX)
            .expect("outliers are searched exactly, not a reason to fall back");
        let b = kdtree_clusters(&pts.points_bin, t, 2, usize::MAX);
        assert_eq!(a, b, "tolerance {t}");
        assert_eq!(
            grid_clusters(&pts.points_bin, t, 2, usize::MAX).unwrap(),
            b,
            "tolerance {t}"
        );
    }
    // Most points off their pixel: the intrinsics do not describe the raster.
    let mut bad = s.cloud.clone();
    for p in bad.points_cam.iter_mut().flatten() {
        p[0] += 0.01;
    }
    let mut pts = to_bin_frame(&bad, &s.camera_to_bin);
    crop(&mut pts, &BIN, &params);
    remove_floor(&mut pts, &params);
    assert!(organised_clusters(&pts, &bad, 0.004, 2, usize::MAX).is_none());
    // The pipeline then says it fell back to the kd-tree.
    let mut t = Timings::default();
    let seg = segment_cloud(
        &bad,
        &s.camera_to_bin,
        &BIN,
        &params,
        ClusterMethod::Organised,
        &mut t,
    );
    if let Ok(seg) = seg {
        assert_eq!(seg.method, "kdtree");
    }
}

/// The whole pipeline's segmentation of `s` with the default parameters.
fn segmentation(s: &SyntheticScan, method: ClusterMethod) -> Segmentation {
    let mut timings = Timings::default();
    segment_cloud(
        &s.cloud,
        &s.camera_to_bin,
        &BIN,
        &SegmentParams::default(),
        method,
        &mut timings,
    )
    .unwrap()
}

/// The scan's points above the floor in the bin, as the pipeline clusters them.
fn objects(s: &SyntheticScan) -> budge_host::frame::BinPoints {
    let params = SegmentParams::default();
    let mut pts = to_bin_frame(&s.cloud, &s.camera_to_bin);
    crop(&mut pts, &s.bin, &params);
    remove_floor(&mut pts, &params);
    pts
}

/// How many of `pts` reproject through the scan's pinhole intrinsics more than `px` pixels
/// off their raster position.
#[allow(clippy::cast_precision_loss)]
fn off_their_pixel(s: &SyntheticScan, pts: &budge_host::frame::BinPoints, px: f64) -> usize {
    let k = s.cloud.intrinsics.unwrap();
    pts.pixel
        .iter()
        .filter(|&&pix| {
            let p = s.cloud.points_cam[pix as usize].unwrap().map(f64::from);
            let (u, v) = (k.fx * p[0] / p[2] + k.cx, k.fy * p[1] / p[2] + k.cy);
            let (pu, pv) = (
                f64::from(pix % s.cloud.width as u32),
                f64::from(pix / s.cloud.width as u32),
            );
            (u - pu).abs().max((v - pv).abs()) > px
        })
        .count()
}

fn viewed(tilt: f64, k1: f64) -> SyntheticScan {
    let view = View {
        k1,
        ..View::tilted(BIN, 1.0, tilt)
    };
    render_view(&ten_boxes(), BIN, 516, 386, 561.0, &view, 0.0002, 11)
}

#[test]
fn tilted_and_distorted_scans_keep_the_organised_clusters_exact() {
    // A camera tilted 20 degrees, one straight down through a lens the intrinsics leave
    // out (up to 8 px off at the bin's corners), and both.
    for (tilt, k1) in [(0.35, 0.0), (0.0, 0.3), (0.35, 0.3)] {
        let s = viewed(tilt, k1);
        let pts = objects(&s);
        assert!(
            pts.len() > 10_000,
            "tilt {tilt}, k1 {k1}: {} points",
            pts.len()
        );
        let off = off_their_pixel(&s, &pts, 2.0);
        if k1 > 0.0 {
            // The outlier path is exercised, under the share that falls back.
            assert!(
                off > 100 && off * 4 < pts.len(),
                "tilt {tilt}, k1 {k1}: {off} of {} off",
                pts.len()
            );
        } else {
            assert_eq!(off, 0, "tilt {tilt}");
        }
        for t in [0.004, 0.01] {
            let a = organised_clusters(&pts, &s.cloud, t, 2, usize::MAX)
                .unwrap_or_else(|| panic!("tilt {tilt}, k1 {k1}: fell back"));
            let b = kdtree_clusters(&pts.points_bin, t, 2, usize::MAX);
            assert_eq!(a, b, "tilt {tilt}, k1 {k1}, tolerance {t}");
            let g = grid_clusters(&pts.points_bin, t, 2, usize::MAX).unwrap();
            assert_eq!(g, b, "grid: tilt {tilt}, k1 {k1}, tolerance {t}");
        }
        // The pipeline's grid and image windows give what the kd-tree gives.
        let run = |method| segmentation(&s, method);
        let kd = run(ClusterMethod::Kdtree);
        assert_eq!(kd.method, "kdtree");
        for (method, name) in [
            (ClusterMethod::Auto, "grid"),
            (ClusterMethod::Organised, "organised"),
        ] {
            let seg = run(method);
            assert_eq!(seg.method, name);
            assert_eq!(
                seg,
                Segmentation {
                    method: name,
                    ..kd.clone()
                },
                "{name}: tilt {tilt}, k1 {k1}"
            );
            assert!(seg.clusters.len() >= 10, "{}", seg.clusters.len());
        }
    }
}

#[test]
fn a_lens_the_intrinsics_do_not_describe_falls_back_to_the_same_clusters() {
    // Most points several pixels off: the image windows cannot be trusted.
    let s = viewed(0.2, 1.0);
    let pts = objects(&s);
    assert!(off_their_pixel(&s, &pts, 2.0) * 4 > pts.len());
    assert!(organised_clusters(&pts, &s.cloud, 0.004, 2, usize::MAX).is_none());
    let run = |method| segmentation(&s, method);
    let organised = run(ClusterMethod::Organised);
    assert_eq!(organised.method, "kdtree");
    let kd = run(ClusterMethod::Kdtree);
    assert_eq!(organised, kd);
    assert!(
        organised.clusters.len() >= 10,
        "{}",
        organised.clusters.len()
    );
    // The grid needs no intrinsics: the same clusters without falling back.
    let grid = run(ClusterMethod::Auto);
    assert_eq!(
        grid,
        Segmentation {
            method: "grid",
            ..kd
        }
    );
}

#[test]
fn the_host_warns_of_a_raised_floor_oversized_components_and_surplus_clusters() {
    // Extrinsics 3 cm off in height: the floor is found at z = 0.03.
    let mut s = scan();
    s.camera_to_bin.matrix[2][3] += 0.03;
    let mut t = Timings::default();
    let params = SegmentParams::default();
    let seg = segment_cloud(
        &s.cloud,
        &s.camera_to_bin,
        &BIN,
        &params,
        ClusterMethod::Auto,
        &mut t,
    );
    let w = seg.map(|s| s.warnings).unwrap_or_default();
    assert!(
        w.iter()
            .any(|w| w.contains("z = 0.030 m, not near the floor z = 0")),
        "{w:?}"
    );
    // A maximum below the largest boxes' point counts drops them, named (components as
    // found: no fragments joined, which would add to the cluster's count).
    let pcl = SegmentParams {
        fragment_reach: 0.0,
        ..SegmentParams::default()
    };
    let largest = segment_with(&pcl).unwrap().clusters[0].points;
    let params = SegmentParams {
        max_cluster_size: largest - 1,
        ..pcl
    };
    let seg = segment_with(&params).unwrap();
    let w = seg
        .warnings
        .iter()
        .find(|w| w.contains("above the maximum of"))
        .unwrap_or_else(|| panic!("{:?}", seg.warnings));
    assert!(w.contains(&format!("{} points", largest)), "{w}");
    assert!(seg.clusters.iter().all(|c| c.points < largest));
    // Twenty boxes: the planner takes the 16 largest and the rest are named.
    let boxes: Vec<BoxObject> = (0..20)
        .map(|i| BoxObject {
            centre: [
                0.07 + 0.115 * f64::from(i % 5),
                0.06 + 0.093 * f64::from(i / 5),
            ],
            half: [0.025 + 0.001 * f64::from(i), 0.025],
            height: 0.03,
            yaw: 0.0,
        })
        .collect();
    let s = render(&boxes, BIN, 516, 386, 561.0, 1.0, 0.0002, 5);
    let seg = segment_cloud(
        &s.cloud,
        &s.camera_to_bin,
        &BIN,
        &SegmentParams::default(),
        ClusterMethod::Auto,
        &mut t,
    )
    .unwrap();
    assert_eq!(seg.clusters.len(), 16);
    assert!(seg.dropped.len() >= 4, "{}", seg.dropped.len());
    assert!(
        seg.warnings
            .iter()
            .any(|w| w.contains("clusters found, the planner takes the 16 largest; dropped: ")),
        "{:?}",
        seg.warnings
    );
}
