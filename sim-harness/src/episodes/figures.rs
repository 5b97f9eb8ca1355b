//! The two charts of an episodes run: cumulative picks against actions per arm (mean with a
//! 95 % band), and picks per hour per arm with 95 % intervals. Both reuse the study's
//! plotting: its bar chart, embedded font and palette ([`crate::study::figures`]).

use std::path::Path;

use plotters::backend::{BitMapBackend, RGBPixel};
use plotters::prelude::*;

use super::analysis::EpisodesReport;
use crate::study::figures::{
    encode_chart, register_font, write_bar_chart, BarChart, FONT, PALETTE,
};
use crate::study::stats::Summary;
use crate::SimError;

/// File name of the cumulative-picks chart.
pub const CUMULATIVE_FIGURE: &str = "cumulative-picks.png";
/// File name of the picks-per-hour chart.
pub const RATE_FIGURE: &str = "picks-per-hour.png";

const WIDTH: u32 = 1000;
const HEIGHT: u32 = 700;

/// Writes both charts into `dir`.
pub fn write_figures(report: &EpisodesReport, dir: &Path) -> Result<(), SimError> {
    let names: Vec<&str> = report.arms.iter().map(|a| a.arm.as_str()).collect();
    // The bar chart draws ± its `sem` field; here that is the 95 % interval's half-width.
    let rates: Vec<Summary> = report
        .arms
        .iter()
        .enumerate()
        .map(|(i, a)| Summary {
            policy: i,
            n: a.picks_per_hour.n,
            mean: a.picks_per_hour.mean,
            sem: a
                .picks_per_hour
                .high
                .map_or(0.0, |h| h - a.picks_per_hour.mean),
        })
        .collect();
    write_bar_chart(
        &BarChart {
            title: "Picks per hour per arm (mean, 95 % CI)",
            metrics: &["picks per hour"],
            policies: &names,
            summaries: &[rates],
            y_label: "picks per hour (error bars: 95 % CI)",
        },
        &dir.join(RATE_FIGURE),
        WIDTH,
        HEIGHT,
    )?;
    write_cumulative(report, &dir.join(CUMULATIVE_FIGURE))
}

type DrawResult = Result<(), Box<dyn core::error::Error>>;

fn draw_cumulative(report: &EpisodesReport, pixels: &mut [u8]) -> DrawResult {
    let backend = BitMapBackend::<RGBPixel>::with_buffer_and_format(pixels, (WIDTH, HEIGHT))?;
    let root = backend.into_drawing_area();
    root.fill(&WHITE)?;
    let longest = report
        .arms
        .iter()
        .map(|a| a.cumulative_picks.len())
        .max()
        .unwrap_or(1)
        .max(2);
    let top = report
        .arms
        .iter()
        .flat_map(|a| a.cumulative_picks.iter().map(|c| c.high.unwrap_or(c.mean)))
        .fold(1.0_f64, f64::max);
    #[allow(clippy::cast_precision_loss)] // action counts are small
    let x_max = (longest - 1) as f64;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Cumulative picks against actions (mean, 95 % band)",
            (FONT, 26).into_font(),
        )
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..x_max, 0.0..top * 1.05)?;
    chart
        .configure_mesh()
        .x_desc("actions")
        .y_desc("objects picked")
        .label_style((FONT, 16).into_font())
        .draw()?;
    for (i, a) in report.arms.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        #[allow(clippy::cast_precision_loss)]
        let pts = |f: &dyn Fn(&super::analysis::Interval) -> f64| -> Vec<(f64, f64)> {
            a.cumulative_picks
                .iter()
                .enumerate()
                .map(|(k, c)| (k as f64, f(c)))
                .collect()
        };
        let mut band = pts(&|c| c.high.unwrap_or(c.mean));
        let mut low = pts(&|c| c.low.unwrap_or(c.mean));
        low.reverse();
        band.extend(low);
        chart.draw_series(core::iter::once(Polygon::new(band, colour.mix(0.2))))?;
        chart
            .draw_series(core::iter::once(PathElement::new(
                pts(&|c| c.mean),
                colour.stroke_width(3),
            )))?
            .label(a.arm.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(3)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font((FONT, 16).into_font())
        .draw()?;
    root.present()?;
    Ok(())
}

fn write_cumulative(report: &EpisodesReport, path: &Path) -> Result<(), SimError> {
    register_font()?;
    let mut pixels = vec![255_u8; WIDTH as usize * HEIGHT as usize * 3];
    draw_cumulative(report, &mut pixels)
        .map_err(|e| SimError::Internal(format!("drawing chart {}: {e}", path.display())))?;
    let encoded = encode_chart(&pixels, WIDTH, HEIGHT, path)?;
    crate::journal::publish(path, &encoded)
}
