//! What an episodes run is: the decision rules, the arms, the journaled settings and the
//! run's configuration.

use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::grasp::GraspConfig;
use crate::heap::HeapParams;
use crate::journal::{Differences, Shard};
use crate::push::PushParams;
use crate::study::rollout::Perception;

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
        let arms = |s: &Self| s.arms.iter().map(Arm::label).collect::<Vec<_>>().join(",");
        Differences::default()
            .shown("seed", &a.seed, &b.seed)
            .shown("heaps", &a.heaps, &b.heaps)
            .shown("objects", &a.objects, &b.objects)
            .debugged("count", &a.count, &b.count)
            .shown("policy/--rule", &arms(a), &arms(b))
            .shown("threshold", &a.threshold, &b.threshold)
            .debugged("max-actions", &a.max_actions, &b.max_actions)
            .shown("max-failures", &a.max_failures, &b.max_failures)
            .debugged("perception", &a.perception, &b.perception)
            .shown("grasp-seconds", &a.grasp_seconds, &b.grasp_seconds)
            .shown("push-seconds", &a.push_seconds, &b.push_seconds)
            .finish(a != b, "the run's settings")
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
