//! Pictures of heaps (tiny-skia PNG): a top-down view above a side view (looking along +y),
//! each object's convex pieces filled in its colour in depth order, the bin's walls, and a push
//! drawn as a blue arrow from start (tail) to end (head), as in the paper's Fig. 4 and 5, and
//! optionally the grasp oracle's best grasps ([`GraspMarks`]).

use std::path::Path;

use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};

use crate::error::SimError;
use crate::grasp::{jaw_contacts, Grasp, GraspConfig, GraspError, GraspScene, SceneQuality};
use crate::heap::build_shapes;
use crate::objects::{Library, ObjectShape};
use crate::state::{BinSpec, HeapState};
use crate::truth::to_bin;

/// A push to draw, bin frame, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arrow {
    /// Tail.
    pub start: [f32; 3],
    /// Head.
    pub end: [f32; 3],
}

/// Colour of parallel-jaw grasps (the jaw axis between the two contacts), RGB.
pub const JAW_COLOUR: (u8, u8, u8) = (255, 0, 255);
/// Colour of suction grasps (a circle of the cup radius at the target), RGB.
pub const SUCTION_COLOUR: (u8, u8, u8) = (0, 200, 255);

/// A parallel-jaw grasp to draw, bin frame, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JawMark {
    /// Object grasped.
    pub object_id: u32,
    /// Where the two jaws touch the object (the open jaw ends, `opening` apart along the
    /// axis, when the closing jaws miss it).
    pub contacts: [[f32; 3]; 2],
    /// Robust quality in [0, 1].
    pub quality: f64,
}

/// A suction grasp to draw, bin frame, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CupMark {
    /// Object grasped.
    pub object_id: u32,
    /// Where the cup axis meets the surface.
    pub target: [f32; 3],
    /// Unit approach, pointing into the object.
    pub approach: [f32; 3],
    /// Cup rim radius.
    pub radius: f32,
    /// Robust quality in [0, 1].
    pub quality: f64,
}

/// The grasp oracle's results drawn over a state: each object's best grasps thin, the heap's
/// best jaw (Q*_j) and suction (Q*_s) grasps thick, and a legend with their qualities.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GraspMarks {
    /// The heap's best parallel-jaw grasp.
    pub best_jaw: Option<JawMark>,
    /// The heap's best suction grasp.
    pub best_suction: Option<CupMark>,
    /// Every object's best parallel-jaw grasp, scene order.
    pub object_jaws: Vec<JawMark>,
    /// Every object's best suction grasp, scene order.
    pub object_cups: Vec<CupMark>,
}

impl GraspMarks {
    /// The marks of `quality`, an [`crate::grasp::evaluate`] result on `scene` with `cfg`.
    pub fn new(
        scene: &GraspScene,
        quality: &SceneQuality,
        cfg: &GraspConfig,
    ) -> Result<Self, GraspError> {
        let index_of = |id: u32| (0..scene.len()).find(|&i| scene.id(i) == Some(id));
        let mark = |id: u32, g: &crate::grasp::ScoredGrasp| -> Result<Mark, GraspError> {
            let index = index_of(id).ok_or(GraspError::BadObject {
                id,
                what: "the quality names an object the scene does not have",
            })?;
            Ok(match g.grasp {
                Grasp::ParallelJaw(j) => {
                    let contacts = jaw_contacts(scene, index, &j, cfg)?.unwrap_or_else(|| {
                        let h = 0.5 * cfg.jaw.max_opening;
                        let end =
                            |s: f32| core::array::from_fn(|k| j.centre[k] + s * h * j.axis[k]);
                        [end(-1.0), end(1.0)]
                    });
                    Mark::Jaw(JawMark {
                        object_id: id,
                        contacts,
                        quality: g.quality,
                    })
                }
                Grasp::Suction(c) => Mark::Cup(CupMark {
                    object_id: id,
                    target: c.target,
                    approach: c.approach,
                    radius: cfg.suction.cup_radius,
                    quality: g.quality,
                }),
            })
        };
        let mut out = Self::default();
        for o in &quality.objects {
            for best in [o.parallel_jaw.best, o.suction.best].iter().flatten() {
                match mark(o.id, best)? {
                    Mark::Jaw(m) => out.object_jaws.push(m),
                    Mark::Cup(m) => out.object_cups.push(m),
                }
            }
        }
        for best in [quality.best_jaw, quality.best_suction].iter().flatten() {
            match mark(best.object_id, &best.scored)? {
                Mark::Jaw(m) => out.best_jaw = Some(m),
                Mark::Cup(m) => out.best_suction = Some(m),
            }
        }
        Ok(out)
    }
}

enum Mark {
    Jaw(JawMark),
    Cup(CupMark),
}

/// Pixel of bin-frame point `p` in the top view of a single-state picture
/// ([`render_state`]): x to the right, y up the picture.
pub fn top_view_pixel(bin: &BinSpec, p: [f32; 3]) -> [f32; 2] {
    let t = bin.wall_thickness;
    let top_h = (bin.max[1] - bin.min[1] + 2.0 * t) * SCALE;
    [
        MARGIN + (p[0] - bin.min[0] + t) * SCALE,
        LABEL_H + MARGIN + top_h - (p[1] - bin.min[1] + t) * SCALE,
    ]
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
        self.text_scaled(x, y, s, 2.0);
    }

    /// 8x8 bitmap text, each font pixel `k` x `k`; returns the x after the last glyph.
    fn text_scaled(&mut self, x: f32, y: f32, s: &str, k: f32) -> f32 {
        use font8x8::UnicodeFonts;
        let mut cx = x;
        for ch in s.chars() {
            if let Some(glyph) = font8x8::BASIC_FONTS.get(ch) {
                for (row, bits) in glyph.iter().enumerate() {
                    for col in 0..8 {
                        if bits & (1 << col) != 0 {
                            self.rect(cx + k * col as f32, y + k * row as f32, k, k, Color::BLACK);
                        }
                    }
                }
            }
            cx += 8.0 * k;
        }
        cx
    }

    /// A circle of radius `r` pixels: filled, or stroked `width` pixels wide.
    fn circle(&mut self, c: [f32; 2], r: f32, colour: Color, width: Option<f32>) {
        let Some(path) = PathBuilder::from_circle(c[0], c[1], r) else {
            return;
        };
        let mut paint = Paint::default();
        paint.set_color(colour);
        paint.anti_alias = true;
        match width {
            Some(width) => {
                let stroke = Stroke {
                    width,
                    ..Stroke::default()
                };
                self.pix
                    .stroke_path(&path, &paint, &stroke, Transform::identity(), None);
            }
            None => self.pix.fill_path(
                &path,
                &paint,
                FillRule::Winding,
                Transform::identity(),
                None,
            ),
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
    grasps: Option<&GraspMarks>,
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

    if let Some(g) = grasps {
        let rgb = |(r, g, b): (u8, u8, u8), a: u8| Color::from_rgba8(r, g, b, a);
        let views = [&top as &dyn Fn([f32; 3]) -> [f32; 2], &side];
        let jaw = |canvas: &mut Canvas, m: &JawMark, c: Color, w: f32| {
            for view in views {
                let (p, q) = (view(m.contacts[0]), view(m.contacts[1]));
                canvas.line(p, q, c, w);
                canvas.circle(p, w + 1.0, c, None);
                canvas.circle(q, w + 1.0, c, None);
            }
        };
        let cup = |canvas: &mut Canvas, m: &CupMark, c: Color, w: f32| {
            canvas.circle(top(m.target), m.radius * SCALE, c, Some(w));
            // Side view: the rim seen edge-on, across the approach.
            let (ax, az) = (m.approach[0], m.approach[2]);
            let n = (ax * ax + az * az).sqrt();
            let (ux, uz) = if n > 1e-6 {
                (az / n, -ax / n)
            } else {
                (1.0, 0.0)
            };
            let r = m.radius;
            let t = m.target;
            canvas.line(
                side([t[0] - r * ux, t[1], t[2] - r * uz]),
                side([t[0] + r * ux, t[1], t[2] + r * uz]),
                c,
                w,
            );
        };
        for m in &g.object_jaws {
            jaw(canvas, m, rgb(JAW_COLOUR, 140), 1.5);
        }
        for m in &g.object_cups {
            cup(canvas, m, rgb(SUCTION_COLOUR, 140), 1.5);
        }
        if let Some(m) = &g.best_jaw {
            jaw(canvas, m, rgb(JAW_COLOUR, 255), 3.0);
        }
        if let Some(m) = &g.best_suction {
            cup(canvas, m, rgb(SUCTION_COLOUR, 255), 3.0);
        }
        // Legend after the label: colour swatch, then "jaw Q #object-id".
        let mut x = panel.x0 + MARGIN + 16.0 * label.chars().count() as f32 + 16.0;
        let y = panel.y0 + 6.0;
        let entry =
            |q: Option<(f64, u32)>| q.map_or("-".to_string(), |(q, id)| format!("{q:.2} #{id}"));
        let jaw_text = format!(
            "jaw {}",
            entry(g.best_jaw.map(|m| (m.quality, m.object_id)))
        );
        let cup_text = format!(
            "cup {}",
            entry(g.best_suction.map(|m| (m.quality, m.object_id)))
        );
        for (c, text) in [(JAW_COLOUR, jaw_text), (SUCTION_COLOUR, cup_text)] {
            canvas.rect(x, y, 10.0, 8.0, rgb(c, 255));
            x = canvas.text_scaled(x + 14.0, y, &text, 1.0) + 12.0;
        }
    }
}

/// Draws one state, with an optional push arrow and grasps, to a PNG.
pub fn render_state(
    lib: &Library,
    state: &HeapState,
    arrow: Option<Arrow>,
    grasps: Option<&GraspMarks>,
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
        grasps,
        &label,
    );
    c.save(out)
}

/// Draws a before/after pair side by side (the arrow on the "before" state) to a PNG, with
/// optional grasps on each.
pub fn render_pair(
    lib: &Library,
    before: &HeapState,
    arrow: Option<Arrow>,
    after: &HeapState,
    grasps: [Option<&GraspMarks>; 2],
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
        grasps[0],
        "before",
    );
    draw_state(
        &mut c,
        Panel { x0: w, y0: 0.0 },
        after,
        &s1,
        None,
        grasps[1],
        "after",
    );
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
        draw_state(
            &mut c,
            Panel { x0, y0: 0.0 },
            initial,
            &s0,
            arrow,
            None,
            name,
        );
        match after {
            Some(a) => {
                let s1 = build_shapes(lib, a)?;
                draw_state(&mut c, Panel { x0, y0: h }, a, &s1, None, None, "after");
            }
            None => draw_state(
                &mut c,
                Panel { x0, y0: h },
                initial,
                &s0,
                None,
                None,
                "no push",
            ),
        }
    }
    c.save(out)
}
