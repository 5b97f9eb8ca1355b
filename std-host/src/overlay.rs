//! A top-down PNG of a plan: the bin, each cluster in its own colour with its floor hull and
//! centroid, and each planned push as an arrow labelled by policy. Text uses the embedded
//! `font8x8` bitmap font, so no system font is needed.

use std::path::Path;

use font8x8::UnicodeFonts;
use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};

use crate::plan::PushReport;
use crate::reduce::hull_indices;
use crate::scene_file::BinSpec;

/// Pixels per metre of the picture.
pub const PIXELS_PER_METRE: f32 = 1500.0;
const MARGIN: f32 = 40.0;
const LEGEND: f32 = 250.0;

/// One colour per cluster up to the host's 16 (tab10 then darker variants).
const CLUSTER_COLOURS: [(u8, u8, u8); 16] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (23, 190, 207),
    (188, 189, 34),
    (127, 127, 127),
    (16, 60, 90),
    (128, 64, 7),
    (22, 80, 22),
    (107, 20, 20),
    (74, 52, 95),
    (12, 95, 104),
];

fn policy_colour(name: &str) -> (u8, u8, u8) {
    match name {
        "quasi_random" => (90, 90, 90),
        "boundary_shear" => (200, 0, 0),
        "free_space" => (0, 150, 0),
        "max_clearance" => (0, 0, 220),
        "cluster_diffusion" => (200, 0, 200),
        _ => (0, 0, 0),
    }
}

fn paint((r, g, b): (u8, u8, u8), a: u8) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(r, g, b, a);
    p.anti_alias = true;
    p
}

/// Why the picture could not be made or saved.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OverlayError {
    /// The bin is too large or degenerate to draw.
    #[error("cannot draw a bin of {0:.3} x {1:.3} m")]
    Size(f32, f32),
    /// Encoding or writing the PNG failed.
    #[error("{}: cannot write the PNG: {message}", path.display())]
    Write {
        /// The file.
        path: std::path::PathBuf,
        /// What failed.
        message: String,
    },
}

struct Canvas {
    pixmap: Pixmap,
    bin: BinSpec,
}

impl Canvas {
    fn px(&self, x: f32, y: f32) -> (f32, f32) {
        (
            MARGIN + (x - self.bin.min[0]) * PIXELS_PER_METRE,
            MARGIN + (self.bin.max[1] - y) * PIXELS_PER_METRE,
        )
    }

    fn text(&mut self, s: &str, x: f32, y: f32, colour: (u8, u8, u8), scale: f32) {
        let p = paint(colour, 255);
        for (k, ch) in s.chars().enumerate() {
            let Some(rows) = font8x8::BASIC_FONTS.get(ch) else {
                continue;
            };
            for (r, row) in rows.iter().enumerate() {
                for c in 0..8 {
                    if row & (1 << c) != 0 {
                        let rx = x + (k as f32 * 8.0 + c as f32) * scale;
                        let ry = y + r as f32 * scale;
                        if let Some(rect) = Rect::from_xywh(rx, ry, scale, scale) {
                            self.pixmap.fill_rect(rect, &p, Transform::identity(), None);
                        }
                    }
                }
            }
        }
    }

    fn line(&mut self, a: (f32, f32), b: (f32, f32), colour: (u8, u8, u8), width: f32) {
        let mut pb = PathBuilder::new();
        pb.move_to(a.0, a.1);
        pb.line_to(b.0, b.1);
        if let Some(path) = pb.finish() {
            let stroke = Stroke {
                width,
                ..Stroke::default()
            };
            self.pixmap.stroke_path(
                &path,
                &paint(colour, 255),
                &stroke,
                Transform::identity(),
                None,
            );
        }
    }

    fn arrow(&mut self, a: (f32, f32), b: (f32, f32), colour: (u8, u8, u8)) {
        self.line(a, b, colour, 3.0);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len = (dx * dx + dy * dy).sqrt();
        if len < 1e-3 {
            return;
        }
        let (ux, uy) = (dx / len, dy / len);
        let head = 14.0_f32.min(len * 0.5);
        let mut pb = PathBuilder::new();
        pb.move_to(b.0, b.1);
        pb.line_to(
            b.0 - head * ux + 0.5 * head * uy,
            b.1 - head * uy - 0.5 * head * ux,
        );
        pb.line_to(
            b.0 - head * ux - 0.5 * head * uy,
            b.1 - head * uy + 0.5 * head * ux,
        );
        pb.close();
        if let Some(path) = pb.finish() {
            self.pixmap.fill_path(
                &path,
                &paint(colour, 255),
                FillRule::Winding,
                Transform::identity(),
                None,
            );
        }
    }
}

/// Draws the picture and returns PNG bytes. `clusters` are bin-frame points (metres), in
/// target order; `pushes` as `budge plan` reports them.
#[allow(
    clippy::cast_possible_truncation,
    clippy::cast_sign_loss,
    clippy::cast_precision_loss
)]
pub fn render_overlay(
    bin: &BinSpec,
    clusters: &[Vec<[f32; 3]>],
    pushes: &[PushReport],
) -> Result<Vec<u8>, OverlayError> {
    let (sx, sy) = (bin.max[0] - bin.min[0], bin.max[1] - bin.min[1]);
    let w = sx * PIXELS_PER_METRE + 2.0 * MARGIN + LEGEND;
    let h = sy * PIXELS_PER_METRE + 2.0 * MARGIN;
    if !(w.is_finite() && h.is_finite() && sx > 0.0 && sy > 0.0 && w < 20000.0 && h < 20000.0) {
        return Err(OverlayError::Size(sx, sy));
    }
    let pixmap = Pixmap::new(w as u32, h as u32).ok_or(OverlayError::Size(sx, sy))?;
    let mut cv = Canvas { pixmap, bin: *bin };
    cv.pixmap.fill(Color::from_rgba8(250, 250, 250, 255));
    // Bin interior and walls.
    let (x0, y0) = cv.px(bin.min[0], bin.max[1]);
    if let Some(r) = Rect::from_xywh(x0, y0, sx * PIXELS_PER_METRE, sy * PIXELS_PER_METRE) {
        cv.pixmap
            .fill_rect(r, &paint((235, 232, 225), 255), Transform::identity(), None);
        let path = PathBuilder::from_rect(r);
        let stroke = Stroke {
            width: 6.0,
            ..Stroke::default()
        };
        cv.pixmap.stroke_path(
            &path,
            &paint((110, 110, 110), 255),
            &stroke,
            Transform::identity(),
            None,
        );
    }
    for (i, pts) in clusters.iter().enumerate() {
        let colour = CLUSTER_COLOURS[i % CLUSTER_COLOURS.len()];
        let dot = paint(colour, 150);
        for p in pts {
            let (x, y) = cv.px(p[0], p[1]);
            if let Some(r) = Rect::from_xywh(x - 1.0, y - 1.0, 2.0, 2.0) {
                cv.pixmap.fill_rect(r, &dot, Transform::identity(), None);
            }
        }
        let hull = hull_indices(pts);
        for k in 0..hull.len() {
            let a = pts[hull[k]];
            let b = pts[hull[(k + 1) % hull.len()]];
            let (pa, pb) = (cv.px(a[0], a[1]), cv.px(b[0], b[1]));
            cv.line(pa, pb, colour, 2.0);
        }
        let n = pts.len().max(1) as f32;
        let c = pts
            .iter()
            .fold([0.0f32; 2], |s, p| [s[0] + p[0] / n, s[1] + p[1] / n]);
        let (cx, cy) = cv.px(c[0], c[1]);
        cv.line((cx - 7.0, cy - 7.0), (cx + 7.0, cy + 7.0), (0, 0, 0), 2.5);
        cv.line((cx - 7.0, cy + 7.0), (cx + 7.0, cy - 7.0), (0, 0, 0), 2.5);
        cv.text(&format!("{i}"), cx + 8.0, cy + 4.0, (0, 0, 0), 2.0);
    }
    for (k, push) in pushes.iter().enumerate() {
        let colour = policy_colour(push.policy);
        if let Some((s, e)) = push.push() {
            let (a, b) = (cv.px(s[0], s[1]), cv.px(e[0], e[1]));
            cv.arrow(a, b, colour);
            // Stagger labels so pushes from one start stay readable.
            cv.text(
                push.policy,
                a.0 + 6.0,
                a.1 - 12.0 - 10.0 * (k % 3) as f32,
                colour,
                1.0,
            );
        }
    }
    // Legend.
    let lx = w - LEGEND + 10.0;
    cv.text("budge plan", lx, MARGIN, (0, 0, 0), 2.0);
    for (k, push) in pushes.iter().enumerate() {
        let colour = policy_colour(push.policy);
        let y = MARGIN + 30.0 + 18.0 * k as f32;
        cv.line((lx, y + 4.0), (lx + 18.0, y + 4.0), colour, 3.0);
        let label = match push.target {
            Some(t) if push.error.is_none() => format!("{} -> {t}", push.policy),
            _ => format!("{}: none", push.policy),
        };
        cv.text(&label, lx + 24.0, y, colour, 1.0);
    }
    cv.text(
        &format!("{sx:.2} x {sy:.2} m, +x right, +y up"),
        MARGIN,
        h - 20.0,
        (60, 60, 60),
        1.0,
    );
    cv.pixmap.encode_png().map_err(|e| OverlayError::Write {
        path: "<memory>".into(),
        message: e.to_string(),
    })
}

/// Draws the picture into a PNG file.
pub fn write_overlay(
    path: &Path,
    bin: &BinSpec,
    clusters: &[Vec<[f32; 3]>],
    pushes: &[PushReport],
) -> Result<(), OverlayError> {
    let png = render_overlay(bin, clusters, pushes)?;
    std::fs::write(path, png).map_err(|e| OverlayError::Write {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}
