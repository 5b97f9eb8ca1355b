//! The deterministic generator of the committed corpus (`firmware/corpus/scenes.bin`).
//!
//! Scenes are boxes and cylinders sampled as a depth camera sees them (top face grid plus two
//! rings down the sides, 1 mm noise), in bins of assorted sizes and origins. The generator
//! uses only integer PCG draws and `+ - * /` plus `libm` on f32, so it writes the same bytes
//! on every host; a test in `tests/` checks the committed file against it.
//!
//! Layout: the plan, the seeding and the scene loop here; the sampling of objects, bins and
//! pushers and the cluster buffer (`sample.rs`); one function per scene kind (`kinds.rs`).

mod kinds;
mod sample;

use rand_core::{RngCore, SeedableRng};
use rand_pcg::Pcg32;

use crate::format::Writer;
use crate::{Kind, MAX_CLUSTERS};
use kinds::{cluttered, degenerate, edge_of_bin, full_capacity, invalid, packed, sparse};
use sample::{random_bin, random_pusher, Heap};

/// Scenes per kind, in file order: cluttered, sparse, edge of bin, packed, degenerate,
/// invalid, full capacity (appended last, so the earlier scenes keep their indices and seeds).
pub const PLAN: [(Kind, u32); 7] = [
    (Kind::Cluttered, 80),
    (Kind::Sparse, 40),
    (Kind::EdgeOfBin, 40),
    (Kind::Packed, 20),
    (Kind::Degenerate, 40),
    (Kind::Invalid, 20),
    (Kind::FullCapacity, 12),
];

/// Total scenes the generator writes.
pub const SCENES: u32 = {
    let mut n = 0;
    let mut i = 0;
    while i < PLAN.len() {
        n += PLAN[i].1;
        i += 1;
    }
    n
};

struct Gen(Pcg32);

impl Gen {
    /// Uniform in [0, 1) with 24 random bits: exact in f32.
    fn unit(&mut self) -> f32 {
        (self.0.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }

    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform integer in `lo..=hi`.
    fn int(&mut self, lo: u32, hi: u32) -> u32 {
        lo + self.0.next_u32() % (hi - lo + 1)
    }

    fn chance(&mut self, p: f32) -> bool {
        self.unit() < p
    }
}

/// Writes the whole corpus, format version 1, through `out` (called once per field).
pub fn generate(out: impl FnMut(&[u8])) {
    let mut w = Writer::new(out, SCENES);
    // About 55 KB of point arrays: boxed on the host by the caller's stack, never on firmware.
    let mut heap = Heap::new();
    let mut index = 0u32;
    for (kind, count) in PLAN {
        for variant in 0..count {
            let mut g = Gen(Pcg32::seed_from_u64(0x0B0D_6E00 + u64::from(index)));
            heap.count = 0;
            heap.lens = [0; MAX_CLUSTERS];
            let mut bin = random_bin(&mut g, index);
            let mut pusher = random_pusher(&mut g);
            match kind {
                Kind::Cluttered => cluttered(&mut g, &mut heap, &bin),
                Kind::Sparse => sparse(&mut g, &mut heap, &bin),
                Kind::EdgeOfBin => {
                    if variant % 4 == 3 {
                        // A corridor barely wider than the pusher.
                        bin.max[1] =
                            bin.min[1] + pusher.width.max(pusher.thickness) * g.range(1.5, 4.0);
                    }
                    edge_of_bin(&mut g, &mut heap, &bin)
                }
                Kind::Packed => packed(&mut g, &mut heap, &bin),
                Kind::Degenerate => degenerate(&mut g, &mut heap, &mut bin, variant % 10),
                Kind::Invalid => invalid(&mut g, &mut heap, &mut bin, &mut pusher, variant % 10),
                Kind::FullCapacity => full_capacity(&mut g, &mut heap, &bin, variant),
            }
            let seed = u64::from(g.0.next_u32()) << 32 | u64::from(g.0.next_u32());
            heap.write(&mut w, kind, seed, &bin, &pusher);
            index += 1;
        }
    }
}
