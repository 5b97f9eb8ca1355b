//! What a scene accepts: the bounds every input coordinate and dimension is checked against.

/// How far (m) a cluster point may lie outside the bin's inner rectangle, or below the floor,
/// before the cluster is refused: sensor noise and segmentation leave points a few millimetres
/// into the walls.
pub const OUTSIDE_TOLERANCE: f32 = 0.005;

/// How far (m) above the walls a cluster point may lie: objects stick out of a full bin, but a
/// point half a metre above it is a frame or unit error.
pub const MAX_HEIGHT_ABOVE_WALLS: f32 = 0.5;

/// Largest accepted bin side (m). Beyond this the input is a unit error (millimetres).
pub const MAX_BIN_SIDE: f32 = 10.0;

/// Smallest accepted bin side and pusher dimension (m).
pub const MIN_DIMENSION: f32 = 0.001;

/// Finest spacing (m) an accepted coordinate is guaranteed: 0.01 mm. An `f32` loses absolute
/// precision as its magnitude grows (its spacing is 6.25 cm at 10⁶ m), so a bin far from the
/// origin would quietly quantise every push.
pub const COORDINATE_RESOLUTION: f32 = 1.0e-5;

/// Largest accepted magnitude (m) of a bin corner grown by [`OUTSIDE_TOLERANCE`]: below
/// 128 m the `f32` spacing is at most 2⁻¹⁷ m (7.6 µm), within [`COORDINATE_RESOLUTION`]; at
/// 128 m it doubles past it. Every accepted cluster point lies inside this range too.
pub const MAX_COORDINATE: f32 = 128.0;
