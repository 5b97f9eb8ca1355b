//! The §VI study: Algorithm 1 on known heaps, the rollout's records, the improvable filter,
//! determinism of a whole small study, and the command line's refusals.
//!
//! Fast: procedural boxes, few objects, and an oracle with fewer grasp samples and perturbed
//! worlds than the default (the model is the same).

use std::process::Command;

use budge_sim::grasp::GraspConfig;
use budge_sim::heap::{HeapParams, ObjectSet};
use budge_sim::objects::{Library, ObjectShape, ShapeSpec};
use budge_sim::state::{BinSpec, HeapState, ObjectState};
use budge_sim::study::analysis::{improvable_heaps, observations, Metric, RecordStats};
use budge_sim::study::dataset::{
    grasp_until_stuck, DatasetEntry, DatasetParams, Outcome, RecordReason, ENTRY_FORMAT,
    ENTRY_FORMAT_VERSION,
};
use budge_sim::study::grids::{choose_heap, render_heap_grid, GridChoice};
use budge_sim::study::rollout::{rollout, Perception, PolicyRecord, ProximityModel, RolloutParams};
use budge_sim::study::run::{run, write_outputs, StudyConfig};
use budge_sim::study::tables::records_csv;
use budge_sim::study::{assess, Qualities};
use budge_sim::world::{SimParams, World};

/// The default oracle with 30 grasps per object and gripper and 10 perturbed worlds.
fn fast_grasp() -> GraspConfig {
    let mut g = GraspConfig::default();
    g.jaw.grasps_per_object = 30;
    g.suction.grasps_per_object = 30;
    g.robust.samples = 10;
    g
}

fn fast_dataset() -> DatasetParams {
    DatasetParams {
        heap: HeapParams {
            objects: ObjectSet::Procedural,
            count_range: [3, 5],
            ..HeapParams::default()
        },
        grasp: fast_grasp(),
        ..DatasetParams::default()
    }
}

/// Boxes (half extents, metres) resting on the floor at these (x, y), settled.
fn boxes(items: &[([f32; 2], [f32; 3])]) -> (HeapState, Vec<ObjectShape>) {
    let lib = Library::bundled().unwrap();
    let mut state = HeapState::new(BinSpec::default(), 11);
    let mut shapes = Vec::new();
    for (id, (xy, half)) in items.iter().enumerate() {
        let spec = ShapeSpec::Cuboid {
            half_extents: *half,
        };
        shapes.push(lib.build(&spec).unwrap());
        state.objects.push(ObjectState::placed(
            id as u32,
            spec,
            800.0,
            0.5,
            [xy[0], xy[1], half[2] + 0.001],
            [0.0, 0.0, 0.0, 1.0],
        ));
    }
    let mut world = World::from_state(&state, &shapes, SimParams::default()).unwrap();
    assert!(world.settle().at_rest);
    (world.state(), shapes)
}

fn entry_of(state: HeapState, seed: u64, oracle_seed: u64, quality: Qualities) -> DatasetEntry {
    DatasetEntry {
        format: ENTRY_FORMAT.into(),
        version: ENTRY_FORMAT_VERSION,
        heap_index: 0,
        seed,
        reason: RecordReason::LowQuality,
        step: 0,
        oracle_seed,
        quality,
        friction: 0.5,
        dropped: state.objects.len(),
        objects: state.objects.len(),
        attempts: Vec::new(),
        state,
    }
}

#[test]
fn a_free_graspable_box_is_grasped_out_not_recorded() {
    let (state, shapes) = boxes(&[([0.25, 0.20], [0.02, 0.015, 0.015])]);
    let params = fast_dataset();
    let run = grasp_until_stuck(state, shapes, &params, 0, 5).unwrap();
    assert!(matches!(run.outcome, Outcome::Cleared), "{:?}", run.entry());
    let q0 = run.start.initial_quality.unwrap().overall;
    assert!(q0 > params.threshold, "a free 4 x 3 x 3 cm box: Q*_o {q0}");
    let last = run.attempts.last().unwrap();
    assert!(last.succeeded && last.object_id == 0, "{:?}", run.attempts);
    // Every failure was a draw at or above the grasp's quality, every success below it.
    for a in &run.attempts {
        assert_eq!(a.succeeded, a.draw < a.quality.overall, "{a:?}");
    }
}

#[test]
fn a_heap_at_or_below_the_threshold_is_recorded_as_low_quality() {
    let (state, shapes) = boxes(&[
        ([0.20, 0.20], [0.02, 0.015, 0.015]),
        ([0.30, 0.20], [0.015, 0.02, 0.02]),
    ]);
    let mut params = fast_dataset();
    // The oracle's seed at step 0 of heap seed 9, as Algorithm 1 draws it.
    let seed0 = budge_sim::study::seed_for(9, budge_sim::study::Stream::Oracle, 0);
    let best = assess(&state, &shapes, &params.grasp, seed0)
        .unwrap()
        .qualities()
        .overall;
    assert!(best > 0.0);
    params.threshold = best; // Q*_o ≤ threshold: recorded at once, nothing grasped
    let run = grasp_until_stuck(state.clone(), shapes.clone(), &params, 0, 9).unwrap();
    let entry = run.entry().expect("recorded");
    assert_eq!(entry.reason, RecordReason::LowQuality);
    assert!(run.attempts.is_empty());
    assert_eq!(entry.quality.overall, best);
    assert_eq!(entry.oracle_seed, seed0);
    assert_eq!(entry.state, state);
    // Just above the best grasp's quality would be no different; just below it, the robot
    // grasps.
    params.threshold = best - 0.01;
    let run = grasp_until_stuck(state, shapes, &params, 0, 9).unwrap();
    assert!(!run.attempts.is_empty());
}

#[test]
fn recorded_heaps_follow_algorithm_1() {
    // Several sampled heaps: every recorded heap is either at or below the threshold or
    // ended on max_failures failed grasps in a row, and every success removed one object.
    let params = fast_dataset();
    let lib = Library::bundled().unwrap();
    let mut recorded = 0;
    for i in 0..4 {
        let seed = budge_sim::study::heap_seed(1, i);
        let run = budge_sim::study::dataset::generate(&lib, &params, i, seed).unwrap();
        let left = run.start.dropped - run.start.lost_in_drop;
        let removed = run.attempts.iter().filter(|a| a.succeeded).count()
            + run.attempts.iter().map(|a| a.lost.len()).sum::<usize>();
        match run.entry() {
            Some(e) => {
                recorded += 1;
                assert_eq!(e.objects, left - removed);
                assert_eq!(e.objects, e.state.objects.len());
                assert_eq!(e.step, run.attempts.len());
                match e.reason {
                    RecordReason::LowQuality => {
                        assert!(e.quality.overall <= params.threshold, "{e:?}")
                    }
                    RecordReason::ConsecutiveFailures => {
                        let tail = &run.attempts[run.attempts.len() - params.max_failures..];
                        assert!(tail.iter().all(|a| !a.succeeded), "{:?}", run.attempts);
                    }
                }
            }
            None => assert_eq!(removed, left, "cleared: {:?}", run.attempts),
        }
        for a in &run.attempts {
            assert!(a.quality.overall > params.threshold, "{a:?}");
        }
    }
    assert!(recorded > 0, "no heap of four was recorded");
}

#[test]
fn rollout_gives_one_record_per_policy_and_no_push_means_no_change() {
    // One box alone: the quasi-random baseline always pushes it, the policies that need two
    // objects (boundary shear, free space) find no push.
    let (state, shapes) = boxes(&[([0.25, 0.20], [0.02, 0.015, 0.015])]);
    let params = RolloutParams {
        grasp: fast_grasp(),
        ..RolloutParams::default()
    };
    let q = assess(&state, &shapes, &params.grasp, 3)
        .unwrap()
        .qualities();
    let entry = entry_of(state.clone(), 21, 3, q);
    let records = rollout(&entry, &shapes, &params).unwrap();
    assert_eq!(records.len(), budge::Policy::ALL.len());
    // Measured with the heap's independent measurement seed; the recording seed's Q* beside it.
    let measure = budge_sim::study::measure_seeds(21, 1)[0];
    assert_ne!(measure, 3);
    let measured = assess(&state, &shapes, &params.grasp, measure)
        .unwrap()
        .qualities();
    for (i, (r, p)) in records.iter().zip(budge::Policy::ALL).enumerate() {
        assert_eq!((r.policy_index, r.policy.as_str()), (i, p.name()));
        assert_eq!(r.quality_before, measured, "{r:?}");
        assert_eq!((r.quality_recording, r.oracle_seed), (q, measure), "{r:?}");
        let values = [
            r.separation_before,
            r.separation_after,
            r.separation_gain,
            r.gain.jaw,
            r.gain.suction,
            r.gain.overall,
        ];
        assert!(values.iter().all(|v| v.is_finite()), "{r:?}");
        if r.pushed {
            assert!(r.no_push_reason.is_none() && r.start.is_some(), "{r:?}");
            // The core computes gains in f32.
            let exact = r.quality_after.overall - r.quality_before.overall;
            assert!((r.gain.overall - exact).abs() <= 1e-6, "{r:?}");
        } else {
            assert!(r.no_push_reason.is_some(), "{r:?}");
            assert_eq!(r.gain, Qualities::NONE);
            assert_eq!(r.separation_gain, 0.0);
            assert_eq!(r.quality_after, r.quality_before);
        }
    }
    assert!(
        records[0].pushed,
        "the baseline found no push: {:?}",
        records[0]
    );
    assert!(
        records[0].separation_gain != 0.0,
        "the pushed box did not move"
    );
    assert!(
        records.iter().any(|r| !r.pushed),
        "every policy pushed a lone box"
    );
}

fn record(heap: u64, policy: usize, overall: f64) -> PolicyRecord {
    PolicyRecord {
        heap_index: heap as usize,
        heap_seed: heap,
        policy_index: policy,
        policy: budge::Policy::ALL[policy].name().into(),
        pushed: overall != 0.0,
        no_push_reason: None,
        target_id: None,
        start: None,
        end: None,
        score: None,
        pusher_crossed_wall: false,
        settled: true,
        escaped: Vec::new(),
        sunk: Vec::new(),
        objects_before: 2,
        objects_after: 2,
        separation_before: 0.1,
        separation_after: 0.1,
        separation_gain: 0.5 * overall,
        oracle_seed: 0,
        oracle_repeats: 1,
        quality_recording: Qualities::NONE,
        quality_before: Qualities::NONE,
        quality_after: Qualities::NONE,
        gain: Qualities {
            jaw: overall,
            suction: 0.0,
            overall,
        },
    }
}

#[test]
fn fig4_and_fig5_show_the_heaps_with_the_widest_margin() {
    // Heaps 10-12: every policy above the baseline, the worst policy gaining 0.05, 0.2 and
    // 0.02 (heap 12 by the widest margin, which is not the criterion); heap 13: the baseline
    // above every policy; heap 14: one policy ties the baseline.
    let gains = [
        (10, [0.0, 0.05, 0.1, 0.2, 0.3]),
        (11, [0.1, 0.2, 0.3, 0.2, 0.25]),
        (12, [-0.3, 0.02, 0.1, 0.1, 0.1]),
        (13, [0.3, 0.0, 0.1, -0.1, 0.2]),
        (14, [0.2, 0.2, 0.3, 0.4, 0.5]),
    ];
    let records: Vec<PolicyRecord> = gains
        .iter()
        .flat_map(|(h, g)| g.iter().enumerate().map(|(p, v)| record(*h, p, *v)))
        .collect();
    let records: Vec<RecordStats> = records.iter().map(RecordStats::of).collect();
    assert_eq!(
        choose_heap(&records, GridChoice::PoliciesBeatBaseline),
        Some(11)
    );
    assert_eq!(
        choose_heap(&records, GridChoice::BaselineBeatsPolicies),
        Some(13)
    );
    assert_eq!(
        choose_heap(&records[..5], GridChoice::BaselineBeatsPolicies),
        None
    );
}

#[test]
fn improvable_heaps_are_those_some_policy_improved() {
    let gains: [(u64, [f64; 5]); 4] = [
        (10, [0.0, 0.0, 0.0, 0.0, 0.0]),      // nothing moved: rejected
        (11, [0.2, -0.1, 0.0, 0.0, 0.0]),     // only the baseline improved: kept
        (12, [-0.3, -0.1, -0.2, 0.0, -0.04]), // every push hurt: rejected
        (13, [0.0, 0.0, 0.0, 0.0, 0.04]),     // the last policy improved: kept
    ];
    let records: Vec<PolicyRecord> = gains
        .iter()
        .flat_map(|(h, g)| g.iter().enumerate().map(|(p, v)| record(*h, p, *v)))
        .collect();
    let records: Vec<RecordStats> = records.iter().map(RecordStats::of).collect();
    let kept = improvable_heaps(&records);
    assert_eq!(kept, vec![11, 13]);
    let obs = observations(&records, &kept, Metric::OverallGain);
    assert_eq!(obs.len(), 10);
    assert!(obs.iter().all(|o| o.heap == 11 || o.heap == 13));
    assert_eq!(obs[0].value, 0.2);
    let d = observations(&records, &kept, Metric::SeparationGain);
    assert_eq!(d[0].value, 0.1);
}

fn small_study(seed: u64) -> StudyConfig {
    let dataset = fast_dataset();
    StudyConfig {
        settings: budge_sim::study::analysis::StudySettings {
            seed,
            heaps: 3,
            objects: "procedural".into(),
            perception: Perception::Truth,
            threshold: dataset.threshold,
            max_failures: dataset.max_failures,
            oracle_repeats: 1,
            proximity: Default::default(),
        },
        rollout: RolloutParams {
            grasp: dataset.grasp,
            ..RolloutParams::default()
        },
        dataset,
        shard: budge_sim::study::journal::Shard::WHOLE,
    }
}

#[test]
fn the_same_study_twice_gives_identical_records_and_report() {
    let lib = Library::bundled().unwrap();
    let config = small_study(4);
    let dir = tempfile::tempdir().unwrap();
    let a = run(&lib, &config, &dir.path().join("a"), false, &|_| {}).unwrap();
    // Once more on a single thread: the result must not depend on the thread count.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let b = pool.install(|| run(&lib, &config, &dir.path().join("b"), false, &|_| {}).unwrap());
    let (a_records, b_records) = (a.records().unwrap(), b.records().unwrap());
    assert!(
        !a_records.is_empty(),
        "no heap recorded: {:?}",
        a.report.counts
    );
    assert_eq!(records_csv(&a_records), records_csv(&b_records));
    // The records.csv streamed from the journal is the one built in memory.
    let out = dir.path().join("a");
    write_outputs(&a, &out).unwrap();
    assert_eq!(
        std::fs::read_to_string(out.join("records.csv")).unwrap(),
        records_csv(&a_records)
    );
    assert_eq!(
        serde_json::to_string(&a.report).unwrap(),
        serde_json::to_string(&b.report).unwrap()
    );
    // Fig. 4/5 grid of a recorded heap: its pushes replayed from the dataset file start where
    // the records say (else refused), 5 columns of before over after.
    let seed = a_records[0].heap_seed;
    let grid = dir.path().join("grid.png");
    render_heap_grid(&a.report, &a_records, seed, &dir.path().join("a"), &grid).unwrap();
    let png = tiny_skia::Pixmap::load_png(&grid).unwrap();
    // Five panels side by side, two rows.
    assert!(
        png.width() > png.height() * 3 / 2,
        "{}x{}",
        png.width(),
        png.height()
    );
    let mut tampered = a_records.clone();
    let pushed = tampered
        .iter_mut()
        .find(|r| r.heap_seed == seed && r.pushed)
        .unwrap();
    pushed.start = pushed.start.map(|p| [p[0] + 0.01, p[1], p[2]]);
    let e = render_heap_grid(&a.report, &tampered, seed, &dir.path().join("a"), &grid);
    assert!(
        e.as_ref()
            .is_err_and(|e| e.to_string().contains("replayed")),
        "{e:?}"
    );
    // A different seed is a different study.
    let c = run(&lib, &small_study(5), &dir.path().join("c"), false, &|_| {}).unwrap();
    assert_ne!(records_csv(&a_records), records_csv(&c.records().unwrap()));
    // Floats in the CSV read back to the same bits.
    let csv = records_csv(&a_records);
    let mut reader = csv::Reader::from_reader(csv.as_bytes());
    let header = reader.headers().unwrap().clone();
    let col = header.iter().position(|h| h == "separation_gain").unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), a_records.len());
    for (fields, r) in rows.iter().zip(&a_records) {
        assert_eq!(fields.len(), header.len(), "{fields:?}");
        let v: f64 = fields[col].parse().unwrap();
        assert_eq!(v.to_bits(), r.separation_gain.to_bits());
    }
}

#[test]
fn bad_configurations_are_refused() {
    let mut c = small_study(0);
    c.settings.heaps = 0;
    assert!(c.check().is_err());
    let mut c = small_study(0);
    c.dataset.threshold = 1.5;
    assert!(c.check().is_err());
    let mut c = small_study(0);
    c.dataset.max_failures = 0;
    assert!(c.check().is_err());
    let mut c = small_study(0);
    c.dataset.grasp.robust.samples = 0;
    assert!(c.check().is_err());
    let mut c = small_study(0);
    (c.rollout.oracle_repeats, c.settings.oracle_repeats) = (0, 0);
    assert!(c.check().is_err());
    let mut c = small_study(0);
    c.rollout.oracle_repeats = 2;
    assert!(c.check().is_err(), "settings and rollout disagree");
    let mut c = small_study(0);
    c.shard = budge_sim::study::journal::Shard { index: 3, count: 3 };
    assert!(c.check().is_err());
    let mut c = small_study(0);
    c.rollout.planner = ProximityModel::Centroid.planner();
    assert!(c.check().is_err(), "settings and planner disagree");
    let mut c = small_study(0);
    c.rollout.planner.push_length = -0.05;
    assert!(
        c.check().is_err(),
        "a planner configuration the core refuses"
    );
}

#[test]
fn the_proximity_model_reaches_the_planner() {
    // A long box A with a thin box B beside it (centres 3.5 cm apart, footprints 2.5 cm) and a
    // small cube C off A's end (centres 7.5 cm apart, footprints 5 mm): the closest pair is
    // A-B by centroids and A-C by footprints, so boundary shear pushes between other objects.
    let (state, shapes) = boxes(&[
        ([0.15, 0.20], [0.06, 0.005, 0.015]),
        ([0.15, 0.235], [0.06, 0.005, 0.015]),
        ([0.225, 0.20], [0.01, 0.01, 0.015]),
    ]);
    let shear = budge::Policy::ALL
        .iter()
        .position(|p| *p == budge::Policy::BoundaryShear)
        .unwrap();
    let start = |proximity: ProximityModel| {
        let params = RolloutParams {
            grasp: fast_grasp(),
            planner: proximity.planner(),
            ..RolloutParams::default()
        };
        let q = assess(&state, &shapes, &params.grasp, 3)
            .unwrap()
            .qualities();
        let entry = entry_of(state.clone(), 23, 3, q);
        let r = rollout(&entry, &shapes, &params)
            .unwrap()
            .swap_remove(shear);
        assert!(r.pushed, "{proximity:?}: {r:?}");
        r.start
    };
    assert_ne!(
        start(ProximityModel::Footprint),
        start(ProximityModel::Centroid)
    );
}

#[test]
fn bad_command_lines_exit_with_code_2() {
    let out_dir = tempfile::tempdir().unwrap();
    let out = out_dir.path().to_str().unwrap();
    for (args, says) in [
        (vec!["--heaps", "0"], "heaps"),
        (vec!["--threshold", "1.5"], "threshold"),
        (vec!["--threshold", "x"], "threshold"),
        (vec!["--objects", "teapots"], "objects"),
        (vec!["--perception", "lidar"], "perception"),
        (vec!["--max-failures", "0"], "max-failures"),
        (vec!["--seed", "x"], "seed"),
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_budge-sim"))
            .arg("study")
            .args(&args)
            .args(["--out", out])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(says), "{args:?}: {stderr}");
    }
    // Nothing was written by the refused runs.
    assert_eq!(std::fs::read_dir(out_dir.path()).unwrap().count(), 0);
}

#[test]
fn scan_perception_plans_on_segmented_clusters() {
    // Two boxes apart: the host segments the simulated scan into two clusters, the baseline
    // pushes one of them, and the target is named by a real object id.
    let (state, shapes) = boxes(&[
        ([0.15, 0.20], [0.02, 0.015, 0.015]),
        ([0.33, 0.22], [0.015, 0.02, 0.02]),
    ]);
    let params = RolloutParams {
        grasp: fast_grasp(),
        perception: Perception::Scan,
        ..RolloutParams::default()
    };
    let q = assess(&state, &shapes, &params.grasp, 3)
        .unwrap()
        .qualities();
    let entry = entry_of(state, 22, 3, q);
    let records = rollout(&entry, &shapes, &params).unwrap();
    assert_eq!(records.len(), budge::Policy::ALL.len());
    let baseline = &records[0];
    assert!(baseline.pushed, "{baseline:?}");
    assert!(matches!(baseline.target_id, Some(0 | 1)), "{baseline:?}");
    assert!(baseline.separation_gain != 0.0, "{baseline:?}");
}

#[test]
fn a_study_without_improvable_heaps_reports_why_instead_of_failing() {
    use budge_sim::study::analysis::analyse;
    use budge_sim::study::figures::write_figures;
    use budge_sim::study::tables::report_markdown;
    let settings = small_study(0).settings;
    // Two heaps on which no policy raised Q*_o: both rejected, no statistic computable.
    let records: Vec<PolicyRecord> = [(1u64, 0.0), (2, -0.1)]
        .iter()
        .flat_map(|(h, v)| (0..5).map(move |p| record(*h, p, *v)))
        .collect();
    let stats: Vec<RecordStats> = records.iter().map(RecordStats::of).collect();
    let report = analyse(settings, &[], &stats);
    assert!(report.improvable_heaps.is_empty());
    for m in &report.metrics {
        assert!(
            m.summaries.is_none() && m.summaries_error.is_some(),
            "{m:?}"
        );
        assert!(m.anova.is_none() && m.anova_error.is_some(), "{m:?}");
        assert!(
            m.regression.is_none() && m.regression_error.is_some(),
            "{m:?}"
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let skipped = write_figures(&report, dir.path()).unwrap();
    assert_eq!(skipped, vec!["fig2.png", "fig3.png"]);
    assert!(report_markdown(&report).contains("not computed"));
}

#[test]
fn the_state_after_a_push_is_scored_with_the_oracle_seed_of_the_state_before() {
    // Common random numbers: replaying a policy's push and scoring the state after with the
    // heap's measurement seed (that of the state before) gives the record's qualities.
    let (state, shapes) = boxes(&[
        ([0.20, 0.20], [0.02, 0.015, 0.015]),
        ([0.245, 0.20], [0.015, 0.02, 0.02]),
    ]);
    let params = RolloutParams {
        grasp: fast_grasp(),
        ..RolloutParams::default()
    };
    let q = assess(&state, &shapes, &params.grasp, 8)
        .unwrap()
        .qualities();
    let entry = entry_of(state.clone(), 23, 8, q);
    let records = rollout(&entry, &shapes, &params).unwrap();
    let baseline_seed = budge_sim::study::seed_for(23, budge_sim::study::Stream::Baseline, 0);
    let mut checked = 0;
    for (r, policy) in records.iter().zip(budge::Policy::ALL) {
        if !r.pushed {
            continue;
        }
        let run = budge_sim::episode::plan_and_push(
            &state,
            &shapes,
            policy,
            baseline_seed,
            &params.planner,
            &params.push,
        )
        .unwrap();
        assert_eq!(Some(run.push.start), r.start, "{policy}");
        let after = run.outcome.state;
        assert_eq!(
            after.objects.len(),
            shapes.len(),
            "{policy}: an object left"
        );
        let measure = budge_sim::study::measure_seeds(23, 1)[0];
        assert_eq!(r.oracle_seed, measure);
        let same = assess(&after, &shapes, &params.grasp, measure)
            .unwrap()
            .qualities();
        assert_eq!(same, r.quality_after, "{policy}");
        checked += 1;
    }
    assert!(checked >= 2, "only {checked} policies pushed two boxes");
}
