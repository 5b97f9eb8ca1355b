//! Which units of a run a process runs.

use serde::{Deserialize, Serialize};

/// Which units a process runs: those whose index is `index` modulo `count` (unit i goes to
/// shard i mod N, so every shard gets an even share of any unit count).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, `0..count`.
    pub index: usize,
    /// Shards in all, at least 1.
    pub count: usize,
}

impl Shard {
    /// One process runs every unit.
    pub const WHOLE: Self = Self { index: 0, count: 1 };

    /// Whether unit `unit_index` is this shard's.
    pub fn contains(self, unit_index: usize) -> bool {
        unit_index % self.count == self.index
    }

    /// Whether the index is below the count (a count of zero holds nothing).
    pub fn is_valid(self) -> bool {
        self.count > 0 && self.index < self.count
    }

    /// The units of `0..units` this shard runs.
    pub fn units(self, units: usize) -> usize {
        (0..units).filter(|i| self.contains(*i)).count()
    }

    /// Parses `I/N` (`0 <= I < N`).
    pub fn parse(s: &str) -> Result<Self, String> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| format!("`{s}` is not I/N (e.g. 0/4)"))?;
        let index: usize = i
            .trim()
            .parse()
            .map_err(|e| format!("shard index `{i}`: {e}"))?;
        let count: usize = n
            .trim()
            .parse()
            .map_err(|e| format!("shard count `{n}`: {e}"))?;
        if count == 0 || index >= count {
            return Err(format!(
                "shard {index}/{count}: the index must be below the count (0/{count}..{}/{count})",
                count.saturating_sub(1)
            ));
        }
        Ok(Self { index, count })
    }
}

impl core::fmt::Display for Shard {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}
