//! A grouped bar chart with error bars, drawn with plotters into an RGB buffer and encoded
//! as PNG; the study's and the episodes' figures are both of this kind.

use std::path::Path;
use std::sync::OnceLock;

use plotters::backend::{BitMapBackend, RGBPixel};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::{tick_decimals, tick_text, y_range};
use crate::study::stats::Summary;
use crate::SimError;

/// One chart: groups of bars (one group per metric, one bar per policy) with SEM error bars.
#[derive(Clone, Copy, Debug)]
pub struct BarChart<'a> {
    /// Title above the chart.
    pub title: &'a str,
    /// Metric names, one bar group each, left to right.
    pub metrics: &'a [&'a str],
    /// Policy names, one bar (and legend entry) each, in policy-index order.
    pub policies: &'a [&'a str],
    /// Per metric, per policy: the bar height (mean) and error bar (± SEM).
    pub summaries: &'a [Vec<Summary>],
    /// Label of the value axis.
    pub y_label: &'a str,
}

/// Smallest and largest accepted chart side, in pixels.
const MIN_SIDE: u32 = 200;
const MAX_SIDE: u32 = 8192;
/// Most ticks on the value axis.
const Y_TICKS: usize = 8;
/// Name under which the embedded font is registered: plotters' default sans-serif family.
pub(crate) const FONT: &str = "sans-serif";
static DEJAVU_SANS: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// Tableau 10: distinguishable, and readable in greyscale print order.
pub(crate) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

pub(crate) fn register_font() -> Result<(), SimError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, DEJAVU_SANS).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(SimError::Internal(
            "the embedded DejaVu Sans font did not parse".into(),
        ))
    }
}

fn check(chart: &BarChart<'_>, width: u32, height: u32) -> Result<(), SimError> {
    let bad = |m: String| Err(SimError::InvalidParameter(m));
    if !(MIN_SIDE..=MAX_SIDE).contains(&width) || !(MIN_SIDE..=MAX_SIDE).contains(&height) {
        return bad(format!(
            "chart of {width} x {height} pixels (each side {MIN_SIDE}..={MAX_SIDE})"
        ));
    }
    if chart.metrics.is_empty() || chart.policies.is_empty() {
        return bad("a bar chart needs at least one metric and one policy".into());
    }
    if chart.summaries.len() != chart.metrics.len() {
        return bad(format!(
            "{} summary rows for {} metrics",
            chart.summaries.len(),
            chart.metrics.len()
        ));
    }
    for (metric, row) in chart.metrics.iter().zip(chart.summaries) {
        if row.len() != chart.policies.len() {
            return bad(format!(
                "metric {metric:?} has {} summaries for {} policies",
                row.len(),
                chart.policies.len()
            ));
        }
        for (j, s) in row.iter().enumerate() {
            if s.policy != j {
                return bad(format!(
                    "metric {metric:?}: summary {j} is of policy {}",
                    s.policy
                ));
            }
            if !s.mean.is_finite() || !s.sem.is_finite() || s.sem < 0.0 {
                return bad(format!(
                    "metric {metric:?}, policy {j}: mean {} ± {} is not a finite mean with a non-negative SEM",
                    s.mean, s.sem
                ));
            }
        }
    }
    Ok(())
}

/// Greedy word wrap to lines no wider than `max_px` (a single long word stays on its line).
fn wrap(
    area: &DrawingArea<BitMapBackend<'_, RGBPixel>, Shift>,
    text: &str,
    font: &TextStyle<'_>,
    max_px: u32,
) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        let candidate = if line.is_empty() {
            word.to_string()
        } else {
            format!("{line} {word}")
        };
        let fits = area
            .estimate_text_size(&candidate, font)
            .map(|(w, _)| w <= max_px)
            .unwrap_or(true);
        if fits || line.is_empty() {
            line = candidate;
        } else {
            lines.push(core::mem::replace(&mut line, word.to_string()));
        }
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// Draws the chart to a PNG file (width x height pixels, RGB). Bars are means, error bars ±
/// SEM, a black line marks zero, and the legend above the chart names the policies.
pub fn write_bar_chart(
    chart: &BarChart<'_>,
    path: &Path,
    width: u32,
    height: u32,
) -> Result<(), SimError> {
    check(chart, width, height)?;
    register_font()?;
    let mut pixels = vec![255_u8; width as usize * height as usize * 3];
    draw(chart, &mut pixels, width, height)
        .map_err(|e| SimError::Internal(format!("drawing chart {}: {e}", path.display())))?;
    let encoded = encode_chart(&pixels, width, height, path)?;
    std::fs::write(path, encoded).map_err(|source| SimError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// A drawn chart's RGB pixels (width x height) as PNG bytes; errors name the chart's file.
pub(crate) fn encode_chart(
    pixels: &[u8],
    width: u32,
    height: u32,
    path: &Path,
) -> Result<Vec<u8>, SimError> {
    let mut encoded = Vec::new();
    let mut encoder = png::Encoder::new(&mut encoded, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder
        .write_header()
        .and_then(|mut w| w.write_image_data(pixels))
        .map_err(|e| SimError::Internal(format!("encoding chart {}: {e}", path.display())))?;
    Ok(encoded)
}

type DrawResult = Result<(), Box<dyn core::error::Error>>;

fn draw(chart: &BarChart<'_>, pixels: &mut [u8], width: u32, height: u32) -> DrawResult {
    let backend = BitMapBackend::<RGBPixel>::with_buffer_and_format(pixels, (width, height))?;
    let root = backend.into_drawing_area();
    root.fill(&WHITE)?;

    // Type sizes follow the smaller side so small and large charts both read well.
    let base = (f64::from(width.min(height)) / 34.0).clamp(11.0, 30.0);
    let text = TextStyle::from((FONT, base).into_font()).color(&BLACK);
    let title_style = TextStyle::from((FONT, base * 1.35).into_font()).color(&BLACK);
    let pad = (base * 0.6) as i32;
    let line_h = (base * 1.25).ceil() as i32;

    let (title_w, title_h) = root.estimate_text_size(chart.title, &title_style)?;
    root.draw(&Text::new(
        chart.title.to_string(),
        ((width as i32 - title_w as i32) / 2, pad),
        title_style.clone(),
    ))?;
    let mut top = pad + title_h as i32 + pad;

    // Legend: swatch + name entries in rows across the width.
    let swatch = (base * 0.9) as i32;
    let gap = (base * 1.2) as i32;
    // Rows of (policy, x offset in the row), each row centred.
    let mut rows: Vec<(Vec<(usize, i32)>, i32)> = vec![(Vec::new(), 0)];
    for (j, name) in chart.policies.iter().enumerate() {
        let (w, _) = root.estimate_text_size(name, &text)?;
        let entry_w = swatch + pad + w as i32;
        let full = rows
            .last()
            .is_some_and(|(row, x)| !row.is_empty() && x + entry_w > width as i32 - pad * 4);
        if full {
            rows.push((Vec::new(), 0));
        }
        if let Some((row, x)) = rows.last_mut() {
            row.push((j, *x));
            *x += entry_w + gap;
        }
    }
    let mut entries = vec![(0, 0); chart.policies.len()];
    for (r, (row, row_w)) in rows.iter().enumerate() {
        let left = (width as i32 - (row_w - gap)) / 2;
        for &(j, x) in row {
            entries[j] = (left + x, top + r as i32 * line_h);
        }
    }
    let legend_rows = rows.len() as i32;
    for (j, (name, &(ex, ey))) in chart.policies.iter().zip(&entries).enumerate() {
        let color = PALETTE[j % PALETTE.len()];
        let sy = ey + (line_h - swatch) / 2;
        root.draw(&Rectangle::new(
            [(ex, sy), (ex + swatch, sy + swatch)],
            color.filled(),
        ))?;
        root.draw(&Text::new(
            name.to_string(),
            (ex + swatch + pad, ey + line_h / 2),
            text.pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
    }
    top += legend_rows * line_h + pad;

    // Metric labels under the groups, wrapped to the group width.
    let groups = chart.metrics.len();
    let y_area = (base * 5.5) as i32;
    let plot_w_guess = (width as i32 - y_area - 3 * pad).max(1) as u32;
    let group_px = plot_w_guess / groups as u32;
    let labels: Vec<Vec<String>> = chart
        .metrics
        .iter()
        .map(|m| wrap(&root, m, &text, group_px.saturating_sub(pad as u32)))
        .collect();
    let label_lines = labels.iter().map(Vec::len).max().unwrap_or(1) as i32;

    let (_, body) = root.split_vertically(top);
    let (lo, hi) = y_range(chart.summaries);
    let decimals = tick_decimals(lo, hi, Y_TICKS);
    let mut plot = ChartBuilder::on(&body)
        .margin_left(pad)
        .margin_right(pad * 2)
        .margin_bottom(pad)
        .x_label_area_size(label_lines * line_h + pad)
        .y_label_area_size(y_area)
        .build_cartesian_2d(0.0..groups as f64, lo..hi)?;
    plot.configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_labels(Y_TICKS)
        .y_label_formatter(&|v| tick_text(*v, decimals))
        .y_desc(chart.y_label)
        .label_style(text.clone())
        .axis_desc_style(text.clone())
        .light_line_style(TRANSPARENT)
        .bold_line_style(RGBColor(225, 225, 225))
        .draw()?;

    let k = chart.policies.len() as f64;
    let bar_w = 0.8 / k;
    for (j, _) in chart.policies.iter().enumerate() {
        let color = PALETTE[j % PALETTE.len()];
        plot.draw_series(chart.summaries.iter().enumerate().map(|(i, row)| {
            let x0 = i as f64 + 0.1 + j as f64 * bar_w;
            Rectangle::new([(x0, 0.0), (x0 + bar_w, row[j].mean)], color.filled())
        }))?;
    }
    // Error bars (± SEM) over the bars, then the zero line over everything.
    let (x_px, _) = plot.plotting_area().get_pixel_range();
    let cap = bar_w * 0.25;
    let whisker = BLACK.stroke_width(((base / 12.0).round() as u32).max(1));
    for (i, row) in chart.summaries.iter().enumerate() {
        for (j, s) in row.iter().enumerate() {
            if s.sem <= 0.0 {
                continue;
            }
            let xc = i as f64 + 0.1 + (j as f64 + 0.5) * bar_w;
            let (a, b) = (s.mean - s.sem, s.mean + s.sem);
            for seg in [
                [(xc, a), (xc, b)],
                [(xc - cap, a), (xc + cap, a)],
                [(xc - cap, b), (xc + cap, b)],
            ] {
                plot.draw_series(core::iter::once(PathElement::new(seg.to_vec(), whisker)))?;
            }
        }
    }
    plot.draw_series(core::iter::once(PathElement::new(
        vec![(0.0, 0.0), (groups as f64, 0.0)],
        BLACK.stroke_width(1),
    )))?;

    // Labels on the root, at the pixel centres of the groups.
    let (_, plot_bottom) = plot.backend_coord(&(0.0, lo));
    for (i, lines) in labels.iter().enumerate() {
        let (cx, _) = plot.backend_coord(&(i as f64 + 0.5, lo));
        let cx = cx.clamp(x_px.start, x_px.end);
        for (l, line) in lines.iter().enumerate() {
            root.draw(&Text::new(
                line.clone(),
                (cx, plot_bottom + pad / 2 + l as i32 * line_h),
                text.pos(Pos::new(HPos::Center, VPos::Top)),
            ))?;
        }
    }
    root.present()?;
    Ok(())
}
