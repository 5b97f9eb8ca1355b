//! The study's journal through the command line: a run killed at several moments and resumed,
//! a torn last line, a corrupt line, resuming with other arguments, `study analyse` from
//! journals alone, and shards merged (or refused when one is missing or given twice). Every
//! resumed or merged output must be byte-identical to an uninterrupted run's.

use core::time::Duration;
use std::path::Path;
use std::process::{Command, Output, Stdio};

const ARGS: [&str; 7] = [
    "study",
    "--heaps",
    "4",
    "--seed",
    "0",
    "--objects",
    "procedural",
];
const OUTPUTS: [&str; 5] = [
    "records.csv",
    "report.json",
    "report.md",
    "fig2.png",
    "fig3.png",
];

fn budge_sim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_budge-sim"))
}

fn study(out: &Path, extra: &[&str]) -> Output {
    budge_sim()
        .args(ARGS)
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn ok(o: &Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn refused(o: &Output) -> String {
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Every output file and every dataset file of `b` equals `a`'s.
fn same_outputs(a: &Path, b: &Path) {
    for f in OUTPUTS {
        let (x, y) = (std::fs::read(a.join(f)), std::fs::read(b.join(f)));
        assert!(
            x.is_ok() && x.ok() == y.ok(),
            "{f} differs: {}",
            b.display()
        );
    }
    let names = |d: &Path| {
        let mut v: Vec<_> = std::fs::read_dir(d.join("dataset"))
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names(a), names(b));
    for n in names(a) {
        assert_eq!(
            std::fs::read(a.join("dataset").join(&n)).unwrap(),
            std::fs::read(b.join("dataset").join(&n)).unwrap(),
            "{n:?}"
        );
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to.join("dataset")).unwrap();
    for sub in ["", "dataset"] {
        for e in std::fs::read_dir(from.join(sub)).unwrap() {
            let e = e.unwrap();
            if e.file_type().unwrap().is_file() {
                std::fs::copy(e.path(), to.join(sub).join(e.file_name())).unwrap();
            }
        }
    }
}

#[test]
fn journal_resume_torn_lines_mismatches_and_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let reference = dir.join("reference");
    ok(&study(&reference, &[]));
    let journal = std::fs::read_to_string(reference.join("journal.jsonl")).unwrap();
    assert_eq!(
        journal.lines().count(),
        1 + 4,
        "a header and one line per heap"
    );

    // The same folder again without --resume is refused; with it, nothing is left to run.
    assert!(refused(&study(&reference, &[])).contains("--resume"));
    ok(&study(&reference, &["--resume"]));
    assert_eq!(
        std::fs::read_to_string(reference.join("journal.jsonl")).unwrap(),
        journal
    );

    // A torn last line (a crash mid-write) is cut off and its heap run again; only the
    // journal's first lines and no outputs at all are left, as after a kill.
    let lines: Vec<&str> = journal.split_inclusive('\n').collect();
    let torn = dir.join("torn");
    copy_dir(&reference, &torn);
    for f in OUTPUTS {
        std::fs::remove_file(torn.join(f)).unwrap();
    }
    let cut = format!(
        "{}{}{}",
        lines[0],
        lines[1],
        &lines[2][..lines[2].len() / 2]
    );
    std::fs::write(torn.join("journal.jsonl"), cut).unwrap();
    ok(&study(&torn, &["--resume"]));
    same_outputs(&reference, &torn);

    // A complete line that does not parse is a corrupt journal, named by file and line.
    let corrupt = dir.join("corrupt");
    std::fs::create_dir_all(&corrupt).unwrap();
    std::fs::write(
        corrupt.join("journal.jsonl"),
        format!("{}{{\"heap\": 1}}\n", lines[0]),
    )
    .unwrap();
    let o = study(&corrupt, &["--resume"]);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("journal.jsonl") && e.contains("line 2"), "{e}");

    // Resuming with other arguments is refused, naming each that differs.
    let e = refused(
        &budge_sim()
            .args([
                "study",
                "--heaps",
                "4",
                "--seed",
                "1",
                "--objects",
                "procedural",
                "--oracle-repeats",
                "2",
                "--proximity",
                "centroid",
                "--resume",
                "--out",
            ])
            .arg(&torn)
            .output()
            .unwrap(),
    );
    assert!(
        e.contains("--seed: journal 0, now 1")
            && e.contains("--oracle-repeats: journal 1, now 2")
            && e.contains("--proximity: journal Footprint, now Centroid"),
        "{e}"
    );
    assert!(!e.contains("--heaps"), "{e}");

    // Killed at several moments (from before the first heap to after the last), then resumed.
    for (k, ms) in [150u64, 1200, 2500].into_iter().enumerate() {
        let out = dir.join(format!("killed-{k}"));
        let mut child = budge_sim()
            .args(ARGS)
            .arg("--out")
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(ms));
        let _ = child.kill();
        child.wait().unwrap();
        if !out.join("journal.jsonl").exists() {
            // Killed before its header was published: a fresh start is all there is to do.
            ok(&study(&out, &[]));
        } else {
            ok(&study(&out, &["--resume"]));
        }
        same_outputs(&reference, &out);
    }

    // Every output rebuilt from the journal alone.
    let rebuilt = dir.join("rebuilt");
    copy_dir(&reference, &rebuilt);
    for f in OUTPUTS {
        std::fs::remove_file(rebuilt.join(f)).unwrap();
    }
    ok(&budge_sim()
        .args(["study", "analyse"])
        .arg(&rebuilt)
        .output()
        .unwrap());
    same_outputs(&reference, &rebuilt);

    // Three shards merged give the single run's outputs; a missing or doubled shard is named.
    let shards: Vec<_> = (0..3).map(|i| dir.join(format!("shard-{i}"))).collect();
    for (i, s) in shards.iter().enumerate() {
        ok(&study(s, &["--shard", &format!("{i}/3")]));
        assert!(!s.join("report.json").exists(), "a shard writes no report");
    }
    let merged = dir.join("merged");
    let analyse = |dirs: &[&Path]| {
        budge_sim()
            .args(["study", "analyse"])
            .args(dirs)
            .arg("--out")
            .arg(&merged)
            .output()
            .unwrap()
    };
    let e = refused(&analyse(&[&shards[0], &shards[2]]));
    assert!(e.contains("1/3") && e.contains("missing"), "{e}");
    let e = refused(&analyse(&[&shards[0], &shards[1], &shards[1]]));
    assert!(e.contains("given twice") && e.contains("shard-1"), "{e}");
    let e = refused(&analyse(&[&shards[0], &reference]));
    assert!(e.contains("reference"), "{e}");
    ok(&analyse(&[&shards[2], &shards[0], &shards[1]]));
    same_outputs(&reference, &merged);

    // --partial analyses the finished shards given and says which; an unfinished one is still
    // refused.
    let part = dir.join("partial");
    ok(&budge_sim()
        .args(["study", "analyse", "--partial"])
        .args([&shards[0], &shards[2]])
        .arg("--out")
        .arg(&part)
        .output()
        .unwrap());
    let md = std::fs::read_to_string(part.join("report.md")).unwrap();
    assert!(md.contains("**Partial:** shards 0/3, 2/3 of 3"), "{md}");
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(part.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["partial"]["shards"], serde_json::json!([0, 2]));
    let whole: serde_json::Value =
        serde_json::from_slice(&std::fs::read(merged.join("report.json")).unwrap()).unwrap();
    assert!(whole.get("partial").is_none());
    assert!(!md.contains("-0.000"), "{md}");
    let unfinished = dir.join("unfinished");
    std::fs::create_dir_all(&unfinished).unwrap();
    std::fs::write(
        unfinished.join("journal.jsonl"),
        format!("{}{}", lines[0], lines[1]),
    )
    .unwrap();
    let e = refused(
        &budge_sim()
            .args(["study", "analyse", "--partial"])
            .arg(&unfinished)
            .arg("--out")
            .arg(&part)
            .output()
            .unwrap(),
    );
    assert!(e.contains("finish it with --resume"), "{e}");
}
