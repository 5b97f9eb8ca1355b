//! budge simulation harness: the paper's §VI study rig on rapier3d.
//!
//! A bin ([`state::BinSpec`]) is filled by [`heap::sample_heap`] with meshes and procedural shapes
//! ([`objects`]), dropped and settled in a rapier [`world::World`]. The settled [`state::HeapState`]
//! saves to a versioned file that restores to the same bits. [`push::execute_push`] runs any
//! `budge::PushAction` with a kinematic closed-gripper pusher, and [`episode`] plans a policy's
//! push on a heap and runs it (the `push` subcommand and the study's rollout); [`camera`]
//! renders the heap as the overhead depth camera sees it (the host's [`budge_host::cloud::Cloud`] plus per-pixel ids);
//! [`scan`] segments a render with the host's pipeline, as a real cell does;
//! [`truth`] turns a heap into the core's clusters; [`picture`] draws states and pushes;
//! [`geometry`] gives the grasp oracle per-object world-frame geometry; [`settle_sweep`] counts
//! how heaps and pushes settle on a mesh set (the `settle_sweep` example); [`cli`] holds the
//! subcommands as library functions.
//!
//! Frames and units: bin frame, metres, z up, floor at z = 0.

extern crate alloc;

pub mod camera;
pub mod cli;
pub mod episode;
pub mod episodes;
pub mod error;
pub use budge_host::exact;
pub mod geometry;
pub use budge_grasp as grasp;
pub mod heap;
pub mod journal;
pub mod objects;
pub mod picture;
pub mod push;
pub mod scan;
pub mod settle_sweep;
pub mod state;
pub mod study;
pub mod truth;
pub mod validate;
pub mod world;

pub use error::SimError;
