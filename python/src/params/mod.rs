//! The planner's parameters: `Bin`, `Pusher`, `Proximity`, `TargetAtWall`, `Policy` and `Config`,
//! each a frozen view of the core's type, checked by the core's own `check` when built.
//!
//! Layout: the bin and pusher (`geometry.rs`), the enumerated choices (`choices.rs`) and the
//! configuration with the planner it builds (`config.rs`).

mod choices;
mod config;
mod geometry;

use pyo3::prelude::*;

pub use choices::{Policy, Proximity, TargetAtWall};
pub(crate) use config::planner_of;
pub use config::Config;
pub use geometry::{Bin, Pusher};

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Bin>()?;
    m.add_class::<Pusher>()?;
    m.add_class::<Proximity>()?;
    m.add_class::<TargetAtWall>()?;
    m.add_class::<Policy>()?;
    m.add_class::<Config>()?;
    Ok(())
}
