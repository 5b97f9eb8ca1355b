//! File formats: readers from byte slices (fuzzable) with path wrappers that name the file,
//! and writers for the formats the simulator exports.
//!
//! Every reader converts to metres once, here at the edge; nothing past `io` sees millimetres.
//!
//! Beside the formats' modules: `units.rs` file units and depth scales, `error.rs` the
//! errors naming the file, `format.rs` recognising a format by its magic bytes, `scan.rs`
//! reading a scan of any format, `raster.rs` organised clouds' rasters.

pub mod bag;
pub mod config;
pub mod lens;
pub mod mcap_index;
pub mod pcd;
pub mod ply;
pub mod png;
pub mod ros;
pub mod tiff;

mod error;
mod format;
mod raster;
mod scan;
mod units;

pub(crate) use error::{at, open_file, read_bytes};
pub use error::{FileError, ReadError};
pub use format::{ScanFormat, MCAP_MAGIC};
pub use raster::attach_intrinsics;
pub(crate) use raster::{check_raster, compact_unorganised, raster_sides};
pub use scan::{read_scan, read_scan_bytes, ScanOptions};
pub(crate) use units::to_metres;
pub use units::{DepthUnits, Units, AUTO_MM_THRESHOLD, DEFAULT_DEPTH_SCALE};

#[cfg(test)]
mod tests {
    use super::*;

    /// The counting rule decides as the median of the ranges does, at and around the
    /// threshold, for odd and even counts, with non-finite points left out.
    #[test]
    fn auto_units_follow_the_median_range() {
        let median_rule = |ranges: &[f32]| {
            let mut r: Vec<f32> = ranges.iter().copied().filter(|r| r.is_finite()).collect();
            if r.is_empty() {
                return 1.0;
            }
            let mid = r.len() / 2;
            r.sort_by(f32::total_cmp);
            if r[mid] > AUTO_MM_THRESHOLD {
                1e-3
            } else {
                1.0
            }
        };
        let t = AUTO_MM_THRESHOLD;
        let cases: [&[f32]; 9] = [
            &[],
            &[f32::NAN],
            &[t],
            &[t * 1.01],
            &[1.0, t * 2.0],
            &[1.0, t, t * 2.0],
            &[1.0, 2.0, t * 2.0, t * 3.0],
            &[1.0, t * 2.0, t * 3.0, f32::INFINITY, f32::NAN],
            &[900.0, 850.0, 0.9, 870.0, 0.8, 0.85],
        ];
        for ranges in cases {
            let points = ranges.iter().map(|&r| [0.0, 0.0, r]);
            assert_eq!(
                Units::Auto.scale_for(points),
                median_rule(ranges),
                "{ranges:?}"
            );
        }
    }
}
