//! What a journal's header says (the run's settings and shard) and what its lines are.

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::Shard;

/// The settings of a journaled run: everything that decides its numbers, written in the
/// header so a resume or a merge of other settings is refused.
pub trait Settings: Serialize + DeserializeOwned + Clone + PartialEq {
    /// Name written in the header's `format` field.
    const FORMAT: &'static str;
    /// Version of the journal layout.
    const VERSION: u32;
    /// What a run is called in messages ("study").
    const KIND: &'static str;
    /// What a unit is called in messages ("heap").
    const UNIT: &'static str;

    /// Units in the whole run (before sharding).
    fn units(&self) -> usize;

    /// The arguments that differ between `self` (a journal's) and `other` (this run's), each as
    /// `--name: journal X, now Y`; not empty when the settings differ.
    fn differences(&self, other: &Self) -> Vec<String>;
}

/// Builds [`Settings::differences`]: one `--name: journal X, now Y` line per argument whose
/// shown value differs (compared as shown, so the line never reads `journal X, now X`).
#[derive(Debug, Default)]
pub struct Differences(Vec<String>);

impl Differences {
    /// Compares an argument shown with `Display`.
    pub fn shown<T: core::fmt::Display>(&mut self, name: &str, journal: &T, now: &T) -> &mut Self {
        self.push(name, journal.to_string(), now.to_string())
    }

    /// Compares an argument shown with `Debug` (options, enums).
    pub fn debugged<T: core::fmt::Debug>(&mut self, name: &str, journal: &T, now: &T) -> &mut Self {
        self.push(name, format!("{journal:?}"), format!("{now:?}"))
    }

    fn push(&mut self, name: &str, journal: String, now: String) -> &mut Self {
        if journal != now {
            self.0
                .push(format!("--{name}: journal {journal}, now {now}"));
        }
        self
    }

    /// The lines; when no argument differs but the settings do (`settings_differ`), one line
    /// naming `rest`, the settings no argument shows.
    pub fn finish(&mut self, settings_differ: bool, rest: &str) -> Vec<String> {
        if self.0.is_empty() && settings_differ {
            self.0.push(rest.into());
        }
        core::mem::take(&mut self.0)
    }
}

/// One journal line: a finished unit.
pub trait Line: Serialize + DeserializeOwned {
    /// The unit's index in the run.
    fn index(&self) -> usize;
}

/// The journal's first line: what the run is and which shard of it this folder holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header<S> {
    /// Always `S::FORMAT`.
    pub format: String,
    /// Always `S::VERSION`.
    pub version: u32,
    /// The run's arguments.
    pub settings: S,
    /// The units this folder runs.
    pub shard: Shard,
}

/// The format fields alone, read before the settings so a journal of another kind is named as
/// such instead of failing on its settings.
#[derive(Deserialize)]
pub(super) struct FormatTag {
    pub(super) format: String,
    pub(super) version: u32,
}

impl<S: Settings> Header<S> {
    /// The header of a run with these settings and shard.
    pub fn new(settings: S, shard: Shard) -> Self {
        Self {
            format: S::FORMAT.into(),
            version: S::VERSION,
            settings,
            shard,
        }
    }

    /// The arguments that differ between `self` (a journal) and `other` (this run), the shard
    /// included.
    pub fn differences(&self, other: &Self) -> Vec<String> {
        let mut out = self.settings.differences(&other.settings);
        if self.shard != other.shard {
            out.push(format!(
                "--shard: journal {}, now {}",
                self.shard, other.shard
            ));
        }
        out
    }
}
