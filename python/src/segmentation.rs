//! `segment`: a scan's clusters as `budge segment` finds them, and the `Segmentation` it
//! returns (clusters, summaries, counts, warnings, stage times, the scene to plan on).

use numpy::PyArray2;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use budge_host::pipeline::{
    segment_cloud, ClusterMethod, ClusterSummary, Segmentation as HostSegmentation, Timings,
};
use budge_host::scene_file::{BinSpec, PusherSpec};
use budge_host::segment::SegmentParams;

use crate::errors;
use crate::params::Pusher;
use crate::planning::{points_array, Scene};
use crate::scan::Scan;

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
    pub(crate) fn scene(&self, pusher: Option<&Pusher>) -> PyResult<Scene> {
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
        d.set_item("crease_angle", p.crease_angle)?;
        d.set_item("crease_reach", p.crease_reach)?;
        d.set_item("crease_jump", p.crease_jump)?;
        d.set_item("fragment_reach", p.fragment_reach)?;
        d.set_item("crease_small_seed", p.crease_small_seed)?;
        d.set_item("crease_seam_step", p.crease_seam_step)?;
        d.set_item("crease_near_jump", p.crease_near_jump)?;
        d.set_item("crease_fold", p.crease_fold)?;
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
            "crease_angle" => p.crease_angle = value.extract()?,
            "crease_reach" => p.crease_reach = value.extract()?,
            "crease_jump" => p.crease_jump = value.extract()?,
            "fragment_reach" => p.fragment_reach = value.extract()?,
            "crease_small_seed" => p.crease_small_seed = value.extract()?,
            "crease_seam_step" => p.crease_seam_step = value.extract()?,
            "crease_near_jump" => p.crease_near_jump = value.extract()?,
            "crease_fold" => p.crease_fold = value.extract()?,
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

pub(crate) fn run_segment(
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

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Segmentation>()?;
    m.add_function(wrap_pyfunction!(segment, m)?)?;
    Ok(())
}
