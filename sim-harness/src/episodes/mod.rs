//! Closed-loop bin clearing: whole episodes of grasps and pushes from a freshly dropped heap,
//! grasp-only against grasp-or-push, with each push policy and three decision rules, every arm
//! on the same starting heap (paired by heap seed).
//!
//! An episode runs until the bin is empty, `max_actions` actions, or `max_failures` failed
//! actions in a row. Each step the oracle scores the state with a seed of its own
//! ([`Stream::Oracle`] at the action's index under the heap seed: every arm draws the same
//! seed at the same step). A grasp executes the best grasp u*; it succeeds with its robust
//! quality as probability (a [`Stream::GraspSuccess`] draw, as Algorithm 1 does), lifts the
//! object and the rest settle. A push succeeds when Q*_o after it (the next step's oracle)
//! exceeds Q*_o before it.
//!
//! Rules (see [`Rule`]):
//! - grasp-only: always grasp (Dex-Net's greedy baseline).
//! - threshold: push with the policy when Q*_o <= τ, else grasp; no push found: grasp.
//! - psi (§III-C with a simulator lookahead, an oracle upper bound): push when Ψ_p > Ψ_g with
//!   Ψ_p = Q(u*_g,1, x_p,1) and, in expectation over the grasp's outcome,
//!   Ψ_g = q0 + q0·Q(x_lift) + (1 − q0)·Q(x0), where q0 is u*'s robust quality; x_p,1 and
//!   x_lift are predicted by simulating the push and the lift in a copy of the world, and
//!   scored by the oracle with [`Stream::Lookahead`] seeds. A real robot has no such model.
//! - psi-core: the same comparison through the core's `budge::metrics::prefer_push`, with the
//!   states predicted without simulation ([`predict_without_simulation`]).

pub mod analysis;
pub mod figures;

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use crate::episode::plan_and_push_on;
use crate::error::SimError;
use crate::grasp::GraspConfig;
use crate::heap::{kept_shapes, sample_heap, settle_and_remove_lost, HeapParams};
use crate::journal::Shard;
use crate::objects::{Library, ObjectShape};
use crate::push::PushParams;
use crate::state::HeapState;
use crate::study::rollout::{perceive, Perception};
use crate::study::{assess, heap_seed, seed_for, Assessment, Stream};
use crate::world::World;

/// Name written in the episodes journal's header.
pub const JOURNAL_FORMAT: &str = "budge-sim-episodes-journal";
/// Version of the episodes journal layout.
pub const JOURNAL_FORMAT_VERSION: u32 = 1;

/// Default Q*_o threshold of the threshold rule (Dex-Net's cut, as the study's).
pub const DEFAULT_THRESHOLD: f64 = 0.5;
/// Default consecutive failed actions that end an episode.
pub const DEFAULT_MAX_FAILURES: usize = 3;
/// Default seconds per grasp and per push. The paper's Eq. 1 assumes one constant time per
/// action; 12 s is the cycle Dex-Net 4.0 reports ("more than 300 mean picks per hour",
/// Mahler et al., Science Robotics 4(26) eaau4984, 2019: 3600 s / 300 picks).
pub const DEFAULT_ACTION_SECONDS: f64 = 12.0;

/// How an arm chooses between pushing and grasping.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Rule {
    /// Always grasp.
    GraspOnly,
    /// Push when Q*_o <= τ.
    Threshold,
    /// §III-C's Ψ with a simulated one-step lookahead (an oracle upper bound).
    Psi,
    /// §III-C's Ψ through the core's rule, states predicted without simulation.
    PsiCore,
}

impl Rule {
    /// The name in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::GraspOnly => "grasp-only",
            Self::Threshold => "threshold",
            Self::Psi => "psi",
            Self::PsiCore => "psi-core",
        }
    }

    /// Parses `threshold`, `psi` or `psi-core` (grasp-only is `--policy none`).
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "threshold" => Ok(Self::Threshold),
            "psi" => Ok(Self::Psi),
            "psi-core" => Ok(Self::PsiCore),
            _ => Err(format!(
                "`{s}` is not a rule (threshold, psi, psi-core; grasp-only is --policy none)"
            )),
        }
    }
}

/// One arm: a rule and, except for grasp-only, a push policy.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Arm {
    /// The decision rule.
    pub rule: Rule,
    /// The push policy's name (`None` for grasp-only).
    pub policy: Option<String>,
}

impl Arm {
    /// Dex-Net's greedy baseline.
    pub fn grasp_only() -> Self {
        Self {
            rule: Rule::GraspOnly,
            policy: None,
        }
    }

    /// `grasp-only`, or `RULE/POLICY`; the psi arm says it is an oracle upper bound.
    pub fn label(&self) -> String {
        match &self.policy {
            None => self.rule.name().into(),
            Some(p) if self.rule == Rule::Psi => format!("psi/{p} (oracle upper bound)"),
            Some(p) => format!("{}/{p}", self.rule.name()),
        }
    }

    /// The core's policy of this arm.
    pub fn core_policy(&self) -> Result<Option<budge::Policy>, SimError> {
        match &self.policy {
            None => Ok(None),
            Some(name) => budge::Policy::ALL
                .into_iter()
                .find(|p| p.name() == name)
                .map(Some)
                .ok_or_else(|| SimError::InvalidParameter(format!("unknown policy `{name}`"))),
        }
    }
}

/// Everything that decides an episodes run's numbers (the journal header's settings).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeSettings {
    /// Run seed; heap i is sampled from `heap_seed(seed, i)`, as the study's heaps are.
    pub seed: u64,
    /// Starting heaps (each run under every arm).
    pub heaps: usize,
    /// `procedural`, `library`, or the mesh folder.
    pub objects: String,
    /// Objects dropped per heap (`None`: the sampler's 3..=10).
    pub count: Option<usize>,
    /// The arms, grasp-only first.
    pub arms: Vec<Arm>,
    /// τ of the threshold rule.
    pub threshold: f64,
    /// Most actions per episode (`None`: 3 × the objects in the bin at the start).
    pub max_actions: Option<usize>,
    /// Consecutive failed actions that end an episode.
    pub max_failures: usize,
    /// What the push planner sees.
    pub perception: Perception,
    /// Seconds a grasp takes (picks per hour).
    pub grasp_seconds: f64,
    /// Seconds a push takes.
    pub push_seconds: f64,
}

impl EpisodeSettings {
    /// Checks ranges (at least one heap, τ in 0..=1, failures and actions at least 1, positive
    /// finite action times, grasp-only first and each arm's policy known).
    pub fn check(&self) -> Result<(), SimError> {
        let bad = |m: String| Err(SimError::InvalidParameter(m));
        if self.heaps == 0 {
            return bad("--heaps: at least one heap".into());
        }
        if !(0.0..=1.0).contains(&self.threshold) {
            return bad(format!(
                "--threshold {} must be within 0..=1 (a grasp success probability)",
                self.threshold
            ));
        }
        if self.max_failures == 0 || self.max_actions == Some(0) {
            return bad("--max-failures and --max-actions must be at least 1".into());
        }
        for (name, s) in [
            ("--grasp-seconds", self.grasp_seconds),
            ("--push-seconds", self.push_seconds),
        ] {
            if !(s.is_finite() && s > 0.0) {
                return bad(format!("{name} {s} must be a positive number of seconds"));
            }
        }
        if self.arms.first() != Some(&Arm::grasp_only()) {
            return Err(SimError::Internal(
                "the grasp-only arm must come first".into(),
            ));
        }
        for a in &self.arms {
            a.core_policy()?;
        }
        Ok(())
    }
}

impl crate::journal::Settings for EpisodeSettings {
    const FORMAT: &'static str = JOURNAL_FORMAT;
    const VERSION: u32 = JOURNAL_FORMAT_VERSION;
    const KIND: &'static str = "episodes run";
    const UNIT: &'static str = "heap";

    fn units(&self) -> usize {
        self.heaps
    }

    fn differences(&self, b: &Self) -> Vec<String> {
        let a = self;
        let mut out = Vec::new();
        let mut cmp = |name: &str, x: String, y: String| {
            if x != y {
                out.push(format!("--{name}: journal {x}, now {y}"));
            }
        };
        let arms = |s: &Self| s.arms.iter().map(Arm::label).collect::<Vec<_>>().join(",");
        cmp("seed", a.seed.to_string(), b.seed.to_string());
        cmp("heaps", a.heaps.to_string(), b.heaps.to_string());
        cmp("objects", a.objects.clone(), b.objects.clone());
        cmp("count", format!("{:?}", a.count), format!("{:?}", b.count));
        cmp("policy/--rule", arms(a), arms(b));
        cmp(
            "threshold",
            a.threshold.to_string(),
            b.threshold.to_string(),
        );
        cmp(
            "max-actions",
            format!("{:?}", a.max_actions),
            format!("{:?}", b.max_actions),
        );
        cmp(
            "max-failures",
            a.max_failures.to_string(),
            b.max_failures.to_string(),
        );
        cmp(
            "perception",
            format!("{:?}", a.perception),
            format!("{:?}", b.perception),
        );
        cmp(
            "grasp-seconds",
            a.grasp_seconds.to_string(),
            b.grasp_seconds.to_string(),
        );
        cmp(
            "push-seconds",
            a.push_seconds.to_string(),
            b.push_seconds.to_string(),
        );
        if out.is_empty() && a != b {
            out.push("the run's settings".into());
        }
        out
    }
}

/// Everything an episodes run needs besides the mesh library.
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeConfig {
    /// What the run is (reported and journaled).
    pub settings: EpisodeSettings,
    /// How heaps are sampled.
    pub heap: HeapParams,
    /// The oracle's configuration (its friction replaced by each heap's own).
    pub grasp: GraspConfig,
    /// The planner's configuration.
    pub planner: budge::Config,
    /// How pushes are executed.
    pub push: PushParams,
    /// The units this process runs.
    pub shard: Shard,
}

impl EpisodeConfig {
    /// The configuration of `settings` on heaps of `heap` (its object count replaced by the
    /// settings'), with the default oracle, planner and push parameters.
    pub fn new(settings: EpisodeSettings, heap: HeapParams, shard: Shard) -> Self {
        Self {
            heap: HeapParams {
                count: settings.count,
                ..heap
            },
            settings,
            grasp: GraspConfig::default(),
            planner: budge::Config::default(),
            push: PushParams::default(),
            shard,
        }
    }

    /// Checks the settings, the oracle, the planner and the shard.
    pub fn check(&self) -> Result<(), SimError> {
        self.settings.check()?;
        if !self.shard.is_valid() {
            return Err(SimError::InvalidParameter(format!(
                "shard {}: the index must be below the count",
                self.shard
            )));
        }
        budge::Planner::new(self.planner)
            .map_err(|e| SimError::InvalidParameter(format!("planner configuration: {e}")))?;
        self.grasp
            .validate()
            .map_err(|e| SimError::InvalidParameter(e.to_string()))
    }

    /// The journal header of this run.
    pub fn header(&self) -> crate::journal::Header<EpisodeSettings> {
        crate::journal::Header::new(self.settings.clone(), self.shard)
    }
}

/// What an action was.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Action {
    /// The best grasp u* was executed.
    Grasp,
    /// The policy's push was executed.
    Push,
}

/// The two sides of the Ψ comparison at one step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PsiValues {
    /// Q(u*_g,1, x_p,1): the best grasp after the push (simulated or predicted).
    pub after_push: f64,
    /// Q(u*_g,1) after a successful lift of u*'s object (simulated or predicted).
    pub after_lift: f64,
    /// q0, u*'s robust quality, E[R(u_g,0)].
    pub grasp_quality: f64,
    /// Q*_o of the current state, Q(x0).
    pub now: f64,
    /// Ψ_p = `after_push`.
    pub psi_push: f64,
    /// Ψ_g = q0 + q0·`after_lift` + (1 − q0)·`now`.
    pub psi_grasp: f64,
}

impl PsiValues {
    /// Ψ_p and Ψ_g of the three qualities (§III-C in expectation over the grasp's outcome).
    pub fn new(after_push: f64, after_lift: f64, grasp_quality: f64, now: f64) -> Self {
        let q0 = grasp_quality;
        Self {
            after_push,
            after_lift,
            grasp_quality,
            now,
            psi_push: after_push,
            psi_grasp: q0 + q0 * after_lift + (1.0 - q0) * now,
        }
    }

    /// Whether Ψ_p > Ψ_g.
    pub fn prefers_push(&self) -> bool {
        self.psi_push > self.psi_grasp
    }
}

/// One action of an episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Step {
    /// The action's index in the episode.
    pub step: usize,
    /// Grasp or push.
    pub action: Action,
    /// The push policy (pushes only).
    pub policy: Option<String>,
    /// The grasped or pushed object (none when no grasp was found).
    pub target: Option<u32>,
    /// A grasp lifted its object; a push raised Q*_o.
    pub success: bool,
    /// Objects in the bin after the action.
    pub objects_left: usize,
    /// Q*_o of the state the action was chosen on.
    pub quality_before: f64,
    /// Simulated seconds of the action (pusher motion and settling; a lift's settling).
    pub sim_seconds: f64,
    /// Objects that left the bin or sank during the action (removed, not picked).
    pub lost: usize,
    /// The Ψ comparison, under the Ψ rules.
    pub psi: Option<PsiValues>,
}

/// Why an episode ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stop {
    /// The bin is empty.
    Cleared,
    /// `max_actions` actions were taken.
    MaxActions,
    /// `max_failures` actions in a row failed.
    MaxFailures,
}

/// One arm's episode on one heap.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Episode {
    /// The arm.
    pub arm: Arm,
    /// Objects in the bin at the start.
    pub objects: usize,
    /// Why it ended.
    pub stop: Stop,
    /// Every action, in order.
    pub steps: Vec<Step>,
}

impl Episode {
    /// Objects lifted out.
    pub fn picks(&self) -> usize {
        self.steps
            .iter()
            .filter(|s| s.action == Action::Grasp && s.success)
            .count()
    }

    /// Grasps attempted.
    pub fn grasps(&self) -> usize {
        self.steps
            .iter()
            .filter(|s| s.action == Action::Grasp)
            .count()
    }

    /// Pushes executed.
    pub fn pushes(&self) -> usize {
        self.steps.len() - self.grasps()
    }
}

/// One journal line: every arm's episode from one starting heap.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeapEpisodes {
    /// Index of the heap in the run.
    pub heap_index: usize,
    /// Its seed (the pairing key).
    pub heap_seed: u64,
    /// Objects in the bin after the drop.
    pub objects: usize,
    /// One per arm, in the settings' order.
    pub episodes: Vec<Episode>,
}

impl crate::journal::Line for HeapEpisodes {
    fn index(&self) -> usize {
        self.heap_index
    }
}

fn seconds(steps: usize, params: &PushParams) -> f64 {
    #[allow(clippy::cast_precision_loss)] // step counts are far below 2^52
    let s = steps as f64;
    s * f64::from(params.sim.dt)
}

/// The best grasp of an assessment: its object and robust quality.
fn best_grasp(a: &Assessment) -> Option<(u32, f64)> {
    a.quality
        .as_ref()
        .and_then(|q| q.best_overall)
        .map(|b| (b.object_id, b.scored.quality))
}

/// Q*_o of an assessment (0 for an empty bin).
fn overall(a: &Assessment) -> f64 {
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
fn lift(
    state: &HeapState,
    shapes: &[ObjectShape],
    id: u32,
    params: &HeapParams,
) -> Result<(HeapState, Vec<ObjectShape>, usize, usize), SimError> {
    // Restored awake: whatever rested on the lifted object must fall.
    let mut awake = state.clone();
    for o in &mut awake.objects {
        o.asleep = false;
    }
    let mut world = World::from_state(&awake, shapes, params.sim)?;
    if world.remove_objects(&[id]) != 1 {
        return Err(SimError::Internal(format!(
            "object {id} to lift is not in the heap"
        )));
    }
    let settled = settle_and_remove_lost(&mut world);
    let after = world.state();
    let kept = kept_shapes(state, shapes, &after);
    Ok((after, kept, settled.lost().len(), settled.settled.steps))
}

/// The outcome of a planned, executed push, not yet committed.
struct PushTry {
    policy: String,
    target: u32,
    vector: [f32; 2],
    state: HeapState,
    shapes: Vec<ObjectShape>,
    sim_seconds: f64,
    lost: usize,
}

fn try_push(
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
    )
}

/// Merges the journals of `dirs` (a whole run, or each shard once).
pub fn merge(
    dirs: &[std::path::PathBuf],
) -> Result<(EpisodeSettings, Vec<HeapEpisodes>), SimError> {
    let (header, lines) = crate::journal::merge::<EpisodeSettings, HeapEpisodes>(dirs)?;
    Ok((header.settings, lines))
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
        analysis::episodes_csv(heaps).as_bytes(),
    )?;
    let text = serde_json::to_string_pretty(&report)
        .map_err(|e| SimError::Internal(format!("report to JSON: {e}")))?;
    publish(&dir.join("report.json"), text.as_bytes())?;
    publish(
        &dir.join("report.md"),
        analysis::report_markdown(&report).as_bytes(),
    )?;
    figures::write_figures(&report, dir)?;
    Ok(report)
}
