//! The ROS 2 bag reader over arbitrary bytes: the MCAP container (chunks, compression,
//! records), then the CDR decoders of PointCloud2, CameraInfo and TFMessage on the raw
//! bytes too; a cloud or a typed error, never a panic.
#![no_main]

use budge_host::io::bag::read_point_cloud_bytes;
use budge_host::io::ros::{decode_camera_info, decode_point_cloud2, decode_tf_message};
use budge_host::io::Units;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(cloud) = read_point_cloud_bytes(data, "/points", 0) {
        budge_fuzz::check_cloud(&cloud);
    }
    if let Ok(msg) = decode_point_cloud2(data) {
        if let Ok(cloud) = msg.to_cloud(Units::Auto) {
            budge_fuzz::check_cloud(&cloud);
        }
    }
    let _ = decode_camera_info(data);
    let _ = decode_tf_message(data);
});
