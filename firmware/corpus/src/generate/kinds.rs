//! One generator per scene kind: the clutter, spacing, wall contact, packing, degeneracies,
//! capacity limits and invalid inputs the corpus covers.

use budge::{Bin, Pusher};
use rand_core::SeedableRng;
use rand_pcg::Pcg32;

use super::sample::{dense_box, dense_disc, place_inside, random_object, Heap, Object, NOISE};
use super::Gen;
use crate::{K, MAX_CLUSTERS, MAX_POINTS, P};

pub(super) fn cluttered(g: &mut Gen, heap: &mut Heap, bin: &Bin) {
    let n = g.int(6, 14);
    for _ in 0..n {
        let mut o = random_object(g, 0.015, 0.06);
        place_inside(g, &mut o, bin);
        if g.chance(0.2) {
            // Resting on another object: a heap.
            o.z0 = g.range(0.01, 0.05);
        }
        o.emit(g, heap);
    }
}

pub(super) fn sparse(g: &mut Gen, heap: &mut Heap, bin: &Bin) {
    // One object per cell of a 3 x 2 grid, so objects stand apart.
    let n = g.int(2, 5);
    let [sx, sy] = bin.size();
    let mut cells = [0u32, 1, 2, 3, 4, 5];
    for k in 0..n as usize {
        let pick = k + g.int(0, (5 - k) as u32) as usize;
        cells.swap(k, pick);
        let (cx, cy) = (cells[k] % 3, cells[k] / 3);
        let cell = Bin {
            min: [
                bin.min[0] + sx * cx as f32 / 3.0,
                bin.min[1] + sy * cy as f32 / 2.0,
            ],
            max: [
                bin.min[0] + sx * (cx + 1) as f32 / 3.0,
                bin.min[1] + sy * (cy + 1) as f32 / 2.0,
            ],
            wall_height: bin.wall_height,
        };
        let mut o = random_object(g, 0.01, 0.035);
        place_inside(g, &mut o, &cell);
        o.emit(g, heap);
    }
}

pub(super) fn edge_of_bin(g: &mut Gen, heap: &mut Heap, bin: &Bin) {
    let n = g.int(1, 6);
    for _ in 0..n {
        let mut o = random_object(g, 0.015, 0.05);
        place_inside(g, &mut o, bin);
        let r = o.reach();
        // Up to 4 mm past the wall: inside the core's 5 mm tolerance for sensor noise.
        let inset = r - g.range(0.0, 0.004);
        let side = g.int(0, 7);
        if matches!(side, 0 | 4 | 5) {
            o.centre[0] = bin.min[0] + inset;
        }
        if matches!(side, 1 | 6 | 7) {
            o.centre[0] = bin.max[0] - inset;
        }
        if matches!(side, 2 | 4 | 6) {
            o.centre[1] = bin.min[1] + inset;
        }
        if matches!(side, 3 | 5 | 7) {
            o.centre[1] = bin.max[1] - inset;
        }
        o.emit(g, heap);
    }
}

pub(super) fn packed(g: &mut Gen, heap: &mut Heap, bin: &Bin) {
    let (cols, rows) = (g.int(2, 4), g.int(2, 4));
    let half = g.range(0.02, 0.035);
    let gap = g.range(0.0, 0.002);
    let pitch = 2.0 * half + 2.0 * NOISE + gap;
    let x0 = bin.min[0] + g.range(0.0, 0.05) + half + NOISE;
    let y0 = bin.min[1] + g.range(0.0, 0.05) + half + NOISE;
    for i in 0..cols {
        for j in 0..rows {
            let o = Object {
                centre: [x0 + pitch * i as f32, y0 + pitch * j as f32],
                half: [half, half],
                yaw: 0.0,
                z0: 0.0,
                height: g.range(0.02, 0.06),
                cylinder: false,
                grid: 3,
            };
            o.emit(g, heap);
        }
    }
}

pub(super) fn degenerate(g: &mut Gen, heap: &mut Heap, bin: &mut Bin, variant: u32) {
    let some = |g: &mut Gen, heap: &mut Heap, bin: &Bin, lo: f32, hi: f32| {
        let mut o = random_object(g, lo, hi);
        place_inside(g, &mut o, bin);
        o.emit(g, heap);
        o
    };
    match variant {
        0 => {}
        1 => {
            some(g, heap, bin, 0.02, 0.05);
        }
        2 => {
            // Two clusters with the same bits.
            let mut o = random_object(g, 0.02, 0.05);
            place_inside(g, &mut o, bin);
            o.emit(&mut Gen(Pcg32::seed_from_u64(7)), heap);
            o.emit(&mut Gen(Pcg32::seed_from_u64(7)), heap);
        }
        3 => {
            // A cluster on one line: its hull is a segment.
            heap.open();
            let [cx, cy] = [
                0.5 * (bin.min[0] + bin.max[0]),
                0.5 * (bin.min[1] + bin.max[1]),
            ];
            for k in 0..20 {
                heap.point([cx - 0.05 + 0.005 * k as f32, cy + 0.02, 0.03]);
            }
            some(g, heap, bin, 0.02, 0.04);
        }
        4 => {
            for _ in 0..g.int(2, 5) {
                heap.open();
                let x = g.range(bin.min[0] + 0.02, bin.max[0] - 0.02);
                let y = g.range(bin.min[1] + 0.02, bin.max[1] - 0.02);
                heap.point([x, y, 0.01]);
                heap.point([x + 0.01, y + 0.003, 0.02]);
            }
        }
        5 => {
            // All points over one floor location, then a cluster of exact duplicates.
            heap.open();
            let x = g.range(bin.min[0] + 0.05, bin.max[0] - 0.05);
            let y = g.range(bin.min[1] + 0.05, bin.max[1] - 0.05);
            for k in 0..10 {
                heap.point([x, y, 0.005 * k as f32]);
            }
            heap.open();
            for _ in 0..8 {
                heap.point([x + 0.04, y, 0.02]);
            }
            heap.point([x + 0.06, y + 0.01, 0.02]);
            some(g, heap, bin, 0.02, 0.04);
        }
        6 => {
            for _ in 0..g.int(3, 8) {
                let mut o = random_object(g, 0.0005, 0.002);
                o.height = 0.002;
                place_inside(g, &mut o, bin);
                o.emit(g, heap);
            }
        }
        7 => {
            // One object nearly filling the bin.
            let [sx, sy] = bin.size();
            let o = Object {
                centre: [
                    0.5 * (bin.min[0] + bin.max[0]),
                    0.5 * (bin.min[1] + bin.max[1]),
                ],
                half: [0.5 * sx - 0.004, 0.5 * sy - 0.004],
                yaw: 0.0,
                z0: 0.0,
                height: 0.05,
                cylinder: false,
                grid: 6,
            };
            o.emit(g, heap);
            some(g, heap, bin, 0.01, 0.02);
        }
        8 => {
            for _ in 0..g.int(2, 5) {
                let mut o = random_object(g, 0.02, 0.04);
                o.height = bin.wall_height + g.range(0.0, 0.4);
                place_inside(g, &mut o, bin);
                o.emit(g, heap);
            }
        }
        _ => {
            // Full capacity: K clusters, the first with exactly P points.
            heap.open();
            let [sx, sy] = bin.size();
            for k in 0..P {
                let t = k as f32 / P as f32;
                let x = bin.min[0] + 0.02 + 0.06 * libm::cosf(40.0 * t) * t;
                let y = bin.min[1] + 0.5 * sy + 0.06 * libm::sinf(40.0 * t) * t;
                heap.point([x + 0.06, y, 0.02 + 0.01 * t]);
            }
            let _ = sx;
            while heap.count < K {
                some(g, heap, bin, 0.01, 0.025);
            }
        }
    }
}
pub(super) fn full_capacity(g: &mut Gen, heap: &mut Heap, bin: &Bin, variant: u32) {
    let mid = [
        0.5 * (bin.min[0] + bin.max[0]),
        0.5 * (bin.min[1] + bin.max[1]),
    ];
    match variant {
        0 => {
            // K identical boxes at one spot, stacked: every pair at gap 0.
            for k in 0..K {
                let mut same = Gen(Pcg32::seed_from_u64(11));
                dense_box(
                    &mut same,
                    heap,
                    mid,
                    [0.03, 0.02],
                    0.4,
                    0.02 + 0.004 * k as f32,
                );
            }
        }
        1 => {
            // K discs stacked at one spot, each hull at the vertex cap.
            for k in 0..K {
                dense_disc(g, heap, mid, 0.035, 0.02 + 0.004 * k as f32);
            }
        }
        2 => {
            // A packed 4 x 4 grid of touching boxes.
            let half = 0.025;
            let pitch = 2.0 * half + 2.0 * NOISE;
            for k in 0..K {
                let (i, j) = ((k % 4) as f32 - 1.5, (k / 4) as f32 - 1.5);
                let c = [mid[0] + pitch * i, mid[1] + pitch * j];
                let top = g.range(0.03, 0.07);
                dense_box(g, heap, c, [half, half], 0.0, top);
            }
        }
        3 => {
            // One cluster of everything: a 4 x 4 grid with 2.5 cm gaps (under the 5 cm link
            // gap, wide enough for the pusher), discs and boxes alternating.
            let r = 0.018;
            let pitch = 2.0 * r + 0.025;
            for k in 0..K {
                let (i, j) = ((k % 4) as f32 - 1.5, (k / 4) as f32 - 1.5);
                let c = [mid[0] + pitch * i, mid[1] + pitch * j];
                let top = g.range(0.03, 0.07);
                if k % 2 == 0 {
                    dense_disc(g, heap, c, r, top);
                } else {
                    let yaw = g.range(0.0, 1.5);
                    dense_box(g, heap, c, [r, r], yaw, top);
                }
            }
        }
        4 => {
            // A target walled in by a ring of K - 1 boxes, with one opening: every push
            // direction but the last ones is blocked.
            dense_disc(g, heap, mid, 0.025, 0.05);
            let ring = 0.075;
            for k in 0..K - 1 {
                // K slots around the ring; slot K - 1 (just below angle 0) stays open.
                let t = 2.0 * core::f32::consts::PI * k as f32 / K as f32;
                let c = [mid[0] + ring * libm::cosf(t), mid[1] + ring * libm::sinf(t)];
                dense_box(g, heap, c, [0.012, 0.012], t, 0.06);
            }
        }
        _ => {
            // A random full heap: K objects of exactly P points anywhere in the bin.
            for _ in 0..K {
                let mut o = random_object(g, 0.015, 0.05);
                place_inside(g, &mut o, bin);
                let top = o.z0 + o.height;
                if o.cylinder {
                    dense_disc(g, heap, o.centre, o.half[0], top);
                } else {
                    dense_box(g, heap, o.centre, o.half, o.yaw, top);
                }
            }
        }
    }
}

pub(super) fn invalid(
    g: &mut Gen,
    heap: &mut Heap,
    bin: &mut Bin,
    pusher: &mut Pusher,
    variant: u32,
) {
    let some = |g: &mut Gen, heap: &mut Heap, bin: &Bin| {
        let mut o = random_object(g, 0.015, 0.04);
        place_inside(g, &mut o, bin);
        o.emit(g, heap);
    };
    some(g, heap, bin);
    let bad_point = |heap: &mut Heap, p: [f32; 3]| {
        if let Some(c) = heap.count.checked_sub(1) {
            let at = heap.lens[c] / 2;
            heap.points[c][at] = p;
        }
    };
    match variant {
        0 => {
            some(g, heap, bin);
            bad_point(heap, [0.1, f32::NAN, 0.02]);
            some(g, heap, bin);
        }
        1 => {
            some(g, heap, bin);
            bad_point(heap, [f32::INFINITY, 0.1, 0.02]);
            some(g, heap, bin);
            bad_point(heap, [0.1, 0.1, f32::NEG_INFINITY]);
        }
        2 => {
            some(g, heap, bin);
            bad_point(heap, [1.0e30, -1.0e30, 3.0e38]);
            some(g, heap, bin);
        }
        3 => {
            heap.open();
            for k in 0..MAX_POINTS {
                let t = k as f32 / MAX_POINTS as f32;
                heap.point([
                    bin.min[0] + 0.05 + 0.1 * t,
                    bin.min[1] + 0.05 + 0.05 * (t * 7.0 - libm::floorf(t * 7.0)),
                    0.02,
                ]);
            }
            some(g, heap, bin);
        }
        4 => {
            while heap.count < MAX_CLUSTERS {
                let mut o = random_object(g, 0.008, 0.015);
                place_inside(g, &mut o, bin);
                o.emit(g, heap);
            }
        }
        5 => bin.max = bin.min,
        6 => {
            if g.chance(0.5) {
                core::mem::swap(&mut bin.min, &mut bin.max);
            } else {
                bin.wall_height = f32::NAN;
            }
        }
        7 => {
            if g.chance(0.5) {
                pusher.width = bin.size()[1] + 0.01;
            } else {
                pusher.thickness = 0.0;
            }
        }
        8 => {
            heap.open();
            heap.open();
            heap.point([
                0.5 * (bin.min[0] + bin.max[0]),
                0.5 * (bin.min[1] + bin.max[1]),
                0.01,
            ]);
            some(g, heap, bin);
        }
        _ => {
            some(g, heap, bin);
            bad_point(heap, [bin.max[0] + 0.1, bin.min[1] + 0.1, 0.02]);
            some(g, heap, bin);
            bad_point(heap, [bin.min[0] + 0.1, bin.min[1] + 0.1, -0.02]);
        }
    }
}
