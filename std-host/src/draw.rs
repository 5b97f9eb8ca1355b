//! The drawing layer the host's plan overlay and the simulator's heap pictures share: a
//! tiny-skia pixmap with anti-aliased lines, polygons, circles and rectangles, and text in the
//! embedded `font8x8` bitmap font (so no system font is needed). Coordinates are pixels,
//! +x right, +y down.

use std::path::Path;

use font8x8::UnicodeFonts;
pub use tiny_skia::Color;
use tiny_skia::{FillRule, Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};

/// A picture being drawn.
#[derive(Debug, Clone)]
pub struct Canvas {
    pix: Pixmap,
}

/// An opaque colour from 8-bit RGB.
pub fn rgb((r, g, b): (u8, u8, u8)) -> Color {
    Color::from_rgba8(r, g, b, 255)
}

fn paint(c: Color) -> Paint<'static> {
    let mut paint = Paint::default();
    paint.set_color(c);
    paint.anti_alias = true;
    paint
}

fn stroke(width: f32) -> Stroke {
    Stroke {
        width,
        ..Stroke::default()
    }
}

impl Canvas {
    /// A `width` x `height` pixel picture filled with `background`; `None` for a zero or
    /// too large size.
    pub fn new(width: u32, height: u32, background: Color) -> Option<Self> {
        let mut pix = Pixmap::new(width, height)?;
        pix.fill(background);
        Some(Self { pix })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.pix.width()
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.pix.height()
    }

    /// A closed polygon filled with `fill`, outlined 1 px wide when `outline` is given.
    pub fn polygon(&mut self, pts: &[[f32; 2]], fill: Color, outline: Option<Color>) {
        let mut pb = PathBuilder::new();
        let Some(first) = pts.first() else { return };
        pb.move_to(first[0], first[1]);
        for p in &pts[1..] {
            pb.line_to(p[0], p[1]);
        }
        pb.close();
        let Some(path) = pb.finish() else { return };
        self.pix.fill_path(
            &path,
            &paint(fill),
            FillRule::Winding,
            Transform::identity(),
            None,
        );
        if let Some(c) = outline {
            self.stroke_path(&path, c, 1.0);
        }
    }

    /// Strokes `path` in `c`, `width` pixels wide (every outline drawn here goes through it).
    fn stroke_path(&mut self, path: &tiny_skia::Path, c: Color, width: f32) {
        self.pix
            .stroke_path(path, &paint(c), &stroke(width), Transform::identity(), None);
    }

    /// A straight line `width` pixels wide.
    pub fn line(&mut self, a: [f32; 2], b: [f32; 2], c: Color, width: f32) {
        let mut pb = PathBuilder::new();
        pb.move_to(a[0], a[1]);
        pb.line_to(b[0], b[1]);
        let Some(path) = pb.finish() else { return };
        self.stroke_path(&path, c, width);
    }

    /// A filled axis-aligned rectangle.
    pub fn rect(&mut self, x: f32, y: f32, w: f32, h: f32, c: Color) {
        if let Some(r) = Rect::from_xywh(x, y, w, h) {
            self.pix
                .fill_rect(r, &paint(c), Transform::identity(), None);
        }
    }

    /// The outline of an axis-aligned rectangle, `width` pixels wide.
    pub fn rect_outline(&mut self, x: f32, y: f32, w: f32, h: f32, c: Color, width: f32) {
        if let Some(r) = Rect::from_xywh(x, y, w, h) {
            let path = PathBuilder::from_rect(r);
            self.stroke_path(&path, c, width);
        }
    }

    /// A circle of radius `r` pixels: filled, or stroked `width` pixels wide.
    pub fn circle(&mut self, centre: [f32; 2], r: f32, c: Color, width: Option<f32>) {
        let Some(path) = PathBuilder::from_circle(centre[0], centre[1], r) else {
            return;
        };
        match width {
            Some(width) => {
                self.stroke_path(&path, c, width);
            }
            None => self.pix.fill_path(
                &path,
                &paint(c),
                FillRule::Winding,
                Transform::identity(),
                None,
            ),
        }
    }

    /// 8x8 bitmap text with its top-left corner at (x, y), each font pixel `k` x `k`;
    /// returns the x after the last glyph. Characters the font lacks leave a gap.
    #[allow(clippy::cast_precision_loss)] // glyph row/column indices are below 8
    pub fn text(&mut self, x: f32, y: f32, s: &str, k: f32, c: Color) -> f32 {
        let mut cx = x;
        for ch in s.chars() {
            if let Some(glyph) = font8x8::BASIC_FONTS.get(ch) {
                for (row, bits) in glyph.iter().enumerate() {
                    for col in 0..8 {
                        if bits & (1 << col) != 0 {
                            self.rect(cx + k * col as f32, y + k * row as f32, k, k, c);
                        }
                    }
                }
            }
            cx += 8.0 * k;
        }
        cx
    }

    /// The picture as PNG bytes.
    pub fn encode_png(&self) -> Result<Vec<u8>, String> {
        let data = self.pix.data();
        if !data.chunks_exact(4).all(|p| p[3] == u8::MAX) {
            return self.pix.encode_png().map_err(|e| e.to_string());
        }
        // Opaque (every canvas drawn on an opaque background): premultiplied is demultiplied,
        // so the pixels are encoded as they are, with tiny-skia's own encoder settings (the
        // same bytes), without the full copy tiny-skia's `encode_png` makes to demultiply.
        let mut png = Vec::new();
        let mut encoder = png::Encoder::new(&mut png, self.pix.width(), self.pix.height());
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(data).map_err(|e| e.to_string())?;
        writer.finish().map_err(|e| e.to_string())?;
        Ok(png)
    }

    /// Writes the picture as a PNG file.
    pub fn save_png(&self, path: &Path) -> Result<(), std::io::Error> {
        let png = self.encode_png().map_err(std::io::Error::other)?;
        std::fs::write(path, png)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_advances_eight_font_pixels_per_character_and_inks_them() {
        let mut cv = Canvas::new(64, 16, Color::WHITE).unwrap();
        let end = cv.text(1.0, 1.0, "Hi", 1.0, Color::BLACK);
        assert_eq!(end, 17.0);
        let png = cv.encode_png().unwrap();
        let blank = Canvas::new(64, 16, Color::WHITE)
            .unwrap()
            .encode_png()
            .unwrap();
        assert_ne!(png, blank);
    }

    #[test]
    fn png_bytes_are_tiny_skias_opaque_or_not() {
        let mut cv = Canvas::new(40, 30, Color::WHITE).unwrap();
        cv.text(2.0, 2.0, "ok", 1.0, Color::BLACK);
        assert_eq!(cv.encode_png().unwrap(), cv.pix.encode_png().unwrap());
        let see_through = Color::from_rgba8(10, 20, 30, 100);
        let cv = Canvas::new(40, 30, see_through).unwrap();
        assert_eq!(cv.encode_png().unwrap(), cv.pix.encode_png().unwrap());
    }

    #[test]
    fn zero_size_is_refused() {
        assert!(Canvas::new(0, 10, Color::WHITE).is_none());
    }
}
