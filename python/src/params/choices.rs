//! The enumerated choices: proximity measure, target-at-wall rule and policy.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use budge_host::plan::PolicyChoice;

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
    /// As `STOP`, and every footprint the target pushes ahead of it stops short too.
    #[pyo3(name = "STOP_CHAIN")]
    StopChain,
}

impl From<TargetAtWall> for budge::TargetAtWall {
    fn from(t: TargetAtWall) -> Self {
        match t {
            TargetAtWall::Stop => budge::TargetAtWall::Stop,
            TargetAtWall::StopChain => budge::TargetAtWall::StopChain,
            TargetAtWall::Ignore => budge::TargetAtWall::Ignore,
        }
    }
}

impl From<budge::TargetAtWall> for TargetAtWall {
    fn from(t: budge::TargetAtWall) -> Self {
        match t {
            budge::TargetAtWall::Stop => TargetAtWall::Stop,
            budge::TargetAtWall::StopChain => TargetAtWall::StopChain,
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
