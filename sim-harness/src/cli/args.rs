//! Argument-to-configuration pieces the long-run subcommands (`study`, `episodes`, `validate`)
//! share: counts, the object set, the usable meshes of `--assets`, the `analyse` output folder.

use std::path::{Path, PathBuf};

use crate::error::SimError;
use crate::heap::ObjectSet;
use crate::objects::Library;
use crate::study::run::usable_meshes;

/// Which objects heaps are drawn from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum ObjectChoice {
    /// Boxes and cylinders.
    Procedural,
    /// The bundled meshes.
    #[default]
    Library,
}

impl ObjectChoice {
    /// The name in settings and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Procedural => "procedural",
            Self::Library => "library",
        }
    }

    /// The heap sampler's object set (every mesh of the library for `Library`).
    pub fn object_set(self) -> ObjectSet {
        match self {
            Self::Procedural => ObjectSet::Procedural,
            Self::Library => ObjectSet::Library,
        }
    }
}

/// A count argument as a `usize`, an error naming `--NAME` when it does not fit.
pub(crate) fn count(value: u64, name: &str) -> Result<usize, SimError> {
    usize::try_from(value).map_err(|e| SimError::InvalidParameter(format!("--{name}: {e}")))
}

/// The names of the meshes of `lib` the loader accepts; each refused one is named in a warning.
pub(crate) fn accepted_meshes(lib: &Library) -> Vec<String> {
    let (good, refused) = usable_meshes(lib);
    for (name, e) in &refused {
        eprintln!("warning: skipping mesh `{name}`: {e}");
    }
    good
}

/// The object set of the accepted meshes of `lib`, opened from the `--assets` folder `dir`;
/// refused when the loader accepts none of them.
pub(crate) fn assets_object_set(lib: &Library, dir: &Path) -> Result<ObjectSet, SimError> {
    let good = accepted_meshes(lib);
    if good.is_empty() {
        return Err(SimError::InvalidParameter(format!(
            "--assets {}: the loader refused every mesh",
            dir.display()
        )));
    }
    Ok(ObjectSet::Named(good))
}

/// Where `analyse` writes: `--out`, else the one folder analysed.
pub(crate) fn analyse_target(out: Option<&PathBuf>, dirs: &[PathBuf]) -> Result<PathBuf, SimError> {
    match (out, dirs) {
        (Some(o), _) => Ok(o.clone()),
        (None, [one]) => Ok(one.clone()),
        (None, _) => Err(SimError::InvalidParameter(
            "analyse of several folders needs --out".into(),
        )),
    }
}
