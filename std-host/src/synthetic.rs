//! Synthetic organised scans: a PhoXi-like pinhole camera looking straight down into a bin
//! of boxes (or from any pose, through a lens with radial distortion), ray cast from the
//! geometry. Used by the end-to-end test, the benchmark and for trying the command line
//! without a sensor.

use rand_core::{RngCore, SeedableRng};

use crate::cloud::{CameraToBin, Cloud, Intrinsics};
use crate::scene_file::BinSpec;

/// A box standing on the floor, bin frame, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxObject {
    /// Centre of the footprint (x, y), m.
    pub centre: [f64; 2],
    /// Half extents along the box's own x and y, m.
    pub half: [f64; 2],
    /// Height, m (the box spans z = 0..height).
    pub height: f64,
    /// Rotation about z, radians.
    pub yaw: f64,
}

/// A rendered scan and the truth behind it.
#[derive(Clone, Debug)]
pub struct SyntheticScan {
    /// The organised cloud, camera frame, metres, with intrinsics.
    pub cloud: Cloud,
    /// Camera-to-bin transform used.
    pub camera_to_bin: CameraToBin,
    /// The bin.
    pub bin: BinSpec,
    /// The boxes.
    pub boxes: Vec<BoxObject>,
    /// For each pixel, the index of the box its ray hit, if any.
    pub hit: Vec<Option<usize>>,
}

/// Ten boxes of 3 to 9 cm, 2 to 8 cm tall, yawed, at least 2 cm apart, in a 0.6 x 0.4 m bin.
pub fn ten_boxes() -> Vec<BoxObject> {
    let spec: [([f64; 2], [f64; 2], f64, f64); 10] = [
        ([0.080, 0.080], [0.040, 0.030], 0.050, 0.0),
        ([0.200, 0.075], [0.030, 0.030], 0.030, 0.3),
        ([0.320, 0.085], [0.045, 0.025], 0.070, -0.2),
        ([0.460, 0.080], [0.030, 0.040], 0.040, 0.5),
        ([0.090, 0.220], [0.035, 0.035], 0.080, 0.8),
        ([0.220, 0.210], [0.025, 0.045], 0.020, 0.0),
        ([0.350, 0.230], [0.040, 0.030], 0.060, 1.1),
        ([0.500, 0.220], [0.030, 0.030], 0.035, -0.6),
        ([0.150, 0.330], [0.045, 0.025], 0.045, 0.1),
        ([0.420, 0.335], [0.035, 0.025], 0.055, -0.3),
    ];
    spec.iter()
        .map(|&(centre, half, height, yaw)| BoxObject {
            centre,
            half,
            height,
            yaw,
        })
        .collect()
}

/// The bin of [`ten_boxes`]: 0.6 x 0.4 m, walls 0.15 m high and 1 cm thick.
pub const BIN: BinSpec = BinSpec {
    min: [0.0, 0.0],
    max: [0.6, 0.4],
    wall_height: 0.15,
    wall_thickness: 0.01,
};

/// Wall thickness of the rendered bin, m.
const WALL: f64 = BIN.wall_thickness as f64;

/// Ray / axis-aligned box (in the box's own frame) slab intersection: entry distance.
fn slab(o: [f64; 3], d: [f64; 3], lo: [f64; 3], hi: [f64; 3]) -> Option<f64> {
    let mut t0 = f64::NEG_INFINITY;
    let mut t1 = f64::INFINITY;
    for a in 0..3 {
        if d[a].abs() < 1e-15 {
            if o[a] < lo[a] || o[a] > hi[a] {
                return None;
            }
            continue;
        }
        let (mut ta, mut tb) = ((lo[a] - o[a]) / d[a], (hi[a] - o[a]) / d[a]);
        if ta > tb {
            core::mem::swap(&mut ta, &mut tb);
        }
        t0 = t0.max(ta);
        t1 = t1.min(tb);
    }
    (t0 <= t1 && t0 > 0.0).then_some(t0)
}

/// Renders `boxes` in `bin` from a camera `height` m above the bin centre looking straight
/// down, `width` x `height_px` pixels with focal length `f` pixels, depth noise uniform in
/// +-`noise` m drawn from `seed`. Pixels that see nothing (beyond the table) are invalid.
#[allow(
    clippy::too_many_arguments,
    clippy::cast_possible_truncation,
    clippy::cast_precision_loss
)]
pub fn render(
    boxes: &[BoxObject],
    bin: BinSpec,
    width: usize,
    height_px: usize,
    f: f64,
    camera_height: f64,
    noise: f64,
    seed: u64,
) -> SyntheticScan {
    let k = pinhole(width, height_px, f);
    let cxb = f64::from(bin.min[0] + bin.max[0]) / 2.0;
    let cyb = f64::from(bin.min[1] + bin.max[1]) / 2.0;
    // Camera x along bin x, camera y along bin -y, optical axis along bin -z.
    let camera_to_bin = CameraToBin {
        matrix: [
            [1.0, 0.0, 0.0, cxb],
            [0.0, -1.0, 0.0, cyb],
            [0.0, 0.0, -1.0, camera_height],
            [0.0, 0.0, 0.0, 1.0],
        ],
    };
    let rays = |u: usize, v: usize| {
        let (rx, ry) = ((u as f64 - k.cx) / f, (v as f64 - k.cy) / f);
        ([rx, ry], [rx, -ry, -1.0])
    };
    cast(boxes, bin, k, camera_to_bin, rays, noise, seed)
}

/// A camera pose and lens for [`render_view`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// Camera-to-bin transform: any pose that sees the bin.
    pub camera_to_bin: CameraToBin,
    /// Radial lens distortion the scan's pinhole intrinsics leave out: the pixel at
    /// normalised image coordinates (x, y) sees the ray (x, y) (1 + `k1` (x² + y²)), so
    /// points reproject off their pixels by about `k1` r³ f (0: a pinhole).
    pub k1: f64,
}

impl View {
    /// A camera `distance` m from the bin's floor centre looking at it, tilted `tilt` rad
    /// about the bin's x axis from straight down (camera x stays along bin x).
    #[must_use]
    pub fn tilted(bin: BinSpec, distance: f64, tilt: f64) -> Self {
        let cxb = f64::from(bin.min[0] + bin.max[0]) / 2.0;
        let cyb = f64::from(bin.min[1] + bin.max[1]) / 2.0;
        let (s, c) = tilt.sin_cos();
        // Columns: camera x, y, z (optical axis) in the bin frame; straight down rotated
        // about bin x.
        let (y, z) = ([0.0, -c, -s], [0.0, s, -c]);
        Self {
            camera_to_bin: CameraToBin {
                matrix: [
                    [1.0, y[0], z[0], cxb - distance * z[0]],
                    [0.0, y[1], z[1], cyb - distance * z[1]],
                    [0.0, y[2], z[2], -distance * z[2]],
                    [0.0, 0.0, 0.0, 1.0],
                ],
            },
            k1: 0.0,
        }
    }
}

/// Renders `boxes` in `bin` as [`render`] does, from any pose and with a lens the pinhole
/// intrinsics (focal length `f` pixels, centred principal point) do not fully describe.
#[allow(clippy::too_many_arguments, clippy::cast_precision_loss)]
pub fn render_view(
    boxes: &[BoxObject],
    bin: BinSpec,
    width: usize,
    height_px: usize,
    f: f64,
    view: &View,
    noise: f64,
    seed: u64,
) -> SyntheticScan {
    let k = pinhole(width, height_px, f);
    let m = view.camera_to_bin.matrix;
    let rays = |u: usize, v: usize| {
        let (x, y) = ((u as f64 - k.cx) / f, (v as f64 - k.cy) / f);
        let bend = 1.0 + view.k1 * (x * x + y * y);
        let (rx, ry) = (x * bend, y * bend);
        let d = [0, 1, 2].map(|r| m[r][0] * rx + m[r][1] * ry + m[r][2]);
        ([rx, ry], d)
    };
    cast(boxes, bin, k, view.camera_to_bin, rays, noise, seed)
}

#[allow(clippy::cast_possible_truncation, clippy::cast_precision_loss)]
fn pinhole(width: usize, height_px: usize, f: f64) -> Intrinsics {
    Intrinsics {
        width: width as u32,
        height: height_px as u32,
        fx: f,
        fy: f,
        cx: (width as f64 - 1.0) / 2.0,
        cy: (height_px as f64 - 1.0) / 2.0,
    }
}

/// Casts one ray a pixel: `rays(u, v)` gives the ray's camera-frame direction (x, y, 1) as
/// (x, y) and the same direction in the bin frame, from the camera's position.
#[allow(clippy::cast_possible_truncation, clippy::cast_precision_loss)]
fn cast(
    boxes: &[BoxObject],
    bin: BinSpec,
    k: Intrinsics,
    camera_to_bin: CameraToBin,
    rays: impl Fn(usize, usize) -> ([f64; 2], [f64; 3]),
    noise: f64,
    seed: u64,
) -> SyntheticScan {
    let (width, height_px) = (k.width as usize, k.height as usize);
    let (bx0, by0) = (f64::from(bin.min[0]), f64::from(bin.min[1]));
    let (bx1, by1) = (f64::from(bin.max[0]), f64::from(bin.max[1]));
    let wh = f64::from(bin.wall_height);
    let walls = [
        ([bx0 - WALL, by0 - WALL, 0.0], [bx0, by1 + WALL, wh]),
        ([bx1, by0 - WALL, 0.0], [bx1 + WALL, by1 + WALL, wh]),
        ([bx0, by0 - WALL, 0.0], [bx1, by0, wh]),
        ([bx0, by1, 0.0], [bx1, by1 + WALL, wh]),
    ];
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let m = camera_to_bin.matrix;
    let o = [m[0][3], m[1][3], m[2][3]];
    let mut points_cam = Vec::with_capacity(width * height_px);
    let mut hit = Vec::with_capacity(width * height_px);
    for v in 0..height_px {
        for u in 0..width {
            let ([rx, ry], d) = rays(u, v);
            let mut best = f64::INFINITY;
            let mut who = None;
            for (i, b) in boxes.iter().enumerate() {
                // Into the box frame: translate to its centre, rotate by -yaw.
                let (s, c) = b.yaw.sin_cos();
                let (px, py) = (o[0] - b.centre[0], o[1] - b.centre[1]);
                let ob = [c * px + s * py, -s * px + c * py, o[2]];
                let db = [c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2]];
                if let Some(t) = slab(
                    ob,
                    db,
                    [-b.half[0], -b.half[1], 0.0],
                    [b.half[0], b.half[1], b.height],
                ) {
                    if t < best {
                        best = t;
                        who = Some(i);
                    }
                }
            }
            for (lo, hi) in &walls {
                if let Some(t) = slab(o, d, *lo, *hi) {
                    if t < best {
                        best = t;
                        who = None;
                    }
                }
            }
            // Floor (and the table around the bin) at z = 0.
            let t_floor = if d[2] < 0.0 {
                -o[2] / d[2]
            } else {
                f64::INFINITY
            };
            if t_floor < best {
                best = t_floor;
                who = None;
            }
            // Ray parameter t is the camera-frame depth (d has unit camera z component).
            let r = rng.next_u64();
            let jitter = noise * ((r >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0);
            let z = best + jitter;
            points_cam.push(
                z.is_finite()
                    .then_some([(rx * z) as f32, (ry * z) as f32, z as f32]),
            );
            hit.push(who);
        }
    }
    SyntheticScan {
        cloud: Cloud {
            width,
            height: height_px,
            points_cam,
            normals_cam: None,
            confidence: None,
            intrinsics: Some(k),
        },
        camera_to_bin,
        bin,
        boxes: boxes.to_vec(),
        hit,
    }
}

/// A PhoXi M-like frame of [`ten_boxes`] from 1.0 m: `scale` 1 is 1032 x 772 (f = 1122 px),
/// 2 is 2064 x 1544 (f = 2244 px); 0.2 mm depth noise.
pub fn phoxi_like(scale: usize, seed: u64) -> SyntheticScan {
    let s = scale.max(1);
    render(
        &ten_boxes(),
        BIN,
        1032 * s,
        772 * s,
        1122.0 * s as f64,
        1.0,
        0.0002,
        seed,
    )
}
