//! Lens distortion in OpenCV's model (the one PhoXi calibrations are given in): radial
//! k1..k6 (rational), tangential p1, p2 and thin prism s1..s4, on normalised image coordinates
//! x = (u - cx) / fx, y = (v - cy) / fy.
//!
//! Written here because the only crate with this model is OpenCV's binding, which needs a
//! system OpenCV; the model is a dozen lines and is checked against its forward formula.

/// Distortion coefficients; [`Distortion::NONE`] is an ideal pinhole.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
pub struct Distortion {
    /// Radial k1, k2, k3 (numerator) and k4, k5, k6 (denominator).
    pub k: [f64; 6],
    /// Tangential p1, p2.
    pub p: [f64; 2],
    /// Thin prism s1, s2, s3, s4.
    pub s: [f64; 4],
}

impl Default for Distortion {
    fn default() -> Self {
        Self::NONE
    }
}

/// Undistortion stops when a step moves the point less than this (normalised units; about
/// 1e-9 px at fx = 1122).
const CONVERGED: f64 = 1e-12;

/// Fixed-point iterations allowed; calibrated PhoXi lenses converge in under ten.
const MAX_ITERATIONS: usize = 50;

impl Distortion {
    /// No distortion.
    pub const NONE: Self = Self {
        k: [0.0; 6],
        p: [0.0; 2],
        s: [0.0; 4],
    };

    /// From OpenCV's coefficient vector (k1, k2, p1, p2[, k3[, k4, k5, k6[, s1, s2, s3, s4[,
    /// tx, ty]]]]): 4, 5, 8, 12 or 14 values, all finite. The tilted-sensor terms tx, ty must be
    /// zero (Scheimpflug optics are not modelled).
    pub fn from_opencv(c: &[f64]) -> Result<Self, String> {
        if !matches!(c.len(), 0 | 4 | 5 | 8 | 12 | 14) {
            return Err(format!(
                "{} distortion coefficients: OpenCV's model has 4, 5, 8, 12 or 14",
                c.len()
            ));
        }
        if let Some(v) = c.iter().find(|v| !v.is_finite()) {
            return Err(format!("distortion coefficient {v} is not finite"));
        }
        if c.len() == 14 && (c[12] != 0.0 || c[13] != 0.0) {
            return Err(format!(
                "tilted-sensor distortion (tx = {}, ty = {}) is not supported",
                c[12], c[13]
            ));
        }
        let at = |i: usize| c.get(i).copied().unwrap_or(0.0);
        Ok(Self {
            k: [at(0), at(1), at(4), at(5), at(6), at(7)],
            p: [at(2), at(3)],
            s: [at(8), at(9), at(10), at(11)],
        })
    }

    /// True for an ideal pinhole (every coefficient zero).
    pub fn is_none(&self) -> bool {
        *self == Self::NONE
    }

    /// Where the lens images the undistorted normalised point (x, y): OpenCV's forward model.
    pub fn distort(&self, x: f64, y: f64) -> (f64, f64) {
        let (numerator, denominator) = self.radial(x, y);
        let radial = numerator / denominator;
        let (dx, dy) = self.shift(x, y);
        (x * radial + dx, y * radial + dy)
    }

    /// Numerator and denominator of the rational radial factor at (x, y).
    fn radial(&self, x: f64, y: f64) -> (f64, f64) {
        let [k1, k2, k3, k4, k5, k6] = self.k;
        let r2 = x * x + y * y;
        (
            1.0 + ((k3 * r2 + k2) * r2 + k1) * r2,
            1.0 + ((k6 * r2 + k5) * r2 + k4) * r2,
        )
    }

    /// The tangential and thin-prism shift at (x, y).
    fn shift(&self, x: f64, y: f64) -> (f64, f64) {
        let [p1, p2] = self.p;
        let [s1, s2, s3, s4] = self.s;
        let r2 = x * x + y * y;
        (
            2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x) + s1 * r2 + s2 * r2 * r2,
            p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y + s3 * r2 + s4 * r2 * r2,
        )
    }

    /// The undistorted normalised point the lens images at (xd, yd), by OpenCV's fixed-point
    /// iteration run to convergence; `None` where it does not converge (far outside the
    /// calibrated field, where the model folds over).
    pub fn undistort(&self, xd: f64, yd: f64) -> Option<(f64, f64)> {
        if self.is_none() {
            return Some((xd, yd));
        }
        let (mut x, mut y) = (xd, yd);
        for _ in 0..MAX_ITERATIONS {
            let (numerator, denominator) = self.radial(x, y);
            let inverse_radial = denominator / numerator;
            if !(inverse_radial.is_finite() && inverse_radial > 0.0) {
                return None;
            }
            let (dx, dy) = self.shift(x, y);
            let nx = (xd - dx) * inverse_radial;
            let ny = (yd - dy) * inverse_radial;
            let step = (nx - x).abs().max((ny - y).abs());
            (x, y) = (nx, ny);
            if step < CONVERGED {
                let (rx, ry) = self.distort(x, y);
                // A fixed point of the iteration that does not reproduce (xd, yd) is a fold.
                return ((rx - xd).abs().max((ry - yd).abs()) < 1e-9).then_some((x, y));
            }
        }
        None
    }
}
