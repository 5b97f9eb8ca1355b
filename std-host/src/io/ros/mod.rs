//! ROS 2 messages in CDR (the `cdr` message encoding of rosbag2): `sensor_msgs/msg/PointCloud2`,
//! `sensor_msgs/msg/CameraInfo` and `tf2_msgs/msg/TFMessage`, decoded from bytes.
//!
//! A small hand-written reader, not the `cdr` crate: that crate allocates a sequence's
//! declared length before reading it (a message that lies about its sizes would ask for up
//! to 4 GiB) and copies the point data; here every length is checked against the bytes
//! left first, and a cloud's `data` is borrowed from the message. CDR (XCDR1, as ROS 2's
//! Fast DDS and Cyclone write it): a 4-byte encapsulation header (`00 01` little-endian,
//! `00 00` big-endian, then two option bytes), then each primitive aligned to its size
//! counted from the end of that header; strings are a u32 length including the NUL, the
//! bytes and the NUL; sequences a u32 count then the elements; fixed arrays no count.
//!
//! By concern: this file the errors, `Header`, CameraInfo and TFMessage; `cdr.rs` the CDR
//! cursor; `point_cloud.rs` PointCloud2 and its points.

mod cdr;
mod point_cloud;

pub use point_cloud::{decode_point_cloud2, PointCloud2, PointField};

use cdr::Cdr;

/// Why message bytes could not be decoded; each message reads after "BAG: topic T message N: ".
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MessageError {
    /// The bytes end before the message does.
    #[error("the message ends after {at} bytes while reading {what} (truncated or not this message type)")]
    Truncated {
        /// What was being read.
        what: &'static str,
        /// Bytes of the message read so far.
        at: usize,
    },
    /// The encapsulation header is not CDR.
    #[error("unsupported CDR encapsulation {0:02x?} (expected 00 00 or 00 01: plain CDR, big- or little-endian)")]
    Encapsulation([u8; 2]),
    /// A string that is not UTF-8 or lacks its NUL.
    #[error("{0} is not a NUL-terminated UTF-8 string")]
    BadString(&'static str),
    /// Decoded, but the values contradict each other.
    #[error("{0}")]
    Invalid(String),
}

/// `std_msgs/msg/Header`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Header {
    /// Stamp, seconds.
    pub sec: i32,
    /// Stamp, nanoseconds.
    pub nanosec: u32,
    /// The frame the data are in.
    pub frame_id: String,
}

/// Reads a `std_msgs/msg/Header`: stamp and frame.
fn header(c: &mut Cdr<'_>) -> Result<Header, MessageError> {
    let sec = c.u32("header.stamp.sec")?.cast_signed();
    let nanosec = c.u32("header.stamp.nanosec")?;
    let frame_id = c.string("header.frame_id")?;
    Ok(Header {
        sec,
        nanosec,
        frame_id,
    })
}

/// `sensor_msgs/msg/CameraInfo`, the parts the host uses.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraInfo {
    /// Stamp and frame.
    pub header: Header,
    /// Image rows.
    pub height: u32,
    /// Image columns.
    pub width: u32,
    /// `plumb_bob`, `rational_polynomial`, ...
    pub distortion_model: String,
    /// Distortion coefficients, OpenCV order.
    pub d: Vec<f64>,
    /// Row-major 3 x 3 camera matrix.
    pub k: [f64; 9],
}

/// Decodes a `sensor_msgs/msg/CameraInfo` message (the fields after `k` are not needed).
pub fn decode_camera_info(bytes: &[u8]) -> Result<CameraInfo, MessageError> {
    let mut c = Cdr::new(bytes)?;
    let header = header(&mut c)?;
    let height = c.u32("height")?;
    let width = c.u32("width")?;
    let distortion_model = c.string("distortion_model")?;
    let n = c.count(8, "d")?;
    let mut d = Vec::with_capacity(n);
    for _ in 0..n {
        d.push(c.f64("d")?);
    }
    let k = c.f64s::<9>("k")?;
    Ok(CameraInfo {
        header,
        height,
        width,
        distortion_model,
        d,
        k,
    })
}

/// One `geometry_msgs/msg/TransformStamped`: the child frame's pose in the parent frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Transform {
    /// Parent frame (`header.frame_id`).
    pub parent: String,
    /// Child frame.
    pub child: String,
    /// Translation, metres.
    pub translation: [f64; 3],
    /// Rotation quaternion, x y z w as ROS orders it.
    pub rotation_xyzw: [f64; 4],
}

/// Decodes a `tf2_msgs/msg/TFMessage` (what `/tf_static` carries).
pub fn decode_tf_message(bytes: &[u8]) -> Result<Vec<Transform>, MessageError> {
    let mut c = Cdr::new(bytes)?;
    // A TransformStamped takes at least 4 + 4 + 4 + 4 + 56 bytes.
    let n = c.count(72, "transforms")?;
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        let h = header(&mut c)?;
        let child = c.string("transforms.child_frame_id")?;
        let translation = c.f64s::<3>("transforms.transform.translation")?;
        let rotation_xyzw = c.f64s::<4>("transforms.transform.rotation")?;
        out.push(Transform {
            parent: h.frame_id,
            child,
            translation,
            rotation_xyzw,
        });
    }
    Ok(out)
}
