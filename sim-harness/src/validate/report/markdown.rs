//! A validation report as Markdown.

use core::fmt::Write as _;

use super::{worst_picture_name, ValidateReport, MERGED_SHARE};
use crate::validate::promise::Promise;

/// A rate as a percentage with two decimals.
fn pct(r: f64) -> String {
    format!("{:.2} %", 100.0 * r)
}

/// The report as Markdown: the settings, one table row per policy with each promise's held
/// rate, and the worst cases with their measurements.
pub fn report_markdown(r: &ValidateReport) -> String {
    let s = &r.settings;
    let mut m = String::new();
    let unfinished = if r.heaps < s.heaps {
        format!(" of {} (an unfinished run)", s.heaps)
    } else {
        String::new()
    };
    let _ = writeln!(
        m,
        "# budge-sim validate: {} heaps{unfinished}, seed {}, {:?} perception, {}\n",
        r.heaps, s.seed, s.perception, s.objects
    );
    let _ = writeln!(
        m,
        "{} of {} heaps settled after the drop. A push keeps a promise as `budge::clearance` \
         states it; the quasi-random baseline is not promised its first contact.\n",
        r.heaps_settled, r.heaps
    );
    let _ = write!(m, "| policy | pushes | no push | kept every promise |");
    for p in Promise::ALL {
        let _ = write!(m, " {} |", p.name());
    }
    let _ = writeln!(m);
    let _ = writeln!(m, "|---|---|---|---|---|---|---|---|");
    for t in r.policies.iter().chain(core::iter::once(&r.total)) {
        let _ = write!(
            m,
            "| {} | {} | {} | {} ({}) |",
            t.policy,
            t.pushes,
            t.no_push,
            pct(t.kept_all_rate),
            t.kept_all
        );
        for pt in &t.promises {
            if pt.made == 0 {
                let _ = write!(m, " not promised |");
            } else {
                let _ = write!(m, " {} ({} broken) |", pct(pt.held_rate), pt.broken);
            }
        }
        let _ = writeln!(m);
    }
    if !r.scan_causes.is_empty() {
        let _ = writeln!(
            m,
            "\n## Causes of the broken pushes (scan)\n\nBy the render's labels: the first that \
             applies, for the object whose contact broke the promise, if any.\n"
        );
        let _ = writeln!(m, "| cause | pushes |\n|---|---|");
        for c in &r.scan_causes {
            let _ = writeln!(m, "| {} | {} |", c.cause, c.pushes);
        }
    }
    if let Some(t) = &r.merges {
        let _ = writeln!(
            m,
            "\n## Merged clusters (scan)\n\nThe segmentation merged {} of {} clusters ({}): \
             each shows more than one object with at least {} % of its points. {} pushes were \
             planned on a merged cluster, judged against every object in it (the first \
             contact with any is the target's; the travel is that of the object met first); \
             {} of them kept every promise. {} of the {} objects that are the majority \
             object of some cluster are the majority of more than one ({}): split by the \
             segmentation.",
            t.merged,
            t.clusters,
            pct(t.merge_rate),
            100.0 * MERGED_SHARE,
            t.pushes,
            t.kept_all,
            t.split,
            t.objects,
            pct(t.split_rate)
        );
    }
    let _ = writeln!(m, "\n## Worst cases\n");
    if r.worst.is_empty() {
        let _ = writeln!(m, "No promise was broken.");
    }
    for w in &r.worst {
        let _ = writeln!(
            m,
            "- {}: heap {} (seed {}), {}: {} ([picture](worst/{}))",
            w.promise,
            w.heap_index,
            w.seed,
            w.policy,
            w.detail,
            worst_picture_name(w)
        );
    }
    m
}
