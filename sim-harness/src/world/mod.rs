//! The rapier world of one heap: static floor and walls, one dynamic body per object.
//!
//! By concern: [`params`] the physics settings, [`build`] putting bodies into the world and
//! taking them out, [`settle`] stepping and settling, [`contacts`] what a body touches and the
//! force on it, [`poses`] reading the objects' poses back as state.
//!
//! Solver settings (checked on this machine for cm-sized objects being pushed): Coulomb friction,
//! dt = 1/240 s, 10 solver iterations, 0.2 mm allowed penetration, contacts at 30 Hz, floor
//! contacts stiffened by load and lever up to 30x ([`floor`]). rapier is built with
//! `enhanced-determinism`, so a world built from the same state steps to the same bits.
//!
//! Sleeping: an object below the rest speeds for `sleep_time` is put to sleep by rapier (with
//! its whole contact island) and costs nothing until something moving touches it. rapier's
//! defaults (0.4 m/s for 2 s) suit metre-sized bodies; these suit cm-sized ones and more than
//! halve the cost of a heap and a push (`benches/heap_push.rs`).

use rapier3d::prelude::*;

use crate::state::{BinSpec, MeshSource, ObjectState};

mod build;
mod contacts;
mod floor;
mod params;
mod poses;
mod settle;

pub use build::bin_boxes;
pub use contacts::{BinPart, Touched};
pub use params::SimParams;
pub use settle::Settled;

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
    mesh_source: Option<MeshSource>,
    /// The floor's and the walls' colliders, in [`bin_boxes`] order.
    bin_colliders: Vec<(ColliderHandle, BinPart)>,
    /// The hook stiffening light bodies' floor contacts.
    floor_contacts: floor::FloorContacts,
    steps: usize,
}

impl core::fmt::Debug for World {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("World")
            .field("objects", &self.objects.len())
            .field("steps", &self.steps)
            .finish_non_exhaustive()
    }
}

impl World {
    /// Records where the objects' meshes came from (carried into [`World::state`]).
    pub fn set_mesh_source(&mut self, source: Option<MeshSource>) {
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
}
