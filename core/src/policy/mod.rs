//! The five push policies of §V behind one [`Planner`].
//!
//! Every policy builds candidate pushes with [`Planner`]'s shared construction, so every push
//! line passes through the target's centroid: the pusher is lowered `standoff` behind the
//! target's footprint on that line and travels `standoff + push_length`, shortened to stay in
//! the bin. Candidates go through the [`clearance`](crate::clearance) checker; a policy
//! returns its best admissible one or [`PlanError::NoAdmissiblePush`].
//!
//! The free-space point that three policies share is in `free_space_point.rs`.
//!
//! Work bounds below use `n` clusters (at most `K`), `H` = `HULL_CAPACITY` and "one gap" =
//! one Minkowski difference of two hulls (`2 H` merge steps) and one pass over its at most
//! `2 H` edges. A clearance check costs at most `n` exact pusher tests.

mod boundary_shear;
mod cluster_diffusion;
mod free_space;
mod free_space_point;
mod max_clearance;
mod quasi_random;

use core::fmt;

use crate::clearance::{self, Contact, Strictness};
use crate::config::{Config, ConfigError, Proximity, TargetAtWall};
use crate::geometry::{norm, xy, V2};
use crate::scene::Scene;

/// One of the paper's five policies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Policy {
    /// §V-A: a random object pushed a fixed length in a random direction, clipped to the bin.
    /// Score: the draw (1-based) that gave an executable push.
    QuasiRandom,
    /// §V-B: push one of the two closest objects along their boundary. Score: cosine between
    /// the push and the pushed object's free-space direction.
    BoundaryShear,
    /// §V-C: push one of the two closest objects toward its free-space point. Score: distance
    /// from the pushed object's centroid to its free-space point (m).
    FreeSpace,
    /// §V-D: the push with the largest ratio of forward to backward clearance. Score: that
    /// ratio.
    MaxClearance,
    /// §V-E: push an object away from the centre of its cluster of one to three. Score: cosine
    /// between the push and the object's free-space direction.
    ClusterDiffusion,
}

impl Policy {
    /// All five, in the paper's order.
    pub const ALL: [Policy; 5] = [
        Policy::QuasiRandom,
        Policy::BoundaryShear,
        Policy::FreeSpace,
        Policy::MaxClearance,
        Policy::ClusterDiffusion,
    ];

    /// The policy's snake_case name, as the command line and JSON spell it.
    pub fn name(self) -> &'static str {
        match self {
            Policy::QuasiRandom => "quasi_random",
            Policy::BoundaryShear => "boundary_shear",
            Policy::FreeSpace => "free_space",
            Policy::MaxClearance => "max_clearance",
            Policy::ClusterDiffusion => "cluster_diffusion",
        }
    }

    /// The policy with this [`name`](Policy::name).
    pub fn from_name(name: &str) -> Option<Policy> {
        Policy::ALL.into_iter().find(|p| p.name() == name)
    }
}

impl fmt::Display for Policy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A planned linear push (§III-B: a segment at constant height), bin frame, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct PushAction {
    /// The policy that planned it.
    pub policy: Policy,
    /// Index of the target cluster in the scene.
    pub target: usize,
    /// Where the closed gripper is lowered to (m); `start[2] == end[2]` is the push height.
    pub start: [f32; 3],
    /// Where the gripper stops before it is raised (m).
    pub end: [f32; 3],
    /// The quantity the policy maximised (see each [`Policy`] variant).
    pub score: f32,
    /// Pusher travel from `start` to first contact with the target (m).
    pub travel_to_contact: f32,
    /// Candidate pushes the policy generated.
    pub candidates: u16,
    /// Of those, how many went through the clearance checker.
    pub checked: u16,
}

impl PushAction {
    /// Unit push direction in the floor plane.
    pub fn direction(&self) -> [f32; 2] {
        let d = xy(self.end) - xy(self.start);
        let n = norm(d);
        if n > 0.0 {
            [d.x / n, d.y / n]
        } else {
            [0.0, 0.0]
        }
    }
}

/// Why no push was planned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum PlanError {
    /// The scene holds no clusters.
    NoClusters,
    /// The policy needs more clusters than the scene holds (boundary shear needs two).
    TooFewClusters {
        /// Clusters the policy needs.
        needed: usize,
        /// Clusters in the scene.
        given: usize,
    },
    /// Every candidate failed the clearance checker.
    NoAdmissiblePush {
        /// Candidates tried.
        candidates: u16,
    },
}

impl fmt::Display for PlanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NoClusters => f.write_str("the scene has no clusters"),
            Self::TooFewClusters { needed, given } => {
                write!(
                    f,
                    "the policy needs {needed} clusters, the scene has {given}"
                )
            }
            Self::NoAdmissiblePush { candidates } => {
                write!(f, "none of {candidates} candidate pushes is admissible")
            }
        }
    }
}

impl core::error::Error for PlanError {}

/// Plans pushes with one checked [`Config`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Planner {
    config: Config,
}

impl Planner {
    /// A planner over a checked configuration.
    pub fn new(config: Config) -> Result<Self, ConfigError> {
        config.check()?;
        Ok(Self { config })
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// Plans one push with `policy`. `seed` drives the quasi-random baseline and is ignored
    /// by the other (deterministic) policies. The same scene, config, policy and seed give the
    /// same bits on every target.
    ///
    /// Worst-case work, with `n` clusters, `G` = `free_space_grid`, `R` =
    /// `free_space_refinements`, `F = G² + 25 R` free-space evaluations of `n` gaps each, `S` =
    /// `search_directions`, `C` = `clearance_directions`, `A` = `quasi_random_attempts`:
    /// - quasi-random: `A` clearance checks;
    /// - boundary shear: `n²/2` gaps, 2 free-space searches, 4 checks;
    /// - free space: `n²/2` gaps, 2 free-space searches, `2 S` checks;
    /// - maximum clearance: `n ⌈C/32⌉ (n - 1)` exact pair sweeps (a Minkowski difference of at
    ///   most `2 H` vertices walked by up to 32 directions both ways), at most `n C` checks;
    /// - cluster diffusion: `n²/2` gaps, `n` union rounds of `n²` comparisons, `n` free-space
    ///   searches, `n` checks.
    // A real call, never inlined: its stack frames lie below the caller's, where the
    // firmware measures them per call (and a caller can size its stack per call).
    #[inline(never)]
    pub fn plan<const K: usize, const P: usize>(
        &self,
        scene: &Scene<K, P>,
        policy: Policy,
        seed: u64,
    ) -> Result<PushAction, PlanError> {
        if scene.is_empty() {
            return Err(PlanError::NoClusters);
        }
        let ctx = Context {
            scene,
            config: &self.config,
        };
        let result = match policy {
            Policy::QuasiRandom => quasi_random::plan(&ctx, seed),
            Policy::BoundaryShear => boundary_shear::plan(&ctx),
            Policy::FreeSpace => free_space::plan(&ctx),
            Policy::MaxClearance => max_clearance::plan(&ctx),
            Policy::ClusterDiffusion => cluster_diffusion::plan(&ctx),
        };
        debug!("planned {}: ok = {}", policy, result.is_ok());
        result
    }
}

/// What every policy reads.
pub(crate) struct Context<'a, const K: usize, const P: usize> {
    pub(crate) scene: &'a Scene<K, P>,
    pub(crate) config: &'a Config,
}

/// A candidate push built by [`Context::candidate`], not yet checked.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Candidate {
    pub(crate) target: usize,
    pub(crate) start: [f32; 3],
    pub(crate) end: [f32; 3],
}

/// Running best admissible candidate and counters, shared by the policies.
pub(crate) struct Best {
    policy: Policy,
    found: Option<(Candidate, Contact, f32)>,
    pub(crate) candidates: u16,
    pub(crate) checked: u16,
}

impl Best {
    pub(crate) fn new(policy: Policy) -> Self {
        Self {
            policy,
            found: None,
            candidates: 0,
            checked: 0,
        }
    }

    /// Score a candidate would have to beat (strictly) to replace the current best.
    pub(crate) fn bar(&self) -> f32 {
        self.found.map_or(f32::NEG_INFINITY, |(_, _, s)| s)
    }

    /// Counts one generated candidate; when it could beat the current best, checks it and
    /// keeps it if admissible. Earlier candidates win ties, so the order is the tie-break.
    pub(crate) fn offer<const K: usize, const P: usize>(
        &mut self,
        ctx: &Context<'_, K, P>,
        candidate: Option<Candidate>,
        score: f32,
        strictness: Strictness,
    ) -> bool {
        self.candidates = self.candidates.saturating_add(1);
        let Some(c) = candidate else { return false };
        if score.is_nan() || score <= self.bar() {
            return false;
        }
        self.checked = self.checked.saturating_add(1);
        match clearance::check(ctx.scene, ctx.config, c.target, c.start, c.end, strictness) {
            Ok(contact) => {
                self.found = Some((c, contact, score));
                true
            }
            Err(_reason) => {
                trace!("candidate on {} refused: {}", c.target, _reason);
                false
            }
        }
    }

    /// Counts one generated candidate whose check `verdict` the caller already has, and keeps
    /// it when admissible and its score beats the best. A policy whose score is dear (a
    /// free-space search) checks first and scores only admissible candidates; every checked
    /// candidate is counted in `checked`.
    pub(crate) fn offer_checked(
        &mut self,
        candidate: Candidate,
        verdict: Result<Contact, clearance::Inadmissible>,
        score: impl FnOnce() -> f32,
    ) {
        self.candidates = self.candidates.saturating_add(1);
        self.checked = self.checked.saturating_add(1);
        let Ok(contact) = verdict else {
            return;
        };
        let score = score();
        if !score.is_nan() && score > self.bar() {
            self.found = Some((candidate, contact, score));
        }
    }

    pub(crate) fn finish(self) -> Result<PushAction, PlanError> {
        let (c, contact, score) = self.found.ok_or(PlanError::NoAdmissiblePush {
            candidates: self.candidates,
        })?;
        Ok(PushAction {
            policy: self.policy,
            target: c.target,
            start: c.start,
            end: c.end,
            score,
            travel_to_contact: contact.travel_to_contact,
            candidates: self.candidates,
            checked: self.checked,
        })
    }
}

impl<const K: usize, const P: usize> Context<'_, K, P> {
    /// The push of `target` along unit `dir` through its centroid: lowered `standoff` behind
    /// its footprint, travelling `standoff + length`, shortened to stay in the bin and, with
    /// [`TargetAtWall::Stop`], so that the target carried from contact (at `standoff` or
    /// later) stops `collision_margin` short of the walls, and with
    /// [`TargetAtWall::StopChain`] so does every footprint it pushes ahead of it. `None` when the target is too low
    /// to push or the pusher cannot be placed.
    pub(crate) fn candidate(&self, target: usize, dir: V2, length: f32) -> Option<Candidate> {
        let f = self.scene.footprints().get(target)?;
        let z = clearance::push_height(f, self.config)?;
        let c = f.centre();
        // §V: the push line passes through the centre-of-mass estimate. Distance from the
        // centroid back to the footprint's rear along the line:
        let back = f.hull.support(-dir) + c.dot(&dir);
        let pusher = self.scene.pusher();
        let start = c - dir * (back + self.config.standoff + 0.5 * pusher.thickness);
        let room = clearance::max_travel(
            self.scene.bin(),
            pusher,
            start,
            dir,
            self.config.collision_margin,
        );
        let mut travel = (self.config.standoff + length).min(room);
        let margin = self.config.collision_margin;
        let carried = match self.config.target_at_wall {
            TargetAtWall::Ignore => f32::INFINITY,
            TargetAtWall::Stop => clearance::footprint_room(self.scene.bin(), f, dir, margin),
            TargetAtWall::StopChain => {
                let limit = travel - self.config.standoff;
                clearance::chain_room(self.scene, target, dir, margin, limit).0
            }
        };
        travel = travel.min(self.config.standoff + carried);
        if travel.is_nan() || travel <= 0.0 {
            return None;
        }
        let end = start + dir * travel;
        Some(Candidate {
            target,
            start: [start.x, start.y, z],
            end: [end.x, end.y, z],
        })
    }

    /// Distance between clusters `i` and `j` under the configured [`Proximity`] (m).
    pub(crate) fn distance(&self, i: usize, j: usize) -> f32 {
        let fs = self.scene.footprints();
        let (Some(a), Some(b)) = (fs.get(i), fs.get(j)) else {
            return f32::INFINITY;
        };
        match self.config.proximity {
            Proximity::Centroid => norm(a.centre() - b.centre()),
            Proximity::Footprint => footprint_gap(a, b),
        }
    }

    /// §V-B/C step 1: the two clusters at the smallest [`distance`](Self::distance), lowest
    /// indices on ties; `None` with fewer than two. Work: `n²/2` distances.
    pub(crate) fn closest_pair(&self) -> Option<(usize, usize)> {
        let n = self.scene.len();
        let mut best: Option<(usize, usize, f32)> = None;
        for i in 0..n {
            for j in (i + 1)..n {
                // No distance is below 0: the first pair at 0 is the answer.
                if best.is_some_and(|(_, _, b)| b <= 0.0) {
                    return best.map(|(i, j, _)| (i, j));
                }
                let d = self.distance(i, j);
                if best.is_none_or(|(_, _, b)| d < b) {
                    best = Some((i, j, d));
                }
            }
        }
        best.map(|(i, j, _)| (i, j))
    }
}

/// Gap between two footprints (m), 0 when they overlap. A centroid strictly inside the other
/// hull is an overlap found without their Minkowski difference: in a stacked heap every pair
/// is one.
pub(crate) fn footprint_gap(a: &crate::Footprint, b: &crate::Footprint) -> f32 {
    if b.hull.holds_strictly(a.centre()) || a.hull.holds_strictly(b.centre()) {
        return 0.0;
    }
    clearance::gap(&a.hull, V2::zeros(), &b.hull)
}

#[cfg(test)]
pub(crate) mod tests;
