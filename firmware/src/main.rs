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

mod counter;
mod stack;
#[cfg(feature = "unit-costs")]
mod units;

use budge::{Config, Planner, Policy};
use budge_corpus::{record::Line, Corpus, Event, Observer, K, MAX_POINTS, P, SCENES_BIN};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hio};

use counter::{ticks, CALIBRATION_LOOPS, INSN_PER_TICK, RELOAD};
use stack::{paint_stack, paint_window, stack_bounds, stack_low_water, window_low_water};
#[cfg(feature = "unit-costs")]
use units::unit_costs;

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
