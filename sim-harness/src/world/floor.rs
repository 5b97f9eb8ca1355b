//! The floor's contact stiffness.
//!
//! rapier's contact softness is a spring relative to each contact's effective mass (stiffness
//! m_eff (2 pi f)^2 at the contacts' natural frequency f; the constraint's regularisation is
//! scaled by its projected mass), so the depth a contact rests at is its load over its
//! effective mass, not over the body's. Two things make that depth large where a real floor,
//! whose stiffness does not depend on what stands on it, would not give way:
//!
//! - **Load.** A body carrying others presses on the floor with more than its weight: a 5 g
//!   tile under a 100 g cube rests 2.5 mm deep, and light objects at the bottom of a heap are
//!   lost through the floor.
//! - **Lever.** A contact far from the centre of mass of a body with little inertia about it
//!   has an effective mass m / (1 + m (r x n)' I^-1 (r x n)) below the body's (a thin rod on
//!   its two ends has a quarter of its mass at each), so where the penetration passes the
//!   allowed error it is corrected more slowly. At rest under its own weight alone a body
//!   stays within the allowed error whatever its lever (a 7.6 g body, a 20 mm block on two
//!   legs 36-40 mm out, rests 0.14 mm deep with or without the stiffening), so this part acts
//!   only on contacts past it: bodies landing, rocking, pushed or loaded.
//!
//! [`FloorContacts`] gives every body's floor contacts together the stiffness of its whole mass
//! carrying the load on it, shared equally: each of a body's n floor contacts is made
//! (1 + load / weight) (m / m_eff) / n times stiffer, never less stiff than rapier's, by scaling
//! the penetration the solver corrects (past the allowed error), since rapier's correcting
//! velocity is proportional to it. A cube flat on the floor (four corners, m / m_eff = 4 at
//! each) keeps rapier's own softness; so do contacts between objects and with the walls. The
//! same hook scales the pusher's contacts' corrected penetration by
//! `SimParams::pusher_stiffening` (1, rapier's own, by default), and with
//! `SimParams::pusher_level_normals` (on by default) turns the pusher's mostly vertical
//! normals with objects level while it pushes, and with `SimParams::pusher_free_raise` (on by
//! default) drops them while it rises. The load is what the other
//! bodies (objects, the pusher) press a body down with at the last step; the floor's own
//! force on it is left out on purpose, so a body bouncing or rocking on the floor is never
//! stiffened by its own impacts (a version that used it kept
//! held-out mesh 926 rocking until the cap). n counts all of the body's solver contacts with
//! the floor at the last step, speculative ones (within the prediction distance, not touching)
//! included. Held-out mesh 954 alone on the floor rests up to 3 mm deep at a contact neither
//! the load nor the lever explains (sim README, "Contact stiffness and sinking").

use rapier3d::prelude::*;

/// A pusher-object normal whose vertical part exceeds this (the sine of its angle above
/// level) is turned level while the pusher moves level: 37 degrees. At 45 degrees the
/// hook missed stalls on the fingers' bottom edge over a piece sloping 37-45 degrees, which
/// pybullet 3.2.7 carries from the same states (seen heaps 674, 722, 743; VALIDATE.md);
/// 0.6 moves no verdict of the stall reference away from pybullet's, 0.5 moves one.
const LEVEL_NORMAL_MIN_VERTICAL: f32 = 0.6;

/// The physics hook that stiffens bodies' floor contacts (see the module doc).
pub(super) struct FloorContacts {
    /// The floor's collider.
    pub floor: ColliderHandle,
    /// Penetration the solver leaves uncorrected (rapier's allowed linear error), metres.
    pub allowed_error: f32,
    /// Largest stiffening factor; 1 turns the stiffening off.
    pub max_factor: f32,
    /// The pusher's collider, while there is one.
    pub pusher: Option<ColliderHandle>,
    /// Stiffening factor of the pusher's contacts; 1 leaves them as rapier makes them.
    pub pusher_factor: f32,
    /// Turn the pusher's mostly vertical contact normals with objects horizontal while it
    /// moves level (`SimParams::pusher_level_normals`).
    pub pusher_level: bool,
    /// Drop the pusher's contacts with objects while it rises straight up
    /// (`SimParams::pusher_free_raise`).
    pub pusher_free_raise: bool,
    /// Each dynamic body touching the floor at the last step: its load factor 1 + load /
    /// weight and how many floor contacts it had (every other body has factor 1 and none).
    bodies: Vec<FloorBody>,
}

/// A body's floor contacts at the last step.
#[derive(Clone, Copy, Debug)]
struct FloorBody {
    handle: RigidBodyHandle,
    load_factor: f32,
    contacts: usize,
}

impl FloorContacts {
    /// The hook for `floor`, doing nothing until [`FloorContacts::update`] finds a body on it.
    pub fn new(
        floor: ColliderHandle,
        allowed_error: f32,
        max_factor: f32,
        pusher_factor: f32,
        pusher_level: bool,
        pusher_free_raise: bool,
    ) -> Self {
        Self {
            floor,
            allowed_error,
            max_factor,
            pusher: None,
            pusher_factor,
            pusher_level,
            pusher_free_raise,
            bodies: Vec::new(),
        }
    }

    /// True when the stiffening can act.
    pub fn enabled(&self) -> bool {
        self.max_factor > 1.0
    }

    /// Records, for each dynamic body touching the floor during the last step (`dt` seconds
    /// long), its floor contacts and its load factor: 1 + the downward part of the normal
    /// contact forces of everything else it touches (objects, the pusher; not the floor) over
    /// its weight under `gravity` m/s^2.
    pub fn update(
        &mut self,
        narrow_phase: &NarrowPhase,
        colliders: &ColliderSet,
        bodies: &RigidBodySet,
        dt: f32,
        gravity: f32,
    ) {
        self.bodies.clear();
        if !self.enabled() {
            return;
        }
        for pair in narrow_phase.contact_pairs_with(self.floor) {
            let other = if pair.collider1 == self.floor {
                pair.collider2
            } else {
                pair.collider1
            };
            let Some(h) = colliders.get(other).and_then(Collider::parent) else {
                continue;
            };
            let Some(body) = bodies.get(h) else {
                continue;
            };
            let weight = body.mass() * gravity;
            let has_weight = weight.is_finite() && weight > 0.0;
            if !body.is_dynamic() || !has_weight || self.bodies.iter().any(|b| b.handle == h) {
                continue;
            }
            let mut down = 0.0;
            let mut contacts = 0;
            for c in body.colliders() {
                for p in narrow_phase.contact_pairs_with(*c) {
                    if p.collider1 == self.floor || p.collider2 == self.floor {
                        contacts += p
                            .manifolds
                            .iter()
                            .map(|m| m.data.solver_contacts.len())
                            .sum::<usize>();
                        continue;
                    }
                    // A pair's normal impulse acts on its second collider.
                    let sign = if p.collider2 == *c { 1.0 } else { -1.0 };
                    down -= sign * p.total_impulse().z;
                }
            }
            let load = (down / dt).max(0.0);
            self.bodies.push(FloorBody {
                handle: h,
                load_factor: 1.0 + load / weight,
                contacts,
            });
        }
    }
}

impl FloorContacts {
    /// This step's motion of the pusher in a pusher-object manifold (its kinematic target less
    /// its pose now) and whether the pusher is the first collider; `None` when the other body
    /// is not a dynamic object.
    fn pusher_motion(&self, context: &ContactModificationContext) -> Option<(Vector<Real>, bool)> {
        let pusher_first = Some(context.collider1) == self.pusher;
        let (pusher, other) = if pusher_first {
            (context.rigid_body1, context.rigid_body2)
        } else {
            (context.rigid_body2, context.rigid_body1)
        };
        let dynamic = other
            .and_then(|h| context.bodies.get(h))
            .is_some_and(RigidBody::is_dynamic);
        let v = pusher
            .and_then(|h| context.bodies.get(h))
            .map(|b| b.next_position().translation.vector - b.position().translation.vector)?;
        dynamic.then_some((v, pusher_first))
    }

    /// A pusher-object manifold's normal, when steeper than 37 degrees above level
    /// ([`LEVEL_NORMAL_MIN_VERTICAL`]) while the pusher moves level (`v`), turned into the
    /// pusher's horizontal direction of motion (the normal points from the first collider to
    /// the second): the fingers' bottom face over a piece of the target drives it along, as a
    /// rigid finger over a rigid floor does, instead of pressing it into the floor
    /// (`SimParams::pusher_level_normals`).
    fn level_pusher_normal(
        context: &mut ContactModificationContext,
        v: Vector<Real>,
        pusher_first: bool,
    ) {
        let level = vector![v.x, v.y, 0.0];
        let speed = level.norm();
        // Lowering and raising keep rapier's normals (the guarded descent stops on them).
        if speed <= 0.0
            || v.z.abs() > 1e-3 * speed
            || context.normal.z.abs() <= LEVEL_NORMAL_MIN_VERTICAL
        {
            return;
        }
        let along = level / speed;
        *context.normal = if pusher_first { along } else { -along };
    }

    /// Whether the pusher's step `v` is straight up (raising): any horizontal part under a
    /// thousandth of the vertical one.
    fn rises(v: Vector<Real>) -> bool {
        v.z > 0.0 && vector![v.x, v.y, 0.0].norm() <= 1e-3 * v.z
    }
}

impl PhysicsHooks for FloorContacts {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        if self.pusher.is_some()
            && (Some(context.collider1) == self.pusher || Some(context.collider2) == self.pusher)
        {
            for contact in context.solver_contacts.iter_mut() {
                let excess = contact.dist + self.allowed_error;
                if excess < 0.0 {
                    contact.dist = self.pusher_factor * excess - self.allowed_error;
                }
            }
            let Some((v, pusher_first)) = self.pusher_motion(context) else {
                return;
            };
            if self.pusher_free_raise && Self::rises(v) {
                context.solver_contacts.clear();
            } else if self.pusher_level {
                Self::level_pusher_normal(context, v, pusher_first);
            }
            return;
        }
        let handle = if context.collider1 == self.floor {
            context.rigid_body2
        } else if context.collider2 == self.floor {
            context.rigid_body1
        } else {
            return;
        };
        let Some(body) = handle.and_then(|h| context.bodies.get(h)) else {
            return;
        };
        if !body.is_dynamic() {
            return;
        }
        let last = self.bodies.iter().find(|b| Some(b.handle) == handle);
        let load_factor = last.map_or(1.0, |b| b.load_factor);
        // A contact new at this step counts at least this manifold's contacts.
        let contacts = last
            .map_or(0, |b| b.contacts)
            .max(context.solver_contacts.len())
            .max(1) as f32;
        let mass = body.mass();
        let props = body.mass_properties();
        let normal = *context.normal;
        for contact in context.solver_contacts.iter_mut() {
            // The solver's correcting velocity is (dist + allowed error) times its rate when
            // that is negative; scaling that part alone leaves the allowed error as it is.
            let excess = contact.dist + self.allowed_error;
            if excess >= 0.0 {
                continue;
            }
            let arm = (contact.point - props.world_com).cross(&normal);
            let lever = mass * arm.dot(&(props.effective_world_inv_inertia * arm));
            let factor = (load_factor * (1.0 + lever) / contacts).min(self.max_factor);
            if factor.is_finite() && factor > 1.0 {
                contact.dist = factor * excess - self.allowed_error;
            }
        }
    }
}
