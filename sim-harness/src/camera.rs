//! The overhead depth camera: PhoXi-like intrinsics, a sampled pose above the bin, and a render
//! by ray casting the colliders (objects, floor, walls) into the host's organised
//! [`Cloud`] (camera frame, metres) with each pixel's ground-truth label.
//!
//! Camera frame as the host reads it: x right, y down, z along the optical axis; pixel (u, v)
//! looks along ((u - cx) / fx, (v - cy) / fy, 1), the convention of the host's deprojection.

use std::path::{Path, PathBuf};

use budge_host::cloud::{CameraToBin, Cloud, Intrinsics};
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::{Isometry, Point, Vector};
use parry3d::query::{Ray, RayCast};
use parry3d::shape::{Cuboid, Shape};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use rayon::prelude::*;

use crate::error::{io_err, SimError};
use crate::objects::ObjectShape;
use crate::state::{BinSpec, HeapState};
use crate::world::bin_boxes;

/// A PhoXi M-like sensor: 1032 x 772 pixels, fx = fy = 1122, principal point at the centre.
pub const PHOXI_INTRINSICS: Intrinsics = Intrinsics {
    width: 1032,
    height: 772,
    fx: 1122.0,
    fy: 1122.0,
    cx: 516.0,
    cy: 386.0,
};

/// Rays stop at this distance, metres (well past the floor from any sampled pose).
pub const MAX_RANGE: f32 = 5.0;

/// Something a ray can hit: pose, shape, label, world-frame box.
type Target = (Isometry<f32>, Box<dyn Shape>, PixelLabel, Aabb);
/// One rendered pixel: camera-frame point, bin-frame point, label.
type Pixel = (Option<[f32; 3]>, Option<[f32; 3]>, PixelLabel);

/// A camera: intrinsics and its pose in the bin frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Pixels and focal lengths.
    pub intrinsics: Intrinsics,
    /// Camera frame to bin frame (metres).
    pub pose: Isometry<f32>,
}

/// What a pixel sees.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PixelLabel {
    /// Nothing within range.
    Empty,
    /// The floor or a wall.
    Bin,
    /// The object with this id.
    Object(u32),
}

impl PixelLabel {
    /// The value written in the label PNG: 0 empty, 1 bin, id + 2 for an object (saturating).
    pub fn code(self) -> u16 {
        match self {
            Self::Empty => 0,
            Self::Bin => 1,
            Self::Object(id) => u16::try_from(id.saturating_add(2)).unwrap_or(u16::MAX),
        }
    }
}

/// A rendered frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Render {
    /// Organised cloud in the camera frame, metres (`None` = no return), with intrinsics.
    pub cloud: Cloud,
    /// The same points in the bin frame, metres.
    pub points_bin: Vec<Option<[f32; 3]>>,
    /// Ground truth per pixel, raster order.
    pub labels: Vec<PixelLabel>,
}

impl Camera {
    /// Looking straight down from `height` metres above the centre of the bin floor, image x
    /// along bin +x and image y along bin -y.
    pub fn overhead(bin: &BinSpec, height: f32, intrinsics: Intrinsics) -> Self {
        let c = bin.centre();
        Self::look_at([c[0], c[1], height], c, 0.0, intrinsics)
    }

    /// A camera at `eye` looking at `target` (bin frame, metres), the image x axis turned by
    /// `yaw` radians about bin z from bin +x.
    pub fn look_at(eye: [f32; 3], target: [f32; 3], yaw: f32, intrinsics: Intrinsics) -> Self {
        let e = Vector::new(eye[0], eye[1], eye[2]);
        let zc = (Vector::new(target[0], target[1], target[2]) - e).normalize();
        let x_hint = Vector::new(yaw.cos(), yaw.sin(), 0.0);
        let yc = zc.cross(&x_hint).normalize();
        let xc = yc.cross(&zc);
        let m = rapier3d::na::Matrix3::from_columns(&[xc, yc, zc]);
        let rot = rapier3d::na::UnitQuaternion::from_matrix(&m);
        Self {
            intrinsics,
            pose: Isometry::from_parts(e.into(), rot),
        }
    }

    /// A sampled pose like the paper's (§VI: camera pose is sampled): 0.75-0.85 m above the
    /// floor, within 2 cm of the bin centre, aimed within 2 cm of it, image yaw within 0.05 rad.
    pub fn sample(bin: &BinSpec, seed: u64) -> Self {
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let c = bin.centre();
        let mut jitter = || rng.random_range(-0.02f32..=0.02);
        let eye = [c[0] + jitter(), c[1] + jitter(), 0.0];
        let target = [c[0] + jitter(), c[1] + jitter(), 0.0];
        let height = 0.75 + 0.1 * rng.random::<f32>();
        let yaw = rng.random_range(-0.05f32..=0.05);
        Self::look_at([eye[0], eye[1], height], target, yaw, PHOXI_INTRINSICS)
    }

    /// The pose as the host's row-major camera-to-bin matrix.
    pub fn camera_to_bin(&self) -> CameraToBin {
        let h = self.pose.to_homogeneous();
        let mut matrix = [[0.0f64; 4]; 4];
        for (r, row) in matrix.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v = f64::from(h[(r, c)]);
            }
        }
        CameraToBin { matrix }
    }

    /// Renders `state` (its objects' shapes in `shapes`, same order).
    pub fn render(&self, state: &HeapState, shapes: &[ObjectShape]) -> Result<Render, SimError> {
        if shapes.len() != state.objects.len() {
            return Err(SimError::InvalidParameter(format!(
                "{} shapes for {} objects",
                shapes.len(),
                state.objects.len()
            )));
        }
        let k = self.intrinsics;
        let ok = k.width > 0
            && k.height > 0
            && k.fx.is_finite()
            && k.fy.is_finite()
            && k.fx > 0.0
            && k.fy > 0.0
            && k.cx.is_finite()
            && k.cy.is_finite();
        if !ok {
            return Err(SimError::InvalidParameter(format!(
                "intrinsics {k:?}: sizes and focal lengths must be positive and finite"
            )));
        }
        // Everything the rays can hit, with world-frame boxes to skip most shapes per ray.
        let mut targets: Vec<Target> = Vec::new();
        for (iso, half) in bin_boxes(&state.bin) {
            let c = Cuboid::new(half.into());
            let aabb = c.compute_aabb(&iso);
            targets.push((iso, Box::new(c), PixelLabel::Bin, aabb));
        }
        for (o, s) in state.objects.iter().zip(shapes) {
            let iso = o.pose();
            let aabb = s.shape.compute_aabb(&iso).loosened(1e-4);
            targets.push((iso, s.shape.clone_dyn(), PixelLabel::Object(o.id), aabb));
        }
        let (w, h) = (k.width as usize, k.height as usize);
        let origin = Point::from(self.pose.translation.vector);
        let rot = self.pose.rotation;
        let mut out: Vec<Pixel> = vec![(None, None, PixelLabel::Empty); w * h];
        out.par_chunks_mut(w).enumerate().for_each(|(v, row)| {
            #[allow(clippy::cast_possible_truncation)]
            let ry = ((v as f64 - k.cy) / k.fy) as f32;
            for (u, px) in row.iter_mut().enumerate() {
                #[allow(clippy::cast_possible_truncation)]
                let rx = ((u as f64 - k.cx) / k.fx) as f32;
                let dir_cam = Vector::new(rx, ry, 1.0);
                // Not normalised: the time of impact is then the camera-frame depth.
                let ray = Ray::new(origin, rot * dir_cam);
                let mut best = MAX_RANGE;
                let mut label = PixelLabel::Empty;
                for (iso, shape, l, aabb) in &targets {
                    let Some(t0) = aabb.cast_local_ray(&ray, best, true) else {
                        continue;
                    };
                    if t0 >= best {
                        continue;
                    }
                    if let Some(t) = shape.cast_ray(iso, &ray, best, true) {
                        if t < best {
                            best = t;
                            label = *l;
                        }
                    }
                }
                if label != PixelLabel::Empty {
                    let pb = ray.point_at(best);
                    *px = (
                        Some([rx * best, ry * best, best]),
                        Some([pb.x, pb.y, pb.z]),
                        label,
                    );
                }
            }
        });
        let mut points_cam = Vec::with_capacity(w * h);
        let mut points_bin = Vec::with_capacity(w * h);
        let mut labels = Vec::with_capacity(w * h);
        for (pc, pb, l) in out {
            points_cam.push(pc);
            points_bin.push(pb);
            labels.push(l);
        }
        Ok(Render {
            cloud: Cloud {
                width: w,
                height: h,
                points_cam,
                normals_cam: None,
                confidence: None,
                intrinsics: Some(k),
            },
            points_bin,
            labels,
        })
    }
}

/// Paths of the files `scan` writes beside `out` (`SCAN.ply` or `SCAN.tif`).
#[derive(Clone, Debug, PartialEq)]
pub struct ScanFiles {
    /// The cloud (PLY) or depth map (TIFF).
    pub scan: PathBuf,
    /// `SCAN.intrinsics.toml`.
    pub intrinsics: PathBuf,
    /// `SCAN.extrinsics.toml` (camera to bin).
    pub extrinsics: PathBuf,
    /// `SCAN.labels.png`: 16-bit labels (0 empty, 1 bin, object id + 2).
    pub labels: PathBuf,
    /// `SCAN.bin.toml`: the bin in the host's config format.
    pub bin: PathBuf,
}

impl ScanFiles {
    /// The files that go with `out`.
    pub fn beside(out: &Path) -> Self {
        let with = |suffix: &str| {
            let mut p = out.to_path_buf();
            let stem = out
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            p.set_file_name(format!("{stem}.{suffix}"));
            p
        };
        Self {
            scan: out.to_path_buf(),
            intrinsics: with("intrinsics.toml"),
            extrinsics: with("extrinsics.toml"),
            labels: with("labels.png"),
            bin: with("bin.toml"),
        }
    }
}

/// Writes a render: the scan (PLY in mm with the PhoXi header, or float TIFF depth in mm, by
/// `out`'s extension), the intrinsics, extrinsics and bin files the host reads, and the label
/// PNG.
pub fn write_scan(
    camera: &Camera,
    render: &Render,
    bin: &BinSpec,
    out: &Path,
) -> Result<ScanFiles, SimError> {
    let files = ScanFiles::beside(out);
    let ext = out
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "ply" => budge_host::io::ply::write_phoxi_ply_file(
            out,
            &render.cloud,
            budge_host::io::ply::PlyEncoding::BinaryLittleEndian,
        )
        .map_err(|e| SimError::InvalidParameter(e.to_string()))?,
        "tif" | "tiff" => budge_host::io::tiff::write_depth_tiff_file(out, &render.cloud)
            .map_err(|e| SimError::InvalidParameter(e.to_string()))?,
        _ => {
            return Err(SimError::InvalidParameter(format!(
                "{}: the scan must end in .ply, .tif or .tiff",
                out.display()
            )))
        }
    }
    let k = camera.intrinsics;
    let intr = format!(
        "# camera intrinsics, pixels (written by budge-sim scan)\nversion = 1\nfx = {:?}\nfy = {:?}\ncx = {:?}\ncy = {:?}\n",
        k.fx, k.fy, k.cx, k.cy
    );
    std::fs::write(&files.intrinsics, intr).map_err(io_err(&files.intrinsics))?;
    let m = camera.camera_to_bin().matrix;
    let rows: Vec<String> = m
        .iter()
        .map(|r| format!("[{:?}, {:?}, {:?}, {:?}]", r[0], r[1], r[2], r[3]))
        .collect();
    let extr = format!(
        "# camera frame -> bin frame, metres (written by budge-sim scan)\nversion = 1\nmatrix = [{}]\n",
        rows.join(", ")
    );
    std::fs::write(&files.extrinsics, extr).map_err(io_err(&files.extrinsics))?;
    let bin_text = format!(
        "# bin, metres, bin frame (written by budge-sim scan)\nversion = 1\n[bin]\nmin = [{:?}, {:?}]\nmax = [{:?}, {:?}]\nwall_height = {:?}\n",
        f64::from(bin.min[0]),
        f64::from(bin.min[1]),
        f64::from(bin.max[0]),
        f64::from(bin.max[1]),
        f64::from(bin.wall_height)
    );
    std::fs::write(&files.bin, bin_text).map_err(io_err(&files.bin))?;
    write_labels_png(&files.labels, render)?;
    Ok(files)
}

fn write_labels_png(path: &Path, render: &Render) -> Result<(), SimError> {
    let f = std::fs::File::create(path).map_err(io_err(path))?;
    let w = u32::try_from(render.cloud.width).map_err(|e| SimError::Internal(e.to_string()))?;
    let h = u32::try_from(render.cloud.height).map_err(|e| SimError::Internal(e.to_string()))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(f), w, h);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Sixteen);
    let png_err = |e: png::EncodingError| SimError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    };
    let mut writer = enc.write_header().map_err(png_err)?;
    let data: Vec<u8> = render
        .labels
        .iter()
        .flat_map(|l| l.code().to_be_bytes())
        .collect();
    writer.write_image_data(&data).map_err(png_err)?;
    writer.finish().map_err(png_err)
}
