//! What every scene kind is built of: sampled objects (a box or cylinder as a depth camera
//! sees it), bins, pushers, and the fixed-size cluster buffer they are written into.

use budge::{Bin, Pusher};

use super::Gen;
use crate::format::Writer;
use crate::{Kind, MAX_CLUSTERS, MAX_POINTS, P};

/// Clusters under construction, in fixed arrays (the generator allocates nothing either).
pub(super) struct Heap {
    pub(super) points: [[[f32; 3]; MAX_POINTS]; MAX_CLUSTERS],
    pub(super) lens: [usize; MAX_CLUSTERS],
    pub(super) count: usize,
}

impl Heap {
    pub(super) fn new() -> Self {
        Self {
            points: [[[0.0; 3]; MAX_POINTS]; MAX_CLUSTERS],
            lens: [0; MAX_CLUSTERS],
            count: 0,
        }
    }

    /// Opens a new cluster; false when [`MAX_CLUSTERS`] are open.
    pub(super) fn open(&mut self) -> bool {
        if self.count < MAX_CLUSTERS {
            self.count += 1;
            true
        } else {
            false
        }
    }

    /// Appends to the open cluster (silently full at [`MAX_POINTS`]).
    pub(super) fn point(&mut self, p: [f32; 3]) {
        if let Some(c) = self.count.checked_sub(1) {
            if self.lens[c] < MAX_POINTS {
                self.points[c][self.lens[c]] = p;
                self.lens[c] += 1;
            }
        }
    }

    pub(super) fn write<F: FnMut(&[u8])>(
        &self,
        w: &mut Writer<F>,
        kind: Kind,
        seed: u64,
        bin: &Bin,
        pusher: &Pusher,
    ) {
        let slices: [&[[f32; 3]]; MAX_CLUSTERS] =
            core::array::from_fn(|i| &self.points[i][..self.lens[i]]);
        w.scene(kind, seed, bin, pusher, &slices[..self.count]);
    }
}

/// A box or cylinder standing on `z0` (bin frame, metres).
#[derive(Clone, Copy)]
pub(super) struct Object {
    pub(super) centre: [f32; 2],
    /// Half extents of a box, or `[r, r]` of a cylinder (m).
    pub(super) half: [f32; 2],
    pub(super) yaw: f32,
    pub(super) z0: f32,
    pub(super) height: f32,
    pub(super) cylinder: bool,
    /// Top-face grid resolution (2..=6).
    pub(super) grid: u32,
}

impl Object {
    /// Distance from the centre to the farthest floor point, noise included (m).
    pub(super) fn reach(&self) -> f32 {
        let r = if self.cylinder {
            self.half[0]
        } else {
            libm::sqrtf(self.half[0] * self.half[0] + self.half[1] * self.half[1])
        };
        r + NOISE
    }

    pub(super) fn emit(&self, g: &mut Gen, heap: &mut Heap) {
        if !heap.open() {
            return;
        }
        let (s, c) = (libm::sinf(self.yaw), libm::cosf(self.yaw));
        let mut put = |g: &mut Gen, u: f32, v: f32, z: f32| {
            let x = self.centre[0] + c * u - s * v + g.range(-NOISE, NOISE);
            let y = self.centre[1] + s * u + c * v + g.range(-NOISE, NOISE);
            heap.point([x, y, z + g.range(-NOISE, NOISE)]);
        };
        let top = self.z0 + self.height;
        let [a, b] = self.half;
        let n = self.grid;
        if self.cylinder {
            // Top disc: centre plus rings; sides: two rings.
            put(g, 0.0, 0.0, top);
            let ring = 4 * n;
            for k in 0..ring {
                let t = 2.0 * core::f32::consts::PI * k as f32 / ring as f32;
                let (st, ct) = (libm::sinf(t), libm::cosf(t));
                put(g, 0.5 * a * ct, 0.5 * a * st, top);
                put(g, a * ct, a * st, top);
                put(g, a * ct, a * st, self.z0 + 0.4 * self.height);
            }
        } else {
            for i in 0..n {
                for j in 0..n {
                    let u = -a + 2.0 * a * i as f32 / (n - 1) as f32;
                    let v = -b + 2.0 * b * j as f32 / (n - 1) as f32;
                    put(g, u, v, top);
                }
            }
            for level in [0.3f32, 0.7] {
                let z = self.z0 + level * self.height;
                for (u, v) in [
                    (-a, -b),
                    (0.0, -b),
                    (a, -b),
                    (a, 0.0),
                    (a, b),
                    (0.0, b),
                    (-a, b),
                    (-a, 0.0),
                ] {
                    put(g, u, v, z);
                }
            }
        }
    }
}

/// Sensor noise on every coordinate (m).
pub(super) const NOISE: f32 = 0.001;

pub(super) fn random_object(g: &mut Gen, lo: f32, hi: f32) -> Object {
    let cylinder = g.chance(0.25);
    let a = g.range(lo, hi);
    Object {
        centre: [0.0, 0.0],
        half: if cylinder {
            [a, a]
        } else {
            [a, g.range(lo, hi)]
        },
        yaw: g.range(0.0, core::f32::consts::PI),
        z0: 0.0,
        height: g.range(0.01, 0.08),
        cylinder,
        grid: g.int(2, 6),
    }
}

/// Places `o` uniformly where its whole footprint is inside the bin.
pub(super) fn place_inside(g: &mut Gen, o: &mut Object, bin: &Bin) {
    let r = o.reach();
    let span = |lo: f32, hi: f32, g: &mut Gen| {
        if hi - lo > 2.0 * r {
            g.range(lo + r, hi - r)
        } else {
            0.5 * (lo + hi)
        }
    };
    o.centre = [
        span(bin.min[0], bin.max[0], g),
        span(bin.min[1], bin.max[1], g),
    ];
}

pub(super) fn random_bin(g: &mut Gen, i: u32) -> Bin {
    let sx = g.range(0.30, 0.60);
    let sy = g.range(0.25, 0.45);
    let min = match i % 3 {
        0 => [0.0, 0.0],
        1 => [-0.5 * sx, -0.5 * sy],
        _ => [g.range(-2.0, 2.0), g.range(-2.0, 2.0)],
    };
    Bin {
        min,
        max: [min[0] + sx, min[1] + sy],
        wall_height: g.range(0.10, 0.25),
    }
}

pub(super) fn random_pusher(g: &mut Gen) -> Pusher {
    if g.chance(0.5) {
        Pusher::default()
    } else {
        Pusher {
            width: g.range(0.010, 0.030),
            thickness: g.range(0.008, 0.020),
            height: g.range(0.030, 0.060),
        }
    }
}

/// A box of exactly [`P`] points as a depth camera sees it densely: a 16 x 16 top grid.
pub(super) fn dense_box(
    g: &mut Gen,
    heap: &mut Heap,
    centre: [f32; 2],
    half: [f32; 2],
    yaw: f32,
    top: f32,
) {
    const SIDE: usize = 16;
    const { assert!(SIDE * SIDE == P) };
    if !heap.open() {
        return;
    }
    let (s, c) = (libm::sinf(yaw), libm::cosf(yaw));
    for i in 0..SIDE {
        for j in 0..SIDE {
            let u = -half[0] + 2.0 * half[0] * i as f32 / (SIDE - 1) as f32;
            let v = -half[1] + 2.0 * half[1] * j as f32 / (SIDE - 1) as f32;
            heap.point([
                centre[0] + c * u - s * v + g.range(-NOISE, NOISE),
                centre[1] + s * u + c * v + g.range(-NOISE, NOISE),
                top + g.range(-NOISE, NOISE),
            ]);
        }
    }
}

/// A disc of exactly [`P`] points: 8 rings of 32, the outer one on the rim, so the hull of
/// the floor projection has more than `HULL_CAPACITY` vertices and hits the cap.
pub(super) fn dense_disc(g: &mut Gen, heap: &mut Heap, centre: [f32; 2], r: f32, top: f32) {
    const RINGS: usize = 8;
    const PER_RING: usize = 32;
    const { assert!(RINGS * PER_RING == P) };
    if !heap.open() {
        return;
    }
    for ring in 0..RINGS {
        let radius = r * (ring + 1) as f32 / RINGS as f32;
        for k in 0..PER_RING {
            // Rings rotated against each other: the points do not line up radially.
            let t = 2.0 * core::f32::consts::PI * (k as f32 + 0.37 * ring as f32) / PER_RING as f32;
            heap.point([
                centre[0] + radius * libm::cosf(t) + g.range(-NOISE, NOISE),
                centre[1] + radius * libm::sinf(t) + g.range(-NOISE, NOISE),
                top + g.range(-NOISE, NOISE),
            ]);
        }
    }
}
