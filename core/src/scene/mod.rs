//! The validated planning input: bin, pusher and footprints. The only place input is checked.
//!
//! Raw numbers come in through [`Scene::new`] and [`Scene::add_cluster`]; once inside, every
//! value is finite and in range, so nothing downstream ever sees a bad one.
//!
//! Layout: the [`Scene`] itself here, the [`Bin`] (`bin.rs`) and [`Pusher`] (`pusher.rs`)
//! with their checks, the input limits (`limits.rs`) and [`SceneError`] (`error.rs`).

mod bin;
mod error;
mod limits;
mod pusher;

pub use bin::Bin;
pub use error::SceneError;
pub use limits::{
    COORDINATE_RESOLUTION, MAX_BIN_SIDE, MAX_COORDINATE, MAX_HEIGHT_ABOVE_WALLS, MIN_DIMENSION,
    OUTSIDE_TOLERANCE,
};
pub use pusher::Pusher;

use crate::config::Config;
use crate::footprint::Footprint;

/// A validated scene of at most `K` clusters, each built from at most `P` points.
///
/// Each footprint keeps its contact part for the push height of the scene's configuration
/// ([`Scene::with_config`]; [`Scene::new`] takes [`Config::default`]): plan with the same
/// configuration, or the clearance checker falls back to whole footprints above that height.
///
/// Memory: `K` footprints of [`HULL_CAPACITY`](crate::HULL_CAPACITY) hull vertices and
/// [`CONTACT_CAPACITY`](crate::CONTACT_CAPACITY) contact vertices each
/// (`size_of::<Scene<K, P>>()` is about `K * 446` bytes); `P` only bounds the work per cluster.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Scene<const K: usize, const P: usize> {
    bin: Bin,
    pusher: Pusher,
    config: Config,
    footprints: heapless::Vec<Footprint, K>,
}

impl<const K: usize, const P: usize> Scene<K, P> {
    /// An empty scene over a checked bin and pusher.
    // A real call, never inlined: its stack frames lie below the caller's, where the
    // firmware measures them per call (and a caller can size its stack per call).
    #[inline(never)]
    pub fn new(bin: Bin, pusher: Pusher) -> Result<Self, SceneError> {
        Self::with_config(bin, pusher, &Config::default())
    }

    /// An empty scene over a checked bin and pusher whose footprints' contact parts are for
    /// the push heights `config` gives (pass the planner's configuration).
    // A real call, never inlined, as `new`.
    #[inline(never)]
    pub fn with_config(bin: Bin, pusher: Pusher, config: &Config) -> Result<Self, SceneError> {
        const { assert!(K >= 1, "a scene holds at least one cluster") };
        const { assert!(K <= u16::MAX as usize, "cluster indices fit in u16") };
        const { assert!(P >= 2, "a footprint needs at least two points") };
        bin.check()?;
        pusher.check(&bin)?;
        config.check().map_err(SceneError::Config)?;
        Ok(Self {
            bin,
            pusher,
            config: *config,
            footprints: heapless::Vec::new(),
        })
    }

    /// Checks one cluster's points (bin frame, metres) and adds its footprint; returns its
    /// index. On error the scene is unchanged. Work: `O(points * HULL_CAPACITY)`, at most
    /// `P * (HULL_CAPACITY + 2)` point visits.
    // A real call, never inlined: its stack frames lie below the caller's, where the
    // firmware measures them per call (and a caller can size its stack per call).
    #[inline(never)]
    pub fn add_cluster(&mut self, points: &[[f32; 3]]) -> Result<usize, SceneError> {
        let cluster = self.footprints.len();
        if cluster >= K {
            return Err(SceneError::TooManyClusters { capacity: K });
        }
        match points.len() {
            0 => return Err(SceneError::EmptyCluster { cluster }),
            1 => return Err(SceneError::SinglePointCluster { cluster }),
            n if n > P => {
                return Err(SceneError::TooManyPoints {
                    cluster,
                    given: n,
                    capacity: P,
                })
            }
            _ => {}
        }
        let top = self.bin.wall_height + MAX_HEIGHT_ABOVE_WALLS;
        let accepted = |p: &[f32; 3]| {
            // A NaN fails every comparison and an infinity the bounds, so this also refuses
            // what is not finite; which of the two errors it is, the search below tells.
            self.bin.contains_xy(p[0], p[1], OUTSIDE_TOLERANCE)
                & (p[2] >= -OUTSIDE_TOLERANCE)
                & (p[2] <= top)
        };
        // One pass without branches for the accepted cluster (the usual case), which the host
        // vectorises; the first refused point is searched for only when there is one.
        if !points.iter().fold(true, |all, p| all & accepted(p)) {
            for (point, p) in points.iter().enumerate() {
                if !p.iter().all(|v| v.is_finite()) {
                    return Err(SceneError::NonFiniteCoordinate { cluster, point });
                }
                if !accepted(p) {
                    return Err(SceneError::ClusterOutsideBin { cluster, point });
                }
            }
        }
        // Built in its slot: a footprint is about 440 bytes, and a copy of it on this
        // call's stack would be most of the build's stack.
        self.footprints
            .push(Footprint::EMPTY)
            .map_err(|_| SceneError::TooManyClusters { capacity: K })?;
        let built = match self.footprints.last_mut() {
            Some(slot) => slot.build(points, &self.config),
            None => false,
        };
        if !built {
            self.footprints.truncate(cluster);
            return Err(SceneError::DegenerateCluster { cluster });
        }
        trace!("cluster {} added", cluster);
        Ok(cluster)
    }

    /// Builds a scene from clusters in order; stops at the first refused cluster.
    pub fn from_clusters<'a>(
        bin: Bin,
        pusher: Pusher,
        clusters: impl IntoIterator<Item = &'a [[f32; 3]]>,
    ) -> Result<Self, SceneError> {
        let mut scene = Self::new(bin, pusher)?;
        for c in clusters {
            scene.add_cluster(c)?;
        }
        Ok(scene)
    }

    /// The bin.
    pub fn bin(&self) -> &Bin {
        &self.bin
    }

    /// The pusher.
    pub fn pusher(&self) -> &Pusher {
        &self.pusher
    }

    /// The configuration the footprints' contact parts were built for.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// One footprint per accepted cluster, in input order.
    pub fn footprints(&self) -> &[Footprint] {
        &self.footprints
    }

    /// Number of clusters.
    pub fn len(&self) -> usize {
        self.footprints.len()
    }

    /// True when no cluster has been added.
    pub fn is_empty(&self) -> bool {
        self.footprints.is_empty()
    }
}

#[cfg(test)]
mod tests;
