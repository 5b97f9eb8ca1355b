//! Crop, floor removal and optional voxel downsampling, bin frame, metres.
//!
//! Floor removal is a height threshold against z = 0, not a RANSAC plane fit: the bin frame
//! is defined by the calibrated extrinsics to have its floor at z = 0, and the planner works
//! in that same frame, so a fitted plane would silently paper over a calibration error that
//! would also misplace every push. Instead [`floor_offset`] estimates where the floor
//! actually is and the pipeline warns when it is more than a tolerance away from z = 0.

use crate::cloud::{CameraToBin, Cloud};
use crate::frame::BinPoints;
use crate::scene_file::BinSpec;

/// Segmentation parameters (metres unless stated), with defaults for a PhoXi M frame of a bin
/// seen from about 1 m.
#[derive(Clone, Copy, Debug, PartialEq, clap::Args, serde::Serialize)]
pub struct SegmentParams {
    /// Band along the inner walls that is cropped away (wall points, rim, mixed pixels), m.
    #[arg(long, default_value_t = 0.005)]
    pub wall_margin: f32,
    /// Points at most this high above z = 0 are floor, m.
    #[arg(long, default_value_t = 0.004)]
    pub floor_tolerance: f32,
    /// Points higher than this above the wall top are dropped (robot, noise), m.
    #[arg(long, default_value_t = 0.3)]
    pub above_walls: f32,
    /// Voxel leaf size for downsampling before clustering, m; 0 disables it.
    #[arg(long, default_value_t = 0.0)]
    pub voxel: f32,
    /// Euclidean cluster tolerance (PCL `setClusterTolerance`), m.
    #[arg(long, default_value_t = 0.004)]
    pub cluster_tolerance: f32,
    /// Smallest cluster kept, as visible surface seen from above, m² (default 4 cm²): a
    /// number of points from the measured point density of the cropped scan, so a
    /// downsampled or higher-resolution cloud keeps the same objects. Smaller components are
    /// the fragments that steep object sides break into, not objects.
    #[arg(long, default_value_t = DEFAULT_MIN_CLUSTER_AREA, value_name = "M2")]
    pub min_cluster_area: f32,
    /// Smallest cluster kept, points (PCL `setMinClusterSize`); replaces
    /// `--min-cluster-area` when given.
    #[arg(long, value_name = "N")]
    pub min_cluster_size: Option<usize>,
    /// Largest cluster kept, points (PCL `setMaxClusterSize`); larger ones are dropped.
    #[arg(long, default_value_t = 10_000_000)]
    pub max_cluster_size: usize,
    /// A cluster is split where its surface turns concave by more than this along a raster
    /// row or column (the seam of two touching objects), degrees; 0 keeps Euclidean
    /// clusters whole (PCL's). Organised scans only.
    #[arg(long, default_value_t = DEFAULT_CREASE_ANGLE, value_name = "DEG")]
    pub crease_angle: f32,
    /// How far the surface is followed on either side of a point to find a crease, m.
    #[arg(long, default_value_t = DEFAULT_CREASE_REACH, value_name = "M")]
    pub crease_reach: f32,
    /// A cluster is also split where neighbouring pixels step from one surface onto
    /// another: their distance more than this many times the surface's spacing on either
    /// side; 0 turns it off. Organised scans only.
    #[arg(long, default_value_t = DEFAULT_CREASE_JUMP, value_name = "RATIO")]
    pub crease_jump: f32,
    /// A component below the minimum size whose points come within this distance, seen
    /// from above, of a kept cluster's floor hull joins the nearest such cluster (a steep
    /// side or thin part the tolerance cut off its object), m; farther ones are dropped; 0
    /// drops them all, as PCL does.
    #[arg(long, default_value_t = DEFAULT_FRAGMENT_REACH, value_name = "M")]
    pub fragment_reach: f32,
    /// A piece under the minimum cluster size but at least this share of it is kept apart
    /// when its seam is mostly a step (`--crease-seam-step`); 0 floods every piece under the
    /// minimum into its neighbour. Organised scans only.
    #[arg(long, default_value_t = DEFAULT_CREASE_SMALL_SEED, value_name = "SHARE")]
    pub crease_small_seed: f32,
    /// Share of such a small piece's boundary (raster edges out of it) that must be steps.
    #[arg(long, default_value_t = DEFAULT_CREASE_SEAM_STEP, value_name = "SHARE")]
    pub crease_seam_step: f32,
    /// When above 0, m: `--crease-angle` marks only points this near a step
    /// (`--crease-jump`), where a step seam runs on as a valley; 0 applies it everywhere.
    /// Organised scans only.
    #[arg(long, default_value_t = DEFAULT_CREASE_NEAR_JUMP, value_name = "M")]
    pub crease_near_jump: f32,
    /// A cluster is also split between raster neighbours where its surface folds concave:
    /// the normals on either side (each from its own side's points, `--crease-reach` along
    /// the line) differ by more than this, degrees; 0 turns it off. Organised scans only.
    #[arg(long, default_value_t = DEFAULT_CREASE_FOLD, value_name = "DEG")]
    pub crease_fold: f32,
}

/// Default fragment reach, m (see `SegmentParams::fragment_reach`).
pub const DEFAULT_FRAGMENT_REACH: f32 = 0.01;

/// Default jump ratio (see `SegmentParams::crease_jump`): a step at least twice the
/// surface's own spacing on both sides.
pub const DEFAULT_CREASE_JUMP: f32 = 2.0;

/// Default small-seed share of the minimum cluster size (see
/// `SegmentParams::crease_small_seed`): off. On validate's first 100 held-out heaps (seed 2,
/// measured before the fragment stage)
/// a quarter-size seed kept apart when 35 % of its boundary is a step merged as often as
/// full-size seeds alone (77 of 625 clusters against 75 of 617) and split more objects (38
/// of 582 against 31 of 581; `examples/segment_rates.rs`): the merged second objects are
/// not small pieces behind a step.
pub const DEFAULT_CREASE_SMALL_SEED: f32 = 0.0;

/// Default share of a small piece's boundary that must be steps (see
/// `SegmentParams::crease_seam_step`).
pub const DEFAULT_CREASE_SEAM_STEP: f32 = 0.5;

/// Default near-jump distance, m (see `SegmentParams::crease_near_jump`): 0, which with
/// the angle test off changes nothing. The angle test at 60 degrees within 4 mm of a step,
/// on validate's first 100 held-out heaps (seed 2, before the fragment stage), merged 61 of 663 clusters against 75 of
/// 617 with the step cut alone, and split 45 of 615 objects against 31 of 581; on 40 seen
/// heaps (seed 1) 27 of 309 against 31 of 274 merged, 54 of 240 against 35 of 233 split:
/// as many objects split as merges undone, so it is not on.
pub const DEFAULT_CREASE_NEAR_JUMP: f32 = 0.0;

/// Default fold angle, degrees (see `SegmentParams::crease_fold`). On validate's first 100
/// held-out heaps (seed 2, with the step cut and fragments) 60 degrees merged 70 of 629
/// clusters against 77 of 617 without it and split 31 of 593 objects against 31 of 581;
/// 45-55 degrees undid more merges but split more objects (45: 63 merged, 49 split), 70-80
/// fewer of both. On 100 seen heaps (seed 1) 60 degrees merged 55 of 655 against 62 of 630
/// and split 81 of 563 against 69 of 552 (80: 57 merged, 72 split). Through validate's 1,000
/// held-out scan heaps it raised the pushes that keep every promise from 96.19 to 96.51 %
/// (merged-cluster breaks 100 -> 81; `sim-harness/VALIDATE.md`), so it is on.
pub const DEFAULT_CREASE_FOLD: f32 = 60.0;

/// Default crease angle, degrees (see `SegmentParams::crease_angle`): off. On validate's
/// heaps of seen meshes every angle tried (30 to 70 degrees) split three to four times as
/// many single objects as it separated merged ones (`examples/segment_rates.rs`).
pub const DEFAULT_CREASE_ANGLE: f32 = 0.0;

/// Default crease reach, m: four pixels of a PhoXi M frame at 0.8 m.
pub const DEFAULT_CREASE_REACH: f32 = 0.003;

/// Default smallest cluster, m² seen from above: 4 cm², about 500 points in a 1032 x 772
/// PhoXi frame from 1 m.
pub const DEFAULT_MIN_CLUSTER_AREA: f32 = 4e-4;

impl Default for SegmentParams {
    fn default() -> Self {
        Self {
            wall_margin: 0.005,
            floor_tolerance: 0.004,
            above_walls: 0.3,
            voxel: 0.0,
            cluster_tolerance: 0.004,
            min_cluster_area: DEFAULT_MIN_CLUSTER_AREA,
            min_cluster_size: None,
            max_cluster_size: 10_000_000,
            crease_angle: DEFAULT_CREASE_ANGLE,
            crease_reach: DEFAULT_CREASE_REACH,
            crease_jump: DEFAULT_CREASE_JUMP,
            fragment_reach: DEFAULT_FRAGMENT_REACH,
            crease_small_seed: DEFAULT_CREASE_SMALL_SEED,
            crease_seam_step: DEFAULT_CREASE_SEAM_STEP,
            crease_near_jump: DEFAULT_CREASE_NEAR_JUMP,
            crease_fold: DEFAULT_CREASE_FOLD,
        }
    }
}

impl SegmentParams {
    /// Refuses values that cannot be right (negative, non-finite, zero tolerance).
    pub fn check(&self) -> Result<(), String> {
        let lengths = [
            ("wall margin", self.wall_margin),
            ("floor tolerance", self.floor_tolerance),
            ("height above walls", self.above_walls),
            ("voxel size", self.voxel),
            ("fragment reach", self.fragment_reach),
        ];
        for (name, v) in lengths {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!(
                    "the {name} must be a finite length >= 0 m, not {v}"
                ));
            }
        }
        if !(self.cluster_tolerance.is_finite() && self.cluster_tolerance > 0.0) {
            return Err(format!(
                "the cluster tolerance must be a positive length, not {}",
                self.cluster_tolerance
            ));
        }
        if !(self.min_cluster_area.is_finite() && self.min_cluster_area >= 0.0) {
            return Err(format!(
                "the minimum cluster area must be a finite area >= 0 m², not {}",
                self.min_cluster_area
            ));
        }
        if !(self.crease_angle.is_finite() && (0.0..90.0).contains(&self.crease_angle)) {
            return Err(format!(
                "the crease angle must be at least 0 and under 90 degrees, not {}",
                self.crease_angle
            ));
        }
        if !(self.crease_reach.is_finite() && self.crease_reach > 0.0) {
            return Err(format!(
                "the crease reach must be a positive length, not {}",
                self.crease_reach
            ));
        }
        if !(self.crease_jump.is_finite() && self.crease_jump >= 0.0) {
            return Err(format!(
                "the crease jump ratio must be a finite number >= 0, not {}",
                self.crease_jump
            ));
        }
        if !(self.crease_near_jump.is_finite() && self.crease_near_jump >= 0.0) {
            return Err(format!(
                "the crease near-jump distance must be a finite length >= 0 m, not {}",
                self.crease_near_jump
            ));
        }
        if !(self.crease_fold.is_finite() && (0.0..180.0).contains(&self.crease_fold)) {
            return Err(format!(
                "the crease fold angle must be at least 0 and under 180 degrees, not {}",
                self.crease_fold
            ));
        }
        let shares = [
            ("crease small-seed share", self.crease_small_seed),
            ("crease seam step share", self.crease_seam_step),
        ];
        for (name, v) in shares {
            if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                return Err(format!("the {name} must be between 0 and 1, not {v}"));
            }
        }
        let min = self.min_cluster_size.unwrap_or(2);
        if min < 2 || min > self.max_cluster_size {
            return Err(format!(
                "cluster sizes must satisfy 2 <= min ({min}) <= max ({})",
                self.max_cluster_size
            ));
        }
        Ok(())
    }
}

/// The crop box: the bin interior shrunk by the wall margin, from 5 cm below the floor up to
/// `above_walls` over the wall top, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CropBox {
    lo: [f32; 3],
    hi: [f32; 3],
}

impl CropBox {
    /// The crop box of a bin under the given parameters.
    pub fn new(bin: &BinSpec, params: &SegmentParams) -> Self {
        let m = params.wall_margin;
        // Points well below the floor are sensor artefacts (multipath); a band of 5 cm keeps a
        // slightly low calibration visible to `floor_offset` instead of cutting it away.
        Self {
            lo: [bin.min[0] + m, bin.min[1] + m, -0.05],
            hi: [
                bin.max[0] - m,
                bin.max[1] - m,
                bin.wall_height + params.above_walls,
            ],
        }
    }

    /// True for a bin-frame point inside the box (faces included).
    pub fn contains(&self, p: &[f32; 3]) -> bool {
        p[0] >= self.lo[0]
            && p[0] <= self.hi[0]
            && p[1] >= self.lo[1]
            && p[1] <= self.hi[1]
            && p[2] >= self.lo[2]
            && p[2] <= self.hi[2]
    }
}

/// Keeps the points inside the bin interior shrunk by the wall margin, from below the floor
/// tolerance band up to `above_walls` over the wall top. Returns how many were dropped.
pub fn crop(points: &mut BinPoints, bin: &BinSpec, params: &SegmentParams) -> usize {
    let before = points.len();
    let b = CropBox::new(bin, params);
    points.retain(|p| b.contains(p));
    before - points.len()
}

/// A scan's points in the crop box, bin frame, and how many valid points the scan has.
#[derive(Clone, Debug, PartialEq)]
pub struct Framed {
    /// The valid points inside the crop box, with their raster indices.
    pub points: BinPoints,
    /// Valid points in the scan.
    pub valid: usize,
}

/// [`to_bin_frame`](crate::frame::to_bin_frame) and then [`crop`], in one pass that keeps
/// only the points in the crop box: the same points, bits and order, without the frame-sized
/// copy of every valid point in between (a PhoXi frame is mostly outside the bin).
#[allow(clippy::cast_possible_truncation)]
pub fn frame_and_crop(
    cloud: &Cloud,
    camera_to_bin: &CameraToBin,
    bin: &BinSpec,
    params: &SegmentParams,
) -> Framed {
    let b = CropBox::new(bin, params);
    // Raster indices fit u32, as in `to_bin_frame`: larger clouds are cut short.
    let cap = usize::try_from(1u64 << 32).unwrap_or(usize::MAX);
    let raster = &cloud.points_cam[..cloud.points_cam.len().min(cap)];
    // Capacity for every point: untouched pages cost no memory, and nothing is moved.
    let mut points = BinPoints {
        width: cloud.width,
        height: cloud.height,
        points_bin: Vec::with_capacity(raster.len()),
        pixel: Vec::with_capacity(raster.len()),
    };
    let mut valid = 0;
    for (i, p) in raster.iter().enumerate() {
        let Some(p) = p else {
            continue;
        };
        valid += 1;
        let q = camera_to_bin.apply([f64::from(p[0]), f64::from(p[1]), f64::from(p[2])]);
        let q = [q[0] as f32, q[1] as f32, q[2] as f32];
        if b.contains(&q) {
            points.points_bin.push(q);
            points.pixel.push(i as u32);
        }
    }
    Framed { points, valid }
}

/// Bounding box (lowest, highest corner) of every valid point of `cloud` in the bin frame,
/// m, for the message when none is in the bin.
#[allow(clippy::cast_possible_truncation)]
pub fn bin_frame_extent(cloud: &Cloud, camera_to_bin: &CameraToBin) -> [[f32; 3]; 2] {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in cloud.points_cam.iter().flatten() {
        let q = camera_to_bin.apply([f64::from(p[0]), f64::from(p[1]), f64::from(p[2])]);
        for a in 0..3 {
            lo[a] = lo[a].min(q[a] as f32);
            hi[a] = hi[a].max(q[a] as f32);
        }
    }
    [lo, hi]
}

/// Where the floor seems to be: the 5th percentile of heights, m. Bin floors are mostly
/// visible in a PhoXi frame of a picking bin, so the low tail of heights is floor.
pub fn floor_offset(points: &BinPoints) -> Option<f32> {
    if points.is_empty() {
        return None;
    }
    let mut z: Vec<f32> = points.points_bin.iter().map(|p| p[2]).collect();
    let k = z.len() / 20;
    let (_, v, _) = z.select_nth_unstable_by(k, f32::total_cmp);
    Some(*v)
}

/// Drops floor points (z <= floor tolerance). Returns how many were dropped.
pub fn remove_floor(points: &mut BinPoints, params: &SegmentParams) -> usize {
    let before = points.len();
    let t = params.floor_tolerance;
    points.retain(|p| p[2] > t);
    before - points.len()
}

/// Voxel-grid downsampling (PCL `VoxelGrid` semantics: one point per occupied cube of side
/// `leaf`, at the mean of its points). Deterministic: voxels come out in (x, y, z) key order.
/// The result is unorganised (raster indices are those of each voxel's first point).
#[allow(clippy::cast_possible_truncation, clippy::cast_precision_loss)]
pub fn voxel_downsample(points: &BinPoints, leaf: f32) -> BinPoints {
    let key = |p: &[f32; 3]| -> (i32, i32, i32) {
        // Saturating float-to-int casts: a bin is at most 10 m, far inside i32 at mm leaves.
        (
            (p[0] / leaf).floor() as i32,
            (p[1] / leaf).floor() as i32,
            (p[2] / leaf).floor() as i32,
        )
    };
    let mut order: Vec<u32> = (0..points.len() as u32).collect();
    order.sort_by_key(|&i| (key(&points.points_bin[i as usize]), i));
    let mut out = BinPoints {
        width: 0,
        height: 1,
        points_bin: Vec::new(),
        pixel: Vec::new(),
    };
    let mut run_start = 0;
    while run_start < order.len() {
        let k = key(&points.points_bin[order[run_start] as usize]);
        let mut sum = [0.0f64; 3];
        let mut run_end = run_start;
        while run_end < order.len() && key(&points.points_bin[order[run_end] as usize]) == k {
            let p = points.points_bin[order[run_end] as usize];
            for a in 0..3 {
                sum[a] += f64::from(p[a]);
            }
            run_end += 1;
        }
        let n = (run_end - run_start) as f64;
        out.points_bin.push([
            (sum[0] / n) as f32,
            (sum[1] / n) as f32,
            (sum[2] / n) as f32,
        ]);
        out.pixel.push(points.pixel[order[run_start] as usize]);
        run_start = run_end;
    }
    out.width = out.points_bin.len();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn voxels_average_their_points_in_key_order() {
        let pts = BinPoints {
            width: 4,
            height: 1,
            points_bin: vec![
                [0.011, 0.001, 0.001],
                [0.001, 0.001, 0.001],
                [0.003, 0.003, 0.003],
                [0.019, 0.009, 0.009],
            ],
            pixel: vec![0, 1, 2, 3],
        };
        let v = voxel_downsample(&pts, 0.01);
        assert_eq!(v.len(), 2);
        assert!((v.points_bin[0][0] - 0.002).abs() < 1e-7);
        assert!((v.points_bin[1][0] - 0.015).abs() < 1e-7);
        assert_eq!(v.pixel, vec![1, 0]);
    }

    #[test]
    fn crop_keeps_the_interior_and_floor_removal_the_objects() {
        let bin = BinSpec::new([0.0, 0.0], [0.5, 0.4], 0.1);
        let params = SegmentParams::default();
        let mut pts = BinPoints {
            width: 5,
            height: 1,
            points_bin: vec![
                [0.25, 0.2, 0.0],   // floor
                [0.25, 0.2, 0.03],  // object
                [0.002, 0.2, 0.05], // inside the wall margin
                [0.25, 0.2, 0.5],   // above walls + 0.3 m
                [0.25, 0.45, 0.02], // outside
            ],
            pixel: vec![0, 1, 2, 3, 4],
        };
        assert_eq!(crop(&mut pts, &bin, &params), 3);
        assert_eq!(remove_floor(&mut pts, &params), 1);
        assert_eq!(pts.pixel, vec![1]);
        assert!(params.check().is_ok());
        let bad = SegmentParams {
            cluster_tolerance: 0.0,
            ..params
        };
        assert!(bad.check().is_err());
    }
}
