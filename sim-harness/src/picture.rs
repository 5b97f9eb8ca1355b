//! Pictures of heaps (tiny-skia PNG): a top-down view above a side view (looking along +y),
//! each object's convex pieces filled in its colour in depth order, the bin's walls, and a push
//! drawn as a blue arrow from start (tail) to end (head), as in the paper's Fig. 4 and 5.

use std::path::Path;

use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};

use crate::error::SimError;
use crate::heap::build_shapes;
use crate::objects::{Library, ObjectShape};
use crate::state::HeapState;
use crate::truth::to_bin;

/// A push to draw, bin frame, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arrow {
    /// Tail.
    pub start: [f32; 3],
    /// Head.
    pub end: [f32; 3],
}

/// Pixels per metre.
const SCALE: f32 = 900.0;
/// Margin around each view, pixels.
const MARGIN: f32 = 16.0;
/// Height above the floor the side view shows, metres.
const SIDE_TOP: f32 = 0.22;
/// Text row height, pixels.
const LABEL_H: f32 = 20.0;

const PALETTE: [(u8, u8, u8); 10] = [
    (230, 76, 60),
    (46, 160, 67),
    (241, 196, 15),
    (155, 89, 182),
    (230, 126, 34),
    (26, 188, 156),
    (236, 112, 160),
    (127, 140, 141),
    (192, 57, 43),
    (142, 68, 173),
];

fn colour(id: u32) -> Color {
    let (r, g, b) = PALETTE[id as usize % PALETTE.len()];
    Color::from_rgba8(r, g, b, 255)
}

/// Convex hull of 2D points, counter-clockwise (Andrew's monotone chain). Hand-written: the
/// drawing needs only the projected outline, and parry3d has no 2D hull.
fn hull_2d(mut pts: Vec<[f32; 2]>) -> Vec<[f32; 2]> {
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: [f32; 2], a: [f32; 2], b: [f32; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut lower: Vec<[f32; 2]> = Vec::new();
    for p in &pts {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], *p) <= 0.0 {
            lower.pop();
        }
        lower.push(*p);
    }
    let mut upper: Vec<[f32; 2]> = Vec::new();
    for p in pts.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], *p) <= 0.0 {
            upper.pop();
        }
        upper.push(*p);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// Where a view of the bin sits in the picture.
#[derive(Clone, Copy, Debug)]
struct Panel {
    /// Pixel position of the panel's top-left corner.
    x0: f32,
    y0: f32,
}

fn panel_size(state: &HeapState) -> (f32, f32) {
    let b = &state.bin;
    let w = (b.max[0] - b.min[0] + 2.0 * b.wall_thickness) * SCALE + 2.0 * MARGIN;
    let h_top = (b.max[1] - b.min[1] + 2.0 * b.wall_thickness) * SCALE;
    let h_side = SIDE_TOP * SCALE;
    (w, LABEL_H + h_top + h_side + 3.0 * MARGIN)
}

struct Canvas {
    pix: Pixmap,
}

impl Canvas {
    fn new(w: f32, h: f32) -> Result<Self, SimError> {
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let mut pix = Pixmap::new(w.ceil() as u32, h.ceil() as u32)
            .ok_or_else(|| SimError::InvalidParameter(format!("picture of {w} x {h} pixels")))?;
        pix.fill(Color::WHITE);
        Ok(Self { pix })
    }

    fn polygon(&mut self, pts: &[[f32; 2]], fill: Color, outline: Option<Color>) {
        let mut pb = PathBuilder::new();
        let Some(first) = pts.first() else { return };
        pb.move_to(first[0], first[1]);
        for p in &pts[1..] {
            pb.line_to(p[0], p[1]);
        }
        pb.close();
        let Some(path) = pb.finish() else { return };
        let mut paint = Paint::default();
        paint.set_color(fill);
        paint.anti_alias = true;
        self.pix.fill_path(
            &path,
            &paint,
            FillRule::Winding,
            Transform::identity(),
            None,
        );
        if let Some(c) = outline {
            paint.set_color(c);
            let stroke = Stroke {
                width: 1.0,
                ..Stroke::default()
            };
            self.pix
                .stroke_path(&path, &paint, &stroke, Transform::identity(), None);
        }
    }

    fn line(&mut self, a: [f32; 2], b: [f32; 2], c: Color, width: f32) {
        let mut pb = PathBuilder::new();
        pb.move_to(a[0], a[1]);
        pb.line_to(b[0], b[1]);
        let Some(path) = pb.finish() else { return };
        let mut paint = Paint::default();
        paint.set_color(c);
        paint.anti_alias = true;
        let stroke = Stroke {
            width,
            ..Stroke::default()
        };
        self.pix
            .stroke_path(&path, &paint, &stroke, Transform::identity(), None);
    }

    fn rect(&mut self, x: f32, y: f32, w: f32, h: f32, c: Color) {
        if let Some(r) = Rect::from_xywh(x, y, w, h) {
            let mut paint = Paint::default();
            paint.set_color(c);
            self.pix.fill_rect(r, &paint, Transform::identity(), None);
        }
    }

    /// 8x8 bitmap text, scaled by 2.
    fn text(&mut self, x: f32, y: f32, s: &str) {
        use font8x8::UnicodeFonts;
        let mut cx = x;
        for ch in s.chars() {
            if let Some(glyph) = font8x8::BASIC_FONTS.get(ch) {
                for (row, bits) in glyph.iter().enumerate() {
                    for col in 0..8 {
                        if bits & (1 << col) != 0 {
                            self.rect(
                                cx + 2.0 * col as f32,
                                y + 2.0 * row as f32,
                                2.0,
                                2.0,
                                Color::BLACK,
                            );
                        }
                    }
                }
            }
            cx += 16.0;
        }
    }

    fn save(&self, path: &Path) -> Result<(), SimError> {
        self.pix.save_png(path).map_err(|e| SimError::Io {
            path: path.to_path_buf(),
            source: std::io::Error::other(e.to_string()),
        })
    }
}

/// Draws one state (label, top view, side view) with its panel's corner at `panel`.
fn draw_state(
    canvas: &mut Canvas,
    panel: Panel,
    state: &HeapState,
    shapes: &[ObjectShape],
    arrow: Option<Arrow>,
    label: &str,
) {
    let b = state.bin;
    let t = b.wall_thickness;
    let x_left = panel.x0 + MARGIN;
    let top_y0 = panel.y0 + LABEL_H + MARGIN;
    let top_h = (b.max[1] - b.min[1] + 2.0 * t) * SCALE;
    // Top view: bin x to the right, bin y up.
    let top = |p: [f32; 3]| {
        [
            x_left + (p[0] - b.min[0] + t) * SCALE,
            top_y0 + top_h - (p[1] - b.min[1] + t) * SCALE,
        ]
    };
    let side_y0 = top_y0 + top_h + MARGIN;
    let side_h = SIDE_TOP * SCALE;
    // Side view from -y: bin x to the right, z up.
    let side = |p: [f32; 3]| {
        [
            x_left + (p[0] - b.min[0] + t) * SCALE,
            side_y0 + side_h - p[2] * SCALE,
        ]
    };
    canvas.text(panel.x0 + MARGIN, panel.y0 + 2.0, label);

    let wall = Color::from_rgba8(90, 90, 90, 255);
    let floor = Color::from_rgba8(235, 235, 235, 255);
    let corners = |lo: [f32; 2], hi: [f32; 2]| {
        [
            top([lo[0], lo[1], 0.0]),
            top([hi[0], lo[1], 0.0]),
            top([hi[0], hi[1], 0.0]),
            top([lo[0], hi[1], 0.0]),
        ]
    };
    canvas.polygon(
        &corners([b.min[0] - t, b.min[1] - t], [b.max[0] + t, b.max[1] + t]),
        wall,
        None,
    );
    canvas.polygon(&corners(b.min, b.max), floor, None);
    // Side view: floor line and the two walls seen edge-on.
    let f = side([b.min[0] - t, 0.0, 0.0]);
    canvas.rect(
        f[0],
        f[1],
        (b.max[0] - b.min[0] + 2.0 * t) * SCALE,
        2.0,
        wall,
    );
    for x in [b.min[0] - t, b.max[0]] {
        let a = side([x, 0.0, b.wall_height]);
        canvas.rect(a[0], a[1], t * SCALE, b.wall_height * SCALE, wall);
    }

    // Pieces in bin frame with their colours.
    let mut pieces: Vec<(u32, Vec<[f32; 3]>)> = Vec::new();
    for (o, s) in state.objects.iter().zip(shapes) {
        for piece in &s.pieces {
            pieces.push((o.id, piece.iter().map(|p| to_bin(o, *p)).collect()));
        }
    }
    let outline = Color::from_rgba8(40, 40, 40, 255);
    // Top view: lowest pieces first so higher ones cover them.
    let key = |v: &[[f32; 3]], k: usize| v.iter().map(|p| p[k]).fold(f32::NEG_INFINITY, f32::max);
    pieces.sort_by(|a, b| key(&a.1, 2).total_cmp(&key(&b.1, 2)));
    for (id, v) in &pieces {
        let hull = hull_2d(v.iter().map(|p| top(*p)).collect());
        canvas.polygon(&hull, colour(*id), Some(outline));
    }
    // Side view from -y: farthest (largest y) first.
    let near = |v: &[[f32; 3]]| v.iter().map(|p| p[1]).fold(f32::INFINITY, f32::min);
    pieces.sort_by(|a, b| near(&b.1).total_cmp(&near(&a.1)));
    for (id, v) in &pieces {
        let hull = hull_2d(v.iter().map(|p| side(*p)).collect());
        canvas.polygon(&hull, colour(*id), Some(outline));
    }

    if let Some(a) = arrow {
        let blue = Color::from_rgba8(20, 90, 230, 255);
        for view in [&top as &dyn Fn([f32; 3]) -> [f32; 2], &side] {
            let (p, q) = (view(a.start), view(a.end));
            canvas.line(p, q, blue, 3.0);
            let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
            let n = (dx * dx + dy * dy).sqrt();
            if n > 1.0 {
                let (ux, uy) = (dx / n, dy / n);
                let l = 12.0;
                let head = [
                    q,
                    [q[0] - l * ux + 0.5 * l * uy, q[1] - l * uy - 0.5 * l * ux],
                    [q[0] - l * ux - 0.5 * l * uy, q[1] - l * uy + 0.5 * l * ux],
                ];
                canvas.polygon(&head, blue, None);
            }
            canvas.rect(p[0] - 3.0, p[1] - 3.0, 6.0, 6.0, blue);
        }
    }
}

/// Draws one state, with an optional push arrow, to a PNG.
pub fn render_state(
    lib: &Library,
    state: &HeapState,
    arrow: Option<Arrow>,
    out: &Path,
) -> Result<(), SimError> {
    let shapes = build_shapes(lib, state)?;
    let (w, h) = panel_size(state);
    let mut c = Canvas::new(w, h)?;
    let label = format!("{} objects", state.objects.len());
    draw_state(
        &mut c,
        Panel { x0: 0.0, y0: 0.0 },
        state,
        &shapes,
        arrow,
        &label,
    );
    c.save(out)
}

/// Draws a before/after pair side by side (the arrow on the "before" state) to a PNG.
pub fn render_pair(
    lib: &Library,
    before: &HeapState,
    arrow: Option<Arrow>,
    after: &HeapState,
    out: &Path,
) -> Result<(), SimError> {
    let (w, h) = panel_size(before);
    let mut c = Canvas::new(2.0 * w, h)?;
    let s0 = build_shapes(lib, before)?;
    let s1 = build_shapes(lib, after)?;
    draw_state(
        &mut c,
        Panel { x0: 0.0, y0: 0.0 },
        before,
        &s0,
        arrow,
        "before",
    );
    draw_state(&mut c, Panel { x0: w, y0: 0.0 }, after, &s1, None, "after");
    c.save(out)
}

/// A Fig. 4-like grid: one column per policy, the initial state with its push above the state
/// after it. A policy without a push (`None`) shows the initial state and "no push".
pub fn render_policy_grid(
    lib: &Library,
    initial: &HeapState,
    runs: &[(String, Option<crate::cli::PushFile>, Option<HeapState>)],
    out: &Path,
) -> Result<(), SimError> {
    let (w, h) = panel_size(initial);
    let cols = runs.len().max(1) as f32;
    let mut c = Canvas::new(cols * w, 2.0 * h)?;
    let s0 = build_shapes(lib, initial)?;
    for (k, (name, push, after)) in runs.iter().enumerate() {
        let x0 = k as f32 * w;
        let arrow = push.as_ref().map(|p| Arrow {
            start: p.start,
            end: p.end,
        });
        draw_state(&mut c, Panel { x0, y0: 0.0 }, initial, &s0, arrow, name);
        match after {
            Some(a) => {
                let s1 = build_shapes(lib, a)?;
                draw_state(&mut c, Panel { x0, y0: h }, a, &s1, None, "after");
            }
            None => draw_state(&mut c, Panel { x0, y0: h }, initial, &s0, None, "no push"),
        }
    }
    c.save(out)
}
