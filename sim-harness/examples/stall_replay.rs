//! Replays the promise corpus' `target_travel` cases (`tests/promises/`) under variants of the
//! pusher's contact physics and says, case by case and in counts, whether the target now
//! travels, and where the force on a stalled pusher points (back along the push: the target is
//! held; up: the pusher's bottom face inside the target).
//!
//! Each variant `K:D:F` runs the push with the pusher's contacts K times stiffer
//! (`SimParams::pusher_stiffening`), its motion at dt / D (`PushParams::motion_dt_divisor`) and
//! contacts at F Hz (`SimParams::contact_frequency`), and with a fourth field `L` the pusher's
//! mostly vertical contact normals turned level (`SimParams::pusher_level_normals`); `1:1:30`
//! is the default physics.
//!
//! `cargo run --release -p budge-sim --example stall_replay -- [--status documented|fixed|all]
//! [--variants K:D:F,...] [--limit N]` replays the corpus' truth travel cases;
//! `... -- --heaps N [--first I] [--seed S] [--meshes seen|held-out] --variants ...` runs
//! validate's heaps `I..I + N` of run seed `S` instead, paired: every policy under every
//! variant, the broken promises per variant and each push whose travel verdict differs from
//! the first variant's (VALIDATE.md, "What is left", has both).

use std::path::Path;

use budge_sim::heap::build_shapes;
use budge_sim::objects::Library;
use budge_sim::state::HeapState;
use budge_sim::study::rollout::Perception;
use budge_sim::study::{seed_for, Stream};
use budge_sim::validate::run::clusters_seen;
use budge_sim::validate::{check_push, Promise, ValidateConfig, ValidateSettings};

/// Heaps `first..first + heaps` of the validate run `seed` (seen or held-out meshes), every
/// policy under every variant: broken promises per variant, and the pushes whose travel
/// verdict differs from the first variant's.
fn population(
    variants: &[(f32, usize, f32, bool)],
    names: &[String],
    heaps: usize,
    first: usize,
    seed: u64,
    held_out: bool,
) {
    use budge_sim::heap::{HeapParams, ObjectSet};
    use budge_sim::validate::run::{check_heap, MeshSplit};
    let lib = Library::bundled().expect("bundled meshes");
    let (good, _) = budge_sim::study::run::usable_meshes(&lib);
    let split = if held_out {
        MeshSplit::HeldOut
    } else {
        MeshSplit::Seen
    };
    // [pushes, kept every promise, lowered, first contact, wall, travel, stalled]
    let mut totals = vec![[0usize; 7]; variants.len()];
    for i in first..first + heaps {
        let mut verdicts = Vec::new();
        for (k, &(f, d, hz, level)) in variants.iter().enumerate() {
            let mut config = ValidateConfig::new(ValidateSettings {
                seed,
                heaps: first + heaps,
                perception: Perception::Truth,
                objects: "population".into(),
            });
            config.heap = HeapParams {
                objects: ObjectSet::Named(split.select(&good)),
                ..HeapParams::default()
            };
            config.push.sim.pusher_stiffening = f;
            config.push.sim.pusher_level_normals = level;
            config.push.sim.contact_frequency = hz;
            config.push.motion_dt_divisor = d;
            let (line, _, _) = check_heap(&lib, &config, i).expect("heap");
            let t = &mut totals[k];
            let mut row = Vec::new();
            for p in &line.pushes {
                let Some(v) = &p.verdicts else { continue };
                t[0] += 1;
                t[1] += usize::from(v.all_held());
                for (j, promise) in Promise::ALL.iter().enumerate() {
                    t[2 + j] += usize::from(v.get(*promise).is_broken());
                }
                t[6] += usize::from(p.executed.as_ref().is_some_and(|e| e.stalled_at.is_some()));
                row.push((p.policy.clone(), v.target_travel.is_broken()));
            }
            verdicts.push(row);
        }
        for (k, row) in verdicts.iter().enumerate().skip(1) {
            for (policy, broken) in row {
                let base = verdicts[0]
                    .iter()
                    .find(|(p, _)| p == policy)
                    .map(|(_, b)| *b);
                if base.is_some_and(|b| b != *broken) {
                    println!(
                        "heap {i} {policy}: travel {} -> {} under {}",
                        if base == Some(true) { "broken" } else { "held" },
                        if *broken { "broken" } else { "held" },
                        names[k]
                    );
                }
            }
        }
    }
    for (k, t) in totals.iter().enumerate() {
        #[allow(clippy::cast_precision_loss)]
        let rate = 100.0 * t[1] as f64 / t[0].max(1) as f64;
        println!(
            "variant {}: {} pushes, {rate:.2} % keep every promise; broken lowered {} first contact {} wall {} travel {}; stalled {}",
            names[k], t[0], t[2], t[3], t[4], t[5], t[6]
        );
    }
}

/// The travel past the push's start at which the pusher's front face meets the first of
/// `points` at or above height `z` inside its band (`None`: none is), metres.
fn meet(points: &[[f32; 3]], start: [f32; 3], dir: [f32; 2], z: f32) -> Option<f32> {
    let pusher = budge::Pusher::default();
    let front = start[0] * dir[0] + start[1] * dir[1] + 0.5 * pusher.thickness;
    points
        .iter()
        .filter(|p| p[2] >= z)
        .filter(|p| {
            let across = -(p[0] - start[0]) * dir[1] + (p[1] - start[1]) * dir[0];
            across.abs() <= 0.5 * pusher.width
        })
        .map(|p| p[0] * dir[0] + p[1] * dir[1] - front)
        .fold(None, |m: Option<f32>, a| Some(m.map_or(a, |m| m.min(a))))
}

/// Validate's heaps `0..heaps` (default physics): for every push, how much later the pusher
/// meets the target's points 6 mm above the push height than its points at it (a shallow
/// face under the fingers), whether a neighbour rests on the target (at least 5 of its
/// points over the target's footprint box, above the target's top less 5 mm), and whether
/// neighbours ahead of it (centre further along the push) touch it (a point within 3 mm), and
/// weigh more than it together; by outcome.
fn classify(heaps: usize, seed: u64, held_out: bool) {
    use budge_sim::heap::{HeapParams, ObjectSet};
    use budge_sim::validate::run::{check_heap, MeshSplit};
    let lib = Library::bundled().expect("bundled meshes");
    let (good, _) = budge_sim::study::run::usable_meshes(&lib);
    let split = if held_out {
        MeshSplit::HeldOut
    } else {
        MeshSplit::Seen
    };
    let mut config = ValidateConfig::new(ValidateSettings {
        seed,
        heaps,
        perception: Perception::Truth,
        objects: "classify".into(),
    });
    config.heap = HeapParams {
        objects: ObjectSet::Named(split.select(&good)),
        ..HeapParams::default()
    };
    let thresholds = [0.002f32, 0.004, 0.006, 0.010, 0.015];
    // Per threshold: [travel broken, stalled, kept every promise] pushes over it; then the
    // totals; then resting-neighbour counts the same way.
    let mut over = [[0usize; 3]; 5];
    let mut totals = [0usize; 3];
    let mut resting = [0usize; 3];
    // A neighbour ahead within 3 mm of the target (point to point): [any, heavier ahead].
    let mut ahead = [[0usize; 3]; 2];
    for i in 0..heaps {
        let (line, state, _) = check_heap(&lib, &config, i).expect("heap");
        let shapes = build_shapes(&lib, &state).expect("shapes");
        let (clusters, _) =
            clusters_seen(&state, &shapes, Perception::Truth, line.seed).expect("clusters");
        for p in &line.pushes {
            let (Some(v), Some(k), Some(start), Some(end)) =
                (&p.verdicts, p.target_cluster, p.start, p.end)
            else {
                continue;
            };
            let (dx, dy) = (end[0] - start[0], end[1] - start[1]);
            let len = (dx * dx + dy * dy).sqrt().max(1e-9);
            let dir = [dx / len, dy / len];
            let target = &clusters[k].points;
            let low = meet(target, start, dir, start[2]);
            let high = meet(target, start, dir, start[2] + 0.006);
            let later = match (low, high) {
                (Some(l), Some(h)) => h - l,
                (Some(_), None) => f32::INFINITY,
                _ => 0.0,
            };
            let broken = v.target_travel.is_broken();
            let stalled = p.executed.as_ref().is_some_and(|e| e.stalled_at.is_some());
            let kept = v.all_held();
            let flags = [broken, stalled, kept];
            for (t, f) in totals.iter_mut().zip(flags) {
                *t += usize::from(f);
            }
            for (o, th) in over.iter_mut().zip(thresholds) {
                if later > th {
                    for (c, f) in o.iter_mut().zip(flags) {
                        *c += usize::from(f);
                    }
                }
            }
            let (mut lo, mut hi) = ([f32::MAX; 2], [f32::MIN; 2]);
            let mut top = f32::MIN;
            for q in target {
                for a in 0..2 {
                    lo[a] = lo[a].min(q[a]);
                    hi[a] = hi[a].max(q[a]);
                }
                top = top.max(q[2]);
            }
            let rests = clusters.iter().enumerate().any(|(j, c)| {
                j != k
                    && c.points
                        .iter()
                        .filter(|q| {
                            q[0] > lo[0]
                                && q[0] < hi[0]
                                && q[1] > lo[1]
                                && q[1] < hi[1]
                                && q[2] > top - 0.005
                        })
                        .count()
                        >= 5
            });
            if rests {
                for (c, f) in resting.iter_mut().zip(flags) {
                    *c += usize::from(f);
                }
            }
            let centre = |pts: &[[f32; 3]]| {
                #[allow(clippy::cast_precision_loss)]
                let n = pts.len().max(1) as f32;
                let (x, y) = pts
                    .iter()
                    .fold((0.0, 0.0), |(x, y), q| (x + q[0] / n, y + q[1] / n));
                x * dir[0] + y * dir[1]
            };
            let mass = |id: u32| {
                state
                    .objects
                    .iter()
                    .zip(&shapes)
                    .find(|(o, _)| o.id == id)
                    .map_or(0.0, |(o, sh)| sh.shape.mass_properties(o.density).mass())
            };
            let own = centre(target);
            let touching: Vec<u32> = clusters
                .iter()
                .enumerate()
                .filter(|(j, c)| {
                    *j != k
                        && centre(&c.points) > own
                        && c.points.iter().any(|q| {
                            target.iter().any(|t| {
                                let d = [q[0] - t[0], q[1] - t[1], q[2] - t[2]];
                                d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < 9e-6
                            })
                        })
                })
                .map(|(_, c)| c.id)
                .collect();
            let heavier = touching.iter().map(|id| mass(*id)).sum::<f32>() > mass(clusters[k].id);
            for (a, on) in ahead.iter_mut().zip([!touching.is_empty(), heavier]) {
                if on {
                    for (c, f) in a.iter_mut().zip(flags) {
                        *c += usize::from(f);
                    }
                }
            }
            if broken {
                println!(
                    "heap {i} {}: travel broken, stalled {stalled}, met 6 mm higher {:.1} mm later, neighbour resting {rests}, touching ahead {}, heavier ahead {heavier}",
                    p.policy,
                    later * 1e3,
                    touching.len()
                );
            }
        }
    }
    println!(
        "{heaps} heaps: travel broken {}, stalled {}, kept every promise {}",
        totals[0], totals[1], totals[2]
    );
    for (o, th) in over.iter().zip(thresholds) {
        println!(
            "met 6 mm higher > {:.0} mm later: travel broken {}, stalled {}, kept every promise {}",
            th * 1e3,
            o[0],
            o[1],
            o[2]
        );
    }
    println!(
        "a neighbour resting on the target: travel broken {}, stalled {}, kept every promise {}",
        resting[0], resting[1], resting[2]
    );
    for (a, what) in ahead
        .iter()
        .zip(["a neighbour touching ahead", "heavier touching ahead"])
    {
        println!(
            "{what}: travel broken {}, stalled {}, kept every promise {}",
            a[0], a[1], a[2]
        );
    }
}

#[derive(serde::Deserialize)]
struct Case {
    heap: String,
    policy: String,
    perception: Perception,
    promise: Promise,
    status: String,
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let status = arg("--status").unwrap_or_else(|| "documented".into());
    // Each variant K:D:F[:L]: pusher contacts K times stiffer, the pusher's motion at dt / D
    // (`PushParams::motion_dt_divisor`), contacts at F Hz; L: level pusher normals.
    let variants: Vec<(f32, usize, f32, bool)> = arg("--variants")
        .unwrap_or_else(|| "1:1:30".into())
        .split(',')
        .map(|v| {
            let f: Vec<&str> = v.split(':').collect();
            (
                f[0].parse().expect("K"),
                f[1].parse().expect("D"),
                f[2].parse().expect("F"),
                f.get(3).is_some_and(|l| *l == "L"),
            )
        })
        .collect();
    let factors: Vec<String> = arg("--variants")
        .unwrap_or_else(|| "1:1:30".into())
        .split(',')
        .map(String::from)
        .collect();
    let limit: usize = arg("--limit").map_or(usize::MAX, |s| s.parse().expect("--limit"));
    if let Some(heaps) = arg("--classify") {
        let seed: u64 = arg("--seed").map_or(1, |s| s.parse().expect("--seed"));
        let held_out = arg("--meshes").is_some_and(|m| m == "held-out");
        classify(heaps.parse().expect("--classify"), seed, held_out);
        return;
    }
    if let Some(heaps) = arg("--heaps") {
        let seed: u64 = arg("--seed").map_or(1, |s| s.parse().expect("--seed"));
        let held_out = arg("--meshes").is_some_and(|m| m == "held-out");
        let first: usize = arg("--first").map_or(0, |s| s.parse().expect("--first"));
        population(
            &variants,
            &factors,
            heaps.parse().expect("--heaps"),
            first,
            seed,
            held_out,
        );
        return;
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/promises");
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .expect("tests/promises")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.to_string_lossy().ends_with(".case.json"))
        .collect();
    paths.sort();
    let mut totals = vec![[0usize; 6]; factors.len()];
    let mut n = 0;
    for path in paths {
        let case: Case =
            serde_json::from_str(&std::fs::read_to_string(&path).expect("case")).expect("json");
        if case.promise != Promise::TargetTravel
            || case.perception != Perception::Truth
            || (status != "all" && case.status != status)
        {
            continue;
        }
        if n == limit {
            break;
        }
        n += 1;
        let state = HeapState::load(&path.with_file_name(&case.heap)).expect("heap");
        let lib = Library::for_state(None, &state).expect("library");
        let shapes = build_shapes(&lib, &state).expect("shapes");
        let (clusters, objects) =
            clusters_seen(&state, &shapes, case.perception, state.seed).expect("clusters");
        let policy = budge::Policy::from_name(&case.policy).expect("policy");
        let mut line = format!(
            "{} {}",
            case.heap.trim_end_matches(".heap.json"),
            case.policy
        );
        for (k, &(f, d, hz, level)) in variants.iter().enumerate() {
            let mut config = ValidateConfig::new(ValidateSettings {
                seed: 0,
                heaps: 1,
                perception: case.perception,
                objects: "corpus".into(),
            });
            config.push.sim.pusher_stiffening = f;
            config.push.sim.pusher_level_normals = level;
            config.push.sim.contact_frequency = hz;
            config.push.motion_dt_divisor = d;
            let baseline = seed_for(state.seed, Stream::Baseline, 0);
            let checked = check_push(
                &state, &shapes, &clusters, &objects, policy, &config, baseline,
            )
            .expect("push");
            let c = &checked.check;
            let broken = c
                .verdicts
                .as_ref()
                .is_some_and(|v| v.get(Promise::TargetTravel).is_broken());
            let all = c.verdicts.as_ref().is_some_and(|v| v.all_held());
            let ex = c.executed.as_ref();
            let along = ex
                .and_then(|e| e.target_motion)
                .map_or(f32::NAN, |m| m.along * 1e3);
            let force = ex.and_then(|e| e.stall_force);
            let stalled = ex.is_some_and(|e| e.stalled_at.is_some());
            let t = &mut totals[k];
            t[0] += usize::from(c.verdicts.is_some());
            t[1] += usize::from(broken);
            t[2] += usize::from(stalled);
            t[5] += usize::from(ex.is_some_and(|e| e.target_motion.is_none()));
            let kind = match force {
                Some([a, x, u]) if u.abs() >= a.abs().max(x.abs()) => {
                    t[3] += 1;
                    "up"
                }
                Some(_) => {
                    t[4] += 1;
                    "back"
                }
                None if stalled => "lowering",
                None => "-",
            };
            let path = ex.map_or(String::new(), |e| {
                e.stall_path
                    .iter()
                    .map(|t| match t {
                        budge_sim::world::Touched::Object(id) => format!(" o{id}"),
                        budge_sim::world::Touched::Bin(p) => format!(" {}", p.name()),
                    })
                    .collect()
            });
            let f = force.map_or(String::new(), |[a, x, u]| {
                format!(" [{a:.1} {x:.1} {u:.1}] N via{path}")
            });
            line += &format!(
                " | x{} o{}: {} {} travel {along:.1} mm stall {kind}{f}",
                factors[k],
                c.target_id.map_or(-1, i64::from),
                if broken { "BROKEN" } else { "held" },
                if all { "all" } else { "some" },
            );
        }
        println!("{line}");
    }
    for (k, t) in totals.iter().enumerate() {
        println!(
            "variant {}: {n} cases, {} pushed, travel broken {}, stalled {} (force mostly up {}, otherwise {}), target left the bin {}",
            factors[k], t[0], t[1], t[2], t[3], t[4], t[5]
        );
    }
}
