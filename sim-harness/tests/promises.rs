//! The regression corpus of broken promises (`tests/promises/`): every push `budge-sim
//! validate` found breaking a promise was saved as its heap file plus a case file naming the
//! policy, the perception arm, the promise and what was measured (the 1,000-heap truth runs
//! in full; `scripts/promise-corpus.py` writes them). Each case is
//! replayed with today's planner and simulator: a `fixed` case must now keep the promise (or
//! the planner now refuses the push), and a `documented` case is a limit the core's
//! documentation states (`core/README.md`, "What the clearance checker promises, and what it
//! cannot"): it must still break the same promise, so the documentation stays true; once it
//! holds, move it to `fixed`.

use std::path::{Path, PathBuf};

use budge_sim::heap::build_shapes;
use budge_sim::objects::Library;
use budge_sim::state::HeapState;
use budge_sim::study::rollout::Perception;
use budge_sim::study::{seed_for, Stream};
use budge_sim::validate::run::clusters_seen;
use budge_sim::validate::{check_push, Promise, ValidateConfig, ValidateSettings};
use serde::Deserialize;

#[derive(Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
enum Status {
    Fixed,
    Documented,
}

/// One `*.case.json`.
#[derive(Debug, Deserialize)]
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
}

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
    let cases = cases();
    assert!(!cases.is_empty(), "the corpus is empty");
    let mut failures = Vec::new();
    for (path, case) in &cases {
        assert!(
            !case.found.is_empty() && !case.cause.is_empty(),
            "{}",
            path.display()
        );
        let heap = path.with_file_name(&case.heap);
        let state = HeapState::load(&heap).unwrap();
        let lib = Library::for_state(None, &state).unwrap();
        let shapes = build_shapes(&lib, &state).unwrap();
        let (clusters, _) = clusters_seen(&state, &shapes, case.perception, state.seed).unwrap();
        let policy = budge::Policy::from_name(&case.policy).unwrap();
        let config = ValidateConfig::new(ValidateSettings {
            seed: 0,
            heaps: 1,
            perception: case.perception,
            objects: "corpus".into(),
        });
        let baseline = seed_for(state.seed, Stream::Baseline, 0);
        let checked = check_push(&state, &shapes, &clusters, policy, &config, baseline).unwrap();
        let broken = checked
            .check
            .verdicts
            .as_ref()
            .is_some_and(|v| v.get(case.promise).is_broken());
        let name = path.file_name().unwrap().to_string_lossy();
        match (&case.status, broken) {
            (Status::Fixed, true) => failures.push(format!(
                "{name}: fixed, but {} is broken again: {:?}",
                case.promise.name(),
                checked.check.verdicts.map(|v| v.get(case.promise).clone())
            )),
            (Status::Documented, false) => failures.push(format!(
                "{name}: documented as a limit, but {} now holds: mark it fixed",
                case.promise.name()
            )),
            _ => {}
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
