//! Physics settings of a [`super::World`].

use rapier3d::prelude::*;

use crate::error::SimError;

/// Physics settings. Defaults as stated in the [`super`] module doc.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimParams {
    /// Time step, seconds.
    pub dt: f32,
    /// Solver iterations per step.
    pub solver_iterations: usize,
    /// Projected Gauss-Seidel passes in each of them (rapier's `num_internal_pgs_iterations`).
    pub pgs_iterations: usize,
    /// Penetration the solver leaves uncorrected, metres.
    pub allowed_linear_error: f32,
    /// Natural frequency of the contacts' spring-like softness, Hz (rapier's
    /// `contact_softness`).
    pub contact_frequency: f32,
    /// Damping ratio of the contacts' softness (rapier's default 5).
    pub contact_damping_ratio: f32,
    /// Each of a body's n floor contacts is made (1 + load / weight) (m / m_eff) / n times
    /// stiffer (never softer), up to this factor: the load being what other bodies press it
    /// down with and m_eff the contact's effective mass, so a light object carrying a heavy one,
    /// or a body resting on a thin arm far from its centre of mass, sinks about as deep as a
    /// compact body under its own weight (`world::floor`); 1 leaves rapier's softness relative
    /// to each contact's effective mass.
    pub floor_max_stiffening: f32,
    /// The pusher's contacts are made this many times stiffer than rapier's softness
    /// relative to the touched body's effective mass (`world::floor`); 1 leaves rapier's.
    pub pusher_stiffening: f32,
    /// The pusher's contacts with objects push along the floor only: while it moves level, a
    /// pusher-object contact whose normal is steeper than 37 degrees above level takes the
    /// pusher's horizontal direction of motion as its normal (`world::floor`), so a piece
    /// reaching under the fingertips is pushed along instead of pressed into the floor, as pybullet
    /// (the paper's simulator) pushes it from the same states. On by default; off: rapier's
    /// normals, under which the pusher sinks millimetres into such a piece and stalls
    /// (VALIDATE.md, "The same pushes in pybullet").
    pub pusher_level_normals: bool,
    /// The pusher rises free of the objects: while it moves straight up, its contacts with
    /// objects are dropped (`world::floor`). After a push rapier's kinematic pusher rests
    /// millimetres inside the target (soft contacts, and pieces under the fingertips driven
    /// along by the level normals), and rising from there lifts or tips the target by that
    /// overlap, which a rigid finger at rest against a part does not have: targets carried
    /// past the promised travel were lifted off the floor by up to 104 mm, or tipped back behind
    /// their start (VALIDATE.md, "Released"). On by default; off: rapier's contacts while rising.
    pub pusher_free_raise: bool,
    /// Gravity along -z, m/s^2.
    pub gravity: f32,
    /// Friction of floor and walls (combined with an object's by averaging).
    pub bin_friction: f32,
    /// An object is at rest below this speed, m/s ...
    pub rest_linear_speed: f32,
    /// ... and this angular speed, rad/s.
    pub rest_angular_speed: f32,
    /// Settled: every object at rest (or asleep) for this many consecutive steps.
    pub rest_steps: usize,
    /// Also settled: over a window of this many steps, every object that moved above the rest
    /// speeds stayed within `still_tolerance` of where it was at the window's start (then
    /// those objects are put to sleep in place). 0 turns the rule off.
    pub still_window_steps: usize,
    /// Largest displacement of an object's centre from where it was at a still window's start,
    /// metres ...
    pub still_tolerance: f32,
    /// ... and largest rotation from its orientation there, radians.
    pub still_angle: f32,
    /// Cap on steps when settling, after which objects still moving are reported.
    pub max_settle_steps: usize,
    /// Seconds an object must stay below the rest speeds before it is put to sleep;
    /// `f32::INFINITY` never sleeps.
    pub sleep_time: f32,
}

impl Default for SimParams {
    fn default() -> Self {
        Self {
            dt: 1.0 / 240.0,
            solver_iterations: 10,
            pgs_iterations: 1,
            allowed_linear_error: 2e-4,
            // rapier's default 30 Hz. rapier's contact softness is a spring relative to each
            // body's own mass (stiffness m (2 pi f)^2), so a light object under a heavy one
            // sinks in proportion to the load over its own weight: a 5 g tile under a 100 g
            // cube rests 2.5 mm inside the floor at 30 Hz, 0.8 mm at 120 Hz (`tests/push.rs`).
            // 120 Hz is not the default: with it a box pushed into a wall at 1 cm tips over
            // (unless the pusher backs off on the stall), 98 of 100 heaps settle and stalls are
            // 4x as many (README, "Contact stiffness and sinking").
            contact_frequency: 30.0,
            contact_damping_ratio: 5.0,
            // 30: a 5 g tile under a 100 g cube (factor 21 by load) rests 0.6 mm deep instead
            // of 2.5 mm (`tests/push.rs`); more changed nothing measured (README, "Contact
            // stiffness and sinking").
            floor_max_stiffening: 30.0,
            pusher_stiffening: 1.0,
            // pybullet's verdict on 94 of 94 replayed pushes, rapier's normals' on 71
            // (VALIDATE.md, "The same pushes in pybullet").
            pusher_level_normals: true,
            // With `PushParams::hold_before_raise`: 26 -> 13 travel breaks on 4,545 seen
            // validate pushes, 15 -> 5 on 4,551 fresh ones (VALIDATE.md, "Released").
            pusher_free_raise: true,
            gravity: 9.81,
            bin_friction: 0.5,
            rest_linear_speed: 1e-2,
            rest_angular_speed: 1e-1,
            rest_steps: 12,
            // 0.25 s, 1 mm and 5 degrees: a body rocking in place in a limit cycle of the soft
            // contacts (centre within 0.8 mm, turning back and forth by up to 4 degrees at up
            // to 6 rad/s; held-out meshes, see the README) is at rest; a push, a slide or a
            // roll moves the centre more than 1 mm in 0.25 s, a topple turns more than 5 degrees.
            still_window_steps: 60,
            still_tolerance: 1e-3,
            still_angle: 5.0_f32.to_radians(),
            max_settle_steps: 240 * 6,
            // 60 steps: long enough that an object balanced on an edge starts to tip before it
            // could sleep (0.1 s changed no heap's outcome but is within 2x of a tip's onset).
            sleep_time: 0.25,
        }
    }
}

impl SimParams {
    /// Checks ranges (positive time step and thresholds, at least one iteration).
    pub fn check(&self) -> Result<(), SimError> {
        let pos = |v: f32| v.is_finite() && v > 0.0;
        if pos(self.dt)
            && self.dt <= 0.05
            && self.solver_iterations >= 1
            && self.pgs_iterations >= 1
            && pos(self.allowed_linear_error)
            && pos(self.contact_frequency)
            && pos(self.contact_damping_ratio)
            && self.floor_max_stiffening.is_finite()
            && self.floor_max_stiffening >= 1.0
            && self.pusher_stiffening.is_finite()
            && self.pusher_stiffening >= 1.0
            && self.gravity.is_finite()
            && self.bin_friction.is_finite()
            && self.bin_friction >= 0.0
            && pos(self.rest_linear_speed)
            && pos(self.rest_angular_speed)
            && self.sleep_time > 0.0
            && pos(self.still_tolerance)
            && pos(self.still_angle)
        {
            Ok(())
        } else {
            Err(SimError::InvalidParameter(format!(
                "{self:?}: dt must be in (0, 0.05] s, iterations >= 1, thresholds and sleep time > 0, \
                 floor stiffening >= 1"
            )))
        }
    }

    pub(super) fn integration(&self) -> IntegrationParameters {
        IntegrationParameters {
            dt: self.dt,
            num_solver_iterations: self.solver_iterations,
            num_internal_pgs_iterations: self.pgs_iterations,
            normalized_allowed_linear_error: self.allowed_linear_error,
            friction_model: FrictionModel::Coulomb,
            contact_softness: SpringCoefficients {
                natural_frequency: self.contact_frequency,
                damping_ratio: self.contact_damping_ratio,
            },
            ..IntegrationParameters::default()
        }
    }
}
