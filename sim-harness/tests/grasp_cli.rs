//! `budge-sim quality` on a simulated heap: JSON shape, determinism, errors.

use budge_sim::cli::quality::{run_quality, QualityArgs};
use budge_sim::heap::{sample_heap, HeapParams, ObjectSet};
use budge_sim::objects::Library;

fn args(heap: &std::path::Path, json: bool) -> QualityArgs {
    QualityArgs {
        seed: Some(11),
        json,
        ..QualityArgs::for_heap(heap.to_path_buf())
    }
}

#[test]
fn quality_of_a_settled_heap_is_versioned_json_and_repeatable() {
    let lib = Library::bundled().unwrap();
    let params = HeapParams {
        count: Some(4),
        objects: ObjectSet::Procedural,
        ..HeapParams::default()
    };
    let heap = sample_heap(&lib, &params, 5).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("heap.json");
    heap.state.save(&path).unwrap();

    let mut first = Vec::new();
    run_quality(&args(&path, true), &mut first).unwrap();
    let mut second = Vec::new();
    run_quality(&args(&path, true), &mut second).unwrap();
    assert_eq!(first, second, "same heap and seed, same bytes");

    let v: serde_json::Value = serde_json::from_slice(&first).unwrap();
    assert_eq!(v["format_version"], 1);
    assert_eq!(v["seed"], 11);
    let objects = v["objects"].as_array().unwrap();
    assert_eq!(objects.len(), heap.state.objects.len());
    for o in objects {
        for g in ["parallel_jaw", "suction"] {
            let s = &o[g];
            assert!(s["kept"].as_u64().unwrap() <= s["sampled"].as_u64().unwrap());
        }
    }
    let (j, s, o) = (
        v["q_jaw"].as_f64().unwrap(),
        v["q_suction"].as_f64().unwrap(),
        v["q_overall"].as_f64().unwrap(),
    );
    assert_eq!(o, j.max(s));
    // Boxes and cylinders of 4-8 cm lying in a tote: something is graspable.
    assert!(o > 0.0, "{v}");

    let mut text = Vec::new();
    run_quality(&args(&path, false), &mut text).unwrap();
    let text = String::from_utf8(text).unwrap();
    assert!(text.contains("Q*_j") && text.contains("Q*_o"), "{text}");
    assert_eq!(text.lines().count(), heap.state.objects.len() + 3, "{text}");
}

#[test]
fn a_missing_heap_file_is_an_error_naming_it() {
    let mut out = Vec::new();
    let err = run_quality(
        &args(std::path::Path::new("/nonexistent/heap.json"), false),
        &mut out,
    )
    .unwrap_err();
    assert!(err.to_string().contains("/nonexistent/heap.json"), "{err}");
}

fn mesh_args(mesh: std::path::PathBuf, pose: Option<Vec<f32>>) -> QualityArgs {
    QualityArgs {
        heap: None,
        mesh: Some(mesh),
        pose,
        seed: Some(3),
        json: true,
        ..QualityArgs::for_heap(std::path::PathBuf::new())
    }
}

#[test]
fn quality_of_one_mesh_on_the_floor_without_a_heap_file() {
    let mesh = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/named/duck_vhacd.obj");
    let mut out = Vec::new();
    run_quality(&mesh_args(mesh.clone(), None), &mut out).unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    assert_eq!(v["objects"].as_array().unwrap().len(), 1);
    let q = v["q_overall"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&q), "{q}");
    assert!(v["objects"][0]["parallel_jaw"]["sampled"].as_u64().unwrap() > 0);
    // Upside down (half a turn about x) is another scene, set down on the floor again.
    let mut flipped = Vec::new();
    let pose = Some(vec![1.0, 0.0, 0.0, 0.0]);
    run_quality(&mesh_args(mesh.clone(), pose), &mut flipped).unwrap();
    assert_ne!(out, flipped);
    // A zero quaternion and a missing file are refused by name.
    let e = run_quality(&mesh_args(mesh, Some(vec![0.0; 4])), &mut Vec::new()).unwrap_err();
    assert!(e.to_string().contains("pose"), "{e}");
    let missing = std::path::PathBuf::from("no/such/mesh.obj");
    let e = run_quality(&mesh_args(missing, None), &mut Vec::new()).unwrap_err();
    assert!(e.to_string().contains("no/such/mesh.obj"), "{e}");
}

#[test]
fn mesh_only_options_are_refused_with_a_heap_file() {
    for extra in [
        ["--size", "0.1"],
        ["--density", "500"],
        ["--pose", "0,0,0,1"],
    ] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_budge-sim"))
            .args(["quality", "--heap", "heap.json"])
            .args(extra)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {stderr}");
        assert!(
            stderr.contains(extra[0]) && stderr.contains("--mesh"),
            "{extra:?}: {stderr}"
        );
    }
}

#[test]
fn quality_can_score_by_ferrari_canny_epsilon() {
    use budge_sim::cli::quality::MetricName;
    let mesh = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/named/cube.obj");
    // A 4 cm cube fits the 5 cm opening across its faces.
    let base = QualityArgs {
        size: Some(0.04),
        ..mesh_args(mesh, None)
    };
    let fc = QualityArgs {
        metric: MetricName::FerrariCanny,
        json: true,
        ..base.clone()
    };
    let mut out = Vec::new();
    run_quality(&fc, &mut out).unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    assert_eq!(v["metric"]["name"], "ferrari_canny");
    assert_eq!(v["metric"]["soft_fingers"], true);
    assert!(v["q_jaw"].as_f64().unwrap() > 0.0, "{v}");
    assert!(v["best_suction"].is_null());
    // Point contacts cannot resist torsion about the grasp axis: every ε is 0.
    let hard = QualityArgs {
        hard_fingers: true,
        ..fc.clone()
    };
    let mut out = Vec::new();
    run_quality(&hard, &mut out).unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    assert_eq!(v["q_jaw"].as_f64().unwrap(), 0.0, "{v}");
    // The ε options alone are refused rather than ignored.
    let stray = QualityArgs {
        hard_fingers: true,
        ..base
    };
    let err = run_quality(&stray, &mut Vec::new()).unwrap_err();
    assert!(err.to_string().contains("--metric ferrari-canny"), "{err}");
}
