//! Running episodes: one arm from one heap, every arm from a sampled heap, a journaled run
//! of a shard, and the run's outputs.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use super::lookahead::{
    best_grasp, lift, overall, predict_without_simulation, seconds, try_push, PlannedPush,
};
use super::record::{Action, Episode, HeapEpisodes, PsiValues, Step, Stop};
use super::settings::{Arm, EpisodeConfig, EpisodeSettings, Rule};
use super::{analysis, figures, tables};
use crate::error::SimError;
use crate::heap::sample_heap;
use crate::objects::{Library, ObjectShape};
use crate::state::HeapState;
use crate::study::{assess, heap_seed, seed_for, Assessment, Stream};

/// Runs one arm's episode from `state` (settled, `shapes` its built shapes) with the seeds of
/// `heap_seed`.
///
/// Work: at most `max_actions` steps, each one oracle call and a grasp or a push with
/// settling; the psi rule adds a simulated push, a simulated lift and two oracle calls per
/// step, psi-core one oracle call on a single object.
pub fn run_episode(
    state: HeapState,
    shapes: Vec<ObjectShape>,
    arm: &Arm,
    config: &EpisodeConfig,
    heap_seed: u64,
) -> Result<Episode, SimError> {
    let s = &config.settings;
    let policy = arm.core_policy()?;
    let objects = state.objects.len();
    let max_actions = s.max_actions.unwrap_or(3 * objects);
    let (mut state, mut shapes) = (state, shapes);
    let mut steps = Vec::new();
    let mut failures = 0usize;
    let mut cached: Option<Assessment> = None;
    let stop = loop {
        if state.objects.is_empty() {
            break Stop::Cleared;
        }
        if failures >= s.max_failures {
            break Stop::MaxFailures;
        }
        if steps.len() >= max_actions {
            break Stop::MaxActions;
        }
        let t = steps.len() as u64;
        let now = match cached.take() {
            Some(a) => a,
            None => assess(
                &state,
                &shapes,
                &config.grasp,
                seed_for(heap_seed, Stream::Oracle, t),
            )?,
        };
        let q_now = overall(&now);
        let best = best_grasp(&now);
        let wants_push = match arm.rule {
            Rule::GraspOnly => false,
            Rule::Threshold => q_now <= s.threshold,
            Rule::Psi | Rule::PsiCore => true,
        };
        let mut chosen_push = None;
        let mut psi = None;
        if let (true, Some(p)) = (wants_push, policy) {
            if let Some(push) = try_push(&state, &shapes, p, config, heap_seed, t)? {
                let lookahead = |k: u64| seed_for(heap_seed, Stream::Lookahead, 2 * t + k);
                match (arm.rule, best) {
                    (Rule::Psi, Some((lift_id, q0))) => {
                        let after_push = overall(&assess(
                            &push.state,
                            &push.shapes,
                            &config.grasp,
                            lookahead(0),
                        )?);
                        let (lifted, lifted_shapes, _, _) =
                            lift(&state, &shapes, lift_id, &config.heap)?;
                        let after_lift = overall(&assess(
                            &lifted,
                            &lifted_shapes,
                            &config.grasp,
                            lookahead(1),
                        )?);
                        let v = PsiValues::new(after_push, after_lift, q0, q_now);
                        if v.prefers_push() {
                            chosen_push = Some(push);
                        }
                        psi = Some(v);
                    }
                    (Rule::PsiCore, Some((lift_id, q0))) => {
                        let (after_push, after_lift) = predict_without_simulation(
                            &state,
                            &shapes,
                            &now,
                            PlannedPush {
                                target: push.target,
                                vector: push.vector,
                            },
                            lift_id,
                            &config.grasp,
                            lookahead(0),
                        )?;
                        let v = PsiValues::new(after_push, after_lift, q0, q_now);
                        let expected_after_grasp = q0 * after_lift + (1.0 - q0) * q_now;
                        #[allow(clippy::cast_possible_truncation)] // qualities in [0, 1]
                        let prefer = budge::metrics::prefer_push(
                            after_push as f32,
                            q0 as f32,
                            expected_after_grasp as f32,
                        )
                        .map_err(|e| SimError::Internal(format!("core Ψ rule: {e:?}")))?;
                        if prefer {
                            chosen_push = Some(push);
                        }
                        psi = Some(v);
                    }
                    // No grasp at all: grasping earns nothing, so the planned push is taken.
                    _ => chosen_push = Some(push),
                }
            }
        }
        let step = if let Some(push) = chosen_push {
            let next = assess(
                &push.state,
                &push.shapes,
                &config.grasp,
                seed_for(heap_seed, Stream::Oracle, t + 1),
            )?;
            let success = overall(&next) > q_now;
            cached = Some(next);
            let step = Step {
                step: steps.len(),
                action: Action::Push,
                policy: Some(push.policy),
                target: Some(push.target),
                success,
                objects_left: push.state.objects.len(),
                quality_before: q_now,
                sim_seconds: push.sim_seconds,
                lost: push.lost,
                psi,
            };
            (state, shapes) = (push.state, push.shapes);
            step
        } else {
            let mut rng = Pcg64::seed_from_u64(seed_for(heap_seed, Stream::GraspSuccess, t));
            let draw: f64 = rng.random();
            let success = best.is_some_and(|(_, q)| draw < q);
            let mut lost = 0;
            let mut sim_seconds = 0.0;
            if let (true, Some((id, _))) = (success, best) {
                let (after, kept, l, settle_steps) = lift(&state, &shapes, id, &config.heap)?;
                lost = l;
                sim_seconds = seconds(settle_steps, &config.push);
                (state, shapes) = (after, kept);
            }
            Step {
                step: steps.len(),
                action: Action::Grasp,
                policy: None,
                target: best.map(|(id, _)| id),
                success,
                objects_left: state.objects.len(),
                quality_before: q_now,
                sim_seconds,
                lost,
                psi,
            }
        };
        if step.success {
            failures = 0;
        } else {
            failures += 1;
        }
        steps.push(step);
    };
    Ok(Episode {
        arm: arm.clone(),
        objects,
        stop,
        steps,
    })
}

/// Samples heap `heap_index` of the run and runs every arm's episode from it.
pub fn run_heap(
    lib: &Library,
    config: &EpisodeConfig,
    heap_index: usize,
) -> Result<HeapEpisodes, SimError> {
    let seed = heap_seed(config.settings.seed, heap_index);
    let heap = sample_heap(lib, &config.heap, seed)?;
    let objects = heap.state.objects.len();
    let episodes = config
        .settings
        .arms
        .iter()
        .map(|arm| run_episode(heap.state.clone(), heap.shapes.clone(), arm, config, seed))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(HeapEpisodes {
        heap_index,
        heap_seed: seed,
        objects,
        episodes,
    })
}

/// Runs the shard's heaps into `dir` with the journal (see [`crate::journal::run_units`]);
/// returns every heap of the shard in heap order.
pub fn run(
    lib: &Library,
    config: &EpisodeConfig,
    dir: &std::path::Path,
    resume: bool,
    progress: &(dyn Fn(&HeapEpisodes) + Sync),
) -> Result<Vec<HeapEpisodes>, SimError> {
    config.check()?;
    crate::journal::run_units(
        dir,
        &config.header(),
        resume,
        |i| run_heap(lib, config, i),
        progress,
    )?
    .read_all()
}

/// Merges the journals of `dirs` (a whole run, or each shard once).
pub fn merge(
    dirs: &[std::path::PathBuf],
) -> Result<(EpisodeSettings, Vec<HeapEpisodes>), SimError> {
    let (header, lines) = crate::journal::merge::<EpisodeSettings, HeapEpisodes>(dirs)?;
    Ok((header.settings, lines.read_all()?))
}

/// Writes `episodes.csv`, `report.json`, `report.md` and the two charts into `dir` from the
/// run's heaps (in heap order); returns the report.
pub fn write_outputs(
    settings: &EpisodeSettings,
    heaps: &[HeapEpisodes],
    dir: &std::path::Path,
) -> Result<analysis::EpisodesReport, SimError> {
    use crate::journal::publish;
    std::fs::create_dir_all(dir).map_err(crate::error::io_err(dir))?;
    let report = analysis::analyse(settings, heaps);
    publish(
        &dir.join("episodes.csv"),
        tables::episodes_csv(heaps).as_bytes(),
    )?;
    let text = serde_json::to_string_pretty(&report)
        .map_err(|e| SimError::Internal(format!("report to JSON: {e}")))?;
    publish(&dir.join("report.json"), text.as_bytes())?;
    publish(
        &dir.join("report.md"),
        tables::report_markdown(&report).as_bytes(),
    )?;
    figures::write_figures(&report, dir)?;
    Ok(report)
}
