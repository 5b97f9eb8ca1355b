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
//!
//! A case also records the push it is about (`push`: the target and the line as planned,
//! from the run's journal). A segmentation or contact change can make the planner plan
//! another push on the same heap, so the replay says which it is: the same push (same target,
//! start within [`SAME_START`], direction within [`SAME_HEADING_DEG`]), the same line lowered
//! elsewhere along it, another push (another line or target), or no push; a refresh writes that into the cause and `fixed_as` of every case it moves, records
//! the replayed push of a documented case that has none (it breaks the promise now), and the
//! test prints the tally (`BUDGE_PROMISES_LIST=1`: one line a case).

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

/// The push a case is about, as the planner planned it.
#[derive(Debug, Clone, Deserialize, Serialize)]
struct PlannedPush {
    /// The pushed object (with scan perception: the object with most of the cluster's points).
    target: u32,
    /// Fingertips lowered here, bin frame, metres.
    start: [f32; 3],
    /// Fingertips planned to stop here.
    end: [f32; 3],
    /// Where it was read: the run's journal (`TAG-ARM/sN`), or a replay and why.
    recorded: String,
}

/// Starts further apart than this (metres) are another push.
const SAME_START: f32 = 0.002;
/// Directions further apart than this (degrees) are another push.
const SAME_HEADING_DEG: f32 = 2.0;

fn heading_deg(p: &PlannedPush) -> f32 {
    (p.end[1] - p.start[1])
        .atan2(p.end[0] - p.start[0])
        .to_degrees()
}

/// How far `now` lies from `was` (metres, metres, degrees): its start from the old start,
/// its start from the old line (across it, and in height), and its turn.
fn apart(was: &PlannedPush, now: &PlannedPush) -> (f32, f32, f32) {
    let d = [0, 1, 2].map(|i| now.start[i] - was.start[i]);
    let along = [was.end[0] - was.start[0], was.end[1] - was.start[1]];
    let len = along[0].hypot(along[1]).max(f32::EPSILON);
    let across = (d[0] * along[1] - d[1] * along[0]).abs() / len;
    let turn = (heading_deg(now) - heading_deg(was) + 540.0).rem_euclid(360.0) - 180.0;
    (
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt(),
        across.hypot(d[2]),
        turn,
    )
}

/// What the planner plans on a case's heap today, against the push the case recorded.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
enum Replayed {
    /// The same target, start and direction.
    SamePush,
    /// The same target and line (direction, height and the start within [`SAME_START`] of
    /// the old line), lowered further along or back: the footprint moved its start.
    SameLineAnotherStart,
    /// The same target, on another line.
    AnotherLine,
    /// Another target.
    AnotherTarget,
    /// No push: the planner refuses every candidate.
    NoPush,
    /// The case recorded no push (found before pushes were recorded).
    NotRecorded,
}

impl Replayed {
    fn of(was: Option<&PlannedPush>, now: Option<&PlannedPush>) -> Self {
        match (was, now) {
            (_, None) => Self::NoPush,
            (None, Some(_)) => Self::NotRecorded,
            (Some(w), Some(n)) if w.target != n.target => Self::AnotherTarget,
            (Some(w), Some(n)) => {
                let (apart, off_line, turn) = apart(w, n);
                if turn.abs() > SAME_HEADING_DEG || off_line > SAME_START {
                    Self::AnotherLine
                } else if apart > SAME_START {
                    Self::SameLineAnotherStart
                } else {
                    Self::SamePush
                }
            }
        }
    }

    fn name(self) -> &'static str {
        match self {
            Self::SamePush => "the same push",
            Self::SameLineAnotherStart => "the same line from another start",
            Self::AnotherLine => "another push on the same target",
            Self::AnotherTarget => "another push, on another target",
            Self::NoPush => "no push",
            Self::NotRecorded => "a push (the broken one was not recorded)",
        }
    }
}

fn describe(p: &PlannedPush) -> String {
    format!(
        "target {} from ({:.1}, {:.1}, {:.1}) mm heading {:.1} deg",
        p.target,
        p.start[0] * 1e3,
        p.start[1] * 1e3,
        p.start[2] * 1e3,
        heading_deg(p)
    )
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
    /// The broken push, as planned (absent for cases found before pushes were recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    push: Option<PlannedPush>,
    /// For a case moved to `fixed` by a refresh: what the planner planned then.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fixed_as: Option<Replayed>,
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
    // BUDGE_PROMISES_LIST=1: one line a case (status, verdict, the push against the recorded).
    let list = std::env::var_os("BUDGE_PROMISES_LIST").is_some();
    let mut cases = cases();
    assert!(!cases.is_empty(), "the corpus is empty");
    let mut failures = Vec::new();
    let mut moved = 0;
    let mut recaused = 0;
    let mut recorded = 0;
    // (status, broken now, what the planner plans against the recorded push): cases.
    let mut tally: std::collections::HashMap<(&str, bool, Replayed), usize> = Default::default();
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
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let now = match (
            checked.check.target_id,
            checked.check.start,
            checked.check.end,
        ) {
            (Some(target), Some(start), Some(end)) => Some(PlannedPush {
                target,
                start,
                end,
                recorded: format!("replay, {}", fixed_by.as_deref().unwrap_or_default()),
            }),
            _ => None,
        };
        let replayed = Replayed::of(case.push.as_ref(), now.as_ref());
        let status_name = match case.status {
            Status::Fixed => "fixed",
            Status::Documented => "documented",
        };
        *tally.entry((status_name, broken, replayed)).or_default() += 1;
        if list {
            let apart = case.push.as_ref().zip(now.as_ref()).map(|(w, n)| {
                let (d, off, turn) = apart(w, n);
                format!(
                    "start {:.1} mm apart, {:.1} mm off the line, turned {turn:.1} deg",
                    d * 1e3,
                    off * 1e3
                )
            });
            eprintln!(
                "{name}\t{status_name}\t{}\t{}\t{}",
                if broken { "broken" } else { "holds" },
                replayed.name(),
                apart.unwrap_or_default()
            );
        }
        let mut rewrite = false;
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
                    rewrite = true;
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
        match (&case.status, broken) {
            (Status::Fixed, true) => failures.push(format!(
                "{name}: fixed, but {} is broken again ({} as recorded): {:?}",
                case.promise.name(),
                replayed.name(),
                checked.check.verdicts.map(|v| v.get(case.promise).clone())
            )),
            (Status::Documented, false) => match &fixed_by {
                Some(reason) => {
                    let what = match (replayed, &now, &case.push) {
                        (Replayed::SameLineAnotherStart, Some(n), Some(w)) => format!(
                            "the planner now lowers the pusher elsewhere on the same line, \
                             {}, which keeps it (the broken one: {})",
                            describe(n),
                            describe(w)
                        ),
                        (Replayed::AnotherLine | Replayed::AnotherTarget, Some(n), Some(w)) => {
                            format!(
                                "the planner now plans another push, {}, which keeps it \
                                 (the broken one: {})",
                                describe(n),
                                describe(w)
                            )
                        }
                        (Replayed::NoPush, _, _) => format!(
                            "the planner now plans no push ({})",
                            checked.check.no_push_reason.as_deref().unwrap_or("refused")
                        ),
                        (Replayed::SamePush, _, _) => "the same push now keeps it".into(),
                        _ => "the push planned now keeps it (the broken push was not \
                              recorded, so whether it is the same is not known)"
                            .into(),
                    };
                    case.status = Status::Fixed;
                    case.fixed_as = Some(replayed);
                    case.cause = format!("{reason}: {what} (documented before as: {})", case.cause);
                    rewrite = true;
                    moved += 1;
                }
                None => failures.push(format!(
                    "{name}: documented as a limit, but {} now holds ({} as recorded): \
                     mark it fixed (promise-corpus.py --refresh)",
                    case.promise.name(),
                    replayed.name()
                )),
            },
            (Status::Documented, true) if case.push.is_none() && fixed_by.is_some() => {
                // The push that breaks it now is the documented one from here on.
                case.push = now;
                rewrite = true;
                recorded += 1;
            }
            _ => {}
        }
        if rewrite {
            let text = serde_json::to_string_pretty(&case).unwrap() + "\n";
            std::fs::write(&*path, text).unwrap();
        }
    }
    eprintln!("status, replayed: cases (against the push each case recorded)");
    let mut tally: Vec<_> = tally.into_iter().collect();
    tally.sort();
    for ((status, broken, replayed), n) in &tally {
        let verdict = if *broken { "broken" } else { "holds" };
        eprintln!("  {status}, {verdict}, {}: {n}", replayed.name());
    }
    if fixed_by.is_some() {
        eprintln!("{moved} documented cases now hold: moved to fixed");
        eprintln!("{recaused} documented scan cases break for another cause now: cause rewritten");
        eprintln!("{recorded} documented cases had no push recorded: the replayed one recorded");
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_replayed_push_is_the_same_only_on_the_same_target_line_and_start() {
    let push = |target, start: [f32; 2], end: [f32; 2]| PlannedPush {
        target,
        start: [start[0], start[1], 0.01],
        end: [end[0], end[1], 0.01],
        recorded: String::new(),
    };
    let was = push(3, [0.1, 0.1], [0.1, 0.16]);
    let same = |now: &PlannedPush| Replayed::of(Some(&was), Some(now));
    // A shorter push on the same line, its start 1.5 mm off: the same push.
    assert_eq!(
        same(&push(3, [0.1015, 0.1], [0.1015, 0.13])),
        Replayed::SamePush
    );
    // 3 mm further along the same line, or 3 mm beside it.
    assert_eq!(
        same(&push(3, [0.1, 0.103], [0.1, 0.16])),
        Replayed::SameLineAnotherStart
    );
    assert_eq!(
        same(&push(3, [0.103, 0.1], [0.103, 0.16])),
        Replayed::AnotherLine
    );
    // 3 mm higher.
    let higher = PlannedPush {
        start: [0.1, 0.1, 0.013],
        end: [0.1, 0.16, 0.013],
        ..push(3, [0.0; 2], [0.0; 2])
    };
    assert_eq!(same(&higher), Replayed::AnotherLine);
    // 3 degrees turned.
    let turned = [
        0.1 + 0.06 * 3f32.to_radians().sin(),
        0.1 + 0.06 * 3f32.to_radians().cos(),
    ];
    assert_eq!(same(&push(3, [0.1, 0.1], turned)), Replayed::AnotherLine);
    assert_eq!(
        same(&push(4, [0.1, 0.1], [0.1, 0.16])),
        Replayed::AnotherTarget
    );
    assert_eq!(Replayed::of(Some(&was), None), Replayed::NoPush);
    assert_eq!(Replayed::of(None, Some(&was)), Replayed::NotRecorded);
    // Headings either side of +-180 degrees are 2 degrees apart.
    let west = push(1, [0.2, 0.1], [0.1, 0.1 + 0.1 * 1f32.to_radians().tan()]);
    let west2 = push(1, [0.2, 0.1], [0.1, 0.1 - 0.1 * 0.9f32.to_radians().tan()]);
    assert_eq!(Replayed::of(Some(&west), Some(&west2)), Replayed::SamePush);
}
