//! Small 2D helpers shared by the planning modules (bin frame, metres).

#[cfg(test)]
use nalgebra::{Complex, Isometry2, Translation2, UnitComplex};
use nalgebra::{Point2, Vector2};

pub(crate) type V2 = Vector2<f32>;
pub(crate) type P2 = Point2<f32>;

/// Lengths below this are treated as zero (metres); far below any sensor resolution.
pub(crate) const LENGTH_EPS: f32 = 1.0e-6;

pub(crate) fn xy(a: [f32; 3]) -> V2 {
    V2::new(a[0], a[1])
}

/// Euclidean length through `libm`, the same bits on every target.
pub(crate) fn norm(v: V2) -> f32 {
    libm::sqrtf(v.x * v.x + v.y * v.y)
}

/// `v / |v|`, or `None` when `v` is shorter than [`LENGTH_EPS`].
pub(crate) fn unit(v: V2) -> Option<V2> {
    let n = norm(v);
    if n > LENGTH_EPS && n.is_finite() {
        Some(V2::new(v.x / n, v.y / n))
    } else {
        None
    }
}

/// Counter-clockwise perpendicular.
pub(crate) fn perp(v: V2) -> V2 {
    V2::new(-v.y, v.x)
}

/// Unit vector at `angle` radians from +x, through `libm`.
pub(crate) fn direction(angle: f32) -> V2 {
    V2::new(libm::cosf(angle), libm::sinf(angle))
}

/// Rotates `v` by `angle` radians counter-clockwise.
pub(crate) fn rotate(v: V2, angle: f32) -> V2 {
    let (s, c) = (libm::sinf(angle), libm::cosf(angle));
    V2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// Pose whose local +x axis is the unit vector `dir`, built without trigonometry.
#[cfg(test)]
pub(crate) fn pose(centre: V2, dir: V2) -> Isometry2<f32> {
    Isometry2::from_parts(
        Translation2::new(centre.x, centre.y),
        UnitComplex::new_unchecked(Complex::new(dir.x, dir.y)),
    )
}

/// `v` limited to `lo..=hi`. Unlike `f32::clamp` it has no assertion (and so no panic
/// branch) for `lo > hi`; callers pass checked bounds.
pub(crate) fn clamp(v: f32, lo: f32, hi: f32) -> f32 {
    v.max(lo).min(hi)
}

/// Cosine of the angle between two unit vectors, limited to [-1, 1].
pub(crate) fn cosine(a: V2, b: V2) -> f32 {
    clamp(a.dot(&b), -1.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_vector_of_exactly_the_length_tolerance_has_no_direction() {
        let v = V2::new(LENGTH_EPS, 0.0);
        assert_eq!(norm(v), LENGTH_EPS);
        assert_eq!(unit(v), None);
        assert_eq!(unit(V2::new(3.0, 4.0)), Some(V2::new(0.6, 0.8)));
        assert_eq!(unit(V2::new(f32::INFINITY, 0.0)), None);
    }

    #[test]
    fn rotation_by_hand() {
        let quarter = core::f32::consts::FRAC_PI_2;
        let r = rotate(V2::new(2.0, 1.0), quarter);
        assert!((r - V2::new(-1.0, 2.0)).norm() < 1e-6, "{r:?}");
        let r = rotate(V2::new(2.0, 0.0), -quarter);
        assert!((r - V2::new(0.0, -2.0)).norm() < 1e-6, "{r:?}");
    }

    #[test]
    fn cosines_by_hand_and_limited_to_one() {
        let x = V2::new(1.0, 0.0);
        assert_eq!(cosine(x, V2::new(0.0, 1.0)), 0.0);
        assert_eq!(cosine(x, -x), -1.0);
        assert!((cosine(V2::new(0.6, 0.8), V2::new(0.8, 0.6)) - 0.96).abs() < 1e-6);
        // Unit vectors rounded a little long: the product passes 1 and is limited to it.
        let long = V2::new(1.000_001, 0.0);
        assert_eq!(cosine(long, long), 1.0);
        assert_eq!(cosine(long, -long), -1.0);
    }
}
