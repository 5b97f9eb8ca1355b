//! Every planning parameter in one place, with the paper's values where it gives them.

use core::fmt;

/// How the policies measure the distance between two objects (§III-A).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Proximity {
    /// Distance between centroids, the paper's approximation "for computational efficiency".
    Centroid,
    /// Gap between floor footprints (exact, between the convex hulls): two long objects side by side
    /// are close even when their centroids are far apart. The default.
    Footprint,
}

/// What a push does with a target it would carry into a wall.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum TargetAtWall {
    /// Shorten the push so the target's footprint, carried along the push from first
    /// contact, stops `collision_margin` short of the walls; the clearance checker refuses a
    /// push that would carry it further (and, like any push, one that leaves less than
    /// `min_push_travel` past contact). The default: a push into a wall moves nothing and
    /// jams a real robot. The paper does not do this.
    Stop,
    /// As [`TargetAtWall::Stop`], and every footprint the target pushes ahead of it (the
    /// chain its carried hull meets, and theirs in turn) stops `collision_margin` short of
    /// the walls too: a push into a neighbour that lies against a wall jams as well. Not the
    /// default: it shortens one of the promise corpus' 75 stalled pushes (still stalled) and
    /// refuses none, and it costs up to `n (n - 1)` more exact sweeps per candidate (README, "What the
    /// clearance checker promises").
    StopChain,
    /// The paper's behaviour: a push is clipped only so that the pusher stays in the bin, and
    /// may drive its target into a wall.
    Ignore,
}

/// Planning parameters (metres, radians). [`Config::default`] documents each default.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Config {
    /// Distance model for "closest objects" and free-space points.
    pub proximity: Proximity,
    /// Whether pushes stop the target short of the walls ([`TargetAtWall::Stop`]) or may
    /// drive it into them, as in the paper ([`TargetAtWall::Ignore`]).
    pub target_at_wall: TargetAtWall,
    /// How far the pusher travels past first contact with the target (m).
    pub push_length: f32,
    /// Longest push the free-space policy plans toward its free-space point (m).
    pub max_push_length: f32,
    /// Shortest travel past contact for a push to count; clipped pushes shorter than this
    /// are inadmissible (m).
    pub min_push_travel: f32,
    /// Gap between the pusher's front face and the target's footprint where the pusher is
    /// lowered (m).
    pub standoff: f32,
    /// Clearance the lowered pusher keeps from every footprint and wall (m).
    pub collision_margin: f32,
    /// Push height as a fraction of the target's top height.
    pub push_height_fraction: f32,
    /// Lowest push height: fingertips above the floor (m).
    pub min_push_height: f32,
    /// Highest push height (m).
    pub max_push_height: f32,
    /// Free-space search: points per side of the coarse grid over the bin.
    pub free_space_grid: u16,
    /// Free-space search: refinement passes, each a 5 x 5 grid around the best point at a
    /// quarter of the previous spacing.
    pub free_space_refinements: u16,
    /// Free-space point penalty λ on the squared distance from the object (1/m): the score of
    /// a point p is `clearance(p) - λ |p - c|²`.
    pub free_space_lambda: f32,
    /// Directions the maximum-clearance-ratio policy tries (the paper: 16).
    pub clearance_directions: u16,
    /// Directions the free-space policy searches when the ideal one is blocked.
    pub search_directions: u16,
    /// Floor on the backward clearance in the clearance ratio (m), so a push away from a
    /// touching neighbour scores high but finite.
    pub min_backward_clearance: f32,
    /// Cluster diffusion: footprints closer than this gap link into one cluster (m).
    pub cluster_link_gap: f32,
    /// Cluster diffusion: objects per cluster (the paper: one to three).
    pub max_cluster_size: u16,
    /// Quasi-random baseline: draws before giving up.
    pub quasi_random_attempts: u16,
}

impl Default for Config {
    /// The paper fixes 16 clearance directions and clusters of one to three objects; the rest
    /// are chosen for a tote with 3-10 cm objects and a YuMi-sized gripper: 5 cm pushes (15 cm
    /// toward free space), 1 cm standoff, 3 mm margin, push at half the target's height within
    /// 1-5 cm, a 16 x 16 free-space grid refined twice (about 1 mm resolution in a 0.5 m bin),
    /// λ = 0.5 /m (moving 10 cm costs 5 mm of clearance), 32 search directions, and clusters
    /// linked across gaps under 5 cm (wide enough for the pusher to fit between members, so
    /// diffusion pushes exist). Pushes stop their target short of the walls.
    fn default() -> Self {
        Self {
            proximity: Proximity::Footprint,
            target_at_wall: TargetAtWall::Stop,
            push_length: 0.05,
            max_push_length: 0.15,
            min_push_travel: 0.01,
            standoff: 0.01,
            collision_margin: 0.003,
            push_height_fraction: 0.5,
            min_push_height: 0.01,
            max_push_height: 0.05,
            free_space_grid: 16,
            free_space_refinements: 2,
            free_space_lambda: 0.5,
            clearance_directions: 16,
            search_directions: 32,
            min_backward_clearance: 0.005,
            cluster_link_gap: 0.05,
            max_cluster_size: 3,
            quasi_random_attempts: 64,
        }
    }
}

/// A [`Config`] field out of its range; the variant names the field.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum ConfigError {
    /// A length is non-finite, negative, or beyond 10 m.
    Length(&'static str),
    /// `push_height_fraction` is outside (0, 1].
    PushHeightFraction,
    /// `min_push_height > max_push_height`.
    PushHeightRange,
    /// `min_push_travel` exceeds `push_length`, or `push_length` exceeds `max_push_length`.
    PushLengthRange,
    /// A count is outside its documented range.
    Count(&'static str),
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Length(field) => {
                write!(f, "config `{field}` must be a finite length in 0..=10 m")
            }
            Self::PushHeightFraction => {
                f.write_str("config `push_height_fraction` must lie in (0, 1]")
            }
            Self::PushHeightRange => {
                f.write_str("config `min_push_height` exceeds `max_push_height`")
            }
            Self::PushLengthRange => f.write_str(
                "config lengths must satisfy min_push_travel <= push_length <= max_push_length",
            ),
            Self::Count(field) => write!(f, "config `{field}` is out of its range"),
        }
    }
}

impl core::error::Error for ConfigError {}

/// Largest grid side, direction count and attempt count accepted; bounds the planners' work.
pub const MAX_COUNT: u16 = 256;

impl Config {
    /// Checks every field; [`Planner::new`](crate::Planner::new) calls this once.
    pub fn check(&self) -> Result<(), ConfigError> {
        let lengths = [
            ("push_length", self.push_length),
            ("max_push_length", self.max_push_length),
            ("min_push_travel", self.min_push_travel),
            ("standoff", self.standoff),
            ("collision_margin", self.collision_margin),
            ("min_push_height", self.min_push_height),
            ("max_push_height", self.max_push_height),
            ("free_space_lambda", self.free_space_lambda),
            ("min_backward_clearance", self.min_backward_clearance),
            ("cluster_link_gap", self.cluster_link_gap),
        ];
        for (field, v) in lengths {
            if !(v.is_finite() && (0.0..=10.0).contains(&v)) {
                return Err(ConfigError::Length(field));
            }
        }
        if self.push_length <= 0.0 {
            return Err(ConfigError::Length("push_length"));
        }
        if self.min_push_height <= 0.0 {
            return Err(ConfigError::Length("min_push_height"));
        }
        if self.min_backward_clearance <= 0.0 {
            return Err(ConfigError::Length("min_backward_clearance"));
        }
        if !(self.push_height_fraction > 0.0 && self.push_height_fraction <= 1.0) {
            return Err(ConfigError::PushHeightFraction);
        }
        if self.min_push_height > self.max_push_height {
            return Err(ConfigError::PushHeightRange);
        }
        if self.min_push_travel > self.push_length || self.push_length > self.max_push_length {
            return Err(ConfigError::PushLengthRange);
        }
        let counts = [
            ("free_space_grid", self.free_space_grid, 2),
            ("clearance_directions", self.clearance_directions, 4),
            ("search_directions", self.search_directions, 4),
            ("max_cluster_size", self.max_cluster_size, 1),
            ("quasi_random_attempts", self.quasi_random_attempts, 1),
        ];
        for (field, v, min) in counts {
            if !(min..=MAX_COUNT).contains(&v) {
                return Err(ConfigError::Count(field));
            }
        }
        if self.free_space_refinements > 8 {
            return Err(ConfigError::Count("free_space_refinements"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_limit_is_accepted_at_its_edge() {
        let d = Config::default();
        let edges = [
            Config {
                push_height_fraction: 1.0,
                ..d
            },
            Config {
                min_push_height: 0.03,
                max_push_height: 0.03,
                ..d
            },
            Config {
                min_push_travel: d.push_length,
                ..d
            },
            Config {
                max_push_length: d.push_length,
                ..d
            },
            Config {
                free_space_refinements: 8,
                ..d
            },
        ];
        for c in edges {
            assert_eq!(c.check(), Ok(()), "{c:?}");
        }
        let zero_fraction = Config {
            push_height_fraction: 0.0,
            ..d
        };
        assert_eq!(zero_fraction.check(), Err(ConfigError::PushHeightFraction));
    }

    #[test]
    fn errors_read_as_text() {
        extern crate alloc;
        use alloc::string::ToString;
        let cases = [
            (
                ConfigError::Length("standoff"),
                "config `standoff` must be a finite length in 0..=10 m",
            ),
            (
                ConfigError::PushHeightFraction,
                "config `push_height_fraction` must lie in (0, 1]",
            ),
            (
                ConfigError::PushHeightRange,
                "config `min_push_height` exceeds `max_push_height`",
            ),
            (
                ConfigError::PushLengthRange,
                "config lengths must satisfy min_push_travel <= push_length <= max_push_length",
            ),
            (
                ConfigError::Count("search_directions"),
                "config `search_directions` is out of its range",
            ),
        ];
        for (e, text) in cases {
            assert_eq!(e.to_string(), text);
        }
    }

    #[test]
    fn default_is_valid() {
        assert_eq!(Config::default().check(), Ok(()));
    }

    #[test]
    fn every_error_value() {
        let d = Config::default();
        let cases = [
            (
                Config {
                    push_length: f32::NAN,
                    ..d
                },
                ConfigError::Length("push_length"),
            ),
            (
                Config {
                    standoff: -0.01,
                    ..d
                },
                ConfigError::Length("standoff"),
            ),
            (
                Config {
                    push_height_fraction: 1.5,
                    ..d
                },
                ConfigError::PushHeightFraction,
            ),
            (
                Config {
                    min_push_height: 0.06,
                    ..d
                },
                ConfigError::PushHeightRange,
            ),
            (
                Config {
                    min_push_travel: 0.2,
                    ..d
                },
                ConfigError::PushLengthRange,
            ),
            (
                Config {
                    clearance_directions: 1000,
                    ..d
                },
                ConfigError::Count("clearance_directions"),
            ),
            (
                Config {
                    free_space_refinements: 9,
                    ..d
                },
                ConfigError::Count("free_space_refinements"),
            ),
        ];
        for (config, error) in cases {
            assert_eq!(config.check(), Err(error));
        }
    }
}
