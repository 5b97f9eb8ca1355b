//! budge host adapter: PhoXi point clouds to planned pushes.

pub mod cloud;
