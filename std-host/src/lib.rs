//! budge host adapter: PhoXi point clouds to planned pushes.
//!
//! Data flows one way (see the workspace `DESIGN.md`): [`io`] reads a scan into a
//! [`cloud::Cloud`] (camera frame, metres) ([`scan_source`]: a file or a bag's message, with
//! its intrinsics and camera-to-bin transform), [`frame`] moves it to the bin frame (z up, floor
//! z = 0), [`segment`] crops, removes the floor and optionally downsamples, [`cluster`]
//! extracts Euclidean clusters, [`crease`] splits them where two surfaces meet, [`reduce`] fits each cluster to the core's capacity
//! ([`capacity`]), and [`plan`] runs the `budge` core's policies. [`scene_file`] is the JSON
//! form of a segmented scene; [`overlay`] draws a top-down picture of a plan on the
//! [`draw`] canvas the simulator's pictures share; [`hull`] is the one 2D convex hull.

extern crate alloc;

pub mod capacity;
pub mod cli;
pub mod cloud;
pub mod cluster;
pub mod crease;
pub mod draw;
pub mod exact;
pub mod frame;
pub mod hull;
pub mod io;
pub mod overlay;
pub mod pipeline;
pub mod plan;
pub mod reduce;
pub mod scan_source;
pub mod scene_file;
pub mod segment;
pub mod synthetic;
