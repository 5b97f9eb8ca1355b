//! `budge.sim`: heaps sampled and settled in rapier, pushes executed, the overhead camera and
//! the grasp oracle, each one `budge_sim` call with the GIL released.

use alloc::sync::Arc;
use std::path::{Path, PathBuf};

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use budge_host::scene_file::{ClusterSpec, SceneFile, SCENE_FORMAT_VERSION};
use budge_sim::camera::Camera;
use budge_sim::geometry::heap_quality;
use budge_sim::grasp::{BestGrasp as CoreBestGrasp, GraspConfig, SceneQuality};
use budge_sim::heap::{build_shapes, sample_heap, HeapParams, ObjectSet};
use budge_sim::objects::Library;
use budge_sim::push::{execute_push, PushOutcome as CoreOutcome, PushParams, Segment};
use budge_sim::state::HeapState;
use budge_sim::truth::vertex_clusters;

use crate::errors::sim_error;
use crate::params::Pusher;
use crate::planning::{Push, Scene};
use crate::scan::Scan;

fn library(assets: Option<&Path>) -> Result<Library, budge_sim::SimError> {
    match assets {
        Some(p) => Library::open(p),
        None => Library::bundled(),
    }
}

/// A settled heap of objects in a bin: what the simulator saves in a heap file.
#[pyclass(frozen, module = "budge.sim")]
#[derive(Debug)]
pub struct Heap {
    state: HeapState,
    lib: Arc<Library>,
    report: Option<String>,
}

/// Python value of a serialisable result (a dict, list or number), through its JSON form.
fn to_python<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value)
        .map_err(|e| crate::errors::SimError::new_err(format!("internal error: {e}")))?;
    py.import("json")?.call_method1("loads", (text,))
}

impl Heap {
    fn name(&self) -> PathBuf {
        PathBuf::from(format!("heap of seed {}", self.state.seed))
    }
}

#[pymethods]
impl Heap {
    /// Samples objects, drops them into the bin and settles them; same seed, same bits.
    ///
    /// `objects`: how many (default drawn from 3..=10 by the seed); `procedural`: boxes and
    /// cylinders instead of the meshes; `assets`: a folder of meshes (default the bundled ones).
    #[staticmethod]
    #[pyo3(signature = (seed, objects = None, procedural = false, assets = None))]
    fn sample(
        py: Python<'_>,
        seed: u64,
        objects: Option<usize>,
        procedural: bool,
        assets: Option<PathBuf>,
    ) -> PyResult<Self> {
        py.detach(|| {
            let lib = library(assets.as_deref())?;
            let params = HeapParams {
                count: objects,
                objects: if procedural {
                    ObjectSet::Procedural
                } else {
                    ObjectSet::Library
                },
                ..HeapParams::default()
            };
            let heap = sample_heap(&lib, &params, seed)?;
            Ok(Heap {
                state: heap.state,
                lib: Arc::new(lib),
                report: Some(heap.report.to_string()),
            })
        })
        .map_err(|e: budge_sim::SimError| sim_error(&e))
    }

    /// Reads a heap file (`budge-sim heap`'s format); its meshes come from `assets`, else the
    /// folder the file records, else the bundled ones, and must match the recorded hashes.
    #[staticmethod]
    #[pyo3(signature = (path, assets = None))]
    fn load(py: Python<'_>, path: PathBuf, assets: Option<PathBuf>) -> PyResult<Self> {
        py.detach(|| {
            let state = HeapState::load(&path)?;
            // The folder the heap records (or `assets`), checked against its meshes' hashes.
            let lib = Library::for_state(assets.as_deref(), &state)?;
            Ok(Heap {
                state,
                lib: Arc::new(lib),
                report: None,
            })
        })
        .map_err(|e: budge_sim::SimError| sim_error(&e))
    }

    /// Writes the heap file; `Heap.load` restores the same bits.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| self.state.save(&path))
            .map_err(|e| sim_error(&e))
    }

    /// The heap file's JSON text.
    fn to_json(&self) -> PyResult<String> {
        self.state.to_json().map_err(|e| sim_error(&e))
    }

    /// The seed the heap was sampled from.
    #[getter]
    fn seed(&self) -> u64 {
        self.state.seed
    }

    /// Ids of the objects in the bin, in order.
    #[getter]
    fn object_ids(&self) -> Vec<u32> {
        self.state.objects.iter().map(|o| o.id).collect()
    }

    /// The heap's friction coefficient μ (None for a hand-built heap).
    #[getter]
    fn friction(&self) -> Option<f32> {
        self.state.friction
    }

    /// What sampling reported (steps, kept objects, friction); None for a loaded heap.
    #[getter]
    fn report(&self) -> Option<String> {
        self.report.clone()
    }

    /// The planner's scene of the heap: one cluster per object from its convex pieces'
    /// vertices, reduced to `budge.MAX_POINTS`, with `object_ids` set (what `budge-sim push`
    /// plans on).
    #[pyo3(signature = (pusher = None))]
    fn scene(&self, py: Python<'_>, pusher: Option<&Pusher>) -> PyResult<Scene> {
        let clusters = py
            .detach(|| {
                let shapes = build_shapes(&self.lib, &self.state)?;
                Ok(vertex_clusters(&self.state, &shapes))
            })
            .map_err(|e: budge_sim::SimError| sim_error(&e))?;
        let bin = &self.state.bin;
        let file = SceneFile {
            version: SCENE_FORMAT_VERSION,
            bin: *bin,
            pusher: pusher.map(|p| p.spec),
            clusters: clusters
                .iter()
                .map(|c| ClusterSpec {
                    points: budge_host::reduce::reduce_cluster(
                        &c.points,
                        budge_host::capacity::MAX_POINTS,
                    ),
                })
                .collect(),
        };
        let mut scene = Scene::from_file(file)?;
        scene.object_ids = Some(clusters.iter().map(|c| c.id).collect());
        Ok(scene)
    }

    /// Executes `push` with a kinematic closed-gripper pusher (`pusher`, default the core's)
    /// and lets the heap settle. Returns `(heap_after, outcome)`.
    #[pyo3(signature = (push, pusher = None))]
    fn push(&self, py: Python<'_>, push: &Push, pusher: Option<&Pusher>) -> PyResult<Py<PyTuple>> {
        let pusher: budge::Pusher = pusher.map(|p| p.spec.into()).unwrap_or_default();
        let segment = Segment::from(&push.action);
        let outcome = py
            .detach(|| {
                let shapes = build_shapes(&self.lib, &self.state)?;
                execute_push(
                    &self.state,
                    &shapes,
                    segment,
                    &pusher,
                    &PushParams::default(),
                )
            })
            .map_err(|e| sim_error(&e))?;
        let after = Heap {
            state: outcome.state.clone(),
            lib: Arc::clone(&self.lib),
            report: Some(outcome.report.to_string()),
        };
        let outcome = PushOutcome { outcome };
        Ok(PyTuple::new(
            py,
            [
                Py::new(py, after)?.into_any(),
                Py::new(py, outcome)?.into_any(),
            ],
        )?
        .unbind())
    }

    /// The grasp oracle on the heap: Q*_j, Q*_s, Q*_o and the best grasps, with the heap's own
    /// μ as `budge-sim quality` does. `seed` (default the heap's) drives grasp sampling.
    #[pyo3(signature = (seed = None))]
    fn quality(&self, py: Python<'_>, seed: Option<u64>) -> PyResult<Quality> {
        let seed = seed.unwrap_or(self.state.seed);
        let name = self.name();
        let q = py
            .detach(|| {
                let cfg = self.state.grasp_config(&GraspConfig::default());
                heap_quality(&self.state, &self.lib, &cfg, seed, &name)
            })
            .map_err(|e| sim_error(&e))?;
        Ok(Quality { q })
    }

    /// The overhead camera's scan of the heap (pose sampled from `camera_seed`, default the
    /// heap's seed), as `budge-sim scan` renders it; segment it with `budge.segment`.
    #[pyo3(signature = (camera_seed = None))]
    fn scan(&self, py: Python<'_>, camera_seed: Option<u64>) -> PyResult<Scan> {
        let seed = camera_seed.unwrap_or(self.state.seed);
        let (camera, render) = py
            .detach(|| {
                let shapes = build_shapes(&self.lib, &self.state)?;
                let camera = Camera::sample(&self.state.bin, seed);
                let render = camera.render(&self.state, &shapes)?;
                Ok((camera, render))
            })
            .map_err(|e: budge_sim::SimError| sim_error(&e))?;
        let bin = &self.state.bin;
        Ok(Scan {
            name: PathBuf::from(format!(
                "simulated scan of the heap of seed {}",
                self.state.seed
            )),
            cloud: render.cloud,
            camera_to_bin: camera.camera_to_bin(),
            bin: *bin,
            pusher: None,
            read_ms: 0.0,
        })
    }

    fn __len__(&self) -> usize {
        self.state.objects.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Heap(seed={}, {} objects)",
            self.state.seed,
            self.state.objects.len()
        )
    }
}

/// What a push did: the pusher's motion, how far each object moved, what settling reported.
#[pyclass(frozen, module = "budge.sim")]
#[derive(Debug)]
pub struct PushOutcome {
    outcome: CoreOutcome,
}

#[pymethods]
impl PushOutcome {
    /// Horizontal displacement of each object that stayed, `{id: metres}`.
    #[getter]
    fn displacement<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (id, m) in &self.outcome.displacement {
            d.set_item(id, m)?;
        }
        Ok(d)
    }

    /// Ids of objects that left the bin during the push and settling.
    #[getter]
    fn escaped(&self) -> Vec<u32> {
        self.outcome.report.escaped.clone()
    }

    /// Whether every object came to rest.
    #[getter]
    fn settled(&self) -> bool {
        self.outcome.report.settled
    }

    /// Simulation steps of the pusher's motion (lower, push, raise).
    #[getter]
    fn motion_steps(&self) -> usize {
        self.outcome.motion_steps
    }

    /// True when the pusher's path crossed a wall (a planned push never should).
    #[getter]
    fn pusher_crossed_wall(&self) -> bool {
        self.outcome.pusher_crossed_wall
    }

    /// Settling after the push, as `budge-sim push` prints it.
    #[getter]
    fn report(&self) -> String {
        self.outcome.report.to_string()
    }

    fn __repr__(&self) -> String {
        format!("PushOutcome({})", self.outcome.report)
    }
}

/// One of the heap's best grasps: the object, its quality and the grasp (a dict).
#[pyclass(frozen, module = "budge.sim")]
#[derive(Debug)]
pub struct BestGrasp {
    best: CoreBestGrasp,
}

#[pymethods]
impl BestGrasp {
    /// Id of the grasped object.
    #[getter]
    fn object_id(&self) -> u32 {
        self.best.object_id
    }
    /// Robust quality in [0, 1].
    #[getter]
    fn quality(&self) -> f64 {
        self.best.scored.quality
    }
    /// The grasp as the oracle's JSON gives it (`parallel_jaw` with its contacts and axis,
    /// or `suction` with its point and approach), metres.
    #[getter]
    fn grasp<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.best.scored.grasp)
    }
    fn __repr__(&self) -> String {
        format!(
            "BestGrasp(object_id={}, quality={:.3})",
            self.best.object_id, self.best.scored.quality
        )
    }
}

/// The grasp oracle's result on a heap: Q*_j (parallel jaw), Q*_s (suction), Q*_o (either).
#[pyclass(frozen, module = "budge.sim")]
#[derive(Debug)]
pub struct Quality {
    q: SceneQuality,
}

fn best(b: Option<CoreBestGrasp>) -> Option<BestGrasp> {
    b.map(|best| BestGrasp { best })
}

#[pymethods]
impl Quality {
    /// Q*_j: the best parallel-jaw grasp quality over the heap.
    #[getter]
    fn q_jaw(&self) -> f64 {
        self.q.q_jaw
    }
    /// Q*_s: the best suction grasp quality.
    #[getter]
    fn q_suction(&self) -> f64 {
        self.q.q_suction
    }
    /// Q*_o: the best of both.
    #[getter]
    fn q_overall(&self) -> f64 {
        self.q.q_overall
    }
    /// The best parallel-jaw grasp, if any.
    #[getter]
    fn best_jaw(&self) -> Option<BestGrasp> {
        best(self.q.best_jaw)
    }
    /// The best suction grasp, if any.
    #[getter]
    fn best_suction(&self) -> Option<BestGrasp> {
        best(self.q.best_suction)
    }
    /// The best grasp of either kind, if any.
    #[getter]
    fn best_overall(&self) -> Option<BestGrasp> {
        best(self.q.best_overall)
    }
    /// The seed the oracle sampled with.
    #[getter]
    fn seed(&self) -> u64 {
        self.q.seed
    }
    /// The whole result as `budge-sim quality --json` prints it (per object, per gripper).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.q)
    }
    fn __repr__(&self) -> String {
        format!(
            "Quality(q_jaw={:.3}, q_suction={:.3}, q_overall={:.3})",
            self.q.q_jaw, self.q.q_suction, self.q.q_overall
        )
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Heap>()?;
    m.add_class::<PushOutcome>()?;
    m.add_class::<BestGrasp>()?;
    m.add_class::<Quality>()?;
    Ok(())
}
