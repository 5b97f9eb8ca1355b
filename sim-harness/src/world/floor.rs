//! The floor's contact stiffness under load.
//!
//! rapier's contact softness is a spring relative to each body's own mass (stiffness
//! m (2 pi f)^2 at the contacts' natural frequency f), so an object on the floor under its own
//! weight alone rests the same small depth inside it whatever its mass (about 0.1 mm at 30 Hz),
//! but one carrying a load sinks in proportion to the load over its own weight: a 5 g tile under
//! a 100 g cube rests 2.5 mm deep, and light objects at the bottom of a heap are lost through
//! the floor. A real floor does not give way more under a light object than under a heavy one
//! carrying the same load. [`FloorContacts`] makes each body's floor contacts 1 + load / weight
//! times stiffer, the load being what the other bodies press it down with (at the last step),
//! so every body rests about as deep as it would under its own weight; by scaling the penetration the solver corrects (past
//! the allowed error), since rapier's correcting velocity is proportional to it. A body under its
//! own weight alone (factor 1), contacts between objects, with the walls and with the pusher keep
//! rapier's own softness.

use rapier3d::prelude::*;

/// The physics hook that stiffens loaded bodies' floor contacts (see the module doc).
pub(super) struct FloorContacts {
    /// The floor's collider.
    pub floor: ColliderHandle,
    /// Penetration the solver leaves uncorrected (rapier's allowed linear error), metres.
    pub allowed_error: f32,
    /// Largest stiffening factor; 1 turns the stiffening off.
    pub max_factor: f32,
    /// The factor of each body touching the floor that carried a load at the last step (every
    /// other body has 1).
    factors: Vec<(RigidBodyHandle, f32)>,
}

impl FloorContacts {
    /// The hook for `floor`, off until [`FloorContacts::update`] finds a loaded body.
    pub fn new(floor: ColliderHandle, allowed_error: f32, max_factor: f32) -> Self {
        Self {
            floor,
            allowed_error,
            max_factor,
            factors: Vec::new(),
        }
    }

    /// True when the stiffening can act.
    pub fn enabled(&self) -> bool {
        self.max_factor > 1.0
    }

    /// Sets the factor of each dynamic body touching the floor from the load on it during the
    /// last step (`dt` seconds long): the downward part of the normal contact forces of
    /// everything else it touches (objects, the pusher; the floor's own force on it left out, so
    /// a body bouncing or rocking on the floor alone is never stiffened by its own impacts),
    /// over its weight under `gravity` m/s^2: factor = 1 + load / weight.
    pub fn update(
        &mut self,
        narrow_phase: &NarrowPhase,
        colliders: &ColliderSet,
        bodies: &RigidBodySet,
        dt: f32,
        gravity: f32,
    ) {
        self.factors.clear();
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
            if !body.is_dynamic() || !has_weight || self.factors.iter().any(|(b, _)| *b == h) {
                continue;
            }
            let mut down = 0.0;
            for c in body.colliders() {
                for p in narrow_phase.contact_pairs_with(*c) {
                    if p.collider1 == self.floor || p.collider2 == self.floor {
                        continue;
                    }
                    // A pair's normal impulse acts on its second collider.
                    let sign = if p.collider2 == *c { 1.0 } else { -1.0 };
                    down -= sign * p.total_impulse().z;
                }
            }
            let load = (down / dt).max(0.0);
            let factor = (1.0 + load / weight).min(self.max_factor);
            if factor > 1.0 {
                self.factors.push((h, factor));
            }
        }
    }

    fn factor(&self, body: Option<RigidBodyHandle>) -> f32 {
        body.and_then(|b| self.factors.iter().find(|(h, _)| *h == b))
            .map_or(1.0, |(_, f)| *f)
    }
}

impl PhysicsHooks for FloorContacts {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        let body = if context.collider1 == self.floor {
            context.rigid_body2
        } else if context.collider2 == self.floor {
            context.rigid_body1
        } else {
            return;
        };
        let factor = self.factor(body);
        if factor <= 1.0 {
            return;
        }
        for contact in context.solver_contacts.iter_mut() {
            // The solver's correcting velocity is (dist + allowed error) times its rate when
            // that is negative; scaling that part alone leaves the allowed error as it is.
            let excess = contact.dist + self.allowed_error;
            if excess < 0.0 {
                contact.dist = factor * excess - self.allowed_error;
            }
        }
    }
}
