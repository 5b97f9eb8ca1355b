//! Pictures of heaps (tiny-skia PNG): a top-down view above a side view (looking along +y),
//! each object's convex pieces filled in its colour in depth order, the bin's walls, and a push
//! drawn as a blue arrow from start (tail) to end (head), as in the paper's Fig. 4 and 5, and
//! optionally the grasp oracle's best grasps ([`GraspMarks`]).
//!
//! [`marks`] turns oracle results into marks, [`raster`] opens and saves the host's drawing
//! canvas (`budge_host::draw`, shared with the plan overlay); this
//! module lays the views out.

mod marks;
mod raster;

use std::path::Path;

use budge_host::draw::Color;

use crate::error::SimError;
use crate::heap::build_shapes;
use crate::objects::{Library, ObjectShape};
use crate::state::{BinSpec, HeapState};
use crate::truth::to_bin;

pub use marks::{grasp_marks, CupMark, GraspMarks, JawMark, JAW_COLOUR, SUCTION_COLOUR};
use raster::{hull_points, new_canvas, save_png, Canvas};

/// A push to draw, bin frame, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arrow {
    /// Tail.
    pub start: [f32; 3],
    /// Head.
    pub end: [f32; 3],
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

/// The two views of a panel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum View {
    /// From above: bin x to the right, bin y up.
    Top,
    /// From -y: bin x to the right, z up.
    Side,
}

/// Pixel of bin-frame point `p` in `view` of the panel at `panel`.
fn project(b: &BinSpec, panel: Panel, p: [f32; 3], view: View) -> [f32; 2] {
    let t = b.wall_thickness;
    let x = panel.x0 + MARGIN + (p[0] - b.min[0] + t) * SCALE;
    let top_y0 = panel.y0 + LABEL_H + MARGIN;
    let top_h = (b.max[1] - b.min[1] + 2.0 * t) * SCALE;
    match view {
        View::Top => [x, top_y0 + top_h - (p[1] - b.min[1] + t) * SCALE],
        View::Side => [x, top_y0 + top_h + MARGIN + SIDE_TOP * SCALE - p[2] * SCALE],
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
    let top = |p: [f32; 3]| project(&b, panel, p, View::Top);
    let side = |p: [f32; 3]| project(&b, panel, p, View::Side);
    canvas.text(panel.x0 + MARGIN, panel.y0 + 2.0, label, 2.0, Color::BLACK);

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
        let hull = hull_points(&v.iter().map(|p| top(*p)).collect::<Vec<_>>());
        canvas.polygon(&hull, colour(*id), Some(outline));
    }
    // Side view from -y: farthest (largest y) first.
    let near = |v: &[[f32; 3]]| v.iter().map(|p| p[1]).fold(f32::INFINITY, f32::min);
    pieces.sort_by(|a, b| near(&b.1).total_cmp(&near(&a.1)));
    for (id, v) in &pieces {
        let hull = hull_points(&v.iter().map(|p| side(*p)).collect::<Vec<_>>());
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
            x = canvas.text(x + 14.0, y, &text, 1.0, Color::BLACK) + 12.0;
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
    let mut c = new_canvas(w, h)?;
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
    save_png(&c, out)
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
    let c = draw_pair(lib, before, arrow, after, grasps, 0.0)?;
    save_png(&c, out)
}

/// The canvas of a before/after pair, `extra_h` pixels taller than the views (room below them).
fn draw_pair(
    lib: &Library,
    before: &HeapState,
    arrow: Option<Arrow>,
    after: &HeapState,
    grasps: [Option<&GraspMarks>; 2],
    extra_h: f32,
) -> Result<Canvas, SimError> {
    let (w, h) = panel_size(before);
    let mut c = new_canvas(2.0 * w, h + extra_h)?;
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
    Ok(c)
}

/// A contact to mark on a before/after picture: where the fingertips were, and a caption.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactMark {
    /// Fingertips at the contact, bin frame, metres (`None`: no contact to mark).
    pub at: Option<[f32; 3]>,
    /// Written under the views.
    pub caption: String,
}

/// [`render_pair`] with a contact marked on the before views (a red ring in both views) and a
/// caption under the picture.
pub fn render_pair_marked(
    lib: &Library,
    before: &HeapState,
    arrow: Option<Arrow>,
    after: &HeapState,
    mark: &ContactMark,
    out: &Path,
) -> Result<(), SimError> {
    let (_, h) = panel_size(before);
    let mut c = draw_pair(lib, before, arrow, after, [None, None], 2.0 * LABEL_H)?;
    let left = Panel { x0: 0.0, y0: 0.0 };
    let red = Color::from_rgba8(220, 20, 20, 255);
    if let Some(p) = mark.at {
        for view in [View::Top, View::Side] {
            c.circle(project(&before.bin, left, p, view), 9.0, red, Some(3.0));
        }
    }
    c.text(MARGIN, h + 4.0, &mark.caption, 1.0, red);
    save_png(&c, out)
}

/// A Fig. 4-like grid: one column per policy, the initial state with its push above the state
/// after it. A policy without a push (`None`) shows the initial state and "no push".
pub fn render_policy_grid(
    lib: &Library,
    initial: &HeapState,
    runs: &[(String, Option<Arrow>, Option<HeapState>)],
    out: &Path,
) -> Result<(), SimError> {
    let (w, h) = panel_size(initial);
    let cols = runs.len().max(1) as f32;
    let mut c = new_canvas(cols * w, 2.0 * h)?;
    let s0 = build_shapes(lib, initial)?;
    for (k, (name, arrow, after)) in runs.iter().enumerate() {
        let x0 = k as f32 * w;
        draw_state(
            &mut c,
            Panel { x0, y0: 0.0 },
            initial,
            &s0,
            *arrow,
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
    save_png(&c, out)
}
