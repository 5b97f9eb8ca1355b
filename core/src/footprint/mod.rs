//! A cluster reduced to what planning needs: centroid, height range and floor footprint.
//!
//! The footprint is the convex hull of the cluster's points projected on the floor, held in a
//! fixed capacity of [`HULL_CAPACITY`] vertices. It implements parry2d's
//! [`SupportMap`](parry2d::shape::SupportMap) (the free-space search's extreme points); gaps
//! and sweeps between footprints are exact, on their Minkowski difference (`clearance`).
//!
//! Beside it each footprint keeps its contact part ([`Footprint::contact`]): a polygon inside
//! the floor projection of the points at or above the cluster's push height, the part the
//! lowered fingers can meet. The clearance checker finds the target's first contact on it.
//!
//! Layout: [`Footprint`], the capacities and the one survey pass here; the [`Hull`] type with
//! a footprint's hull build and its enclosing fallback (`hull.rs`); the contact part's
//! polygon (`contact.rs`); gift wrapping and its octagon filter (`wrap.rs`).

mod contact;
mod hull;
mod wrap;

pub use hull::Hull;

use crate::config::Config;
use crate::geometry::V2;
use wrap::Octagon;

/// Most vertices a [`Hull`] holds. A cluster whose exact hull has more is replaced by the
/// enclosing polygon of `HULL_CAPACITY` uniformly spaced supporting lines, which contains the
/// exact hull and exceeds it by at most `r * (1 / cos(pi / HULL_CAPACITY) - 1)`, about 0.5 % of
/// the cluster radius `r`: conservative for collision checking.
pub const HULL_CAPACITY: usize = 32;

/// Most vertices a contact polygon ([`Footprint::contact`]) holds. The polygon is the exact
/// hull of its points when that fits, else lies inside it (see
/// [`Hull::inner_of_points_above_into`]): a contact found on it comes no earlier than on the exact
/// hull.
pub const CONTACT_CAPACITY: usize = 16;
const _: () = assert!(
    CONTACT_CAPACITY <= HULL_CAPACITY,
    "a contact part fits a footprint's"
);

/// What one pass over a cluster's points gathers for its footprint.
struct Survey {
    /// Sums of x, y and z, in input order.
    sum: [f32; 3],
    /// Lowest and highest z.
    bottom: f32,
    top: f32,
    /// The lowest-x (then lowest-y) point: always a hull vertex.
    start: [f32; 2],
    octagon: Octagon,
}

impl Survey {
    /// One pass over `points`; `None` when there are none.
    fn of(points: &[[f32; 3]]) -> Option<Self> {
        let first = points.first()?;
        let mut survey = Self {
            sum: [0.0; 3],
            bottom: f32::INFINITY,
            top: f32::NEG_INFINITY,
            start: [first[0], first[1]],
            octagon: Octagon::of(first),
        };
        for p in points {
            survey.sum[0] += p[0];
            survey.sum[1] += p[1];
            survey.sum[2] += p[2];
            survey.bottom = survey.bottom.min(p[2]);
            survey.top = survey.top.max(p[2]);
            let start = survey.start;
            if p[0] < start[0] || (p[0] == start[0] && p[1] < start[1]) {
                survey.start = [p[0], p[1]];
            }
            survey.octagon.add(p);
        }
        Some(survey)
    }
}

/// One cluster as the planner sees it (bin frame, metres).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Footprint {
    /// Mean of the cluster's points: the paper's centre-of-mass estimate (§V, §VII).
    pub centroid: [f32; 3],
    /// Lowest point's height above the floor (m).
    pub bottom_height: f32,
    /// Highest point's height above the floor (m).
    pub top_height: f32,
    /// Largest distance from the centroid's floor projection to a hull vertex (m).
    pub radius: f32,
    /// Number of points the footprint was built from.
    pub point_count: u32,
    /// Convex hull of the floor projection.
    pub hull: Hull,
    /// The push height this footprint's contact part is for (m): the one
    /// [`push_height`](crate::clearance::push_height) gives it under the scene's
    /// configuration, or its top when it is too low to push.
    pub contact_height: f32,
    /// The contact part: a polygon inside the floor projection of the points at or above
    /// `contact_height` plus the fingers' 6 mm overlap (at most the top;
    /// [`Hull::inner_of_points_above_into`]'s corners are points): where the target stands
    /// that overlap above fingertips at `contact_height`, so they push it there rather than
    /// pass over or press down a part just above their tips.
    pub contact: Hull<CONTACT_CAPACITY>,
    /// The hull's support values along -x, +x, -y, +y (m), kept because the wall distances
    /// of every free-space evaluation and carried target need them.
    axis_support: [f32; 4],
}

impl Footprint {
    /// A slot to build a footprint into ([`Self::build`]): zeros and no vertices.
    pub(crate) const EMPTY: Self = Self {
        centroid: [0.0; 3],
        bottom_height: 0.0,
        top_height: 0.0,
        radius: 0.0,
        point_count: 0,
        hull: Hull::EMPTY,
        contact_height: 0.0,
        contact: Hull::EMPTY,
        axis_support: [0.0; 4],
    };

    /// [`Self::build`] as a value.
    #[cfg(test)]
    pub(crate) fn from_points(points: &[[f32; 3]], config: &Config) -> Option<Self> {
        let mut f = Self::EMPTY;
        f.build(points, config).then_some(f)
    }

    /// Reduces validated, finite points (at least two) to a footprint whose contact part is
    /// for the push height `config` gives it, written into `self` (the scene's slot, so the
    /// footprint is built in place, never returned and copied); false, with `self` left
    /// partly written, if they all project to one floor location. Work: one pass gathering
    /// sums, heights, the wrap's start and the octagon, one filtering pass, the far-point
    /// test, and the wrap (at most `HULL_CAPACITY + 1` passes over the filter's candidates,
    /// or over every point when it gives up); when every point reaches the push height the
    /// contact part reuses them (at most 16 passes over the candidates more), else
    /// [`Hull::inner_of_points_above_into`] passes again. At most
    /// `O(points * (HULL_CAPACITY + CONTACT_CAPACITY))`.
    pub(crate) fn build(&mut self, points: &[[f32; 3]], config: &Config) -> bool {
        let Some(survey) = Survey::of(points) else {
            return false;
        };
        let (sum, bottom, top) = (survey.sum, survey.bottom, survey.top);
        let contact_height = crate::clearance::height_for_top(top, config).unwrap_or(top);
        // The fingers meet the target where its surface stands their overlap above their
        // tips: a part within millimetres of the tips is passed over or pressed down.
        let meets = (contact_height + crate::clearance::MIN_FINGER_OVERLAP).min(top);
        let all_reach = bottom >= meets;
        let Some(shared) = Hull::from_survey_into(
            points,
            &survey,
            all_reach,
            &mut self.hull,
            &mut self.contact,
        ) else {
            return false;
        };
        // The highest point is at or above `meets` (at most `top`), so it exists.
        if !shared && !Hull::inner_of_points_above_into(points, meets, &mut self.contact) {
            return false;
        }
        let n = points.len() as f32;
        let centroid = [sum[0] / n, sum[1] / n, sum[2] / n];
        let hull = &self.hull;
        self.radius = hull
            .vertices()
            .iter()
            .map(|v| crate::geometry::norm(V2::new(v[0] - centroid[0], v[1] - centroid[1])))
            .fold(0.0, f32::max);
        self.axis_support = [
            hull.support(V2::new(-1.0, 0.0)),
            hull.support(V2::new(1.0, 0.0)),
            hull.support(V2::new(0.0, -1.0)),
            hull.support(V2::new(0.0, 1.0)),
        ];
        self.centroid = centroid;
        self.bottom_height = bottom;
        self.top_height = top;
        self.point_count = points.len() as u32;
        self.contact_height = contact_height;
        true
    }

    /// The hull's support values `[-x, +x, -y, +y]` (m): `-min x`, `max x`, `-min y`, `max y`.
    pub(crate) fn axis_support(&self) -> [f32; 4] {
        self.axis_support
    }

    /// Floor projection of the centroid.
    pub(crate) fn centre(&self) -> V2 {
        crate::geometry::xy(self.centroid)
    }
}

#[cfg(test)]
mod tests;
