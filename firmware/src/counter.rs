//! The instruction counter: SysTick under QEMU's `-icount shift=0`, one tick per
//! [`INSN_PER_TICK`] instructions, wraps counted by the exception handler.

use core::sync::atomic::{AtomicU32, Ordering};

use cortex_m::peripheral::SYST;
use cortex_m_rt::exception;

/// Instructions per SysTick tick: 1 GHz virtual instruction clock over the 25 MHz SYSCLK.
pub(crate) const INSN_PER_TICK: u64 = 40;
/// SysTick reload: the full 24-bit range; wraps are counted by the exception handler.
pub(crate) const RELOAD: u32 = 0x00FF_FFFF;
/// Iterations of the calibration loop.
pub(crate) const CALIBRATION_LOOPS: u32 = 100_000;

pub(crate) static WRAPS: AtomicU32 = AtomicU32::new(0);

#[exception]
fn SysTick() {
    WRAPS.fetch_add(1, Ordering::Relaxed);
}

/// Ticks since the counter started (25 MHz).
pub(crate) fn ticks() -> u64 {
    loop {
        let before = WRAPS.load(Ordering::Relaxed);
        let current = SYST::get_current();
        let after = WRAPS.load(Ordering::Relaxed);
        // A wrap between the two loads: read again.
        if before == after {
            return u64::from(before) * (u64::from(RELOAD) + 1) + u64::from(RELOAD - current);
        }
    }
}
