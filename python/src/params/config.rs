//! The planning configuration, checked by the core when built, and the planner it gives.

use pyo3::prelude::*;

use super::{Proximity, TargetAtWall};
use crate::errors;

/// Planning parameters (metres, radians): every field of the core's `Config` as a keyword,
/// defaulting to the core's value. Checked when built: a field out of range raises
/// `budge.ConfigError` naming it.
#[pyclass(frozen, module = "budge", from_py_object)]
#[derive(Clone, Debug)]
pub struct Config {
    pub(crate) planner: budge::Planner,
    config: budge::Config,
}

fn check_config(config: budge::Config) -> PyResult<Config> {
    let planner = budge::Planner::new(config).map_err(|e| {
        // The words of `budge plan` (`CliError::Config`).
        errors::ConfigError::new_err(format!("planner configuration refused: {e}"))
    })?;
    Ok(Config { planner, config })
}

pub(crate) fn default_planner() -> PyResult<budge::Planner> {
    Ok(check_config(budge::Config::default())?.planner)
}

pub(crate) fn planner_of(config: Option<&Config>) -> PyResult<budge::Planner> {
    match config {
        Some(c) => Ok(c.planner),
        None => default_planner(),
    }
}

#[pymethods]
impl Config {
    #[new]
    #[pyo3(signature = (
        *,
        proximity = Proximity::from(budge::Config::default().proximity),
        target_at_wall = TargetAtWall::from(budge::Config::default().target_at_wall),
        push_length = budge::Config::default().push_length,
        max_push_length = budge::Config::default().max_push_length,
        min_push_travel = budge::Config::default().min_push_travel,
        standoff = budge::Config::default().standoff,
        collision_margin = budge::Config::default().collision_margin,
        push_height_fraction = budge::Config::default().push_height_fraction,
        min_push_height = budge::Config::default().min_push_height,
        max_push_height = budge::Config::default().max_push_height,
        free_space_grid = budge::Config::default().free_space_grid,
        free_space_refinements = budge::Config::default().free_space_refinements,
        free_space_lambda = budge::Config::default().free_space_lambda,
        clearance_directions = budge::Config::default().clearance_directions,
        search_directions = budge::Config::default().search_directions,
        min_backward_clearance = budge::Config::default().min_backward_clearance,
        cluster_link_gap = budge::Config::default().cluster_link_gap,
        max_cluster_size = budge::Config::default().max_cluster_size,
        quasi_random_attempts = budge::Config::default().quasi_random_attempts,
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        proximity: Proximity,
        target_at_wall: TargetAtWall,
        push_length: f32,
        max_push_length: f32,
        min_push_travel: f32,
        standoff: f32,
        collision_margin: f32,
        push_height_fraction: f32,
        min_push_height: f32,
        max_push_height: f32,
        free_space_grid: u16,
        free_space_refinements: u16,
        free_space_lambda: f32,
        clearance_directions: u16,
        search_directions: u16,
        min_backward_clearance: f32,
        cluster_link_gap: f32,
        max_cluster_size: u16,
        quasi_random_attempts: u16,
    ) -> PyResult<Self> {
        check_config(budge::Config {
            proximity: proximity.into(),
            target_at_wall: target_at_wall.into(),
            push_length,
            max_push_length,
            min_push_travel,
            standoff,
            collision_margin,
            push_height_fraction,
            min_push_height,
            max_push_height,
            free_space_grid,
            free_space_refinements,
            free_space_lambda,
            clearance_directions,
            search_directions,
            min_backward_clearance,
            cluster_link_gap,
            max_cluster_size,
            quasi_random_attempts,
        })
    }

    /// Distance model for "closest objects" and free-space points.
    #[getter]
    fn proximity(&self) -> Proximity {
        self.config.proximity.into()
    }
    /// Whether pushes stop the target short of the walls.
    #[getter]
    fn target_at_wall(&self) -> TargetAtWall {
        self.config.target_at_wall.into()
    }
    /// Travel past first contact with the target, m.
    #[getter]
    fn push_length(&self) -> f32 {
        self.config.push_length
    }
    /// Longest free-space push, m.
    #[getter]
    fn max_push_length(&self) -> f32 {
        self.config.max_push_length
    }
    /// Shortest travel past contact for a push to count, m.
    #[getter]
    fn min_push_travel(&self) -> f32 {
        self.config.min_push_travel
    }
    /// Gap between the lowered pusher and the target's footprint, m.
    #[getter]
    fn standoff(&self) -> f32 {
        self.config.standoff
    }
    /// Clearance the lowered pusher keeps from footprints and walls, m.
    #[getter]
    fn collision_margin(&self) -> f32 {
        self.config.collision_margin
    }
    /// Push height as a fraction of the target's top height.
    #[getter]
    fn push_height_fraction(&self) -> f32 {
        self.config.push_height_fraction
    }
    /// Lowest push height, m.
    #[getter]
    fn min_push_height(&self) -> f32 {
        self.config.min_push_height
    }
    /// Highest push height, m.
    #[getter]
    fn max_push_height(&self) -> f32 {
        self.config.max_push_height
    }
    /// Points per side of the free-space coarse grid.
    #[getter]
    fn free_space_grid(&self) -> u16 {
        self.config.free_space_grid
    }
    /// Free-space refinement passes.
    #[getter]
    fn free_space_refinements(&self) -> u16 {
        self.config.free_space_refinements
    }
    /// Free-space penalty λ on the squared distance from the object, 1/m.
    #[getter]
    fn free_space_lambda(&self) -> f32 {
        self.config.free_space_lambda
    }
    /// Directions the maximum-clearance-ratio policy tries.
    #[getter]
    fn clearance_directions(&self) -> u16 {
        self.config.clearance_directions
    }
    /// Directions the free-space policy searches when the ideal one is blocked.
    #[getter]
    fn search_directions(&self) -> u16 {
        self.config.search_directions
    }
    /// Floor on the backward clearance of the clearance ratio, m.
    #[getter]
    fn min_backward_clearance(&self) -> f32 {
        self.config.min_backward_clearance
    }
    /// Cluster diffusion: footprints closer than this gap link, m.
    #[getter]
    fn cluster_link_gap(&self) -> f32 {
        self.config.cluster_link_gap
    }
    /// Cluster diffusion: objects per cluster.
    #[getter]
    fn max_cluster_size(&self) -> u16 {
        self.config.max_cluster_size
    }
    /// Quasi-random baseline: draws before giving up.
    #[getter]
    fn quasi_random_attempts(&self) -> u16 {
        self.config.quasi_random_attempts
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.config == other.config
    }

    fn __repr__(&self) -> String {
        format!("budge.{:?}", self.config)
    }
}
