//! The value axis: its range over bars and error bars, and tick labels that print exactly.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::study::stats::Summary;

/// Value-axis range covering every bar, every error bar and zero, with a margin.
pub(super) fn y_range(summaries: &[Vec<Summary>]) -> (f64, f64) {
    let (mut lo, mut hi) = (0.0_f64, 0.0_f64);
    for s in summaries.iter().flatten() {
        lo = lo.min(s.mean - s.sem);
        hi = hi.max(s.mean + s.sem);
    }
    if hi - lo <= f64::EPSILON {
        hi = lo + 1.0;
    }
    let pad = 0.08 * (hi - lo);
    (if lo < 0.0 { lo - pad } else { lo }, hi + pad)
}

/// Decimals that print every value-axis tick exactly: plotters places `count` ticks on
/// [lo, hi] at multiples of 1, 2 or 5 × 10^k, and its default format mixes "0.0" with "0.05".
pub(super) fn tick_decimals(lo: f64, hi: f64, count: usize) -> usize {
    let coord: RangedCoordf64 = (lo..hi).into();
    let points = coord.key_points(count);
    let step = points
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    if !step.is_finite() || step <= 0.0 {
        return 2;
    }
    (0..=6)
        .find(|&d| {
            let unit = 10_f64.powi(d);
            points
                .iter()
                .all(|p| ((p * unit).round() - p * unit).abs() <= 1e-6 * step * unit)
        })
        .unwrap_or(6) as usize
}

/// A value-axis tick with `decimals` decimals; a value that rounds to zero prints as zero, never
/// as "-0.00".
pub(super) fn tick_text(v: f64, decimals: usize) -> String {
    let t = format!("{v:.decimals$}");
    match t.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => t,
    }
}
