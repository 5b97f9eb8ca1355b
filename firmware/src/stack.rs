//! Stack measurement by painting: the whole free stack once, and a window below the call
//! site before each measured call.

/// Fill pattern of the painted stack.
pub(crate) const PAINT: u32 = 0xDEAD_BEEF;
/// Stack repainted below the call site before each measured call (bytes): four times the
/// 4 KiB per call the core promises, so a call that outgrows the promise still shows.
pub(crate) const CALL_WINDOW: u32 = 16 * 1024;

/// Addresses of the stack region from cortex-m-rt's linker script: `_stack_end` (lowest,
/// end of static data) and `_stack_start` (initial stack pointer).
pub(crate) fn stack_bounds() -> (u32, u32) {
    extern "C" {
        static _stack_end: u32;
        static _stack_start: u32;
    }
    let lo = core::ptr::addr_of!(_stack_end) as u32;
    let hi = core::ptr::addr_of!(_stack_start) as u32;
    (lo, hi)
}

/// Paints the free stack below the current stack pointer (minus a 256-byte guard for this
/// function's own frame) with [`PAINT`]; returns the painted range.
#[allow(unsafe_code)]
#[inline(never)]
pub(crate) fn paint_stack() -> (u32, u32) {
    let (lo, _) = stack_bounds();
    let top = (cortex_m::register::msp::read() - 256) & !3;
    let mut a = lo;
    while a < top {
        // SAFETY: [lo, top) is RAM between the end of static data and the live stack, which
        // nothing else uses; word aligned (cortex-m-rt asserts `_stack_end % 4 == 0`).
        unsafe { core::ptr::write_volatile(a as *mut u32, PAINT) };
        a += 4;
    }
    (lo, top)
}

/// Paints [`CALL_WINDOW`] bytes below `sp` with [`PAINT`]. Runs in `begin`, whose frame
/// (and this one's) lies below `sp`, so those frames are repainted too.
#[allow(unsafe_code)]
#[inline(never)]
pub(crate) fn paint_window(sp: u32) {
    let (lo, _) = stack_bounds();
    let here = cortex_m::register::msp::read();
    let mut a = (sp - CALL_WINDOW).max(lo) & !3;
    // Up to 64 bytes below this function's stack pointer: its own frame stays intact.
    while a < here - 64 {
        // SAFETY: free stack below the live frames, word aligned, within [lo, sp).
        unsafe { core::ptr::write_volatile(a as *mut u32, PAINT) };
        a += 4;
    }
}

/// Lowest address in the window below `sp` whose paint was overwritten.
#[allow(unsafe_code)]
pub(crate) fn window_low_water(sp: u32) -> u32 {
    let (lo, _) = stack_bounds();
    let mut a = (sp - CALL_WINDOW).max(lo) & !3;
    while a < sp {
        // SAFETY: the window `paint_window` painted, word aligned, reads only.
        if unsafe { core::ptr::read_volatile(a as *const u32) } != PAINT {
            return a;
        }
        a += 4;
    }
    sp
}

/// Lowest address whose paint was overwritten: the stack's high-water mark.
#[allow(unsafe_code)]
pub(crate) fn stack_low_water(lo: u32, top: u32) -> u32 {
    let mut a = lo;
    while a < top {
        // SAFETY: same painted region as `paint_stack`, word aligned, reads only.
        if unsafe { core::ptr::read_volatile(a as *const u32) } != PAINT {
            return a;
        }
        a += 4;
    }
    top
}
