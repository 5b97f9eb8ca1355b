//! Length units of files: millimetres, metres, or decided from the ranges ([`Units`]), and
//! how depth-image samples become metres ([`DepthUnits`]).

use super::ReadError;

/// Length unit of coordinates in a file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Units {
    /// Millimetres (PhoXi exports).
    Millimetres,
    /// Metres.
    Metres,
    /// PhoXi PLY files are millimetres; for other files and float depth images,
    /// millimetres when the median distance of the valid points from the camera exceeds
    /// 20 units (a bin camera sees nothing 20 m away), else metres.
    #[default]
    Auto,
}

/// A scene seen from a bin camera is within a few metres; a median range above this many
/// file units means the file is in millimetres.
pub const AUTO_MM_THRESHOLD: f32 = 20.0;

impl Units {
    /// Scale from file units to metres, resolving `Auto` from the points given.
    pub(crate) fn scale_for(self, points: impl Iterator<Item = [f32; 3]>) -> f32 {
        match self {
            Units::Millimetres => 1e-3,
            Units::Metres => 1.0,
            Units::Auto => {
                // The median of n finite ranges (the element at n / 2 in sorted order)
                // exceeds the threshold exactly when at least n - n / 2 of them do: a count,
                // with no copy or selection of the ranges.
                let (mut finite, mut above) = (0usize, 0usize);
                for p in points {
                    let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                    if r.is_finite() {
                        finite += 1;
                        above += usize::from(r > AUTO_MM_THRESHOLD);
                    }
                }
                if finite > 0 && above >= finite - finite / 2 {
                    1e-3
                } else {
                    1.0
                }
            }
        }
    }
}

/// How depth-image samples become metres.
///
/// Integer samples (8/16-bit PNG, uint8/uint16 TIFF) are `depth_scale` units per metre,
/// 1000 (millimetres) unless given, as Open3D, librealsense and OpenCV write them. Float
/// samples (float32/64 TIFF) are `depth_scale` units per metre when it is given, else in
/// `units` ([`Units::Auto`]: millimetres when the median depth exceeds 20, else metres).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DepthUnits {
    /// Units of float samples without `depth_scale`.
    pub units: Units,
    /// Sample units per metre (1000 for millimetres).
    pub depth_scale: Option<f64>,
}

/// Integer depth images' default units per metre: millimetres.
pub const DEFAULT_DEPTH_SCALE: f64 = 1000.0;

impl DepthUnits {
    /// Metres per sample for a depth image's samples.
    pub fn metres_per_sample(&self, samples: &[f32], integer: bool) -> Result<f64, ReadError> {
        if let Some(s) = self.depth_scale {
            if !(s.is_finite() && s > 0.0) {
                return Err(ReadError::Invalid(format!(
                    "depth scale {s} (units per metre must be positive and finite)"
                )));
            }
            return Ok(1.0 / s);
        }
        if integer {
            return Ok(1.0 / DEFAULT_DEPTH_SCALE);
        }
        // Depth along the optical axis stands in for the range: the same 20-unit rule.
        let depths = samples
            .iter()
            .filter(|d| d.is_finite() && **d > 0.0)
            .map(|&d| [0.0, 0.0, d]);
        Ok(f64::from(self.units.scale_for(depths)))
    }
}

/// Marks `(0, 0, 0)` (PhoXi's invalid pixel) and non-finite points as missing and scales the
/// rest to metres.
pub(crate) fn to_metres(raw: [f32; 3], scale: f32) -> Option<[f32; 3]> {
    if !(raw[0].is_finite() && raw[1].is_finite() && raw[2].is_finite()) {
        return None;
    }
    if raw == [0.0, 0.0, 0.0] {
        return None;
    }
    Some([raw[0] * scale, raw[1] * scale, raw[2] * scale])
}
