//! The pusher's motion: lowered at the start point, moved along the segment, optionally
//! backed off after a stall, held still, raised; each under the controller's force limit, with the first
//! contact with each body recorded ([`PushContact`]).

use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

use super::params::{PushParams, Segment};
use crate::world::{Touched, World};

/// A contact point at most this far apart (m) counts as a touch: rapier's solver leaves up to
/// `allowed_linear_error` (0.2 mm) of penetration, and its manifolds also hold speculative
/// points a little apart, which are not touches.
pub const TOUCH_DISTANCE: f32 = 0.0;

/// A contact carrying at least this force (N) at a stall is on the stall's load path
/// ([`super::PushOutcome::stall_path`]): a fifth of the default force limit, above the weight
/// a resting cm-sized object leans on a neighbour with.
pub const STALL_PATH_FORCE: f32 = 1.0;

/// Which part of the pusher's motion a contact happened in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Going down at the start point to the push height.
    Lowering,
    /// Moving along the segment at the push height, backing off and held still where it
    /// stopped.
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
        let window = params.force_window_steps * params.motion_dt_divisor;
        Self {
            window,
            max_force: params.max_force,
            forces: alloc::collections::VecDeque::with_capacity(window),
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

/// The pusher's pose: centre `centre`, turned `yaw` about z.
fn pose(centre: [f32; 3], yaw: f32) -> Isometry<Real> {
    Isometry::new(
        vector![centre[0], centre[1], centre[2]],
        vector![0.0, 0.0, yaw],
    )
}

/// What the pusher did in the world, before the heap settles again.
pub(super) struct Motion {
    /// Unit direction of the push in the floor plane (x, y); `[1, 0]` for a zero-length one.
    pub dir: [f32; 2],
    /// The pusher box's half extents: along the push, across it, up.
    pub half: [f32; 3],
    /// Steps of the motion (lower, push, back off, hold, raise).
    pub steps: usize,
    /// Where the fingertips stopped on a stall ([`super::PushOutcome::stalled_at`]).
    pub stalled_at: Option<[f32; 3]>,
    /// The pusher's centre where the push stopped, before backing off and raising.
    pub stop: [f32; 3],
    /// The first contact with each body, in the order they happened.
    pub contacts: Vec<PushContact>,
    /// Where the force went at a stall along the segment ([`super::PushOutcome::stall_path`]).
    pub stall_path: Vec<Touched>,
    /// The force on the pusher at that stall ([`super::PushOutcome::stall_force`]).
    pub stall_force: Option<[f32; 3]>,
}

/// Runs `segment` with `pusher` in `world` (whose walls are `wall_height` tall): the pusher
/// is added high above the heap, lowered, pushed, held, raised and removed.
pub(super) fn run(
    world: &mut World,
    wall_height: f32,
    segment: Segment,
    pusher: &budge::Pusher,
    params: &PushParams,
) -> Motion {
    #[allow(clippy::cast_precision_loss)] // a small divisor
    let dt = params.sim.dt / params.motion_dt_divisor as f32;
    world.set_dt(dt);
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
        .fold(wall_height, f32::max);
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
        p.step_to(world, to, Phase::Lowering);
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
    let mut stall_path = Vec::new();
    let mut stall_force = None;
    for k in 1..=n {
        if stalled_at.is_some() {
            break;
        }
        let t = k as f32 / n as f32;
        let to = [sx + t * dx, sy + t * dy, zc_push];
        p.step_to(world, to, first);
        first = Phase::Pushing;
        motion_steps += 1;
        if force.exceeded(world.contact_force_on(p.body)) {
            stalled_at = Some([to[0], to[1], z]);
            stall_path = world.load_path(p.body, STALL_PATH_FORCE);
            let f = world.contact_force_vector_on(p.body);
            stall_force = Some([
                f.x * dir[0] + f.y * dir[1],
                -f.x * dir[1] + f.y * dir[0],
                f.z,
            ]);
        }
    }
    let stop = p.centre;
    // A controller that stops on force backs off before it lifts (`back_off_on_stall`): the
    // pusher returns along the push at its speed, for at most the force window's steps, until
    // the contact force on it falls under a tenth of the limit, so raising does not drag up an
    // object still squeezed against it.
    if params.back_off_on_stall && stalled_at.is_some_and(|s| s[2] <= z) {
        for _ in 0..params.force_window_steps * params.motion_dt_divisor {
            let c = p.centre;
            let back = params.speed * dt;
            let to = [c[0] - back * dir[0], c[1] - back * dir[1], c[2]];
            p.step_to(world, to, first);
            motion_steps += 1;
            if world.contact_force_on(p.body) < 0.1 * params.max_force {
                break;
            }
        }
    }
    // Held still at the segment's end before raising (a stalled pusher is raised at once: the
    // controller stopped on force); the first raising step's detection sees this pose too.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let hold = (params.hold_before_raise / dt).round() as usize;
    for _ in 0..if stalled_at.is_none() { hold } else { 0 } {
        let c = p.centre;
        p.step_to(world, c, first);
        motion_steps += 1;
    }
    motion_steps += p.vertical(world, zc_high, params.vertical_speed, first, Phase::Raising);
    world.remove_body(p.body);
    world.set_dt(params.sim.dt);
    Motion {
        dir,
        half,
        steps: motion_steps,
        stalled_at,
        stop,
        contacts: p.contacts,
        stall_path,
        stall_force,
    }
}
