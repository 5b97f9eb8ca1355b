//! Replay: every heap a study recorded, scored again from its heap file alone with the
//! documented command `budge-sim quality --heap dataset/heap-SEED.json --seed ORACLE_SEED`,
//! gives the recorded before-push Q*_j, Q*_s and Q*_o bit for bit: with the `oracle_seed` of
//! `records.csv`, the measured ones the gains start from; with the entry's `oracle_seed`, the
//! recording seed's.

use std::path::Path;
use std::process::Command;

use budge_sim::study::dataset::DatasetEntry;

fn budge_sim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_budge-sim"))
}

fn quality(heap: &Path, seed: u64) -> serde_json::Value {
    let out = budge_sim()
        .args(["quality", "--json", "--seed", &seed.to_string(), "--heap"])
        .arg(heap)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn every_recorded_heap_replays_its_before_quality_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("study");
    let status = budge_sim()
        .args([
            "study",
            "--heaps",
            "4",
            "--seed",
            "0",
            "--objects",
            "procedural",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let dataset = out.join("dataset");
    let mut entries: Vec<_> = std::fs::read_dir(&dataset)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(".entry.json"))
        .collect();
    entries.sort();
    assert!(!entries.is_empty(), "the study recorded no heap");
    let mut replayed = 0;
    for path in entries {
        let entry: DatasetEntry =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let heap = dataset.join(format!("heap-{}.json", entry.seed));
        let q = quality(&heap, entry.oracle_seed);
        let bits = |key: &str| q[key].as_f64().unwrap().to_bits();
        assert_eq!(
            bits("q_overall"),
            entry.quality.overall.to_bits(),
            "{}",
            heap.display()
        );
        assert_eq!(bits("q_jaw"), entry.quality.jaw.to_bits());
        assert_eq!(bits("q_suction"), entry.quality.suction.to_bits());
        replayed += 1;
    }
    // The measured before-qualities of records.csv (every policy's row of a heap holds them).
    let mut records = csv::Reader::from_path(out.join("records.csv")).unwrap();
    let header = records.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let mut measured = 0;
    for row in records.records() {
        let f = row.unwrap();
        if &f[col("policy_index")] != "0" {
            continue;
        }
        let seed: u64 = f[col("heap_seed")].parse().unwrap();
        let oracle_seed: u64 = f[col("oracle_seed")].parse().unwrap();
        let q = quality(&dataset.join(format!("heap-{seed}.json")), oracle_seed);
        for (key, column) in [
            ("q_overall", "q_overall_before"),
            ("q_jaw", "q_jaw_before"),
            ("q_suction", "q_suction_before"),
        ] {
            let recorded: f64 = f[col(column)].parse().unwrap();
            assert_eq!(
                q[key].as_f64().unwrap().to_bits(),
                recorded.to_bits(),
                "heap {seed} {column}"
            );
        }
        measured += 1;
    }
    assert_eq!(measured, replayed);
}
