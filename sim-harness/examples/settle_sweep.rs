//! Settling on a mesh set: fresh heaps (drop and settle), then every policy's push on each
//! heap (push and settle), counted; or single meshes dropped alone on the bare floor. A shell
//! over [`budge_sim::settle_sweep`].
//!
//! ```sh
//! cargo run --release -p budge-sim --example settle_sweep -- heaps [--assets DIR] [--heaps N] [--from SEED] [--objects K]
//! cargo run --release -p budge-sim --example settle_sweep -- drops [--assets DIR] [--drops N]
//! cargo run --release -p budge-sim --example settle_sweep -- contacts [--contact-hz HZ] [--contact-damping RATIO] [--floor-stiffening F]
//! ```
//! `contacts` measures what the contacts' softness trades: how far a 5 g tile under a 100 g
//! cube rests inside the floor (settled, and after the cube is pushed into the wall it stands
//! 1.1 cm from), whether a 4 cm box pushed into a wall at 1 cm height stops upright at the wall
//! and whether pushes 6 cm into a wall at 0.5, 1 and 3 cm stall without tipping or sinking it,
//! and how many drops of the bundled cylinder alone (seeds 0-5) and procedural 8-object heaps
//! of boxes and cylinders (seeds 0-9) settle before the cap.
//! `--still-tolerance M`, `--still-angle DEGREES` and `--still-window STEPS` change the still-window rest rule
//! (`--still-window 0` turns it off); `--contact-hz HZ` the contacts' natural frequency and
//! `--contact-damping RATIO` their damping ratio; `--floor-stiffening F` the largest factor by
//! which a loaded body's floor contacts are stiffened (`SimParams::floor_max_stiffening`);
//! `--substeps N` the solver's substeps per step
//! and `--pgs N` its Gauss-Seidel passes in each (drops and pushes alike); `--back-off` backs
//! a stalled pusher off before it is raised (`PushParams::back_off_on_stall`).
//! Prints one line per unsettled heap or push and a summary with the process CPU seconds.
//! `--diagnose` also prints, for each object named as still moving, what it is (mesh, convex
//! pieces, mass), what it touches, and its speeds and displacement over one more rest window
//! stepped on from the state at the cap (a fresh world, so without the contacts' warm start).
//! `--stalls` prints one line per stalled push: while lowering or while pushing, how far above
//! the push height or how far along the push it stopped, what the pusher touched, and for a
//! stall while lowering the objects of the heap before the push that lay in the box the pusher
//! still had to sweep down to the push height (an object there stops a robot's guarded move as
//! well); for a stall while pushing, whether an object the pusher touched ends against a wall.

use std::path::PathBuf;

use budge_sim::objects::Library;
use budge_sim::push::PushParams;
use budge_sim::settle_sweep::{contacts_probe, sweep_drops, sweep_heaps, Detail};
use budge_sim::world::SimParams;

/// Settling on a mesh set (see the module doc).
#[derive(clap::Parser)]
#[command(name = "settle_sweep")]
struct Args {
    #[command(subcommand)]
    command: Command,
    /// Folder of OBJ meshes (subfolders optional); the bundled meshes when absent.
    #[arg(long, global = true)]
    assets: Option<PathBuf>,
    /// Print each object left moving: mesh, pieces, mass, contacts, motion over one more window.
    #[arg(long, global = true)]
    diagnose: bool,
    /// Print one line per stalled push.
    #[arg(long, global = true)]
    stalls: bool,
    /// Back a stalled pusher off before it is raised (`PushParams::back_off_on_stall`).
    #[arg(long, global = true)]
    back_off: bool,
    /// Still-window rule: largest centre displacement, metres.
    #[arg(long, global = true)]
    still_tolerance: Option<f32>,
    /// Still-window rule: largest rotation, degrees.
    #[arg(long, global = true)]
    still_angle: Option<f32>,
    /// Still-window rule: window length in steps (0 turns it off).
    #[arg(long, global = true)]
    still_window: Option<usize>,
    /// Contacts' natural frequency, Hz.
    #[arg(long, global = true)]
    contact_hz: Option<f32>,
    /// Contacts' damping ratio.
    #[arg(long, global = true)]
    contact_damping: Option<f32>,
    /// Largest factor by which a loaded body's floor contacts are stiffened.
    #[arg(long, global = true)]
    floor_stiffening: Option<f32>,
    /// Solver substeps per step.
    #[arg(long, global = true)]
    substeps: Option<usize>,
    /// Gauss-Seidel passes in each substep.
    #[arg(long, global = true)]
    pgs: Option<usize>,
}

#[derive(clap::Subcommand)]
enum Command {
    /// Fresh heaps (drop and settle), then every policy's push on each heap.
    Heaps {
        /// Number of heaps.
        #[arg(long, default_value_t = 100)]
        heaps: u64,
        /// First heap seed.
        #[arg(long, default_value_t = 0)]
        from: u64,
        /// Objects per heap.
        #[arg(long, default_value_t = 10)]
        objects: usize,
    },
    /// Every mesh dropped alone on the bare floor.
    Drops {
        /// Drops (seeds) per mesh.
        #[arg(long, default_value_t = 3)]
        drops: u64,
    },
    /// What the contacts' softness trades (see the module doc).
    Contacts,
}

impl Args {
    /// The physics the flags ask for (the pushes run with the same physics as the drops).
    fn sim(&self) -> SimParams {
        let mut sim = SimParams::default();
        sim.still_tolerance = self.still_tolerance.unwrap_or(sim.still_tolerance);
        sim.still_angle = self.still_angle.map_or(sim.still_angle, f32::to_radians);
        sim.still_window_steps = self.still_window.unwrap_or(sim.still_window_steps);
        sim.contact_frequency = self.contact_hz.unwrap_or(sim.contact_frequency);
        sim.contact_damping_ratio = self.contact_damping.unwrap_or(sim.contact_damping_ratio);
        sim.floor_max_stiffening = self.floor_stiffening.unwrap_or(sim.floor_max_stiffening);
        sim.solver_iterations = self.substeps.unwrap_or(sim.solver_iterations);
        sim.pgs_iterations = self.pgs.unwrap_or(sim.pgs_iterations);
        sim
    }
}

/// This process's CPU seconds so far (user and system, all threads).
fn cpu_seconds() -> f64 {
    cpu_time::ProcessTime::now().as_duration().as_secs_f64()
}

fn main() -> Result<(), Box<dyn core::error::Error>> {
    let args = <Args as clap::Parser>::parse();
    let sim = args.sim();
    let detail = Detail {
        diagnose: args.diagnose,
        stalls: args.stalls,
    };
    let push = PushParams {
        back_off_on_stall: args.back_off,
        sim,
        ..PushParams::default()
    };
    let lib = match &args.assets {
        Some(p) => Library::open(p)?,
        None => Library::bundled()?,
    };
    let mut print = |line: &str| println!("{line}");
    match args.command {
        Command::Contacts => contacts_probe(&lib, &push, detail.diagnose, &mut print)?,
        Command::Drops { drops } => {
            let counts = sweep_drops(&lib, drops, sim, &mut print)?;
            println!("{counts}; {:.1} s CPU", cpu_seconds());
        }
        Command::Heaps {
            heaps,
            from,
            objects,
        } => {
            let counts = sweep_heaps(&lib, from..from + heaps, objects, &push, detail, &mut print)?;
            println!("{counts}; {:.1} s CPU", cpu_seconds());
        }
    }
    Ok(())
}
