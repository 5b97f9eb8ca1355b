//! The f64 reference the core's exact distances are checked against (examples `gap_error`
//! and `free_space_points`): separating axes for overlap, vertex-to-edge distances otherwise.

pub type D2 = [f64; 2];

pub fn sub(a: D2, b: D2) -> D2 {
    [a[0] - b[0], a[1] - b[1]]
}

/// Whether two convex polygons share a point: no separating axis among their edges'
/// normals and directions.
pub fn meet(a: &[D2], b: &[D2]) -> bool {
    let edges = |p: &[D2]| {
        (0..p.len())
            .map(|k| sub(p[(k + 1) % p.len()], p[k]))
            .collect::<Vec<_>>()
    };
    for e in edges(a).into_iter().chain(edges(b)) {
        for n in [[-e[1], e[0]], e] {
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
    }
    true
}

pub fn point_segment(p: D2, q: D2, r: D2) -> f64 {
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

/// f64: 0 when they meet, else the least vertex-to-edge distance either way.
pub fn reference_gap(a: &[D2], b: &[D2]) -> f64 {
    if meet(a, b) {
        return 0.0;
    }
    let mut best = f64::INFINITY;
    for (p, poly) in a.iter().map(|p| (p, b)).chain(b.iter().map(|p| (p, a))) {
        for k in 0..poly.len() {
            best = best.min(point_segment(*p, poly[k], poly[(k + 1) % poly.len()]));
        }
    }
    best
}
