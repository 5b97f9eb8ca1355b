//! Per-stage wall-clock times of the host path.

use std::time::Instant;

use serde::Serialize;

/// Milliseconds spent in one stage.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StageTime {
    /// Stage name.
    pub stage: &'static str,
    /// Wall-clock time, ms.
    pub ms: f64,
}

/// Collects stage times.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
#[serde(transparent)]
pub struct Timings(pub Vec<StageTime>);

impl Timings {
    /// Records the time since `since` under `stage` and returns a fresh instant.
    pub fn lap(&mut self, stage: &'static str, since: Instant) -> Instant {
        let now = Instant::now();
        self.0.push(StageTime {
            stage,
            ms: (now - since).as_secs_f64() * 1e3,
        });
        now
    }
}
