//! Organised clouds' rasters: the intrinsics attached to them, image writers' sides, and
//! unorganised clouds compacted.

use super::tiff::Pinhole;
use super::ReadError;
use crate::cloud::{Cloud, Intrinsics};

/// Attaches a pinhole's intrinsics to an organised cloud of the same size (an unorganised
/// cloud has no raster for them).
pub fn attach_intrinsics(cloud: &mut Cloud, k: &Pinhole) {
    if cloud.is_organised() {
        cloud.intrinsics = Some(Intrinsics {
            width: u32::try_from(cloud.width).unwrap_or(u32::MAX),
            height: u32::try_from(cloud.height).unwrap_or(u32::MAX),
            fx: k.fx,
            fy: k.fy,
            cx: k.cx,
            cy: k.cy,
        });
    }
}

/// The `u32` sides of a `width` x `height` raster of `values` samples, for the image
/// writers; refused when the count does not match or a side does not fit.
pub(crate) fn raster_sides(
    values: usize,
    width: usize,
    height: usize,
) -> std::io::Result<(u32, u32)> {
    if values != width * height {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("{values} values for a {width} x {height} raster"),
        ));
    }
    Ok((
        u32::try_from(width).map_err(std::io::Error::other)?,
        u32::try_from(height).map_err(std::io::Error::other)?,
    ))
}

/// Drops missing points from an unorganised cloud (its contract: no `None` entries).
pub(crate) fn compact_unorganised(cloud: &mut Cloud) {
    if cloud.height > 1 {
        return;
    }
    let keep: Vec<bool> = cloud.points_cam.iter().map(Option::is_some).collect();
    let mut i = 0;
    cloud.points_cam.retain(|_| {
        i += 1;
        keep[i - 1]
    });
    if let Some(n) = cloud.normals_cam.as_mut() {
        let mut i = 0;
        n.retain(|_| {
            i += 1;
            keep[i - 1]
        });
    }
    if let Some(c) = cloud.confidence.as_mut() {
        let mut i = 0;
        c.retain(|_| {
            i += 1;
            keep[i - 1]
        });
    }
    cloud.width = cloud.points_cam.len();
}

/// Refuses `found` samples for a `width` x `height` raster, naming both counts.
pub(crate) fn check_raster(width: usize, height: usize, found: usize) -> Result<(), ReadError> {
    let expected = (width as u64).saturating_mul(height as u64);
    if found as u64 != expected {
        return Err(ReadError::RasterMismatch {
            width,
            height,
            expected,
            found: found as u64,
        });
    }
    Ok(())
}
