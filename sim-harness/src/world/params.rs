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
    /// Penetration the solver leaves uncorrected, metres.
    pub allowed_linear_error: f32,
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
    /// Largest displacement of any point of an object over a still window, metres (bounded by
    /// its centre's displacement plus its rotation angle times its bounding radius).
    pub still_tolerance: f32,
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
            allowed_linear_error: 2e-4,
            gravity: 9.81,
            bin_friction: 0.5,
            rest_linear_speed: 1e-2,
            rest_angular_speed: 1e-1,
            rest_steps: 12,
            // 0.25 s and 1 mm: a body rocking in place in a sub-millimetre limit cycle of the
            // soft contacts (held-out meshes, see the README) is at rest; a push, a slide or a
            // topple moves more than 1 mm in 0.25 s.
            still_window_steps: 60,
            still_tolerance: 1e-3,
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
            && pos(self.allowed_linear_error)
            && self.gravity.is_finite()
            && self.bin_friction.is_finite()
            && self.bin_friction >= 0.0
            && pos(self.rest_linear_speed)
            && pos(self.rest_angular_speed)
            && self.sleep_time > 0.0
            && pos(self.still_tolerance)
        {
            Ok(())
        } else {
            Err(SimError::InvalidParameter(format!(
                "{self:?}: dt must be in (0, 0.05] s, iterations >= 1, thresholds and sleep time > 0"
            )))
        }
    }

    pub(super) fn integration(&self) -> IntegrationParameters {
        IntegrationParameters {
            dt: self.dt,
            num_solver_iterations: self.solver_iterations,
            normalized_allowed_linear_error: self.allowed_linear_error,
            friction_model: FrictionModel::Coulomb,
            ..IntegrationParameters::default()
        }
    }
}
