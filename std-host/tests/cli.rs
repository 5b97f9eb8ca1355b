//! The `budge` command line end to end on files the test writes: a PhoXi PLY scan, a depth
//! TIFF with intrinsics, and each failure a user can meet (one sentence naming the file).

use std::path::Path;

use budge_host::cli::{run, Cli};
use budge_host::io::ply::{write_phoxi_ply_file, PlyEncoding};
use budge_host::io::tiff::write_depth_tiff_file;
use budge_host::synthetic::{render, ten_boxes, SyntheticScan, BIN};
use clap::Parser;

fn scan() -> SyntheticScan {
    render(&ten_boxes(), BIN, 258, 193, 280.5, 1.0, 0.0002, 1)
}

struct Files {
    dir: tempfile::TempDir,
}

impl Files {
    fn new(s: &SyntheticScan) -> Self {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path();
        std::fs::write(
            p.join("bin.toml"),
            "version = 1\n[bin]\nmin = [0.0, 0.0]\nmax = [0.6, 0.4]\nwall_height = 0.15\n",
        )
        .unwrap();
        let m = s.camera_to_bin.matrix;
        std::fs::write(p.join("t.toml"), format!("version = 1\nmatrix = {m:?}\n")).unwrap();
        let k = s.cloud.intrinsics.unwrap();
        std::fs::write(
            p.join("k.toml"),
            format!(
                "version = 1\nfx = {}\nfy = {}\ncx = {}\ncy = {}\n",
                k.fx, k.fy, k.cx, k.cy
            ),
        )
        .unwrap();
        write_phoxi_ply_file(
            &p.join("scan.ply"),
            &s.cloud,
            PlyEncoding::BinaryLittleEndian,
        )
        .unwrap();
        write_depth_tiff_file(&p.join("depth.tif"), &s.cloud).unwrap();
        Self { dir }
    }
    fn path(&self, name: &str) -> String {
        self.dir.path().join(name).display().to_string()
    }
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

#[test]
fn plan_on_a_phoxi_ply_prints_pushes_clusters_and_stage_times() {
    let f = Files::new(&scan());
    let png = f.path("overlay.png");
    let (out, _) = budge(&[
        "plan",
        "--cloud",
        &f.path("scan.ply"),
        "--bin",
        &f.path("bin.toml"),
        "--extrinsics",
        &f.path("t.toml"),
        "--json",
        "--overlay",
        &png,
        "--min-cluster-size",
        "30",
    ])
    .unwrap();
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["clusters"].as_array().unwrap().len(), 10, "{out}");
    assert_eq!(v["pushes"].as_array().unwrap().len(), 5);
    assert_eq!(v["method"], "grid");
    let stages: Vec<&str> = v["timings_ms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["stage"].as_str().unwrap())
        .collect();
    assert_eq!(
        stages,
        [
            "read",
            "frame",
            "floor",
            "cluster",
            "crease",
            "fragments",
            "reduce",
            "scene",
            "plan",
            "overlay"
        ]
    );
    let png = std::fs::read(&png).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn segment_then_plan_scene_replays_the_same_pushes() {
    let f = Files::new(&scan());
    let scene = f.path("scene.json");
    let common = [
        "--cloud",
        &f.path("depth.tif"),
        "--bin",
        &f.path("bin.toml"),
        "--extrinsics",
        &f.path("t.toml"),
        "--intrinsics",
        &f.path("k.toml"),
        "--min-cluster-size",
        "30",
    ];
    let mut seg = vec!["segment", "--out", &scene];
    seg.extend_from_slice(&common);
    let (_, err) = budge(&seg).unwrap();
    assert!(err.contains("10 clusters"), "{err}");
    let (replay, _) = budge(&["plan", "--scene", &scene, "--seed", "5"]).unwrap();
    let mut direct = vec!["plan", "--json", "--seed", "5"];
    direct.extend_from_slice(&common);
    let (direct, _) = budge(&direct).unwrap();
    let a: serde_json::Value = serde_json::from_str(&replay).unwrap();
    let b: serde_json::Value = serde_json::from_str(&direct).unwrap();
    assert_eq!(a["pushes"], b["pushes"]);
}

#[test]
fn wrong_units_mean_no_point_in_the_bin() {
    let f = Files::new(&scan());
    let scan_path = f.path("scan.ply");
    let err = budge(&[
        "plan",
        "--cloud",
        &scan_path,
        "--bin",
        &f.path("bin.toml"),
        "--extrinsics",
        &f.path("t.toml"),
        "--units",
        "metres",
    ])
    .unwrap_err();
    assert!(err.starts_with(&scan_path), "{err}");
    assert!(err.contains("wrong units or extrinsics"), "{err}");
}

#[test]
fn no_cluster_is_a_sentence() {
    let f = Files::new(&scan());
    let err = budge(&[
        "segment",
        "--cloud",
        &f.path("scan.ply"),
        "--bin",
        &f.path("bin.toml"),
        "--extrinsics",
        &f.path("t.toml"),
        "--min-cluster-size",
        "1000000",
    ])
    .unwrap_err();
    assert!(err.contains("no cluster found"), "{err}");
}

#[test]
fn malformed_inputs_name_the_file() {
    let f = Files::new(&scan());
    let bad = f.path("bad.ply");
    let bytes = std::fs::read(f.path("scan.ply")).unwrap();
    std::fs::write(&bad, &bytes[..bytes.len() / 2]).unwrap();
    let bin = f.path("bin.toml");
    let err = budge(&["plan", "--cloud", &bad, "--bin", &bin]).unwrap_err();
    assert!(err.starts_with(&bad) && err.contains("truncated"), "{err}");

    let tif = f.path("depth.tif");
    let err = budge(&["plan", "--cloud", &tif, "--bin", &bin]).unwrap_err();
    assert!(err.contains("needs --intrinsics"), "{err}");

    let bad_bin = f.path("badbin.toml");
    std::fs::write(&bad_bin, "version = 1\n[bin]\nmin = [0.0]\n").unwrap();
    let err = budge(&["plan", "--cloud", &f.path("scan.ply"), "--bin", &bad_bin]).unwrap_err();
    assert!(err.starts_with(&bad_bin), "{err}");

    let bad_t = f.path("badt.toml");
    std::fs::write(
        &bad_t,
        "version = 1\nmatrix = [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\n",
    )
    .unwrap();
    let err = budge(&[
        "plan",
        "--cloud",
        &f.path("scan.ply"),
        "--bin",
        &bin,
        "--extrinsics",
        &bad_t,
    ])
    .unwrap_err();
    assert!(
        err.starts_with(&bad_t) && err.contains("orthonormal"),
        "{err}"
    );

    let scene = f.path("scene.json");
    std::fs::write(&scene, "{\"bin\": {\"min\": [0, 0], \"max\": [0.5, 0.4], \"wall_height\": 0.1}, \"clusters\": [{\"points\": [[0.1, 0.1, 0.0]]}]}").unwrap();
    let err = budge(&["plan", "--scene", &scene]).unwrap_err();
    assert!(
        err.starts_with(&scene) && err.contains("cluster 0"),
        "{err}"
    );

    let good_scene = f.path("good.json");
    std::fs::write(
        &good_scene,
        "{\"bin\": {\"min\": [0, 0], \"max\": [0.5, 0.4], \"wall_height\": 0.1}, \"clusters\": []}",
    )
    .unwrap();
    let err = budge(&["plan", "--scene", &good_scene, "--bin", &bin]).unwrap_err();
    assert!(err.contains("go with --cloud"), "{err}");

    let txt = f.path("scan.xyz");
    std::fs::write(&txt, "1 2 3\n").unwrap();
    let err = budge(&["plan", "--cloud", &txt, "--bin", &bin]).unwrap_err();
    assert!(err.contains("unknown scan format"), "{err}");
    assert!(!Path::new(&txt).extension().unwrap().is_empty());
}

#[test]
fn inverted_bin_is_refused_naming_the_bin_file_and_field() {
    let f = Files::new(&scan());
    let bin = f.path("bad_bin.toml");
    std::fs::write(
        &bin,
        "version = 1\n[bin]\nmin = [0.3, 0.2]\nmax = [0, 0]\nwall_height = 0.15\n",
    )
    .unwrap();
    let err = budge(&["plan", "--cloud", &f.path("scan.ply"), "--bin", &bin]).unwrap_err();
    assert!(err.starts_with(&bin) && err.contains("`bin.max`"), "{err}");
}

#[test]
fn camera_takes_the_comma_form_the_help_shows() {
    let cli = Cli::try_parse_from([
        "budge",
        "plan",
        "--cloud",
        "d.tif",
        "--bin",
        "b.toml",
        "--camera",
        "280.5,280.5,128.5,96.5",
    ])
    .unwrap();
    let budge_host::cli::Command::Plan(args) = cli.command else {
        panic!("not plan")
    };
    assert_eq!(args.scan.camera, Some(vec![280.5, 280.5, 128.5, 96.5]));
}
