//! TIFF readers over arbitrary bytes: the 32-bit float depth map (deprojected with fixed
//! intrinsics and PhoXi-like lens distortion) and the confidence map; a result or a typed
//! error, never a panic.
#![no_main]

use budge_host::io::tiff::{read_depth_tiff, read_gray_tiff, Distortion, Pinhole};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let pinhole = Pinhole {
        distortion: Distortion::from_opencv(&[-0.08, 0.11, 4e-4, -2e-4, -0.03])
            .expect("valid coefficients"),
        ..Pinhole::ideal(1000.0, 1000.0, 16.0, 12.0)
    };
    if let Ok(cloud) = read_depth_tiff(data, &pinhole) {
        budge_fuzz::check_cloud(&cloud);
    }
    if let Ok((w, h, values)) = read_gray_tiff(data) {
        assert_eq!(w * h, values.len());
    }
});
