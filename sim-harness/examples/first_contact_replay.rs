//! Replays the promise corpus' documented ground-truth first-contact cases
//! (`tests/promises/*.first_contact_target.case.json`) and sets the core's view of each
//! push beside what physics did: the travel at which the pusher first touched the target and
//! the neighbour it met first, against the travel at which the pusher's band (the fingers'
//! width, swept along the push) meets the target's contact part (the hull of its points at
//! or above the push height), those points themselves, and the same at `dz` = 2, 4, 6 mm
//! above the push height; the neighbour's whole footprint; the height above the fingertips
//! of the point the core meets first. Times of impact are computed here from the geometry (a
//! convex polygon or a point clipped to the band), not by the core's checker; the last lines
//! count, per model, the cases where the neighbour's footprint is met no later than the
//! target (the checker would refuse the push).
//!
//! `cargo run --release -p budge-sim --example first_contact_replay > replay.txt`; columns:
//! heap seed | policy | physics target (mm) | physics first neighbour (mm) | its id |
//! contact hull | points | neighbour footprint | push height (mm) | dz of the first point
//! met | points at dz 2 4 6 | hull at dz 2 4 6 (travel in mm, `-`: not met).
use budge_sim::heap::build_shapes;
use budge_sim::objects::Library;
use budge_sim::state::HeapState;
use budge_sim::study::rollout::Perception;
use budge_sim::study::{seed_for, Stream};
use budge_sim::truth::core_scene;
use budge_sim::validate::run::clusters_seen;
use budge_sim::validate::{check_push, ValidateConfig, ValidateSettings};
use budge_sim::world::Touched;

/// Travel of a pusher (front face `half_t` ahead of its centre `s`, band `half_w` across)
/// along unit `d` until it meets the convex polygon `poly` (None when it does not).
fn toi(poly: &[[f32; 2]], s: [f32; 2], d: [f32; 2], half_t: f32, half_w: f32) -> Option<f32> {
    let n = [-d[1], d[0]];
    let local: Vec<[f32; 2]> = poly
        .iter()
        .map(|p| {
            let r = [p[0] - s[0], p[1] - s[1]];
            [r[0] * d[0] + r[1] * d[1], r[0] * n[0] + r[1] * n[1]]
        })
        .collect();
    // Clip to |across| <= half_w.
    let mut best: Option<f32> = None;
    let m = local.len();
    let mut consider = |a: f32| best = Some(best.map_or(a, |b: f32| b.min(a)));
    for k in 0..m {
        let (a, b) = (local[k], local[(k + 1) % m]);
        if a[1].abs() <= half_w {
            consider(a[0]);
        }
        for edge in [-half_w, half_w] {
            if (a[1] - edge) * (b[1] - edge) < 0.0 {
                let t = (edge - a[1]) / (b[1] - a[1]);
                consider(a[0] + t * (b[0] - a[0]));
            }
        }
    }
    if m == 1 && local[0][1].abs() <= half_w {
        consider(local[0][0]);
    }
    best.map(|a| a - half_t)
}

fn main() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/promises");
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.to_string_lossy()
                .ends_with("first_contact_target.case.json")
        })
        .collect();
    paths.sort();
    // Per model (hull, points; dz 0, 2, 4, 6 mm): cases whose neighbour the checker would
    // meet first; then cases whose first point met is < 2 mm above the fingertips.
    let mut refused = [[0usize; 4]; 2];
    let (mut cases, mut shallow) = (0usize, 0usize);
    println!("heap | policy | physics target | physics neighbour | id | hull | points | neighbour footprint | z | dz | points dz 2 4 6 | hull dz 2 4 6");
    for p in paths {
        let case: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
        if case["status"] != "documented" || case["perception"] != "truth" {
            continue;
        }
        let state = HeapState::load(&p.with_file_name(case["heap"].as_str().unwrap())).unwrap();
        let lib = Library::for_state(None, &state).unwrap();
        let shapes = build_shapes(&lib, &state).unwrap();
        let (clusters, objects) =
            clusters_seen(&state, &shapes, Perception::Truth, state.seed).unwrap();
        let policy = budge::Policy::from_name(case["policy"].as_str().unwrap()).unwrap();
        let config = ValidateConfig::new(ValidateSettings {
            seed: 0,
            heaps: 1,
            perception: Perception::Truth,
            objects: "corpus".into(),
        });
        let baseline = seed_for(state.seed, Stream::Baseline, 0);
        let checked = check_push(
            &state, &shapes, &clusters, &objects, policy, &config, baseline,
        )
        .unwrap();
        let Some(run) = checked.run else {
            println!("{}: no push now", p.file_name().unwrap().to_string_lossy());
            continue;
        };
        let (scene, ids) =
            core_scene(&state, &clusters, budge::Pusher::default(), &config.planner).unwrap();
        let pusher = scene.pusher();
        let (s, e) = (run.push.start, run.push.end);
        let len = ((e[0] - s[0]).powi(2) + (e[1] - s[1]).powi(2)).sqrt();
        let d = [(e[0] - s[0]) / len, (e[1] - s[1]) / len];
        let (ht, hw) = (0.5 * pusher.thickness, 0.5 * pusher.width);
        let target = &scene.footprints()[run.target_cluster];
        let tid = ids[run.target_cluster];
        let hull = toi(target.contact.vertices(), [s[0], s[1]], d, ht, hw);
        let reduced = budge_host::reduce::reduce_cluster(
            &clusters[run.target_cluster].points,
            budge_host::capacity::MAX_POINTS,
        );
        let points = reduced
            .iter()
            .filter(|q| q[2] >= s[2])
            .filter_map(|q| toi(&[[q[0], q[1]]], [s[0], s[1]], d, ht, hw))
            .fold(None, |b: Option<f32>, t| Some(b.map_or(t, |b| b.min(t))));
        let points_above = |dz: f32| {
            reduced
                .iter()
                .filter(|q| q[2] >= s[2] + dz)
                .filter_map(|q| toi(&[[q[0], q[1]]], [s[0], s[1]], d, ht, hw))
                .fold(None, |b: Option<f32>, t| Some(b.map_or(t, |b| b.min(t))))
        };
        let argmin_dz = reduced
            .iter()
            .filter(|q| q[2] >= s[2])
            .filter_map(|q| toi(&[[q[0], q[1]]], [s[0], s[1]], d, ht, hw).map(|t| (t, q[2] - s[2])))
            .min_by(|a, b| a.0.partial_cmp(&b.0).unwrap())
            .map(|(_, dz)| dz);
        let hull_above = |dz: f32| {
            let pts: Vec<[f32; 3]> = reduced
                .iter()
                .filter(|q| q[2] >= s[2] + dz)
                .copied()
                .collect();
            let mut sc: budge::Scene<1, 256> = budge::Scene::new(*scene.bin(), *pusher).ok()?;
            sc.add_cluster(&pts).ok()?;
            toi(sc.footprints()[0].hull.vertices(), [s[0], s[1]], d, ht, hw)
        };
        let contacts = &run.outcome.contacts;
        let physics_target = contacts
            .iter()
            .find(|c| c.body == Touched::Object(tid))
            .map(|c| c.travel);
        let first = contacts
            .iter()
            .find(|c| matches!(c.body, Touched::Object(_)));
        let neighbour = first.and_then(|c| match c.body {
            Touched::Object(j) if j != tid => Some((j, c.travel)),
            _ => None,
        });
        let nhull = neighbour.and_then(|(j, _)| {
            let k = ids.iter().position(|&i| i == j)?;
            toi(
                scene.footprints()[k].hull.vertices(),
                [s[0], s[1]],
                d,
                ht,
                hw,
            )
        });
        cases += 1;
        shallow += usize::from(argmin_dz.is_some_and(|dz| dz < 0.002));
        let models = [
            [
                hull,
                hull_above(0.002),
                hull_above(0.004),
                hull_above(0.006),
            ],
            [
                points,
                points_above(0.002),
                points_above(0.004),
                points_above(0.006),
            ],
        ];
        for (m, times) in models.iter().enumerate() {
            for (k, t) in times.iter().enumerate() {
                if nhull.is_some_and(|n| t.is_none_or(|t| n <= t)) {
                    refused[m][k] += 1;
                }
            }
        }
        let mm = |t: Option<f32>| t.map_or("-".to_string(), |t| format!("{:.1}", t * 1e3));
        println!(
            "{} | {} | {} | {} | {} | {} | {} | {} | {:.1} | {} | {} {} {} | {} {} {}",
            case["heap"]
                .as_str()
                .unwrap()
                .trim_start_matches("heap-")
                .trim_end_matches(".heap.json"),
            case["policy"].as_str().unwrap(),
            mm(physics_target),
            mm(neighbour.map(|n| n.1)),
            neighbour.map_or("-".to_string(), |n| n.0.to_string()),
            mm(hull),
            mm(points),
            mm(nhull),
            s[2] * 1e3,
            mm(argmin_dz),
            mm(points_above(0.002)),
            mm(points_above(0.004)),
            mm(points_above(0.006)),
            mm(hull_above(0.002)),
            mm(hull_above(0.004)),
            mm(hull_above(0.006)),
        );
    }
    println!("{cases} cases; first point met < 2 mm above the fingertips: {shallow}");
    for (name, counts) in ["hull", "points"].iter().zip(refused) {
        println!("neighbour met no later than the target's {name} at dz 0/2/4/6 mm: {counts:?}");
    }
}
