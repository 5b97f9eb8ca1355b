//! The push metrics of §IV that need no simulator, and the push-or-grasp rule of §III-C.
//!
//! Grasp qualities come from an oracle (in simulation, `budge-sim`'s robust wrench analysis);
//! these functions only combine them, so firmware and the study compute them identically.

use core::fmt;

use crate::scene::Bin;

/// Why a metric cannot be computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum MetricError {
    /// No objects: the mean separation is undefined.
    NoObjects,
    /// A centroid or separation is NaN or infinite.
    NonFinite {
        /// Index of the offending value in its input.
        index: usize,
    },
    /// A separation is negative.
    NegativeSeparation,
    /// A grasp quality or reward lies outside [0, 1].
    QualityOutOfRange,
}

impl fmt::Display for MetricError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoObjects => f.write_str("no objects to measure"),
            Self::NonFinite { index } => write!(f, "value {index} is not finite"),
            Self::NegativeSeparation => f.write_str("a mean separation is negative"),
            Self::QualityOutOfRange => f.write_str("a grasp quality lies outside [0, 1]"),
        }
    }
}

impl core::error::Error for MetricError {}

/// Mean object separation D of §IV-A (m):
///
/// `D = (Σ_{i<j} |o_i - o_j| + Σ_i min_{b ∈ B} |o_i - b|) / (C(n, 2) + n)`
///
/// with `o` the object centroids (bin frame, metres) and `B` the four walls; the distance
/// from a centroid to a wall is its horizontal distance to the wall's plane. Work: `n²/2`
/// distances.
pub fn mean_separation(centroids: &[[f32; 3]], bin: &Bin) -> Result<f32, MetricError> {
    if centroids.is_empty() {
        return Err(MetricError::NoObjects);
    }
    if let Some(index) = centroids
        .iter()
        .position(|c| !c.iter().all(|v| v.is_finite()))
    {
        return Err(MetricError::NonFinite { index });
    }
    let mut total = 0.0f32;
    for (i, a) in centroids.iter().enumerate() {
        for b in centroids.iter().skip(i + 1) {
            let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
            total += libm::sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        }
        let walls = [
            a[0] - bin.min[0],
            bin.max[0] - a[0],
            a[1] - bin.min[1],
            bin.max[1] - a[1],
        ];
        total += walls.iter().map(|w| w.abs()).fold(f32::INFINITY, f32::min);
    }
    let n = centroids.len() as f32;
    Ok(total / (0.5 * n * (n - 1.0) + n))
}

/// Mean object separation gain ΔD = (D1 - D0) / max(D0, D1) of §IV-A, in [-1, 1]; 0 when
/// both separations are 0.
pub fn separation_gain(d0: f32, d1: f32) -> Result<f32, MetricError> {
    for (index, d) in [d0, d1].into_iter().enumerate() {
        if !d.is_finite() {
            return Err(MetricError::NonFinite { index });
        }
        if d < 0.0 {
            return Err(MetricError::NegativeSeparation);
        }
    }
    let scale = d0.max(d1);
    Ok(if scale > 0.0 { (d1 - d0) / scale } else { 0.0 })
}

fn quality(q: f32) -> Result<f32, MetricError> {
    if (0.0..=1.0).contains(&q) {
        Ok(q)
    } else {
        Err(MetricError::QualityOutOfRange)
    }
}

/// A grasp quality gain ΔQ* = Q*_1 - Q*_0 of §IV-B..D, in [-1, 1].
pub fn quality_gain(q0: f32, q1: f32) -> Result<f32, MetricError> {
    Ok(quality(q1)? - quality(q0)?)
}

/// The best grasp qualities of one state (probabilities in [0, 1]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct BestQualities {
    /// Q*_j, best parallel-jaw grasp quality.
    pub parallel_jaw: f32,
    /// Q*_s, best suction grasp quality.
    pub suction: f32,
}

impl BestQualities {
    /// Q*_o = max(Q*_j, Q*_s) of §IV-D.
    pub fn overall(&self) -> f32 {
        self.parallel_jaw.max(self.suction)
    }
}

/// The three grasp quality gains of a push (§IV-B, C, D).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct QualityGains {
    /// ΔQ*_j.
    pub parallel_jaw: f32,
    /// ΔQ*_s.
    pub suction: f32,
    /// ΔQ*_o.
    pub overall: f32,
}

/// ΔQ*_j, ΔQ*_s and ΔQ*_o between the states before and after a push.
pub fn quality_gains(
    before: BestQualities,
    after: BestQualities,
) -> Result<QualityGains, MetricError> {
    Ok(QualityGains {
        parallel_jaw: quality_gain(before.parallel_jaw, after.parallel_jaw)?,
        suction: quality_gain(before.suction, after.suction)?,
        overall: quality_gain(before.overall(), after.overall())?,
    })
}

/// The push-or-grasp rule of §III-C over the two-step horizon t = 0, 1.
///
/// `Ψp ≈ Q(u*_g,1, x_p,1)`: a push earns nothing now, then the best grasp after it.
/// `Ψg ≈ R(u_g,0, x_0) + Q(u*_g,1, x_g,1)`: the grasp's reward now (0 or 1 when observed, or
/// its success probability when planning), then the best grasp after it.
/// Returns `true` when the push is preferred, `Ψp > Ψg`.
pub fn prefer_push(
    quality_after_push: f32,
    grasp_reward_now: f32,
    quality_after_grasp: f32,
) -> Result<bool, MetricError> {
    let psi_push = quality(quality_after_push)?;
    let psi_grasp = quality(grasp_reward_now)? + quality(quality_after_grasp)?;
    Ok(psi_push > psi_grasp)
}

#[cfg(test)]
mod tests {
    use super::*;

    const BIN: Bin = Bin::TOTE;

    #[test]
    fn separation_of_two_objects_by_hand() {
        // 0.3 m apart; nearest walls 0.1 m (left one) and 0.1 m (right one).
        let d = mean_separation(&[[0.1, 0.2, 0.0], [0.4, 0.2, 0.0]], &BIN).unwrap();
        assert!((d - (0.3 + 0.1 + 0.1) / 3.0).abs() < 1e-7);
        let one = mean_separation(&[[0.1, 0.15, 0.0]], &BIN).unwrap();
        assert!((one - 0.1).abs() < 1e-7);
    }

    #[test]
    fn separation_counts_height() {
        // One object stacked 0.4 m above the other (a 3-4-5 triangle with 0.3 m across):
        // the pair is 0.5 m apart, the walls still 0.1 m from each.
        let d = mean_separation(&[[0.1, 0.2, 0.0], [0.4, 0.2, 0.4]], &BIN).unwrap();
        assert!((d - (0.5 + 0.1 + 0.1) / 3.0).abs() < 1e-7, "{d}");
        // A ΔD that only height produces.
        let flat = mean_separation(&[[0.2, 0.2, 0.0], [0.2, 0.2, 0.0]], &BIN).unwrap();
        let raised = mean_separation(&[[0.2, 0.2, 0.0], [0.2, 0.2, 0.09]], &BIN).unwrap();
        assert!((raised - flat - 0.03).abs() < 1e-7, "{flat} {raised}");
        assert!(separation_gain(flat, raised).unwrap() > 0.0);
    }

    #[test]
    fn separation_in_a_bin_off_the_origin_by_hand() {
        // Each object nearest a different wall; the second 1 cm past the +x wall (a centroid
        // of points within the tolerance), so its wall distance is |−0.01|.
        let bin = Bin {
            min: [-0.3, 0.2],
            max: [0.4, 0.7],
            wall_height: 0.12,
        };
        let centroids = [
            [0.0, 0.3, 0.05],   // 0.1 from the -y wall
            [0.41, 0.5, 0.0],   // 0.01 past the +x wall
            [-0.25, 0.45, 0.1], // 0.05 from the -x wall
            [0.1, 0.66, 0.02],  // 0.04 from the +y wall
        ];
        // The six pair distances in 3D, worked out in f64.
        let pairs = [
            0.458_911_756, // 0-1
            0.295_803_989, // 0-2
            0.374_833_296, // 0-3
            0.669_402_719, // 1-2
            0.349_428_104, // 1-3
            0.415_932_687, // 2-3
        ];
        let walls = 0.1 + 0.01 + 0.05 + 0.04;
        let expected = (pairs.iter().sum::<f64>() + walls) / (6.0 + 4.0);
        let d = mean_separation(&centroids, &bin).unwrap();
        assert!((f64::from(d) - expected).abs() < 2e-6, "{d} {expected}");
    }

    #[test]
    fn gains_and_rule() {
        assert_eq!(separation_gain(0.1, 0.2), Ok(0.5));
        assert_eq!(separation_gain(0.2, 0.1), Ok(-0.5));
        assert_eq!(separation_gain(0.0, 0.0), Ok(0.0));
        let g = quality_gains(
            BestQualities {
                parallel_jaw: 0.2,
                suction: 0.5,
            },
            BestQualities {
                parallel_jaw: 0.75,
                suction: 0.25,
            },
        )
        .unwrap();
        assert_eq!(g.parallel_jaw, 0.55);
        assert_eq!(g.suction, -0.25);
        assert_eq!(g.overall, 0.25);
        // A failed grasp now (R = 0) followed by a poor state loses to a good push.
        assert_eq!(prefer_push(0.8, 0.0, 0.3), Ok(true));
        assert_eq!(prefer_push(0.8, 1.0, 0.3), Ok(false));
        assert_eq!(prefer_push(0.5, 0.0, 0.5), Ok(false));
    }

    #[test]
    fn errors_read_as_text() {
        extern crate alloc;
        use alloc::string::ToString;
        assert_eq!(MetricError::NoObjects.to_string(), "no objects to measure");
        assert_eq!(
            MetricError::NonFinite { index: 3 }.to_string(),
            "value 3 is not finite"
        );
        assert_eq!(
            MetricError::NegativeSeparation.to_string(),
            "a mean separation is negative"
        );
        assert_eq!(
            MetricError::QualityOutOfRange.to_string(),
            "a grasp quality lies outside [0, 1]"
        );
    }

    #[test]
    fn every_error_value() {
        assert_eq!(mean_separation(&[], &BIN), Err(MetricError::NoObjects));
        assert_eq!(
            mean_separation(&[[0.1, 0.1, 0.0], [f32::NAN, 0.0, 0.0]], &BIN),
            Err(MetricError::NonFinite { index: 1 })
        );
        assert_eq!(
            separation_gain(f32::INFINITY, 0.1),
            Err(MetricError::NonFinite { index: 0 })
        );
        assert_eq!(
            separation_gain(0.1, -0.1),
            Err(MetricError::NegativeSeparation)
        );
        assert_eq!(quality_gain(0.1, 1.1), Err(MetricError::QualityOutOfRange));
        assert_eq!(
            prefer_push(f32::NAN, 0.0, 0.0),
            Err(MetricError::QualityOutOfRange)
        );
    }
}
