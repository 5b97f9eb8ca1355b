//! `budge._budge`: the Python extension module behind the `budge` package.
//!
//! Conversion only: every behaviour is a call into `budge` (the planner), `budge_host` (the scan
//! path) or `budge_sim` (the simulator and grasp oracle). Long calls run with the GIL released.

extern crate alloc;

use pyo3::prelude::*;

mod errors;
mod params;
mod planning;
mod scan;
mod segmentation;
mod sim;

/// The compiled half of the `budge` package; import `budge` instead.
#[pymodule]
fn _budge(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    params::register(m)?;
    planning::register(m)?;
    scan::register(m)?;
    segmentation::register(m)?;
    sim::register(m)?;
    m.add("MAX_CLUSTERS", budge_host::capacity::MAX_CLUSTERS)?;
    m.add("MAX_POINTS", budge_host::capacity::MAX_POINTS)?;
    Ok(())
}
