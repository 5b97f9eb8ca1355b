//! The fixed capacities the host hands to the no_std core.
//!
//! The core is generic over `K` clusters of up to `P` points; the host picks one pair for
//! every scene it builds, so scene files, scans and the simulator all meet the same limits.
//! The fuzz target `plan_bytes` (fuzz/core) compiles this file as a module of its own, so it
//! names nothing but `budge`.

/// Most clusters the host passes to the planner. A PhoXi frame of a bin holds 2 to 10
/// objects in the paper's experiments (§VII); 16 leaves room for over-segmentation.
pub const MAX_CLUSTERS: usize = 16;

/// Most points per cluster the host passes to the planner. Larger clusters are reduced
/// deterministically (see [`crate::reduce`]) so that hull, top height and centroid survive.
pub const MAX_POINTS: usize = 1024;

/// The scene type the host builds.
pub type HostScene = budge::Scene<MAX_CLUSTERS, MAX_POINTS>;
