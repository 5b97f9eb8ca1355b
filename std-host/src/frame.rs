//! Camera frame to bin frame: the first step after reading.

use crate::cloud::{CameraToBin, Cloud};

/// Valid points of a scan in the bin frame (metres, z up, floor z = 0), each with the raster
/// index it came from, so organised neighbourhoods survive cropping.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BinPoints {
    /// Raster width of the source scan (points, for an unorganised cloud).
    pub width: usize,
    /// Raster height of the source scan (1 for an unorganised cloud).
    pub height: usize,
    /// Points in the bin frame, metres.
    pub points_bin: Vec<[f32; 3]>,
    /// `pixel[i]`: raster index (row * width + column) of point `i` in the source scan.
    pub pixel: Vec<u32>,
}

impl BinPoints {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.points_bin.len()
    }

    /// True when no point is left.
    pub fn is_empty(&self) -> bool {
        self.points_bin.is_empty()
    }

    /// Keeps the points for which `keep` is true, in order.
    pub fn retain(&mut self, mut keep: impl FnMut(&[f32; 3]) -> bool) {
        let mut w = 0;
        for r in 0..self.points_bin.len() {
            let p = self.points_bin[r];
            if keep(&p) {
                self.points_bin[w] = p;
                self.pixel[w] = self.pixel[r];
                w += 1;
            }
        }
        self.points_bin.truncate(w);
        self.pixel.truncate(w);
    }
}

/// Transforms every valid point of `cloud` to the bin frame. Computed in f64, stored as f32.
#[allow(clippy::cast_possible_truncation)]
pub fn to_bin_frame(cloud: &Cloud, camera_to_bin: &CameraToBin) -> BinPoints {
    let mut out = BinPoints {
        width: cloud.width,
        height: cloud.height,
        points_bin: Vec::with_capacity(cloud.points_cam.len()),
        pixel: Vec::with_capacity(cloud.points_cam.len()),
    };
    for (i, p) in cloud.points_cam.iter().enumerate() {
        // Raster indices fit u32: a PhoXi frame is 3.2 M pixels; larger clouds are cut short.
        let (Some(p), Ok(i)) = (p, u32::try_from(i)) else {
            continue;
        };
        let q = camera_to_bin.apply([f64::from(p[0]), f64::from(p[1]), f64::from(p[2])]);
        out.points_bin.push([q[0] as f32, q[1] as f32, q[2] as f32]);
        out.pixel.push(i);
    }
    out
}
