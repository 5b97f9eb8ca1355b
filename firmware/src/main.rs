//! Cortex-M4F proof image for the budge core, run under `qemu-system-arm -M mps2-an386`.
//!
//! Plans every policy over the embedded corpus (`corpus/scenes.bin`) with `Scene<K, P>` and
//! prints one record line per scene build and per plan through semihosting, each followed by
//! ` | insn <n>`: instructions executed, read from SysTick. Under `-icount shift=0` QEMU runs
//! one instruction per virtual nanosecond and SysTick ticks at the 25 MHz system clock, so one
//! tick is [`INSN_PER_TICK`] instructions (resolution 40 instructions, exactly repeatable).
//! After the records: sizes, the stack high-water mark (stack painting), worst-case counts
//! per policy, a digest of all record lines, then `done` and a semihosting exit code.
//!
//! The global allocator refuses every request and ends the run with a failure, so any
//! allocation fails CI. With `--features panic-never` the panic handler references an
//! undefined symbol, so the image links only if no panic branch survives optimisation.
#![no_std]
#![no_main]
#![deny(unsafe_code)]

use core::sync::atomic::{AtomicU32, Ordering};

use budge::{Config, Planner, Policy};
use budge_corpus::{record::Line, Corpus, Event, Observer, K, MAX_POINTS, P, SCENES_BIN};
use cortex_m::peripheral::{syst::SystClkSource, SYST};
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::{debug, hio};

/// Instructions per SysTick tick: 1 GHz virtual instruction clock over the 25 MHz SYSCLK.
const INSN_PER_TICK: u64 = 40;
/// SysTick reload: the full 24-bit range; wraps are counted by the exception handler.
const RELOAD: u32 = 0x00FF_FFFF;
/// Iterations of the calibration loop.
const CALIBRATION_LOOPS: u32 = 100_000;
/// Fill pattern of the painted stack.
const PAINT: u32 = 0xDEAD_BEEF;
/// Stack repainted below the call site before each measured call (bytes): four times the
/// 4 KiB per call the core promises, so a call that outgrows the promise still shows.
const CALL_WINDOW: u32 = 16 * 1024;

static WRAPS: AtomicU32 = AtomicU32::new(0);

#[exception]
fn SysTick() {
    WRAPS.fetch_add(1, Ordering::Relaxed);
}

/// Ticks since the counter started (25 MHz).
fn ticks() -> u64 {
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

/// Semihosting stdout; output is best effort, the exit code carries the verdict.
struct Out(Option<hio::HostStream>);

impl Out {
    fn write(&mut self, bytes: &[u8]) {
        if let Some(s) = self.0.as_mut() {
            let _ = s.write_all(bytes);
        }
    }

    fn line(&mut self, line: &Line) {
        self.write(line.as_bytes());
        self.write(b"\n");
    }
}

/// Per-policy worst case, in instructions, and the scene where it happened.
#[derive(Clone, Copy, Default)]
struct Worst {
    insn: u64,
    scene: u32,
    total: u64,
    calls: u32,
}

impl Worst {
    fn add(&mut self, insn: u64, scene: u32) {
        if insn > self.insn {
            self.insn = insn;
            self.scene = scene;
        }
        self.total += insn;
        self.calls += 1;
    }
}

/// Firmware side of the record protocol: measures each event and prints its line.
struct Runner {
    out: Out,
    scene: u32,
    start: u64,
    insn: u64,
    build: Worst,
    plans: [Worst; 5],
    digest: u64,
    lines: u32,
    deepest_call_sp: u32,
    /// Stack pointer in `begin`, one observer frame below the call site of the core.
    call_sp: u32,
    /// Deepest stack (bytes below `call_sp`) of the build (`Scene::new`, `add_cluster`) and
    /// of `Planner::plan` per policy. The core's entry points are `#[inline(never)]`, so
    /// their frames lie below the call site, not merged into the caller's.
    build_stack: u32,
    plan_stack: [u32; 5],
    /// Lowest address any measured call reached (the windows are repainted per call, so the
    /// whole-run scan alone would see only the last ones).
    lowest: u32,
}

impl Observer for Runner {
    fn begin(&mut self) {
        self.call_sp = cortex_m::register::msp::read();
        self.deepest_call_sp = self.deepest_call_sp.min(self.call_sp);
        paint_window(self.call_sp);
        self.start = ticks();
    }

    fn end(&mut self, event: Event) {
        self.insn = (ticks() - self.start) * INSN_PER_TICK;
        let low = window_low_water(self.call_sp);
        self.lowest = self.lowest.min(low);
        let below = self.call_sp - low;
        match event {
            Event::Build => {
                self.build.add(self.insn, self.scene);
                self.build_stack = self.build_stack.max(below);
            }
            Event::Plan(policy) => {
                let slot = Policy::ALL.iter().position(|p| *p == policy);
                if let Some(w) = slot.and_then(|i| self.plans.get_mut(i)) {
                    w.add(self.insn, self.scene);
                }
                if let Some(s) = slot.and_then(|i| self.plan_stack.get_mut(i)) {
                    *s = (*s).max(below);
                }
            }
        }
    }

    fn line(&mut self, line: &[u8]) {
        // FNV-1a 64 over every record line and its newline: one number to compare.
        for &b in line.iter().chain(b"\n") {
            self.digest = (self.digest ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
        self.lines += 1;
        let mut l = Line::new();
        l.bytes(line).str(" | insn ").dec(self.insn);
        self.out.line(&l);
    }
}

/// Addresses of the stack region from cortex-m-rt's linker script: `_stack_end` (lowest,
/// end of static data) and `_stack_start` (initial stack pointer).
fn stack_bounds() -> (u32, u32) {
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
fn paint_stack() -> (u32, u32) {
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
fn paint_window(sp: u32) {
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
fn window_low_water(sp: u32) -> u32 {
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
fn stack_low_water(lo: u32, top: u32) -> u32 {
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

fn exit_failure(out: &mut Out, why: &[u8]) -> ! {
    out.write(b"FAIL ");
    out.write(why);
    out.write(b"\n");
    debug::exit(debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}

#[entry]
fn main() -> ! {
    let (painted_lo, painted_top) = paint_stack();
    let mut out = Out(hio::hstdout().ok());
    let Some(mut cp) = cortex_m::Peripherals::take() else {
        exit_failure(&mut out, b"core peripherals already taken");
    };
    cp.SYST.set_clock_source(SystClkSource::Core);
    cp.SYST.set_reload(RELOAD);
    cp.SYST.clear_current();
    cp.SYST.enable_interrupt();
    cp.SYST.enable_counter();

    let corpus = match Corpus::parse(SCENES_BIN) {
        Ok(c) => c,
        Err(_) => exit_failure(&mut out, b"corpus header refused"),
    };
    let planner = match Planner::new(Config::default()) {
        Ok(p) => p,
        Err(_) => exit_failure(&mut out, b"default config refused"),
    };
    let mut runner = Runner {
        out,
        scene: 0,
        start: 0,
        insn: 0,
        build: Worst::default(),
        plans: [Worst::default(); 5],
        digest: 0xcbf2_9ce4_8422_2325,
        lines: 0,
        deepest_call_sp: u32::MAX,
        call_sp: 0,
        build_stack: 0,
        plan_stack: [0; 5],
        lowest: u32::MAX,
    };
    // Calibration: `delay(n)` runs n + 1 iterations of `subs; bne`, 2 instructions each.
    let start = ticks();
    cortex_m::asm::delay(CALIBRATION_LOOPS - 1);
    let calibration = (ticks() - start) * INSN_PER_TICK;
    let mut l = Line::new();
    l.str("calibration expect ")
        .dec(2 * u64::from(CALIBRATION_LOOPS))
        .str(" insn ")
        .dec(calibration);
    runner.out.line(&l);

    #[cfg(feature = "unit-costs")]
    {
        unit_costs(&mut runner.out, &planner);
        runner.out.write(b"done\n");
        debug::exit(debug::EXIT_SUCCESS);
    }

    let mut buf = [[0.0f32; 3]; MAX_POINTS];
    l.clear();
    l.str("corpus scenes ")
        .dec(u64::from(corpus.len()))
        .str(" k ")
        .dec(K as u64)
        .str(" p ")
        .dec(P as u64);
    runner.out.line(&l);

    for (index, scene) in corpus.scenes().enumerate() {
        let Ok(scene) = scene else {
            exit_failure(&mut runner.out, b"corpus scene refused");
        };
        runner.scene = index as u32;
        run(&mut runner, index as u32, &scene, &planner, &mut buf);
    }

    let low = stack_low_water(painted_lo, painted_top).min(runner.lowest);
    let (_, stack_top) = stack_bounds();
    let out = &mut runner.out;
    let mut l = Line::new();
    l.str("size scene ")
        .dec(core::mem::size_of::<budge::Scene<K, P>>() as u64)
        .str(" planner ")
        .dec(core::mem::size_of::<Planner>() as u64)
        .str(" footprint ")
        .dec(core::mem::size_of::<budge::Footprint>() as u64)
        .str(" push_action ")
        .dec(core::mem::size_of::<budge::PushAction>() as u64);
    out.line(&l);
    l.clear();
    l.str("stack hwm ")
        .dec(u64::from(stack_top - low))
        .str(" at_call ")
        .dec(u64::from(stack_top.saturating_sub(runner.deepest_call_sp)))
        .str(" painted ")
        .dec(u64::from(painted_top - painted_lo));
    out.line(&l);
    l.clear();
    l.str("stack_call build ")
        .dec(u64::from(runner.build_stack));
    for (policy, s) in Policy::ALL.iter().zip(&runner.plan_stack) {
        l.str(" ").str(policy.name()).str(" ").dec(u64::from(*s));
    }
    out.line(&l);
    l.clear();
    l.str("worst build ")
        .dec(runner.build.insn)
        .str(" scene ")
        .dec(u64::from(runner.build.scene))
        .str(" mean ")
        .dec(runner.build.total / u64::from(runner.build.calls.max(1)));
    out.line(&l);
    for (policy, w) in Policy::ALL.iter().zip(&runner.plans) {
        l.clear();
        l.str("worst ")
            .str(policy.name())
            .str(" ")
            .dec(w.insn)
            .str(" scene ")
            .dec(u64::from(w.scene))
            .str(" mean ")
            .dec(w.total / u64::from(w.calls.max(1)))
            .str(" calls ")
            .dec(u64::from(w.calls));
        out.line(&l);
    }
    l.clear();
    l.str("digest ")
        .hex(runner.digest, 16)
        .str(" lines ")
        .dec(u64::from(runner.lines));
    out.line(&l);
    out.write(b"done\n");
    debug::exit(debug::EXIT_SUCCESS);
    #[allow(clippy::empty_loop)]
    loop {}
}

#[cfg(not(feature = "baseline"))]
fn run(
    runner: &mut Runner,
    index: u32,
    scene: &budge_corpus::SceneRecord<'_>,
    planner: &Planner,
    buf: &mut [[f32; 3]; MAX_POINTS],
) {
    budge_corpus::run_scene(index, scene, planner, buf, runner);
}

/// Baseline image: everything but the core, to measure the planner's flash share.
#[cfg(feature = "baseline")]
fn run(
    runner: &mut Runner,
    index: u32,
    scene: &budge_corpus::SceneRecord<'_>,
    _planner: &Planner,
    buf: &mut [[f32; 3]; MAX_POINTS],
) {
    let mut l = Line::new();
    l.str("scene ").dec(u64::from(index));
    for cluster in scene.clusters() {
        let points = cluster.decode(buf);
        l.str(" ").dec(points.len() as u64);
    }
    runner.begin();
    runner.end(Event::Build);
    runner.line(l.as_bytes());
}

/// Largest instruction count of `f` over `cases` calls (`f(k)` for k in 0..cases).
#[cfg(feature = "unit-costs")]
fn largest(cases: u32, mut f: impl FnMut(u32)) -> u64 {
    let mut worst = 0;
    for k in 0..cases {
        let start = ticks();
        f(k);
        worst = worst.max((ticks() - start) * INSN_PER_TICK);
    }
    worst
}

/// `P` points on a circle of radius `r` around `centre`, top at `top`: the footprint hull
/// exceeds the 32-vertex cap, so it is the 32-vertex enclosing polygon, the largest a
/// footprint gets.
#[cfg(feature = "unit-costs")]
fn disc(centre: [f32; 2], r: f32, top: f32) -> [[f32; 3]; P] {
    let mut points = [[0.0; 3]; P];
    for (k, p) in points.iter_mut().enumerate() {
        let a = k as f32 * core::f32::consts::TAU / P as f32;
        *p = [
            centre[0] + r * libm::cosf(a),
            centre[1] + r * libm::sinf(a),
            top,
        ];
    }
    points
}

/// The unit costs behind the README's analytic bounds: the largest instruction count of one
/// GJK gap and one GJK sweep between two 32-vertex footprints (near, touching, overlapping
/// and far poses in 64 directions each), of one clearance check in a one-cluster scene, and
/// of one free-space search in a one-cluster scene (default config).
#[cfg(feature = "unit-costs")]
fn unit_costs(out: &mut Out, planner: &Planner) {
    use budge::{clearance, unit, Bin, Pusher, Scene};
    use core::hint::black_box;
    let direction = |k: u32, of: u32| {
        let a = k as f32 * core::f32::consts::TAU / of as f32;
        [libm::cosf(a), libm::sinf(a)]
    };
    let (r, a, b) = (0.03, [0.15, 0.2], [0.3, 0.2]);
    let mut pair: Scene<2, P> = match Scene::new(Bin::TOTE, Pusher::default()) {
        Ok(s) => s,
        Err(_) => exit_failure(out, b"unit scene refused"),
    };
    if pair.add_cluster(&disc(a, r, 0.04)).is_err() || pair.add_cluster(&disc(b, r, 0.04)).is_err()
    {
        exit_failure(out, b"unit cluster refused");
    }
    // Distances between centres: overlapping, touching, near, far.
    let spans = [0.03, 0.06, 0.061, 0.07, 0.1, 0.2];
    let gap = largest(64 * spans.len() as u32, |k| {
        let d = direction(k % 64, 64);
        let span = spans[(k / 64) as usize % spans.len()];
        let offset = [b[0] - a[0] + span * d[0], b[1] - a[1] + span * d[1]];
        black_box(unit::gap(black_box(&pair), 0, 1, offset));
    });
    let sweep = largest(256, |k| {
        black_box(unit::time_of_impact(
            black_box(&pair),
            0,
            1,
            direction(k, 256),
        ));
    });
    let mut single: Scene<1, P> = match Scene::new(Bin::TOTE, Pusher::default()) {
        Ok(s) => s,
        Err(_) => exit_failure(out, b"unit scene refused"),
    };
    let c = [0.25, 0.2];
    if single.add_cluster(&disc(c, r, 0.04)).is_err() {
        exit_failure(out, b"unit cluster refused");
    }
    let config = planner.config();
    let check = largest(64, |k| {
        let d = direction(k, 64);
        let back = r + 0.02;
        let start = [c[0] - back * d[0], c[1] - back * d[1], 0.02];
        let end = [c[0] + 0.05 * d[0], c[1] + 0.05 * d[1], 0.02];
        let full = clearance::Strictness::Full;
        black_box(clearance::check(
            black_box(&single),
            config,
            0,
            start,
            end,
            full,
        ))
        .ok();
    });
    let search = largest(1, |_| {
        black_box(unit::free_space_point(black_box(&single), config, 0));
    });
    let mut l = Line::new();
    l.str("unit gap ")
        .dec(gap)
        .str(" sweep ")
        .dec(sweep)
        .str(" check ")
        .dec(check)
        .str(" search ")
        .dec(search);
    out.line(&l);
    l.clear();
    l.str("config grid ")
        .dec(u64::from(config.free_space_grid))
        .str(" refinements ")
        .dec(u64::from(config.free_space_refinements))
        .str(" clearance_directions ")
        .dec(u64::from(config.clearance_directions))
        .str(" search_directions ")
        .dec(u64::from(config.search_directions))
        .str(" attempts ")
        .dec(u64::from(config.quasi_random_attempts));
    out.line(&l);
}

/// Allocation is a bug on this path: report it and fail the run.
struct NoAlloc;

#[allow(unsafe_code)]
// SAFETY: `alloc` never returns memory, which `GlobalAlloc` permits (null means failure).
unsafe impl core::alloc::GlobalAlloc for NoAlloc {
    unsafe fn alloc(&self, _layout: core::alloc::Layout) -> *mut u8 {
        exit_failure(&mut Out(hio::hstdout().ok()), b"allocation requested");
    }

    unsafe fn dealloc(&self, _ptr: *mut u8, _layout: core::alloc::Layout) {}
}

#[global_allocator]
static ALLOCATOR: NoAlloc = NoAlloc;

#[cfg(feature = "panic-never")]
use panic_never as _;

#[cfg(not(feature = "panic-never"))]
#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    use core::fmt::Write as _;
    let mut out = Out(hio::hstdout().ok());
    if let Some(s) = out.0.as_mut() {
        let _ = writeln!(s, "PANIC {info}");
    }
    debug::exit(debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}
