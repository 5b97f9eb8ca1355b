//! §V-A, the quasi-random baseline.
//!
//! 1. Choose an object at random.
//! 2. Choose a direction at random.
//! 3. Push a fixed length through its centroid in that direction, clipped to the bin.
//!
//! As in the paper the baseline does not look for a clear first contact; it only redraws (at
//! most `quasi_random_attempts` times) when the push cannot be executed at all: the gripper
//! would be lowered onto an object or a wall, or the clipped push would not move the target.

use rand_core::{RngCore, SeedableRng};
use rand_pcg::Pcg32;

use super::{Best, Context, PlanError, Policy, PushAction};
use crate::clearance::Strictness;
use crate::geometry::direction;

/// Work: at most `quasi_random_attempts` candidates and clearance checks.
pub(super) fn plan<const K: usize, const P: usize>(
    ctx: &Context<'_, K, P>,
    seed: u64,
) -> Result<PushAction, PlanError> {
    // PCG32 (rand_pcg): a small generator whose output stream is documented as stable,
    // so a seed names the same baseline push on every target and version.
    let mut rng = Pcg32::seed_from_u64(seed);
    let n = ctx.scene.len() as u64;
    let mut best = Best::new(Policy::QuasiRandom);
    for draw in 1..=ctx.config.quasi_random_attempts {
        // Multiply-shift maps 32 random bits onto 0..n (bias below n / 2^32).
        let target = ((u64::from(rng.next_u32()) * n) >> 32) as usize;
        let angle = unit_interval(rng.next_u32()) * core::f32::consts::TAU;
        let candidate = ctx.candidate(target, direction(angle), ctx.config.push_length);
        if best.offer(ctx, candidate, f32::from(draw), Strictness::Executable) {
            break;
        }
    }
    best.finish()
}

/// The top 24 bits as a float in [0, 1), exactly representable.
fn unit_interval(bits: u32) -> f32 {
    (bits >> 8) as f32 * (1.0 / 16_777_216.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_interval_is_the_top_24_bits_over_two_to_the_24() {
        assert_eq!(unit_interval(0), 0.0);
        assert_eq!(unit_interval(0xff), 0.0);
        assert_eq!(unit_interval(0x100), 1.0 / 16_777_216.0);
        assert_eq!(unit_interval(0x8000_0000), 0.5);
        assert_eq!(unit_interval(0xc000_00ff), 0.75);
        assert_eq!(unit_interval(u32::MAX), 1.0 - 1.0 / 16_777_216.0);
    }
}
