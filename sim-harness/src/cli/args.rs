//! Arguments and argument-to-configuration pieces subcommands share: a saved heap and its
//! meshes (`push`, `scan`, `render`); for the long runs (`study`, `episodes`, `validate`) the
//! journal's `--shard`/`--resume`, the folders of `analyse`, probabilities and counts, the
//! object set, the usable meshes of `--assets`, the closing lines.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::error::{io_err, SimError};
use crate::heap::ObjectSet;
use crate::journal::Shard;
use crate::objects::Library;
use crate::state::HeapState;
use crate::study::run::usable_meshes;

/// `--heap` and `--assets`: a saved heap and the meshes it was made from.
#[derive(Clone, Debug, clap::Args)]
pub struct SavedHeap {
    /// Heap file (from `budge-sim heap`).
    #[arg(long)]
    pub heap: PathBuf,
    /// Folder of OBJ meshes (default: the folder the heap file records, else the bundled
    /// assets); every mesh the heap uses must match the content hash it records.
    #[arg(long)]
    pub assets: Option<PathBuf>,
}

impl SavedHeap {
    /// The heap and its mesh library, each mesh it uses checked against its recorded hash.
    pub fn load(&self) -> Result<(HeapState, Library), SimError> {
        let state = HeapState::load(&self.heap)?;
        let lib = Library::for_state(self.assets.as_deref(), &state)?;
        Ok((state, lib))
    }
}

/// `--shard` and `--resume`: how a long run uses its journal.
#[derive(Clone, Debug, clap::Args)]
pub struct JournalArgs {
    /// Run only the heaps with index ≡ I (mod N), e.g. `--shard 2/4`; the folder then holds
    /// that shard's journal, and `analyse` merges the N folders.
    #[arg(long, value_parser = Shard::parse)]
    pub shard: Option<Shard>,
    /// Continue the interrupted run in --out (same arguments; refused otherwise).
    #[arg(long)]
    pub resume: bool,
}

impl JournalArgs {
    /// The heaps this process runs (every heap without `--shard`).
    pub fn shard(&self) -> Shard {
        self.shard.unwrap_or(Shard::WHOLE)
    }
}

/// The folders an `analyse` subcommand reads and the one it writes.
#[derive(Clone, Debug, clap::Args)]
pub struct AnalyseFolders {
    /// Run folders (each with its journal.jsonl).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output folder (default: the run folder, when there is one).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

impl AnalyseFolders {
    /// Where `analyse` writes: `--out`, else the one folder analysed.
    pub fn target(&self) -> Result<PathBuf, SimError> {
        match (&self.out, self.dirs.as_slice()) {
            (Some(o), _) => Ok(o.clone()),
            (None, [one]) => Ok(one.clone()),
            (None, _) => Err(SimError::InvalidParameter(
                "analyse of several folders needs --out".into(),
            )),
        }
    }
}

/// A grasp success probability argument, in 0..=1.
pub(crate) fn probability(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .parse()
        .map_err(|e| format!("`{s}` is not a number: {e}"))?;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!(
            "{v} is outside 0..=1 (a grasp success probability)"
        ))
    }
}

/// The closing lines of a long run writing into `dir`: for a shard, where its `units` heaps
/// are journaled and how `budge-sim COMMAND analyse` merges the shards; then how long it took.
pub(crate) fn report_done(
    out: &mut dyn Write,
    command: &str,
    shard: Shard,
    units: usize,
    dir: &Path,
    started: Instant,
) -> Result<(), SimError> {
    let err = io_err(dir);
    if shard != Shard::WHOLE {
        writeln!(
            out,
            "shard {shard} of the {command} run: {units} heaps journaled in {}; merge every \
             shard with `budge-sim {command} analyse DIR... --out OUT`",
            dir.display()
        )
        .map_err(&err)?;
    }
    writeln!(
        out,
        "wrote {} in {:.1} s",
        dir.display(),
        started.elapsed().as_secs_f64()
    )
    .map_err(&err)
}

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
