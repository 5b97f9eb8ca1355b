//! budge-sim's half of the matched-accuracy comparison with pybullet
//! (`scripts/matched-accuracy.py` drives both engines side by side).
//!
//! ```sh
//! cargo run --release -p budge-sim --example engine_accuracy -- cases --heaps 8 --out DIR
//! cargo run --release -p budge-sim --example engine_accuracy -- run DIR --dt 0.004166667 --iterations 10 --settle-seconds 1
//! ```
//! `cases` writes `DIR/cases.json`: the pushes both engines execute from identical states, each
//! object with its convex pieces (local frame, metres), mass and centre of mass as rapier
//! computes them, so pybullet builds the same bodies. The cases are the two 5 cm cube pushes of
//! the README (10 cm past contact, centred and 1.5 cm off centre) and `--heaps` freshly dropped
//! 10-object heaps of the bundled meshes, each pushed by the cluster-diffusion policy's plan.
//! Every friction coefficient is 0.5 (objects, floor, walls, pusher), so rapier's averaged pairs
//! and pybullet's multiplied ones (each set to √0.5) are equal.
//!
//! `run` executes every case with a time step and a number of solver substeps and then steps
//! for `--settle-seconds` of simulated time after the pusher has left, every object awake and
//! none put to sleep (so both engines do the same work per simulated second and are compared at
//! the same instant), with the pusher's force limit off (the engines are compared, not the
//! controller). It prints one JSON object: per case the process CPU seconds and every object's
//! final pose.
//!
//! The stall reference (`scripts/stall-reference.py`, VALIDATE.md "Held, or the simulated
//! contact?") uses the other two modes:
//! ```sh
//! cargo run --release -p budge-sim --example engine_accuracy -- journal --run truth-seen=RUN --controls 20 --stalled-held 20 --out DIR
//! cargo run --release -p budge-sim --example engine_accuracy -- replay DIR --dt 0.001041667 --iterations 10
//! ```
//! `journal` rebuilds pushes of a truth validate run from its journal (each heap sampled again
//! as validate sampled it, the policy's segment as journaled; validate's frictions): every
//! stalled `target_travel` break and evenly spread controls, with what the run recorded.
//! `replay` executes them as validate does (the 5 N force limit over 33 ms, validate's
//! settling) at a time step and substeps (`--level-normals`: with
//! `SimParams::pusher_level_normals`), and says per case whether it stalled, how far the
//! target travelled and whether that equals the journal.

use std::path::{Path, PathBuf};

use rapier3d::na::{Quaternion, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use budge_sim::episode::{plan_and_push, PolicyRun};
use budge_sim::heap::{sample_heap, HeapParams};
use budge_sim::objects::{Library, ObjectShape, ShapeSpec};
use budge_sim::push::{execute_push, PushParams, Segment};
use budge_sim::state::{BinSpec, HeapState, ObjectState};
use budge_sim::validate::{HeapChecks, PushCheck};
use budge_sim::world::{SimParams, World};

/// Every friction coefficient of the comparison.
const FRICTION: f32 = 0.5;
/// The README's cube: 5 cm, 800 kg/m^3.
const CUBE_HALF: f32 = 0.025;
const DEFAULT_DT: f32 = 1.0 / 240.0;

#[derive(Serialize, Deserialize)]
struct Case {
    name: String,
    bin: BinSpec,
    pusher: [f32; 3],
    start: [f32; 3],
    end: [f32; 3],
    friction: f32,
    objects: Vec<Body>,
    /// The budge-sim heap file the case starts from (relative to the cases folder).
    heap_file: String,
    /// Friction of floor and walls, and of the pusher (a case of `journal`: validate's).
    bin_friction: f32,
    pusher_friction: f32,
    /// Where a `journal` case comes from and what validate measured for it (`None` for the
    /// matched-accuracy cases).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    journal: Option<JournalCase>,
}

/// A validate push replayed from its journal: the case list's set, run, heap and policy,
/// and what the run recorded.
#[derive(Clone, Serialize, Deserialize)]
struct JournalCase {
    /// `stalled-broken` (a stalled travel break), `control` (kept every promise, no stall),
    /// `stalled-held` (stalled and kept every promise).
    set: String,
    /// `truth-seen` or `truth-held`.
    arm: String,
    heap_index: usize,
    heap_seed: u64,
    policy: String,
    target_id: u32,
    /// The run's record: stalled, the target's travel along the push (centre, touched point)
    /// and whether the travel promise held.
    stalled: bool,
    /// The force on the pusher at the stall, `[along, across, up]` newtons.
    stall_force: Option<[f32; 3]>,
    along: Option<f32>,
    touched_along: Option<f32>,
    travel_held: bool,
}

#[derive(Serialize, Deserialize)]
struct Body {
    id: u32,
    /// Convex pieces, local frame, metres.
    pieces: Vec<Vec<[f32; 3]>>,
    mass: f32,
    /// Centre of mass, local frame, metres.
    local_com: [f32; 3],
    translation: [f32; 3],
    /// Unit quaternion (x, y, z, w).
    rotation: [f32; 4],
    /// Friction coefficient (rapier averages a pair's).
    friction: f32,
    /// Principal moments of inertia, kg m^2, as rapier computes them from the pieces ...
    principal_inertia: [f32; 3],
    /// ... about these axes: unit quaternion (x, y, z, w) from the local frame.
    inertia_frame: [f32; 4],
}

#[derive(Serialize)]
struct Pose {
    id: u32,
    translation: [f32; 3],
    rotation: [f32; 4],
}

#[derive(Serialize)]
struct CaseResult {
    name: String,
    cpu_seconds: f64,
    motion_steps: usize,
    settle_steps: usize,
    settled: bool,
    lost: Vec<u32>,
    poses: Vec<Pose>,
}

/// CPU seconds of this process (one thread: rapier runs single-threaded here).
fn cpu_seconds() -> f64 {
    cpu_time::ProcessTime::now().as_duration().as_secs_f64()
}

/// The physics settings at `dt` and `iterations`, with every rule counted in steps held at
/// the default's duration in seconds.
fn sim_params(dt: f32, iterations: usize) -> SimParams {
    let d = SimParams::default();
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let steps = |n: usize| {
        #[allow(clippy::cast_precision_loss)]
        let seconds = n as f32 * DEFAULT_DT;
        ((seconds / dt).round() as usize).max(1)
    };
    SimParams {
        dt,
        solver_iterations: iterations,
        bin_friction: FRICTION,
        rest_steps: steps(d.rest_steps),
        still_window_steps: steps(d.still_window_steps),
        max_settle_steps: steps(d.max_settle_steps),
        ..d
    }
}

/// [`sim_params`] stepping exactly `settle_seconds` after a push: no rest rule can end the
/// settle early and nothing sleeps.
fn fixed_duration(dt: f32, iterations: usize, settle_seconds: f32) -> SimParams {
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let steps = ((settle_seconds / dt).round() as usize).max(1);
    SimParams {
        rest_steps: steps + 1,
        still_window_steps: 0,
        max_settle_steps: steps,
        sleep_time: f32::INFINITY,
        ..sim_params(dt, iterations)
    }
}

fn push_params(sim: SimParams) -> PushParams {
    PushParams {
        friction: FRICTION,
        max_force: f32::MAX,
        sim,
        ..PushParams::default()
    }
}

fn shapes_of(
    lib: &Library,
    state: &HeapState,
) -> Result<Vec<ObjectShape>, Box<dyn core::error::Error>> {
    Ok(state
        .objects
        .iter()
        .map(|o| lib.build(&o.shape))
        .collect::<Result<_, _>>()?)
}

fn case_of(
    name: &str,
    state: &HeapState,
    shapes: &[ObjectShape],
    segment: Segment,
    heap_file: &str,
) -> Result<Case, Box<dyn core::error::Error>> {
    let world = World::from_state(state, shapes, sim_params(DEFAULT_DT, 10))?;
    let pusher = budge::Pusher::default();
    let objects = state
        .objects
        .iter()
        .zip(shapes)
        .map(|(o, s)| {
            let (mass, com) = world.mass_properties(o.id).ok_or("object without a body")?;
            let [x, y, z, w] = o.rotation;
            let r = UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z));
            let t = o.translation;
            let local = r.inverse() * Vector3::new(com[0] - t[0], com[1] - t[1], com[2] - t[2]);
            let m = s.shape.mass_properties(o.density);
            let i = m.principal_inertia();
            let f = m.principal_inertia_local_frame;
            Ok(Body {
                id: o.id,
                pieces: s.pieces.clone(),
                mass,
                local_com: [local.x, local.y, local.z],
                translation: o.translation,
                rotation: o.rotation,
                friction: o.friction,
                principal_inertia: [i.x, i.y, i.z],
                inertia_frame: [f.i, f.j, f.k, f.w],
            })
        })
        .collect::<Result<_, &str>>()?;
    Ok(Case {
        name: name.into(),
        bin: state.bin,
        pusher: [pusher.thickness, pusher.width, pusher.height],
        start: segment.start,
        end: segment.end,
        friction: FRICTION,
        objects,
        heap_file: heap_file.into(),
        bin_friction: FRICTION,
        pusher_friction: FRICTION,
        journal: None,
    })
}

/// A settled cube at (0.15, 0.2) and the push 10 cm past contact along +x, `offset` across.
fn cube_case(
    lib: &Library,
    offset: f32,
) -> Result<(HeapState, Vec<ObjectShape>, Segment), Box<dyn core::error::Error>> {
    let spec = ShapeSpec::Cuboid {
        half_extents: [CUBE_HALF; 3],
    };
    let shapes = vec![lib.build(&spec)?];
    let mut state = HeapState::new(BinSpec::default(), 0);
    state.objects.push(ObjectState::placed(
        0,
        spec,
        800.0,
        FRICTION,
        [0.15, 0.2, CUBE_HALF],
        [0.0, 0.0, 0.0, 1.0],
    ));
    let mut world = World::from_state(&state, &shapes, sim_params(DEFAULT_DT, 10))?;
    if !world.settle().at_rest {
        return Err("the cube did not settle".into());
    }
    let state = world.state();
    let pusher = budge::Pusher::default();
    let [x, y, _] = state.objects[0].translation;
    let contact = x - CUBE_HALF - 0.5 * pusher.thickness;
    let segment = Segment {
        start: [contact - 0.02, y + offset, 0.01],
        end: [contact + 0.10, y + offset, 0.01],
    };
    Ok((state, shapes, segment))
}

fn write_cases(lib: &Library, heaps: u64, out: &Path) -> Result<(), Box<dyn core::error::Error>> {
    std::fs::create_dir_all(out)?;
    let mut cases = Vec::new();
    for (name, offset) in [("cube-centred", 0.0), ("cube-off-centre", 0.015)] {
        let (state, shapes, segment) = cube_case(lib, offset)?;
        let file = format!("{name}.heap.json");
        state.save(&out.join(&file))?;
        cases.push(case_of(name, &state, &shapes, segment, &file)?);
    }
    let mut seed = 0;
    while (cases.len() as u64) < heaps + 2 {
        let params = HeapParams {
            count: Some(10),
            friction_mean_std: [FRICTION, 0.0],
            sim: sim_params(DEFAULT_DT, 10),
            ..HeapParams::default()
        };
        let heap = sample_heap(lib, &params, seed)?;
        seed += 1;
        if !heap.report.settled || heap.state.objects.len() < 10 {
            continue; // compare pushes from settled, complete heaps only
        }
        let planner = budge::Config::default();
        let run: Result<PolicyRun, _> = plan_and_push(
            &heap.state,
            &heap.shapes,
            budge::Policy::ClusterDiffusion,
            seed,
            &planner,
            &push_params(sim_params(DEFAULT_DT, 10)),
        );
        let Ok(run) = run else { continue };
        let name = format!("heap-{}", seed - 1);
        let file = format!("{name}.heap.json");
        heap.state.save(&out.join(&file))?;
        let segment = Segment {
            start: run.push.start,
            end: run.push.end,
        };
        cases.push(case_of(&name, &heap.state, &heap.shapes, segment, &file)?);
    }
    std::fs::write(out.join("cases.json"), serde_json::to_string(&cases)?)?;
    println!("{} cases in {}", cases.len(), out.display());
    Ok(())
}

fn run_cases(
    lib: &Library,
    dir: &Path,
    dt: f32,
    iterations: usize,
    settle_seconds: f32,
) -> Result<(), Box<dyn core::error::Error>> {
    let cases: Vec<Case> = serde_json::from_str(&std::fs::read_to_string(dir.join("cases.json"))?)?;
    let params = push_params(fixed_duration(dt, iterations, settle_seconds));
    params.sim.check()?;
    let pusher = budge::Pusher::default();
    let mut results = Vec::new();
    for case in &cases {
        let mut state = HeapState::load(&dir.join(&case.heap_file))?;
        for o in &mut state.objects {
            o.asleep = false;
        }
        let shapes = shapes_of(lib, &state)?;
        let segment = Segment {
            start: case.start,
            end: case.end,
        };
        let t = cpu_seconds();
        let out = execute_push(&state, &shapes, segment, &pusher, &params)?;
        let cpu = cpu_seconds() - t;
        results.push(CaseResult {
            name: case.name.clone(),
            cpu_seconds: cpu,
            motion_steps: out.motion_steps,
            settle_steps: out.report.steps,
            settled: out.report.settled,
            lost: out
                .report
                .escaped
                .iter()
                .chain(&out.report.sunk)
                .copied()
                .collect(),
            poses: out
                .state
                .objects
                .iter()
                .map(|o| Pose {
                    id: o.id,
                    translation: o.translation,
                    rotation: o.rotation,
                })
                .collect(),
        });
    }
    println!(
        "{}",
        serde_json::json!({
            "engine": "budge-sim",
            "dt": dt,
            "iterations": iterations,
            "settle_seconds": settle_seconds,
            "cases": results,
        })
    );
    Ok(())
}

/// Heap `index` of the validate run `arm` (`truth-seen`: seed 1, seen meshes; `truth-held`:
/// seed 2, held-out meshes), sampled as validate samples it.
fn validate_heap(
    lib: &Library,
    arm: &str,
    index: usize,
) -> Result<budge_sim::heap::Heap, Box<dyn core::error::Error>> {
    use budge_sim::heap::ObjectSet;
    use budge_sim::validate::run::MeshSplit;
    let (seed, split) = match arm {
        "truth-seen" => (1, MeshSplit::Seen),
        "truth-held" => (2, MeshSplit::HeldOut),
        _ => return Err(format!("arm `{arm}`: truth-seen or truth-held").into()),
    };
    let (good, _) = budge_sim::study::run::usable_meshes(lib);
    let params = HeapParams {
        objects: ObjectSet::Named(split.select(&good)),
        ..HeapParams::default()
    };
    Ok(sample_heap(
        lib,
        &params,
        budge_sim::study::heap_seed(seed, index),
    )?)
}

/// Indices of `want` of `n` items spread evenly from the first (all when `want >= n`).
fn spread(n: usize, want: usize) -> Vec<usize> {
    if want >= n {
        return (0..n).collect();
    }
    (0..want).map(|k| k * n / want).collect()
}

/// Cases from a truth validate run's journal (`RUN/journal.jsonl`, `arm` naming its seed and
/// meshes): every stalled `target_travel` break (`stalled-broken`), `controls` of the pushes
/// that kept every promise without a stall (`control`) and `stalled_held` of the stalled
/// pushes that kept every promise (`stalled-held`), each spread evenly over the run in heap
/// and policy order. Each heap is sampled again as validate sampled it and its seed checked
/// against the journal's.
fn write_journal_cases(
    lib: &Library,
    runs: &[(String, PathBuf)],
    controls: usize,
    stalled_held: usize,
    out: &Path,
) -> Result<(), Box<dyn core::error::Error>> {
    std::fs::create_dir_all(out)?;
    let defaults = PushParams::default();
    let mut cases = Vec::new();
    for (arm, run) in runs {
        let text = std::fs::read_to_string(run.join("journal.jsonl"))?;
        // (set, heap index, heap seed, push) in journal order.
        let mut picked: Vec<(&str, usize, u64, PushCheck)> = Vec::new();
        let (mut control, mut held) = (Vec::new(), Vec::new());
        let mut heaps: Vec<HeapChecks> = text
            .lines()
            .skip(1)
            .map(serde_json::from_str)
            .collect::<Result<_, _>>()?;
        heaps.sort_by_key(|h| h.heap_index);
        for heap in heaps {
            for push in heap.pushes {
                let (Some(v), Some(ex)) = (&push.verdicts, &push.executed) else {
                    continue;
                };
                let stalled = ex.stalled_at.is_some();
                if stalled && v.target_travel.is_broken() {
                    picked.push(("stalled-broken", heap.heap_index, heap.seed, push));
                } else if v.all_held() && stalled {
                    held.push((heap.heap_index, heap.seed, push));
                } else if v.all_held() {
                    control.push((heap.heap_index, heap.seed, push));
                }
            }
        }
        for (set, from, want) in [
            ("control", control, controls),
            ("stalled-held", held, stalled_held),
        ] {
            let keep = spread(from.len(), want);
            for (k, (i, s, p)) in from.into_iter().enumerate() {
                if keep.binary_search(&k).is_ok() {
                    picked.push((set, i, s, p));
                }
            }
        }
        for (set, index, seed, push) in picked {
            let heap = validate_heap(lib, arm, index)?;
            if heap.state.seed != seed {
                return Err(format!(
                    "{arm} heap {index}: sampled seed {} is not the journal's {seed}",
                    heap.state.seed
                )
                .into());
            }
            let policy = push.policy.clone();
            let (Some(start), Some(end), Some(target_id), Some(ex), Some(v)) = (
                push.start,
                push.end,
                push.target_id,
                &push.executed,
                &push.verdicts,
            ) else {
                return Err(format!("{arm} heap {index} {policy}: no executed push").into());
            };
            let name = format!("{arm}-{index}-{policy}");
            let file = format!("{arm}-{index}.heap.json");
            if !out.join(&file).exists() {
                heap.state.save(&out.join(&file))?;
            }
            let mut case = case_of(
                &name,
                &heap.state,
                &heap.shapes,
                Segment { start, end },
                &file,
            )?;
            case.bin_friction = defaults.sim.bin_friction;
            case.pusher_friction = defaults.friction;
            case.journal = Some(JournalCase {
                set: set.into(),
                arm: arm.clone(),
                heap_index: index,
                heap_seed: seed,
                policy,
                target_id,
                stalled: ex.stalled_at.is_some(),
                stall_force: ex.stall_force,
                along: ex.target_motion.map(|m| m.along),
                touched_along: ex.target_motion.and_then(|m| m.touched_point_along),
                travel_held: !v.target_travel.is_broken(),
            });
            cases.push(case);
        }
    }
    std::fs::write(out.join("cases.json"), serde_json::to_string(&cases)?)?;
    println!("{} cases in {}", cases.len(), out.display());
    Ok(())
}

/// What a replayed push did under the 5 N stall rule.
#[derive(Serialize)]
struct StallResult {
    name: String,
    cpu_seconds: f64,
    stalled: bool,
    /// Pusher travel along the push where it stalled, metres.
    stall_travel: Option<f32>,
    /// The force on the pusher at the stall, `[along, across, up]` newtons.
    stall_force: Option<[f32; 3]>,
    /// The target's travel along the push after settling: its frame's origin and the point
    /// the pusher first touched (`None`: it left the bin / was never touched).
    along: Option<f32>,
    touched_along: Option<f32>,
    /// The travel promise held: the larger of the two at least `min_push_travel` less
    /// validate's tolerance.
    travel_held: bool,
    /// Equal to the journal's verdict and stall.
    as_journal: bool,
}

/// Executes every `journal` case of `dir` as validate does (5 N stall rule over 33 ms,
/// validate's settling), at `dt` and `iterations` with every rule counted in steps held at
/// the default's duration; prints one JSON object per case.
fn replay_journal_cases(
    lib: &Library,
    dir: &Path,
    dt: f32,
    iterations: usize,
    level_normals: bool,
) -> Result<(), Box<dyn core::error::Error>> {
    let cases: Vec<Case> = serde_json::from_str(&std::fs::read_to_string(dir.join("cases.json"))?)?;
    let defaults = PushParams::default();
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        clippy::cast_precision_loss
    )]
    let window = ((defaults.force_window_steps as f32 * DEFAULT_DT / dt).round() as usize).max(1);
    let params = PushParams {
        force_window_steps: window,
        sim: SimParams {
            bin_friction: defaults.sim.bin_friction,
            pusher_level_normals: level_normals,
            ..sim_params(dt, iterations)
        },
        ..defaults
    };
    params.sim.check()?;
    let want =
        budge::Config::default().min_push_travel - budge_sim::validate::promise::TRAVEL_TOLERANCE;
    let pusher = budge::Pusher::default();
    let mut results = Vec::new();
    for case in &cases {
        let Some(j) = &case.journal else { continue };
        let state = HeapState::load(&dir.join(&case.heap_file))?;
        let shapes = shapes_of(lib, &state)?;
        let segment = Segment {
            start: case.start,
            end: case.end,
        };
        let t = cpu_seconds();
        let out = execute_push(&state, &shapes, segment, &pusher, &params)?;
        let cpu = cpu_seconds() - t;
        let m = out.motion_of(j.target_id);
        let along = m.map(|m| m.along);
        let touched_along = m.and_then(|m| m.touched_point_along);
        let travel_held = along.is_some_and(|a| a.max(touched_along.unwrap_or(a)) >= want);
        let stall_travel = out.stalled_at.map(|p| {
            (p[0] - case.start[0]) * out.direction[0] + (p[1] - case.start[1]) * out.direction[1]
        });
        results.push(StallResult {
            name: case.name.clone(),
            cpu_seconds: cpu,
            stalled: out.stalled_at.is_some(),
            stall_travel,
            stall_force: out.stall_force,
            along,
            touched_along,
            travel_held,
            as_journal: travel_held == j.travel_held
                && out.stalled_at.is_some() == j.stalled
                && along == j.along,
        });
    }
    println!(
        "{}",
        serde_json::json!({
            "engine": "budge-sim",
            "dt": dt,
            "iterations": iterations,
            "force_window_steps": window,
            "cases": results,
        })
    );
    Ok(())
}

/// `ARM=DIR` of `journal --run`.
fn arm_run(s: &str) -> Result<(String, PathBuf), String> {
    let (arm, dir) = s.split_once('=').ok_or("ARM=DIR")?;
    match arm {
        "truth-seen" | "truth-held" => Ok((arm.into(), dir.into())),
        _ => Err(format!("arm `{arm}`: truth-seen or truth-held")),
    }
}

/// Pushes for the matched-accuracy comparison: write the cases, or run them in budge-sim.
#[derive(clap::Parser)]
enum Args {
    /// Write `--heaps` heaps and their pushes as cases into `--out`.
    Cases {
        /// Heaps (seeds 0..heaps).
        #[arg(long, default_value_t = 8)]
        heaps: u64,
        /// Folder of the cases.
        #[arg(long)]
        out: PathBuf,
    },
    /// Execute every case of a folder; print the outcomes as JSON.
    Run {
        /// The folder `cases` wrote.
        dir: PathBuf,
        /// Time step, seconds.
        #[arg(long, default_value_t = DEFAULT_DT)]
        dt: f32,
        /// Solver iterations per step.
        #[arg(long, default_value_t = 10)]
        iterations: usize,
        /// Settling after the push, seconds.
        #[arg(long, default_value_t = 1.0)]
        settle_seconds: f32,
    },
    /// Write the stall cases of truth validate runs into `--out`: each push's heap sampled
    /// again as validate did, its segment and record from the run's journal.
    Journal {
        /// A run: `ARM=DIR`, ARM `truth-seen` (seed 1, seen meshes) or `truth-held` (seed 2,
        /// held-out meshes), DIR a validate run folder of it (any `--heaps`).
        #[arg(long = "run", required = true, value_parser = arm_run)]
        runs: Vec<(String, PathBuf)>,
        /// Pushes that kept every promise without a stall, this many per run.
        #[arg(long, default_value_t = 20)]
        controls: usize,
        /// Stalled pushes that kept every promise, this many per run.
        #[arg(long, default_value_t = 20)]
        stalled_held: usize,
        /// Folder of the cases.
        #[arg(long)]
        out: PathBuf,
    },
    /// Execute every case `journal` wrote as validate does (the 5 N stall rule, validate's
    /// settling) at a time step and substeps; print stall and travel per case as JSON.
    Replay {
        /// The folder `journal` wrote.
        dir: PathBuf,
        /// Time step, seconds.
        #[arg(long, default_value_t = DEFAULT_DT)]
        dt: f32,
        /// Solver iterations per step.
        #[arg(long, default_value_t = 10)]
        iterations: usize,
        /// The pusher's mostly vertical contact normals turned level
        /// (`SimParams::pusher_level_normals`).
        #[arg(long)]
        level_normals: bool,
    },
}

fn main() -> Result<(), Box<dyn core::error::Error>> {
    let lib = Library::bundled()?;
    match <Args as clap::Parser>::parse() {
        Args::Cases { heaps, out } => write_cases(&lib, heaps, &out),
        Args::Run {
            dir,
            dt,
            iterations,
            settle_seconds,
        } => run_cases(&lib, &dir, dt, iterations, settle_seconds),
        Args::Journal {
            runs,
            controls,
            stalled_held,
            out,
        } => write_journal_cases(&lib, &runs, controls, stalled_held, &out),
        Args::Replay {
            dir,
            dt,
            iterations,
            level_normals,
        } => replay_journal_cases(&lib, &dir, dt, iterations, level_normals),
    }
}
