//! The core planner over raw bytes decoded into scenes: NaN, infinities, huge and tiny values
//! included (raw IEEE bits), as well as in-bin quantised points that reach planning.
//!
//! Invariants: nothing panics; every returned push is finite, at one height, with its start
//! and end inside the bin, its line through the target's centroid; and the policy the seed
//! names (`seed % 5` in `Policy::ALL` order) gives the same bits when planned twice.
//!
//! Input layout (little-endian; missing bytes read as zero):
//! `flags u8` (bit 0 raw bin and pusher floats, bit 1 raw point floats, bit 2 u16 point
//! counts, bit 3 perturbed config), `seed u64`, bin and pusher, [config], then clusters until
//! the bytes end: `count`, then `count` points.
#![no_main]

use budge::{Bin, Config, Planner, Policy, Pusher};
use libfuzzer_sys::fuzz_target;

/// The host's capacities, the scenes every host entry point builds: `budge_host::capacity`'s
/// own source file, compiled here as a module (it names `budge` alone), so this target
/// depends on `budge` alone and cannot drift from the host.
#[path = "../../../std-host/src/capacity.rs"]
mod capacity;
use capacity::{HostScene, MAX_CLUSTERS};

struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut out = [0u8; N];
        let n = N.min(self.0.len());
        out[..n].copy_from_slice(&self.0[..n]);
        self.0 = &self.0[n..];
        out
    }
    fn u8(&mut self) -> u8 {
        self.take::<1>()[0]
    }
    fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.take())
    }
    fn u64(&mut self) -> u64 {
        u64::from_le_bytes(self.take())
    }
    fn raw(&mut self) -> f32 {
        f32::from_le_bytes(self.take())
    }
    /// `lo + (hi - lo) * q`, q a 16-bit fraction.
    fn unit(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * f32::from(self.u16()) / 65535.0
    }
    fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes(data);
    let flags = b.u8();
    let seed = b.u64();
    let (bin, pusher) = if flags & 1 != 0 {
        let bin = Bin {
            min: [b.raw(), b.raw()],
            max: [b.raw(), b.raw()],
            wall_height: b.raw(),
        };
        let pusher = Pusher {
            width: b.raw(),
            thickness: b.raw(),
            height: b.raw(),
        };
        (bin, pusher)
    } else {
        let min = [b.unit(-2.0, 2.0), b.unit(-2.0, 2.0)];
        let size = [b.unit(0.0, 1.0), b.unit(0.0, 1.0)];
        let bin = Bin {
            min,
            max: [min[0] + size[0], min[1] + size[1]],
            wall_height: b.unit(0.0, 0.4),
        };
        let pusher = match b.u8() % 4 {
            0 => Pusher {
                width: b.unit(0.0, 0.1),
                thickness: b.unit(0.0, 0.1),
                height: b.unit(0.0, 0.1),
            },
            _ => Pusher::default(),
        };
        (bin, pusher)
    };
    let mut config = Config::default();
    if flags & 8 != 0 {
        config.push_length = b.raw();
        config.standoff = b.raw();
        config.free_space_grid = b.u16();
        config.free_space_lambda = b.raw();
        config.clearance_directions = b.u16();
        config.search_directions = b.u16();
    }
    let Ok(planner) = Planner::new(config) else {
        return;
    };
    let Ok(mut scene) = HostScene::new(bin, pusher) else {
        return;
    };
    let mut points = Vec::new();
    for _ in 0..MAX_CLUSTERS + 2 {
        if b.is_empty() {
            break;
        }
        let count = if flags & 4 != 0 {
            usize::from(b.u16() % 1100)
        } else {
            usize::from(b.u8())
        };
        points.clear();
        for _ in 0..count {
            points.push(if flags & 2 != 0 {
                [b.raw(), b.raw(), b.raw()]
            } else {
                [
                    b.unit(bin.min[0] - 0.01, bin.max[0] + 0.01),
                    b.unit(bin.min[1] - 0.01, bin.max[1] + 0.01),
                    b.unit(-0.01, bin.wall_height + 0.6),
                ]
            });
        }
        let _ = scene.add_cluster(&points);
    }
    // Determinism: one policy per input, named by the seed, is planned a second time (every
    // policy's turn comes over a run; planning each twice doubled the cost of an execution).
    let again_policy = Policy::ALL[(seed % Policy::ALL.len() as u64) as usize];
    for policy in Policy::ALL {
        let first = planner.plan(&scene, policy, seed);
        if policy == again_policy {
            let again = planner.plan(&scene, policy, seed);
            assert_eq!(first, again, "{policy:?} is not deterministic");
        }
        let Ok(a) = first else { continue };
        assert_eq!(a.policy, policy);
        let target = scene
            .footprints()
            .get(a.target)
            .expect("target is a scene cluster");
        assert!(
            a.start.iter().chain(&a.end).all(|v| v.is_finite()),
            "{policy:?}: non-finite push {a:?}"
        );
        assert_eq!(
            a.start[2].to_bits(),
            a.end[2].to_bits(),
            "{policy:?}: push not level"
        );
        assert!(a.start[2] >= 0.0, "{policy:?}: push below the floor {a:?}");
        for p in [a.start, a.end] {
            assert!(
                bin.contains_xy(p[0], p[1], 1e-5),
                "{policy:?}: push point {p:?} outside the bin {bin:?}"
            );
        }
        // §V: the push line passes through the target's centre-of-mass estimate.
        let (dx, dy) = (a.end[0] - a.start[0], a.end[1] - a.start[1]);
        let len = (dx * dx + dy * dy).sqrt();
        if len > 1e-6 {
            let (cx, cy) = (
                target.centroid[0] - a.start[0],
                target.centroid[1] - a.start[1],
            );
            let off = (dx * cy - dy * cx).abs() / len;
            assert!(
                off <= 1e-3,
                "{policy:?}: line misses the centroid by {off} m: {a:?}"
            );
        }
    }
});
