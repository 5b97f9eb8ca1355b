//! Executing a push: a kinematic box shaped like the closed parallel-jaw gripper is lowered to
//! the push height at the start point, moved along the segment at a set speed, raised, and then
//! the heap settles again (paper §III-B: a push is a segment at constant height).
//!
//! The push height is the fingertips' height above the floor (bin frame, metres), as the core
//! plans it; the box spans `z .. z + pusher.height`, `pusher.thickness` along the push and
//! `pusher.width` across it. Walls are static colliders: an object pushed into a wall stops.
//!
//! The pusher is force-limited as a robot's controller is: it moves along the segment under
//! position control and stops where the contact force on it, averaged over
//! [`PushParams::force_window_steps`] steps as a force sensor's low-pass filter does, first
//! exceeds [`PushParams::max_force`] (the push is then reported as stalled and the pusher is
//! raised from there), so it cannot squeeze an object into a wall or the floor. Lowering is
//! guarded the same way, so the pusher cannot press an object under it into the floor. The average
//! keeps the one-step impulse of meeting a resting object at 20 cm/s (m v / dt, 4.8 N for
//! 0.1 kg) from stalling a push that would move its target freely.
//!
//! Contacts are tracked at every step of the motion: the first contact with each object, wall
//! or the floor, in which phase, at what travel along the push and where the fingertips were
//! ([`PushContact`]), so [`crate::validate`] can check the planner's promises in physics.

use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::heap::{settle_and_remove_lost, HeapReport};
use crate::objects::ObjectShape;
use crate::state::HeapState;
use crate::world::{SimParams, Touched, World};

/// A contact point at most this far apart (m) counts as a touch: rapier's solver leaves up to
/// `allowed_linear_error` (0.2 mm) of penetration, and its manifolds also hold speculative
/// points a little apart, which are not touches.
pub const TOUCH_DISTANCE: f32 = 0.0;

/// Which part of the pusher's motion a contact happened in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Going down at the start point to the push height.
    Lowering,
    /// Moving along the segment at the push height.
    Pushing,
    /// Going up from where the push stopped.
    Raising,
}

/// The pusher's first contact with one body.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PushContact {
    /// What it touched.
    pub body: Touched,
    /// In which phase.
    pub phase: Phase,
    /// Pusher travel along the push from the start point when it touched, metres (0 while
    /// lowering; the travel where the push stopped while raising).
    pub travel: f32,
    /// Fingertips (the pusher's bottom centre) when it touched, bin frame, metres.
    pub fingertips: [f32; 3],
}

/// How a push is executed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PushParams {
    /// Speed along the segment, m/s.
    pub speed: f32,
    /// Speed when lowering and raising, m/s.
    pub vertical_speed: f32,
    /// The pusher starts and ends this far above the higher of the wall tops and the heap, metres.
    pub clearance: f32,
    /// Friction of the pusher's surface.
    pub friction: f32,
    /// The pusher stops (the push stalls) when the net contact force on it exceeds this,
    /// newtons (averaged over `force_window_steps`).
    pub max_force: f32,
    /// Steps the contact force is averaged over before it is compared with `max_force`, at
    /// least 1.
    pub force_window_steps: usize,
    /// After a stall while pushing, back off along the push (at `speed`, at most
    /// `force_window_steps` steps, until the contact force is under a tenth of `max_force`)
    /// before raising, as a controller that stops on force does. Off by default: at the
    /// default 30 Hz contacts it changes no test's outcome, and it is what lets stiffer contacts
    /// stall a box against a wall without tipping it (README, "Contact stiffness and sinking").
    pub back_off_on_stall: bool,
    /// Physics settings.
    pub sim: SimParams,
}

impl Default for PushParams {
    /// 20 cm/s along the push (near quasi-static: a pushed object slides on about
    /// v^2 / (2 mu g) = 4 mm at mu = 0.5 after the pusher stops), 50 cm/s up and down, 1 cm
    /// above everything, friction 0.5, stopping above 5 N of contact force averaged over
    /// 33 ms.
    fn default() -> Self {
        Self {
            speed: 0.20,
            vertical_speed: 0.50,
            clearance: 0.01,
            friction: 0.5,
            // 5 N: a quarter of the YuMi smart gripper's rated 20 N grip force, the kind of
            // contact-force threshold a controller stops on; pushing a 10-object heap of 4-8 cm
            // objects (under 0.1 kg each, mu <= 0.9) takes under 5 N, and at 5 N a squeezed object
            // is pressed under 3 mm into a wall by rapier's compliant contacts.
            max_force: 5.0,
            // 8 steps = 33 ms at 240 Hz: a 30 Hz low-pass, as a wrist force sensor's
            // controller filters its signal before it acts on a threshold.
            force_window_steps: 8,
            back_off_on_stall: false,
            sim: SimParams::default(),
        }
    }
}

/// A push segment, bin frame, metres: fingertips at `start`, then moved to `end` (same z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Where the closed gripper is lowered to.
    pub start: [f32; 3],
    /// Where it stops before it is raised.
    pub end: [f32; 3],
}

impl From<&budge::PushAction> for Segment {
    fn from(p: &budge::PushAction) -> Self {
        Self {
            start: p.start,
            end: p.end,
        }
    }
}

/// What a push did.
#[derive(Clone, Debug, PartialEq)]
pub struct PushOutcome {
    /// The state after the push and settling (escaped or sunk objects removed).
    pub state: HeapState,
    /// Steps of the pusher's motion (lower, push, raise).
    pub motion_steps: usize,
    /// Settling after the pusher left: steps, escapes, objects still moving.
    pub report: HeapReport,
    /// Horizontal displacement of each object that stayed, (id, metres).
    pub displacement: Vec<(u32, f32)>,
    /// True when the pusher box's path crossed a wall (the wall does not stop the kinematic
    /// pusher; the core's clipped pushes should never do this).
    pub pusher_crossed_wall: bool,
    /// Where the fingertips stopped when the contact force exceeded the limit (the push
    /// stalled), bin frame, metres: along the segment, or at the start point above the push
    /// height when the pusher came down on an object while lowering; `None` when the push ran
    /// to its end.
    pub stalled_at: Option<[f32; 3]>,
    /// The first contact with each body the pusher touched, in the order they happened
    /// (bodies first touched at the same step in [`Touched`] order). Contacts are found by
    /// each step's collision detection, on the poses before that step's motion: to within
    /// one step of travel (`speed * dt`, 0.83 mm by default).
    pub contacts: Vec<PushContact>,
    /// Unit direction of the push in the floor plane (x, y); `[1, 0]` for a zero-length one.
    pub direction: [f32; 2],
    /// Horizontal displacement (x, y) of each object that stayed, after settling, metres.
    pub moved: Vec<(u32, [f32; 2])>,
    /// For each object the pusher touched (in [`Self::contacts`] order), the horizontal
    /// displacement (x, y) after settling of the object's material point the pusher's front
    /// face first touched (at the fingertips' height), metres: how far the pushed point moved,
    /// which a turning object's centre understates.
    pub touched_point_moved: Vec<(u32, [f32; 2])>,
    /// Smallest distance (m) from the pusher's floor footprint to the walls, over its path
    /// from the start to where it stopped (the bin is convex and the pusher translates, so
    /// both end poses bound it); negative when it reaches past a wall.
    pub wall_clearance: f32,
}

/// How an object moved relative to the push.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotionAlongPush {
    /// Displacement along the push direction, metres (negative: backwards).
    pub along: f32,
    /// Displacement across it (to the left of the push positive), metres.
    pub across: f32,
    /// Displacement along the push of the point the pusher first touched, metres (`None`
    /// when the pusher never touched the object).
    pub touched_point_along: Option<f32>,
}

impl PushOutcome {
    /// How object `id` moved along and across the push (`None` if it left the bin).
    pub fn motion_of(&self, id: u32) -> Option<MotionAlongPush> {
        let (_, [dx, dy]) = self.moved.iter().find(|(o, _)| *o == id)?;
        let [ux, uy] = self.direction;
        let touched_point_along = self
            .touched_point_moved
            .iter()
            .find(|(o, _)| *o == id)
            .map(|(_, [px, py])| px * ux + py * uy);
        Some(MotionAlongPush {
            along: dx * ux + dy * uy,
            across: -dx * uy + dy * ux,
            touched_point_along,
        })
    }

    /// The first contact with `body`, if the pusher touched it.
    pub fn first_contact_with(&self, body: Touched) -> Option<&PushContact> {
        self.contacts.iter().find(|c| c.body == body)
    }
}

/// Smallest distance from the footprint of a pusher (`half_along` x `half_across`, centred at
/// `centre`, facing `dir`) to the walls of `bin`, metres; negative outside.
fn footprint_wall_clearance(
    bin: &crate::state::BinSpec,
    centre: [f32; 2],
    dir: [f32; 2],
    half_along: f32,
    half_across: f32,
) -> f32 {
    // The footprint's reach along x and y from its centre.
    let rx = (dir[0] * half_along).abs() + (dir[1] * half_across).abs();
    let ry = (dir[1] * half_along).abs() + (dir[0] * half_across).abs();
    [
        centre[0] - rx - bin.min[0],
        bin.max[0] - centre[0] - rx,
        centre[1] - ry - bin.min[1],
        bin.max[1] - centre[1] - ry,
    ]
    .into_iter()
    .fold(f32::INFINITY, f32::min)
}

/// The pusher in a world: its body, heading and the first contacts recorded so far.
struct Pusher {
    body: RigidBodyHandle,
    yaw: f32,
    /// The push's start (x, y) and unit direction, for travel along it.
    start: [f32; 2],
    dir: [f32; 2],
    /// Half the pusher's height: centre height minus fingertip height.
    half_height: f32,
    /// Where the pusher's centre is now.
    centre: [f32; 3],
    contacts: Vec<PushContact>,
}

impl Pusher {
    /// One step toward centre `p`; the step's collision detection saw the pose before it,
    /// whose contacts are recorded as happening in `phase`.
    fn step_to(&mut self, world: &mut World, p: [f32; 3], phase: Phase) {
        world.set_kinematic_target(self.body, pose(p, self.yaw));
        world.step();
        let c = self.centre;
        let travel = (c[0] - self.start[0]) * self.dir[0] + (c[1] - self.start[1]) * self.dir[1];
        for body in world.touching(self.body, TOUCH_DISTANCE) {
            if self.contacts.iter().all(|k| k.body != body) {
                self.contacts.push(PushContact {
                    body,
                    phase,
                    travel,
                    fingertips: [c[0], c[1], c[2] - self.half_height],
                });
            }
        }
        self.centre = p;
    }

    /// Moves vertically to centre height `zc` at `speed` (m/s), the first step's contacts in
    /// `first` (the phase the pose before it belongs to), the rest in `phase`; returns the
    /// steps taken.
    fn vertical(
        &mut self,
        world: &mut World,
        zc: f32,
        speed: f32,
        first: Phase,
        phase: Phase,
    ) -> usize {
        let from = self.centre;
        let dt = world.params().dt;
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let n = (((zc - from[2]).abs() / (speed * dt)).ceil() as usize).max(1);
        for k in 1..=n {
            let t = k as f32 / n as f32;
            let p = [from[0], from[1], from[2] + t * (zc - from[2])];
            self.step_to(world, p, if k == 1 { first } else { phase });
        }
        n
    }
}

/// The controller's force threshold: the contact force on the pusher averaged over the last
/// `force_window_steps` steps, compared with `max_force`.
struct ForceLimit {
    window: usize,
    max_force: f32,
    forces: alloc::collections::VecDeque<f32>,
}

impl ForceLimit {
    fn new(params: &PushParams) -> Self {
        Self {
            window: params.force_window_steps,
            max_force: params.max_force,
            forces: alloc::collections::VecDeque::with_capacity(params.force_window_steps),
        }
    }

    /// Records one step's force; true when the average is over the limit.
    fn exceeded(&mut self, force: f32) -> bool {
        if self.forces.len() == self.window {
            self.forces.pop_front();
        }
        self.forces.push_back(force);
        #[allow(clippy::cast_precision_loss)] // a window of a few steps
        let mean = self.forces.iter().sum::<f32>() / self.forces.len() as f32;
        mean > self.max_force
    }
}

/// An object's pose as an isometry (bin frame).
fn object_pose(o: &crate::state::ObjectState) -> Isometry<Real> {
    let [x, y, z, w] = o.rotation;
    let rot =
        rapier3d::na::UnitQuaternion::new_normalize(rapier3d::na::Quaternion::new(w, x, y, z));
    Isometry::from_parts(o.translation.into(), rot)
}

fn pose(centre: [f32; 3], yaw: f32) -> Isometry<Real> {
    Isometry::new(
        vector![centre[0], centre[1], centre[2]],
        vector![0.0, 0.0, yaw],
    )
}

/// Runs `segment` with `pusher` on the heap `state` (whose shapes are `shapes`) and settles.
pub fn execute_push(
    state: &HeapState,
    shapes: &[ObjectShape],
    segment: Segment,
    pusher: &budge::Pusher,
    params: &PushParams,
) -> Result<PushOutcome, SimError> {
    let vals = segment.start.iter().chain(&segment.end);
    let dims = [pusher.width, pusher.thickness, pusher.height];
    let positive = |v: f32| v.is_finite() && v > 0.0;
    let ok = vals.into_iter().all(|v| v.is_finite())
        && dims.iter().all(|v| positive(*v))
        && positive(params.speed)
        && positive(params.vertical_speed)
        && params.clearance.is_finite()
        && params.clearance >= 0.0
        && positive(params.max_force)
        && params.force_window_steps >= 1;
    if !ok {
        return Err(SimError::InvalidParameter(format!(
            "push {segment:?} with pusher {pusher:?} and {params:?}: values must be finite, \
             pusher sizes, speeds, the force limit and its window positive"
        )));
    }
    if segment.start[2] < 0.0 {
        return Err(SimError::InvalidParameter(format!(
            "push height {} m is below the floor",
            segment.start[2]
        )));
    }
    let mut world = World::from_state(state, shapes, params.sim)?;
    let dt = params.sim.dt;
    let before: Vec<(u32, [f32; 3])> = state
        .objects
        .iter()
        .map(|o| (o.id, o.translation))
        .collect();

    let [sx, sy, z] = segment.start;
    let [ex, ey, _] = segment.end;
    let (dx, dy) = (ex - sx, ey - sy);
    let length = (dx * dx + dy * dy).sqrt();
    let (yaw, dir) = if length > 0.0 {
        (dy.atan2(dx), [dx / length, dy / length])
    } else {
        (0.0, [1.0, 0.0])
    };
    let half = [
        0.5 * pusher.thickness,
        0.5 * pusher.width,
        0.5 * pusher.height,
    ];
    let top = world
        .object_states()
        .iter()
        .map(|(_, a)| a.maxs.z)
        .fold(state.bin.wall_height, f32::max);
    // Centre heights: fingertips at z while pushing, fully above everything when travelling.
    let zc_push = z + half[2];
    let zc_high = (top + params.clearance + half[2]).max(zc_push);
    let high = [sx, sy, zc_high];
    let mut p = Pusher {
        body: world.add_kinematic_box(pose(high, yaw), half, params.friction),
        yaw,
        start: [sx, sy],
        dir,
        half_height: half[2],
        centre: high,
        contacts: Vec::new(),
    };

    // Lowering is a guarded move too: where the pusher comes down on an object, the contact
    // force stops it before it can press the object into the floor (the push then stalls at
    // the start point, above the push height).
    let mut force = ForceLimit::new(params);
    let mut stalled_at = None;
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let down = (((zc_high - zc_push) / (params.vertical_speed * dt)).ceil() as usize).max(1);
    let mut motion_steps = 0;
    for k in 1..=down {
        let t = k as f32 / down as f32;
        let to = [sx, sy, zc_high + t * (zc_push - zc_high)];
        p.step_to(&mut world, to, Phase::Lowering);
        motion_steps += 1;
        if force.exceeded(world.contact_force_on(p.body)) {
            stalled_at = Some([sx, sy, to[2] - half[2]]);
            break;
        }
    }
    // Along the segment under position control, stopping where the contact force on the
    // pusher first exceeds the limit. The first step's detection still sees the lowered pose.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let n = ((length / (params.speed * dt)).ceil() as usize).max(1);
    let mut first = Phase::Lowering;
    for k in 1..=n {
        if stalled_at.is_some() {
            break;
        }
        let t = k as f32 / n as f32;
        let to = [sx + t * dx, sy + t * dy, zc_push];
        p.step_to(&mut world, to, first);
        first = Phase::Pushing;
        motion_steps += 1;
        if force.exceeded(world.contact_force_on(p.body)) {
            stalled_at = Some([to[0], to[1], z]);
        }
    }
    let stop = p.centre;
    // A controller that stops on force backs off before it lifts (`back_off_on_stall`): the
    // pusher returns along the push at its speed, for at most the force window's steps, until
    // the contact force on it falls under a tenth of the limit, so raising does not drag up an
    // object still squeezed against it.
    if params.back_off_on_stall && stalled_at.is_some_and(|s| s[2] <= z) {
        for _ in 0..params.force_window_steps {
            let c = p.centre;
            let back = params.speed * dt;
            let to = [c[0] - back * dir[0], c[1] - back * dir[1], c[2]];
            p.step_to(&mut world, to, first);
            motion_steps += 1;
            if world.contact_force_on(p.body) < 0.1 * params.max_force {
                break;
            }
        }
    }
    // The first raising step's detection sees the pose where the push stopped.
    motion_steps += p.vertical(
        &mut world,
        zc_high,
        params.vertical_speed,
        first,
        Phase::Raising,
    );
    world.remove_body(p.body);

    let settled = settle_and_remove_lost(&mut world);
    let after = world.state();
    let moved: Vec<(u32, [f32; 2])> = after
        .objects
        .iter()
        .filter_map(|o| {
            let (_, p0) = before.iter().find(|(id, _)| *id == o.id)?;
            Some((o.id, [o.translation[0] - p0[0], o.translation[1] - p0[1]]))
        })
        .collect();
    let displacement = moved
        .iter()
        .map(|(id, [mx, my])| (*id, (mx * mx + my * my).sqrt()))
        .collect();
    let bin = state.bin;
    // The box's footprint reaches `r` from the segment: half thickness along, half width across.
    let r = half[0].max(half[1]);
    let below_top = z < bin.wall_height;
    let outside = |x: f32, y: f32| {
        x - r < bin.min[0] || x + r > bin.max[0] || y - r < bin.min[1] || y + r > bin.max[1]
    };
    let pusher_crossed_wall = below_top && (outside(sx, sy) || outside(ex, ey));
    let touched_point_moved = p
        .contacts
        .iter()
        .filter_map(|c| {
            let Touched::Object(id) = c.body else {
                return None;
            };
            let o0 = state.objects.iter().find(|o| o.id == id)?;
            let o1 = after.objects.iter().find(|o| o.id == id)?;
            let f = c.fingertips;
            let point = [f[0] + dir[0] * half[0], f[1] + dir[1] * half[0], f[2]];
            let moved = object_pose(o1) * (object_pose(o0).inverse() * Point::from(point));
            Some((id, [moved.x - point[0], moved.y - point[1]]))
        })
        .collect();
    let wall_clearance = [[sx, sy], [stop[0], stop[1]]]
        .into_iter()
        .map(|c| footprint_wall_clearance(&bin, c, dir, half[0], half[1]))
        .fold(f32::INFINITY, f32::min);
    Ok(PushOutcome {
        state: after,
        motion_steps,
        report: settled.report(
            state.objects.len(),
            state.objects.first().map_or(0.0, |o| o.friction),
        ),
        displacement,
        pusher_crossed_wall,
        stalled_at,
        contacts: p.contacts,
        direction: dir,
        moved,
        touched_point_moved,
        wall_clearance,
    })
}
