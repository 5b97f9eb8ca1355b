//! # budge: linear push planning for robot bin picking, `no_std`, no allocation
//!
//! `budge` implements the push policies of Danielczuk et al., "Linear Push Policies to Increase
//! Grasp Access for Robot Bin Picking" (Dex-Net). Given a bin, a closed parallel-jaw gripper used
//! as a pusher, and up to `K` segmented point clusters of up to `P` points each (bin frame,
//! metres, z up, floor at z = 0), it returns a linear push: a segment at one constant height
//! whose line passes through the target cluster's centroid.
//!
//! The pipeline, one module a step:
//! - [`scene`]: the only place input is checked. A [`Scene`] holds a validated [`Bin`], a
//!   [`Pusher`] and one [`Footprint`] per cluster; it cannot hold a bad value.
//! - [`footprint`]: centroid (the paper's centre-of-mass estimate), height range and the
//!   fixed-capacity convex hull of a cluster's floor projection, a parry2d `SupportMap`.
//! - [`clearance`]: the collision checker. A push is admissible when the lowered pusher overlaps
//!   nothing, its sweep stays in the bin, and the first footprint it meets is the target.
//! - [`policy`]: the five policies of §V behind one [`Planner`].
//! - [`metrics`]: the §IV metrics that need no simulator and the Ψ push-or-grasp rule of §III-C.
//!
//! Where the paper measures distances between centres of mass, `budge` measures them between
//! footprints by default ([`Proximity::Footprint`]); [`Proximity::Centroid`] restores the paper's
//! approximation.
//!
//! Every loop has a bound written in its doc comment; nothing allocates, nothing panics on any
//! input, no clock or global RNG is read, and transcendental functions go through `libm`, so the
//! same input gives the same bits on every target.
#![no_std]
#![deny(missing_docs)]

#[macro_use]
mod fmt;

pub mod clearance;
pub mod config;
pub mod footprint;
pub mod metrics;
pub mod policy;
pub mod scene;

mod geometry;

pub use clearance::Inadmissible;
pub use config::{Config, ConfigError, Proximity, TargetAtWall};
pub use footprint::{Footprint, Hull, CONTACT_CAPACITY, HULL_CAPACITY};
pub use metrics::MetricError;
pub use policy::{PlanError, Planner, Policy, PushAction};
pub use scene::{Bin, Pusher, Scene, SceneError};

#[cfg(feature = "unit-costs")]
pub mod unit;
