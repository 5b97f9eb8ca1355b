//! Parameters of the grasp oracle, with the values of Dex-Net 2.0 / 3.0 and the YuMi gripper.

use serde::{Deserialize, Serialize};

use crate::GraspError;

/// Contact model shared by both grippers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactConfig {
    /// Nominal Coulomb friction coefficient μ (Dex-Net: 0.5); each robust sample draws its own.
    pub friction: f32,
    /// Faces of the linearised friction cone of a jaw contact (Dex-Net: 8).
    pub cone_faces: usize,
    /// Radius of a finger's contact patch, metres. The soft-finger torsion limit is
    /// `|τ_n| ≤ (2/3)·patch_radius·μ·f_n`, a uniform-pressure disc.
    pub patch_radius: f32,
    /// Gravitational acceleration, m/s², along world −z.
    pub gravity: f32,
    /// A grasp resists when the scaled wrench residual is at most `residual_tolerance · m·g`.
    pub residual_tolerance: f64,
}

impl ContactConfig {
    /// The soft-finger torsion limit per newton of normal force at friction `mu`, metres:
    /// γ = (2/3)·patch_radius·μ.
    pub fn torsion_per_newton(&self, mu: f64) -> f64 {
        2.0 / 3.0 * f64::from(self.patch_radius) * mu
    }
}

impl Default for ContactConfig {
    fn default() -> Self {
        Self {
            friction: 0.5,
            cone_faces: 8,
            patch_radius: 0.005,
            gravity: 9.81,
            residual_tolerance: 1e-3,
        }
    }
}

/// The parallel-jaw gripper (Dex-Net 2.0 sampler, ABB YuMi smart-gripper dimensions).
///
/// Grasp frame: origin at the grasp centre (midpoint of the contacts), x along the jaw
/// axis, z along the approach (pointing into the object), y = z × x. Metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JawConfig {
    /// Widest opening between the finger pads, metres (YuMi: 0.05).
    pub max_opening: f32,
    /// Finger size across the jaw axis (grasp-frame y), metres.
    pub finger_width: f32,
    /// Finger size along the jaw axis (grasp-frame x), metres.
    pub finger_thickness: f32,
    /// Finger length along the approach (grasp-frame z), metres.
    pub finger_length: f32,
    /// How far the fingertips reach past the grasp centre along the approach, metres.
    pub tip_depth: f32,
    /// Palm size across the jaw axis (y) and along the approach (z), metres; its x size
    /// spans both open fingers.
    pub palm_width: f32,
    /// Palm height along the approach, metres.
    pub palm_height: f32,
    /// Length of the straight approach checked for collisions, metres.
    pub approach_distance: f32,
    /// Largest angle between the approach and straight down (world −z), radians. The
    /// approach is the most downward direction perpendicular to the jaw axis, so this is
    /// also the largest tilt of the jaw axis out of the horizontal plane.
    pub tilt_limit: f32,
    /// Candidate grasps sampled per object (paper §IV-B: 100).
    pub grasps_per_object: usize,
    /// Surface points tried per object before sampling gives up, as a multiple of
    /// `grasps_per_object`.
    pub attempts_per_grasp: usize,
    /// Largest normal force of one finger, newtons (YuMi smart gripper: 20 N).
    pub finger_force_limit: f32,
}

impl Default for JawConfig {
    fn default() -> Self {
        Self {
            max_opening: 0.05,
            finger_width: 0.02,
            finger_thickness: 0.008,
            finger_length: 0.03,
            tip_depth: 0.005,
            palm_width: 0.03,
            palm_height: 0.03,
            approach_distance: 0.10,
            tilt_limit: 20.0_f32.to_radians(),
            grasps_per_object: 100,
            attempts_per_grasp: 20,
            finger_force_limit: 20.0,
        }
    }
}

/// Ferrari–Canny ε of a parallel-jaw grasp (Dex-Net 2.0's `ferrari_canny_L1`), an opt-in
/// metric beside wrench resistance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FerrariCannyConfig {
    /// Soft-finger contacts: each finger also resists torsion about its normal (Dex-Net
    /// `soft_fingers: 1`). Without it a two-finger grasp cannot resist torque about the line
    /// through its contacts and ε = 0.
    pub soft_fingers: bool,
    /// Factor on torques (1/m) so that they compare with forces; `None` uses the object's
    /// length scale (largest distance of a vertex from the centre of mass), as wrench
    /// resistance does. Dex-Net's config sets 1000 for its metre-scaled meshes.
    pub torque_scaling: Option<f64>,
}

impl FerrariCannyConfig {
    /// Refuses a torque scaling that is not finite and positive.
    pub fn validate(&self) -> Result<(), GraspError> {
        match self.torque_scaling {
            Some(s) if !(s.is_finite() && s > 0.0) => Err(GraspError::BadConfig(
                "ferrari_canny.torque_scaling must be finite and positive",
            )),
            _ => Ok(()),
        }
    }
}

impl Default for FerrariCannyConfig {
    fn default() -> Self {
        Self {
            soft_fingers: true,
            torque_scaling: None,
        }
    }
}

/// What a grasp's perturbed trials are scored by.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "name", rename_all = "snake_case")]
pub enum QualityMetric {
    /// Fraction of trials in which bounded contact forces cancel the weight (Dex-Net 2.0's
    /// robust wrench resistance, Dex-Net 3.0's for suction): the study's metric.
    #[default]
    WrenchResistance,
    /// Mean Ferrari–Canny ε over the trials, 0 for a trial whose jaws miss or collide
    /// (Dex-Net 2.0's robust ε). Parallel-jaw grasps only: suction is not scored.
    FerrariCanny(FerrariCannyConfig),
}

impl QualityMetric {
    /// Whether this is the default, [`QualityMetric::WrenchResistance`].
    pub fn is_wrench_resistance(&self) -> bool {
        matches!(self, Self::WrenchResistance)
    }
}

/// The suction cup (Dex-Net 3.0 seal and ring-contact models).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SuctionConfig {
    /// Cup rim radius r, metres (Dex-Net 3.0: 7.5 mm).
    pub cup_radius: f32,
    /// Height of the cup cone from rim to apex, metres: the rest length of a cone spring
    /// is `sqrt(r² + h²)`.
    pub cup_height: f32,
    /// Rim points of the spring model (Dex-Net 3.0: 8).
    pub rim_points: usize,
    /// Largest stretch of any spring, as a fraction of its rest length (issue: 10 %).
    pub max_stretch: f32,
    /// Vacuum force V, newtons (Dex-Net 3.0: 250 N). It bounds the pull along the axis
    /// (f_z ≥ −V) and, through f_N = f_z + V, friction (√3|f_x|, √3|f_y| ≤ μ f_N) and torsion
    /// (√3|τ_z| ≤ r μ f_N). At 250 N these bind only for several-kilogram loads (tests
    /// `suction_friction_decides_...`, `suction_torsion_decides_...`); a physical cup of
    /// 7.5 mm radius at 80 kPa pulls ΔP·π r² ≈ 14 N. Kept at the paper's value.
    pub vacuum_force: f32,
    /// Material limit κ of the bending constraint `√2|τ_x| ≤ π r κ`, newtons.
    ///
    /// Units: τ is a torque (N·m) and r a length (m), so κ is a force: a bending moment per
    /// unit rim length (the ring's π r half-perimeter times κ is the largest moment). Dex-Net
    /// 3.0 quotes κ = 0.005 with the cup radius in millimetres and torques in N·m, i.e.
    /// 0.005 N·m/mm = 5 N: a bending limit of π·0.0075·5 ≈ 0.12 N·m. Read as 0.005 N in SI the
    /// limit would be 1.2·10⁻⁴ N·m and a top grasp on a 50 g object would fail 0.2 mm off
    /// its centre of mass, which Dex-Net 3.0's reported 98 % success on basic objects rules out.
    pub material_limit: f32,
    /// Radius of the tool shaft behind the cup, metres (collision only).
    pub shaft_radius: f32,
    /// Length of cup and shaft checked for collisions along the approach, metres.
    pub approach_distance: f32,
    /// Largest angle between the approach and straight down (world −z), radians.
    pub tilt_limit: f32,
    /// Candidate grasps sampled per object (paper §IV-C: 100).
    pub grasps_per_object: usize,
    /// Surface points tried per object, as a multiple of `grasps_per_object`.
    pub attempts_per_grasp: usize,
}

impl Default for SuctionConfig {
    fn default() -> Self {
        Self {
            cup_radius: 0.0075,
            cup_height: 0.015,
            rim_points: 8,
            max_stretch: 0.10,
            vacuum_force: 250.0,
            material_limit: 5.0,
            shaft_radius: 0.01,
            approach_distance: 0.10,
            tilt_limit: 30.0_f32.to_radians(),
            grasps_per_object: 100,
            attempts_per_grasp: 20,
        }
    }
}

/// Uncertainty of the robust quality. The default is Dex-Net's ([`RobustConfig::DEX_NET`]);
/// [`RobustConfig::SMALL_POSE_NOISE`] keeps this oracle's earlier, smaller pose noise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RobustConfig {
    /// Perturbation samples per grasp; the quality is the fraction that resists.
    pub samples: usize,
    /// Standard deviation of each component of the object's translation, metres.
    pub object_translation_sigma: f32,
    /// Standard deviation of each component of the object's rotation vector, radians.
    pub object_rotation_sigma: f32,
    /// Standard deviation of each component of the gripper's translation, metres.
    pub gripper_translation_sigma: f32,
    /// Standard deviation of each component of the gripper's rotation vector, radians.
    pub gripper_rotation_sigma: f32,
    /// Standard deviation of the friction coefficient around `ContactConfig::friction`.
    pub friction_sigma: f32,
    /// Smallest friction coefficient a sample may take (a normal draw can go negative).
    pub friction_min: f32,
}

impl RobustConfig {
    /// Dex-Net's robust-metric uncertainty (dex-net `test/config.yaml`, `robust_ferrari_canny`:
    /// `sigma_obj_trans` 0.01 m, `sigma_obj_rot` 0.01 rad, `sigma_grasp_trans` 0.005 m,
    /// `sigma_grasp_rot` 0.001 rad, `sigma_friction_coef` 0.1, `num_quality_samples` 25).
    pub const DEX_NET: Self = Self {
        samples: 25,
        object_translation_sigma: 0.010,
        object_rotation_sigma: 0.01,
        gripper_translation_sigma: 0.005,
        gripper_rotation_sigma: 0.001,
        friction_sigma: 0.1,
        friction_min: 0.05,
    };

    /// This oracle's earlier default: object 4 mm / 0.01 rad, gripper 3 mm / 0.01 rad, a
    /// 5 mm relative-pose error per axis, chosen because the 5 cm jaw leaves only 5 mm per
    /// side on a 4 cm object. Smaller noise raises every quality.
    pub const SMALL_POSE_NOISE: Self = Self {
        samples: 25,
        object_translation_sigma: 0.004,
        object_rotation_sigma: 0.01,
        gripper_translation_sigma: 0.003,
        gripper_rotation_sigma: 0.01,
        friction_sigma: 0.1,
        friction_min: 0.05,
    };
}

impl Default for RobustConfig {
    fn default() -> Self {
        Self::DEX_NET
    }
}

/// Proximity pruning of Algorithm 1 ("prune U using collision checking and proximity to other
/// grasps"): among the collision-free candidates of one object, in sampling order, a grasp is
/// dropped when a grasp kept before it is this close. A distance of 0 keeps every grasp.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ProximityConfig {
    /// Jaw grasps whose centres are within this distance of a kept one, metres, ...
    pub jaw_distance: f32,
    /// ... and whose axes are within this angle of its axis (either sense), radians.
    pub jaw_angle: f32,
    /// Suction grasps whose targets are within this distance of a kept one, metres, ...
    pub suction_distance: f32,
    /// ... and whose approaches are within this angle of its approach, radians.
    pub suction_angle: f32,
}

impl Default for ProximityConfig {
    /// 2 mm and 5°: well under the 5-10 mm pose noise of the robust samples, so a dropped grasp
    /// is a near copy of a kept one (its quality differs only by sampling noise), while the
    /// 100 samples of a small object's few faces lose their exact repeats.
    fn default() -> Self {
        Self {
            jaw_distance: 0.002,
            jaw_angle: 5.0_f32.to_radians(),
            suction_distance: 0.002,
            suction_angle: 5.0_f32.to_radians(),
        }
    }
}

/// Everything the oracle needs besides the scene and the seed.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct GraspConfig {
    /// Contact and gravity model.
    pub contact: ContactConfig,
    /// Parallel-jaw gripper.
    pub jaw: JawConfig,
    /// Suction cup.
    pub suction: SuctionConfig,
    /// Perturbations of the robust quality.
    pub robust: RobustConfig,
    /// Proximity pruning of near-duplicate grasps.
    #[serde(default)]
    pub proximity: ProximityConfig,
}

fn positive(v: f32, what: &'static str) -> Result<(), GraspError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(GraspError::BadConfig(what))
    }
}

fn non_negative(v: f32, what: &'static str) -> Result<(), GraspError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(GraspError::BadConfig(what))
    }
}

impl GraspConfig {
    /// Checks every parameter is finite and in range.
    pub fn validate(&self) -> Result<(), GraspError> {
        let c = &self.contact;
        positive(c.friction, "contact.friction must be > 0")?;
        if !(3..=64).contains(&c.cone_faces) {
            return Err(GraspError::BadConfig(
                "contact.cone_faces must be in 3..=64",
            ));
        }
        non_negative(c.patch_radius, "contact.patch_radius must be >= 0")?;
        positive(c.gravity, "contact.gravity must be > 0")?;
        if !(c.residual_tolerance.is_finite() && c.residual_tolerance > 0.0) {
            return Err(GraspError::BadConfig(
                "contact.residual_tolerance must be > 0",
            ));
        }
        let j = &self.jaw;
        positive(j.max_opening, "jaw.max_opening must be > 0")?;
        positive(j.finger_width, "jaw.finger_width must be > 0")?;
        positive(j.finger_thickness, "jaw.finger_thickness must be > 0")?;
        positive(j.finger_length, "jaw.finger_length must be > 0")?;
        non_negative(j.tip_depth, "jaw.tip_depth must be >= 0")?;
        if j.tip_depth >= j.finger_length {
            return Err(GraspError::BadConfig(
                "jaw.tip_depth must be shorter than jaw.finger_length",
            ));
        }
        positive(j.palm_width, "jaw.palm_width must be > 0")?;
        positive(j.palm_height, "jaw.palm_height must be > 0")?;
        non_negative(j.approach_distance, "jaw.approach_distance must be >= 0")?;
        if !(j.tilt_limit.is_finite()
            && (0.0..core::f32::consts::FRAC_PI_2).contains(&j.tilt_limit))
        {
            return Err(GraspError::BadConfig("jaw.tilt_limit must be in [0, π/2)"));
        }
        positive(j.finger_force_limit, "jaw.finger_force_limit must be > 0")?;
        let s = &self.suction;
        positive(s.cup_radius, "suction.cup_radius must be > 0")?;
        positive(s.cup_height, "suction.cup_height must be > 0")?;
        if !(3..=64).contains(&s.rim_points) {
            return Err(GraspError::BadConfig(
                "suction.rim_points must be in 3..=64",
            ));
        }
        positive(s.max_stretch, "suction.max_stretch must be > 0")?;
        positive(s.vacuum_force, "suction.vacuum_force must be > 0")?;
        non_negative(s.material_limit, "suction.material_limit must be >= 0")?;
        positive(s.shaft_radius, "suction.shaft_radius must be > 0")?;
        non_negative(
            s.approach_distance,
            "suction.approach_distance must be >= 0",
        )?;
        if !(s.tilt_limit.is_finite()
            && (0.0..core::f32::consts::FRAC_PI_2).contains(&s.tilt_limit))
        {
            return Err(GraspError::BadConfig(
                "suction.tilt_limit must be in [0, π/2)",
            ));
        }
        // Bounded work: at most 10⁴ candidates and 10⁶ attempts per object and gripper.
        for (n, k, what) in [
            (j.grasps_per_object, j.attempts_per_grasp, "jaw"),
            (s.grasps_per_object, s.attempts_per_grasp, "suction"),
        ] {
            if n > 10_000 || k == 0 || k > 100 {
                return Err(GraspError::BadConfig(match what {
                    "jaw" => "jaw: grasps_per_object <= 10000 and attempts_per_grasp in 1..=100",
                    _ => "suction: grasps_per_object <= 10000 and attempts_per_grasp in 1..=100",
                }));
            }
        }
        let r = &self.robust;
        if r.samples == 0 || r.samples > 10_000 {
            return Err(GraspError::BadConfig("robust.samples must be in 1..=10000"));
        }
        non_negative(
            r.object_translation_sigma,
            "robust.object_translation_sigma must be >= 0",
        )?;
        non_negative(
            r.object_rotation_sigma,
            "robust.object_rotation_sigma must be >= 0",
        )?;
        non_negative(
            r.gripper_translation_sigma,
            "robust.gripper_translation_sigma must be >= 0",
        )?;
        non_negative(
            r.gripper_rotation_sigma,
            "robust.gripper_rotation_sigma must be >= 0",
        )?;
        non_negative(r.friction_sigma, "robust.friction_sigma must be >= 0")?;
        positive(r.friction_min, "robust.friction_min must be > 0")?;
        let p = &self.proximity;
        non_negative(p.jaw_distance, "proximity.jaw_distance must be >= 0")?;
        non_negative(
            p.suction_distance,
            "proximity.suction_distance must be >= 0",
        )?;
        for (a, what) in [
            (p.jaw_angle, "proximity.jaw_angle must be in [0, π]"),
            (p.suction_angle, "proximity.suction_angle must be in [0, π]"),
        ] {
            if !(a.is_finite() && (0.0..=core::f32::consts::PI).contains(&a)) {
                return Err(GraspError::BadConfig(what));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_values_are_refused() {
        GraspConfig::default().validate().unwrap();
        let mut c = GraspConfig::default();
        c.jaw.max_opening = f32::NAN;
        assert!(matches!(c.validate(), Err(GraspError::BadConfig(_))));
        let mut c = GraspConfig::default();
        c.robust.samples = 0;
        assert!(c.validate().is_err());
        let mut c = GraspConfig::default();
        c.suction.tilt_limit = 2.0;
        assert!(c.validate().is_err());
    }
}
