//! Pushes and lifts tried on copies of a heap (the psi rules' lookahead and the pushes an
//! episode executes), and the psi-core prediction made without simulating.

use super::settings::EpisodeConfig;
use crate::episode::plan_and_push_on;
use crate::error::SimError;
use crate::grasp::GraspConfig;
use crate::heap::{kept_shapes, HeapParams};
use crate::objects::ObjectShape;
use crate::push::PushParams;
use crate::state::HeapState;
use crate::study::dataset::remove_and_settle;
use crate::study::rollout::perceive;
use crate::study::{assess, seed_for, Assessment, Stream};

pub(super) fn seconds(steps: usize, params: &PushParams) -> f64 {
    #[allow(clippy::cast_precision_loss)] // step counts are far below 2^52
    let s = steps as f64;
    s * f64::from(params.sim.dt)
}

/// The best grasp of an assessment: its object and robust quality.
pub(super) fn best_grasp(a: &Assessment) -> Option<(u32, f64)> {
    a.quality
        .as_ref()
        .and_then(|q| q.best_overall)
        .map(|b| (b.object_id, b.scored.quality))
}

/// Q*_o of an assessment (0 for an empty bin).
pub(super) fn overall(a: &Assessment) -> f64 {
    a.qualities().overall
}

/// A planned push as the ψ-core predictor sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlannedPush {
    /// The pushed object's id.
    pub target: u32,
    /// From the push's start to its end, bin frame, metres.
    pub vector: [f32; 2],
}

/// The ψ-core predictions of Q after the push and after the lift, made without simulating
/// either, from the current oracle result and the planned push alone:
/// - after a lift of u*'s object k: the best per-object quality of the other objects in x0
///   (lifting k can only uncover grasps, so this is a cautious prediction);
/// - after the push of target t: the better of the other objects' best quality and t's
///   quality alone where the planned push leaves it (t translated by the push vector from
///   start to end, every other object removed, no physics step): the planners aim to isolate
///   the target, and this predicts the grasp such an isolation would give.
///
/// Returns `(after_push, after_lift)`.
pub fn predict_without_simulation(
    state: &HeapState,
    shapes: &[ObjectShape],
    now: &Assessment,
    push: PlannedPush,
    lift_target: u32,
    grasp: &GraspConfig,
    seed: u64,
) -> Result<(f64, f64), SimError> {
    let per_object: Vec<(u32, f64)> = now
        .quality
        .as_ref()
        .map(|q| {
            q.objects
                .iter()
                .map(|o| (o.id, o.best_overall().map_or(0.0, |g| g.quality)))
                .collect()
        })
        .unwrap_or_default();
    let best_except = |id: u32| {
        per_object
            .iter()
            .filter(|(i, _)| *i != id)
            .map(|(_, q)| *q)
            .fold(0.0_f64, f64::max)
    };
    let after_lift = best_except(lift_target);
    let Some(k) = state.objects.iter().position(|o| o.id == push.target) else {
        return Err(SimError::Internal(format!(
            "push target {} is not in the heap",
            push.target
        )));
    };
    let mut alone = state.clone();
    let mut o = state.objects[k].clone();
    o.translation[0] += push.vector[0];
    o.translation[1] += push.vector[1];
    alone.objects = vec![o];
    let target_alone = overall(&assess(&alone, &shapes[k..=k], grasp, seed)?);
    Ok((best_except(push.target).max(target_alone), after_lift))
}

/// A lift of object `id` and the rest settling (as the study's Algorithm 1 lifts, with the
/// settling steps counted): the state after, its shapes, the objects lost while settling, and
/// the settling's steps.
pub(super) fn lift(
    state: &HeapState,
    shapes: &[ObjectShape],
    id: u32,
    params: &HeapParams,
) -> Result<(HeapState, Vec<ObjectShape>, usize, usize), SimError> {
    let (after, kept, lost, steps) = remove_and_settle(state, shapes, id, params)?;
    Ok((after, kept, lost.len(), steps))
}

/// The outcome of a planned, executed push, not yet committed.
pub(super) struct PushTry {
    pub(super) policy: String,
    pub(super) target: u32,
    pub(super) vector: [f32; 2],
    pub(super) state: HeapState,
    pub(super) shapes: Vec<ObjectShape>,
    pub(super) sim_seconds: f64,
    pub(super) lost: usize,
}

pub(super) fn try_push(
    state: &HeapState,
    shapes: &[ObjectShape],
    policy: budge::Policy,
    config: &EpisodeConfig,
    heap_seed: u64,
    step: u64,
) -> Result<Option<PushTry>, SimError> {
    let clusters = match perceive(
        state,
        shapes,
        config.settings.perception,
        seed_for(heap_seed, Stream::Camera, step),
    ) {
        Ok(c) => c,
        Err(SimError::Plan(_)) => return Ok(None),
        Err(e) => return Err(e),
    };
    let run = match plan_and_push_on(
        state,
        shapes,
        &clusters,
        policy,
        seed_for(heap_seed, Stream::Baseline, step),
        &config.planner,
        &config.push,
    ) {
        Ok(run) => run,
        Err(SimError::Plan(_)) => return Ok(None),
        Err(e) => return Err(e),
    };
    let after = run.outcome.state;
    let after_shapes = kept_shapes(state, shapes, &after);
    Ok(Some(PushTry {
        policy: policy.name().into(),
        target: run.push.target_id,
        vector: [
            run.push.end[0] - run.push.start[0],
            run.push.end[1] - run.push.start[1],
        ],
        lost: state.objects.len() - after.objects.len(),
        sim_seconds: seconds(
            run.outcome.motion_steps + run.outcome.report.steps,
            &config.push,
        ),
        state: after,
        shapes: after_shapes,
    }))
}
