//! The 2D convex hull every part of budge above the core uses (cluster reduction, the plan
//! overlay, the simulator's pictures).

/// Indices of the convex hull of `points` projected by `xy`, counter-clockwise from the
/// lowest-x (then lowest-y) point, without collinear or repeated points. Andrew's monotone
/// chain in f64, hand-written because callers need the input's own points back (indices),
/// which hull crates do not return, and the core's footprint must see exactly those points.
pub fn hull_indices<P>(points: &[P], xy: impl Fn(&P) -> [f32; 2]) -> Vec<usize> {
    let flat: Vec<[f32; 2]> = points.iter().map(xy).collect();
    FloorOrder::new(&flat).hull(|i| flat[i])
}

/// Points in the monotone chain's order: by (x, y) in `f32::total_cmp` order, then index.
/// Kept so that the hull of a set grown by more points is found without sorting the set
/// again ([`FloorOrder::merge`]): the sort is most of a hull's work.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FloorOrder {
    /// (x key << 32 | y key, index), ascending: integer keys compare as the floats do,
    /// without a comparison closure per step (a cluster has thousands of points).
    keyed: Vec<(u64, usize)>,
}

impl FloorOrder {
    /// The order of `flat`'s points (index = position in `flat`).
    pub fn new(flat: &[[f32; 2]]) -> Self {
        let mut keyed: Vec<(u64, usize)> = flat
            .iter()
            .enumerate()
            .map(|(i, p)| (xy_key(*p), i))
            .collect();
        keyed.sort_unstable();
        Self { keyed }
    }

    /// The order of the union of two point sets, given the index each point of `self` and
    /// of `other` takes in the union (both ascending, as when two raster-ordered index lists
    /// merge): a linear merge, equal to [`FloorOrder::new`] of the union.
    ///
    /// # Panics
    /// If an index of either order is beyond its `at` list.
    #[must_use]
    pub fn merge(self, at: &[usize], other: Self, other_at: &[usize]) -> Self {
        // Ascending `at` keeps each side sorted after renumbering: equal keys keep their
        // index order.
        let a = self.keyed.into_iter().map(|(k, i)| (k, at[i]));
        let b = other.keyed.into_iter().map(|(k, i)| (k, other_at[i]));
        let mut keyed = Vec::with_capacity(at.len() + other_at.len());
        let (mut a, mut b) = (a.peekable(), b.peekable());
        loop {
            let next = match (a.peek(), b.peek()) {
                (Some(x), Some(y)) => {
                    if x <= y {
                        a.next()
                    } else {
                        b.next()
                    }
                }
                (Some(_), None) => a.next(),
                (None, _) => b.next(),
            };
            match next {
                Some(e) => keyed.push(e),
                None => break,
            }
        }
        Self { keyed }
    }

    /// The hull of the ordered points, whose index `i` lies at `xy(i)`, as
    /// [`hull_indices`] gives it.
    pub fn hull(&self, xy: impl Fn(usize) -> [f32; 2]) -> Vec<usize> {
        let mut order: Vec<(usize, [f32; 2])> =
            self.keyed.iter().map(|&(_, i)| (i, xy(i))).collect();
        order.dedup_by(|a, b| a.1 == b.1);
        if order.len() < 3 {
            return order.into_iter().map(|(i, _)| i).collect();
        }
        let cross = |o: [f32; 2], a: [f32; 2], b: [f32; 2]| -> f64 {
            (f64::from(a[0]) - f64::from(o[0])) * (f64::from(b[1]) - f64::from(o[1]))
                - (f64::from(a[1]) - f64::from(o[1])) * (f64::from(b[0]) - f64::from(o[0]))
        };
        let mut hull: Vec<(usize, [f32; 2])> = Vec::with_capacity(2 * order.len());
        for pass in 0..2 {
            let start = hull.len();
            let iter: Box<dyn Iterator<Item = &(usize, [f32; 2])>> = if pass == 0 {
                Box::new(order.iter())
            } else {
                Box::new(order.iter().rev())
            };
            for &p in iter {
                while hull.len() >= start + 2
                    && cross(hull[hull.len() - 2].1, hull[hull.len() - 1].1, p.1) <= 0.0
                {
                    hull.pop();
                }
                hull.push(p);
            }
            hull.pop();
        }
        hull.into_iter().map(|(i, _)| i).collect()
    }
}

/// The sort key of a point: its x key above its y key.
fn xy_key(p: [f32; 2]) -> u64 {
    (u64::from(total_order_key(p[0])) << 32) | u64::from(total_order_key(p[1]))
}

/// An unsigned key whose order is `f32::total_cmp`'s: that function's own mapping (negative
/// values' magnitude bits flipped) with the sign bit flipped so the keys compare unsigned.
#[allow(clippy::cast_possible_wrap, clippy::cast_sign_loss)]
fn total_order_key(v: f32) -> u32 {
    let b = v.to_bits();
    (b ^ ((((b as i32) >> 31) as u32) >> 1)) ^ 0x8000_0000
}

/// Indices of the hull of 3D points seen from above (their x, y).
pub fn floor_hull_indices(points: &[[f32; 3]]) -> Vec<usize> {
    hull_indices(points, |p| [p[0], p[1]])
}

/// The hull's vertices of 2D points, counter-clockwise.
pub fn hull_points(points: &[[f32; 2]]) -> Vec<[f32; 2]> {
    hull_indices(points, |p| *p)
        .into_iter()
        .map(|i| points[i])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_with_inner_collinear_and_repeated_points() {
        let pts = [
            [0.0, 0.0],
            [1.0, 0.0],
            [0.5, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
            [0.5, 0.5],
            [1.0, 1.0],
        ];
        assert_eq!(hull_indices(&pts, |p| *p), vec![0, 1, 3, 4]);
        assert_eq!(
            hull_points(&pts),
            vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
        );
    }

    #[test]
    fn keys_order_floats_as_total_cmp_does() {
        let v = [
            f32::NEG_INFINITY,
            -1.0e30,
            -1.5,
            -f32::MIN_POSITIVE,
            -1.0e-45,
            -0.0,
            0.0,
            1.0e-45,
            f32::MIN_POSITIVE,
            0.3,
            f32::from_bits(0.3f32.to_bits() + 1),
            2.0,
            f32::INFINITY,
            f32::NAN,
            -f32::NAN,
        ];
        for a in v {
            for b in v {
                assert_eq!(
                    total_order_key(a).cmp(&total_order_key(b)),
                    a.total_cmp(&b),
                    "{a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn fewer_than_three_distinct_points_come_back_sorted() {
        let pts = [[0.0f32, 0.0, 1.0], [0.0, 0.0, 2.0], [-1.0, 0.0, 0.0]];
        assert_eq!(floor_hull_indices(&pts), vec![2, 0]);
    }
}
