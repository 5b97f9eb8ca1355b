//! Depth maps as single-channel PNG (8- or 16-bit grey, as Open3D, librealsense and OpenCV
//! write them): integer depth in `depth_scale` units per metre (1000: millimetres), 0 = no
//! return. Built on the maintained `png` crate; deprojected like a depth TIFF.

use std::io::Cursor;

use super::tiff::{depth_image_cloud, Pinhole};
use super::{check_raster, DepthUnits, ReadError};
use crate::cloud::Cloud;

/// The decoder's allocation cap: 16-bit grey at 4096 x 4096 is 32 MiB; anything larger is
/// no depth camera's frame.
const MAX_DECODED_BYTES: usize = 64 << 20;

fn png_err(e: impl core::fmt::Display) -> ReadError {
    ReadError::Png(e.to_string().replace('\n', " "))
}

/// Decodes a one-channel 8- or 16-bit PNG to (width, height, samples as f32, row-major).
pub fn read_gray_png(bytes: &[u8]) -> Result<(usize, usize, Vec<f32>), ReadError> {
    let mut dec = png::Decoder::new_with_limits(
        Cursor::new(bytes),
        png::Limits {
            bytes: MAX_DECODED_BYTES,
        },
    );
    // No palette expansion or stripping: depth samples must come out as stored.
    dec.set_transformations(png::Transformations::IDENTITY);
    let mut reader = dec.read_info().map_err(png_err)?;
    let info = reader.info();
    let (w, h) = (info.width as usize, info.height as usize);
    let (colour, depth) = (info.color_type, info.bit_depth);
    if colour != png::ColorType::Grayscale {
        return Err(ReadError::Unsupported(format!(
            "PNG colour type {colour:?} (a depth map is one grey channel)"
        )));
    }
    if !matches!(depth, png::BitDepth::Eight | png::BitDepth::Sixteen) {
        return Err(ReadError::Unsupported(format!(
            "PNG bit depth {depth:?} (a depth map has 8 or 16 bits per sample)"
        )));
    }
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| ReadError::Invalid(format!("a {w} x {h} PNG is too large")))?;
    let mut buf = vec![0u8; size];
    let frame = reader.next_frame(&mut buf).map_err(png_err)?;
    let stride = frame.line_size;
    let mut values = Vec::with_capacity(w * h);
    for row in buf.chunks_exact(stride).take(h) {
        match depth {
            // PNG stores 16-bit samples big-endian.
            png::BitDepth::Sixteen => values.extend(
                row[..2 * w]
                    .chunks_exact(2)
                    .map(|b| f32::from(u16::from_be_bytes([b[0], b[1]]))),
            ),
            _ => values.extend(row[..w].iter().map(|&b| f32::from(b))),
        }
    }
    check_raster(w, h, values.len())?;
    Ok((w, h, values))
}

/// Reads a depth PNG (integer samples, `units.depth_scale` per metre, default 1000) and
/// deprojects it through `pinhole` as [`super::tiff`] does a depth TIFF.
pub fn read_depth_png(
    bytes: &[u8],
    pinhole: &Pinhole,
    units: DepthUnits,
) -> Result<Cloud, ReadError> {
    let (w, h, depth) = read_gray_png(bytes)?;
    depth_image_cloud(w, h, &depth, true, pinhole, units)
}

/// Writes a 16-bit grey PNG of row-major samples (tests and tools make reference files).
pub fn write_gray16_png<W: std::io::Write>(
    w: W,
    width: usize,
    height: usize,
    values: &[u16],
) -> std::io::Result<()> {
    let (w32, h32) = super::raster_sides(values.len(), width, height)?;
    let mut enc = png::Encoder::new(w, w32, h32);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Sixteen);
    let mut writer = enc.write_header().map_err(std::io::Error::other)?;
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_be_bytes()).collect();
    writer
        .write_image_data(&bytes)
        .map_err(std::io::Error::other)?;
    writer.finish().map_err(std::io::Error::other)
}
