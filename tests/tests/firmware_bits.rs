//! The host build plans the firmware's embedded corpus to the same bits as the Cortex-M4F
//! image under QEMU.
//!
//! Every scene of `firmware/corpus/scenes.bin` is built and planned with every policy here,
//! with the firmware's `Scene<K, P>`, and each record line (all result bits, see
//! `budge_corpus::record`) must equal the firmware's. The firmware's lines come from
//! `$BUDGE_FIRMWARE_LOG` (a fresh QEMU run, as `.ci/steps` does) or else from the committed
//! `firmware/golden/records.txt`, which `scripts/firmware-run.sh --bless` rewrites from QEMU.

use std::path::PathBuf;
use std::sync::OnceLock;

use budge::{Config, Planner};
use budge_corpus::{run_scene, Corpus, Event, Observer, MAX_POINTS, SCENES_BIN};

#[derive(Default)]
struct Collect(Vec<String>);

impl Observer for Collect {
    fn begin(&mut self) {}
    fn end(&mut self, _: Event) {}
    fn line(&mut self, line: &[u8]) {
        self.0.push(String::from_utf8_lossy(line).into_owned());
    }
}

/// The host's record lines, computed once for both tests.
fn host_records() -> &'static [String] {
    static RECORDS: OnceLock<Vec<String>> = OnceLock::new();
    RECORDS.get_or_init(plan_corpus)
}

fn plan_corpus() -> Vec<String> {
    let corpus = Corpus::parse(SCENES_BIN).expect("the committed corpus parses");
    let planner = Planner::new(Config::default()).expect("default config is valid");
    let mut buf = [[0.0f32; 3]; MAX_POINTS];
    let mut out = Collect::default();
    for (i, scene) in corpus.scenes().enumerate() {
        let scene = scene.expect("every committed scene parses");
        run_scene(i as u32, &scene, &planner, &mut buf, &mut out);
    }
    out.0
}

/// The firmware's record lines: the log's `scene`/`plan` lines without the ` | insn` suffix.
fn firmware_records() -> (Vec<String>, PathBuf) {
    let path = std::env::var_os("BUDGE_FIRMWARE_LOG").map_or_else(
        || {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../firmware/golden/records.txt"
            ))
        },
        PathBuf::from,
    );
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read firmware records {}: {e}", path.display()));
    let lines = text
        .lines()
        .filter(|l| l.starts_with("scene ") || l.starts_with("plan "))
        .map(|l| l.split(" | ").next().unwrap_or(l).to_owned())
        .collect();
    (lines, path)
}

#[test]
fn host_bits_equal_firmware_bits() {
    let host = host_records();
    let (firmware, path) = firmware_records();
    let scenes = host.iter().filter(|l| l.starts_with("scene ")).count();
    let plans = host.iter().filter(|l| l.starts_with("plan ")).count();
    assert!(scenes >= 200, "only {scenes} scenes");
    assert!(plans >= 5 * 200, "only {plans} plans");
    for (i, (h, f)) in host.iter().zip(&firmware).enumerate() {
        // One assertion per record, so the message names the first differing line.
        assert_eq!(
            h,
            f,
            "record {i} differs between host and firmware ({}); if the core changed on \
             purpose, rerun scripts/firmware-run.sh --bless",
            path.display()
        );
    }
    assert_eq!(
        host.len(),
        firmware.len(),
        "record count differs from {}",
        path.display()
    );
}

/// The corpus covers what the firmware proof promises: refused input, and pushes planned
/// by every policy (a corpus where every plan failed would compare nothing useful).
#[test]
fn corpus_exercises_errors_and_every_policy() {
    let host = host_records();
    let refused = host
        .iter()
        .filter(|l| l.contains(" new ") || l.contains(" rej "))
        .count();
    assert!(refused >= 15, "only {refused} scenes with refused input");
    for policy in budge::Policy::ALL {
        let ok = host
            .iter()
            .filter(|l| l.starts_with("plan ") && l.contains(&format!(" {} ok ", policy.name())))
            .count();
        assert!(ok >= 100, "{}: only {ok} planned pushes", policy.name());
    }
}
