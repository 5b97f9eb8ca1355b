//! The lowered pusher's rectangle against a footprint hull, exactly: how far it travels along
//! its own axis before it meets the hull, and whether it is within a margin of it.
//!
//! In the pusher's frame (`a` along the push, `c` across it, origin at its centre) the
//! rectangle is `[-T, T] × [-W, W]` and moves along `+a`. It meets the hull at travel `s`
//! exactly when some hull point has `|c| ≤ W` and `a - T ≤ s ≤ a + T`: the time of impact is
//! the least `a` of the hull clipped to the band `|c| ≤ W`, less `T`. That is the ray into the
//! Minkowski difference (rectangle ⊕ −hull) of `sweep.rs`, specialised to a rectangle swept
//! along its axis: one pass over the hull's edges, where parry's GJK ray cast iterates and
//! can report a miss once its bounds agree to a relative `sqrt(eps)` (parry2d 0.25.3,
//! `minkowski_ray_cast`).
//!
//! Neither test needs the hull to be convex (a support polygon can turn the wrong way by a
//! fraction of a micrometre where two corners nearly meet): the band clip is a least `a` over
//! the boundary, and the distance is taken edge by edge, with a crossing count for a pusher
//! wholly inside the hull.

use crate::footprint::Hull;
use crate::geometry::{clamp, norm, perp, V2};
use crate::scene::Pusher;

/// The lowered pusher: its centre, the push direction and its half sizes.
pub(crate) struct Frame {
    origin: V2,
    dir: V2,
    side: V2,
    /// Half the thickness (along the push), `T`.
    half_along: f32,
    /// Half the width (across it), `W`.
    half_across: f32,
}

impl Frame {
    /// The pusher centred at `origin`, facing unit `dir`.
    pub(crate) fn new(pusher: &Pusher, origin: V2, dir: V2) -> Self {
        Self {
            origin,
            dir,
            side: perp(dir),
            half_along: 0.5 * pusher.thickness,
            half_across: 0.5 * pusher.width,
        }
    }

    /// `v` in the pusher's frame, `[a, c]`.
    #[inline(always)]
    fn local(&self, v: &[f32; 2]) -> [f32; 2] {
        let (x, y) = (v[0] - self.origin.x, v[1] - self.origin.y);
        [
            x * self.dir.x + y * self.dir.y,
            x * self.side.x + y * self.side.y,
        ]
    }

    /// The hull's extent `[min, max]` along unit `axis` (the push direction or its side), in
    /// the pusher's frame: the same values as [`Self::local`]'s. Written as a plain loop of
    /// comparisons, which the compiler turns into vector code.
    fn extent<const N: usize>(&self, hull: &Hull<N>, axis: V2) -> [f32; 2] {
        let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
        for v in hull.vertices() {
            let x = (v[0] - self.origin.x) * axis.x + (v[1] - self.origin.y) * axis.y;
            lo = if x < lo { x } else { lo };
            hi = if x > hi { x } else { hi };
        }
        [lo, hi]
    }

    /// Travel along the push (m) before the rectangle meets `hull`: 0 when it already
    /// overlaps or touches it, `None` when it never does. Work: one pass over the edges.
    pub(crate) fn sweep<const N: usize>(&self, hull: &Hull<N>) -> Option<f32> {
        let w = self.half_across;
        let vs = hull.vertices();
        let mut prev = self.local(vs.last()?);
        // The band-clipped hull's least and greatest `a`.
        let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
        for v in vs {
            let cur = self.local(v);
            if cur[1].abs() <= w {
                lo = lo.min(cur[0]);
                hi = hi.max(cur[0]);
            }
            for edge in [-w, w] {
                // An edge crossing the band's side strictly between its ends (an end on the
                // side is a vertex in the band).
                let (u, x) = (prev[1] - edge, cur[1] - edge);
                if (u < 0.0 && x > 0.0) || (u > 0.0 && x < 0.0) {
                    let a = prev[0] + (cur[0] - prev[0]) * (u / (u - x));
                    // The crossing lies between the ends: limiting it there changes only
                    // rounding.
                    let a = a.max(prev[0].min(cur[0])).min(prev[0].max(cur[0]));
                    lo = lo.min(a);
                    hi = hi.max(a);
                }
            }
            prev = cur;
        }
        let t = self.half_along;
        if lo > hi || hi + t < 0.0 {
            // Beside the band, or wholly behind the pusher.
            return None;
        }
        Some((lo - t).max(0.0))
    }

    /// Whether the rectangle comes closer than `margin` to `hull` (overlapping it included):
    /// `distance < margin`, never for `margin <= 0`. Work: one pass along the push and one
    /// across, which settle most hulls; then one pass over the edges.
    pub(crate) fn within<const N: usize>(&self, hull: &Hull<N>, margin: f32) -> bool {
        let (t, w) = (self.half_along, self.half_across);
        if margin.is_nan() || margin <= 0.0 {
            return false;
        }
        // The distance is at least the extents' separation along either axis.
        let [a0, a1] = self.extent(hull, self.dir);
        if a0 - t >= margin || -t - a1 >= margin {
            return false;
        }
        let [c0, c1] = self.extent(hull, self.side);
        if c0 - w >= margin || -w - c1 >= margin {
            return false;
        }
        self.distance(hull, margin) < margin
    }

    /// The distance (m) from the rectangle to `hull`, 0 when they overlap; an edge whose
    /// bounding box is `limit` or more from the rectangle is skipped, so a distance of `limit`
    /// or more may be reported as any value at least `limit`.
    pub(super) fn distance<const N: usize>(&self, hull: &Hull<N>, limit: f32) -> f32 {
        let vs = hull.vertices();
        let Some(last) = vs.last() else {
            return f32::INFINITY;
        };
        let mut prev = self.local(last);
        let mut nearest = f32::INFINITY;
        // Edges crossing the ray from the pusher's centre along +a: an odd count puts the
        // centre inside the hull.
        let mut crossings = 0u32;
        for v in vs {
            let cur = self.local(v);
            nearest = nearest.min(self.edge_distance(prev, cur, limit));
            if nearest == 0.0 {
                return 0.0;
            }
            if (prev[1] > 0.0) != (cur[1] > 0.0) {
                let a = prev[0] + (cur[0] - prev[0]) * (prev[1] / (prev[1] - cur[1]));
                crossings += u32::from(a > 0.0);
            }
            prev = cur;
        }
        // No edge meets the rectangle: it is wholly inside the hull, or apart from it.
        if crossings % 2 == 1 {
            0.0
        } else {
            nearest
        }
    }

    /// The distance from segment `p q` (pusher frame) to the rectangle, 0 when they meet;
    /// infinite when the segment's box is `limit` or more from it.
    fn edge_distance(&self, p: [f32; 2], q: [f32; 2], limit: f32) -> f32 {
        let (t, w) = (self.half_along, self.half_across);
        let (a_lo, a_hi) = (p[0].min(q[0]), p[0].max(q[0]));
        let (c_lo, c_hi) = (p[1].min(q[1]), p[1].max(q[1]));
        if a_lo - t >= limit || -t - a_hi >= limit || c_lo - w >= limit || -w - c_hi >= limit {
            return f32::INFINITY;
        }
        // They meet unless a separating axis exists among the rectangle's two and the
        // segment's normal.
        let e = [q[0] - p[0], q[1] - p[1]];
        let apart_a = a_lo > t || a_hi < -t;
        let apart_c = c_lo > w || c_hi < -w;
        let apart_n = (e[1] * p[0] - e[0] * p[1]).abs() > e[1].abs() * t + e[0].abs() * w;
        if !(apart_a || apart_c || apart_n) {
            return 0.0;
        }
        // Apart: the nearest points are an end of the segment and the rectangle, or a corner
        // of the rectangle and the segment.
        let to_rect = |v: [f32; 2]| length((v[0].abs() - t).max(0.0), (v[1].abs() - w).max(0.0));
        let mut nearest = to_rect(p).min(to_rect(q));
        let len2 = e[0] * e[0] + e[1] * e[1];
        if len2 > 0.0 {
            for k in [[t, w], [t, -w], [-t, w], [-t, -w]] {
                let r = [k[0] - p[0], k[1] - p[1]];
                let along = clamp((r[0] * e[0] + r[1] * e[1]) / len2, 0.0, 1.0);
                nearest = nearest.min(length(r[0] - along * e[0], r[1] - along * e[1]));
            }
        }
        nearest
    }
}

/// `|(x, y)|`, exact when one of them is 0 (a distance along one of the pusher's axes).
fn length(x: f32, y: f32) -> f32 {
    if x == 0.0 {
        y.abs()
    } else if y == 0.0 {
        x.abs()
    } else {
        norm(V2::new(x, y))
    }
}

#[cfg(test)]
pub(super) mod tests {
    extern crate alloc;
    use super::*;
    use alloc::vec::Vec;

    type D2 = [f64; 2];

    fn sub(a: D2, b: D2) -> D2 {
        [a[0] - b[0], a[1] - b[1]]
    }

    fn dot(a: D2, b: D2) -> f64 {
        a[0] * b[0] + a[1] * b[1]
    }

    fn cross(a: D2, b: D2) -> f64 {
        a[0] * b[1] - a[1] * b[0]
    }

    fn wide<const N: usize>(h: &Hull<N>) -> Vec<D2> {
        h.vertices()
            .iter()
            .map(|v| [f64::from(v[0]), f64::from(v[1])])
            .collect()
    }

    /// The pusher's rectangle at `o` facing `d` (f64, counter-clockwise).
    pub(crate) fn rectangle(p: &Pusher, o: V2, d: V2) -> Vec<D2> {
        let (o, d) = (
            [f64::from(o.x), f64::from(o.y)],
            [f64::from(d.x), f64::from(d.y)],
        );
        let (t, w) = (0.5 * f64::from(p.thickness), 0.5 * f64::from(p.width));
        [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .iter()
            .map(|(i, j)| {
                [
                    o[0] + i * t * d[0] - j * w * d[1],
                    o[1] + i * t * d[1] + j * w * d[0],
                ]
            })
            .collect()
    }

    /// Whether two convex polygons (or segments, or points) share a point: no separating
    /// axis among their edges' normals and directions.
    fn meet(a: &[D2], b: &[D2]) -> bool {
        let edges = |p: &[D2]| {
            (0..p.len())
                .map(|k| sub(p[(k + 1) % p.len()], p[k]))
                .collect::<Vec<_>>()
        };
        let mut axes: Vec<D2> = edges(a)
            .into_iter()
            .chain(edges(b))
            .flat_map(|e| [[-e[1], e[0]], e])
            .collect();
        axes.extend([[1.0, 0.0], [0.0, 1.0]]);
        axes.iter().all(|&n| {
            let span = |p: &[D2]| {
                p.iter().fold((f64::MAX, f64::MIN), |(lo, hi), v| {
                    (lo.min(dot(*v, n)), hi.max(dot(*v, n)))
                })
            };
            let ((alo, ahi), (blo, bhi)) = (span(a), span(b));
            ahi >= blo && bhi >= alo
        })
    }

    /// Where the ray from `p` along `d` first meets segment `q r`, if it does.
    fn ray_segment(p: D2, d: D2, q: D2, r: D2) -> Option<f64> {
        let (e, w) = (sub(r, q), sub(q, p));
        let den = cross(d, e);
        if den == 0.0 {
            if cross(w, d) != 0.0 {
                return None;
            }
            let (tq, tr) = (dot(w, d), dot(sub(r, p), d));
            return [tq, tr].into_iter().filter(|t| *t >= 0.0).reduce(f64::min);
        }
        let (t, s) = (cross(w, e) / den, cross(w, d) / den);
        (t >= 0.0 && (0.0..=1.0).contains(&s)).then_some(t)
    }

    /// Brute force: 0 when they meet, else the earliest vertex-edge contact of `a` moving
    /// along `d` with `b`.
    pub(crate) fn reference_sweep(a: &[D2], b: &[D2], d: V2) -> Option<f64> {
        if meet(a, b) {
            return Some(0.0);
        }
        let d = [f64::from(d.x), f64::from(d.y)];
        let back = [-d[0], -d[1]];
        let pairs = a.iter().map(|p| (p, b, d));
        pairs
            .chain(b.iter().map(|p| (p, a, back)))
            .flat_map(|(p, poly, dir)| {
                (0..poly.len())
                    .filter_map(move |k| ray_segment(*p, dir, poly[k], poly[(k + 1) % poly.len()]))
            })
            .reduce(f64::min)
    }

    fn point_segment(p: D2, q: D2, r: D2) -> f64 {
        let e = sub(r, q);
        let l = dot(e, e);
        let t = if l > 0.0 {
            (dot(sub(p, q), e) / l).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let c = [q[0] + t * e[0] - p[0], q[1] + t * e[1] - p[1]];
        dot(c, c).sqrt()
    }

    /// Brute force: 0 when they meet, else the least vertex-edge distance either way.
    fn reference_distance(a: &[D2], b: &[D2]) -> f64 {
        if meet(a, b) {
            return 0.0;
        }
        a.iter()
            .map(|p| (p, b))
            .chain(b.iter().map(|p| (p, a)))
            .flat_map(|(p, poly)| {
                (0..poly.len()).map(move |k| point_segment(*p, poly[k], poly[(k + 1) % poly.len()]))
            })
            .fold(f64::MAX, f64::min)
    }

    fn xorshift(seed: u32) -> impl FnMut() -> f32 {
        let mut state = seed;
        move || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            (state >> 8) as f32 / 16_777_216.0
        }
    }

    /// The hull of 2-40 points in an ellipse around `c` with semi-axes `scale` times 3-43 mm;
    /// a segment now and then.
    fn random_hull(next: &mut impl FnMut() -> f32, c: [f32; 2], scale: f32) -> Hull {
        let count = 2 + (next() * 39.0) as usize;
        let flat = next() < 0.1;
        let (rx, ry) = (
            scale * (0.003 + 0.04 * next()),
            if flat {
                0.0
            } else {
                scale * (0.003 + 0.04 * next())
            },
        );
        let turn = 3.0 * next();
        let (s, co) = (libm::sinf(turn), libm::cosf(turn));
        let points: Vec<[f32; 3]> = (0..count)
            .map(|_| {
                let a = core::f32::consts::TAU * next();
                let r = libm::sqrtf(next());
                let (x, y) = (rx * r * libm::cosf(a), ry * r * libm::sinf(a));
                [c[0] + co * x - s * y, c[1] + s * x + co * y, 0.05]
            })
            .collect();
        Hull::from_points(&points).unwrap()
    }

    /// Compares `sweep`, `distance` and `within` with the brute forces on `count` random
    /// poses of `pusher` about each origin: hulls of `scale` times the usual size, centres
    /// and pusher centres spread over `spread` metres; `margins` for `within`. Returns how
    /// many poses are met after some travel and how many come within a margin.
    fn compare_with_brute_force(
        seed: u32,
        pusher: &Pusher,
        origins: &[[f32; 2]],
        spread: f32,
        scale: f32,
        margins: [f32; 2],
        count: usize,
    ) -> (usize, usize) {
        let mut next = xorshift(seed);
        let (mut hits, mut near) = (0, 0);
        for origin in origins {
            for _ in 0..count {
                let c = [origin[0] + spread * next(), origin[1] + spread * next()];
                let hull = random_hull(&mut next, c, scale);
                let o = V2::new(origin[0] + spread * next(), origin[1] + spread * next());
                let d = crate::geometry::direction(core::f32::consts::TAU * next());
                let frame = Frame::new(pusher, o, d);
                let (rect, b) = (rectangle(pusher, o, d), wide(&hull));
                let want = reference_sweep(&rect, &b, d);
                let got = frame.sweep(&hull);
                hits += usize::from(want.is_some_and(|t| t > 0.0));
                let tolerance = 1e-6 * f64::from(scale);
                match (got, want) {
                    (None, None) => {}
                    (Some(g), Some(w)) => {
                        assert!((f64::from(g) - w).abs() < tolerance, "{g} vs {w}");
                    }
                    _ => panic!("sweep {got:?} vs {want:?}"),
                }
                let want = reference_distance(&rect, &b);
                let got = frame.distance(&hull, f32::INFINITY);
                assert!((f64::from(got) - want).abs() < tolerance, "{got} vs {want}");
                for margin in margins {
                    if (want - f64::from(margin)).abs() > tolerance {
                        near += usize::from(want < f64::from(margin));
                        assert_eq!(frame.within(&hull, margin), want < f64::from(margin));
                    }
                }
            }
        }
        (hits, near)
    }

    #[test]
    fn sweep_and_distance_equal_a_brute_force() {
        // A bin at the origin and one 2.4 m out, where f32 spacing is 0.24 µm.
        let (hits, near) = compare_with_brute_force(
            0x2545_f491,
            &Pusher::default(),
            &[[0.2, 0.2], [1.3, 2.0]],
            0.1,
            1.0,
            [0.003, 0.01],
            1500,
        );
        // Most poses are met along the push, and many come within a margin.
        assert!(hits > 500 && near > 300, "{hits} {near}");
    }

    #[test]
    fn sweep_and_distance_equal_a_brute_force_for_a_pusher_two_metres_wide() {
        // A pusher 2 m wide and 4 cm thick among hulls up to 0.9 m across, 3 m out: the
        // hulls near it lie up to a metre off its centre, where a product of coordinates is
        // no longer smaller than their sum.
        let wide_pusher = Pusher {
            width: 2.0,
            thickness: 0.04,
            height: 0.045,
        };
        let (hits, near) = compare_with_brute_force(
            0x9e37_79b9,
            &wide_pusher,
            &[[3.0, 3.0]],
            2.0,
            10.0,
            [0.003, 0.05],
            1500,
        );
        assert!(hits > 300 && near > 200, "{hits} {near}");
    }

    fn square_hull(c: [f32; 2], half: f32) -> Hull {
        let points = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]
            .map(|[i, j]| [c[0] + i * half, c[1] + j * half, 0.05]);
        Hull::from_points(&points).unwrap()
    }

    #[test]
    fn a_pusher_inside_a_footprint_overlaps_it() {
        // 2 x 1.6 cm pusher in a 20 cm square: no edge near it, inside by the crossing count.
        let big = square_hull([0.2, 0.2], 0.1);
        let frame = Frame::new(&Pusher::default(), V2::new(0.2, 0.2), V2::new(0.6, 0.8));
        assert!(frame.within(&big, 0.003));
        assert_eq!(frame.distance(&big, f32::INFINITY), 0.0);
        assert_eq!(frame.sweep(&big), Some(0.0));
        // Never within a margin of 0.
        assert!(!frame.within(&big, 0.0));
    }

    #[test]
    fn a_hull_touching_the_pushers_back_face_is_met_at_once() {
        // Dyadic sizes, so the back face and the square's front edge are both exactly at
        // x = 0.2421875: touching is meeting, after no travel, wherever the square lies
        // across the band.
        let pusher = Pusher {
            width: 0.03125,
            thickness: 0.015625,
            height: 0.045,
        };
        let frame = Frame::new(&pusher, V2::new(0.25, 0.25), V2::x());
        for y in [0.25, 0.25 + 0.015625, 0.25 - 0.015625] {
            let behind = square_hull([0.2421875 - 0.03125, y], 0.03125);
            assert_eq!(frame.sweep(&behind), Some(0.0), "{y}");
            assert_eq!(frame.distance(&behind, f32::INFINITY), 0.0, "{y}");
        }
        // 1/1024 m further back it is apart, and never met moving forward.
        let apart = square_hull([0.2421875 - 0.03125 - 0.0009765625, 0.25], 0.03125);
        assert_eq!(frame.sweep(&apart), None);
    }

    #[test]
    fn a_hull_exactly_the_margin_from_the_pushers_corner_is_not_within_it() {
        // Dyadic sizes: the square's corner 3/256 m along and 4/256 m across from the
        // pusher's corner, 5/256 m from it exactly in f32; the extents along either axis
        // are under the margin, so only the distance decides.
        let pusher = Pusher {
            width: 0.03125,
            thickness: 0.015625,
            height: 0.045,
        };
        let frame = Frame::new(&pusher, V2::new(0.25, 0.25), V2::x());
        let corner = [
            0.25 + 0.0078125 + 3.0 / 256.0,
            0.25 + 0.015625 + 4.0 / 256.0,
        ];
        let square = square_hull([corner[0] + 0.03125, corner[1] + 0.03125], 0.03125);
        let margin = 5.0 / 256.0;
        assert_eq!(frame.distance(&square, f32::INFINITY), margin);
        assert!(!frame.within(&square, margin));
        assert!(frame.within(&square, 0.02));
    }

    #[test]
    fn a_vertex_on_the_pushers_axis_ahead_is_not_counted_as_a_crossing() {
        // A triangle ahead whose apex lies exactly on the pusher's axis (c = 0), one
        // neighbour above it and one below: the axis passes through the apex and the far
        // edge, two crossings, so the pusher is outside and the distance is the apex's.
        let frame = Frame::new(&Pusher::default(), V2::new(0.25, 0.25), V2::x());
        let points = [[0.35, 0.25, 0.05], [0.45, 0.2, 0.05], [0.45, 0.3, 0.05]];
        let triangle = Hull::from_points(&points).unwrap();
        let want = 0.35 - 0.25 - 0.5 * Pusher::default().thickness;
        let got = frame.distance(&triangle, f32::INFINITY);
        assert!((got - want).abs() < 1e-6, "{got} vs {want}");
        // The mirror image, the apex behind the pusher.
        let points = [[0.15, 0.25, 0.05], [0.05, 0.3, 0.05], [0.05, 0.2, 0.05]];
        let triangle = Hull::from_points(&points).unwrap();
        let got = frame.distance(&triangle, f32::INFINITY);
        assert!((got - want).abs() < 1e-6, "{got} vs {want}");
    }

    #[test]
    fn sweep_and_distance_equal_a_brute_force_for_hulls_around_the_pusher() {
        // Hulls 3-43 cm across about the pusher's centre: the pusher often lies wholly
        // inside one, no edge within reach, which only the crossing count tells.
        let (hits, near) = compare_with_brute_force(
            0x6c07_8965,
            &Pusher::default(),
            &[[0.25, 0.2]],
            0.3,
            10.0,
            [0.003, 0.01],
            1500,
        );
        assert!(hits > 100 && near > 300, "{hits} {near}");
    }

    #[test]
    fn a_segment_across_the_pusher_overlaps_it_with_no_vertex_inside() {
        let points = [[0.15, 0.2, 0.05], [0.25, 0.2, 0.05]];
        let segment = Hull::from_points(&points).unwrap();
        let frame = Frame::new(&Pusher::default(), V2::new(0.2, 0.2), V2::new(0.0, 1.0));
        assert!(frame.within(&segment, 0.001));
        assert_eq!(frame.sweep(&segment), Some(0.0));
        // Moved 1 cm ahead of the pusher's front face (0.8 cm from its centre along +y).
        let ahead = Hull::from_points(&points.map(|p| [p[0], p[1] + 0.018, p[2]])).unwrap();
        let t = frame.sweep(&ahead).unwrap();
        assert!((t - 0.01).abs() < 1e-6, "{t}");
        assert!(!frame.within(&ahead, 0.0099) && frame.within(&ahead, 0.0101));
    }

    #[test]
    fn a_corner_diagonally_off_the_pushers_corner_is_at_its_euclidean_distance() {
        // The pusher's front-left corner at (0.208, 0.21); a square's corner 3 mm off along
        // the diagonal (2.12 mm along each axis): the axis extents are 2.12 mm apart, the
        // shapes 3 mm.
        let off = 0.003 / core::f32::consts::SQRT_2;
        let sq = square_hull([0.208 + off + 0.01, 0.21 + off + 0.01], 0.01);
        let frame = Frame::new(&Pusher::default(), V2::new(0.2, 0.2), V2::x());
        let g = frame.distance(&sq, f32::INFINITY);
        assert!((g - 0.003).abs() < 1e-6, "{g}");
        assert!(!frame.within(&sq, 0.0029) && frame.within(&sq, 0.0031));
        // Beside the band: never met along the push.
        assert_eq!(frame.sweep(&sq), None);
    }
}
