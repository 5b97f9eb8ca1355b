//! The episodes run's tables: `episodes.csv` (every action of every episode) and `report.md`
//! (the report of [`super::analysis`] as Markdown).

use super::analysis::{EpisodesReport, Interval, Metric};
use super::HeapEpisodes;
use crate::study::tables::{p_text, signed};

/// Columns of `episodes.csv`, one row per action.
pub const CSV_HEADER: &str = "heap_index,heap_seed,arm,rule,policy,objects_at_start,stop,step,\
action,target,success,objects_left,quality_before,sim_seconds,lost,psi_push,psi_grasp";

/// `episodes.csv`: one row per action of every episode, heaps in index order, arms in the
/// settings' order. Written by hand as the study's records are: every field is a number or a
/// name without commas or quotes.
pub fn episodes_csv(heaps: &[HeapEpisodes]) -> String {
    let mut out = String::from(CSV_HEADER);
    out.push('\n');
    for h in heaps {
        for e in &h.episodes {
            for s in &e.steps {
                let stop = serde_json::to_value(e.stop)
                    .ok()
                    .and_then(|v| v.as_str().map(str::to_owned))
                    .unwrap_or_default();
                let fields = [
                    h.heap_index.to_string(),
                    h.heap_seed.to_string(),
                    e.arm.label(),
                    e.arm.rule.name().into(),
                    s.policy.clone().unwrap_or_default(),
                    e.objects.to_string(),
                    stop,
                    s.step.to_string(),
                    match s.action {
                        super::Action::Grasp => "grasp".into(),
                        super::Action::Push => "push".into(),
                    },
                    s.target.map_or(String::new(), |t| t.to_string()),
                    u8::from(s.success).to_string(),
                    s.objects_left.to_string(),
                    s.quality_before.to_string(),
                    s.sim_seconds.to_string(),
                    s.lost.to_string(),
                    s.psi.map_or(String::new(), |p| p.psi_push.to_string()),
                    s.psi.map_or(String::new(), |p| p.psi_grasp.to_string()),
                ];
                out.push_str(&fields.join(","));
                out.push('\n');
            }
        }
    }
    out
}

fn interval(i: &Interval, digits: usize) -> String {
    match (i.low, i.high) {
        (Some(l), Some(h)) => format!("{:.digits$} [{l:.digits$}, {h:.digits$}]", i.mean),
        _ => format!("{:.digits$}", i.mean),
    }
}

/// A difference with its interval, signed (never `-0.000`).
fn signed_interval(i: &Interval, digits: usize) -> String {
    match (i.low, i.high) {
        (Some(l), Some(h)) => format!(
            "{} [{}, {}]",
            signed(i.mean, digits),
            signed(l, digits),
            signed(h, digits)
        ),
        _ => signed(i.mean, digits),
    }
}

/// `report.md`: the settings, one table of metrics per arm, the paired differences and the
/// tests, with the psi arms labelled an oracle upper bound.
pub fn report_markdown(r: &EpisodesReport) -> String {
    let s = &r.settings;
    let mut md = String::from("# Closed-loop bin clearing episodes\n\n");
    md.push_str(&format!(
        "Seed {}, {} heaps ({} empty after the drop, not analysed), objects: {}, perception: \
         {:?}, τ = {}, max actions {}, max failures {}, {} s per grasp, {} s per push.\n\n",
        s.seed,
        r.heaps,
        r.empty_heaps,
        s.objects,
        s.perception,
        s.threshold,
        s.max_actions
            .map_or("3 × objects".to_string(), |a| a.to_string()),
        s.max_failures,
        s.grasp_seconds,
        s.push_seconds
    ));
    if r.heaps < s.heaps {
        md.push_str(&format!(
            "**Partial run: {} of its {} heaps journaled when this was written.**\n\n",
            r.heaps, s.heaps
        ));
    }
    md.push_str(
        "Ψ rules (§III-C): Ψ_p = Q(u*_g,1, x_p,1), Ψ_g = q0 + q0·Q(x_lift) + (1 − q0)·Q(x0); push \
         when Ψ_p > Ψ_g. `psi` predicts x_p,1 and x_lift by simulating the push and the lift: \
         **an oracle upper bound** (a robot has no such model). `psi-core` decides through the \
         core's `prefer_push` with both predicted without simulation.\n\n",
    );
    md.push_str(
        "Means with 95 % t intervals.\n\n| arm | episodes | picks | cleared | pick success | \
         actions/pick | pushes | picks/hour |\n|---|---|---|---|---|---|---|---|\n",
    );
    for a in &r.arms {
        md.push_str(&format!(
            "| {} | {} | {} | {} | {:.3} | {} | {} | {} |\n",
            a.arm,
            a.episodes,
            interval(&a.picks, 2),
            interval(&a.cleared, 2),
            a.pick_success_rate,
            a.actions_per_pick
                .map_or("-".to_string(), |v| format!("{v:.2}")),
            interval(&a.pushes, 2),
            interval(&a.picks_per_hour, 1)
        ));
    }
    md.push_str(
        "\n## Paired differences against grasp-only (same heaps)\n\n| arm | metric | \
         difference [95 % CI] |\n|---|---|---|\n",
    );
    for d in &r.differences {
        md.push_str(&format!(
            "| {} | {} | {} |\n",
            d.arm,
            d.metric.label(),
            signed_interval(&d.difference, 3)
        ));
    }
    md.push_str(
        "\n## By heap size (objects at the start): picks and picks per hour against \
         grasp-only\n\n| objects | heaps | arm | objects picked | picks per hour |\n\
         |---|---|---|---|---|\n",
    );
    for g in &r.by_size {
        let objects = match g.max_objects {
            Some(hi) if hi == g.min_objects => hi.to_string(),
            Some(hi) => format!("{}–{hi}", g.min_objects),
            None => format!("≥ {}", g.min_objects),
        };
        let of = |arm: &str, m: Metric| {
            g.differences
                .iter()
                .find(|d| d.arm == arm && d.metric == m)
                .map_or("-".to_string(), |d| signed_interval(&d.difference, 3))
        };
        for a in r.arms.iter().skip(1) {
            md.push_str(&format!(
                "| {objects} | {} | {} | {} | {} |\n",
                g.heaps,
                a.arm,
                of(&a.arm, Metric::Picks),
                of(&a.arm, Metric::PicksPerHour)
            ));
        }
    }
    md.push_str("\n## Repeated-measures ANOVA across arms\n\n");
    for t in &r.tests {
        match (&t.anova, &t.not_computed) {
            (Some(a), _) => md.push_str(&format!(
                "- {}: F({}, {}) = {:.3}, p {} ({} heaps)\n",
                t.metric.label(),
                a.df_treatment,
                a.df_error,
                a.f,
                p_phrase(a.p),
                a.subjects
            )),
            (None, why) => md.push_str(&format!(
                "- {}: not computed ({})\n",
                t.metric.label(),
                why.as_deref().unwrap_or("")
            )),
        }
    }
    md
}

/// `= 0.123` or `< 0.001`.
fn p_phrase(p: f64) -> String {
    let text = p_text(p);
    if text.starts_with('<') {
        text
    } else {
        format!("= {text}")
    }
}
