//! Depth maps as single-channel TIFF (PhoXi: float32, millimetres along the optical axis,
//! 0 = no return; float metres and integer maps are read too, see [`DepthUnits`]) with pinhole intrinsics, and optional confidence maps of the same size.
//! Built on the maintained `tiff` crate.
//!
//! Deprojection uses OpenCV's convention: integer pixel (u, v) is the pixel centre, and
//! x = (u - cx) z / fx, y = (v - cy) z / fy in the camera frame (x right, y down, z forward),
//! after undistorting (x, y) when the intrinsics carry lens distortion ([`super::lens`]).

use std::io::{Cursor, Seek, Write};
use std::path::Path;

use tiff::decoder::{Decoder, DecodingResult};
use tiff::encoder::{colortype, TiffEncoder};

pub use super::lens::Distortion;
use super::{at, check_raster, read_bytes, DepthUnits, FileError, ReadError};
use crate::cloud::{Cloud, Intrinsics};

/// Pinhole parameters without the image size (the TIFF supplies it), pixels, and the lens
/// distortion ([`Distortion::NONE`] for an ideal pinhole).
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
pub struct Pinhole {
    /// Focal length along x, pixels.
    pub fx: f64,
    /// Focal length along y, pixels.
    pub fy: f64,
    /// Principal point x, pixels.
    pub cx: f64,
    /// Principal point y, pixels.
    pub cy: f64,
    /// Lens distortion.
    #[serde(default)]
    pub distortion: Distortion,
}

impl Pinhole {
    /// An ideal pinhole (no distortion).
    pub const fn ideal(fx: f64, fy: f64, cx: f64, cy: f64) -> Self {
        Self {
            fx,
            fy,
            cx,
            cy,
            distortion: Distortion::NONE,
        }
    }

    fn check(&self) -> Result<(), ReadError> {
        let d = &self.distortion;
        let ok = [self.fx, self.fy, self.cx, self.cy]
            .iter()
            .chain(&d.k)
            .chain(&d.p)
            .chain(&d.s)
            .all(|v| v.is_finite())
            && self.fx > 0.0
            && self.fy > 0.0;
        if ok {
            Ok(())
        } else {
            Err(ReadError::Invalid(format!(
                "intrinsics fx = {}, fy = {}, cx = {}, cy = {}, {:?} (focal lengths must be positive and all finite)",
                self.fx, self.fy, self.cx, self.cy, self.distortion
            )))
        }
    }
}

impl From<Intrinsics> for Pinhole {
    fn from(i: Intrinsics) -> Self {
        Pinhole::ideal(i.fx, i.fy, i.cx, i.cy)
    }
}

fn tiff_err(e: tiff::TiffError) -> ReadError {
    ReadError::Tiff(e.to_string())
}

/// Decodes a single-channel TIFF to (width, height, values as f32).
pub fn read_gray_tiff(bytes: &[u8]) -> Result<(usize, usize, Vec<f32>), ReadError> {
    read_gray_tiff_samples(bytes).map(|(w, h, v, _)| (w, h, v))
}

/// Decodes a single-channel TIFF to (width, height, values as f32, true for integer samples).
pub fn read_gray_tiff_samples(bytes: &[u8]) -> Result<(usize, usize, Vec<f32>, bool), ReadError> {
    let mut dec = Decoder::new(Cursor::new(bytes)).map_err(tiff_err)?;
    let (w, h) = dec.dimensions().map_err(tiff_err)?;
    match dec.colortype().map_err(tiff_err)? {
        tiff::ColorType::Gray(_) => {}
        other => {
            return Err(ReadError::Unsupported(format!(
                "TIFF colour type {other:?} (a depth or confidence map has one channel)"
            )))
        }
    }
    #[allow(clippy::cast_possible_truncation)] // f64 depth fits f32 exactly enough
    let (values, integer): (Vec<f32>, bool) = match dec.read_image().map_err(tiff_err)? {
        DecodingResult::F32(v) => (v, false),
        DecodingResult::F64(v) => (v.into_iter().map(|x| x as f32).collect(), false),
        DecodingResult::U16(v) => (v.into_iter().map(f32::from).collect(), true),
        DecodingResult::U8(v) => (v.into_iter().map(f32::from).collect(), true),
        _ => {
            return Err(ReadError::Unsupported(
                "TIFF sample type (expected float32, float64, uint16 or uint8)".into(),
            ))
        }
    };
    let (w, h) = (w as usize, h as usize);
    check_raster(w, h, values.len())?;
    Ok((w, h, values, integer))
}

/// Reads a depth map and deprojects it to an organised cloud in metres, float samples in
/// millimetres or metres as [`DepthUnits::default`] guesses them, integer samples in
/// millimetres. Pixels with depth <= 0 or non-finite are missing.
pub fn read_depth_tiff(bytes: &[u8], pinhole: &Pinhole) -> Result<Cloud, ReadError> {
    read_depth_tiff_with(bytes, pinhole, DepthUnits::default())
}

/// Reads a depth map with the given units (see [`DepthUnits`]) and deprojects it.
pub fn read_depth_tiff_with(
    bytes: &[u8],
    pinhole: &Pinhole,
    units: DepthUnits,
) -> Result<Cloud, ReadError> {
    pinhole.check()?;
    let (w, h, depth, integer) = read_gray_tiff_samples(bytes)?;
    depth_image_cloud(w, h, &depth, integer, pinhole, units)
}

/// A decoded depth raster (any format) to an organised cloud: at least two rows, samples
/// scaled to metres by `units`, at least one valid pixel.
pub(crate) fn depth_image_cloud(
    w: usize,
    h: usize,
    depth: &[f32],
    integer: bool,
    pinhole: &Pinhole,
    units: DepthUnits,
) -> Result<Cloud, ReadError> {
    // A depth map is a raster; one row would read as an unorganised cloud, which may not
    // hold invalid pixels (found by the tiff fuzz target).
    if h < 2 {
        return Err(ReadError::Unsupported(format!(
            "a depth map of {w} x {h} pixels: at least two rows are needed"
        )));
    }
    let to_metres = units.metres_per_sample(depth, integer)?;
    let cloud = deproject_scaled(w, h, depth, to_metres, pinhole)?;
    if cloud.valid_count() == 0 {
        return Err(ReadError::Empty);
    }
    Ok(cloud)
}

/// Deprojects a depth raster (millimetres, row-major) to an organised cloud in metres. With
/// lens distortion, a pixel whose ray the model cannot invert (far outside the calibrated
/// field) is missing.
pub fn deproject(
    width: usize,
    height: usize,
    depth_mm: &[f32],
    pinhole: &Pinhole,
) -> Result<Cloud, ReadError> {
    deproject_scaled(width, height, depth_mm, 1e-3, pinhole)
}

/// Deprojects a depth raster of samples that are `metres_per_sample` metres each.
#[allow(clippy::cast_possible_truncation)]
pub fn deproject_scaled(
    width: usize,
    height: usize,
    depth: &[f32],
    metres_per_sample: f64,
    pinhole: &Pinhole,
) -> Result<Cloud, ReadError> {
    pinhole.check()?;
    check_raster(width, height, depth.len())?;
    let mut points_cam = Vec::with_capacity(depth.len());
    for v in 0..height {
        let yd = (v as f64 - pinhole.cy) / pinhole.fy;
        for u in 0..width {
            let d = depth[v * width + u];
            if !(d.is_finite() && d > 0.0) {
                points_cam.push(None);
                continue;
            }
            let z = f64::from(d) * metres_per_sample;
            let xd = (u as f64 - pinhole.cx) / pinhole.fx;
            let ray = pinhole.distortion.undistort(xd, yd);
            points_cam.push(ray.map(|(rx, ry)| [(rx * z) as f32, (ry * z) as f32, z as f32]));
        }
    }
    Ok(Cloud {
        width,
        height,
        points_cam,
        normals_cam: None,
        confidence: None,
        intrinsics: Some(Intrinsics {
            width: u32::try_from(width).map_err(|_| ReadError::Invalid("too wide".into()))?,
            height: u32::try_from(height).map_err(|_| ReadError::Invalid("too tall".into()))?,
            fx: pinhole.fx,
            fy: pinhole.fy,
            cx: pinhole.cx,
            cy: pinhole.cy,
        }),
    })
}

/// Attaches a confidence map to an organised cloud and drops pixels below `min_confidence`.
pub fn apply_confidence(
    cloud: &mut Cloud,
    width: usize,
    height: usize,
    confidence: Vec<f32>,
    min_confidence: f32,
) -> Result<usize, ReadError> {
    if width != cloud.width || height != cloud.height {
        return Err(ReadError::RasterMismatch {
            width,
            height,
            expected: (width * height) as u64,
            found: cloud.points_cam.len() as u64,
        });
    }
    let mut dropped = 0;
    for (p, c) in cloud.points_cam.iter_mut().zip(&confidence) {
        // NaN confidence is dropped too.
        if p.is_some() && (c.is_nan() || *c < min_confidence) {
            *p = None;
            dropped += 1;
        }
    }
    cloud.confidence = Some(confidence);
    Ok(dropped)
}

/// Reads a depth TIFF file ([`read_depth_tiff`]'s units), naming it in the error.
pub fn read_depth_tiff_file(path: &Path, pinhole: &Pinhole) -> Result<Cloud, FileError> {
    let bytes = read_bytes(path)?;
    read_depth_tiff(&bytes, pinhole).map_err(at(path))
}

/// Reads a confidence TIFF file, naming it in the error.
pub fn read_confidence_tiff_file(path: &Path) -> Result<(usize, usize, Vec<f32>), FileError> {
    let bytes = read_bytes(path)?;
    read_gray_tiff(&bytes).map_err(at(path))
}

fn io_err(e: tiff::TiffError) -> std::io::Error {
    std::io::Error::other(e.to_string())
}

/// Writes a float32 single-channel TIFF (row-major `values`, width x height).
pub fn write_gray_f32_tiff<W: Write + Seek>(
    w: W,
    width: usize,
    height: usize,
    values: &[f32],
) -> std::io::Result<()> {
    let (w32, h32) = super::raster_sides(values.len(), width, height)?;
    let mut enc = TiffEncoder::new(w).map_err(io_err)?;
    enc.write_image::<colortype::Gray32Float>(w32, h32, values)
        .map_err(io_err)
}

/// Writes an organised cloud's depth (camera-frame z) as a PhoXi-style float32 TIFF in
/// millimetres, 0 where a pixel is missing.
pub fn write_depth_tiff<W: Write + Seek>(w: W, cloud: &Cloud) -> std::io::Result<()> {
    if cloud.width * cloud.height != cloud.points_cam.len() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "cloud size disagrees with its raster",
        ));
    }
    let depth: Vec<f32> = cloud
        .points_cam
        .iter()
        .map(|p| p.map_or(0.0, |p| p[2] * 1e3))
        .collect();
    write_gray_f32_tiff(w, cloud.width, cloud.height, &depth)
}

/// Writes a depth TIFF file (see [`write_depth_tiff`]).
pub fn write_depth_tiff_file(path: &Path, cloud: &Cloud) -> Result<(), FileError> {
    let wrap = |source| FileError::Io {
        path: path.to_path_buf(),
        source,
    };
    let f = std::fs::File::create(path).map_err(wrap)?;
    let mut bw = std::io::BufWriter::new(f);
    write_depth_tiff(&mut bw, cloud).map_err(wrap)?;
    bw.flush().map_err(wrap)
}
