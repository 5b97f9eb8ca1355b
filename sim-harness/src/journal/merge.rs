//! Merging the journals of a run's shards.

use std::path::{Path, PathBuf};

use super::{read, Header, Line, Lines, Settings, JOURNAL_FILE};
use crate::error::SimError;

/// Merges the journals of `dirs` (one whole run, or every shard of one exactly once): refuses
/// journals of different runs, a shard given twice or missing, and an unfinished journal, each
/// by folder name. Returns the first header and every line, sorted by index.
pub fn merge<S: Settings, L: Line>(dirs: &[PathBuf]) -> Result<(Header<S>, Lines<L>), SimError> {
    merge_shards(dirs, false).map(|m| (m.header, m.lines))
}

/// What [`merge_shards`] gathered.
#[derive(Clone, Debug)]
pub struct Merged<S, L> {
    /// The first folder's header.
    pub header: Header<S>,
    /// Every line, sorted by index.
    pub lines: Lines<L>,
    /// The shard indices given, ascending.
    pub shards: Vec<usize>,
}

/// [`merge`], with `allow_missing` also of some shards of a split only (each given shard must
/// still be finished).
pub fn merge_shards<S: Settings, L: Line>(
    dirs: &[PathBuf],
    allow_missing: bool,
) -> Result<Merged<S, L>, SimError> {
    let refuse = |m: String| Err(SimError::InvalidParameter(m));
    let Some(first_dir) = dirs.first() else {
        return refuse(format!("analyse needs at least one {} folder", S::KIND));
    };
    let mut first: Option<Header<S>> = None;
    let mut by_shard: alloc::collections::BTreeMap<usize, &Path> = Default::default();
    let mut parts = Vec::new();
    for dir in dirs {
        let contents = read::<S, L>(&dir.join(JOURNAL_FILE))?;
        let h = &contents.header;
        if let Some(f) = &first {
            let diff = f.settings.differences(&h.settings);
            if !diff.is_empty() {
                return refuse(format!(
                    "{} is another {} than {}: {}",
                    dir.display(),
                    S::KIND,
                    first_dir.display(),
                    diff.join("; ")
                ));
            }
            if h.shard.count != f.shard.count {
                return refuse(format!(
                    "{} is shard {} but {} is shard {}: shards of one split only",
                    dir.display(),
                    h.shard,
                    first_dir.display(),
                    f.shard
                ));
            }
        } else {
            first = Some(h.clone());
        }
        if let Some(other) = by_shard.insert(h.shard.index, dir) {
            return refuse(format!(
                "shard {} is given twice: {} and {}",
                h.shard,
                other.display(),
                dir.display()
            ));
        }
        let units = h.settings.units();
        let want = h.shard.units(units);
        if contents.lines.len() != want
            || contents
                .lines
                .units()
                .any(|i| !h.shard.contains(i) || i >= units)
        {
            return refuse(format!(
                "{} (shard {}) holds {} of its {want} {}s: finish it with --resume",
                dir.display(),
                h.shard,
                contents.lines.len(),
                S::UNIT
            ));
        }
        parts.push(contents.lines);
    }
    let Some(header) = first else {
        return refuse(format!("analyse needs at least one {} folder", S::KIND));
    };
    let missing: Vec<String> = (0..header.shard.count)
        .filter(|i| !by_shard.contains_key(i))
        .map(|i| format!("{i}/{}", header.shard.count))
        .collect();
    if !missing.is_empty() && !allow_missing {
        return refuse(format!(
            "shard(s) {} missing (given: {})",
            missing.join(", "),
            dirs.iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    Ok(Merged {
        header,
        lines: Lines::concat(parts),
        shards: by_shard.into_keys().collect(),
    })
}
