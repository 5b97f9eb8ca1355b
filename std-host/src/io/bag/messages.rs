//! Decoding a selected message: a PointCloud2 into a camera-frame cloud, a CameraInfo into a
//! pinhole with its distortion.

use super::{Bag, BagError, Selection, CAMERA_INFO, POINT_CLOUD2};
use crate::cloud::Cloud;
use crate::io::ros::{decode_camera_info, decode_point_cloud2, MessageError};
use crate::io::tiff::{Distortion, Pinhole};
use crate::io::Units;

impl Bag {
    /// Reads one point cloud of `topic` into a camera-frame cloud in metres, with its frame
    /// and its log time (ns).
    pub fn point_cloud(
        &self,
        topic: &str,
        selection: Selection,
        units: Units,
    ) -> Result<(Cloud, String, u64), BagError> {
        let (index, logged, data) = self.message(topic, POINT_CLOUD2, selection)?;
        let err = self.message_error(topic, index);
        let msg = decode_point_cloud2(&data).map_err(err)?;
        let cloud = msg.to_cloud(units).map_err(err)?;
        Ok((cloud, msg.header.frame_id, logged))
    }

    /// The pinhole of the selected message of a CameraInfo topic (`k`, and `d` for the
    /// `plumb_bob` and `rational_polynomial` models).
    pub fn camera_info(
        &self,
        topic: &str,
        selection: Selection,
    ) -> Result<(Pinhole, u32, u32), BagError> {
        let (index, _, data) = self.message(topic, CAMERA_INFO, selection)?;
        let err = self.message_error(topic, index);
        let info = decode_camera_info(&data).map_err(err)?;
        let k = info.k;
        let distortion = if info.d.iter().all(|&d| d == 0.0) {
            Distortion::NONE
        } else {
            match info.distortion_model.as_str() {
                "plumb_bob" | "rational_polynomial" => Distortion::from_opencv(&info.d)
                    .map_err(|e| err(MessageError::Invalid(format!("distortion `d`: {e}"))))?,
                other => {
                    return Err(err(MessageError::Invalid(format!(
                        "distortion model `{other}` (plumb_bob and rational_polynomial are read)"
                    ))))
                }
            }
        };
        let pinhole = Pinhole {
            distortion,
            ..Pinhole::ideal(k[0], k[4], k[2], k[5])
        };
        if !(k[0].is_finite() && k[0] > 0.0 && k[4].is_finite() && k[4] > 0.0) {
            return Err(err(MessageError::Invalid(format!(
                "camera matrix k = {k:?} has no positive focal lengths"
            ))));
        }
        Ok((pinhole, info.width, info.height))
    }
}
