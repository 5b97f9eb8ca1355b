//! The pusher: the closed fingers' rectangle, and the check a scene makes of it.

use super::limits::{MAX_BIN_SIDE, MIN_DIMENSION};
use super::{Bin, SceneError};

/// The pusher: the closed parallel-jaw gripper's fingers seen from above (metres).
///
/// During a push its `width` lies across the push direction and its `thickness` along it.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Pusher {
    /// Extent across the push direction (m).
    pub width: f32,
    /// Extent along the push direction (m).
    pub thickness: f32,
    /// Length of the closed fingers below the wrist (m).
    pub height: f32,
}

impl Default for Pusher {
    /// Closed ABB YuMi smart-gripper fingers, the paper's robot: 2.0 x 1.6 cm, 4.5 cm long.
    fn default() -> Self {
        Self {
            width: 0.020,
            thickness: 0.016,
            height: 0.045,
        }
    }
}

impl Pusher {
    pub(super) fn check(&self, bin: &Bin) -> Result<(), SceneError> {
        let dims = [self.width, self.thickness, self.height];
        if !dims
            .iter()
            .all(|d| d.is_finite() && (MIN_DIMENSION..=MAX_BIN_SIDE).contains(d))
        {
            return Err(SceneError::DegeneratePusher);
        }
        let [sx, sy] = bin.size();
        // The footprint must fit inside the bin in some orientation: its diagonal-free
        // requirement is that the larger side fits the smaller bin side.
        if self.width.max(self.thickness) > sx.min(sy) {
            return Err(SceneError::PusherDoesNotFit);
        }
        Ok(())
    }
}
