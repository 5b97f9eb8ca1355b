//! What a body touches (other objects, the floor, the walls) and the contact force on it.

use rapier3d::prelude::*;

use super::World;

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
    /// The parts in [`super::bin_boxes`] order.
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

impl World {
    /// The magnitude of the net contact force on a body's colliders during the last step,
    /// newtons (the solver's contact impulses over the time step).
    pub(crate) fn contact_force_on(&self, h: RigidBodyHandle) -> f32 {
        self.contact_force_vector_on(h).norm()
    }

    /// The net contact force on a body's colliders during the last step, bin frame, newtons.
    pub(crate) fn contact_force_vector_on(&self, h: RigidBodyHandle) -> Vector<Real> {
        let Some(b) = self.bodies.get(h) else {
            return Vector::zeros();
        };
        let mut impulse = Vector::zeros();
        for c in b.colliders() {
            for pair in self.narrow_phase.contact_pairs_with(*c) {
                // The pair's impulse acts on its second collider; flip it when that is not `c`.
                let sign = if pair.collider2 == *c { 1.0 } else { -1.0 };
                impulse += pair.total_impulse() * sign;
            }
        }
        impulse / self.params.dt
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

    /// Where the contact force on body `h` went at the last step: the objects reached from
    /// `h` through contact pairs carrying at least `min_force` newtons each, in the order
    /// reached (breadth first), then the walls so reached, sorted. The floor, which carries
    /// every object's weight, is not followed.
    pub(crate) fn load_path(&self, h: RigidBodyHandle, min_force: f32) -> Vec<Touched> {
        let mut bodies = vec![h];
        let mut path = Vec::new();
        let mut walls = Vec::new();
        let mut next = 0;
        while let Some(&body) = bodies.get(next) {
            next += 1;
            let Some(b) = self.bodies.get(body) else {
                continue;
            };
            for c in b.colliders() {
                for pair in self.narrow_phase.contact_pairs_with(*c) {
                    if pair.total_impulse().norm() / self.params.dt < min_force {
                        continue;
                    }
                    let other = if pair.collider1 == *c {
                        pair.collider2
                    } else {
                        pair.collider1
                    };
                    match self.touched_by_collider(other) {
                        Some(t @ Touched::Object(id)) if !path.contains(&t) => {
                            if let Some((_, oh)) = self.objects.iter().find(|(o, _)| o.id == id) {
                                path.push(t);
                                bodies.push(*oh);
                            }
                        }
                        Some(t @ Touched::Bin(part)) if part != BinPart::Floor => walls.push(t),
                        _ => {}
                    }
                }
            }
        }
        walls.sort_unstable();
        walls.dedup();
        path.extend(walls);
        path
    }

    /// What object `id` touches (as [`World::touching`] for its body), or `None` for no such
    /// object.
    pub fn object_touching(&self, id: u32, within: f32) -> Option<Vec<Touched>> {
        let (_, h) = self.objects.iter().find(|(o, _)| o.id == id)?;
        Some(self.touching(*h, within))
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
}
