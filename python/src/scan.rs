//! The host's scan path: `read_scan` and the `Scan` it makes, and `plan_scan`, the whole path
//! (read, segment, plan); segmentation is in [`crate::segmentation`].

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
use budge_host::scene_file::{BinSpec, PusherSpec};

use crate::errors;
use crate::params::{planner_of, Bin, Config};
use crate::planning::{plan_results, points_array, policy_choice, results_to_python};
use crate::segmentation::run_segment;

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
    m.add_function(wrap_pyfunction!(read_scan, m)?)?;
    m.add_function(wrap_pyfunction!(plan_scan, m)?)?;
    Ok(())
}
