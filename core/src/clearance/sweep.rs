//! Exact sweeps of one footprint hull past another, for a whole fan of directions at once.
//!
//! Footprint `a` moved by `t d` meets footprint `b` exactly when `t d` lies in the Minkowski
//! difference `M = b ⊕ (−a)`: a convex polygon of at most `2 H` vertices (`H` =
//! [`HULL_CAPACITY`]), built once per pair by merging the two hulls' edges by angle. The time
//! of impact along unit `d` is where the ray from the origin along `d` enters `M`: 0 when the
//! origin is in `M` (the hulls touch or overlap), none when the ray misses it.
//!
//! A ray from outside `M` enters it through the near chain, the edges that face the origin.
//! Seen from the origin that chain turns one way through less than π, so rays sorted by angle
//! meet its edges in order: one walk with two pointers answers every ray of a fan in
//! `O(|M| + rays)`, where a GJK sweep per ray costs up to 100 iterations of two support
//! passes. The ray `−d` in `M` is the ray `d` in `−M`, whose near chain is the same edges
//! negated, so the backward fan of a pair walks the same `M`.
//!
//! Rounding: a hull's vertices are f32, and an enclosing support polygon can turn the wrong
//! way by a fraction of a micrometre where two corners nearly coincide. The merge needs
//! edges in angular order, so each hull is first made convex by dropping such vertices
//! (moving its boundary by that fraction, outward), and `M` keeps the hulls' own edge vectors
//! rather than differences of its rounded vertices: which side of an edge the origin lies on,
//! and where a ray crosses it, then hold to about 1e-8 m even for edges far shorter than that.

use crate::footprint::{Hull, HULL_CAPACITY};
use crate::geometry::V2;

/// Most rays one [`Difference::lower_fan`] call answers: its cone test is kept as a bit mask.
pub(crate) const FAN_CAPACITY: usize = 32;

/// Most vertices of a difference: each merge step adds one and takes at least one edge.
const CAPACITY: usize = 2 * HULL_CAPACITY;
const _: () = assert!(CAPACITY <= 64, "the facing edges are a u64 bit mask");

/// The Minkowski difference `b ⊕ (−a)` of two footprint hulls, counter-clockwise. It keeps
/// the two convex polygons and, per vertex, which of their vertices it sums: 0.7 KB where
/// its vertices and edges would take 1 KB more.
pub(crate) struct Difference {
    /// `b`'s vertices and `−a`'s, convex, counter-clockwise from their lowest.
    p: heapless::Vec<V2, HULL_CAPACITY>,
    q: heapless::Vec<V2, HULL_CAPACITY>,
    /// Vertex `k` is `p[i] + q[j]` for `steps[k] = [i, j]`; edge `k` runs from vertex `k` to
    /// vertex `k + 1` (cyclically): an edge of `p` or `q`, or the sum of two parallel ones.
    steps: heapless::Vec<[u8; 2], CAPACITY>,
    /// Bit `k` set: edge `k` faces the origin, which lies strictly outside its line.
    /// Negating `M` keeps which edges face the origin.
    facing: u64,
}

impl Difference {
    /// `b ⊕ (−a)`: the translations of `a` that make it meet `b`.
    #[cfg(any(test, feature = "unit-costs"))]
    pub(crate) fn of(a: &Hull, b: &Hull) -> Self {
        let mut m = Self::empty();
        m.set(a, b);
        m
    }

    /// No polygon yet; [`set`](Self::set) makes one.
    pub(crate) fn empty() -> Self {
        Self {
            p: heapless::Vec::new(),
            q: heapless::Vec::new(),
            steps: heapless::Vec::new(),
            facing: 0,
        }
    }

    /// Becomes `b ⊕ (−a)`, in place. Work: one pass over each hull to make it convex, `|a| +
    /// |b|` merge steps. Both polygons are walked counter-clockwise from their lowest vertex,
    /// taking at each step the edge of smaller angle in [0, 2π); parallel edges are taken
    /// together.
    pub(crate) fn set(&mut self, a: &Hull, b: &Hull) {
        convex(b.vertices(), 1.0, &mut self.p, |_, _| {});
        convex(a.vertices(), -1.0, &mut self.q, |_, _| {});
        self.facing = merge(&self.p, &self.q, &mut self.steps);
    }

    fn view(&self) -> View<'_, [V2]> {
        View {
            p: self.p.as_slice(),
            q: &self.q,
            steps: &self.steps,
        }
    }

    /// Vertex `k` (cyclically), times `sign`.
    fn vertex(&self, k: usize, sign: f32) -> V2 {
        self.view().vertex(k) * sign
    }

    /// Edge `k` (cyclically), from vertex `k` to `k + 1`, times `sign`: the edges the merge
    /// took, as the hulls' own vertex differences.
    fn edge(&self, k: usize, sign: f32) -> V2 {
        self.view().edge(k) * sign
    }

    /// Distance (m) from `x` to `M`, 0 when `x` is in it: the gap between `a` moved by `x`
    /// and `b`, exactly. See [`View::distance`] for `below`.
    pub(crate) fn distance(&self, x: V2, below: f32) -> f32 {
        self.view().distance(x, below)
    }

    /// Where the ray from `origin` along unit `dir` enters `M` (its parameter, at least 0: 0
    /// when `origin` is in `M`), `None` when it misses. From outside, the ray enters through
    /// an edge that faces `origin` and whose ends lie on either side of the ray, as the fan
    /// walk finds it (`hit`); each vertex's side is computed once, so a ray through a vertex
    /// is seen by one of its edges. A half-plane clip would be shorter, but on a flat `M`
    /// (two nearly parallel segments) its strip runs past `M`'s ends and reports hits there.
    /// Work: one pass over `M`'s edges; a second only when no edge faces `origin`.
    pub(crate) fn ray(&self, origin: V2, dir: V2) -> Option<f32> {
        let n = self.steps.len();
        if n == 0 {
            return None;
        }
        let from = |k: usize| self.vertex(k, 1.0) - origin;
        let mut entry: Option<f32> = None;
        let mut faced = false;
        let (mut a, mut side_a) = (from(0), cross(from(0), dir));
        for k in 0..n {
            let (b, e) = (from(k + 1), self.edge(k, 1.0));
            let side_b = cross(b, dir);
            // Facing: `origin` strictly right of the edge, outside `M`.
            if cross(e, -a) < 0.0 {
                faced = true;
                if side_a <= 0.0 && side_b >= 0.0 {
                    let t = hit(a, b, e, dir);
                    entry = Some(entry.map_or(t, |s| s.min(t)));
                }
            }
            (a, side_a) = (b, side_b);
        }
        if faced {
            return entry;
        }
        // No edge faces `origin`: it is in `M`, or `M` is flat and `origin` on its line,
        // where the ray meets `M` along that line or not at all.
        let (lo, hi) = (0..n).map(from).fold(
            (V2::repeat(f32::INFINITY), V2::repeat(f32::NEG_INFINITY)),
            |(lo, hi), v| (lo.inf(&v), hi.sup(&v)),
        );
        if lo.x <= 0.0 && lo.y <= 0.0 && hi.x >= 0.0 && hi.y >= 0.0 {
            return Some(0.0);
        }
        (0..n)
            .filter_map(|k| ray_segment(origin, dir, self.vertex(k, 1.0), self.vertex(k + 1, 1.0)))
            .reduce(f32::min)
    }

    /// The vertices, counter-clockwise.
    #[cfg(test)]
    pub(crate) fn vertices(&self) -> heapless::Vec<V2, CAPACITY> {
        (0..self.steps.len()).map(|k| self.vertex(k, 1.0)).collect()
    }

    /// Lowers `times[k]` to the time of impact along `rays[k]` of the ray from the origin into
    /// `M` (`backward`: into `−M`, which is the ray along `−rays[k]` into `M`), for the rays that
    /// meet it; leaves the others. `rays` are unit vectors sorted counter-clockwise by angle
    /// over less than a full turn, at most [`FAN_CAPACITY`] (the rest are ignored). Work: per
    /// run of edges facing the origin (one, unless rounding splits it) two passes over the
    /// rays and one over the run.
    pub(crate) fn lower_fan(&self, rays: &[V2], backward: bool, times: &mut [f32]) {
        let n = self.steps.len();
        let count = rays.len().min(times.len()).min(FAN_CAPACITY);
        let (Some(rays), Some(times)) = (rays.get(..count), times.get_mut(..count)) else {
            return;
        };
        let sign = if backward { -1.0 } else { 1.0 };
        if n == 0 {
            return;
        }
        if self.facing == 0 {
            self.lower_inside(sign, rays, times);
            return;
        }
        let facing = |k: usize| self.facing & 1u64.wrapping_shl(wrap(k, n) as u32) != 0;
        // Every edge faces the origin only in a clockwise polygon; none is built.
        let Some(back) = (0..n).find(|&k| !facing(k)) else {
            return;
        };
        // Runs of facing edges, cyclically from an edge that does not face the origin.
        let mut k = back + 1;
        while k < back + n {
            if !facing(k) {
                k += 1;
                continue;
            }
            let start = k;
            while k < back + n && facing(k) {
                k += 1;
            }
            // Edges start..k; seen from the origin their vertices turn counter-clockwise from
            // vertex k (chain point 0) back to vertex `start` (chain point k - start), and
            // chain points l and l + 1 are joined by edge k - l - 1.
            let end = k;
            let chain = Chain {
                point: |l: usize| self.vertex(end - l, sign),
                edge: |l: usize| self.edge(end - l - 1, sign),
                edges: end - start,
            };
            chain.walk(rays, times);
        }
    }

    /// `M` has no edge facing the origin: the origin is in it (the hulls touch or overlap),
    /// or `M` is flat, on a line through the origin, and met only by a ray along that line.
    fn lower_inside(&self, sign: f32, rays: &[V2], times: &mut [f32]) {
        let n = self.steps.len();
        let (lo, hi) = (0..n).map(|k| self.vertex(k, 1.0)).fold(
            (V2::repeat(f32::INFINITY), V2::repeat(f32::NEG_INFINITY)),
            |(lo, hi), v| (lo.inf(&v), hi.sup(&v)),
        );
        if lo.x <= 0.0 && lo.y <= 0.0 && hi.x >= 0.0 && hi.y >= 0.0 {
            for t in times.iter_mut() {
                *t = t.min(0.0);
            }
            return;
        }
        for (r, t) in rays.iter().zip(times.iter_mut()) {
            for k in 0..n {
                let v = self.vertex(k, sign);
                let along = r.dot(&v);
                if cross(*r, v) == 0.0 && along >= 0.0 {
                    *t = t.min(along);
                }
            }
        }
    }
}

/// The vertices of a hull (times `sign`) counter-clockwise from the lowest (least y, then
/// least x), without repeated vertices and without those where the boundary turns clockwise:
/// the vertices of the convex hull they span, when rounding made them not quite convex. Each
/// vertex pushed at `out[k]` is told to `kept(k, its index in vs)`. One pass with a stack,
/// each vertex pushed and popped at most once.
fn convex(
    vs: &[[f32; 2]],
    sign: f32,
    out: &mut heapless::Vec<V2, HULL_CAPACITY>,
    mut kept: impl FnMut(usize, u8),
) {
    let n = vs.len();
    let at = |k: usize| {
        vs.get(wrap(k, n))
            .map_or_else(V2::zeros, |v| V2::new(sign * v[0], sign * v[1]))
    };
    let start = (1..n).fold(0, |best, k| {
        let (v, w) = (at(k), at(best));
        if v.y < w.y || (v.y == w.y && v.x < w.x) {
            k
        } else {
            best
        }
    });
    out.clear();
    let reflex = |out: &[V2], next: V2| match out {
        [.., u, v] => cross(*v - *u, next - *v) < 0.0,
        _ => false,
    };
    for k in start..start + n {
        let v = at(k);
        if out.last() == Some(&v) {
            continue;
        }
        while reflex(out, v) {
            out.pop();
        }
        kept(out.len(), wrap(k, n) as u8);
        let _ = out.push(v);
    }
    // Closing the loop: drop trailing vertices that turn clockwise into the first, and a last
    // vertex equal to it.
    if let Some(&first) = out.first() {
        while out.len() > 2 && reflex(out, first) {
            out.pop();
        }
        if out.len() > 1 && out.last() == Some(&first) {
            out.pop();
        }
    }
}

/// A convex polygon's vertices by index: a hull made convex (`[V2]`), or a footprint hull's
/// own vertices (`[[f32; 2]]`), which [`Nearby`] indexes instead of keeping a copy.
trait Corners {
    /// Vertex `i`, the origin past the end.
    fn corner(&self, i: u8) -> V2;
}

impl Corners for [V2] {
    fn corner(&self, i: u8) -> V2 {
        self.get(usize::from(i)).copied().unwrap_or_else(V2::zeros)
    }
}

impl Corners for [[f32; 2]] {
    fn corner(&self, i: u8) -> V2 {
        self.get(usize::from(i))
            .map_or_else(V2::zeros, |v| V2::new(v[0], v[1]))
    }
}

/// Order of two edge vectors by angle in [0, 2π) from +x, without trigonometry: the upper
/// half-plane (and +x) first, then by the turn between them.
fn turn_order(e: V2, f: V2) -> core::cmp::Ordering {
    let lower = |v: V2| v.y < 0.0 || (v.y == 0.0 && v.x < 0.0);
    match (lower(e), lower(f)) {
        (false, true) => core::cmp::Ordering::Less,
        (true, false) => core::cmp::Ordering::Greater,
        _ => {
            let c = cross(e, f);
            if c > 0.0 {
                core::cmp::Ordering::Less
            } else if c < 0.0 {
                core::cmp::Ordering::Greater
            } else {
                core::cmp::Ordering::Equal
            }
        }
    }
}

/// One run of facing edges, as chain points `point(0)..=point(edges)` in counter-clockwise
/// order seen from the origin; `edge(l)` is the edge vector from chain point `l + 1` to `l`
/// (in `M`'s own direction). Each edge turns strictly counter-clockwise seen from the origin.
struct Chain<U, E> {
    point: U,
    edge: E,
    edges: usize,
}

impl<U: Fn(usize) -> V2, E: Fn(usize) -> V2> Chain<U, E> {
    /// Lowers `times` for the rays that enter `M` through this chain.
    fn walk(&self, rays: &[V2], times: &mut [f32]) {
        let m = self.edges;
        if m == 0 {
            return;
        }
        let (first, last) = ((self.point)(0), (self.point)(m));
        if cross(first, last) <= 0.0 {
            // The run turns through π or more: the origin is on `M`'s boundary up to
            // rounding, and the cone test below would not hold. Each edge is tested alone.
            for (r, t) in rays.iter().zip(times.iter_mut()) {
                for l in 0..m {
                    let (a, b) = ((self.point)(l), (self.point)(l + 1));
                    if cross(a, *r) >= 0.0 && cross(*r, b) >= 0.0 {
                        *t = t.min(self.hit(l, *r));
                    }
                }
            }
            return;
        }
        // The rays in the cone from `first` to `last` (less than π) are one cyclic run of
        // `rays`.
        let mut inside = 0u32;
        for (k, r) in rays.iter().enumerate() {
            if cross(first, *r) >= 0.0 && cross(*r, last) >= 0.0 {
                inside |= 1u32.wrapping_shl(k as u32);
            }
        }
        if inside == 0 {
            return;
        }
        let count = rays.len();
        let is_in = |k: usize| inside & 1u32.wrapping_shl(wrap(k, count) as u32) != 0;
        // Its first ray: one whose predecessor is outside; the first ray when all are inside.
        let start = (0..count)
            .find(|&k| is_in(k) && !is_in(k + count - 1))
            .unwrap_or(0);
        let mut l = 0;
        for k in (start..start + count).map(|k| wrap(k, count)) {
            let (Some(&r), true) = (rays.get(k), is_in(k)) else {
                break;
            };
            // Past chain point l + 1, the ray enters through a later edge.
            while l + 1 < m && cross((self.point)(l + 1), r) > 0.0 {
                l += 1;
            }
            if let Some(t) = times.get_mut(k) {
                *t = t.min(self.hit(l, r));
            }
        }
    }

    /// Distance along unit `r` from the origin to where it crosses edge `l`'s line, for `r`
    /// between the edge's ends seen from the origin. The crossing's distance is its
    /// projection on `r`, so it lies between those of the ends: limiting it there changes
    /// only rounding, and gives the nearer end for an edge along the ray itself.
    fn hit(&self, l: usize, r: V2) -> f32 {
        hit((self.point)(l), (self.point)(l + 1), (self.edge)(l), r)
    }
}

/// Merges convex polygons `p` and `q` (counter-clockwise from their lowest vertex) into the
/// steps of their Minkowski sum (`steps` of [`Difference`]); returns the edges that face the
/// origin as a bit mask. Work: `|p| + |q|` steps, each taking the edge of smaller angle in
/// [0, 2π), parallel edges together.
fn merge(p: &[V2], q: &[V2], steps: &mut heapless::Vec<[u8; 2], CAPACITY>) -> u64 {
    steps.clear();
    let mut facing = 0u64;
    let (np, nq) = (p.len(), q.len());
    let at = |c: &[V2], k: usize| c.get(wrap(k, c.len())).copied().unwrap_or_else(V2::zeros);
    let (mut i, mut j) = (0, 0);
    // Each step takes at least one edge, so at most np + nq vertices: within capacity.
    while i < np || j < nq {
        let (vp, vq) = (at(p, i), at(q, j));
        let (ep, eq) = (at(p, i + 1) - vp, at(q, j + 1) - vq);
        let _ = steps.push([wrap(i, np) as u8, wrap(j, nq) as u8]);
        let (take_p, take_q) = if i == np {
            (false, true)
        } else if j == nq {
            (true, false)
        } else {
            match turn_order(ep, eq) {
                core::cmp::Ordering::Less => (true, false),
                core::cmp::Ordering::Greater => (false, true),
                core::cmp::Ordering::Equal => (true, true),
            }
        };
        let mut edge = V2::zeros();
        if take_p {
            edge += ep;
            i += 1;
        }
        if take_q {
            edge += eq;
            j += 1;
        }
        if cross(vp + vq, edge) < 0.0 {
            facing |= 1u64.wrapping_shl(steps.len() as u32 - 1);
        }
    }
    facing
}

/// A Minkowski sum as its two convex polygons and merge steps, borrowed: a [`Difference`]'s,
/// or one of [`Nearby`]'s, which share one `q` and index the other footprint's own hull.
struct View<'a, P: ?Sized> {
    p: &'a P,
    q: &'a [V2],
    steps: &'a [[u8; 2]],
}

impl<P: Corners + ?Sized> View<'_, P> {
    /// Vertex `k` (cyclically).
    fn vertex(&self, k: usize) -> V2 {
        let [i, j] = self.step(k);
        self.p.corner(i) + self.q.corner(j)
    }

    /// Edge `k` (cyclically), from vertex `k` to `k + 1`: the edges the merge took, as the
    /// hulls' own vertex differences.
    fn edge(&self, k: usize) -> V2 {
        let ([i, j], [i2, j2]) = (self.step(k), self.step(k + 1));
        let (p, q) = (|i: u8| self.p.corner(i), |j: u8| self.q.corner(j));
        let mut e = V2::zeros();
        if i2 != i {
            e += p(i2) - p(i);
        }
        if j2 != j {
            e += q(j2) - q(j);
        }
        e
    }

    fn step(&self, k: usize) -> [u8; 2] {
        let n = self.steps.len();
        self.steps.get(wrap(k, n)).copied().unwrap_or([0, 0])
    }

    /// Distance (m) from `x` to the sum, 0 when `x` is in it: the least distance to an edge
    /// that faces `x`, exactly when it is under `below`, else `below` or more (a caller that
    /// keeps the least of several gaps needs none at or above its least so far). An edge
    /// whose line is `below` or farther from `x` needs no distance to its ends. Work: one
    /// pass over the edges; a second only when the sum is flat and `x` on its line.
    fn distance(&self, x: V2, below: f32) -> f32 {
        let n = self.steps.len();
        let Some(&[i0, j0]) = self.steps.first() else {
            return below;
        };
        let (p, q) = (|i: u8| self.p.corner(i), |j: u8| self.q.corner(j));
        let mut v = p(i0) + q(j0);
        let mut step = [i0, j0];
        let bound = below * below;
        let mut nearest = f32::INFINITY;
        let mut faced = false;
        for k in 1..=n {
            let [i2, j2] = self.steps.get(k).copied().unwrap_or([i0, j0]);
            let [i, j] = step;
            let mut e = V2::zeros();
            if i2 != i {
                e += p(i2) - p(i);
            }
            if j2 != j {
                e += q(j2) - q(j);
            }
            let w = x - v;
            let side = cross(e, w);
            if side < 0.0 {
                faced = true;
                // The line's distance squared is side² / |e|², never above the segment's: a
                // line clearly farther than the bound or the nearest so far is passed over.
                let len2 = e.norm_squared();
                if side * side < bound.min(nearest) * len2 * LINE_SLACK {
                    nearest = nearest.min(segment_distance2(w, e));
                }
            }
            v = p(i2) + q(j2);
            step = [i2, j2];
        }
        if faced {
            return libm::sqrtf(nearest).min(below);
        }
        // No edge faces `x`: it is in the sum, or the sum is flat and `x` on its line.
        let (lo, hi) = (0..n).map(|k| self.vertex(k)).fold(
            (V2::repeat(f32::INFINITY), V2::repeat(f32::NEG_INFINITY)),
            |(lo, hi), v| (lo.inf(&v), hi.sup(&v)),
        );
        if lo.x <= x.x && lo.y <= x.y && hi.x >= x.x && hi.y >= x.y {
            return 0.0;
        }
        let nearest = (0..n)
            .map(|k| segment_distance2(x - self.vertex(k), self.edge(k)))
            .fold(f32::INFINITY, f32::min);
        below.min(libm::sqrtf(nearest))
    }
}

/// Factor over the rounding of an edge line's squared distance (a few ulps): a line within
/// it of the bound still has its segment measured, so the result is the same bits as
/// without the bound whenever it is under it.
const LINE_SLACK: f32 = 1.0 + 1.0e-5;

/// Most footprints [`Nearby`] keeps a Minkowski difference with: consecutive points of a
/// free-space search mostly measure the same few neighbours (over the firmware corpus' searches
/// 38.5 % of gaps needed a new difference with one kept, 13.0 % with four, 8.8 % with all).
pub(crate) const NEARBY: usize = 4;

/// The Minkowski differences `b ⊕ (−a)` of one footprint `a` with the last [`NEARBY`] others
/// it was measured against, least recently used replaced first: `−a` is made convex once, and
/// each kept difference is its merge steps alone, indexing `b`'s own hull: 840 B on a 32-bit
/// target, where copies of the hulls took 1.9 KB.
pub(crate) struct Nearby {
    q: heapless::Vec<V2, HULL_CAPACITY>,
    slots: [Slot; NEARBY],
    clock: u32,
}

/// One kept difference, with footprint `of`: vertex `k` is `b`'s own vertex `steps[k][0]`
/// plus `q[steps[k][1]]`.
struct Slot {
    of: Option<usize>,
    used: u32,
    steps: heapless::Vec<[u8; 2], CAPACITY>,
}

impl Nearby {
    /// No footprint yet; [`set`](Self::set) gives it one. A constant, so that a caller's
    /// `Nearby` is built in its own frame rather than copied there.
    pub(crate) const EMPTY: Self = Self {
        q: heapless::Vec::new(),
        slots: [Slot::EMPTY; NEARBY],
        clock: 0,
    };

    /// For footprint hull `a`.
    #[cfg(test)]
    pub(crate) fn of(a: &Hull) -> Self {
        let mut near = Self::EMPTY;
        near.set(a);
        near
    }

    /// Becomes the differences of footprint hull `a`, none kept yet, in place.
    pub(crate) fn set(&mut self, a: &Hull) {
        convex(a.vertices(), -1.0, &mut self.q, |_, _| {});
        for s in &mut self.slots {
            (s.of, s.used) = (None, 0);
        }
        self.clock = 0;
    }

    /// [`Difference::distance`] from `x` to the difference with footprint `j`'s hull `b`
    /// (the same hull at every call for `j`), made when it is not kept. The same bits as a
    /// [`Difference`] of the two.
    pub(crate) fn distance(&mut self, j: usize, b: &Hull, x: V2, below: f32) -> f32 {
        self.clock = self.clock.wrapping_add(1);
        let vs = b.vertices();
        let k = match self.slots.iter().position(|s| s.of == Some(j)) {
            Some(k) => k,
            None => {
                let k = (0..NEARBY)
                    .min_by_key(|&k| self.slots.get(k).map_or(0, |s| s.used))
                    .unwrap_or(0);
                if let Some(s) = self.slots.get_mut(k) {
                    s.set(j, vs, &self.q);
                }
                k
            }
        };
        let Some(s) = self.slots.get_mut(k) else {
            return below;
        };
        s.used = self.clock;
        View {
            p: vs,
            q: &self.q,
            steps: &s.steps,
        }
        .distance(x, below)
    }
}

impl Slot {
    const EMPTY: Self = Self {
        of: None,
        used: 0,
        steps: heapless::Vec::new(),
    };

    /// Becomes the difference with footprint `j`, whose hull has vertices `vs`: the merge of
    /// the convex polygon of `vs`, then its indices mapped back to those of `vs`.
    fn set(&mut self, j: usize, vs: &[[f32; 2]], q: &[V2]) {
        let (mut p, mut keep) = (heapless::Vec::new(), [0u8; HULL_CAPACITY]);
        convex(vs, 1.0, &mut p, |k, i| {
            if let Some(slot) = keep.get_mut(k) {
                *slot = i;
            }
        });
        merge(&p, q, &mut self.steps);
        for step in &mut self.steps {
            step[0] = keep.get(usize::from(step[0])).copied().unwrap_or(0);
        }
        self.of = Some(j);
    }
}

/// `k` modulo `n` for `k < 3 n` (every caller's range), without a division.
fn wrap(mut k: usize, n: usize) -> usize {
    while k >= n && n > 0 {
        k -= n;
    }
    k
}

fn cross(a: V2, b: V2) -> f32 {
    a.x * b.y - a.y * b.x
}

/// Where the ray from `origin` along unit `dir` first meets the segment `a b`: across it, or
/// along it (at once from within its span, else at its nearer end ahead).
fn ray_segment(origin: V2, dir: V2, a: V2, b: V2) -> Option<f32> {
    let (e, w) = (b - a, a - origin);
    let den = cross(dir, e);
    if den == 0.0 {
        if cross(w, dir) != 0.0 {
            return None;
        }
        let (ta, tb) = (dir.dot(&w), dir.dot(&(b - origin)));
        let (lo, hi) = (ta.min(tb), ta.max(tb));
        return (hi >= 0.0).then_some(lo.max(0.0));
    }
    let (t, s) = (cross(w, e) / den, cross(w, dir) / den);
    (t >= 0.0 && (0.0..=1.0).contains(&s)).then_some(t)
}

/// Distance along unit `r` from the origin to where it crosses the edge from `a` to `b`
/// (along `e`, the edge as the merge took it), for `r` between the ends seen from the
/// origin: limited to the ends' projections on `r`, which changes only rounding and gives
/// the nearer end for an edge along the ray.
fn hit(a: V2, b: V2, e: V2, r: V2) -> f32 {
    let (ta, tb) = (r.dot(&a), r.dot(&b));
    let (lo, hi) = (ta.min(tb), ta.max(tb));
    let den = cross(r, e);
    let t = if den < 0.0 { cross(b, e) / den } else { lo };
    t.max(lo).min(hi).max(0.0)
}

/// Squared distance from the origin of `w` (a point less the segment's start) to the
/// segment along `e` from that start.
fn segment_distance2(w: V2, e: V2) -> f32 {
    let len2 = e.norm_squared();
    let t = if len2 > 0.0 {
        (w.dot(&e) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (w - e * t).norm_squared()
}

#[cfg(test)]
pub(crate) mod tests {
    extern crate alloc;
    use super::*;
    use crate::geometry::direction;
    use alloc::vec::Vec;

    /// A footprint hull of `points` (floor plane).
    fn hull(points: &[[f32; 2]]) -> Hull {
        let p: heapless::Vec<[f32; 3], 64> = points.iter().map(|p| [p[0], p[1], 0.05]).collect();
        Hull::from_points(&p).unwrap()
    }

    /// The fan of `count` directions at `k · 2π / count`.
    fn fan(count: u16) -> heapless::Vec<V2, FAN_CAPACITY> {
        let step = core::f32::consts::TAU / f32::from(count);
        (0..count).map(|k| direction(f32::from(k) * step)).collect()
    }

    /// Times of impact of `a` along each of `rays` (forward) and against it (backward), by
    /// the fan; infinite for a miss.
    fn fan_times(a: &Hull, b: &Hull, rays: &[V2]) -> ([f32; FAN_CAPACITY], [f32; FAN_CAPACITY]) {
        let m = Difference::of(a, b);
        let mut forward = [f32::INFINITY; FAN_CAPACITY];
        let mut backward = [f32::INFINITY; FAN_CAPACITY];
        m.lower_fan(rays, false, &mut forward);
        m.lower_fan(rays, true, &mut backward);
        (forward, backward)
    }

    type D2 = [f64; 2];

    fn wide(h: &Hull) -> Vec<D2> {
        h.vertices()
            .iter()
            .map(|v| [f64::from(v[0]), f64::from(v[1])])
            .collect()
    }

    fn cross64(a: D2, b: D2) -> f64 {
        a[0] * b[1] - a[1] * b[0]
    }

    fn sub(a: D2, b: D2) -> D2 {
        [a[0] - b[0], a[1] - b[1]]
    }

    /// Whether two convex polygons (or segments) share a point: no separating axis among
    /// their edges' normals and directions.
    fn meet(a: &[D2], b: &[D2]) -> bool {
        let edges = |p: &[D2]| {
            (0..p.len())
                .map(|k| sub(p[(k + 1) % p.len()], p[k]))
                .collect::<Vec<_>>()
        };
        let axes = edges(a)
            .into_iter()
            .chain(edges(b))
            .flat_map(|e| [[-e[1], e[0]], e]);
        for n in axes {
            let span = |p: &[D2]| {
                p.iter().fold((f64::MAX, f64::MIN), |(lo, hi), v| {
                    let d = v[0] * n[0] + v[1] * n[1];
                    (lo.min(d), hi.max(d))
                })
            };
            let ((alo, ahi), (blo, bhi)) = (span(a), span(b));
            if ahi < blo || bhi < alo {
                return false;
            }
        }
        true
    }

    /// Where the ray from `p` along `d` first meets segment `q r` (f64), if it does.
    fn ray_segment(p: D2, d: D2, q: D2, r: D2) -> Option<f64> {
        let e = sub(r, q);
        let w = sub(q, p);
        let den = cross64(d, e);
        if den == 0.0 {
            // Parallel: on the same line, the nearer end ahead.
            if cross64(w, d) != 0.0 {
                return None;
            }
            let (tq, tr) = (w[0] * d[0] + w[1] * d[1], {
                let w2 = sub(r, p);
                w2[0] * d[0] + w2[1] * d[1]
            });
            return [tq, tr].into_iter().filter(|t| *t >= 0.0).reduce(f64::min);
        }
        let t = cross64(w, e) / den;
        let s = cross64(w, d) / den;
        (t >= 0.0 && (0.0..=1.0).contains(&s)).then_some(t)
    }

    /// Brute force in f64: 0 when they meet, else the earliest vertex-edge contact of `a`
    /// moving along `d` with `b`.
    pub(crate) fn reference(a: &Hull, b: &Hull, d: V2) -> Option<f64> {
        let (a, b) = (wide(a), wide(b));
        if meet(&a, &b) {
            return Some(0.0);
        }
        let d = [f64::from(d.x), f64::from(d.y)];
        let back = [-d[0], -d[1]];
        let mut best: Option<f64> = None;
        let mut see = |t: Option<f64>| {
            if let Some(t) = t {
                best = Some(best.map_or(t, |b| b.min(t)));
            }
        };
        for (p, poly, dir) in a
            .iter()
            .map(|p| (p, &b, d))
            .chain(b.iter().map(|p| (p, &a, back)))
        {
            for k in 0..poly.len() {
                see(ray_segment(*p, dir, poly[k], poly[(k + 1) % poly.len()]));
            }
        }
        best
    }

    /// A random convex polygon: the hull of 3-40 points in an ellipse around `c`.
    fn random_hull(next: &mut impl FnMut() -> f32, c: [f32; 2]) -> Hull {
        let count = 3 + (next() * 38.0) as usize;
        let (rx, ry, turn) = (0.005 + 0.03 * next(), 0.005 + 0.03 * next(), 3.0 * next());
        let (s, co) = (libm::sinf(turn), libm::cosf(turn));
        let points: Vec<[f32; 2]> = (0..count)
            .map(|_| {
                let a = core::f32::consts::TAU * next();
                let r = libm::sqrtf(next());
                let (x, y) = (rx * r * libm::cosf(a), ry * r * libm::sinf(a));
                [c[0] + co * x - s * y, c[1] + s * x + co * y]
            })
            .collect();
        hull(&points)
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

    fn agrees(got: f32, want: Option<f64>, scale: f64) -> bool {
        match want {
            None => got == f32::INFINITY,
            Some(w) => (f64::from(got) - w).abs() <= 1e-6 * scale.max(1.0) + 2e-7,
        }
    }

    /// Distance (f64) from `p` to the segment `q r`.
    fn point_segment(p: D2, q: D2, r: D2) -> f64 {
        let (e, w) = (sub(r, q), sub(p, q));
        let len2 = e[0] * e[0] + e[1] * e[1];
        let t = if len2 > 0.0 {
            ((w[0] * e[0] + w[1] * e[1]) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let d = [w[0] - t * e[0], w[1] - t * e[1]];
        (d[0] * d[0] + d[1] * d[1]).sqrt()
    }

    /// Brute force in f64: 0 when they meet, else the least vertex-to-edge distance either
    /// way.
    pub(crate) fn reference_gap(a: &Hull, b: &Hull) -> f64 {
        let (a, b) = (wide(a), wide(b));
        if meet(&a, &b) {
            return 0.0;
        }
        let mut best = f64::INFINITY;
        for (p, poly) in a.iter().map(|p| (p, &b)).chain(b.iter().map(|p| (p, &a))) {
            for k in 0..poly.len() {
                best = best.min(point_segment(*p, poly[k], poly[(k + 1) % poly.len()]));
            }
        }
        best
    }

    /// `h` moved by `by`.
    fn moved(h: &Hull, by: V2) -> Hull {
        let points: Vec<[f32; 2]> = h
            .vertices()
            .iter()
            .map(|v| [v[0] + by.x, v[1] + by.y])
            .collect();
        hull(&points)
    }

    #[test]
    fn the_gap_and_the_ray_equal_a_brute_force_on_random_pairs() {
        // Pairs apart, touching and overlapping, in a bin at the origin and 2.4 m out; each
        // moved by a random offset (the free-space search's question) and swept from it
        // along a random direction (the chain's).
        let mut next = xorshift(0x5eed_1234);
        let (mut apart, mut met, mut grazes) = (0, 0, 0);
        for k in 0..3000 {
            let base = if k % 2 == 0 { 0.2 } else { 2.4 };
            let a = random_hull(&mut next, [base, base]);
            let c = [base + 0.16 * (next() - 0.5), base + 0.16 * (next() - 0.5)];
            let b = random_hull(&mut next, c);
            let offset = V2::new(0.1 * (next() - 0.5), 0.1 * (next() - 0.5));
            let m = Difference::of(&a, &b);
            let got = m.distance(offset, f32::INFINITY);
            let want = reference_gap(&moved(&a, offset), &b);
            apart += usize::from(want > 1e-4);
            assert!(
                (f64::from(got) - want).abs() <= 1e-6,
                "pair {k}: {got} against {want}"
            );
            let dir = direction(core::f32::consts::TAU * next());
            let ray = m.ray(offset, dir);
            let want = reference(&moved(&a, offset), &b, dir);
            met += usize::from(want.is_some_and(|t| t > 0.0));
            match (ray, want) {
                (Some(t), Some(w)) => assert!(
                    (f64::from(t) - w).abs() <= 1e-6,
                    "pair {k}: ray {t} against {w}"
                ),
                (None, None) => {}
                // A graze: the ray touches `M` at one point, up to rounding.
                (Some(t), None) => {
                    let touch = reference_gap(&moved(&a, offset + dir * t), &b);
                    assert!(touch <= 1e-6, "pair {k}: ray {t} against a miss");
                    grazes += 1;
                }
                (None, Some(w)) => {
                    assert!(
                        m.distance(offset + dir * w as f32, f32::INFINITY) <= 1e-6,
                        "pair {k}: {w}"
                    );
                    grazes += 1;
                }
            }
        }
        assert!(apart > 1000 && met > 300, "{apart} apart, {met} met");
        assert!(grazes <= 3, "{grazes} grazes");
    }

    #[test]
    fn nearby_keeps_no_hull_copies() {
        // Its steps index the other footprint's hull; a copy of that hull per slot (1.9 KB
        // on the Cortex-M4F) would sit in the frame under every free-space search.
        let steps = core::mem::size_of::<heapless::Vec<[u8; 2], CAPACITY>>();
        let hull = core::mem::size_of::<heapless::Vec<V2, HULL_CAPACITY>>();
        assert!(core::mem::size_of::<Nearby>() < hull + NEARBY * (steps + hull));
    }

    #[test]
    fn nearby_keeps_the_bits_of_a_difference_and_stops_at_its_bound() {
        // One hull against seven others, visited in an order that keeps some and replaces
        // others (more than NEARBY of them): every gap is the bits of a fresh difference's,
        // and with a bound it is the least of the two, to the bit.
        let mut next = xorshift(0x0dd_ba11);
        let a = random_hull(&mut next, [0.3, 0.3]);
        let others: Vec<Hull> = (0..7)
            .map(|_| {
                let c = [0.3 + 0.2 * (next() - 0.5), 0.3 + 0.2 * (next() - 0.5)];
                random_hull(&mut next, c)
            })
            .collect();
        let mut near = Nearby::of(&a);
        let (mut under, mut over) = (0, 0);
        for k in 0..2000 {
            let j = if k % 3 == 0 {
                (next() * 7.0) as usize % 7
            } else {
                (k / 5) % 3
            };
            let x = V2::new(0.2 * (next() - 0.5), 0.2 * (next() - 0.5));
            let exact = Difference::of(&a, &others[j]).distance(x, f32::INFINITY);
            let below = if k % 2 == 0 {
                f32::INFINITY
            } else {
                0.08 * next()
            };
            let got = near.distance(j, &others[j], x, below);
            assert_eq!(
                got.to_bits(),
                exact.min(below).to_bits(),
                "{k}: {got} {exact} {below}"
            );
            if exact < below {
                under += 1;
            } else {
                over += 1;
            }
        }
        assert!(under > 500 && over > 200, "{under} under, {over} over");
    }

    #[test]
    fn nearly_parallel_segments_are_missed_past_their_ends() {
        // Two 1 cm segments of the firmware corpus (scene 184, footprints 0 and 3), parallel
        // but for rounding: their difference is a parallelogram a fraction of a micrometre
        // wide, 2 cm long. A half-plane clip of the ray took the strip along it for the
        // difference and reported hits up to 1 m past its ends, for 22 of 64 directions.
        let a = hull(&[[-0.028845608, 0.048156813], [-0.018845608, 0.05115681]]);
        let b = hull(&[[0.09042135, -0.124616295], [0.10042135, -0.1216163]]);
        let m = Difference::of(&a, &b);
        let mut hits = 0;
        for k in 0..256 {
            let dir = direction(core::f32::consts::TAU * k as f32 / 256.0);
            let want = reference(&a, &b, dir);
            match (m.ray(V2::zeros(), dir), want) {
                (Some(t), Some(w)) => {
                    assert!((f64::from(t) - w).abs() <= 1e-6, "{k}: {t} against {w}");
                    hits += 1;
                }
                (got, want) => assert_eq!(got.is_some(), want.is_some(), "{k}: {got:?}"),
            }
        }
        // The difference subtends 5.4 degrees from the origin: 4 of 256 rays meet it.
        assert_eq!(hits, 4);
    }

    #[test]
    fn a_flat_difference_is_measured_along_and_across_its_line() {
        // Two collinear segments 1 cm apart on y = 0.1: their difference is the segment
        // x in [0.01, 0.05] on y = 0.
        let a = hull(&[[0.0, 0.1], [0.02, 0.1]]);
        let b = hull(&[[0.03, 0.1], [0.05, 0.1]]);
        let m = Difference::of(&a, &b);
        let near = |got: f32, want: f32| (got - want).abs() < 1e-7;
        assert!(
            near(m.distance(V2::zeros(), f32::INFINITY), 0.01),
            "{}",
            m.distance(V2::zeros(), f32::INFINITY)
        );
        assert!(near(m.distance(V2::new(0.03, 0.0), f32::INFINITY), 0.0));
        assert!(near(m.distance(V2::new(0.08, 0.0), f32::INFINITY), 0.03));
        assert!(near(m.distance(V2::new(0.03, 0.02), f32::INFINITY), 0.02));
        // Along the line: met after 1 cm; backward never; from inside at once.
        assert!(near(m.ray(V2::zeros(), V2::x()).unwrap(), 0.01));
        assert_eq!(m.ray(V2::zeros(), -V2::x()), None);
        assert_eq!(m.ray(V2::new(0.03, 0.0), V2::x()), Some(0.0));
        // Across it from 2 cm above its middle: met after 2 cm.
        let down = m.ray(V2::new(0.03, 0.02), -V2::y()).unwrap();
        assert!(near(down, 0.02), "{down}");
        // Beside its end, and parallel to it 2 cm off its line (two parallel segments side
        // by side, as in the corpus): missed, though every edge's half-plane is crossed.
        assert_eq!(m.ray(V2::new(0.08, 0.02), -V2::y()), None);
        let beside = hull(&[[0.03, 0.12], [0.05, 0.12]]);
        let side = Difference::of(&a, &beside);
        assert_eq!(side.ray(V2::zeros(), V2::x()), None);
        assert!(near(
            side.distance(V2::zeros(), f32::INFINITY),
            0.01 * 5f32.sqrt()
        ));
        assert_eq!(Difference::empty().ray(V2::zeros(), V2::x()), None);
        assert_eq!(
            Difference::empty().distance(V2::zeros(), f32::INFINITY),
            f32::INFINITY
        );
    }

    #[test]
    fn from_a_point_on_a_flat_differences_line_only_a_ray_along_it_meets_it() {
        // The flat difference of the test above, x in [0.01, 0.05] on y = 0, from points of
        // its line beyond either end (no edge faces them, so `ray` answers from the segment
        // alone): along the line toward it, met at the near end; away, never; and no ray of
        // a fan of 32 across the line meets it.
        let a = hull(&[[0.0, 0.1], [0.02, 0.1]]);
        let b = hull(&[[0.03, 0.1], [0.05, 0.1]]);
        let m = Difference::of(&a, &b);
        for (x, toward, near_end) in [(-0.02, 1.0, 0.03), (0.08, -1.0, 0.03), (0.11, -1.0, 0.06)] {
            let (origin, along) = (V2::new(x, 0.0), V2::new(toward, 0.0));
            let got = m.ray(origin, along);
            assert!(
                got.is_some_and(|t| (t - near_end).abs() < 1e-7),
                "{x}: {got:?}"
            );
            assert_eq!(m.ray(origin, -along), None, "{x}");
            for r in fan(32) {
                if r.y != 0.0 {
                    assert_eq!(m.ray(origin, r), None, "{x}, {r:?}");
                }
            }
        }
    }

    #[test]
    fn a_distance_just_under_its_bound_is_exact_at_centimetres_and_metres() {
        // The bound skips an edge only when its line is clearly farther than the bound or the
        // nearest so far: a gap 4e-6 of itself under the bound is still the exact gap, to the
        // bit, for hulls centimetres across (edges under 1 m) and metres across in a 10 m bin.
        let mut next = xorshift(0x05ee_db0d);
        for scale in [1.0f32, 30.0] {
            for _ in 0..200 {
                let ca = [0.3 + 0.2 * (next() - 0.5), 0.3 + 0.2 * (next() - 0.5)];
                let cb = [0.3 + 0.2 * (next() - 0.5), 0.3 + 0.2 * (next() - 0.5)];
                let grow = |h: &Hull| {
                    let vs: heapless::Vec<[f32; 2], 64> = h
                        .vertices()
                        .iter()
                        .map(|v| [v[0] * scale, v[1] * scale])
                        .collect();
                    hull(&vs)
                };
                let a = grow(&random_hull(&mut next, ca));
                let b = grow(&random_hull(&mut next, cb));
                let m = Difference::of(&a, &b);
                let x = V2::new(0.2 * (next() - 0.5), 0.2 * (next() - 0.5)) * scale;
                let exact = m.distance(x, f32::INFINITY);
                if exact > 0.0 {
                    let got = m.distance(x, exact * (1.0 + 4.0e-6));
                    assert_eq!(got.to_bits(), exact.to_bits(), "{scale}: {got} {exact}");
                }
            }
        }
    }

    #[test]
    fn the_difference_of_two_squares_is_the_square_of_their_sizes() {
        let a = hull(&[[0.0, 0.0], [0.02, 0.0], [0.02, 0.02], [0.0, 0.02]]);
        let b = hull(&[[0.1, 0.0], [0.13, 0.0], [0.13, 0.03], [0.1, 0.03]]);
        let m = Difference::of(&a, &b);
        // b - a spans x in [0.08, 0.13] and y in [-0.02, 0.03]: four corners, parallel edges
        // taken together.
        let mut got: Vec<_> = m.vertices().iter().map(|v| [v.x, v.y]).collect();
        got.sort_by(|p, q| p.partial_cmp(q).unwrap());
        let want = [[0.08, -0.02], [0.08, 0.03], [0.13, -0.02], [0.13, 0.03]];
        assert_eq!(got.len(), 4, "{got:?}");
        for (g, w) in got.iter().zip(want) {
            assert!(
                (g[0] - w[0]).abs() < 1e-7 && (g[1] - w[1]).abs() < 1e-7,
                "{got:?}"
            );
        }
    }

    #[test]
    fn the_fan_equals_a_brute_force_sweep_on_random_pairs() {
        let mut next = xorshift(0x9e37_79b9);
        let rays = fan(16);
        let odd = fan(23);
        let mut hits = 0;
        for _ in 0..400 {
            let a = random_hull(&mut next, [0.2, 0.2]);
            let c = [0.2 + 0.16 * (next() - 0.5), 0.2 + 0.16 * (next() - 0.5)];
            let b = random_hull(&mut next, c);
            for rays in [&rays[..], &odd[..]] {
                let (forward, backward) = fan_times(&a, &b, rays);
                for (k, d) in rays.iter().enumerate() {
                    let (f, r) = (reference(&a, &b, *d), reference(&a, &b, -*d));
                    hits += usize::from(f.is_some_and(|t| t > 0.0));
                    assert!(
                        agrees(forward[k], f, 0.1),
                        "forward {k}: {} vs {f:?}",
                        forward[k]
                    );
                    assert!(
                        agrees(backward[k], r, 0.1),
                        "backward {k}: {} vs {r:?}",
                        backward[k]
                    );
                }
            }
        }
        // Most pairs are apart and met along some rays.
        assert!(hits > 2000, "{hits}");
    }

    #[test]
    fn a_fan_over_part_of_the_circle_answers_as_the_whole_fan() {
        let mut next = xorshift(7);
        let rays = fan(32);
        for _ in 0..200 {
            let a = random_hull(&mut next, [0.2, 0.2]);
            let c = [0.2 + 0.12 * (next() - 0.5), 0.2 + 0.12 * (next() - 0.5)];
            let b = random_hull(&mut next, c);
            let (whole, whole_back) = fan_times(&a, &b, &rays);
            for (from, to) in [(0, 5), (5, 17), (17, 32), (30, 32), (3, 4)] {
                let (part, part_back) = fan_times(&a, &b, &rays[from..to]);
                for k in from..to {
                    assert_eq!(part[k - from], whole[k], "{from}..{to} ray {k}");
                    assert_eq!(part_back[k - from], whole_back[k], "{from}..{to} ray {k}");
                }
            }
        }
    }

    #[test]
    fn overlapping_and_touching_hulls_meet_at_once_every_way() {
        let a = hull(&[[0.0, 0.0], [0.02, 0.0], [0.02, 0.02], [0.0, 0.02]]);
        let overlapping = hull(&[[0.01, 0.01], [0.04, 0.01], [0.04, 0.04], [0.01, 0.04]]);
        let touching = hull(&[[0.02, 0.0], [0.04, 0.0], [0.04, 0.02], [0.02, 0.02]]);
        let rays = fan(16);
        for b in [&overlapping, &touching] {
            let (forward, backward) = fan_times(&a, b, &rays);
            assert!(forward[..16]
                .iter()
                .chain(&backward[..16])
                .all(|t| *t == 0.0));
        }
        // Apart by 1 mm: met after 1 mm along +x, never along -x.
        let apart = hull(&[[0.021, 0.0], [0.04, 0.0], [0.04, 0.02], [0.021, 0.02]]);
        let (forward, backward) = fan_times(&a, &apart, &rays);
        assert!((forward[0] - 0.001).abs() < 1e-7, "{}", forward[0]);
        assert_eq!(backward[0], f32::INFINITY);
        assert_eq!(forward[8], f32::INFINITY);
    }

    /// The convex polygon of `points`, checking that `keep` names the same vertices.
    fn convex_of(points: &[[f32; 2]]) -> Vec<[f32; 2]> {
        let (mut out, mut keep) = (heapless::Vec::new(), [u8::MAX; HULL_CAPACITY]);
        convex(points, 1.0, &mut out, |k, i| keep[k] = i);
        let kept: Vec<_> = keep[..out.len()]
            .iter()
            .map(|&k| points[usize::from(k)])
            .collect();
        let out: Vec<_> = out.iter().map(|v| [v.x, v.y]).collect();
        assert_eq!(kept, out, "indices {keep:?}");
        out
    }

    #[test]
    fn convex_starts_at_the_lowest_leftmost_vertex_and_drops_clockwise_turns() {
        let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        // From any vertex, and with two vertices tied on the least y: from (0, 0).
        for k in 0..4 {
            let turned: Vec<_> = (0..4).map(|i| square[(i + k) % 4]).collect();
            assert_eq!(convex_of(&turned), square, "from vertex {k}");
        }
        // Negated: (-1, -1) is the lowest-leftmost of -square.
        let mut out = heapless::Vec::new();
        convex(&square, -1.0, &mut out, |_, _| {});
        assert_eq!(out[0], V2::new(-1.0, -1.0));
        // A dent (a clockwise turn at (0.5, 0.9)) is dropped; a collinear vertex is kept.
        let dented = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.5, 0.9], [0.0, 1.0]];
        assert_eq!(convex_of(&dented), square);
        let collinear = [[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert_eq!(convex_of(&collinear), collinear);
        // A last vertex turning clockwise into the first is dropped when the loop closes.
        let closing = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.1, 0.5]];
        assert_eq!(convex_of(&closing), square);
        // Repeats are dropped, the first vertex repeated last too; a single point stays.
        let repeated = [
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
            [0.0, 0.0],
        ];
        assert_eq!(convex_of(&repeated), square);
        assert_eq!(convex_of(&[[0.3, 0.2]]), [[0.3, 0.2]]);
        assert_eq!(convex_of(&[[0.3, 0.2], [0.3, 0.2]]), [[0.3, 0.2]]);
    }

    #[test]
    fn a_run_turning_through_more_than_pi_is_walked_edge_by_edge() {
        // Chain points seen from the origin from -0.57° through 90° to 180.57°: the origin
        // 1 cm inside the segment joining the ends, as when rounding puts it just inside
        // `M`'s boundary. Each ray is answered by the edge whose ends it lies between.
        let points = [V2::new(1.0, -0.01), V2::new(0.0, 1.0), V2::new(-1.0, -0.01)];
        let chain = Chain {
            point: |l: usize| points[l],
            edge: |l: usize| points[l] - points[l + 1],
            edges: 2,
        };
        let rays = fan(16);
        let mut times = [f32::INFINITY; 16];
        chain.walk(&rays, &mut times);
        let wide = |v: V2| [f64::from(v.x), f64::from(v.y)];
        for (k, r) in rays.iter().enumerate() {
            let want = (0..2)
                .filter_map(|l| {
                    ray_segment([0.0, 0.0], wide(*r), wide(points[l]), wide(points[l + 1]))
                })
                .reduce(f64::min);
            assert!(
                agrees(times[k], want, 1.0),
                "ray {k}: {} vs {want:?}",
                times[k]
            );
        }
        // Along +x and -x (beyond the ends' cone, within the chain's) the edges are met.
        assert!((times[0] - 1.0 / 1.01).abs() < 1e-6, "{}", times[0]);
        assert!((times[8] - 1.0 / 1.01).abs() < 1e-6, "{}", times[8]);
        assert_eq!(times[12], f32::INFINITY);
    }

    #[test]
    fn edges_are_ordered_by_their_angle_from_plus_x() {
        // Eight exact directions counter-clockwise from +x (0 to 7π/4): every pair in index
        // order, whatever their lengths; parallel ones equal.
        let dirs = [
            (1.0, 0.0),
            (1.0, 1.0),
            (0.0, 1.0),
            (-1.0, 1.0),
            (-1.0, 0.0),
            (-1.0, -1.0),
            (0.0, -1.0),
            (1.0, -1.0),
        ]
        .map(|(x, y)| V2::new(x, y));
        for (i, &e) in dirs.iter().enumerate() {
            for (j, &f) in dirs.iter().enumerate() {
                assert_eq!(turn_order(e, 3.0 * f), i.cmp(&j), "{e:?} {f:?}");
            }
        }
    }

    #[test]
    fn segments_sweep_exactly() {
        let rays = fan(16);
        // Two collinear segments on one line: the difference is flat on a line through the
        // origin, met only along that line, 1 cm ahead.
        let a = hull(&[[0.0, 0.1], [0.01, 0.1], [0.02, 0.1]]);
        let b = hull(&[[0.03, 0.1], [0.05, 0.1]]);
        assert_eq!((a.vertices().len(), b.vertices().len()), (2, 2));
        let (forward, backward) = fan_times(&a, &b, &rays);
        assert!((forward[0] - 0.01).abs() < 1e-7, "{}", forward[0]);
        assert!(forward[1..16].iter().all(|t| *t == f32::INFINITY));
        assert!(backward[..16].iter().all(|t| *t == f32::INFINITY));
        // Parallel segments 2 cm apart across the line: met moving up, after 2 cm; along
        // the diagonal, after 2√2 cm while they still overlap along x.
        let c = hull(&[[0.0, 0.12], [0.02, 0.12]]);
        let (forward, backward) = fan_times(&a, &c, &rays);
        assert!((forward[4] - 0.02).abs() < 1e-7, "{}", forward[4]);
        assert!((backward[12] - 0.02).abs() < 1e-7, "{}", backward[12]);
        assert!((forward[2] - 0.02 * core::f32::consts::SQRT_2).abs() < 1e-7);
        assert_eq!(forward[12], f32::INFINITY);
        // A segment crossing a square: overlapping, 0 every way.
        let square = hull(&[[0.0, 0.09], [0.02, 0.09], [0.02, 0.11], [0.0, 0.11]]);
        let (forward, _) = fan_times(&a, &square, &rays);
        assert!(forward[..16].iter().all(|t| *t == 0.0));
    }
}
