//! The bin: its inner rectangle and wall height, and the check a scene makes of it.

use super::limits::{MAX_BIN_SIDE, MAX_COORDINATE, MIN_DIMENSION, OUTSIDE_TOLERANCE};
use super::SceneError;

/// The bin: its inner rectangle in the bin frame (metres, z up, floor at z = 0) and wall height.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Bin {
    /// Inner corner with the smallest x and y (m).
    pub min: [f32; 2],
    /// Inner corner with the largest x and y (m).
    pub max: [f32; 2],
    /// Height of the walls above the floor (m).
    pub wall_height: f32,
}

impl Bin {
    /// A typical picking tote: 0.50 x 0.40 m inside, walls 0.12 m high, corner at the origin.
    pub const TOTE: Bin = Bin {
        min: [0.0, 0.0],
        max: [0.5, 0.4],
        wall_height: 0.12,
    };

    /// Inner extent along x and y (m).
    pub fn size(&self) -> [f32; 2] {
        [self.max[0] - self.min[0], self.max[1] - self.min[1]]
    }

    /// True when the floor point `(x, y)` lies inside the inner rectangle grown by `margin`.
    pub fn contains_xy(&self, x: f32, y: f32, margin: f32) -> bool {
        x >= self.min[0] - margin
            && x <= self.max[0] + margin
            && y >= self.min[1] - margin
            && y <= self.max[1] + margin
    }

    pub(super) fn check(&self) -> Result<(), SceneError> {
        let corners = || self.min.iter().chain(&self.max);
        if !(corners().all(|v| v.is_finite()) && self.wall_height.is_finite()) {
            return Err(SceneError::DegenerateBin);
        }
        let [sx, sy] = self.size();
        let wall = self.wall_height > 0.0 && self.wall_height <= MAX_BIN_SIDE;
        if !(wall && sx <= MAX_BIN_SIDE && sy <= MAX_BIN_SIDE) {
            return Err(SceneError::DegenerateBin);
        }
        // Before the small-size check: far out, f32 rounding alone can make a bin degenerate.
        if corners().any(|v| v.abs() + OUTSIDE_TOLERANCE >= MAX_COORDINATE) {
            return Err(SceneError::BinTooFarFromOrigin);
        }
        if !(sx >= MIN_DIMENSION && sy >= MIN_DIMENSION) {
            return Err(SceneError::DegenerateBin);
        }
        Ok(())
    }
}
