//! The study's tables: `records.csv` (every record, every field) and `report.md` (the report
//! as Markdown, like the paper's §VI).

use core::fmt::Write as _;

use super::analysis::{Distribution, MetricReport, StudyReport};
use super::rollout::PolicyRecord;
use super::stats::{ci95_half_width, DETECTION_POWER};

/// Header of `records.csv`.
pub const CSV_HEADER: &str = "heap_index,heap_seed,policy_index,policy,pushed,no_push_reason,\
target_id,start_x,start_y,start_z,end_x,end_y,end_z,score,pusher_crossed_wall,settled,escaped,\
sunk,objects_before,objects_after,separation_before,separation_after,separation_gain,\
oracle_seed,oracle_repeats,q_jaw_recording,q_suction_recording,q_overall_recording,q_jaw_before,q_suction_before,q_overall_before,q_jaw_after,q_suction_after,\
q_overall_after,gain_jaw,gain_suction,gain_overall";

fn csv_text(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn ids(v: &[u32]) -> String {
    v.iter().map(u32::to_string).collect::<Vec<_>>().join(";")
}

/// `records.csv`: one row per heap and policy, every field; floats in Rust's shortest form that
/// parses back to the same bits, missing values empty, id lists joined by `;`.
pub fn records_csv(records: &[PolicyRecord]) -> String {
    let mut out = String::from(CSV_HEADER);
    out.push('\n');
    for r in records {
        out.push_str(&csv_row(r));
    }
    out
}

/// One row of [`records_csv`] (ending in a newline), so the file can be written as records
/// are read, never whole in memory.
pub fn csv_row(r: &PolicyRecord) -> String {
    let opt3 = |p: Option<[f32; 3]>| {
        p.map_or([String::new(), String::new(), String::new()], |p| {
            p.map(|v| v.to_string())
        })
    };
    let [sx, sy, sz] = opt3(r.start);
    let [ex, ey, ez] = opt3(r.end);
    let fields = [
        r.heap_index.to_string(),
        r.heap_seed.to_string(),
        r.policy_index.to_string(),
        r.policy.clone(),
        r.pushed.to_string(),
        csv_text(r.no_push_reason.as_deref().unwrap_or("")),
        r.target_id.map_or(String::new(), |t| t.to_string()),
        sx,
        sy,
        sz,
        ex,
        ey,
        ez,
        r.score.map_or(String::new(), |s| s.to_string()),
        r.pusher_crossed_wall.to_string(),
        r.settled.to_string(),
        ids(&r.escaped),
        ids(&r.sunk),
        r.objects_before.to_string(),
        r.objects_after.to_string(),
        r.separation_before.to_string(),
        r.separation_after.to_string(),
        r.separation_gain.to_string(),
        r.oracle_seed.to_string(),
        r.oracle_repeats.to_string(),
        r.quality_recording.jaw.to_string(),
        r.quality_recording.suction.to_string(),
        r.quality_recording.overall.to_string(),
        r.quality_before.jaw.to_string(),
        r.quality_before.suction.to_string(),
        r.quality_before.overall.to_string(),
        r.quality_after.jaw.to_string(),
        r.quality_after.suction.to_string(),
        r.quality_after.overall.to_string(),
        r.gain.jaw.to_string(),
        r.gain.suction.to_string(),
        r.gain.overall.to_string(),
    ];
    let mut row = fields.join(",");
    row.push('\n');
    row
}

/// `v` with a sign and `decimals` decimals; a value that rounds to zero reads `+0.000`, never
/// `-0.000`.
pub fn signed(v: f64, decimals: usize) -> String {
    let text = format!("{v:+.decimals$}");
    if text.starts_with('-') && text[1..].chars().all(|c| c == '0' || c == '.') {
        format!("+{}", &text[1..])
    } else {
        text
    }
}

/// A p-value as the reports print it: three decimals, or `< 0.001`.
pub fn p_text(p: f64) -> String {
    if p < 0.001 {
        "< 0.001".into()
    } else {
        format!("{p:.3}")
    }
}

/// `report.md`: the counts, then per metric the means ± SEM per policy, F(df1, df2) and p, and
/// the regression coefficients against the baseline, like the paper's §VI.
pub fn report_markdown(report: &StudyReport) -> String {
    let c = &report.counts;
    let s = &report.settings;
    let mut md = String::new();
    let _ = writeln!(md, "# Push-policy study (§VI)\n");
    let _ = writeln!(
        md,
        "Seed {}, {} heaps of {} objects, perception {:?}, proximity {:?}, threshold Q*_o ≤ {}, {} consecutive failures, {} oracle seed(s) per measurement.\n",
        s.seed, s.heaps, s.objects, s.perception, s.proximity, s.threshold, s.max_failures, s.oracle_repeats
    );
    if let Some(p) = &report.partial {
        let shards: Vec<String> = p
            .shards
            .iter()
            .map(|i| format!("{i}/{}", p.shard_count))
            .collect();
        let _ = writeln!(
            md,
            "**Partial:** shards {} of {} ({} of the {} heaps); every number below is of these heaps.\n",
            shards.join(", "),
            p.shard_count,
            p.heaps,
            s.heaps
        );
    }
    let _ = writeln!(md, "## Counts\n");
    let _ = writeln!(md, "| | heaps |\n| --- | --- |");
    let rows = [
        ("sampled", c.heaps_sampled),
        ("cleared by grasping", c.cleared),
        ("recorded", c.recorded),
        ("... Q*_o at or below the threshold", c.recorded_low_quality),
        (
            "... consecutive failed grasps",
            c.recorded_consecutive_failures,
        ),
        ("improvable (some policy ΔQ*_o > 0)", c.improvable),
        ("rejected (no policy ΔQ*_o > 0)", c.rejected),
    ];
    for (name, n) in rows {
        let _ = writeln!(md, "| {name} | {n} |");
    }
    let _ = writeln!(
        md,
        "\nGrasps executed by Algorithm 1: {} ({} succeeded); objects lost while dropping: {}.",
        c.grasp_attempts, c.grasp_successes, c.objects_lost_in_drop
    );
    let by: Vec<String> = c
        .recorded_by_objects
        .iter()
        .enumerate()
        .filter(|(_, n)| **n > 0)
        .map(|(k, n)| format!("{n} with {k}"))
        .collect();
    let _ = writeln!(md, "Recorded heaps by objects left: {}.", by.join(", "));
    let q = |d: &Distribution| {
        format!(
            "n = {}, mean {:.3}, min {:.2}, quartiles {:.2} / {:.2} / {:.2}, max {:.2}",
            d.n,
            d.mean,
            d.quantiles[0],
            d.quantiles[1],
            d.quantiles[2],
            d.quantiles[3],
            d.quantiles[4]
        )
    };
    let _ = writeln!(
        md,
        "Q*_o of the dropped heaps: {}.",
        q(&report.initial_quality)
    );
    let _ = writeln!(
        md,
        "Q*_o of the recorded heaps before pushing, with the seed that recorded them: {}.",
        q(&report.recorded_quality)
    );
    let _ = writeln!(
        md,
        "Q*_o of the same heaps with {} independent measurement seed(s), which the gains start \
         from: {}.",
        s.oracle_repeats,
        q(&report.measured_quality)
    );
    let _ = writeln!(
        md,
        "Selection bias (measured minus recording-seed mean Q*_o): {}; re-using the \
         recording seed would have added it to every policy's ΔQ*_o.\n",
        signed(report.selection_bias, 3)
    );
    let _ = writeln!(
        md,
        "| policy | pushes | no push | escaped | sunk | crossed wall | unsettled | ΔQ*_o > 0 |\n| --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    for p in &c.policies {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            p.policy,
            p.pushes,
            p.no_push,
            p.escaped,
            p.sunk,
            p.crossed_wall,
            p.unsettled,
            p.improved
        );
    }
    let _ = writeln!(
        md,
        "\n## Means ± SEM [95 % CI] on the {} improvable heaps\n",
        c.improvable
    );
    means_table(&mut md, &report.policies, &report.metrics);
    let _ = writeln!(
        md,
        "\n## Each policy minus {}, paired by heap\n\nMean difference [95 % CI], paired t-test p; \
         MDD: the smallest true difference these heaps detect with {:.0} % power at α = 0.05 \
         (two-sided).\n",
        report
            .policies
            .first()
            .map_or("the baseline", String::as_str),
        100.0 * DETECTION_POWER
    );
    comparisons_table(&mut md, &report.policies, &report.metrics);
    let _ = writeln!(
        md,
        "\n## By heap size (objects before the push, improvable heaps)\n"
    );
    for g in &report.by_size {
        let _ = writeln!(md, "### {}: {} heaps\n", g.label(), g.heaps);
        means_table(&mut md, &report.policies, &g.metrics);
        let _ = writeln!(md);
        comparisons_table(&mut md, &report.policies, &g.metrics);
        let _ = writeln!(md);
    }
    let _ = writeln!(md, "\n## Repeated-measures ANOVA\n");
    let _ = writeln!(
        md,
        "| metric | F(df1, df2) | p | heaps |\n| --- | --- | --- | --- |"
    );
    for m in &report.metrics {
        match (&m.anova, &m.anova_error) {
            (Some(a), _) => {
                let _ = writeln!(
                    md,
                    "| {} | F({}, {}) = {:.2} | {} | {} |",
                    m.label,
                    a.df_treatment,
                    a.df_error,
                    a.f,
                    p_text(a.p),
                    a.subjects
                );
            }
            (None, e) => {
                let _ = writeln!(
                    md,
                    "| {} | not computed: {} | | |",
                    m.label,
                    e.as_deref().unwrap_or("no result")
                );
            }
        }
    }
    let _ = writeln!(
        md,
        "\n## Robust regression (Huber, heap fixed effects), difference from {}\n",
        report
            .policies
            .first()
            .map_or("the baseline", String::as_str)
    );
    let mut header = String::from("| policy |");
    let mut rule = String::from("| --- |");
    for m in &report.metrics {
        let _ = write!(header, " {} coef (SE), p |", m.label);
        rule.push_str(" --- |");
    }
    let _ = writeln!(md, "{header}\n{rule}");
    for (i, name) in report.policies.iter().enumerate().skip(1) {
        let mut row = format!("| {name} |");
        for m in &report.metrics {
            let cell = m
                .regression
                .as_ref()
                .and_then(|r| r.coefficients.iter().find(|c| c.policy == i))
                .map_or("—".to_string(), |c| {
                    format!("{} ({:.3}), {}", signed(c.estimate, 3), c.se, p_text(c.p))
                });
            let _ = write!(row, " {cell} |");
        }
        let _ = writeln!(md, "{row}");
    }
    for m in &report.metrics {
        if let Some(r) = &m.regression {
            let _ = writeln!(
                md,
                "\n{}: {} observations on {} heaps, scale {:.4}, {} IRLS iterations.",
                m.label, r.observations, r.heaps, r.scale, r.iterations
            );
        }
        for (what, e) in [
            ("summaries", &m.summaries_error),
            ("regression", &m.regression_error),
        ] {
            if let Some(e) = e {
                let _ = writeln!(md, "\n{}: {what} not computed: {e}.", m.label);
            }
        }
    }
    md
}

fn table_head(md: &mut String, metrics: &[MetricReport]) {
    let mut header = String::from("| policy |");
    let mut rule = String::from("| --- |");
    for m in metrics {
        let _ = write!(header, " {} |", m.label);
        rule.push_str(" --- |");
    }
    let _ = writeln!(md, "{header}\n{rule}");
}

/// Per policy and metric: mean ± SEM [95 % CI].
fn means_table(md: &mut String, policies: &[String], metrics: &[MetricReport]) {
    table_head(md, metrics);
    for (i, name) in policies.iter().enumerate() {
        let mut row = format!("| {name} |");
        for m in metrics {
            let cell = m
                .summaries
                .as_ref()
                .and_then(|s| s.iter().find(|s| s.policy == i))
                .map_or("—".to_string(), |s| {
                    let ci = ci95_half_width(s.sem, s.n).map_or(String::new(), |h| {
                        format!(" [{}, {}]", signed(s.mean - h, 3), signed(s.mean + h, 3))
                    });
                    format!("{} ± {:.3}{ci}", signed(s.mean, 3), s.sem)
                });
            let _ = write!(row, " {cell} |");
        }
        let _ = writeln!(md, "{row}");
    }
}

/// Per policy (not the baseline) and metric: paired difference [95 % CI], p, MDD.
fn comparisons_table(md: &mut String, policies: &[String], metrics: &[MetricReport]) {
    table_head(md, metrics);
    for (i, name) in policies.iter().enumerate().skip(1) {
        let mut row = format!("| {name} − baseline |");
        for m in metrics {
            let cell = m
                .comparisons
                .as_ref()
                .and_then(|c| c.iter().find(|c| c.policy == i))
                .map_or("—".to_string(), |c| {
                    format!(
                        "{} [{}, {}], p {}, MDD {:.3}",
                        signed(c.mean_difference, 3),
                        signed(c.ci95[0], 3),
                        signed(c.ci95[1], 3),
                        p_text(c.p),
                        c.minimum_detectable
                    )
                });
            let _ = write!(row, " {cell} |");
        }
        let _ = writeln!(md, "{row}");
    }
}

#[cfg(test)]
mod tests {
    use super::signed;

    #[test]
    fn signed_values_never_read_minus_zero() {
        assert_eq!(signed(-0.0001, 3), "+0.000");
        assert_eq!(signed(-0.0, 3), "+0.000");
        assert_eq!(signed(-0.0006, 3), "-0.001");
        assert_eq!(signed(0.0123, 3), "+0.012");
        assert_eq!(signed(-0.004, 2), "+0.00");
        assert_eq!(signed(-1.5, 1), "-1.5");
    }
}
