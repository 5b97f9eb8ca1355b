//! The regression corpus of broken promises (`tests/promises/`): every push `budge-sim
//! validate` found breaking a promise was saved as its heap file plus a case file naming the
//! policy, the perception arm, the promise and what was measured (the 1,000-heap truth runs
//! in full; `scripts/promise-corpus.py` writes them). Each case is
//! replayed with today's planner and simulator: a `fixed` case must now keep the promise (or
//! the planner now refuses the push), and a `documented` case is a limit the core's
//! documentation states (`core/README.md`, "What the clearance checker promises, and what it
//! cannot"): it must still break the same promise, so the documentation stays true; once it
//! holds, move it to `fixed`. A scan case (`perception: scan`) replays with scan perception:
//! the heap rendered from its seed's camera and segmented by the host's pipeline, as validate
//! did; a documented one also records why it broke (`scan_cause`, by the render's labels),
//! and must still break for that reason.
//!
//! `BUDGE_PROMISES_FIXED_BY="what fixed them" cargo test -p budge-sim --release --test
//! promises` (what `scripts/promise-corpus.py --refresh` runs) moves every documented case
//! that now holds to `fixed`, its cause saying what fixed it, and rewrites the cause of a
//! documented scan case that still breaks but for another reason; a fixed case broken again
//! still fails.

use std::path::{Path, PathBuf};

use budge_sim::heap::build_shapes;
use budge_sim::objects::Library;
use budge_sim::state::HeapState;
use budge_sim::study::rollout::Perception;
use budge_sim::study::{seed_for, Stream};
use budge_sim::truth::TruthCluster;
use budge_sim::validate::report::ScanCause;
use budge_sim::validate::run::clusters_seen;
use budge_sim::validate::{check_push, Promise, ValidateConfig, ValidateSettings};
use serde::{Deserialize, Serialize};

#[derive(Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
enum Status {
    Fixed,
    Documented,
}

/// One `*.case.json`.
#[derive(Debug, Deserialize, Serialize)]
struct Case {
    /// The heap file, beside the case file.
    heap: String,
    policy: String,
    perception: Perception,
    promise: Promise,
    status: Status,
    /// What validate measured when it found the case.
    found: String,
    /// Why it broke, and what fixed it or where the limit is documented.
    cause: String,
    /// With scan perception, the cause by the render's labels when it was found.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    scan_cause: Option<ScanCause>,
}

/// What the planner saw on one heap: its clusters and each cluster's objects.
type Seen = (Vec<TruthCluster>, Vec<Vec<(u32, usize)>>);

fn cases() -> Vec<(PathBuf, Case)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/promises");
    let mut out: Vec<(PathBuf, Case)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(".case.json"))
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            let case: Case =
                serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            (p, case)
        })
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

#[test]
fn every_case_of_the_corpus_replays_as_its_status_says() {
    let fixed_by = std::env::var("BUDGE_PROMISES_FIXED_BY").ok();
    let mut cases = cases();
    assert!(!cases.is_empty(), "the corpus is empty");
    let mut failures = Vec::new();
    let mut moved = 0;
    let mut recaused = 0;
    // A heap's perception is the same for every case on it: render and segment it once.
    let mut seen: std::collections::HashMap<(PathBuf, bool), Seen> = Default::default();
    for (path, case) in &mut cases {
        assert!(
            !case.found.is_empty() && !case.cause.is_empty(),
            "{}",
            path.display()
        );
        let heap = path.with_file_name(&case.heap);
        let state = HeapState::load(&heap).unwrap();
        let lib = Library::for_state(None, &state).unwrap();
        let shapes = build_shapes(&lib, &state).unwrap();
        let (clusters, objects): &Seen = seen
            .entry((heap.clone(), case.perception == Perception::Scan))
            .or_insert_with(|| {
                clusters_seen(&state, &shapes, case.perception, state.seed).unwrap()
            });
        let policy = budge::Policy::from_name(&case.policy).unwrap();
        let config = ValidateConfig::new(ValidateSettings {
            seed: 0,
            heaps: 1,
            perception: case.perception,
            objects: "corpus".into(),
        });
        let baseline = seed_for(state.seed, Stream::Baseline, 0);
        let checked = check_push(
            &state, &shapes, clusters, objects, policy, &config, baseline,
        )
        .unwrap();
        let broken = checked
            .check
            .verdicts
            .as_ref()
            .is_some_and(|v| v.get(case.promise).is_broken());
        let name = path.file_name().unwrap().to_string_lossy();
        let cause = ScanCause::of(&checked.check, objects);
        if let (true, Some(was)) = (broken && case.status == Status::Documented, case.scan_cause) {
            match (cause, &fixed_by) {
                (Some(now), _) if now == was => {}
                (Some(now), Some(reason)) => {
                    // Still broken, for another reason since the change: say both.
                    case.scan_cause = Some(now);
                    case.cause = format!(
                        "broken by {} since {reason} (documented before as {}: {})",
                        now.name(),
                        was.name(),
                        case.cause
                    );
                    let text = serde_json::to_string_pretty(&case).unwrap() + "\n";
                    std::fs::write(&*path, text).unwrap();
                    recaused += 1;
                }
                _ => failures.push(format!(
                    "{name}: documented as broken by {}, now broken by {}: \
                     re-document it (promise-corpus.py --refresh)",
                    was.name(),
                    cause.map_or("nothing", ScanCause::name)
                )),
            }
        }
        let status = if case.status == Status::Fixed {
            Status::Fixed
        } else {
            Status::Documented
        };
        match (status, broken) {
            (Status::Fixed, true) => failures.push(format!(
                "{name}: fixed, but {} is broken again: {:?}",
                case.promise.name(),
                checked.check.verdicts.map(|v| v.get(case.promise).clone())
            )),
            (Status::Documented, false) => match &fixed_by {
                Some(reason) => {
                    case.status = Status::Fixed;
                    case.cause = format!("{reason} (documented before as: {})", case.cause);
                    let text = serde_json::to_string_pretty(&case).unwrap() + "\n";
                    std::fs::write(&*path, text).unwrap();
                    moved += 1;
                }
                None => failures.push(format!(
                    "{name}: documented as a limit, but {} now holds: mark it fixed",
                    case.promise.name()
                )),
            },
            _ => {}
        }
    }
    if fixed_by.is_some() {
        eprintln!("{moved} documented cases now hold: moved to fixed");
        eprintln!("{recaused} documented scan cases break for another cause now: cause rewritten");
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
