//! The two sweeps: fresh heaps and every policy's push on each ([`sweep_heaps`]), and each
//! mesh dropped alone ([`sweep_drops`]), counted.

use core::fmt;
use core::ops::Range;

use super::{diagnose, stall_line, Detail};
use crate::episode::{run_policies, PolicyResult};
use crate::error::SimError;
use crate::heap::{kept_shapes, sample_heap, HeapParams, ObjectSet};
use crate::objects::Library;
use crate::push::PushParams;
use crate::world::SimParams;

/// The counts of a heap sweep.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HeapSweep {
    /// Heaps dropped.
    pub heaps: u64,
    /// Heaps that settled before the cap.
    pub heaps_settled: usize,
    /// Heaps with objects put at rest in place by the still window.
    pub heaps_stilled: usize,
    /// Objects that escaped or sank at the drop.
    pub lost_at_drop: usize,
    /// Pushes planned and run.
    pub pushes: usize,
    /// Pushes after which the heap settled before the cap.
    pub pushes_settled: usize,
    /// Objects that escaped or sank in a push.
    pub lost_in_push: usize,
    /// Pushes stopped by the force limit.
    pub stalled: usize,
    /// Pushes whose pusher crossed a wall.
    pub crossed: usize,
    /// Policies that found no push.
    pub no_push: usize,
}

impl fmt::Display for HeapSweep {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "heaps: {} of {} settled ({} with objects at rest in place), {} objects lost at the \
             drop; pushes: {} of {} settled, {} objects lost, {} stalled, {} crossed a wall, {} \
             policies found no push",
            self.heaps_settled,
            self.heaps,
            self.heaps_stilled,
            self.lost_at_drop,
            self.pushes_settled,
            self.pushes,
            self.lost_in_push,
            self.stalled,
            self.crossed,
            self.no_push
        )
    }
}

/// Drops a heap of `objects` for each seed of `seeds` with `push.sim`'s physics, then plans
/// every policy's push on it (default planner, seeded by the heap's seed) and runs it with
/// `push`. One `line` per heap or push that lost objects or did not settle, and per `detail`.
pub fn sweep_heaps(
    lib: &Library,
    seeds: Range<u64>,
    objects: usize,
    push: &PushParams,
    detail: Detail,
    line: &mut dyn FnMut(&str),
) -> Result<HeapSweep, SimError> {
    let sim = push.sim;
    let mut n = HeapSweep {
        heaps: seeds.end.saturating_sub(seeds.start),
        ..HeapSweep::default()
    };
    for seed in seeds {
        let p = HeapParams {
            count: Some(objects),
            sim,
            ..HeapParams::default()
        };
        let h = sample_heap(lib, &p, seed)?;
        n.lost_at_drop += h.report.escaped.len() + h.report.sunk.len();
        if !h.report.escaped.is_empty() || !h.report.sunk.is_empty() {
            line(&format!("heap {seed}: LOST at the drop {}", h.report));
        }
        if h.report.settled {
            n.heaps_settled += 1;
        } else {
            line(&format!("heap {seed}: {}", h.report));
            if detail.diagnose {
                diagnose(&h.state, &h.shapes, &h.report.moving, sim)
                    .iter()
                    .for_each(|l| line(l));
            }
        }
        if !h.report.stilled.is_empty() {
            n.heaps_stilled += 1;
        }
        let runs = run_policies(
            &h.state,
            &h.shapes,
            &budge::Policy::ALL,
            seed,
            &budge::Config::default(),
            push,
        )?;
        for (policy, r) in runs {
            let PolicyResult::Pushed(run) = r else {
                n.no_push += 1;
                continue;
            };
            n.pushes += 1;
            let rep = &run.outcome.report;
            n.lost_in_push += rep.escaped.len() + rep.sunk.len();
            if run.outcome.pusher_crossed_wall {
                n.crossed += 1;
            }
            if run.outcome.stalled_at.is_some() {
                n.stalled += 1;
                if detail.stalls {
                    if let Some(why) = stall_line(&h.state, &h.shapes, &run, sim) {
                        line(&format!("heap {seed} {} STALLED {why}", policy.name()));
                    }
                }
            }
            if rep.settled {
                n.pushes_settled += 1;
            } else {
                line(&format!("heap {seed} {}: {rep}", policy.name()));
                if detail.diagnose {
                    let shapes = kept_shapes(&h.state, &h.shapes, &run.outcome.state);
                    diagnose(&run.outcome.state, &shapes, &rep.moving, sim)
                        .iter()
                        .for_each(|l| line(l));
                }
            }
            if !rep.escaped.is_empty() || !rep.sunk.is_empty() {
                line(&format!("heap {seed} {}: LOST {rep}", policy.name()));
            }
        }
    }
    Ok(n)
}

/// The counts of a drop sweep.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DropSweep {
    /// Drops made.
    pub total: usize,
    /// Drops that did not settle before the cap.
    pub unsettled: usize,
    /// Drops settled by the still window.
    pub stilled: usize,
}

impl fmt::Display for DropSweep {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "drops: {} settled of {} ({} by the still window)",
            self.total - self.unsettled,
            self.total,
            self.stilled
        )
    }
}

/// Drops each mesh of `lib` alone on the bare floor from 5 cm, `drops` seeds each, with `sim`'s
/// physics. One `line` per drop settled by the still window or not settled.
pub fn sweep_drops(
    lib: &Library,
    drops: u64,
    sim: SimParams,
    line: &mut dyn FnMut(&str),
) -> Result<DropSweep, SimError> {
    let mut n = DropSweep::default();
    for name in lib.names() {
        for seed in 0..drops {
            let p = HeapParams {
                count: Some(1),
                objects: ObjectSet::Named(vec![name.clone()]),
                drop_height: 0.05,
                sim,
                ..HeapParams::default()
            };
            let h = sample_heap(lib, &p, seed)?;
            n.total += 1;
            if !h.report.stilled.is_empty() {
                n.stilled += 1;
                line(&format!("{name} seed {seed}: {}", h.report));
            }
            if !h.report.settled {
                n.unsettled += 1;
                line(&format!("{name} seed {seed}: {}", h.report));
            }
        }
    }
    Ok(n)
}

/// Drops `params`' heap for seeds `0..seeds`, one `line` for the report of each that did not
/// settle (and, `diagnosing`, for each object left moving); returns how many settled.
pub(super) fn settled_heaps(
    lib: &Library,
    params: &HeapParams,
    seeds: u64,
    label: &str,
    diagnosing: bool,
    line: &mut dyn FnMut(&str),
) -> Result<usize, SimError> {
    let mut settled = 0;
    for seed in 0..seeds {
        let h = sample_heap(lib, params, seed)?;
        if h.report.settled {
            settled += 1;
        } else {
            line(&format!("  {label} seed {seed}: {}", h.report));
            if diagnosing {
                diagnose(&h.state, &h.shapes, &h.report.moving, params.sim)
                    .iter()
                    .for_each(|l| line(l));
            }
        }
    }
    Ok(settled)
}
