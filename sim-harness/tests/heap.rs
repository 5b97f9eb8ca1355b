//! Heaps: same seed same bits, every object settled inside the bin, exact save/restore.

use budge_sim::heap::{sample_heap, HeapParams, ObjectSet};
use budge_sim::objects::Library;
use budge_sim::state::{HeapState, HEAP_FORMAT_VERSION};

/// Seeds per sweep.
const SWEEP: u64 = 8;

fn params(n: usize) -> HeapParams {
    HeapParams {
        count: Some(n),
        ..HeapParams::default()
    }
}

#[test]
fn same_seed_same_heap_bits_and_another_seed_differs() {
    let lib = Library::bundled().unwrap();
    let a = sample_heap(&lib, &params(5), 42).unwrap();
    let b = sample_heap(&lib, &params(5), 42).unwrap();
    let c = sample_heap(&lib, &params(5), 43).unwrap();
    assert_eq!(a.state.to_json().unwrap(), b.state.to_json().unwrap());
    assert_eq!(a.report, b.report);
    assert_ne!(a.state, c.state);
}

/// Over a sweep of seeds of both object sets (not one chosen seed): no 8-object heap loses an
/// object, every object is inside the bin, and every heap that settles is at rest. Settling
/// itself is a rate (the `settle_sweep` example measures it over 100 10-object heaps, README):
/// here at most one heap in the sweep may hit the cap, and it must name what still moved.
#[test]
fn heaps_of_n_objects_keep_all_n_inside_the_bin_over_a_seed_sweep() {
    let lib = Library::bundled().unwrap();
    let sweep = (0..SWEEP).flat_map(|s| [(s, ObjectSet::Library), (s, ObjectSet::Procedural)]);
    let mut unsettled = Vec::new();
    for (seed, set) in sweep {
        let p = HeapParams {
            objects: set.clone(),
            ..params(8)
        };
        let h = sample_heap(&lib, &p, seed).unwrap();
        assert!(
            h.report.escaped.is_empty() && h.report.sunk.is_empty(),
            "seed {seed} {set:?}: {}",
            h.report
        );
        assert_eq!(h.state.objects.len(), 8);
        if !h.report.settled {
            assert!(!h.report.moving.is_empty(), "{}", h.report);
            unsettled.push((seed, set));
            continue;
        }
        let bin = h.state.bin;
        for o in &h.state.objects {
            let [x, y, z] = o.translation;
            assert!(x > bin.min[0] && x < bin.max[0] && y > bin.min[1] && y < bin.max[1]);
            assert!(z > 0.0 && z < bin.wall_height, "object {} at z = {z}", o.id);
            let v = o.linvel.iter().map(|v| v * v).sum::<f32>().sqrt();
            assert!(v < 0.01, "object {} still moving at {v} m/s", o.id);
        }
    }
    assert!(unsettled.len() <= 1, "unsettled at the cap: {unsettled:?}");
}

#[test]
fn save_and_restore_round_trip_is_exact() {
    let lib = Library::bundled().unwrap();
    let h = sample_heap(&lib, &params(4), 9).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("heap.json");
    h.state.save(&path).unwrap();
    let back = HeapState::load(&path).unwrap();
    assert_eq!(back, h.state);
    for (a, b) in back.objects.iter().zip(&h.state.objects) {
        let bits = |o: &budge_sim::state::ObjectState| {
            o.translation
                .iter()
                .chain(&o.rotation)
                .chain(&o.linvel)
                .chain(&o.angvel)
                .map(|v| v.to_bits())
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(a), bits(b));
    }
}

#[test]
fn a_file_of_another_version_or_kind_is_refused() {
    let lib = Library::bundled().unwrap();
    let h = sample_heap(&lib, &params(3), 1).unwrap();
    let text = h.state.to_json().unwrap();
    let p = std::path::Path::new("heap.json");
    let newer = text.replace(
        &format!("\"version\": {HEAP_FORMAT_VERSION}"),
        "\"version\": 99",
    );
    let e = HeapState::from_json(&newer, p).unwrap_err().to_string();
    assert!(e.contains("version"), "{e}");
    assert!(HeapState::from_json("{\"format\": \"other\"}", p).is_err());
    assert!(HeapState::from_json("not json", p).is_err());
    let broken = text.replacen("\"rotation\": [", "\"rotation\": [7.0, ", 1);
    assert!(HeapState::from_json(&broken, p).is_err());
}

#[test]
fn a_version_1_file_reads_with_every_object_awake() {
    let lib = Library::bundled().unwrap();
    let h = sample_heap(&lib, &params(3), 1).unwrap();
    let v1 = h
        .state
        .to_json()
        .unwrap()
        .replace(
            &format!("\"version\": {HEAP_FORMAT_VERSION}"),
            "\"version\": 1",
        )
        .replace(",\n      \"asleep\": true", "")
        .replace(",\n      \"asleep\": false", "");
    assert!(!v1.contains("asleep"), "{v1}");
    let back = HeapState::from_json(&v1, std::path::Path::new("v1.json")).unwrap();
    assert_eq!(back.version, HEAP_FORMAT_VERSION);
    assert_eq!(back.objects.len(), h.state.objects.len());
    assert!(back.objects.iter().all(|o| !o.asleep));
    for (a, b) in back.objects.iter().zip(&h.state.objects) {
        assert_eq!(
            a.translation.map(f32::to_bits),
            b.translation.map(f32::to_bits)
        );
    }
}

/// The grasp oracle's nominal μ is the heap's friction, saved in the file (version 3); a
/// version 2 file, which had none, reads it from its first object.
#[test]
fn the_heap_friction_is_saved_and_read_from_older_files() {
    let lib = Library::bundled().unwrap();
    let h = sample_heap(&lib, &params(3), 1).unwrap();
    let mu = h.state.objects[0].friction;
    assert_eq!(h.state.friction, Some(mu));
    assert_eq!(h.report.friction, mu);
    let text = h.state.to_json().unwrap();
    let back = HeapState::from_json(&text, std::path::Path::new("v3.json")).unwrap();
    assert_eq!(back.friction.map(f32::to_bits), Some(mu.to_bits()));
    let default = budge_sim::grasp::GraspConfig::default();
    assert_eq!(back.grasp_config(&default).contact.friction, mu);
    let line = text
        .lines()
        .find(|l| l.starts_with("  \"friction\""))
        .unwrap();
    let v2 = text
        .replace(
            &format!("\"version\": {HEAP_FORMAT_VERSION}"),
            "\"version\": 2",
        )
        .replacen(&format!("\n{line}"), "", 1);
    assert!(!v2.contains("\n  \"friction\""), "{v2}");
    let old = HeapState::from_json(&v2, std::path::Path::new("v2.json"))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(old, back);
    // A hand-built heap has none: the oracle keeps its configured μ.
    let hand = HeapState::new(budge_sim::state::BinSpec::default(), 0);
    assert_eq!(hand.grasp_config(&default), default);
    let bad = text.replacen(&format!("\n{line}"), "\n  \"friction\": 7.0,", 1);
    let e = HeapState::from_json(&bad, std::path::Path::new("bad.json"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.json") && e.contains("friction"), "{e}");
}

#[test]
fn out_of_range_heap_parameters_are_refused() {
    let lib = Library::bundled().unwrap();
    for p in [
        params(0),
        HeapParams {
            size_range: [0.08, 0.04],
            ..params(3)
        },
        HeapParams {
            density: f32::NAN,
            ..params(3)
        },
    ] {
        assert!(sample_heap(&lib, &p, 1).is_err());
    }
}

mod exact {
    use budge_sim::objects::ShapeSpec;
    use budge_sim::state::{BinSpec, HeapState, ObjectState};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        /// Any finite f32 in a heap file comes back with the same bits.
        #[test]
        fn any_finite_value_round_trips(t in prop::array::uniform3(-1e3f32..1e3),
                                        v in prop::array::uniform3(any::<f32>().prop_filter("finite", |x| x.is_finite())),
                                        size in 0.001f32..1.0) {
            let mut s = HeapState::new(BinSpec::default(), 3);
            s.objects.push(ObjectState {
                id: 0,
                shape: ShapeSpec::Mesh { name: "named/cube".into(), size },
                density: 800.0,
                friction: 0.5,
                translation: t,
                rotation: [0.0, 0.0, 0.0, 1.0],
                linvel: v,
                angvel: [v[2], v[0], v[1]],
                asleep: false,
            });
            let back = HeapState::from_json(&s.to_json().unwrap(), std::path::Path::new("x")).unwrap();
            let o = &back.objects[0];
            prop_assert_eq!(o.translation.map(f32::to_bits), t.map(f32::to_bits));
            prop_assert_eq!(o.linvel.map(f32::to_bits), v.map(f32::to_bits));
        }
    }
}

/// FNV-1a, 64 bit: a digest whose algorithm cannot change under us (std's hasher may).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// A seeded heap pinned by the digest of its file. rapier runs with `enhanced-determinism`, so
/// this holds on every platform; a change here means the simulation changed (solver settings,
/// rapier version, sampling), which must be deliberate.
#[test]
fn a_seeded_heap_is_pinned_by_its_digest() {
    let lib = Library::bundled().unwrap();
    let h = sample_heap(&lib, &params(4), 2024).unwrap();
    let digest = fnv1a(h.state.to_json().unwrap().as_bytes());
    assert_eq!(digest, GOLDEN, "digest {digest:#018x}");
    // The physics is pinned apart from the mesh source record too: the same state without it.
    let mut bare = h.state.clone();
    bare.mesh_source = None;
    let digest = fnv1a(bare.to_json().unwrap().as_bytes());
    assert_eq!(digest, GOLDEN_NO_SOURCE, "digest {digest:#018x}");
}

// Re-blessed 2026-12-24: floor stiffening by load and lever on by default (`world/floor.rs`)
// changes how the heap's bottom objects rest.
const GOLDEN: u64 = 0x8a8d_2a85_ae09_0450;
/// The same heap's state without its mesh source record.
const GOLDEN_NO_SOURCE: u64 = 0xad05_eaee_eebe_7c15;

/// The README's hand-written example heap file: short decimals are read as the nearest f32,
/// and writing the state again and reading it back gives the same bits.
#[test]
fn a_hand_written_heap_file_reads_decimals_and_round_trips() {
    let text = r#"{ "format": "budge-sim-heap", "version": 3, "seed": 7,
      "bin": { "min": [0.0, 0.0], "max": [0.5, 0.4], "wall_height": 0.12, "wall_thickness": 0.02 },
      "friction": 0.512,
      "objects": [ { "id": 0,
          "shape": { "kind": "mesh", "name": "random/007", "size": 0.0621 },
          "density": 800.0, "friction": 0.512,
          "translation": [0.25, 0.19, 0.018], "rotation": [0.0, 0.0, 0.38, 0.925],
          "linvel": [0.0, 0.0, 0.0], "angvel": [0.0, 0.0, 0.0], "asleep": true } ] }"#;
    let path = std::path::Path::new("README example");
    let s = HeapState::from_json(text, path).unwrap();
    let o = &s.objects[0];
    assert_eq!(s.bin.max[1].to_bits(), 0.4f32.to_bits());
    assert_eq!(o.friction.to_bits(), 0.512f32.to_bits());
    assert_eq!(o.translation[2].to_bits(), 0.018f32.to_bits());
    assert_eq!(o.rotation[3].to_bits(), 0.925f32.to_bits());
    let again = HeapState::from_json(&s.to_json().unwrap(), path).unwrap();
    assert_eq!(again.to_json().unwrap(), s.to_json().unwrap());
    assert_eq!(again, s);
}

/// At the step cap, every object above the rest speeds in the final window is named, also one
/// that dropped below them at the very last step.
#[test]
fn not_settled_names_an_object_that_was_moving_in_the_final_window() {
    use budge_sim::objects::ShapeSpec;
    use budge_sim::state::{BinSpec, ObjectState};
    use budge_sim::world::{SimParams, World};
    let lib = Library::bundled().unwrap();
    let spec = ShapeSpec::Cuboid {
        half_extents: [0.02, 0.02, 0.02],
    };
    let shape = lib.build(&spec).unwrap();
    let mut o = ObjectState::placed(3, spec, 800.0, 0.5, [0.25, 0.2, 0.02], [0.0, 0.0, 0.0, 1.0]);
    o.linvel = [0.3, 0.0, 0.0];
    let mut state = HeapState::new(BinSpec::default(), 1);
    state.objects.push(o);
    let sim = SimParams::default();
    // The step at which the sliding box first drops below the rest speeds.
    let mut w = World::from_state(&state, core::slice::from_ref(&shape), sim).unwrap();
    let mut k = 0;
    while w.object_states()[0]
        .0
        .linvel
        .iter()
        .map(|v| v * v)
        .sum::<f32>()
        .sqrt()
        >= sim.rest_linear_speed
    {
        w.step();
        k += 1;
        assert!(k < 1000, "the box never slowed down");
    }
    let capped = SimParams {
        max_settle_steps: k,
        ..sim
    };
    let mut w = World::from_state(&state, &[shape], capped).unwrap();
    let settled = w.settle();
    assert!(!settled.at_rest);
    assert_eq!(settled.moving, vec![3], "{settled:?}");
}

/// Regression pins: bundled meshes that, dropped alone on the bare floor, rock in place (a
/// sub-millimetre limit cycle of the soft contacts, above the rest speeds) until the 6 s cap
/// without the still-window rule, and settle with it, put to sleep where they rock.
#[test]
fn a_rocking_mesh_settles_in_place() {
    use budge_sim::world::SimParams;
    let lib = Library::bundled().unwrap();
    for (name, seed) in [("named/cylinder", 1), ("named/cylinder", 2)] {
        let drop = |sim: SimParams| {
            let p = HeapParams {
                count: Some(1),
                objects: ObjectSet::Named(vec![name.into()]),
                drop_height: 0.05,
                sim,
                ..HeapParams::default()
            };
            sample_heap(&lib, &p, seed).unwrap()
        };
        let off = drop(SimParams {
            still_window_steps: 0,
            ..SimParams::default()
        });
        assert!(!off.report.settled, "{name}: {}", off.report);
        assert_eq!(off.report.moving, vec![0], "{name}: {}", off.report);
        let on = drop(SimParams::default());
        assert!(on.report.settled, "{name}: {}", on.report);
        assert_eq!(on.report.stilled, vec![0], "{name}: {}", on.report);
        let o = &on.state.objects[0];
        assert!(o.asleep && o.linvel == [0.0; 3] && o.angvel == [0.0; 3]);
    }
}
