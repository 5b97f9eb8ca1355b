//! The paper's Fig. 4 and Fig. 5 from a study: a heap on which every policy beat the
//! quasi-random baseline on ΔQ*_o, and one on which the baseline beat every policy, each drawn
//! as a 2 × 5 grid (one column per policy: the heap before with the push arrow on top, the heap
//! after below).
//!
//! Records keep the pushes, not the states after them, so the pushes are executed again from
//! the dataset's heap file with the study's planner and perception; physics is deterministic,
//! and a push that does not start where its record says is refused, so a grid always shows the
//! pushes the numbers came from.

use std::path::Path;

use super::analysis::RecordStats;
use super::analysis::StudyReport;
use super::figures::policy_display_name;
use super::journal::HeapLine;
use super::rollout::{perceive, PolicyRecord};
use super::tables::signed;
use super::{seed_for, Stream};
use crate::episode::plan_and_push_on;
use crate::error::SimError;
use crate::heap::build_shapes;
use crate::journal::Lines;
use crate::objects::Library;
use crate::picture::{render_policy_grid, Arrow};
use crate::push::PushParams;
use crate::state::HeapState;

/// Which heap a grid shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GridChoice {
    /// Fig. 4: every policy's ΔQ*_o above the baseline's.
    PoliciesBeatBaseline,
    /// Fig. 5: the baseline's ΔQ*_o above every policy's.
    BaselineBeatsPolicies,
}

impl GridChoice {
    /// The file the grid is written to.
    pub fn file(self) -> &'static str {
        match self {
            Self::PoliciesBeatBaseline => "fig4.png",
            Self::BaselineBeatsPolicies => "fig5.png",
        }
    }

    /// What the heap shows, for the message when no heap qualifies.
    pub fn describe(self) -> &'static str {
        match self {
            Self::PoliciesBeatBaseline => "every policy beats the baseline on ΔQ*_o",
            Self::BaselineBeatsPolicies => "the baseline beats every policy on ΔQ*_o",
        }
    }
}

/// The heap (seed) that shows `choice` best, ties to the lower heap index; `None` when no heap
/// qualifies. Fig. 4: among heaps where every policy's ΔQ*_o exceeds the baseline's, the one
/// whose worst policy gained most; Fig. 5: among heaps where the baseline's exceeds every
/// policy's, the one where the baseline gained most. `records` are a study's, in heap order,
/// one per policy.
pub fn choose_heap(records: &[RecordStats], choice: GridChoice) -> Option<u64> {
    let per_heap = budge::Policy::ALL.len();
    let mut best: Option<(f64, u64)> = None;
    for heap in records.chunk_by(|a, b| a.heap_index == b.heap_index) {
        if heap.len() != per_heap {
            continue;
        }
        let base = heap[0].gain.overall;
        let others = heap[1..].iter().map(|r| r.gain.overall);
        let (worst, best_policy) = others
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), g| {
                (lo.min(g), hi.max(g))
            });
        let score = match choice {
            GridChoice::PoliciesBeatBaseline if worst > base => worst,
            GridChoice::BaselineBeatsPolicies if base > best_policy => base,
            _ => continue,
        };
        if best.is_none_or(|(s, _)| score > s) {
            best = Some((score, heap[0].heap_seed));
        }
    }
    best.map(|(_, seed)| seed)
}

/// Draws the grid of heap `heap_seed` of a study (its five records, in policy order, among
/// `records`) from `dataset/heap-SEED.json` under `dir` into `out`.
pub fn render_heap_grid(
    report: &StudyReport,
    records: &[PolicyRecord],
    heap_seed: u64,
    dir: &Path,
    out: &Path,
) -> Result<(), SimError> {
    let mine: Vec<&PolicyRecord> = records
        .iter()
        .filter(|r| r.heap_seed == heap_seed)
        .collect();
    if mine.len() != budge::Policy::ALL.len() {
        return Err(SimError::InvalidParameter(format!(
            "heap {heap_seed} has {} records, not one per policy",
            mine.len()
        )));
    }
    let path = dir.join("dataset").join(format!("heap-{heap_seed}.json"));
    let state = HeapState::load(&path)?;
    let lib = Library::for_state(None, &state)?;
    let shapes = build_shapes(&lib, &state)?;
    let planner = report.settings.proximity.planner();
    let perceived = perceive(&state, &shapes, report.settings.perception, heap_seed);
    let baseline_seed = seed_for(heap_seed, Stream::Baseline, 0);
    let mut panels = Vec::with_capacity(mine.len());
    for (record, policy) in mine.iter().zip(budge::Policy::ALL) {
        // The panel font has no Δ, and a panel fits about 30 characters.
        let name = match record.policy_index {
            0 => "Quasi-random".to_string(),
            i => policy_display_name(i, policy.name()),
        };
        let title = format!("{name}  dQ*_o {}", signed(record.gain.overall, 2));
        let run = match (&perceived, record.pushed) {
            (Ok(clusters), true) => Some(plan_and_push_on(
                &state,
                &shapes,
                clusters,
                policy,
                baseline_seed,
                &planner,
                &PushParams::default(),
            )?),
            _ => None,
        };
        if run.as_ref().map(|r| r.push.start) != record.start {
            return Err(SimError::Internal(format!(
                "{}: {} replayed does not start where its record does",
                path.display(),
                policy.name()
            )));
        }
        panels.push(match run {
            Some(r) => (
                title,
                Some(Arrow {
                    start: r.push.start,
                    end: r.push.end,
                }),
                Some(r.outcome.state),
            ),
            None => (title, None, None),
        });
    }
    render_policy_grid(&lib, &state, &panels, out)
}

/// Writes `fig4.png` and `fig5.png` into `dir` (which holds the study's `dataset/`), choosing
/// each heap by `stats` and reading its records back from the journal `lines`; a grid no heap
/// qualifies for is skipped and said so in the returned messages.
pub fn write_grids(
    report: &StudyReport,
    stats: &[RecordStats],
    lines: &Lines<HeapLine>,
    dir: &Path,
) -> Result<Vec<String>, SimError> {
    let mut skipped = Vec::new();
    for choice in [
        GridChoice::PoliciesBeatBaseline,
        GridChoice::BaselineBeatsPolicies,
    ] {
        match choose_heap(stats, choice) {
            Some(seed) => {
                let line = stats
                    .iter()
                    .find(|r| r.heap_seed == seed)
                    .map(|r| lines.get(r.heap_index))
                    .transpose()?
                    .flatten()
                    .ok_or_else(|| {
                        SimError::Internal(format!("heap {seed} is not in the journal"))
                    })?;
                render_heap_grid(report, &line.records, seed, dir, &dir.join(choice.file()))?;
            }
            None => skipped.push(format!(
                "{} not drawn: no recorded heap where {}",
                choice.file(),
                choice.describe()
            )),
        }
    }
    Ok(skipped)
}
