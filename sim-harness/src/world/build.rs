//! Building a world: the bin's static boxes, objects from saved state, kinematic bodies, and
//! taking bodies out again.

use rapier3d::prelude::*;

use super::floor::FloorContacts;
use super::{BinPart, SimParams, World};
use crate::error::SimError;
use crate::objects::ObjectShape;
use crate::state::{BinSpec, HeapState, ObjectState};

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
            floor_contacts: FloorContacts::new(
                ColliderHandle::invalid(),
                params.allowed_linear_error,
                params.floor_max_stiffening,
                params.pusher_stiffening,
                params.pusher_level_normals,
                params.pusher_free_raise,
            ),
            steps: 0,
        };
        for ((iso, half), part) in bin_boxes(&bin).into_iter().zip(BinPart::ALL) {
            let mut c = ColliderBuilder::cuboid(half[0], half[1], half[2])
                .position(iso)
                .friction(params.bin_friction);
            if part == BinPart::Floor && params.floor_max_stiffening > 1.0 {
                c = c.active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS);
            }
            let h = w.colliders.insert(c.build());
            if part == BinPart::Floor {
                w.floor_contacts.floor = h;
            }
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
        let iso = o.pose();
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
        let mut c = ColliderBuilder::cuboid(half[0], half[1], half[2])
            .friction(friction)
            .active_collision_types(
                ActiveCollisionTypes::default() | ActiveCollisionTypes::KINEMATIC_FIXED,
            );
        let hooked = self.params.pusher_stiffening > 1.0
            || self.params.pusher_level_normals
            || self.params.pusher_free_raise;
        if hooked {
            c = c.active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS);
        }
        let ch = self
            .colliders
            .insert_with_parent(c.build(), h, &mut self.bodies);
        if hooked {
            self.floor_contacts.pusher = Some(ch);
        }
        h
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
