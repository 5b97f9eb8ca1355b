//! The `budge-sim` subcommands, one file each: the arguments (clap derives the parsing) and a
//! `run_*` function that calls the library, writes the files and prints a summary.

mod args;
pub mod episodes;
mod heap;
mod push;
pub mod quality;
mod render;
mod scan;
pub mod study;
pub mod validate;

use std::path::Path;

use crate::error::SimError;
use crate::objects::Library;

pub use args::{AnalyseFolders, JournalArgs, SavedHeap};
pub use heap::{run_heap, HeapArgs};
pub use push::{run_push, PushArgs};
pub use render::{run_render, RenderArgs};
pub use scan::{run_scan, ScanArgs};

/// The mesh library of `--assets` (default: the bundled assets).
fn library(assets: Option<&Path>) -> Result<Library, SimError> {
    match assets {
        Some(p) => Library::open(p),
        None => Library::bundled(),
    }
}

pub(crate) use crate::error::io_err;
