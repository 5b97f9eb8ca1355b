//! Settling on a mesh set, counted: fresh heaps dropped and settled, then every policy's push
//! on each heap pushed and settled ([`sweep_heaps`]); single meshes dropped alone on the bare
//! floor ([`sweep_drops`]); and what the contacts' softness trades ([`contacts_probe`]). The
//! `settle_sweep` example is the command line over these.
//!
//! Each function reports one line per unsettled heap or push through `line` as it goes (a
//! sweep of 100 heaps takes minutes) and returns the counts. With [`Detail::diagnose`] each
//! object named as still moving gets a line of what it is and how it moves over one more rest
//! window ([`diagnose`]); with [`Detail::stalls`] each stalled push a line of where and why it
//! stopped ([`stall_line`]).

mod diagnose;
mod probe;
mod stall;
mod sweep;

pub use diagnose::{diagnose, touched_name};
pub use probe::contacts_probe;
pub use stall::stall_line;
pub use sweep::{sweep_drops, sweep_heaps, DropSweep, HeapSweep};

/// Which extra lines a sweep prints.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Detail {
    /// Each object left moving: mesh, pieces, mass, contacts, motion over one more window.
    pub diagnose: bool,
    /// One line per stalled push.
    pub stalls: bool,
}
