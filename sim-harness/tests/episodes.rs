//! Closed-loop episodes on hand-built heaps where the answer is known: a lone graspable cube is
//! picked with no push under every rule; an ungraspable object in a corner is pushed under the
//! threshold rule and the episode ends after F failures; the scan arm pushes the segmented
//! cluster; paired arms start from identical heaps; the Ψ rules decide as Ψ computed by hand;
//! runs are deterministic across thread and shard counts, resume after a kill, and refuse bad
//! arguments by name.

use std::path::Path;
use std::process::{Command, Output};

use budge_sim::episodes::{
    predict_without_simulation, run_episode, run_heap, Action, Arm, EpisodeConfig, EpisodeSettings,
    PlannedPush, PsiValues, Rule, Stop,
};
use budge_sim::heap::{sample_heap, HeapParams, ObjectSet};
use budge_sim::journal::Shard;
use budge_sim::objects::{Library, ObjectShape, ShapeSpec};
use budge_sim::state::{BinSpec, HeapState, ObjectState};
use budge_sim::study::rollout::Perception;
use budge_sim::world::{SimParams, World};

fn settings(arms: Vec<Arm>) -> EpisodeSettings {
    EpisodeSettings {
        seed: 0,
        heaps: 1,
        objects: "procedural".into(),
        count: None,
        arms,
        threshold: 0.5,
        max_actions: None,
        max_failures: 3,
        perception: Perception::Truth,
        grasp_seconds: 12.0,
        push_seconds: 12.0,
    }
}

fn config(arms: Vec<Arm>) -> EpisodeConfig {
    let heap = HeapParams {
        objects: ObjectSet::Procedural,
        ..HeapParams::default()
    };
    EpisodeConfig::new(settings(arms), heap, Shard::WHOLE)
}

fn arm(rule: Rule, policy: &str) -> Arm {
    Arm {
        rule,
        policy: Some(policy.into()),
    }
}

/// One settled box of these half extents and density at (x, y) in the default bin.
fn lone_box(half: [f32; 3], density: f32, x: f32, y: f32) -> (HeapState, Vec<ObjectShape>) {
    let lib = Library::bundled().unwrap();
    let spec = ShapeSpec::Cuboid { half_extents: half };
    let shape = lib.build(&spec).unwrap();
    let mut state = HeapState::new(BinSpec::default(), 1);
    state.objects.push(ObjectState::placed(
        0,
        spec,
        density,
        0.5,
        [x, y, half[2] + 0.001],
        [0.0, 0.0, 0.0, 1.0],
    ));
    let shapes = vec![shape];
    let mut w = World::from_state(&state, &shapes, SimParams::default()).unwrap();
    assert!(w.settle().at_rest);
    (w.state(), shapes)
}

#[test]
fn a_lone_graspable_cube_is_picked_with_no_push_under_every_rule() {
    let bin = BinSpec::default();
    let (cx, cy) = (
        0.5 * (bin.min[0] + bin.max[0]),
        0.5 * (bin.min[1] + bin.max[1]),
    );
    let (state, shapes) = lone_box([0.02; 3], 500.0, cx, cy);
    for a in [
        Arm::grasp_only(),
        arm(Rule::Threshold, "boundary_shear"),
        arm(Rule::Psi, "boundary_shear"),
        arm(Rule::PsiCore, "boundary_shear"),
    ] {
        let c = config(vec![Arm::grasp_only(), a.clone()]);
        let e = run_episode(state.clone(), shapes.clone(), &a, &c, 7).unwrap();
        assert_eq!(e.stop, Stop::Cleared, "{}: {e:?}", a.label());
        assert_eq!(e.picks(), 1, "{}", a.label());
        assert_eq!(e.pushes(), 0, "{}: {e:?}", a.label());
        assert!(e.steps.iter().all(|s| s.quality_before > 0.5), "{e:?}");
    }
}

#[test]
fn an_ungraspable_object_in_a_corner_is_pushed_and_the_episode_ends_after_f_failures() {
    // A 43 kg block of 6 cm in the lower-left corner, 4.5 cm from both walls (closer, no push
    // is admissible: the pusher cannot get behind it): no gripper holds it and the 5 N pusher
    // cannot move it, so no push helps.
    let bin = BinSpec::default();
    let half = 0.03;
    const GAP: f32 = 0.045;
    let (state, shapes) = lone_box(
        [half; 3],
        200_000.0,
        bin.min[0] + half + GAP,
        bin.min[1] + half + GAP,
    );
    let a = arm(Rule::Threshold, "quasi_random");
    let c = config(vec![Arm::grasp_only(), a.clone()]);
    let e = run_episode(state.clone(), shapes.clone(), &a, &c, 3).unwrap();
    assert!(
        e.steps.iter().all(|s| s.quality_before == 0.0),
        "Q*_o must be 0: {e:?}"
    );
    assert_eq!(e.stop, Stop::MaxFailures, "{e:?}");
    assert_eq!(e.steps.len(), 3, "F = 3 failed actions: {e:?}");
    assert!(
        e.steps.iter().any(|s| s.action == Action::Push),
        "the threshold rule pushes at Q*_o = 0: {e:?}"
    );
    assert!(e.steps.iter().all(|s| !s.success));
    // Grasp-only fails the same way, with grasps.
    let g = run_episode(state, shapes, &Arm::grasp_only(), &c, 3).unwrap();
    assert_eq!(
        (g.stop, g.steps.len(), g.pushes()),
        (Stop::MaxFailures, 3, 0)
    );
}

#[test]
fn the_scan_arm_pushes_what_the_segmented_scan_shows() {
    // The 43 kg block of the corner case, 10 cm from the left wall: Q*_o = 0 and the bin's
    // middle is free, so the threshold rule pushes it toward the free-space point, now planned
    // from the simulated scan's segmented cluster (the camera pose drawn from the heap seed)
    // instead of the block's vertices; nothing the pusher can do moves it, so F failures end
    // the episode.
    let bin = BinSpec::default();
    let half = 0.03;
    let (state, shapes) = lone_box(
        [half; 3],
        200_000.0,
        bin.min[0] + 0.1,
        0.5 * (bin.min[1] + bin.max[1]),
    );
    let a = arm(Rule::Threshold, "free_space");
    let mut c = config(vec![Arm::grasp_only(), a.clone()]);
    c.settings.perception = Perception::Scan;
    let e = run_episode(state.clone(), shapes.clone(), &a, &c, 11).unwrap();
    assert_eq!(e.stop, Stop::MaxFailures, "{e:?}");
    assert_eq!(e.steps.len(), 3, "{e:?}");
    let first = &e.steps[0];
    assert_eq!(
        (first.action, first.target),
        (Action::Push, Some(0)),
        "the scan's one cluster is the block: {e:?}"
    );
    assert_eq!(
        run_episode(state, shapes, &a, &c, 11).unwrap(),
        e,
        "same heap seed, same camera, same episode"
    );
}

#[test]
fn paired_arms_start_from_identical_heaps() {
    let arms = vec![
        Arm::grasp_only(),
        arm(Rule::Threshold, "boundary_shear"),
        arm(Rule::Threshold, "free_space"),
    ];
    let c = config(arms);
    let lib = Library::bundled().unwrap();
    let h = run_heap(&lib, &c, 0).unwrap();
    // The same seed samples the same bits, and every arm's first decision sees the same state.
    let a = sample_heap(&lib, &c.heap, h.heap_seed).unwrap();
    let b = sample_heap(&lib, &c.heap, h.heap_seed).unwrap();
    assert_eq!(a.state, b.state);
    assert_eq!(a.state.objects.len(), h.objects);
    for e in &h.episodes {
        assert_eq!(e.objects, h.objects);
        assert_eq!(
            e.steps[0].quality_before,
            h.episodes[0].steps[0].quality_before,
            "{}",
            e.arm.label()
        );
    }
    assert_eq!(
        run_heap(&lib, &c, 0).unwrap(),
        h,
        "same seed, same episodes"
    );
}

#[test]
fn psi_by_hand() {
    // Ψ_g = q0 + q0·Q(lift) + (1 − q0)·Q(x0) = 0.4 + 0.4·0.3 + 0.6·0.2 = 0.64.
    let v = PsiValues::new(0.9, 0.3, 0.4, 0.2);
    assert!((v.psi_grasp - 0.64).abs() < 1e-12, "{v:?}");
    assert!(v.prefers_push());
    let v = PsiValues::new(0.6, 0.3, 0.4, 0.2);
    assert!(!v.prefers_push());
    // The core's rule agrees on both (E[R] = q0, then the expected quality after the grasp).
    for (after_push, want) in [(0.9_f32, true), (0.6, false)] {
        let after_grasp = 0.4_f32 * 0.3 + 0.6 * 0.2;
        assert_eq!(
            budge::metrics::prefer_push(after_push, 0.4, after_grasp),
            Ok(want)
        );
    }
}

#[test]
fn psi_steps_record_the_comparison_they_acted_on() {
    let lib = Library::bundled().unwrap();
    for rule in [Rule::Psi, Rule::PsiCore] {
        let a = arm(rule, "boundary_shear");
        let mut c = config(vec![Arm::grasp_only(), a.clone()]);
        c.settings.count = Some(6);
        c.heap.count = Some(6);
        let seed = budge_sim::study::heap_seed(0, 1);
        let heap = sample_heap(&lib, &c.heap, seed).unwrap();
        let e = run_episode(heap.state, heap.shapes, &a, &c, seed).unwrap();
        let mut compared = 0;
        for s in &e.steps {
            if let Some(p) = s.psi {
                compared += 1;
                let by_hand = p.grasp_quality
                    + p.grasp_quality * p.after_lift
                    + (1.0 - p.grasp_quality) * p.now;
                assert!((p.psi_grasp - by_hand).abs() < 1e-12, "{p:?}");
                assert_eq!(p.now, s.quality_before);
                assert_eq!(
                    s.action == Action::Push,
                    p.psi_push > p.psi_grasp,
                    "{rule:?}: {s:?}"
                );
            }
        }
        assert!(compared > 0, "{rule:?}: no Ψ comparison in {e:?}");
    }
}

fn planned(target: u32, vector: [f32; 2]) -> PlannedPush {
    PlannedPush { target, vector }
}

#[test]
fn the_core_predictor_uses_the_other_objects_and_the_target_alone() {
    let bin = BinSpec::default();
    let (state, shapes) = lone_box([0.02; 3], 500.0, bin.min[0] + 0.1, bin.min[1] + 0.1);
    let grasp = budge_sim::grasp::GraspConfig::default();
    let now = budge_sim::study::assess(&state, &shapes, &grasp, 5).unwrap();
    let (after_push, after_lift) =
        predict_without_simulation(&state, &shapes, &now, planned(0, [0.05, 0.0]), 0, &grasp, 5)
            .unwrap();
    // Lifting the only object leaves nothing; alone and moved 5 cm it is still graspable.
    assert_eq!(after_lift, 0.0);
    assert!(after_push > 0.5, "{after_push}");
    assert!(
        predict_without_simulation(&state, &shapes, &now, planned(9, [0.0; 2]), 0, &grasp, 5)
            .is_err(),
        "an unknown target is refused"
    );
}

fn budge_sim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_budge-sim"))
}

const ARGS: [&str; 10] = [
    "episodes",
    "--heaps",
    "3",
    "--objects",
    "procedural",
    "--count",
    "4",
    "--policy",
    "boundary_shear",
    "--seed=2",
];
const OUTPUTS: [&str; 5] = [
    "episodes.csv",
    "report.json",
    "report.md",
    "cumulative-picks.png",
    "picks-per-hour.png",
];

fn ok(o: &Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn run_in(out: &Path, extra: &[&str], threads: &str) -> Output {
    budge_sim()
        .args(ARGS)
        .args(extra)
        .arg("--out")
        .arg(out)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .unwrap()
}

fn same_outputs(a: &Path, b: &Path) {
    for f in OUTPUTS {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

#[test]
fn outputs_are_identical_across_threads_shards_and_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    ok(&run_in(&d.join("one"), &[], "1"));
    ok(&run_in(&d.join("two"), &[], "2"));
    same_outputs(&d.join("one"), &d.join("two"));
    for i in 0..2 {
        ok(&run_in(
            &d.join(format!("s{i}")),
            &["--shard", &format!("{i}/2")],
            "2",
        ));
    }
    ok(&budge_sim()
        .args(["episodes", "analyse"])
        .arg(d.join("s1"))
        .arg(d.join("s0"))
        .arg("--out")
        .arg(d.join("merged"))
        .output()
        .unwrap());
    same_outputs(&d.join("one"), &d.join("merged"));
    // A torn journal resumes to the same outputs; other arguments are refused by name.
    let journal = std::fs::read_to_string(d.join("one/journal.jsonl")).unwrap();
    let lines: Vec<&str> = journal.split_inclusive('\n').collect();
    std::fs::create_dir_all(d.join("torn")).unwrap();
    std::fs::write(
        d.join("torn/journal.jsonl"),
        format!("{}{}", lines[0], &lines[1][..lines[1].len() / 2]),
    )
    .unwrap();
    // Before the resume, --partial reports the heaps journaled so far and says so.
    ok(&budge_sim()
        .args(["episodes", "analyse", "--partial"])
        .arg(d.join("torn"))
        .arg("--out")
        .arg(d.join("partial"))
        .output()
        .unwrap());
    let md = std::fs::read_to_string(d.join("partial/report.md")).unwrap();
    assert!(md.contains("Partial run: 0 of its 3 heaps"), "{md}");
    ok(&run_in(&d.join("torn"), &["--resume"], "2"));
    same_outputs(&d.join("one"), &d.join("torn"));
    let o = run_in(&d.join("torn"), &["--resume", "--threshold", "0.4"], "2");
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("--threshold: journal 0.5, now 0.4"), "{e}");
    // A study journal is not an episodes journal.
    ok(&budge_sim()
        .args(["study", "--heaps", "1", "--objects", "procedural", "--out"])
        .arg(d.join("study"))
        .output()
        .unwrap());
    let o = budge_sim()
        .args(["episodes", "analyse"])
        .arg(d.join("study"))
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("budge-sim-study-journal"),
        "{e}"
    );
}

#[test]
fn bad_arguments_are_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    for (args, says) in [
        (vec!["--threshold", "1.5"], "threshold"),
        (vec!["--rule", "sometimes"], "not a rule"),
        (vec!["--policy", "sideways"], "sideways"),
        (vec!["--push-seconds", "0"], "seconds"),
        (vec!["--shard", "2/2"], "shard"),
    ] {
        let o = budge_sim()
            .arg("episodes")
            .args(&args)
            .arg("--out")
            .arg(tmp.path().join("bad"))
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(says), "{args:?}: {e}");
    }
    assert!(!tmp.path().join("bad/journal.jsonl").exists());
}
