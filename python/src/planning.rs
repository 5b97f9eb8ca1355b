//! Planning: `Scene`, `Push` and `plan`.
//!
//! A `Scene` is built through the same `SceneFile::to_scene` the `budge plan --scene` command
//! uses, so the same points give the same bits and the same error messages.

use numpy::{
    PyArray1, PyArray2, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyList;

use budge_host::capacity::HostScene;
use budge_host::plan::PolicyChoice;
use budge_host::scene_file::{ClusterSpec, SceneFile, SCENE_FORMAT_VERSION};

use crate::errors;
use crate::params::{planner_of, Bin, Config, Policy, Pusher};

/// `cluster {index} (of {count}) is rejected: {what}`, the wording of the scene file's refusals.
fn cluster_refused(index: usize, count: usize, what: &str) -> PyErr {
    errors::SceneError::new_err(format!("cluster {index} (of {count}) is rejected: {what}"))
}

/// One cluster as `(N, 3)` float32 rows, from any float array in any memory order.
pub(crate) fn cluster_points(
    obj: &Bound<'_, PyAny>,
    index: usize,
    count: usize,
) -> PyResult<Vec<[f32; 3]>> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let array = if obj.cast::<PyUntypedArray>().is_ok() {
        obj.clone()
    } else {
        np.call_method1("asarray", (obj,))?
    };
    let untyped = array.cast::<PyUntypedArray>()?;
    let dtype = untyped.dtype();
    if dtype.kind() != b'f' {
        return Err(cluster_refused(
            index,
            count,
            &format!("points must be a float array, got dtype {dtype}"),
        ));
    }
    let shape = untyped.shape();
    if shape.len() != 2 || shape[1] != 3 {
        return Err(cluster_refused(
            index,
            count,
            &format!("expected an (N, 3) array of points, got shape {shape:?}"),
        ));
    }
    // Rounded to float32 by numpy (round to nearest even, as `as f32` and the scene file reader).
    let f32_array = array.call_method1("astype", ("float32",))?;
    let typed = f32_array.cast::<PyArray2<f32>>()?.readonly();
    Ok(typed
        .as_array()
        .rows()
        .into_iter()
        .map(|r| [r[0], r[1], r[2]])
        .collect())
}

/// A validated scene: a bin, a pusher and the point clusters of the objects (bin frame, metres).
#[pyclass(frozen, module = "budge")]
#[derive(Debug)]
pub struct Scene {
    pub(crate) file: SceneFile,
    pub(crate) scene: Box<HostScene>,
    /// The simulator's object id of each cluster, for scenes of a simulated heap.
    pub(crate) object_ids: Option<Vec<u32>>,
}

impl Scene {
    pub(crate) fn from_file(file: SceneFile) -> PyResult<Self> {
        let scene = file.to_scene().map_err(|e| errors::scene_file_error(&e))?;
        Ok(Self {
            file,
            scene: Box::new(scene),
            object_ids: None,
        })
    }
}

#[pymethods]
impl Scene {
    /// `Scene(bin, clusters, pusher=None)`: `clusters` is a list of `(N, 3)` float arrays (any
    /// float dtype, C or Fortran order), bin frame, metres. Raises `budge.SceneError` for a
    /// wrong shape, an empty cluster, NaN or a point outside the bin, and `budge.CapacityError`
    /// past `budge.MAX_CLUSTERS` clusters or `budge.MAX_POINTS` points in one cluster.
    #[new]
    #[pyo3(signature = (bin, clusters, pusher = None))]
    fn new(bin: &Bin, clusters: &Bound<'_, PyAny>, pusher: Option<&Pusher>) -> PyResult<Self> {
        let items: Vec<Bound<'_, PyAny>> = clusters.try_iter()?.collect::<PyResult<_>>()?;
        let count = items.len();
        let clusters = items
            .iter()
            .enumerate()
            .map(|(i, c)| {
                Ok(ClusterSpec {
                    points: cluster_points(c, i, count)?,
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
        let file = SceneFile {
            version: SCENE_FORMAT_VERSION,
            bin: bin.spec,
            pusher: pusher.map(|p| p.spec),
            clusters,
        };
        Scene::from_file(file)
    }

    /// Reads a scene JSON file (the format of `budge plan --scene` and `budge segment`).
    #[staticmethod]
    fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        // `budge plan --scene` words: "FILE: what is wrong".
        let file = py
            .detach(|| SceneFile::read(&path))
            .map_err(|e| errors::SceneError::new_err(format!("{}: {e}", path.display())))?;
        Scene::from_file(file).map_err(|e| {
            let message = format!("{}: {}", path.display(), e.value(py));
            if e.is_instance_of::<errors::CapacityError>(py) {
                errors::CapacityError::new_err(message)
            } else {
                errors::SceneError::new_err(message)
            }
        })
    }

    /// The scene as scene JSON text, replayable by `budge plan --scene`.
    fn to_json(&self) -> String {
        self.file.to_json()
    }

    /// The bin.
    #[getter]
    fn bin(&self) -> Bin {
        Bin {
            spec: self.file.bin,
        }
    }

    /// The pusher (the core's default when none was given).
    #[getter]
    fn pusher(&self) -> Pusher {
        Pusher {
            spec: self.file.pusher().into(),
        }
    }

    /// The clusters as `(N, 3)` float32 arrays, in input order (a push's `target` indexes it).
    #[getter]
    fn clusters<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyArray2<f32>>>> {
        self.file
            .clusters
            .iter()
            .map(|c| points_array(py, &c.points))
            .collect()
    }

    /// For a scene of a simulated heap, the object id of each cluster; otherwise None.
    #[getter]
    fn object_ids(&self) -> Option<Vec<u32>> {
        self.object_ids.clone()
    }

    fn __len__(&self) -> usize {
        self.file.clusters.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scene({} clusters, bin {:?}..{:?})",
            self.file.clusters.len(),
            self.file.bin.min,
            self.file.bin.max
        )
    }
}

/// `(N, 3)` float32 array of points.
pub(crate) fn points_array<'py>(
    py: Python<'py>,
    points: &[[f32; 3]],
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let flat: Vec<f32> = points.iter().flatten().copied().collect();
    PyArray1::from_vec(py, flat).reshape([points.len(), 3])
}

/// A planned linear push, bin frame, metres: the closed gripper is lowered at `start` and moved
/// to `end` at the same height; `target` indexes the scene's clusters.
#[pyclass(frozen, module = "budge")]
#[derive(Clone, Debug)]
pub struct Push {
    pub(crate) action: budge::PushAction,
    pub(crate) object_id: Option<u32>,
}

#[pymethods]
impl Push {
    /// The policy that planned it.
    #[getter]
    fn policy(&self) -> Policy {
        Policy::from_core(self.action.policy)
    }
    /// Index of the pushed cluster in the scene.
    #[getter]
    fn target(&self) -> usize {
        self.action.target
    }
    /// For a scene of a simulated heap, the pushed object's id; otherwise None.
    #[getter]
    fn object_id(&self) -> Option<u32> {
        self.object_id
    }
    /// Where the closed gripper is lowered, float32 (x, y, z), m; z is the push height.
    #[getter]
    fn start<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.action.start)
    }
    /// Where it stops before it is raised, float32 (x, y, z), m.
    #[getter]
    fn end<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.action.end)
    }
    /// The quantity the policy maximised (see `budge.Policy`); larger is better within a policy.
    #[getter]
    fn score(&self) -> f32 {
        self.action.score
    }
    /// Unit push direction in the floor plane, float32 (x, y).
    #[getter]
    fn direction<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.action.direction())
    }
    /// Pusher travel from `start` to first contact with the target, m.
    #[getter]
    fn travel_to_contact(&self) -> f32 {
        self.action.travel_to_contact
    }
    /// Candidate pushes the policy generated.
    #[getter]
    fn candidates(&self) -> u16 {
        self.action.candidates
    }
    /// Of those, how many went through the clearance checker.
    #[getter]
    fn checked(&self) -> u16 {
        self.action.checked
    }

    fn __repr__(&self) -> String {
        let a = &self.action;
        format!(
            "Push(policy={}, target={}, start={:?}, end={:?}, score={})",
            a.policy.name(),
            a.target,
            a.start,
            a.end,
            a.score
        )
    }
}

/// The policies a `policy` argument selects: a `Policy`, a policy name, or `"all"`.
pub(crate) fn policy_choice(policy: &Bound<'_, PyAny>) -> PyResult<PolicyChoice> {
    if let Ok(p) = policy.extract::<Policy>() {
        return Ok(PolicyChoice::One(p.into()));
    }
    let name: String = policy.extract().map_err(|_| {
        PyValueError::new_err("policy must be a budge.Policy, a policy name or \"all\"")
    })?;
    PolicyChoice::parse(&name).map_err(PyValueError::new_err)
}

/// Plans `choice` on `scene` without the GIL: one result per policy, in order.
pub(crate) fn plan_results(
    py: Python<'_>,
    scene: &Scene,
    choice: PolicyChoice,
    seed: u64,
    planner: &budge::Planner,
) -> Vec<Result<Push, budge::PlanError>> {
    let host_scene: &HostScene = &scene.scene;
    let actions: Vec<Result<budge::PushAction, budge::PlanError>> = py.detach(|| {
        choice
            .policies()
            .into_iter()
            .map(|p| planner.plan(host_scene, p, seed))
            .collect()
    });
    actions
        .into_iter()
        .map(|r| {
            r.map(|action| Push {
                action,
                object_id: scene
                    .object_ids
                    .as_ref()
                    .and_then(|ids| ids.get(action.target).copied()),
            })
        })
        .collect()
}

/// Results as Python values: a single `Push` (or the raised error) for one policy; for `"all"`
/// a list with a `Push` or a `budge.NoAdmissiblePush` instance per policy.
pub(crate) fn results_to_python(
    py: Python<'_>,
    choice: PolicyChoice,
    results: Vec<Result<Push, budge::PlanError>>,
) -> PyResult<Py<PyAny>> {
    match choice {
        PolicyChoice::One(_) => match results.into_iter().next() {
            Some(Ok(push)) => Ok(Py::new(py, push)?.into_any()),
            Some(Err(e)) => Err(errors::plan_error(&e)),
            None => Err(errors::BudgeError::new_err("no policy was run")),
        },
        PolicyChoice::All => {
            let list = PyList::empty(py);
            for r in results {
                match r {
                    Ok(push) => list.append(Py::new(py, push)?)?,
                    Err(e) => list.append(errors::plan_error_value(py, &e))?,
                }
            }
            Ok(list.into_any().unbind())
        }
    }
}

/// Plans a push on `scene` with `policy` (a `budge.Policy`, its name, or `"all"`).
///
/// One policy: returns a `Push`, or raises `budge.NoAdmissiblePush` (or its subclasses
/// `NoClusters`, `TooFewClusters`) with the planner's reason. `"all"`: returns a list in
/// `budge.Policy.all()` order holding, per policy, a `Push` or the `NoAdmissiblePush` instance
/// it would have raised. `seed` drives the quasi-random policy only; `config` defaults to
/// `budge.Config()`. Runs without the GIL; the same scene, policy, seed and config give the
/// same bits as `budge plan`.
#[pyfunction]
#[pyo3(signature = (scene, policy = None, seed = 0, config = None))]
fn plan(
    py: Python<'_>,
    scene: &Scene,
    policy: Option<&Bound<'_, PyAny>>,
    seed: u64,
    config: Option<&Config>,
) -> PyResult<Py<PyAny>> {
    let choice = match policy {
        Some(p) => policy_choice(p)?,
        None => PolicyChoice::One(budge::Policy::FreeSpace),
    };
    let planner = planner_of(config)?;
    let results = plan_results(py, scene, choice, seed, &planner);
    results_to_python(py, choice, results)
}

/// Benchmark support: seconds per `Planner::plan` call measured inside Rust over `repeats`
/// calls (no conversion, no GIL), for comparison with `budge.plan` timed from Python.
#[pyfunction]
#[pyo3(signature = (scene, policy, repeats, seed = 0, config = None))]
fn _plan_seconds_in_rust(
    py: Python<'_>,
    scene: &Scene,
    policy: Policy,
    repeats: u32,
    seed: u64,
    config: Option<&Config>,
) -> PyResult<f64> {
    let planner = planner_of(config)?;
    let host_scene: &HostScene = &scene.scene;
    let policy = budge::Policy::from(policy);
    Ok(py.detach(|| {
        let t = std::time::Instant::now();
        for _ in 0..repeats {
            let _ = core::hint::black_box(planner.plan(
                core::hint::black_box(host_scene),
                policy,
                seed,
            ));
        }
        t.elapsed().as_secs_f64() / f64::from(repeats.max(1))
    }))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Scene>()?;
    m.add_class::<Push>()?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(_plan_seconds_in_rust, m)?)?;
    Ok(())
}
