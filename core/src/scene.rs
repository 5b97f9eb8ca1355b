//! The validated planning input: bin, pusher and footprints. The only place input is checked.
//!
//! Raw numbers come in through [`Scene::new`] and [`Scene::add_cluster`]; once inside, every
//! value is finite and in range, so nothing downstream (parry's GJK asserts on non-finite
//! floats) ever sees a bad one.

use core::fmt;

use crate::config::{Config, ConfigError};
use crate::footprint::Footprint;

/// How far (m) a cluster point may lie outside the bin's inner rectangle, or below the floor,
/// before the cluster is refused: sensor noise and segmentation leave points a few millimetres
/// into the walls.
pub const OUTSIDE_TOLERANCE: f32 = 0.005;

/// How far (m) above the walls a cluster point may lie: objects stick out of a full bin, but a
/// point half a metre above it is a frame or unit error.
pub const MAX_HEIGHT_ABOVE_WALLS: f32 = 0.5;

/// Largest accepted bin side (m). Beyond this the input is a unit error (millimetres).
pub const MAX_BIN_SIDE: f32 = 10.0;

/// Smallest accepted bin side and pusher dimension (m).
pub const MIN_DIMENSION: f32 = 0.001;

/// Finest spacing (m) an accepted coordinate is guaranteed: 0.01 mm. An `f32` loses absolute
/// precision as its magnitude grows (its spacing is 6.25 cm at 10⁶ m), so a bin far from the
/// origin would quietly quantise every push.
pub const COORDINATE_RESOLUTION: f32 = 1.0e-5;

/// Largest accepted magnitude (m) of a bin corner grown by [`OUTSIDE_TOLERANCE`]: below
/// 128 m the `f32` spacing is at most 2⁻¹⁷ m (7.6 µm), within [`COORDINATE_RESOLUTION`]; at
/// 128 m it doubles past it. Every accepted cluster point lies inside this range too.
pub const MAX_COORDINATE: f32 = 128.0;

/// The bin: its inner rectangle in the bin frame (metres, z up, floor at z = 0) and wall height.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Bin {
    /// Inner corner with the smallest x and y (m).
    pub min: [f32; 2],
    /// Inner corner with the largest x and y (m).
    pub max: [f32; 2],
    /// Height of the walls above the floor (m).
    pub wall_height: f32,
}

impl Bin {
    /// A typical picking tote: 0.50 x 0.40 m inside, walls 0.12 m high, corner at the origin.
    pub const TOTE: Bin = Bin {
        min: [0.0, 0.0],
        max: [0.5, 0.4],
        wall_height: 0.12,
    };

    /// Inner extent along x and y (m).
    pub fn size(&self) -> [f32; 2] {
        [self.max[0] - self.min[0], self.max[1] - self.min[1]]
    }

    /// True when the floor point `(x, y)` lies inside the inner rectangle grown by `margin`.
    pub fn contains_xy(&self, x: f32, y: f32, margin: f32) -> bool {
        x >= self.min[0] - margin
            && x <= self.max[0] + margin
            && y >= self.min[1] - margin
            && y <= self.max[1] + margin
    }

    fn check(&self) -> Result<(), SceneError> {
        let corners = || self.min.iter().chain(&self.max);
        if !(corners().all(|v| v.is_finite()) && self.wall_height.is_finite()) {
            return Err(SceneError::DegenerateBin);
        }
        let [sx, sy] = self.size();
        let wall = self.wall_height > 0.0 && self.wall_height <= MAX_BIN_SIDE;
        if !(wall && sx <= MAX_BIN_SIDE && sy <= MAX_BIN_SIDE) {
            return Err(SceneError::DegenerateBin);
        }
        // Before the small-size check: far out, f32 rounding alone can make a bin degenerate.
        if corners().any(|v| v.abs() + OUTSIDE_TOLERANCE >= MAX_COORDINATE) {
            return Err(SceneError::BinTooFarFromOrigin);
        }
        if !(sx >= MIN_DIMENSION && sy >= MIN_DIMENSION) {
            return Err(SceneError::DegenerateBin);
        }
        Ok(())
    }
}

/// The pusher: the closed parallel-jaw gripper's fingers seen from above (metres).
///
/// During a push its `width` lies across the push direction and its `thickness` along it.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Pusher {
    /// Extent across the push direction (m).
    pub width: f32,
    /// Extent along the push direction (m).
    pub thickness: f32,
    /// Length of the closed fingers below the wrist (m).
    pub height: f32,
}

impl Default for Pusher {
    /// Closed ABB YuMi smart-gripper fingers, the paper's robot: 2.0 x 1.6 cm, 4.5 cm long.
    fn default() -> Self {
        Self {
            width: 0.020,
            thickness: 0.016,
            height: 0.045,
        }
    }
}

impl Pusher {
    fn check(&self, bin: &Bin) -> Result<(), SceneError> {
        let dims = [self.width, self.thickness, self.height];
        if !dims
            .iter()
            .all(|d| d.is_finite() && (MIN_DIMENSION..=MAX_BIN_SIDE).contains(d))
        {
            return Err(SceneError::DegeneratePusher);
        }
        let [sx, sy] = bin.size();
        // The footprint must fit inside the bin in some orientation: its diagonal-free
        // requirement is that the larger side fits the smaller bin side.
        if self.width.max(self.thickness) > sx.min(sy) {
            return Err(SceneError::PusherDoesNotFit);
        }
        Ok(())
    }
}

/// Why an input was refused. Each variant names the offending cluster and point, where there
/// is one, by its index in the input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum SceneError {
    /// Bin corners or wall height non-finite, inverted, or outside
    /// [`MIN_DIMENSION`]..=[`MAX_BIN_SIDE`].
    DegenerateBin,
    /// A bin corner, grown by [`OUTSIDE_TOLERANCE`], at or beyond [`MAX_COORDINATE`] from
    /// the origin, where `f32` spacing exceeds [`COORDINATE_RESOLUTION`]: express the scene in
    /// a frame near the bin.
    BinTooFarFromOrigin,
    /// Pusher dimensions non-finite or outside [`MIN_DIMENSION`]..=[`MAX_BIN_SIDE`].
    DegeneratePusher,
    /// The pusher is larger than the bin.
    PusherDoesNotFit,
    /// More clusters than the scene's capacity `K`.
    TooManyClusters {
        /// The scene's `K`.
        capacity: usize,
    },
    /// A cluster with more points than the scene's capacity `P`.
    TooManyPoints {
        /// Index the cluster would have had.
        cluster: usize,
        /// Points given.
        given: usize,
        /// The scene's `P`.
        capacity: usize,
    },
    /// A cluster with no points.
    EmptyCluster {
        /// Index the cluster would have had.
        cluster: usize,
    },
    /// A cluster with one point: no footprint.
    SinglePointCluster {
        /// Index the cluster would have had.
        cluster: usize,
    },
    /// A NaN or infinite coordinate.
    NonFiniteCoordinate {
        /// Index the cluster would have had.
        cluster: usize,
        /// Index of the point in the cluster.
        point: usize,
    },
    /// A point farther than [`OUTSIDE_TOLERANCE`] outside the bin, below the floor, or more
    /// than [`MAX_HEIGHT_ABOVE_WALLS`] above the walls.
    ClusterOutsideBin {
        /// Index the cluster would have had.
        cluster: usize,
        /// Index of the point in the cluster.
        point: usize,
    },
    /// All points of a cluster project to one floor location: no footprint.
    DegenerateCluster {
        /// Index the cluster would have had.
        cluster: usize,
    },
    /// The configuration given to [`Scene::with_config`] is refused; names the field.
    Config(ConfigError),
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::DegenerateBin => {
                f.write_str("bin corners or wall height are not finite, inverted, or out of range")
            }
            Self::BinTooFarFromOrigin => write!(
                f,
                "bin corner lies {MAX_COORDINATE} m or more from the origin, where f32 \
                 coordinates are coarser than {COORDINATE_RESOLUTION} m"
            ),
            Self::DegeneratePusher => {
                f.write_str("pusher dimensions are not finite or out of range")
            }
            Self::PusherDoesNotFit => f.write_str("pusher is larger than the bin"),
            Self::TooManyClusters { capacity } => {
                write!(f, "more than {capacity} clusters")
            }
            Self::TooManyPoints {
                cluster,
                given,
                capacity,
            } => write!(
                f,
                "cluster {cluster} has {given} points, more than the capacity of {capacity}"
            ),
            Self::EmptyCluster { cluster } => write!(f, "cluster {cluster} has no points"),
            Self::SinglePointCluster { cluster } => {
                write!(f, "cluster {cluster} has a single point")
            }
            Self::NonFiniteCoordinate { cluster, point } => {
                write!(
                    f,
                    "cluster {cluster} point {point} has a non-finite coordinate"
                )
            }
            Self::ClusterOutsideBin { cluster, point } => {
                write!(f, "cluster {cluster} point {point} lies outside the bin")
            }
            Self::DegenerateCluster { cluster } => write!(
                f,
                "cluster {cluster} has all its points over one floor location"
            ),
            Self::Config(e) => write!(f, "scene configuration refused: {e}"),
        }
    }
}

impl core::error::Error for SceneError {}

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
        for (point, p) in points.iter().enumerate() {
            if !p.iter().all(|v| v.is_finite()) {
                return Err(SceneError::NonFiniteCoordinate { cluster, point });
            }
            if !self.bin.contains_xy(p[0], p[1], OUTSIDE_TOLERANCE)
                || p[2] < -OUTSIDE_TOLERANCE
                || p[2] > top
            {
                return Err(SceneError::ClusterOutsideBin { cluster, point });
            }
        }
        let footprint = Footprint::from_points(points, &self.config)
            .ok_or(SceneError::DegenerateCluster { cluster })?;
        self.footprints
            .push(footprint)
            .map_err(|_| SceneError::TooManyClusters { capacity: K })?;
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
mod tests {
    use super::*;

    const BIN: Bin = Bin::TOTE;

    fn scene() -> Scene<2, 8> {
        Scene::new(BIN, Pusher::default()).unwrap()
    }

    const BOX: [[f32; 3]; 4] = [
        [0.10, 0.10, 0.04],
        [0.14, 0.10, 0.04],
        [0.14, 0.14, 0.04],
        [0.10, 0.14, 0.04],
    ];

    #[test]
    fn a_refused_configuration_is_named() {
        extern crate alloc;
        use alloc::string::ToString;
        let bad = Config {
            push_height_fraction: 0.0,
            ..Config::default()
        };
        let refused = Scene::<2, 8>::with_config(BIN, Pusher::default(), &bad);
        assert_eq!(
            refused,
            Err(SceneError::Config(ConfigError::PushHeightFraction))
        );
        assert!(refused
            .unwrap_err()
            .to_string()
            .contains("push_height_fraction"));
        let s = Scene::<2, 8>::new(BIN, Pusher::default()).unwrap();
        assert_eq!(s.config(), &Config::default());
    }

    #[test]
    fn accepts_a_box() {
        let mut s = scene();
        assert_eq!(s.add_cluster(&BOX), Ok(0));
        assert_eq!(s.len(), 1);
        let c = s.footprints()[0].centroid;
        assert!((c[0] - 0.12).abs() < 1e-6 && (c[1] - 0.12).abs() < 1e-6 && c[2] == 0.04);
    }

    #[test]
    fn every_error_value() {
        let bad_bin = Bin {
            max: [0.0, 0.4],
            ..BIN
        };
        assert_eq!(
            Scene::<2, 8>::new(bad_bin, Pusher::default()),
            Err(SceneError::DegenerateBin)
        );
        let nan_bin = Bin {
            wall_height: f32::NAN,
            ..BIN
        };
        assert_eq!(
            Scene::<2, 8>::new(nan_bin, Pusher::default()),
            Err(SceneError::DegenerateBin)
        );
        let mm_bin = Bin {
            max: [500.0, 400.0],
            ..BIN
        };
        assert_eq!(
            Scene::<2, 8>::new(mm_bin, Pusher::default()),
            Err(SceneError::DegenerateBin)
        );
        // Far from the origin f32 spacing is coarse: refused, not silently quantised.
        for min in [[1.0e6, 1.0e6], [127.6, 0.0], [0.0, -128.3], [-3.0e7, 0.0]] {
            let far = Bin {
                min,
                max: [min[0] + 0.5, min[1] + 0.4],
                wall_height: 0.12,
            };
            assert_eq!(
                Scene::<2, 8>::new(far, Pusher::default()),
                Err(SceneError::BinTooFarFromOrigin),
                "{min:?}"
            );
        }
        let near_limit = Bin {
            min: [127.0, -127.4],
            max: [127.5, -127.0],
            wall_height: 0.12,
        };
        assert!(Scene::<2, 8>::new(near_limit, Pusher::default()).is_ok());
        let thin = Pusher {
            width: 0.0,
            ..Pusher::default()
        };
        assert_eq!(
            Scene::<2, 8>::new(BIN, thin),
            Err(SceneError::DegeneratePusher)
        );
        let huge = Pusher {
            width: 0.45,
            ..Pusher::default()
        };
        assert_eq!(
            Scene::<2, 8>::new(BIN, huge),
            Err(SceneError::PusherDoesNotFit)
        );

        let mut s = scene();
        assert_eq!(
            s.add_cluster(&[]),
            Err(SceneError::EmptyCluster { cluster: 0 })
        );
        assert_eq!(
            s.add_cluster(&[[0.1, 0.1, 0.0]]),
            Err(SceneError::SinglePointCluster { cluster: 0 })
        );
        assert_eq!(
            s.add_cluster(&[[0.1, 0.1, 0.0]; 9]),
            Err(SceneError::TooManyPoints {
                cluster: 0,
                given: 9,
                capacity: 8
            })
        );
        let mut nan = BOX;
        nan[2][1] = f32::NAN;
        assert_eq!(
            s.add_cluster(&nan),
            Err(SceneError::NonFiniteCoordinate {
                cluster: 0,
                point: 2
            })
        );
        let mut inf = BOX;
        inf[3][2] = f32::INFINITY;
        assert_eq!(
            s.add_cluster(&inf),
            Err(SceneError::NonFiniteCoordinate {
                cluster: 0,
                point: 3
            })
        );
        let mut out = BOX;
        out[1][0] = 0.52;
        assert_eq!(
            s.add_cluster(&out),
            Err(SceneError::ClusterOutsideBin {
                cluster: 0,
                point: 1
            })
        );
        let mut below = BOX;
        below[0][2] = -0.01;
        assert_eq!(
            s.add_cluster(&below),
            Err(SceneError::ClusterOutsideBin {
                cluster: 0,
                point: 0
            })
        );
        assert_eq!(
            s.add_cluster(&[[0.1, 0.1, 0.0], [0.1, 0.1, 0.03]]),
            Err(SceneError::DegenerateCluster { cluster: 0 })
        );
        // None of the refusals changed the scene.
        assert!(s.is_empty());
        s.add_cluster(&BOX).unwrap();
        s.add_cluster(&BOX).unwrap();
        assert_eq!(
            s.add_cluster(&BOX),
            Err(SceneError::TooManyClusters { capacity: 2 })
        );
        assert_eq!(s.len(), 2);
    }

    #[test]
    fn a_refused_cluster_leaves_a_non_empty_scene_unchanged() {
        let mut s: Scene<3, 8> = Scene::new(BIN, Pusher::default()).unwrap();
        s.add_cluster(&BOX).unwrap();
        let before = s.clone();
        let mut nan = BOX;
        nan[3][0] = f32::NAN;
        let mut out = BOX;
        out[2][1] = 0.45;
        let refused: [&[[f32; 3]]; 6] = [
            &[],
            &[[0.1, 0.1, 0.0]],
            &[[0.1, 0.1, 0.0]; 9],
            &nan,
            &out,
            &[[0.1, 0.1, 0.0], [0.1, 0.1, 0.03]],
        ];
        for points in refused {
            let error = s.add_cluster(points).unwrap_err();
            assert!(
                matches!(
                    error,
                    SceneError::EmptyCluster { cluster: 1 }
                        | SceneError::SinglePointCluster { cluster: 1 }
                        | SceneError::TooManyPoints { cluster: 1, .. }
                        | SceneError::NonFiniteCoordinate { cluster: 1, .. }
                        | SceneError::ClusterOutsideBin { cluster: 1, .. }
                        | SceneError::DegenerateCluster { cluster: 1 }
                ),
                "{error:?}"
            );
            assert_eq!(s, before);
        }
        // The next accepted cluster still gets the next index.
        assert_eq!(s.add_cluster(&BOX), Ok(1));
    }

    #[test]
    fn the_coordinate_limit_keeps_the_stated_resolution() {
        let below = f32::from_bits(MAX_COORDINATE.to_bits() - 1);
        let spacing = MAX_COORDINATE - below;
        assert!(spacing <= COORDINATE_RESOLUTION, "{spacing}");
        let above = f32::from_bits(MAX_COORDINATE.to_bits() + 1) - MAX_COORDINATE;
        assert!(above > COORDINATE_RESOLUTION, "{above}");
    }

    #[test]
    fn each_bin_limit_is_checked_on_its_own() {
        let refused = |bin: Bin| Scene::<2, 8>::new(bin, Pusher::default()).err();
        let at = |min: [f32; 2], max: [f32; 2], wall_height: f32| Bin {
            min,
            max,
            wall_height,
        };
        // An infinite corner with a finite wall is degenerate, not merely far, also when it
        // makes a side negative infinite (which passes the size checks).
        assert_eq!(
            refused(at([0.0; 2], [f32::NEG_INFINITY, 0.4], 0.12)),
            Some(SceneError::DegenerateBin)
        );
        assert_eq!(
            refused(at([f32::NEG_INFINITY, 0.0], [0.5, 0.4], 0.12)),
            Some(SceneError::DegenerateBin)
        );
        // Wall height: above zero and at most MAX_BIN_SIDE.
        assert_eq!(
            refused(at([0.0; 2], [0.5, 0.4], 0.0)),
            Some(SceneError::DegenerateBin)
        );
        assert_eq!(
            refused(at([0.0; 2], [0.5, 0.4], 10.5)),
            Some(SceneError::DegenerateBin)
        );
        assert_eq!(refused(at([0.0; 2], [0.5, 0.4], 10.0)), None);
        // Each side at most MAX_BIN_SIDE, the other one fine.
        assert_eq!(
            refused(at([0.0; 2], [10.5, 0.4], 0.12)),
            Some(SceneError::DegenerateBin)
        );
        assert_eq!(
            refused(at([0.0; 2], [0.5, 10.5], 0.12)),
            Some(SceneError::DegenerateBin)
        );
        // A corner 3 mm short of MAX_COORDINATE is within OUTSIDE_TOLERANCE of it: refused.
        assert_eq!(
            refused(at([127.0, 0.0], [127.997, 0.4], 0.12)),
            Some(SceneError::BinTooFarFromOrigin)
        );
        assert_eq!(refused(at([127.0, 0.0], [127.99, 0.4], 0.12)), None);
    }

    #[test]
    fn a_cluster_of_exactly_p_points_is_accepted() {
        let mut s = scene();
        let mut eight = [[0.0; 3]; 8];
        for (k, p) in eight.iter_mut().enumerate() {
            *p = [0.1 + 0.01 * k as f32, 0.1 + 0.005 * (k % 3) as f32, 0.02];
        }
        assert_eq!(s.add_cluster(&eight), Ok(0));
        assert_eq!(s.footprints()[0].point_count, 8);
    }

    #[test]
    fn heights_from_the_tolerance_below_the_floor_to_half_a_metre_above_the_walls() {
        // Tote walls 0.12 m high: z from -0.005 to 0.62 m is accepted, beyond either refused.
        let top = BIN.wall_height + MAX_HEIGHT_ABOVE_WALLS;
        let heights = [
            (-OUTSIDE_TOLERANCE, true),
            (-0.0051, false),
            (top, true),
            (0.621, false),
        ];
        for (z, ok) in heights {
            let mut s = scene();
            let points = [[0.1, 0.1, z], [0.2, 0.1, 0.02]];
            let expected = if ok {
                Ok(0)
            } else {
                Err(SceneError::ClusterOutsideBin {
                    cluster: 0,
                    point: 0,
                })
            };
            assert_eq!(s.add_cluster(&points), expected, "z = {z}");
        }
    }

    #[test]
    fn from_clusters_is_new_then_add_cluster_in_order() {
        let other = BOX.map(|p| [p[0] + 0.2, p[1], 0.06]);
        let clusters: [&[[f32; 3]]; 2] = [&BOX, &other];
        let built = Scene::<2, 8>::from_clusters(BIN, Pusher::default(), clusters).unwrap();
        let mut by_hand = scene();
        by_hand.add_cluster(&BOX).unwrap();
        by_hand.add_cluster(&other).unwrap();
        assert_eq!(built, by_hand);
        assert_eq!(built.bin(), &BIN);
        assert_eq!(built.pusher(), &Pusher::default());
        assert_eq!(built.footprints().len(), 2);
        assert_eq!(built.footprints()[1].top_height, 0.06);
        assert_eq!(
            Scene::<2, 8>::from_clusters(BIN, Pusher::default(), [&BOX[..1]]),
            Err(SceneError::SinglePointCluster { cluster: 0 })
        );
    }

    #[test]
    fn a_pusher_as_wide_as_the_bins_narrow_side_fits() {
        let exact = Pusher {
            width: 0.4,
            ..Pusher::default()
        };
        assert!(Scene::<2, 8>::new(BIN, exact).is_ok());
        let wider = Pusher {
            width: 0.401,
            ..Pusher::default()
        };
        assert_eq!(
            Scene::<2, 8>::new(BIN, wider),
            Err(SceneError::PusherDoesNotFit)
        );
    }

    #[test]
    fn errors_read_as_text() {
        extern crate alloc;
        use alloc::string::ToString;
        assert_eq!(
            SceneError::TooManyPoints {
                cluster: 3,
                given: 9,
                capacity: 8
            }
            .to_string(),
            "cluster 3 has 9 points, more than the capacity of 8"
        );
        assert_eq!(
            SceneError::ClusterOutsideBin {
                cluster: 1,
                point: 4
            }
            .to_string(),
            "cluster 1 point 4 lies outside the bin"
        );
        assert_eq!(
            SceneError::BinTooFarFromOrigin.to_string(),
            "bin corner lies 128 m or more from the origin, where f32 coordinates are coarser \
             than 0.00001 m"
        );
    }

    #[test]
    fn points_within_the_tolerance_past_each_wall_are_kept_and_beyond_it_refused() {
        // Tote 0.5 x 0.4 m at the origin; tolerance 5 mm past each of the four walls.
        let beyond = [[-0.006, 0.2], [0.506, 0.2], [0.2, -0.006], [0.2, 0.406]];
        let within = [[-0.004, 0.2], [0.504, 0.2], [0.2, -0.004], [0.2, 0.404]];
        for (out, inside) in beyond.iter().zip(&within) {
            let mut s = scene();
            let cluster = |p: &[f32; 2]| [[p[0], p[1], 0.02], [0.25, 0.2, 0.02]];
            assert_eq!(
                s.add_cluster(&cluster(out)),
                Err(SceneError::ClusterOutsideBin {
                    cluster: 0,
                    point: 0
                }),
                "{out:?}"
            );
            assert_eq!(s.add_cluster(&cluster(inside)), Ok(0), "{inside:?}");
        }
    }

    #[test]
    fn points_just_inside_the_tolerance_are_kept() {
        let mut s = scene();
        let mut edge = BOX;
        edge[1][0] = 0.5 + OUTSIDE_TOLERANCE * 0.5;
        assert_eq!(s.add_cluster(&edge), Ok(0));
    }
}
