//! The planner's parameters: `Bin`, `Pusher`, `Proximity`, `TargetAtWall`, `Policy` and `Config`,
//! each a frozen view of the core's type, checked by the core's own `check` when built.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use budge_host::plan::PolicyChoice;
use budge_host::scene_file::{BinSpec, PusherSpec};

use crate::errors;

/// The bin: inner floor rectangle from `min` to `max` (x, y) and the wall height, bin frame, metres.
#[pyclass(frozen, module = "budge", from_py_object)]
#[derive(Clone, Debug)]
pub struct Bin {
    pub(crate) spec: BinSpec,
}

#[pymethods]
impl Bin {
    /// `Bin(min, max, wall_height)`: corners (x, y) of the inner floor and the wall height, metres.
    #[new]
    fn new(min: [f32; 2], max: [f32; 2], wall_height: f32) -> Self {
        Self {
            spec: BinSpec::new(min, max, wall_height),
        }
    }

    /// Lower corner (x, y) of the inner floor, metres.
    #[getter]
    fn min(&self) -> (f32, f32) {
        (self.spec.min[0], self.spec.min[1])
    }

    /// Upper corner (x, y) of the inner floor, metres.
    #[getter]
    fn max(&self) -> (f32, f32) {
        (self.spec.max[0], self.spec.max[1])
    }

    /// Wall height above the floor (z = 0), metres.
    #[getter]
    fn wall_height(&self) -> f32 {
        self.spec.wall_height
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.spec == other.spec
    }

    fn __repr__(&self) -> String {
        let s = &self.spec;
        format!(
            "Bin(min=({}, {}), max=({}, {}), wall_height={})",
            s.min[0], s.min[1], s.max[0], s.max[1], s.wall_height
        )
    }
}

/// The closed parallel-jaw gripper used as a pusher, metres; defaults are the core's (YuMi fingers).
#[pyclass(frozen, module = "budge", from_py_object)]
#[derive(Clone, Debug)]
pub struct Pusher {
    pub(crate) spec: PusherSpec,
}

#[pymethods]
impl Pusher {
    /// `Pusher(width, thickness, height)`: extent across and along the push and finger length, metres.
    #[new]
    #[pyo3(signature = (
        width = budge::Pusher::default().width,
        thickness = budge::Pusher::default().thickness,
        height = budge::Pusher::default().height,
    ))]
    fn new(width: f32, thickness: f32, height: f32) -> Self {
        Self {
            spec: PusherSpec {
                width,
                thickness,
                height,
            },
        }
    }

    /// Extent across the push direction, metres.
    #[getter]
    fn width(&self) -> f32 {
        self.spec.width
    }

    /// Extent along the push direction, metres.
    #[getter]
    fn thickness(&self) -> f32 {
        self.spec.thickness
    }

    /// Finger length below the wrist, metres.
    #[getter]
    fn height(&self) -> f32 {
        self.spec.height
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.spec == other.spec
    }

    fn __repr__(&self) -> String {
        let s = &self.spec;
        format!(
            "Pusher(width={}, thickness={}, height={})",
            s.width, s.thickness, s.height
        )
    }
}

/// How the policies measure the distance between two objects.
#[pyclass(eq, eq_int, frozen, hash, module = "budge", from_py_object)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Proximity {
    /// Between centroids (the paper's approximation).
    #[pyo3(name = "CENTROID")]
    Centroid,
    /// Between floor footprints (GJK on the convex hulls); the core's default.
    #[pyo3(name = "FOOTPRINT")]
    Footprint,
}

impl From<Proximity> for budge::Proximity {
    fn from(p: Proximity) -> Self {
        match p {
            Proximity::Centroid => budge::Proximity::Centroid,
            Proximity::Footprint => budge::Proximity::Footprint,
        }
    }
}

impl From<budge::Proximity> for Proximity {
    fn from(p: budge::Proximity) -> Self {
        match p {
            budge::Proximity::Centroid => Proximity::Centroid,
            budge::Proximity::Footprint => Proximity::Footprint,
        }
    }
}

/// Whether a push stops its target short of the walls it moves toward.
#[pyclass(eq, eq_int, frozen, hash, module = "budge", from_py_object)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TargetAtWall {
    /// Shorten the push so the target stops `collision_margin` short of the walls; the
    /// core's default.
    #[pyo3(name = "STOP")]
    Stop,
    /// The paper's behaviour: clipped only so the pusher stays in the bin.
    #[pyo3(name = "IGNORE")]
    Ignore,
}

impl From<TargetAtWall> for budge::TargetAtWall {
    fn from(t: TargetAtWall) -> Self {
        match t {
            TargetAtWall::Stop => budge::TargetAtWall::Stop,
            TargetAtWall::Ignore => budge::TargetAtWall::Ignore,
        }
    }
}

impl From<budge::TargetAtWall> for TargetAtWall {
    fn from(t: budge::TargetAtWall) -> Self {
        match t {
            budge::TargetAtWall::Stop => TargetAtWall::Stop,
            budge::TargetAtWall::Ignore => TargetAtWall::Ignore,
        }
    }
}

/// The five push policies of §V, in the core's order.
#[pyclass(eq, eq_int, frozen, hash, module = "budge", from_py_object)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Policy {
    /// §V-A: a random object pushed a fixed length in a random direction (seeded).
    #[pyo3(name = "QUASI_RANDOM")]
    QuasiRandom,
    /// §V-B: push one of the two closest objects along their boundary.
    #[pyo3(name = "BOUNDARY_SHEAR")]
    BoundaryShear,
    /// §V-C: push one of the two closest objects toward its free-space point.
    #[pyo3(name = "FREE_SPACE")]
    FreeSpace,
    /// §V-D: the push with the largest ratio of forward to backward clearance.
    #[pyo3(name = "MAX_CLEARANCE")]
    MaxClearance,
    /// §V-E: push a cluster's object away from the cluster's centroid.
    #[pyo3(name = "CLUSTER_DIFFUSION")]
    ClusterDiffusion,
}

impl From<Policy> for budge::Policy {
    fn from(p: Policy) -> Self {
        match p {
            Policy::QuasiRandom => budge::Policy::QuasiRandom,
            Policy::BoundaryShear => budge::Policy::BoundaryShear,
            Policy::FreeSpace => budge::Policy::FreeSpace,
            Policy::MaxClearance => budge::Policy::MaxClearance,
            Policy::ClusterDiffusion => budge::Policy::ClusterDiffusion,
        }
    }
}

impl Policy {
    pub(crate) fn from_core(p: budge::Policy) -> Self {
        match p {
            budge::Policy::QuasiRandom => Policy::QuasiRandom,
            budge::Policy::BoundaryShear => Policy::BoundaryShear,
            budge::Policy::FreeSpace => Policy::FreeSpace,
            budge::Policy::MaxClearance => Policy::MaxClearance,
            budge::Policy::ClusterDiffusion => Policy::ClusterDiffusion,
        }
    }
}

#[pymethods]
impl Policy {
    /// The policy's name as the command line spells it (`free_space`, ...).
    #[getter]
    fn label(&self) -> &'static str {
        budge::Policy::from(*self).name()
    }

    /// The policy called `name` (`quasi_random`, `boundary_shear`, `free_space`,
    /// `max_clearance`, `cluster_diffusion`); ValueError for any other name.
    #[staticmethod]
    fn from_name(name: &str) -> PyResult<Self> {
        match PolicyChoice::parse(name).map_err(PyValueError::new_err)? {
            PolicyChoice::One(p) => Ok(Self::from_core(p)),
            PolicyChoice::All => Err(PyValueError::new_err(
                "`all` names every policy, not one; use budge.Policy.all()",
            )),
        }
    }

    /// Every policy, in the core's order (the order `plan(scene, "all")` returns).
    #[staticmethod]
    fn all() -> Vec<Self> {
        budge::Policy::ALL
            .into_iter()
            .map(Self::from_core)
            .collect()
    }
}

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

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Bin>()?;
    m.add_class::<Pusher>()?;
    m.add_class::<Proximity>()?;
    m.add_class::<TargetAtWall>()?;
    m.add_class::<Policy>()?;
    m.add_class::<Config>()?;
    Ok(())
}
