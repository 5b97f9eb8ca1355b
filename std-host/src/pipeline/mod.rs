//! The whole host path: cloud -> bin frame -> crop -> floor -> (voxel) -> clusters ->
//! creases -> small fragments joined -> reduction, timed per stage.

use std::time::Instant;

use serde::Serialize;

mod fragments;
mod sizes;
mod timings;

use fragments::join_fragments;
use sizes::{object_sized_warning, split_by_size, summarise};
pub use sizes::{ClusterSummary, OBJECT_SIZE};
pub use timings::{StageTime, Timings};

use crate::capacity::{HostScene, MAX_CLUSTERS, MAX_POINTS};
use crate::cloud::{CameraToBin, Cloud};
use crate::cluster::{finish, grid_clusters, kdtree_clusters, organised_clusters, ClusterList};
use crate::crease::{split_at_creases, CreaseParams};
use crate::frame::BinPoints;
use crate::hull::floor_hull_indices;
use crate::reduce::reduce_with_hull;
use crate::scene_file::{
    BinSpec, ClusterSpec, PusherSpec, SceneFile, SceneFileError, SCENE_FORMAT_VERSION,
};
use crate::segment::{
    bin_frame_extent, floor_offset, frame_and_crop, remove_floor, voxel_downsample, SegmentParams,
};

/// Which neighbour search finds the clusters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ClusterMethod {
    /// The grid of tolerance-sized cells (`cluster::grid_clusters`) for every cloud, the
    /// kd-tree for a cloud spread too wide for the grid.
    #[default]
    Auto,
    /// Image windows for organised scans with intrinsics (`cluster::organised_clusters`),
    /// kd-tree otherwise.
    Organised,
    /// Always the kd-tree (kiddo), as PCL.
    Kdtree,
}

/// What segmentation produced.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Segmentation {
    /// Clusters passed to the planner, largest first; their index is the push target.
    pub clusters: Vec<ClusterSummary>,
    /// Clusters beyond `MAX_CLUSTERS`, dropped (smallest ones).
    pub dropped: Vec<ClusterSummary>,
    /// The reduced points of each kept cluster, bin frame, m.
    #[serde(skip)]
    pub reduced: Vec<Vec<[f32; 3]>>,
    /// Neighbour search used: `grid`, `organised` or `kdtree`.
    pub method: &'static str,
    /// Human-readable warnings (dropped clusters, floor offset).
    pub warnings: Vec<String>,
    /// Point counts after each stage.
    pub counts: Vec<(&'static str, usize)>,
    /// Smallest cluster kept, points: `--min-cluster-size`, or `--min-cluster-area` times
    /// the measured density.
    pub min_points: usize,
    /// Points per m² seen from above in the clustered cloud (after voxels, if any).
    pub density_per_m2: f64,
}

impl Segmentation {
    /// The segmented scene as a scene file (bin frame, metres), replayable by `budge plan`.
    pub fn to_scene_file(&self, bin: BinSpec, pusher: Option<PusherSpec>) -> SceneFile {
        SceneFile {
            version: SCENE_FORMAT_VERSION,
            bin,
            pusher,
            clusters: self
                .reduced
                .iter()
                .map(|p| ClusterSpec { points: p.clone() })
                .collect(),
        }
    }
}

/// Why a scan yields no scene.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SegmentError {
    /// Parameters out of range.
    #[error("bad segmentation parameters: {0}")]
    Params(String),
    /// Nothing of the scan lies in the bin.
    #[error("none of the {valid} valid points lies inside the bin after the camera-to-bin transform (their bin-frame extent is {extent}); wrong units or extrinsics?")]
    NothingInBin {
        /// Valid points in the scan.
        valid: usize,
        /// Bounding box of the transformed points, for the reader to compare with the bin.
        extent: String,
    },
    /// Points in the bin, but no cluster within the size limits.
    #[error("no cluster found: {above_floor} points above the floor form {components} components at {tolerance} m tolerance, the largest of {largest} points, none within the size limits (at most {max} points){why}")]
    NoCluster {
        /// Points left after floor removal (after voxels, if any).
        above_floor: usize,
        /// Connected components found.
        components: usize,
        /// Points in the largest component.
        largest: usize,
        /// Minimum cluster size, points (from the area rule: about).
        min: usize,
        /// Maximum cluster size.
        max: usize,
        /// Cluster tolerance, m.
        tolerance: f32,
        /// Why, in words: the minimum area at the measured density, a tolerance below the
        /// voxel spacing.
        why: String,
    },
    /// The clusters found do not make a scene the planner accepts.
    #[error("the segmented scene is refused: {0}")]
    Scene(SceneFileError),
}

fn extent([lo, hi]: [[f32; 3]; 2]) -> String {
    format!(
        "x {:.3}..{:.3}, y {:.3}..{:.3}, z {:.3}..{:.3} m",
        lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]
    )
}

/// Every component of `points` (no size limits) by the search `method` asks for, and the
/// name of the search that found them: `cloud` is the raster the points came from, if they
/// still follow it (not after voxels).
fn cluster(
    points: &BinPoints,
    cloud: Option<&Cloud>,
    tolerance: f32,
    method: ClusterMethod,
) -> (ClusterList, &'static str) {
    let found = match method {
        ClusterMethod::Auto => {
            grid_clusters(&points.points_bin, tolerance, 1, usize::MAX).map(|c| (c, "grid"))
        }
        ClusterMethod::Organised => cloud
            .and_then(|cloud| organised_clusters(points, cloud, tolerance, 1, usize::MAX))
            .map(|c| (c, "organised")),
        ClusterMethod::Kdtree => None,
    };
    found.unwrap_or_else(|| {
        (
            kdtree_clusters(&points.points_bin, tolerance, 1, usize::MAX),
            "kdtree",
        )
    })
}

/// Floor offsets beyond this (m) get a warning: the extrinsics probably do not put the floor
/// at z = 0.
pub const FLOOR_WARNING: f32 = 0.01;

/// Segments a camera-frame cloud into at most `MAX_CLUSTERS` clusters of at most `MAX_POINTS`
/// points each, bin frame. Stage times are appended to `timings`.
pub fn segment_cloud(
    cloud: &Cloud,
    camera_to_bin: &CameraToBin,
    bin: &BinSpec,
    params: &SegmentParams,
    method: ClusterMethod,
    timings: &mut Timings,
) -> Result<Segmentation, SegmentError> {
    params.check().map_err(SegmentError::Params)?;
    let mut counts = Vec::new();
    let mut warnings = Vec::new();
    let t = Instant::now();
    let framed = frame_and_crop(cloud, camera_to_bin, bin, params);
    let mut pts = framed.points;
    counts.push(("valid", framed.valid));
    counts.push(("in_bin", pts.len()));
    if pts.is_empty() {
        return Err(SegmentError::NothingInBin {
            valid: framed.valid,
            extent: extent(bin_frame_extent(cloud, camera_to_bin)),
        });
    }
    // Seen from above, the cropped bin (floor and objects) covers its area about once.
    let m = params.wall_margin;
    let crop_area = f64::from((bin.max[0] - bin.min[0] - 2.0 * m).max(1e-6))
        * f64::from((bin.max[1] - bin.min[1] - 2.0 * m).max(1e-6));
    #[allow(clippy::cast_precision_loss)]
    let mut density = pts.len() as f64 / crop_area;
    let t = timings.lap("frame", t);

    if let Some(z) = floor_offset(&pts) {
        if z.abs() > FLOOR_WARNING {
            warnings.push(format!(
                "the lowest 5 % of points in the bin sit at z = {z:.3} m, not near the floor z = 0: check the extrinsics"
            ));
        }
    }
    remove_floor(&mut pts, params);
    counts.push(("above_floor", pts.len()));
    let t = timings.lap("floor", t);

    let mut why = String::new();
    // All components: the size limits are applied below, where the dropped ones are seen.
    let (components, method_used, pts) = if params.voxel > 0.0 {
        let down = voxel_downsample(&pts, params.voxel);
        #[allow(clippy::cast_precision_loss)]
        if !pts.is_empty() {
            density *= down.len() as f64 / pts.len() as f64;
        }
        counts.push(("voxels", down.len()));
        if params.cluster_tolerance < params.voxel {
            let w = format!(
                "the cluster tolerance {} m is below the voxel size {} m: neighbouring voxels' points lie about one voxel apart, so most are not joined (use a tolerance of at least 1.5 voxels)",
                params.cluster_tolerance, params.voxel
            );
            why = format!("; {w}");
            warnings.push(w);
        }
        let t = timings.lap("voxel", t);
        let (c, m) = cluster(&down, None, params.cluster_tolerance, method);
        timings.lap("cluster", t);
        (c, m, down)
    } else {
        let (c, m) = cluster(&pts, Some(cloud), params.cluster_tolerance, method);
        timings.lap("cluster", t);
        (c, m, pts)
    };
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let min_points = params
        .min_cluster_size
        .unwrap_or_else(|| ((f64::from(params.min_cluster_area) * density).ceil() as usize).max(2));
    let (clusters, too_small, too_large) =
        split_by_size(components, min_points, params.max_cluster_size);
    let t = Instant::now();
    let creases = CreaseParams {
        angle_deg: params.crease_angle,
        reach: params.crease_reach,
        tolerance: params.cluster_tolerance,
        jump: params.crease_jump,
        min_points,
        small_seed: params.crease_small_seed,
        seam_step: params.crease_seam_step,
        near_jump: params.crease_near_jump,
        fold_deg: params.crease_fold,
    };
    let mut clusters = finish(split_at_creases(&pts, clusters, &creases), 1, usize::MAX);
    timings.lap("crease", t);
    let t = Instant::now();
    let joined = join_fragments(
        &mut clusters,
        too_small,
        &pts.points_bin,
        params.fragment_reach,
    );
    let too_small = joined.left;
    let mut hulls = joined.hulls.map(Vec::into_iter);
    timings.lap("fragments", t);
    let min_rule = match params.min_cluster_size {
        Some(n) => format!("{n} points (--min-cluster-size)"),
        None => format!(
            "{:.1} cm² seen from above (--min-cluster-area; about {min_points} points at the measured {:.3} points/mm²)",
            params.min_cluster_area * 1e4,
            density * 1e-6
        ),
    };
    if let Some(w) = object_sized_warning(&too_small, &clusters, &pts.points_bin, &min_rule) {
        warnings.push(w);
    }
    if !too_large.is_empty() {
        let sizes: Vec<String> = too_large.iter().map(|c| c.len().to_string()).collect();
        warnings.push(format!(
            "{} components above the maximum of {} points are dropped (not split): {} points",
            too_large.len(),
            params.max_cluster_size,
            sizes.join(", ")
        ));
    }
    if clusters.is_empty() {
        let largest = too_small
            .iter()
            .chain(&too_large)
            .map(Vec::len)
            .max()
            .unwrap_or(0);
        return Err(SegmentError::NoCluster {
            above_floor: pts.len(),
            components: too_small.len() + too_large.len(),
            largest,
            min: min_points,
            max: params.max_cluster_size,
            tolerance: params.cluster_tolerance,
            why: format!("; the minimum is {min_rule}{why}"),
        });
    }

    let t = Instant::now();
    let mut kept = Vec::new();
    let mut reduced = Vec::new();
    let mut dropped = Vec::new();
    for (rank, c) in clusters.iter().enumerate() {
        let points: Vec<[f32; 3]> = c.iter().map(|&i| pts.points_bin[i as usize]).collect();
        // The fragments stage's hull of this cluster, else reduction finds it.
        let hull = hulls.as_mut().and_then(Iterator::next);
        if rank < MAX_CLUSTERS {
            let r = reduce_with_hull(&points, MAX_POINTS, || {
                hull.unwrap_or_else(|| floor_hull_indices(&points))
            });
            kept.push(summarise(&points, r.len()));
            reduced.push(r);
        } else {
            dropped.push(summarise(&points, 0));
        }
    }
    if !dropped.is_empty() {
        let names: Vec<String> = dropped
            .iter()
            .map(|d| {
                format!(
                    "{} points at ({:.3}, {:.3}, {:.3})",
                    d.points, d.centroid[0], d.centroid[1], d.centroid[2]
                )
            })
            .collect();
        warnings.push(format!(
            "{} clusters found, the planner takes the {MAX_CLUSTERS} largest; dropped: {}",
            clusters.len(),
            names.join("; ")
        ));
    }
    timings.lap("reduce", t);
    Ok(Segmentation {
        clusters: kept,
        dropped,
        reduced,
        method: method_used,
        warnings,
        counts,
        min_points,
        density_per_m2: density,
    })
}

/// A scan segmented into a scene the planner accepts.
#[derive(Debug)]
pub struct SegmentedScan {
    /// What segmentation found (clusters, warnings, counts).
    pub seg: Segmentation,
    /// The scene as a file, replayable by `budge plan --scene`.
    pub file: SceneFile,
    /// The core's checked scene of the same clusters.
    pub scene: HostScene,
}

/// Segments a camera-frame scan ([`segment_cloud`]) and builds the scene the default
/// planner takes, checked by the core so a written scene file cannot fail on replay. Stage
/// times are appended to `timings` (building the scene is the stage `scene`).
pub fn segment_scan(
    cloud: &Cloud,
    camera_to_bin: &CameraToBin,
    bin: BinSpec,
    pusher: Option<PusherSpec>,
    params: &SegmentParams,
    method: ClusterMethod,
    timings: &mut Timings,
) -> Result<SegmentedScan, SegmentError> {
    let default = budge::Config::default();
    segment_scan_for(
        &default,
        cloud,
        camera_to_bin,
        bin,
        pusher,
        params,
        method,
        timings,
    )
}

/// [`segment_scan`] for the planner configured by `config` (the scene's contact parts are
/// for its push heights).
#[allow(clippy::too_many_arguments)]
pub fn segment_scan_for(
    config: &budge::Config,
    cloud: &Cloud,
    camera_to_bin: &CameraToBin,
    bin: BinSpec,
    pusher: Option<PusherSpec>,
    params: &SegmentParams,
    method: ClusterMethod,
    timings: &mut Timings,
) -> Result<SegmentedScan, SegmentError> {
    let seg = segment_cloud(cloud, camera_to_bin, &bin, params, method, timings)?;
    let t = Instant::now();
    let file = seg.to_scene_file(bin, pusher);
    let scene = file.to_scene_for(config).map_err(SegmentError::Scene)?;
    timings.lap("scene", t);
    Ok(SegmentedScan { seg, file, scene })
}
