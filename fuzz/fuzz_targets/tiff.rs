//! TIFF readers over arbitrary bytes: the 32-bit float depth map (deprojected with fixed
//! intrinsics) and the confidence map; a result or a typed error, never a panic.
#![no_main]

use budge_host::io::tiff::{read_depth_tiff, read_gray_tiff, Pinhole};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let pinhole = Pinhole {
        fx: 1000.0,
        fy: 1000.0,
        cx: 16.0,
        cy: 12.0,
    };
    if let Ok(cloud) = read_depth_tiff(data, &pinhole) {
        budge_fuzz::check_cloud(&cloud);
    }
    if let Ok((w, h, values)) = read_gray_tiff(data) {
        assert_eq!(w * h, values.len());
    }
});
