//! Settling on a mesh set: fresh heaps (drop and settle), then every policy's push on each
//! heap (push and settle), counted; or single meshes dropped alone on the bare floor.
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

use budge_sim::episode::{run_policies, PolicyResult, PolicyRun};
use budge_sim::error::SimError;
use budge_sim::heap::{sample_heap, HeapParams, ObjectSet};
use budge_sim::objects::{Library, ObjectShape};
use budge_sim::push::PushParams;
use budge_sim::state::HeapState;
use budge_sim::world::{SimParams, Touched, World};
use parry3d::math::{Isometry, Vector};
use parry3d::shape::Cuboid;

fn cpu_seconds() -> f64 {
    // utime + stime of this process, from /proc (Linux), in clock ticks of 1/100 s.
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}

/// One line per object of `ids`: its shape, convex pieces and contacts, and its largest
/// speeds, its centre's displacement and its rotation over `still_window_steps` more steps.
fn diagnose(state: &HeapState, shapes: &[ObjectShape], ids: &[u32], sim: SimParams) {
    let Ok(mut world) = World::from_state(state, shapes, sim) else {
        return;
    };
    let start = world.object_states();
    let mut peak: Vec<(f32, f32)> = vec![(0.0, 0.0); start.len()];
    let mut touches = vec![String::new(); start.len()];
    for step in 0..sim.still_window_steps.max(1) {
        world.step();
        for (k, (o, _)) in world.object_states().iter().enumerate() {
            let norm = |v: [f32; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            peak[k].0 = peak[k].0.max(norm(o.linvel));
            peak[k].1 = peak[k].1.max(norm(o.angvel));
            if step == 0 {
                let t = world.object_touching(o.id, 0.0).unwrap_or_default();
                touches[k] = t
                    .iter()
                    .map(|t| match t {
                        budge_sim::world::Touched::Object(i) => format!("#{i}"),
                        budge_sim::world::Touched::Bin(p) => p.name().to_string(),
                    })
                    .collect::<Vec<_>>()
                    .join(",");
            }
        }
    }
    let end = world.object_states();
    for (k, ((o0, a0), (o1, _))) in start.iter().zip(&end).enumerate() {
        if !ids.contains(&o0.id) {
            continue;
        }
        let d: f32 = (0..3)
            .map(|i| (o1.translation[i] - o0.translation[i]).powi(2))
            .sum::<f32>()
            .sqrt();
        let q0 = o0.rotation;
        let q1 = o1.rotation;
        let dot: f32 = (0..4).map(|i| q0[i] * q1[i]).sum::<f32>().abs().min(1.0);
        let turn = 2.0 * dot.acos().to_degrees();
        println!(
            "  #{} {}: {:.1} g, {} pieces, lowest {:.1} mm, touches [{}]; over {} steps peak \
             {:.1} mm/s {:.2} rad/s, centre moved {:.2} mm, turned {:.2} deg",
            o0.id,
            o0.shape.label(),
            world.mass_properties(o0.id).map_or(0.0, |(m, _)| m * 1e3),
            shapes.get(k).map_or(0, |s| s.parts.len()),
            a0.mins.z * 1e3,
            touches[k],
            sim.still_window_steps,
            peak[k].0 * 1e3,
            peak[k].1,
            d * 1e3,
            turn
        );
    }
}

/// An object's pose (bin frame) as an isometry.
fn pose_of(o: &budge_sim::state::ObjectState) -> Isometry<f32> {
    let [x, y, z, w] = o.rotation;
    let q = parry3d::na::UnitQuaternion::new_normalize(parry3d::na::Quaternion::new(w, x, y, z));
    Isometry::from_parts(o.translation.into(), q)
}

/// Names a touched body (`#3`, `wall x max`).
fn touched_name(t: &Touched) -> String {
    match t {
        Touched::Object(i) => format!("#{i}"),
        Touched::Bin(p) => p.name().to_string(),
    }
}

/// Where a stalled push stopped and why (see the module doc's `--stalls`); `None` for a push
/// that ran to its end.
fn stall_line(
    state: &HeapState,
    shapes: &[ObjectShape],
    run: &PolicyRun,
    sim: SimParams,
) -> Option<String> {
    let stop = run.outcome.stalled_at?;
    let out = &run.outcome;
    let [sx, sy, z] = run.push.start;
    let [ex, ey, _] = run.push.end;
    let length = ((ex - sx).powi(2) + (ey - sy).powi(2)).sqrt();
    let touched: Vec<String> = out
        .contacts
        .iter()
        .map(|c| {
            format!(
                "{}{}",
                touched_name(&c.body),
                match c.phase {
                    budge_sim::push::Phase::Lowering => " (lowering)",
                    budge_sim::push::Phase::Pushing => "",
                    budge_sim::push::Phase::Raising => " (raising)",
                }
            )
        })
        .collect();
    let pusher = budge::Pusher::default();
    if stop[2] > z + 1e-6 {
        // The box the fingertips still had to sweep: from the push height up to where they stopped.
        let above = stop[2] - z;
        let yaw = (ey - sy).atan2(ex - sx);
        let half = Vector::new(0.5 * pusher.thickness, 0.5 * pusher.width, 0.5 * above);
        let pose = Isometry::new(
            Vector::new(sx, sy, z + 0.5 * above),
            Vector::new(0.0, 0.0, yaw),
        );
        let in_way: Vec<String> = state
            .objects
            .iter()
            .zip(shapes)
            .filter(|(o, s)| {
                parry3d::query::intersection_test(
                    &pose,
                    &Cuboid::new(half),
                    &pose_of(o),
                    s.shape.as_ref(),
                )
                .unwrap_or(false)
            })
            .map(|(o, _)| format!("#{}", o.id))
            .collect();
        return Some(format!(
            "lowering, {:.1} mm above the push height; touched [{}]; in the way before the push [{}]{}",
            above * 1e3,
            touched.join(", "),
            in_way.join(", "),
            if in_way.is_empty() { " ARTEFACT?" } else { "" }
        ));
    }
    let travel = ((stop[0] - sx).powi(2) + (stop[1] - sy).powi(2)).sqrt();
    let kept = budge_sim::heap::kept_shapes(state, shapes, &out.state);
    let at_wall = World::from_state(&out.state, &kept, sim)
        .ok()
        .is_some_and(|w| {
            out.contacts.iter().any(|c| {
                let Touched::Object(id) = c.body else {
                    return false;
                };
                w.object_touching(id, 0.0)
                    .unwrap_or_default()
                    .iter()
                    .any(|t| matches!(t, Touched::Bin(p) if *p != budge_sim::world::BinPart::Floor))
            })
        });
    Some(format!(
        "pushing, {:.1} of {:.1} cm along; touched [{}]; {}",
        travel * 1e2,
        length * 1e2,
        touched.join(", "),
        if at_wall {
            "a touched object ends against a wall"
        } else {
            "no touched object against a wall (wedged in the heap)"
        }
    ))
}

/// A settled box of half extents `half` and density `density` at (x, 0.2) in the default bin,
/// optionally on a 5 g tile (4 x 4 x 0.4 cm) that is then object 0.
fn box_at(
    lib: &Library,
    x: f32,
    half: f32,
    density: f32,
    on_tile: bool,
    sim: SimParams,
) -> Result<(HeapState, Vec<ObjectShape>), Box<dyn core::error::Error>> {
    use budge_sim::objects::ShapeSpec;
    use budge_sim::state::{BinSpec, ObjectState};
    let mut state = HeapState::new(BinSpec::default(), 1);
    let mut shapes = Vec::new();
    let mut z = 0.0;
    if on_tile {
        let tile = ShapeSpec::Cuboid {
            half_extents: [0.02, 0.02, 0.002],
        };
        shapes.push(lib.build(&tile)?);
        state.objects.push(ObjectState::placed(
            0,
            tile,
            800.0,
            0.5,
            [x, 0.2, 0.0021],
            [0.0, 0.0, 0.0, 1.0],
        ));
        z = 0.0042;
    }
    let cube = ShapeSpec::Cuboid {
        half_extents: [half; 3],
    };
    shapes.push(lib.build(&cube)?);
    let id = u32::try_from(state.objects.len())?;
    state.objects.push(ObjectState::placed(
        id,
        cube,
        density,
        0.5,
        [x, 0.2, z + half + 0.001],
        [0.0, 0.0, 0.0, 1.0],
    ));
    let mut w = World::from_state(&state, &shapes, sim)?;
    if !w.settle().at_rest {
        return Err("the box did not settle".into());
    }
    Ok((w.state(), shapes))
}

/// The box's tilt from upright, degrees (the angle of its local z axis from the vertical).
fn tilt_deg(o: &budge_sim::state::ObjectState) -> f32 {
    let up = pose_of(o).rotation * Vector::z();
    up.z.clamp(-1.0, 1.0).acos().to_degrees()
}

/// The `contacts` subcommand (see the module doc).
fn contacts(
    lib: &Library,
    params: &PushParams,
    diagnosing: bool,
) -> Result<(), Box<dyn core::error::Error>> {
    use budge_sim::heap::SINK_TOLERANCE;
    use budge_sim::push::{execute_push, Segment};
    use budge_sim::state::BinSpec;
    let bin = BinSpec::default();
    let pusher = budge::Pusher::default();
    let sim = params.sim;
    let lowest = |state: &HeapState, shapes: &[ObjectShape]| -> Result<f32, SimError> {
        let w = World::from_state(state, shapes, sim)?;
        Ok(w.object_states()[0].1.mins.z)
    };
    println!(
        "contacts {} Hz, damping ratio {}, floor stiffening <= {}, dt {:.5} s, \
         {} substeps of {} PGS passes, back-off on stall {}",
        sim.contact_frequency,
        sim.contact_damping_ratio,
        sim.floor_max_stiffening,
        sim.dt,
        sim.solver_iterations,
        sim.pgs_iterations,
        params.back_off_on_stall
    );
    // A 5 g tile under a 100 g cube 1.1 cm from the wall, the cube pushed 6 cm into it.
    let x = bin.max[0] - 0.011 - 0.025;
    let (state, shapes) = box_at(lib, x, 0.025, 800.0, true, sim)?;
    let settled = lowest(&state, &shapes)?;
    let back = x - 0.025 - 0.5 * pusher.thickness;
    let seg = Segment {
        start: [back - 0.02, 0.2, 0.02],
        end: [back + 0.06, 0.2, 0.02],
    };
    let out = execute_push(&state, &shapes, seg, &pusher, params)?;
    let kept = budge_sim::heap::kept_shapes(&state, &shapes, &out.state);
    let pushed = if out.state.objects.iter().any(|o| o.id == 0) {
        format!("{:.2} mm", lowest(&out.state, &kept)? * 1e3)
    } else {
        "LOST".into()
    };
    let tile = &state.objects[0];
    println!(
        "  tile under cube: centre {:.2} mm (2 mm resting on the floor), tilt {:.2} deg, lowest point {:.2} mm settled, {pushed} after the push{} (sunk below {:.0} mm)",
        tile.translation[2] * 1e3,
        tilt_deg(tile),
        settled * 1e3,
        if out.stalled_at.is_some() { " (stalled)" } else { " (NOT stalled)" },
        -SINK_TOLERANCE * 1e3
    );
    // A 4 cm box pushed into a wall at 1 cm, to 1 mm past where it would meet the wall.
    let (state, shapes) = box_at(lib, 0.35, 0.02, 500.0, false, sim)?;
    let end = bin.max[0] - 0.04 - 0.5 * pusher.thickness + 0.001;
    let seg = Segment {
        start: [0.25, 0.2, 0.01],
        end: [end, 0.2, 0.01],
    };
    let out = execute_push(&state, &shapes, seg, &pusher, params)?;
    match out.state.objects.first() {
        Some(o) => println!(
            "  box into a wall at 1 cm: front {:+.2} mm from the wall, tilt {:.1} deg, {}",
            (o.translation[0] + 0.02 - bin.max[0]) * 1e3,
            tilt_deg(o),
            out.report
        ),
        None => println!("  box into a wall at 1 cm: LOST, {}", out.report),
    }
    // Pushes planned 6 cm into a wall the box stands 1.1 cm from.
    let (state, shapes) = box_at(lib, bin.max[0] - 0.011 - 0.02, 0.02, 500.0, false, sim)?;
    let back = state.objects[0].translation[0] - 0.02 - 0.5 * pusher.thickness;
    for z in [0.005, 0.01, 0.03] {
        let seg = Segment {
            start: [back - 0.02, 0.2, z],
            end: [back + 0.06, 0.2, z],
        };
        let out = execute_push(&state, &shapes, seg, &pusher, params)?;
        match out.state.objects.first() {
            Some(o) => println!(
                "  box 6 cm into a wall at {:.1} cm: {}, front {:+.2} mm, tilt {:.1} deg, centre height {:.2} mm",
                z * 1e2,
                if out.stalled_at.is_some() { "stalled" } else { "NOT stalled" },
                (o.translation[0] + 0.02 - bin.max[0]) * 1e3,
                tilt_deg(o),
                o.translation[2] * 1e3
            ),
            None => println!("  box 6 cm into a wall at {:.1} cm: LOST", z * 1e2),
        }
    }
    let cylinder = HeapParams {
        count: Some(1),
        objects: ObjectSet::Named(vec!["named/cylinder".into()]),
        drop_height: 0.05,
        sim,
        ..HeapParams::default()
    };
    let settled = settled_heaps(lib, &cylinder, 6, "cylinder", diagnosing)?;
    println!("  the bundled cylinder dropped alone: {settled} of 6 settled");
    let procedural = HeapParams {
        count: Some(8),
        objects: ObjectSet::Procedural,
        sim,
        ..HeapParams::default()
    };
    let settled = settled_heaps(lib, &procedural, 10, "procedural heap", diagnosing)?;
    println!("  procedural 8-object heaps: {settled} of 10 settled");
    Ok(())
}

/// Drops `params`' heap for seeds `0..seeds`, printing the report of each that did not settle;
/// returns how many settled.
fn settled_heaps(
    lib: &Library,
    params: &HeapParams,
    seeds: u64,
    label: &str,
    diagnosing: bool,
) -> Result<usize, Box<dyn core::error::Error>> {
    let mut settled = 0;
    for seed in 0..seeds {
        let h = sample_heap(lib, params, seed)?;
        if h.report.settled {
            settled += 1;
        } else {
            println!("  {label} seed {seed}: {}", h.report);
            if diagnosing {
                diagnose(&h.state, &h.shapes, &h.report.moving, params.sim);
            }
        }
    }
    Ok(settled)
}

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

fn main() -> Result<(), Box<dyn core::error::Error>> {
    let args = <Args as clap::Parser>::parse();
    let sim = args.sim();
    let (diagnosing, stalls) = (args.diagnose, args.stalls);
    let push = PushParams {
        back_off_on_stall: args.back_off,
        sim,
        ..PushParams::default()
    };
    let lib = match &args.assets {
        Some(p) => Library::open(p)?,
        None => Library::bundled()?,
    };
    match args.command {
        Command::Contacts => contacts(&lib, &push, diagnosing)?,
        Command::Drops { drops } => {
            let (mut total, mut unsettled, mut stilled) = (0, 0, 0);
            for name in lib.names() {
                for seed in 0..drops {
                    let p = HeapParams {
                        count: Some(1),
                        objects: ObjectSet::Named(vec![name.clone()]),
                        drop_height: 0.05,
                        sim,
                        ..HeapParams::default()
                    };
                    let h = sample_heap(&lib, &p, seed)?;
                    total += 1;
                    if !h.report.stilled.is_empty() {
                        stilled += 1;
                        println!("{name} seed {seed}: {}", h.report);
                    }
                    if !h.report.settled {
                        unsettled += 1;
                        println!("{name} seed {seed}: {}", h.report);
                    }
                }
            }
            println!(
                "drops: {} settled of {total} ({stilled} by the still window); {:.1} s CPU",
                total - unsettled,
                cpu_seconds()
            );
        }
        Command::Heaps {
            heaps,
            from,
            objects,
        } => {
            let (mut heaps_settled, mut heaps_stilled, mut lost_at_drop) = (0, 0, 0);
            let (mut pushes, mut pushes_settled, mut lost_in_push, mut crossed) = (0, 0, 0, 0);
            let (mut stalled, mut no_push) = (0, 0);
            for seed in from..from + heaps {
                let p = HeapParams {
                    count: Some(objects),
                    sim,
                    ..HeapParams::default()
                };
                let h = sample_heap(&lib, &p, seed)?;
                lost_at_drop += h.report.escaped.len() + h.report.sunk.len();
                if !h.report.escaped.is_empty() || !h.report.sunk.is_empty() {
                    println!("heap {seed}: LOST at the drop {}", h.report);
                }
                if h.report.settled {
                    heaps_settled += 1;
                } else {
                    println!("heap {seed}: {}", h.report);
                    if diagnosing {
                        diagnose(&h.state, &h.shapes, &h.report.moving, sim);
                    }
                }
                if !h.report.stilled.is_empty() {
                    heaps_stilled += 1;
                }
                let runs = run_policies(
                    &h.state,
                    &h.shapes,
                    &budge::Policy::ALL,
                    seed,
                    &budge::Config::default(),
                    &push,
                )?;
                for (policy, r) in runs {
                    let PolicyResult::Pushed(run) = r else {
                        no_push += 1;
                        continue;
                    };
                    pushes += 1;
                    let rep = &run.outcome.report;
                    lost_in_push += rep.escaped.len() + rep.sunk.len();
                    if run.outcome.pusher_crossed_wall {
                        crossed += 1;
                    }
                    if run.outcome.stalled_at.is_some() {
                        stalled += 1;
                        if stalls {
                            if let Some(line) = stall_line(&h.state, &h.shapes, &run, sim) {
                                println!("heap {seed} {} STALLED {line}", policy.name());
                            }
                        }
                    }
                    if rep.settled {
                        pushes_settled += 1;
                    } else {
                        println!("heap {seed} {}: {rep}", policy.name());
                        if diagnosing {
                            let shapes = budge_sim::heap::kept_shapes(
                                &h.state,
                                &h.shapes,
                                &run.outcome.state,
                            );
                            diagnose(&run.outcome.state, &shapes, &rep.moving, sim);
                        }
                    }
                    if !rep.escaped.is_empty() || !rep.sunk.is_empty() {
                        println!("heap {seed} {}: LOST {rep}", policy.name());
                    }
                }
            }
            println!(
                "heaps: {heaps_settled} of {heaps} settled ({heaps_stilled} with objects at rest \
                 in place), {lost_at_drop} objects lost at the drop; pushes: {pushes_settled} of \
                 {pushes} settled, {lost_in_push} objects lost, {stalled} stalled, {crossed} \
                 crossed a wall, {no_push} policies found no push; {:.1} s CPU",
                cpu_seconds()
            );
        }
    }
    Ok(())
}
