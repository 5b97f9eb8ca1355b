//! The host's scan path: `read_scan`, `segment`, `plan_scan`, and the `Scan` and
//! `Segmentation` they pass along.

use std::path::PathBuf;
use std::time::Instant;

use numpy::{PyArray2, PyArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use budge_host::cloud::{CameraToBin, Cloud};
use budge_host::io::config::{
    check_rigid, read_bin_file, read_extrinsics_file, read_intrinsics_file,
};
use budge_host::io::tiff::Pinhole;
use budge_host::io::{FileError, ReadError, ScanOptions, Units};
use budge_host::pipeline::{
    segment_cloud, ClusterMethod, ClusterSummary, Segmentation as HostSegmentation, Timings,
};
use budge_host::scene_file::{BinSpec, PusherSpec};
use budge_host::segment::SegmentParams;

use crate::errors;
use crate::params::{planner_of, Bin, Config, Pusher};
use crate::planning::{plan_results, points_array, policy_choice, results_to_python, Scene};

/// A scan: a point cloud in the camera frame with the camera-to-bin transform and the bin it
/// looks into. From `budge.read_scan` or `budge.sim.Heap.scan`.
#[pyclass(frozen, module = "budge")]
#[derive(Debug)]
pub struct Scan {
    pub(crate) name: PathBuf,
    pub(crate) cloud: Cloud,
    pub(crate) camera_to_bin: CameraToBin,
    pub(crate) bin: BinSpec,
    pub(crate) pusher: Option<PusherSpec>,
    pub(crate) read_ms: f64,
}

#[pymethods]
impl Scan {
    /// Every pixel's point in the camera frame, metres, float32 `(width * height, 3)` in row
    /// order for an organised scan (NaN rows for pixels without a return), `(N, 3)` otherwise.
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let rows: Vec<[f32; 3]> = self
            .cloud
            .points_cam
            .iter()
            .map(|p| p.unwrap_or([f32::NAN; 3]))
            .collect();
        points_array(py, &rows)
    }

    /// Raster width in pixels (the point count for an unorganised cloud).
    #[getter]
    fn width(&self) -> usize {
        self.cloud.width
    }

    /// Raster height in pixels (1 for an unorganised cloud).
    #[getter]
    fn height(&self) -> usize {
        self.cloud.height
    }

    /// Whether the cloud is a raster (organised).
    #[getter]
    fn is_organised(&self) -> bool {
        self.cloud.is_organised()
    }

    /// Points with a return.
    #[getter]
    fn valid_count(&self) -> usize {
        self.cloud.valid_count()
    }

    /// Camera intrinsics `(fx, fy, cx, cy)` in pixels, if known.
    #[getter]
    fn intrinsics(&self) -> Option<(f64, f64, f64, f64)> {
        self.cloud.intrinsics.map(|k| (k.fx, k.fy, k.cx, k.cy))
    }

    /// Camera-to-bin transform, a float64 4 x 4 rigid matrix.
    #[getter]
    fn camera_to_bin<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let flat: Vec<f64> = self
            .camera_to_bin
            .matrix
            .iter()
            .flatten()
            .copied()
            .collect();
        numpy::PyArray1::from_vec(py, flat).reshape([4, 4])
    }

    /// The bin the scan looks into.
    #[getter]
    fn bin(&self) -> Bin {
        Bin { spec: self.bin }
    }

    /// The scan file, or a description of where the scan came from.
    #[getter]
    fn name(&self) -> PathBuf {
        self.name.clone()
    }

    /// Milliseconds spent reading the file (0 for a simulated scan).
    #[getter]
    fn read_ms(&self) -> f64 {
        self.read_ms
    }

    fn __repr__(&self) -> String {
        format!(
            "Scan({}: {} x {}, {} valid points)",
            self.name.display(),
            self.cloud.width,
            self.cloud.height,
            self.cloud.valid_count()
        )
    }
}

fn scan_error(e: impl ToString) -> PyErr {
    errors::ScanError::new_err(e.to_string())
}

fn path_of(obj: &Bound<'_, PyAny>) -> Option<PathBuf> {
    obj.extract::<PathBuf>().ok()
}

fn bin_of(bin: &Bound<'_, PyAny>) -> PyResult<(BinSpec, Option<PusherSpec>)> {
    if let Ok(b) = bin.extract::<Bin>() {
        return Ok((b.spec, None));
    }
    let path = path_of(bin).ok_or_else(|| {
        PyTypeError::new_err("bin must be a budge.Bin or the path of a bin file (TOML or JSON)")
    })?;
    let file = read_bin_file(&path).map_err(scan_error)?;
    Ok((file.bin, file.pusher))
}

fn extrinsics_of(extrinsics: Option<&Bound<'_, PyAny>>) -> PyResult<CameraToBin> {
    let Some(e) = extrinsics else {
        return Ok(CameraToBin::IDENTITY);
    };
    if let Some(path) = path_of(e) {
        return read_extrinsics_file(&path).map_err(scan_error);
    }
    let matrix: [[f64; 4]; 4] = e.extract().map_err(|_| {
        PyTypeError::new_err("extrinsics must be the path of an extrinsics file or a 4 x 4 matrix")
    })?;
    check_rigid(&matrix).map_err(|m| PyValueError::new_err(format!("extrinsics: {m}")))?;
    Ok(CameraToBin { matrix })
}

fn intrinsics_of(intrinsics: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Pinhole>> {
    let Some(k) = intrinsics else {
        return Ok(None);
    };
    if let Some(path) = path_of(k) {
        return read_intrinsics_file(&path).map(Some).map_err(scan_error);
    }
    let (fx, fy, cx, cy): (f64, f64, f64, f64) = k.extract().map_err(|_| {
        PyTypeError::new_err(
            "intrinsics must be the path of an intrinsics file or (fx, fy, cx, cy)",
        )
    })?;
    Ok(Some(Pinhole::ideal(fx, fy, cx, cy)))
}

fn units_of(units: &str) -> PyResult<Units> {
    match units {
        "auto" => Ok(Units::Auto),
        "millimetres" | "mm" => Ok(Units::Millimetres),
        "metres" | "m" => Ok(Units::Metres),
        _ => Err(PyValueError::new_err(format!(
            "unknown units `{units}` (expected auto, millimetres or metres)"
        ))),
    }
}

/// A scan file's error: usage mistakes (no such format, a depth image without intrinsics) are
/// `ValueError`s, as the other argument checks are; everything about the file's contents is a
/// `budge.ScanError`. The words are the host's, the same as `budge plan --cloud` prints.
fn read_scan_error(e: FileError) -> PyErr {
    match &e {
        FileError::Read {
            source: ReadError::UnknownFormat { .. } | ReadError::NeedsIntrinsics,
            ..
        } => PyValueError::new_err(e.to_string()),
        _ => scan_error(e),
    }
}

/// Reads a scan: PhoXi or plain PLY, PCD, or a float32 depth TIFF in mm (needs `intrinsics`).
///
/// `bin`: a `budge.Bin` or a bin file; `extrinsics`: an extrinsics file or a 4 x 4
/// camera-to-bin matrix (default identity); `intrinsics`: an intrinsics file or
/// `(fx, fy, cx, cy)` pixels; `units`: `"auto"`, `"millimetres"` or `"metres"` for PLY/PCD;
/// `confidence`, `min_confidence`: a confidence TIFF for a depth TIFF and its threshold.
/// Raises `budge.ScanError` naming the file. Runs without the GIL.
#[pyfunction]
#[pyo3(signature = (path, bin, *, extrinsics = None, intrinsics = None, units = "auto", confidence = None, min_confidence = None))]
#[allow(clippy::too_many_arguments)]
fn read_scan(
    py: Python<'_>,
    path: PathBuf,
    bin: &Bound<'_, PyAny>,
    extrinsics: Option<&Bound<'_, PyAny>>,
    intrinsics: Option<&Bound<'_, PyAny>>,
    units: &str,
    confidence: Option<PathBuf>,
    min_confidence: Option<f32>,
) -> PyResult<Scan> {
    let (bin, pusher) = bin_of(bin)?;
    let camera_to_bin = extrinsics_of(extrinsics)?;
    let pinhole = intrinsics_of(intrinsics)?;
    let units = units_of(units)?;
    let confidence = match (confidence, min_confidence) {
        (Some(p), Some(m)) => Some((p, m)),
        (None, None) => None,
        _ => {
            return Err(PyValueError::new_err(
                "confidence and min_confidence go together",
            ))
        }
    };
    let (cloud, read_ms) = py.detach(|| {
        let t = Instant::now();
        let options = ScanOptions {
            units,
            depth_scale: None,
            pinhole,
            confidence,
        };
        budge_host::io::read_scan(&path, &options)
            .map(|c| (c, t.elapsed().as_secs_f64() * 1e3))
            .map_err(read_scan_error)
    })?;
    Ok(Scan {
        name: path,
        cloud,
        camera_to_bin,
        bin,
        pusher,
        read_ms,
    })
}

/// What segmentation produced: the clusters handed to the planner (largest first, reduced to
/// `budge.MAX_POINTS`), the ones dropped past `budge.MAX_CLUSTERS`, and the counts, warnings
/// and stage times `budge plan --cloud --json` prints.
#[pyclass(frozen, module = "budge")]
#[derive(Debug)]
pub struct Segmentation {
    seg: HostSegmentation,
    timings: Timings,
    bin: BinSpec,
    pusher: Option<PusherSpec>,
}

fn summary_dict<'py>(py: Python<'py>, c: &ClusterSummary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("points", c.points)?;
    d.set_item("kept", c.kept)?;
    d.set_item("centroid", c.centroid.to_vec())?;
    d.set_item("top", c.top)?;
    Ok(d)
}

fn summary_dicts<'py>(py: Python<'py>, cs: &[ClusterSummary]) -> PyResult<Vec<Bound<'py, PyDict>>> {
    cs.iter().map(|c| summary_dict(py, c)).collect()
}

#[pymethods]
impl Segmentation {
    /// The reduced points of each kept cluster, `(N, 3)` float32, bin frame, metres; a push's
    /// `target` indexes this list.
    #[getter]
    fn clusters<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyArray2<f32>>>> {
        self.seg
            .reduced
            .iter()
            .map(|p| points_array(py, p))
            .collect()
    }

    /// Per kept cluster: `points` found, `kept` after reduction, `centroid` (m) and `top` (m).
    #[getter]
    fn summaries<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        summary_dicts(py, &self.seg.clusters)
    }

    /// Clusters beyond `budge.MAX_CLUSTERS`, dropped (smallest ones), as in `summaries`.
    #[getter]
    fn dropped<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        summary_dicts(py, &self.seg.dropped)
    }

    /// Neighbour search used: `grid`, `organised` or `kdtree`.
    #[getter]
    fn method(&self) -> &'static str {
        self.seg.method
    }

    /// Point counts after each stage (`valid`, `in_bin`, `above_floor`, `voxels`), in order.
    #[getter]
    fn counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (stage, n) in &self.seg.counts {
            d.set_item(*stage, *n)?;
        }
        Ok(d)
    }

    /// Warnings (dropped clusters, a floor away from z = 0), as the CLI prints them.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.seg.warnings.clone()
    }

    /// Milliseconds per stage (`frame`, `crop`, `floor`, `voxel`, `cluster`, `reduce`), in order.
    #[getter]
    fn timings_ms<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for s in &self.timings.0 {
            d.set_item(s.stage, s.ms)?;
        }
        Ok(d)
    }

    /// The segmented scene for the planner (the pusher of the bin file, `pusher`, or the
    /// core's default), as `budge segment` writes it.
    #[pyo3(signature = (pusher = None))]
    fn scene(&self, pusher: Option<&Pusher>) -> PyResult<Scene> {
        let pusher = pusher.map(|p| p.spec).or(self.pusher);
        Scene::from_file(self.seg.to_scene_file(self.bin, pusher))
    }

    /// Every segmentation parameter with its default, as `segment` takes them.
    #[staticmethod]
    fn defaults<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = SegmentParams::default();
        let d = PyDict::new(py);
        d.set_item("wall_margin", p.wall_margin)?;
        d.set_item("floor_tolerance", p.floor_tolerance)?;
        d.set_item("above_walls", p.above_walls)?;
        d.set_item("voxel", p.voxel)?;
        d.set_item("cluster_tolerance", p.cluster_tolerance)?;
        d.set_item("min_cluster_area", p.min_cluster_area)?;
        d.set_item("min_cluster_size", p.min_cluster_size)?;
        d.set_item("max_cluster_size", p.max_cluster_size)?;
        d.set_item("method", "auto")?;
        Ok(d)
    }

    fn __len__(&self) -> usize {
        self.seg.reduced.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Segmentation({} clusters, {} dropped, {} neighbour search)",
            self.seg.clusters.len(),
            self.seg.dropped.len(),
            self.seg.method
        )
    }
}

/// Segmentation parameters from keywords, each defaulting to the CLI's default.
fn segment_params(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<(SegmentParams, ClusterMethod)> {
    let mut p = SegmentParams::default();
    let mut method = ClusterMethod::Auto;
    let Some(kwargs) = kwargs else {
        return Ok((p, method));
    };
    for (key, value) in kwargs.iter() {
        let key: String = key.extract()?;
        match key.as_str() {
            "wall_margin" => p.wall_margin = value.extract()?,
            "floor_tolerance" => p.floor_tolerance = value.extract()?,
            "above_walls" => p.above_walls = value.extract()?,
            "voxel" => p.voxel = value.extract()?,
            "cluster_tolerance" => p.cluster_tolerance = value.extract()?,
            "min_cluster_area" => p.min_cluster_area = value.extract()?,
            "min_cluster_size" => p.min_cluster_size = value.extract()?,
            "max_cluster_size" => p.max_cluster_size = value.extract()?,
            "method" => {
                method = match value.extract::<String>()?.as_str() {
                    "auto" => ClusterMethod::Auto,
                    "organised" => ClusterMethod::Organised,
                    "kdtree" => ClusterMethod::Kdtree,
                    other => {
                        return Err(PyValueError::new_err(format!(
                            "unknown method `{other}` (expected auto, organised or kdtree)"
                        )))
                    }
                }
            }
            other => {
                return Err(PyTypeError::new_err(format!(
                    "unknown segmentation parameter `{other}` (see budge.Segmentation.defaults())"
                )))
            }
        }
    }
    Ok((p, method))
}

fn run_segment(
    py: Python<'_>,
    scan: &Scan,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<Segmentation> {
    let (params, method) = segment_params(kwargs)?;
    let bin = scan.bin;
    let (result, timings) = py.detach(|| {
        let mut timings = Timings::default();
        let r = segment_cloud(
            &scan.cloud,
            &scan.camera_to_bin,
            &bin,
            &params,
            method,
            &mut timings,
        );
        (r, timings)
    });
    let seg = result.map_err(|source| {
        // `budge plan --cloud` words: "SCAN: what went wrong".
        errors::SegmentError::new_err(format!("{}: {source}", scan.name.display()))
    })?;
    Ok(Segmentation {
        seg,
        timings,
        bin,
        pusher: scan.pusher,
    })
}

/// Segments a scan into clusters as `budge segment` does: crop to the bin, remove the floor,
/// optionally voxel-downsample, extract Euclidean clusters, reduce each to `budge.MAX_POINTS`.
///
/// Keywords (defaults in `budge.Segmentation.defaults()`): `wall_margin`, `floor_tolerance`,
/// `above_walls`, `voxel`, `cluster_tolerance` (m), `min_cluster_area` (m², seen from
/// above), `min_cluster_size` (points, replaces the area when given), `max_cluster_size`
/// (points), `method` (`"auto"`, `"organised"` or `"kdtree"`). Raises `budge.SegmentError` when nothing
/// usable is found. Runs without the GIL.
#[pyfunction]
#[pyo3(signature = (scan, **params))]
fn segment(
    py: Python<'_>,
    scan: &Scan,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<Segmentation> {
    run_segment(py, scan, params)
}

/// The whole host path, `budge plan --cloud`: reads the scan, segments it, plans.
///
/// Takes `read_scan`'s arguments, `plan`'s `policy` (default `"all"`), `seed` and `config`,
/// and `segment`'s keywords. Returns `(result, segmentation)`, where `result` is what
/// `budge.plan` returns for `policy`.
#[pyfunction]
#[pyo3(signature = (path, bin, *, extrinsics = None, intrinsics = None, units = "auto", policy = None, seed = 0, config = None, **params))]
#[allow(clippy::too_many_arguments)]
fn plan_scan(
    py: Python<'_>,
    path: PathBuf,
    bin: &Bound<'_, PyAny>,
    extrinsics: Option<&Bound<'_, PyAny>>,
    intrinsics: Option<&Bound<'_, PyAny>>,
    units: &str,
    policy: Option<&Bound<'_, PyAny>>,
    seed: u64,
    config: Option<&Config>,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<Py<PyTuple>> {
    let choice = match policy {
        Some(p) => policy_choice(p)?,
        None => budge_host::plan::PolicyChoice::All,
    };
    let planner = planner_of(config)?;
    let scan = read_scan(py, path, bin, extrinsics, intrinsics, units, None, None)?;
    let seg = run_segment(py, &scan, params)?;
    let scene = seg.scene(None).map_err(|e| {
        errors::SceneError::new_err(format!("{}: {}", scan.name.display(), e.value(py)))
    })?;
    let results = plan_results(py, &scene, choice, seed, &planner);
    let result = results_to_python(py, choice, results)?;
    Ok(PyTuple::new(py, [result, Py::new(py, seg)?.into_any()])?.unbind())
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Scan>()?;
    m.add_class::<Segmentation>()?;
    m.add_function(wrap_pyfunction!(read_scan, m)?)?;
    m.add_function(wrap_pyfunction!(segment, m)?)?;
    m.add_function(wrap_pyfunction!(plan_scan, m)?)?;
    Ok(())
}
