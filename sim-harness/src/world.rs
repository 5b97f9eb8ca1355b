//! The rapier world: static floor and walls, one dynamic body per object, stepping and settling.
//!
//! Solver settings (checked on this machine for cm-sized objects being pushed): Coulomb friction,
//! dt = 1/240 s, 10 solver iterations, 0.2 mm allowed penetration. rapier is built with
//! `enhanced-determinism`, so a world built from the same state steps to the same bits.
//!
//! Sleeping: an object below the rest speeds for `sleep_time` is put to sleep by rapier (with
//! its whole contact island) and costs nothing until something moving touches it. rapier's
//! defaults (0.4 m/s for 2 s) suit metre-sized bodies; these suit cm-sized ones and more than
//! halve the cost of a heap and a push (`benches/heap_push.rs`).

use rapier3d::prelude::*;

use crate::error::SimError;
use crate::objects::ObjectShape;
use crate::state::{BinSpec, HeapState, ObjectState};

/// Physics settings. Defaults as stated in the module doc.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimParams {
    /// Time step, seconds.
    pub dt: f32,
    /// Solver iterations per step.
    pub solver_iterations: usize,
    /// Penetration the solver leaves uncorrected, metres.
    pub allowed_linear_error: f32,
    /// Gravity along -z, m/s^2.
    pub gravity: f32,
    /// Friction of floor and walls (combined with an object's by averaging).
    pub bin_friction: f32,
    /// An object is at rest below this speed, m/s ...
    pub rest_linear_speed: f32,
    /// ... and this angular speed, rad/s.
    pub rest_angular_speed: f32,
    /// Settled: every object at rest (or asleep) for this many consecutive steps.
    pub rest_steps: usize,
    /// Also settled: over a window of this many steps, every object that moved above the rest
    /// speeds stayed within `still_tolerance` of where it was at the window's start (then
    /// those objects are put to sleep in place). 0 turns the rule off.
    pub still_window_steps: usize,
    /// Largest displacement of any point of an object over a still window, metres (bounded by
    /// its centre's displacement plus its rotation angle times its bounding radius).
    pub still_tolerance: f32,
    /// Cap on steps when settling, after which objects still moving are reported.
    pub max_settle_steps: usize,
    /// Seconds an object must stay below the rest speeds before it is put to sleep;
    /// `f32::INFINITY` never sleeps.
    pub sleep_time: f32,
}

impl Default for SimParams {
    fn default() -> Self {
        Self {
            dt: 1.0 / 240.0,
            solver_iterations: 10,
            allowed_linear_error: 2e-4,
            gravity: 9.81,
            bin_friction: 0.5,
            rest_linear_speed: 1e-2,
            rest_angular_speed: 1e-1,
            rest_steps: 12,
            // 0.25 s and 1 mm: a body rocking in place in a sub-millimetre limit cycle of the
            // soft contacts (held-out meshes, see the README) is at rest; a push, a slide or a
            // topple moves more than 1 mm in 0.25 s.
            still_window_steps: 60,
            still_tolerance: 1e-3,
            max_settle_steps: 240 * 6,
            // 60 steps: long enough that an object balanced on an edge starts to tip before it
            // could sleep (0.1 s changed no heap's outcome but is within 2x of a tip's onset).
            sleep_time: 0.25,
        }
    }
}

impl SimParams {
    /// Checks ranges (positive time step and thresholds, at least one iteration).
    pub fn check(&self) -> Result<(), SimError> {
        let pos = |v: f32| v.is_finite() && v > 0.0;
        if pos(self.dt)
            && self.dt <= 0.05
            && self.solver_iterations >= 1
            && pos(self.allowed_linear_error)
            && self.gravity.is_finite()
            && self.bin_friction.is_finite()
            && self.bin_friction >= 0.0
            && pos(self.rest_linear_speed)
            && pos(self.rest_angular_speed)
            && self.sleep_time > 0.0
            && pos(self.still_tolerance)
        {
            Ok(())
        } else {
            Err(SimError::InvalidParameter(format!(
                "{self:?}: dt must be in (0, 0.05] s, iterations >= 1, thresholds and sleep time > 0"
            )))
        }
    }

    fn integration(&self) -> IntegrationParameters {
        IntegrationParameters {
            dt: self.dt,
            num_solver_iterations: self.solver_iterations,
            normalized_allowed_linear_error: self.allowed_linear_error,
            friction_model: FrictionModel::Coulomb,
            ..IntegrationParameters::default()
        }
    }
}

/// A live simulation of one heap.
pub struct World {
    params: SimParams,
    integration: IntegrationParameters,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad_phase: DefaultBroadPhase,
    narrow_phase: NarrowPhase,
    /// Rigid bodies (objects, bin, pusher).
    pub(crate) bodies: RigidBodySet,
    /// Colliders.
    pub(crate) colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    ccd: CCDSolver,
    bin: BinSpec,
    seed: u64,
    /// The heap's friction, carried from the state it was built from to the states it gives.
    friction: Option<f32>,
    /// Per object: its saved state (shape, material) and its body.
    objects: Vec<(ObjectState, RigidBodyHandle)>,
    /// Where the objects' meshes came from, carried into every state taken.
    mesh_source: Option<crate::state::MeshSource>,
    /// The floor's and the walls' colliders, in [`bin_boxes`] order.
    bin_colliders: Vec<(ColliderHandle, BinPart)>,
    steps: usize,
}

/// A part of the bin a body can touch.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum BinPart {
    /// The floor (z = 0).
    Floor,
    /// The wall at x = `bin.min[0]`.
    WallMinX,
    /// The wall at x = `bin.max[0]`.
    WallMaxX,
    /// The wall at y = `bin.min[1]`.
    WallMinY,
    /// The wall at y = `bin.max[1]`.
    WallMaxY,
}

impl BinPart {
    /// The parts in [`bin_boxes`] order.
    pub const ALL: [Self; 5] = [
        Self::Floor,
        Self::WallMinX,
        Self::WallMaxX,
        Self::WallMinY,
        Self::WallMaxY,
    ];

    /// A short name (`floor`, `wall x min`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Self::Floor => "floor",
            Self::WallMinX => "wall x min",
            Self::WallMaxX => "wall x max",
            Self::WallMinY => "wall y min",
            Self::WallMaxY => "wall y max",
        }
    }
}

/// What a body touches: an object (by id) or a part of the bin.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum Touched {
    /// The object with this id.
    Object(u32),
    /// The floor or a wall.
    Bin(BinPart),
}

impl core::fmt::Debug for World {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("World")
            .field("objects", &self.objects.len())
            .field("steps", &self.steps)
            .finish_non_exhaustive()
    }
}

/// Result of settling.
#[derive(Clone, Debug, PartialEq)]
pub struct Settled {
    /// Steps taken.
    pub steps: usize,
    /// True when every object came to rest before the cap.
    pub at_rest: bool,
    /// Ids of the objects above the rest speeds in the final window before the cap, sorted.
    pub moving: Vec<u32>,
    /// Ids of the objects that settled by the still-window rule (moving, but in place) and
    /// were put to sleep, sorted; empty when every object came to rest by its speeds.
    pub stilled: Vec<u32>,
}

/// The still-window rule's bookkeeping: each object's pose at the window's start, the largest
/// displacement since, and whether it moved above the rest speeds in the window.
struct StillWindow {
    steps: usize,
    anchors: Vec<(Isometry<Real>, f32)>,
    max_shift: Vec<f32>,
    moved: Vec<bool>,
}

impl StillWindow {
    fn new(w: &World) -> Self {
        let mut s = Self {
            steps: 0,
            anchors: Vec::new(),
            max_shift: Vec::new(),
            moved: Vec::new(),
        };
        s.restart(w);
        s
    }

    fn restart(&mut self, w: &World) {
        self.steps = 0;
        self.anchors = w
            .objects
            .iter()
            .map(|(_, h)| {
                w.bodies.get(*h).map_or((Isometry::identity(), 0.0), |b| {
                    let mut aabb = Aabb::new_invalid();
                    for c in b.colliders() {
                        if let Some(c) = w.colliders.get(*c) {
                            aabb.merge(&c.compute_aabb());
                        }
                    }
                    let t = b.position().translation.vector;
                    let radius = (aabb.maxs.coords - t)
                        .abs()
                        .sup(&(t - aabb.mins.coords).abs())
                        .norm();
                    (*b.position(), radius)
                })
            })
            .collect();
        self.max_shift = vec![0.0; w.objects.len()];
        self.moved = vec![false; w.objects.len()];
    }

    /// Records one step; at the end of a window, the ids of the objects that moved but stayed
    /// in place when every object that moved did (else starts a new window).
    fn observe(&mut self, w: &World, moving: &[u32]) -> Option<Vec<u32>> {
        let window = w.params.still_window_steps;
        if window == 0 {
            return None;
        }
        for (k, (o, h)) in w.objects.iter().enumerate() {
            let (Some(b), Some((anchor, radius))) = (w.bodies.get(*h), self.anchors.get(k)) else {
                continue;
            };
            let p = b.position();
            let shift = (p.translation.vector - anchor.translation.vector).norm()
                + (anchor.rotation.inverse() * p.rotation).angle() * radius;
            self.max_shift[k] = self.max_shift[k].max(shift);
            if moving.contains(&o.id) {
                self.moved[k] = true;
            }
        }
        self.steps += 1;
        if self.steps < window {
            return None;
        }
        let tol = w.params.still_tolerance;
        let in_place = (0..self.moved.len()).all(|k| !self.moved[k] || self.max_shift[k] <= tol);
        let stilled: Vec<u32> = w
            .objects
            .iter()
            .zip(&self.moved)
            .filter(|(_, m)| **m)
            .map(|((o, _), _)| o.id)
            .collect();
        if in_place && !stilled.is_empty() {
            let mut stilled = stilled;
            stilled.sort_unstable();
            return Some(stilled);
        }
        self.restart(w);
        None
    }
}

impl World {
    /// An empty bin.
    pub fn new(bin: BinSpec, seed: u64, params: SimParams) -> Result<Self, SimError> {
        bin.check().map_err(SimError::InvalidParameter)?;
        params.check()?;
        let mut w = Self {
            params,
            integration: params.integration(),
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad_phase: DefaultBroadPhase::new(),
            narrow_phase: NarrowPhase::new(),
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            ccd: CCDSolver::new(),
            bin,
            seed,
            friction: None,
            objects: Vec::new(),
            mesh_source: None,
            bin_colliders: Vec::with_capacity(BinPart::ALL.len()),
            steps: 0,
        };
        for ((iso, half), part) in bin_boxes(&bin).into_iter().zip(BinPart::ALL) {
            let c = ColliderBuilder::cuboid(half[0], half[1], half[2])
                .position(iso)
                .friction(params.bin_friction)
                .build();
            let h = w.colliders.insert(c);
            w.bin_colliders.push((h, part));
        }
        Ok(w)
    }

    /// A world holding `state`, with `shapes[i]` the built shape of `state.objects[i]`.
    pub fn from_state(
        state: &HeapState,
        shapes: &[ObjectShape],
        params: SimParams,
    ) -> Result<Self, SimError> {
        state.check().map_err(SimError::InvalidParameter)?;
        if shapes.len() != state.objects.len() {
            return Err(SimError::InvalidParameter(format!(
                "{} shapes for {} objects",
                shapes.len(),
                state.objects.len()
            )));
        }
        let mut w = Self::new(state.bin, state.seed, params)?;
        w.friction = state.friction;
        w.mesh_source.clone_from(&state.mesh_source);
        for (o, s) in state.objects.iter().zip(shapes) {
            w.add_object(o.clone(), s)?;
        }
        Ok(w)
    }

    /// Adds a dynamic object at its saved pose and velocity.
    pub fn add_object(&mut self, o: ObjectState, shape: &ObjectShape) -> Result<(), SimError> {
        let q = o.rotation;
        let rot = rapier3d::na::UnitQuaternion::new_normalize(rapier3d::na::Quaternion::new(
            q[3], q[0], q[1], q[2],
        ));
        let iso = Isometry::from_parts(o.translation.into(), rot);
        let mut body = RigidBodyBuilder::dynamic()
            .pose(iso)
            .linvel(o.linvel.into())
            .angvel(o.angvel.into())
            .sleeping(o.asleep)
            .build();
        let activation = body.activation_mut();
        activation.normalized_linear_threshold = self.params.rest_linear_speed;
        activation.angular_threshold = self.params.rest_angular_speed;
        activation.time_until_sleep = self.params.sleep_time;
        let h = self.bodies.insert(body);
        for (iso, part) in &shape.parts {
            let c = ColliderBuilder::new(part.clone())
                .position(*iso)
                .density(o.density)
                .friction(o.friction)
                .build();
            self.colliders.insert_with_parent(c, h, &mut self.bodies);
        }
        self.objects.push((o, h));
        Ok(())
    }

    /// Inserts a kinematic (position-based) body with one cuboid collider of these half extents.
    /// Its contacts with the floor and walls are detected too (never solved: neither body
    /// moves under them), so [`World::touching`] can report them.
    pub(crate) fn add_kinematic_box(
        &mut self,
        pose: Isometry<Real>,
        half: [f32; 3],
        friction: f32,
    ) -> RigidBodyHandle {
        let body = RigidBodyBuilder::kinematic_position_based()
            .pose(pose)
            .build();
        let h = self.bodies.insert(body);
        let c = ColliderBuilder::cuboid(half[0], half[1], half[2])
            .friction(friction)
            .active_collision_types(
                ActiveCollisionTypes::default() | ActiveCollisionTypes::KINEMATIC_FIXED,
            )
            .build();
        self.colliders.insert_with_parent(c, h, &mut self.bodies);
        h
    }

    /// The magnitude of the net contact force on a body's colliders during the last step,
    /// newtons (the solver's contact impulses over the time step).
    pub(crate) fn contact_force_on(&self, h: RigidBodyHandle) -> f32 {
        let Some(b) = self.bodies.get(h) else {
            return 0.0;
        };
        let mut impulse = Vector::zeros();
        for c in b.colliders() {
            for pair in self.narrow_phase.contact_pairs_with(*c) {
                // The pair's impulse acts on its second collider; flip it when that is not `c`.
                let sign = if pair.collider2 == *c { 1.0 } else { -1.0 };
                impulse += pair.total_impulse() * sign;
            }
        }
        impulse.norm() / self.params.dt
    }

    /// What the colliders of body `h` touched at the last step's collision detection (which
    /// runs on the poses before that step's motion): every object or bin part with a contact
    /// point at a distance of at most `within` metres (0: touching or overlapping), sorted.
    pub(crate) fn touching(&self, h: RigidBodyHandle, within: f32) -> Vec<Touched> {
        let Some(b) = self.bodies.get(h) else {
            return Vec::new();
        };
        let mut out = Vec::new();
        for c in b.colliders() {
            for pair in self.narrow_phase.contact_pairs_with(*c) {
                let close = pair
                    .manifolds
                    .iter()
                    .any(|m| m.points.iter().any(|p| p.dist <= within));
                if !close {
                    continue;
                }
                let other = if pair.collider1 == *c {
                    pair.collider2
                } else {
                    pair.collider1
                };
                if let Some(t) = self.touched_by_collider(other) {
                    out.push(t);
                }
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// The object or bin part a collider belongs to.
    fn touched_by_collider(&self, c: ColliderHandle) -> Option<Touched> {
        if let Some((_, part)) = self.bin_colliders.iter().find(|(h, _)| *h == c) {
            return Some(Touched::Bin(*part));
        }
        let parent = self.colliders.get(c)?.parent()?;
        self.objects
            .iter()
            .find(|(_, h)| *h == parent)
            .map(|(o, _)| Touched::Object(o.id))
    }

    /// Removes a body and its colliders.
    pub(crate) fn remove_body(&mut self, h: RigidBodyHandle) {
        self.bodies.remove(
            h,
            &mut self.islands,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            true,
        );
    }

    /// Sets the pose a kinematic body reaches at the end of the next step.
    pub(crate) fn set_kinematic_target(&mut self, h: RigidBodyHandle, pose: Isometry<Real>) {
        if let Some(b) = self.bodies.get_mut(h) {
            b.set_next_kinematic_position(pose);
        }
    }

    /// Records where the objects' meshes came from (carried into [`World::state`]).
    pub fn set_mesh_source(&mut self, source: Option<crate::state::MeshSource>) {
        self.mesh_source = source;
    }

    /// The physics settings.
    pub fn params(&self) -> &SimParams {
        &self.params
    }

    /// The bin.
    pub fn bin(&self) -> &BinSpec {
        &self.bin
    }

    /// Steps taken since the world was built.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// One time step.
    pub fn step(&mut self) {
        let gravity = vector![0.0, 0.0, -self.params.gravity];
        self.pipeline.step(
            &gravity,
            &self.integration,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.ccd,
            &(),
            &(),
        );
        self.steps += 1;
    }

    fn moving_ids(&self) -> Vec<u32> {
        self.objects
            .iter()
            .filter(|(_, h)| {
                self.bodies.get(*h).is_some_and(|b| {
                    !b.is_sleeping()
                        && (b.linvel().norm() >= self.params.rest_linear_speed
                            || b.angvel().norm() >= self.params.rest_angular_speed)
                })
            })
            .map(|(o, _)| o.id)
            .collect()
    }

    /// Steps until every object has been at rest for `rest_steps` consecutive steps, or until
    /// over a still window every object that moved stayed within the still tolerance (those
    /// objects are then put to sleep where they are, velocities zeroed), or the cap.
    /// At the cap, `moving` names every object that was above the rest speeds in any of the
    /// last `rest_steps` steps (the window that would have had to be quiet), not only at the
    /// last step, so an object hovering around a threshold is named too.
    pub fn settle(&mut self) -> Settled {
        let start = self.steps;
        let window = self.params.rest_steps.max(1);
        let mut recent: alloc::collections::VecDeque<Vec<u32>> =
            alloc::collections::VecDeque::with_capacity(window);
        let mut still = StillWindow::new(self);
        let mut quiet = 0;
        while self.steps - start < self.params.max_settle_steps {
            self.step();
            let moving = self.moving_ids();
            if moving.is_empty() {
                quiet += 1;
                if quiet >= self.params.rest_steps {
                    return Settled {
                        steps: self.steps - start,
                        at_rest: true,
                        moving: Vec::new(),
                        stilled: Vec::new(),
                    };
                }
            } else {
                quiet = 0;
            }
            if let Some(stilled) = still.observe(self, &moving) {
                for (o, h) in &self.objects {
                    if stilled.contains(&o.id) {
                        if let Some(b) = self.bodies.get_mut(*h) {
                            b.sleep();
                        }
                    }
                }
                return Settled {
                    steps: self.steps - start,
                    at_rest: true,
                    moving: Vec::new(),
                    stilled,
                };
            }
            if recent.len() == window {
                recent.pop_front();
            }
            recent.push_back(moving);
        }
        let mut moving: Vec<u32> = recent.into_iter().flatten().collect();
        moving.sort_unstable();
        moving.dedup();
        Settled {
            steps: self.steps - start,
            at_rest: false,
            moving,
            stilled: Vec::new(),
        }
    }

    /// Current pose of each object, in id order: (state with the live pose and velocity,
    /// world-frame AABB of its collider).
    pub fn object_states(&self) -> Vec<(ObjectState, Aabb)> {
        let mut out = Vec::with_capacity(self.objects.len());
        for (o, h) in &self.objects {
            let Some(b) = self.bodies.get(*h) else {
                continue;
            };
            let mut s = o.clone();
            let p = b.position();
            s.translation = [p.translation.x, p.translation.y, p.translation.z];
            let q = p.rotation.quaternion();
            s.rotation = [q.i, q.j, q.k, q.w];
            s.linvel = [b.linvel().x, b.linvel().y, b.linvel().z];
            s.angvel = [b.angvel().x, b.angvel().y, b.angvel().z];
            s.asleep = b.is_sleeping();
            let mut aabb = Aabb::new_invalid();
            for c in b.colliders() {
                if let Some(c) = self.colliders.get(*c) {
                    aabb.merge(&c.compute_aabb());
                }
            }
            out.push((s, aabb));
        }
        out
    }

    /// The heap as a state value (every object still in the world).
    pub fn state(&self) -> HeapState {
        let mut s = HeapState::new(self.bin, self.seed);
        s.friction = self.friction;
        s.mesh_source.clone_from(&self.mesh_source);
        s.objects = self.object_states().into_iter().map(|(o, _)| o).collect();
        s
    }

    /// Mass (kg) and centre of mass (bin frame, metres) of an object's body.
    pub fn mass_properties(&self, id: u32) -> Option<(f32, [f32; 3])> {
        let (_, h) = self.objects.iter().find(|(o, _)| o.id == id)?;
        let b = self.bodies.get(*h)?;
        let c = b.center_of_mass();
        Some((b.mass(), [c.x, c.y, c.z]))
    }

    /// Removes the objects with these ids (escaped ones), returning how many went.
    pub fn remove_objects(&mut self, ids: &[u32]) -> usize {
        let (gone, keep): (Vec<_>, Vec<_>) = self
            .objects
            .drain(..)
            .partition(|(o, _)| ids.contains(&o.id));
        self.objects = keep;
        let n = gone.len();
        for (_, h) in gone {
            self.remove_body(h);
        }
        n
    }
}

/// Floor and four walls as (pose, half extents), bin frame. The floor's top face is z = 0.
pub fn bin_boxes(bin: &BinSpec) -> Vec<(Isometry<Real>, [f32; 3])> {
    let [x0, y0] = bin.min;
    let [x1, y1] = bin.max;
    let t = bin.wall_thickness;
    let h = bin.wall_height;
    let cx = 0.5 * (x0 + x1);
    let cy = 0.5 * (y0 + y1);
    let hx = 0.5 * (x1 - x0) + t;
    let hy = 0.5 * (y1 - y0) + t;
    let floor_half = 0.05;
    vec![
        (
            Isometry::translation(cx, cy, -floor_half),
            [hx, hy, floor_half],
        ),
        (
            Isometry::translation(x0 - 0.5 * t, cy, 0.5 * h),
            [0.5 * t, hy, 0.5 * h],
        ),
        (
            Isometry::translation(x1 + 0.5 * t, cy, 0.5 * h),
            [0.5 * t, hy, 0.5 * h],
        ),
        (
            Isometry::translation(cx, y0 - 0.5 * t, 0.5 * h),
            [hx, 0.5 * t, 0.5 * h],
        ),
        (
            Isometry::translation(cx, y1 + 0.5 * t, 0.5 * h),
            [hx, 0.5 * t, 0.5 * h],
        ),
    ]
}
