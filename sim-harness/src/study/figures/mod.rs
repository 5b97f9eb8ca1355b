//! Charts of the study: means and standard errors per policy and metric (paper Fig. 2 and 3).
//!
//! Drawn with plotters into an RGB buffer and encoded with the `png` crate the harness already
//! uses (plotters' own encoder would pull in the `image` crate and a second `png`). Text uses
//! DejaVu Sans embedded in the binary (assets/fonts, Bitstream Vera licence), so a chart looks
//! the same on every machine, with or without system fonts.
//!
//! Layout: the study's two figures here; the bar chart they are drawn as (`chart.rs`, shared
//! with the episodes' figures) and its value axis (`axis.rs`).

mod axis;
mod chart;

use std::path::Path;

pub(crate) use chart::{encode_chart, register_font, FONT, PALETTE};
pub use chart::{write_bar_chart, BarChart};

use super::analysis::{Metric, StudyReport};
use super::stats::Summary;
use crate::SimError;

/// The name a chart shows for policy `index` of `Policy::ALL`: words capitalised, the
/// quasi-random baseline (index 0) marked as such.
pub fn policy_display_name(index: usize, name: &str) -> String {
    let mut words: Vec<String> = name
        .split('_')
        .map(|w| {
            let mut c = w.chars();
            c.next()
                .map_or(String::new(), |f| f.to_uppercase().chain(c).collect())
        })
        .collect();
    for w in words.iter_mut().skip(1) {
        *w = w.to_lowercase();
    }
    let mut out = words.join(" ");
    if out == "Quasi random" {
        out = "Quasi-random".into();
    }
    if index == 0 {
        out.push_str(" (baseline)");
    }
    out
}

/// Writes `fig2.png` (ΔD and ΔQ*_o per policy) and `fig3.png` (ΔQ*_j and ΔQ*_s) into `dir`;
/// a chart whose summaries are missing is skipped and named in the returned list.
pub fn write_figures(report: &StudyReport, dir: &Path) -> Result<Vec<String>, SimError> {
    let display: Vec<String> = report
        .policies
        .iter()
        .enumerate()
        .map(|(i, p)| policy_display_name(i, p))
        .collect();
    let names: Vec<&str> = display.iter().map(String::as_str).collect();
    let n = report.counts.improvable;
    let mut skipped = Vec::new();
    let charts = [
        (
            "fig2.png",
            format!("Separation and overall grasp quality gain, n = {n} heaps"),
            [Metric::SeparationGain, Metric::OverallGain],
        ),
        (
            "fig3.png",
            format!("Parallel-jaw and suction grasp quality gain, n = {n} heaps"),
            [Metric::JawGain, Metric::SuctionGain],
        ),
    ];
    for (file, title, metrics) in charts {
        let found: Option<Vec<Vec<Summary>>> = metrics
            .iter()
            .map(|m| {
                report
                    .metrics
                    .iter()
                    .find(|r| r.metric == *m)
                    .and_then(|r| r.summaries.clone())
            })
            .collect();
        let Some(summaries) = found else {
            skipped.push(file.to_string());
            continue;
        };
        let labels: Vec<&str> = metrics.iter().map(|m| m.label()).collect();
        let chart = BarChart {
            title: &title,
            metrics: &labels,
            policies: &names,
            summaries: &summaries,
            y_label: "gain (mean ± SEM over improvable heaps)",
        };
        write_bar_chart(&chart, &dir.join(file), 1000, 600)?;
    }
    Ok(skipped)
}

#[cfg(test)]
mod tests {
    use super::axis::tick_text;
    use super::*;

    #[test]
    fn ticks_never_read_minus_zero_and_names_mark_the_baseline() {
        assert_eq!(tick_text(-0.0001, 2), "0.00");
        assert_eq!(tick_text(-0.0, 1), "0.0");
        assert_eq!(tick_text(-0.05, 2), "-0.05");
        assert_eq!(tick_text(0.1, 1), "0.1");
        let names: Vec<String> = budge::Policy::ALL
            .iter()
            .enumerate()
            .map(|(i, p)| policy_display_name(i, p.name()))
            .collect();
        assert_eq!(names[0], "Quasi-random (baseline)");
        assert_eq!(names[1], "Boundary shear");
        assert!(names[1..]
            .iter()
            .all(|n| !n.contains("baseline") && !n.contains('_')));
    }
}
