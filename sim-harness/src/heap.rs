//! Seeded heap sampling: choose objects, sizes, friction and drop poses, drop them into the bin
//! together and step until settled; report every object that escaped or did not settle.

use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};
use rand_pcg::Pcg64Mcg;

use crate::error::SimError;
use crate::objects::{Library, ObjectShape, ShapeSpec, DEFAULT_SIZE_RANGE};
use crate::state::{BinSpec, HeapState, ObjectState};
use crate::world::{Settled, SimParams, World};

/// Which objects a heap is drawn from.
#[derive(Clone, Debug, PartialEq)]
pub enum ObjectSet {
    /// Every mesh of the library, equally likely.
    Library,
    /// Only the library meshes with these names.
    Named(Vec<String>),
    /// Procedural boxes and cylinders with sides within the size range.
    Procedural,
}

/// How a heap is sampled. Defaults: 3-10 objects, longest sides 4-8 cm, density 800 kg/m^3,
/// friction mu ~ N(0.5, 0.1) per heap (Dex-Net's distribution) clamped to 0.2..0.9.
#[derive(Clone, Debug, PartialEq)]
pub struct HeapParams {
    /// The bin.
    pub bin: BinSpec,
    /// Number of objects; `None` samples it uniformly from `count_range`.
    pub count: Option<usize>,
    /// Inclusive range the object count is drawn from.
    pub count_range: [usize; 2],
    /// Objects to draw from.
    pub objects: ObjectSet,
    /// Range of the longest side of each object, metres.
    pub size_range: [f32; 2],
    /// Density, kg/m^3.
    pub density: f32,
    /// Mean and standard deviation of the heap's friction coefficient.
    pub friction_mean_std: [f32; 2],
    /// Objects are dropped over the central part of the bin: this fraction of each side.
    pub drop_fraction: f32,
    /// Height of the lowest drop, metres; each next object starts `drop_spacing` higher.
    pub drop_height: f32,
    /// Vertical spacing between drops, metres.
    pub drop_spacing: f32,
    /// Physics settings.
    pub sim: SimParams,
}

impl Default for HeapParams {
    fn default() -> Self {
        Self {
            bin: BinSpec::default(),
            count: None,
            count_range: [3, 10],
            objects: ObjectSet::Library,
            size_range: DEFAULT_SIZE_RANGE,
            density: 800.0,
            friction_mean_std: [0.5, 0.1],
            drop_fraction: 0.5,
            drop_height: 0.10,
            drop_spacing: 0.10,
            sim: SimParams::default(),
        }
    }
}

/// The number of objects one heap may hold (the core's cluster capacity is the real limit).
pub const MAX_OBJECTS: usize = 64;

/// What happened while a heap was sampled.
#[derive(Clone, Debug, PartialEq)]
pub struct HeapReport {
    /// Objects dropped.
    pub dropped: usize,
    /// Steps until settled (or the cap).
    pub steps: usize,
    /// True when every object came to rest before the cap.
    pub settled: bool,
    /// Ids of the objects that left the bin (removed from the state).
    pub escaped: Vec<u32>,
    /// Ids of the objects still moving at the cap (kept, and the heap is not settled).
    pub moving: Vec<u32>,
    /// Ids of objects found below the floor (z < -2 mm) and removed.
    pub sunk: Vec<u32>,
    /// The heap's friction coefficient.
    pub friction: f32,
    /// Lowest point of each sunk object, metres (same order as `sunk`).
    pub sunk_depth: Vec<f32>,
    /// Ids of the objects that settled moving in place (the still-window rule) and were put
    /// to sleep.
    pub stilled: Vec<u32>,
}

impl core::fmt::Display for HeapReport {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "{} steps ({}), {} of {} objects kept, friction {:.3}",
            self.steps,
            if self.settled {
                "settled"
            } else {
                "NOT settled at the step cap"
            },
            self.dropped - self.escaped.len() - self.sunk.len(),
            self.dropped,
            self.friction
        )?;
        if !self.escaped.is_empty() {
            write!(f, "; escaped: {:?}", self.escaped)?;
        }
        if !self.sunk.is_empty() {
            write!(
                f,
                "; sank below the floor: {:?} (lowest points {:?} m)",
                self.sunk, self.sunk_depth
            )?;
        }
        if !self.moving.is_empty() {
            write!(f, "; still moving: {:?}", self.moving)?;
        }
        if !self.stilled.is_empty() {
            write!(f, "; at rest in place (put to sleep): {:?}", self.stilled)?;
        }
        Ok(())
    }
}

/// A sampled, settled heap.
#[derive(Clone, Debug)]
pub struct Heap {
    /// The settled state (escaped and sunk objects removed).
    pub state: HeapState,
    /// The built shapes, one per object of `state`, in the same order.
    pub shapes: Vec<ObjectShape>,
    /// What happened.
    pub report: HeapReport,
}

/// Uniform random rotation (Shoemake), as (x, y, z, w).
fn random_rotation<R: Rng>(rng: &mut R) -> [f32; 4] {
    let u1: f32 = rng.random();
    let u2: f32 = rng.random::<f32>() * core::f32::consts::TAU;
    let u3: f32 = rng.random::<f32>() * core::f32::consts::TAU;
    let a = (1.0 - u1).sqrt();
    let b = u1.sqrt();
    let q = [a * u2.sin(), a * u2.cos(), b * u3.sin(), b * u3.cos()];
    let n = (q.iter().map(|v| v * v).sum::<f32>()).sqrt();
    [q[0] / n, q[1] / n, q[2] / n, q[3] / n]
}

fn sample_shape<R: Rng>(
    rng: &mut R,
    lib: &Library,
    params: &HeapParams,
) -> Result<ShapeSpec, SimError> {
    let [lo, hi] = params.size_range;
    let size = rng.random_range(lo..=hi);
    Ok(match &params.objects {
        ObjectSet::Library => {
            let names = lib.names();
            let name = names[rng.random_range(0..names.len())].clone();
            ShapeSpec::Mesh { name, size }
        }
        ObjectSet::Named(names) => {
            if names.is_empty() {
                return Err(SimError::InvalidParameter(
                    "empty list of mesh names".into(),
                ));
            }
            let name = names[rng.random_range(0..names.len())].clone();
            ShapeSpec::Mesh { name, size }
        }
        ObjectSet::Procedural => {
            // Other sides between 40 % and 100 % of the longest, so most fit a 5 cm jaw.
            let a = size * rng.random_range(0.4..=1.0f32);
            let b = size * rng.random_range(0.4..=1.0f32);
            if rng.random_bool(0.5) {
                ShapeSpec::Cuboid {
                    half_extents: [0.5 * size, 0.5 * a, 0.5 * b],
                }
            } else {
                ShapeSpec::Cylinder {
                    radius: 0.5 * a.min(size),
                    half_height: 0.5 * size,
                }
            }
        }
    })
}

/// Samples, drops and settles one heap from `seed`. Same seed and parameters, same bits.
pub fn sample_heap(lib: &Library, params: &HeapParams, seed: u64) -> Result<Heap, SimError> {
    params.bin.check().map_err(SimError::InvalidParameter)?;
    let [c0, c1] = params.count_range;
    let [s0, s1] = params.size_range;
    let [fm, fs] = params.friction_mean_std;
    let ok = c0 >= 1
        && c0 <= c1
        && c1 <= MAX_OBJECTS
        && params.count.is_none_or(|n| (1..=MAX_OBJECTS).contains(&n))
        && s0.is_finite()
        && s1.is_finite()
        && s0 > 0.005
        && s0 <= s1
        && params.density.is_finite()
        && params.density > 0.0
        && fm.is_finite()
        && fs.is_finite()
        && fs >= 0.0
        && params.drop_fraction > 0.0
        && params.drop_fraction <= 1.0
        && params.drop_height.is_finite()
        && params.drop_spacing.is_finite()
        && params.drop_spacing >= 0.0;
    if !ok {
        return Err(SimError::InvalidParameter(format!(
            "heap parameters out of range (count 1..={MAX_OBJECTS}, sizes > 5 mm, density > 0, \
             friction std >= 0, drop fraction in (0, 1]): {params:?}"
        )));
    }
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let n = match params.count {
        Some(n) => n,
        None => rng.random_range(c0..=c1),
    };
    let friction_dist =
        Normal::new(fm, fs).map_err(|e| SimError::InvalidParameter(e.to_string()))?;
    let friction = friction_dist.sample(&mut rng).clamp(0.2, 0.9);

    let bin = params.bin;
    let centre = bin.centre();
    let half = [
        0.5 * params.drop_fraction * (bin.max[0] - bin.min[0]),
        0.5 * params.drop_fraction * (bin.max[1] - bin.min[1]),
    ];
    let mut world = World::new(bin, seed, params.sim)?;
    let mut shapes = Vec::with_capacity(n);
    let mut specs = Vec::with_capacity(n);
    for i in 0..n {
        let spec = sample_shape(&mut rng, lib, params)?;
        specs.push(spec.clone());
        let shape = lib.build(&spec)?;
        let x = centre[0] + rng.random_range(-half[0]..=half[0]);
        let y = centre[1] + rng.random_range(-half[1]..=half[1]);
        let z = params.drop_height + params.drop_spacing * i as f32;
        let o = ObjectState::placed(
            u32::try_from(i).map_err(|e| SimError::Internal(e.to_string()))?,
            spec,
            params.density,
            friction,
            [x, y, z],
            random_rotation(&mut rng),
        );
        world.add_object(o, &shape)?;
        shapes.push(shape);
    }
    if params.objects != ObjectSet::Procedural {
        world.set_mesh_source(Some(lib.mesh_source(&specs)?));
    }
    let settled = settle_and_remove_lost(&mut world);
    let gone = settled.lost();
    let kept: Vec<ObjectShape> = (0..n)
        .filter(|i| !gone.iter().any(|g| *g as usize == *i))
        .map(|i| shapes[i].clone())
        .collect();
    let mut state = world.state();
    state.friction = Some(friction);
    Ok(Heap {
        state,
        shapes: kept,
        report: settled.report(n, friction),
    })
}

/// What settling did: steps, objects still moving, and the objects removed for leaving the
/// bin or sinking into the floor.
#[derive(Clone, Debug, PartialEq)]
pub struct SettledHeap {
    /// The settle itself.
    pub settled: Settled,
    /// Ids of the objects that left the bin (removed).
    pub escaped: Vec<u32>,
    /// Ids of the objects found below the floor (removed).
    pub sunk: Vec<u32>,
    /// Lowest point of each sunk object, metres (same order as `sunk`).
    pub sunk_depth: Vec<f32>,
}

impl SettledHeap {
    /// Every removed id, sorted.
    pub fn lost(&self) -> Vec<u32> {
        let mut gone: Vec<u32> = self.escaped.iter().chain(&self.sunk).copied().collect();
        gone.sort_unstable();
        gone
    }

    /// As a report on `dropped` objects of a heap with this friction.
    pub fn report(self, dropped: usize, friction: f32) -> HeapReport {
        HeapReport {
            dropped,
            steps: self.settled.steps,
            settled: self.settled.at_rest,
            escaped: self.escaped,
            moving: self.settled.moving,
            stilled: self.settled.stilled,
            sunk: self.sunk,
            friction,
            sunk_depth: self.sunk_depth,
        }
    }
}

/// Settles `world`, then removes the objects that escaped or sank ([`classify`]) and names them.
pub fn settle_and_remove_lost(world: &mut World) -> SettledHeap {
    let settled = world.settle();
    let (escaped, sunk) = classify(world);
    let sunk_depth = sunk_depths(world, &sunk);
    let out = SettledHeap {
        settled,
        escaped,
        sunk,
        sunk_depth,
    };
    world.remove_objects(&out.lost());
    out
}

/// Lowest point (metres) of each object in `ids`.
pub fn sunk_depths(world: &World, ids: &[u32]) -> Vec<f32> {
    let states = world.object_states();
    ids.iter()
        .filter_map(|id| {
            states
                .iter()
                .find(|(o, _)| o.id == *id)
                .map(|(_, a)| a.mins.z)
        })
        .collect()
}

/// How far below the floor an object's lowest point may be before it counts as sunk, metres.
///
/// rapier's contacts are compliant (30 Hz), relative to each contact's effective mass: with the
/// floor's stiffening off, under the weight of a heap a light bottom object rests up to ~2.5 mm
/// inside the floor (a 5 g tile under a 100 g cube, `tests/push.rs`; the 1000-heap study lost
/// two light objects at 3.05 and 3.3 mm), and a body on a thin arm far from its centre of mass
/// up to 3 mm under its own weight. The default stiffening of loaded and lever-armed floor
/// contacts (`SimParams::floor_max_stiffening`) holds them within 1 mm in the cases measured
/// (README, "Contact stiffness and sinking"); this tolerance still flags what goes through.
pub const SINK_TOLERANCE: f32 = 0.003;

/// Ids of objects outside the bin (centre outside the inner rectangle, or resting on or above
/// the wall tops) and of objects below the floor.
pub fn classify(world: &World) -> (Vec<u32>, Vec<u32>) {
    let bin = world.bin();
    let mut escaped = Vec::new();
    let mut sunk = Vec::new();
    for (o, aabb) in world.object_states() {
        let [x, y, _] = o.translation;
        let inside = x > bin.min[0]
            && x < bin.max[0]
            && y > bin.min[1]
            && y < bin.max[1]
            && aabb.mins.z < bin.wall_height;
        if !inside {
            escaped.push(o.id);
        } else if aabb.mins.z < -SINK_TOLERANCE {
            sunk.push(o.id);
        }
    }
    (escaped, sunk)
}

/// The shapes (of `before`'s objects, in order) of the objects still in `after`: what a later
/// state needs when escaped, sunk or lifted objects were removed.
pub fn kept_shapes(
    before: &HeapState,
    shapes: &[ObjectShape],
    after: &HeapState,
) -> Vec<ObjectShape> {
    before
        .objects
        .iter()
        .zip(shapes)
        .filter(|(o, _)| after.objects.iter().any(|a| a.id == o.id))
        .map(|(_, s)| s.clone())
        .collect()
}

/// Builds the shape of every object of a state, in order (each mesh decomposed once).
pub fn build_shapes(lib: &Library, state: &HeapState) -> Result<Vec<ObjectShape>, SimError> {
    state.objects.iter().map(|o| lib.build(&o.shape)).collect()
}
