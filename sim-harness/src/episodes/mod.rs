//! Closed-loop bin clearing: whole episodes of grasps and pushes from a freshly dropped heap,
//! grasp-only against grasp-or-push, with each push policy and three decision rules, every arm
//! on the same starting heap (paired by heap seed).
//!
//! An episode runs until the bin is empty, `max_actions` actions, or `max_failures` failed
//! actions in a row. Each step the oracle scores the state with a seed of its own
//! ([`Stream::Oracle`](crate::study::Stream::Oracle) at the action's index under the heap seed: every arm draws the same
//! seed at the same step). A grasp executes the best grasp u*; it succeeds with its robust
//! quality as probability (a [`Stream::GraspSuccess`](crate::study::Stream::GraspSuccess) draw, as Algorithm 1 does), lifts the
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
//!   scored by the oracle with [`Stream::Lookahead`](crate::study::Stream::Lookahead) seeds. A real robot has no such model.
//! - psi-core: the same comparison through the core's `budge::metrics::prefer_push`, with the
//!   states predicted without simulation ([`predict_without_simulation`]).
//!
//! By concern: [`settings`] what a run is (rules, arms, settings, configuration), [`record`]
//! what an episode records, [`lookahead`] the pushes and lifts tried on copies of a heap,
//! [`run`] an episode, a heap's arms, a journaled run and its outputs.

pub mod analysis;
pub mod figures;
pub mod lookahead;
pub mod record;
pub mod run;
pub mod settings;
pub mod tables;

pub use lookahead::{predict_without_simulation, PlannedPush};
pub use record::{Action, Episode, HeapEpisodes, PsiValues, Step, Stop};
pub use run::{merge, run, run_episode, run_heap, write_outputs};
pub use settings::{
    Arm, EpisodeConfig, EpisodeSettings, Rule, DEFAULT_ACTION_SECONDS, DEFAULT_MAX_FAILURES,
    DEFAULT_THRESHOLD, JOURNAL_FORMAT, JOURNAL_FORMAT_VERSION,
};
