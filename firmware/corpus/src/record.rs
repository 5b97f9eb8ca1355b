//! Record lines: every bit of every result, as ASCII, identical on firmware and host.
//!
//! ```text
//! scene <i> <kind> new <error>                                    (bin or pusher refused)
//! scene <i> <kind> clusters <accepted>/<stored> fp <fnv64> [rej <j>:<error> ...]
//! plan <i> <policy> ok <target> <sx> <sy> <sz> <ex> <ey> <ez> <score> <travel> <cand> <chk>
//! plan <i> <policy> err <error>
//! ```
//!
//! Floats are their IEEE-754 bits as 8 hex digits; `fp` is FNV-1a 64 over the bits of every
//! footprint (centroid, heights, radius, point count, hull vertices). Lines are built in a
//! fixed buffer with saturating writes, without `core::fmt`, whose formatting machinery keeps
//! panic branches that the panic-never firmware build cannot link.

use budge::{PlanError, Planner, Policy, PushAction, Scene, SceneError};

use crate::{SceneRecord, K, MAX_POINTS, P};

/// Capacity of one record line (bytes); longer lines are cut, never overflow.
pub const LINE_CAPACITY: usize = 640;

/// One record line in a fixed buffer.
#[derive(Clone, Debug)]
pub struct Line {
    buf: [u8; LINE_CAPACITY],
    len: usize,
}

impl Default for Line {
    fn default() -> Self {
        Self::new()
    }
}

impl Line {
    /// An empty line.
    pub const fn new() -> Self {
        Self {
            buf: [0; LINE_CAPACITY],
            len: 0,
        }
    }

    /// The bytes written so far.
    pub fn as_bytes(&self) -> &[u8] {
        self.buf.get(..self.len).unwrap_or(&[])
    }

    /// Empties the line.
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Appends bytes, dropping what does not fit.
    pub fn bytes(&mut self, s: &[u8]) -> &mut Self {
        for &b in s {
            if let Some(slot) = self.buf.get_mut(self.len) {
                *slot = b;
                self.len += 1;
            }
        }
        self
    }

    /// Appends a string.
    pub fn str(&mut self, s: &str) -> &mut Self {
        self.bytes(s.as_bytes())
    }

    /// Appends `v` in decimal.
    pub fn dec(&mut self, mut v: u64) -> &mut Self {
        let mut digits = [0u8; 20];
        let mut n = 0;
        loop {
            if let Some(d) = digits.get_mut(n) {
                *d = b'0' + (v % 10) as u8;
            }
            n += 1;
            v /= 10;
            if v == 0 || n >= digits.len() {
                break;
            }
        }
        for k in (0..n).rev() {
            if let Some(&d) = digits.get(k) {
                self.bytes(&[d]);
            }
        }
        self
    }

    /// Appends `values` in decimal, separated by commas (an error's fields).
    pub fn decs(&mut self, values: &[u64]) -> &mut Self {
        for (k, &v) in values.iter().enumerate() {
            if k > 0 {
                self.str(",");
            }
            self.dec(v);
        }
        self
    }

    /// Appends `v` as `digits` lower-case hex digits (the low `4 * digits` bits).
    pub fn hex(&mut self, v: u64, digits: u32) -> &mut Self {
        const HEX: &[u8; 16] = b"0123456789abcdef";
        for k in (0..digits.min(16)).rev() {
            let nibble = (v >> (4 * k)) & 0xf;
            self.bytes(&[HEX[nibble as usize]]);
        }
        self
    }

    /// Appends the bits of `v` as 8 hex digits.
    pub fn f32(&mut self, v: f32) -> &mut Self {
        self.hex(u64::from(v.to_bits()), 8)
    }
}

/// Stable name of a scene error, with its fields.
pub fn scene_error(line: &mut Line, e: &SceneError) {
    match *e {
        SceneError::DegenerateBin => line.str("degenerate_bin"),
        SceneError::BinTooFarFromOrigin => line.str("bin_too_far_from_origin"),
        SceneError::DegeneratePusher => line.str("degenerate_pusher"),
        SceneError::PusherDoesNotFit => line.str("pusher_does_not_fit"),
        SceneError::TooManyClusters { capacity } => {
            line.str("too_many_clusters:").dec(capacity as u64)
        }
        SceneError::TooManyPoints {
            cluster,
            given,
            capacity,
        } => line
            .str("too_many_points:")
            .decs(&[cluster as u64, given as u64, capacity as u64]),
        SceneError::EmptyCluster { cluster } => line.str("empty_cluster:").dec(cluster as u64),
        SceneError::SinglePointCluster { cluster } => {
            line.str("single_point_cluster:").dec(cluster as u64)
        }
        SceneError::NonFiniteCoordinate { cluster, point } => line
            .str("non_finite:")
            .decs(&[cluster as u64, point as u64]),
        SceneError::ClusterOutsideBin { cluster, point } => line
            .str("outside_bin:")
            .decs(&[cluster as u64, point as u64]),
        SceneError::DegenerateCluster { cluster } => {
            line.str("degenerate_cluster:").dec(cluster as u64)
        }
        // A variant added to the core later: still compared, by name only.
        _ => line.str("other_scene_error"),
    };
}

/// Stable name of a plan error, with its fields.
pub fn plan_error(line: &mut Line, e: &PlanError) {
    match *e {
        PlanError::NoClusters => line.str("no_clusters"),
        PlanError::TooFewClusters { needed, given } => line
            .str("too_few_clusters:")
            .decs(&[needed as u64, given as u64]),
        PlanError::NoAdmissiblePush { candidates } => {
            line.str("no_admissible_push:").dec(u64::from(candidates))
        }
        _ => line.str("other_plan_error"),
    };
}

/// Every bit of a planned push.
pub fn push_action(line: &mut Line, a: &PushAction) {
    line.str("ok ").dec(a.target as u64);
    for v in a.start.iter().chain(&a.end) {
        line.str(" ").f32(*v);
    }
    line.str(" ").f32(a.score);
    line.str(" ").f32(a.travel_to_contact);
    line.str(" ").dec(u64::from(a.candidates));
    line.str(" ").dec(u64::from(a.checked));
    // The action names its policy; a mismatch with the requested one shows in the line.
    line.str(" ").str(a.policy.name());
}

/// FNV-1a 64, hand-written: five lines, no dependency, and no panic branch.
#[derive(Clone, Copy, Debug)]
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }

    fn u32(&mut self, v: u32) {
        for b in v.to_le_bytes() {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

/// FNV-1a 64 over the bits of every footprint of `scene`.
pub fn footprint_digest(scene: &Scene<K, P>) -> u64 {
    let mut h = Fnv::new();
    for f in scene.footprints() {
        for v in f.centroid {
            h.u32(v.to_bits());
        }
        h.u32(f.bottom_height.to_bits());
        h.u32(f.top_height.to_bits());
        h.u32(f.radius.to_bits());
        h.u32(f.point_count);
        let vertices = f.hull.vertices();
        h.u32(vertices.len() as u32);
        for v in vertices {
            h.u32(v[0].to_bits());
            h.u32(v[1].to_bits());
        }
    }
    h.0
}

/// What a record line measured: the firmware counts instructions per event.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Event {
    /// `Scene::new` and every `add_cluster` of one scene.
    Build,
    /// One `Planner::plan` call.
    Plan(Policy),
}

/// Receives the record lines of [`run_scene`]; `begin`/`end` bracket the measured call.
pub trait Observer {
    /// Called right before the measured call.
    fn begin(&mut self);
    /// Called right after it.
    fn end(&mut self, event: Event);
    /// The record line of the event that just ended (no newline).
    fn line(&mut self, line: &[u8]);
}

/// Builds scene `index` from `record` into a `Scene<K, P>`, plans every policy with `seed`,
/// and hands each record line to `obs`. `buf` receives each cluster's decoded points.
/// Work: one pass over the stored points plus five plans (see `Planner::plan`).
pub fn run_scene<O: Observer>(
    index: u32,
    record: &SceneRecord<'_>,
    planner: &Planner,
    buf: &mut [[f32; 3]; MAX_POINTS],
    obs: &mut O,
) {
    let mut line = Line::new();
    line.str("scene ")
        .dec(u64::from(index))
        .str(" ")
        .str(record.kind.name());
    obs.begin();
    let scene = Scene::<K, P>::new(record.bin, record.pusher);
    let mut scene = match scene {
        Ok(scene) => scene,
        Err(e) => {
            obs.end(Event::Build);
            line.str(" new ");
            scene_error(&mut line, &e);
            obs.line(line.as_bytes());
            return;
        }
    };
    // Rejected clusters are written after the measured build, so the count covers only the
    // core (and the decoding of the stored points).
    let mut rejected: [Option<SceneError>; crate::MAX_CLUSTERS] = [None; crate::MAX_CLUSTERS];
    for (slot, cluster) in rejected.iter_mut().zip(record.clusters()) {
        let points = cluster.decode(buf);
        if let Err(e) = scene.add_cluster(points) {
            *slot = Some(e);
        }
    }
    obs.end(Event::Build);
    line.str(" clusters ")
        .dec(scene.len() as u64)
        .str("/")
        .dec(u64::from(record.cluster_count()))
        .str(" fp ")
        .hex(footprint_digest(&scene), 16);
    for (j, e) in rejected.iter().enumerate() {
        if let Some(e) = e {
            line.str(" rej ").dec(j as u64).str(":");
            scene_error(&mut line, e);
        }
    }
    obs.line(line.as_bytes());

    for policy in Policy::ALL {
        line.clear();
        line.str("plan ")
            .dec(u64::from(index))
            .str(" ")
            .str(policy.name())
            .str(" ");
        obs.begin();
        let result = planner.plan(&scene, policy, record.seed);
        obs.end(Event::Plan(policy));
        match &result {
            Ok(action) => push_action(&mut line, action),
            Err(e) => {
                line.str("err ");
                plan_error(&mut line, e);
            }
        }
        obs.line(line.as_bytes());
    }
}
