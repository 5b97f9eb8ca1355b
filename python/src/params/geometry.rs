//! The bin and the pusher, each a frozen view of the host's scene-file type.

use pyo3::prelude::*;

use budge_host::scene_file::{BinSpec, PusherSpec};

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
