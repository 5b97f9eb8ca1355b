//! Reading the objects back: live poses and velocities, the heap as state, mass properties.

use rapier3d::prelude::*;

use super::World;
use crate::state::{HeapState, ObjectState};

impl World {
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
}
