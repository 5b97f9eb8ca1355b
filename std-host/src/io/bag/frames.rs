//! Frames: the transform from a cloud's frame to the bin's, chained child to parent through
//! `/tf_static` and (nearest the cloud's log time) `/tf`.

use alloc::collections::BTreeMap;
use core::cell::Cell;

use super::{Bag, BagError, TF_MESSAGE};
use crate::cloud::CameraToBin;
use crate::io::ros::{decode_tf_message, Transform};

impl Bag {
    /// Visits each transform of a `tf2_msgs/msg/TFMessage` topic with its message's log
    /// time, in file order; a topic the bag lacks has none.
    fn read_transforms(
        &self,
        topic: &str,
        mut visit: impl FnMut(u64, Transform),
    ) -> Result<(), BagError> {
        if self.schema_of(topic)?.is_none() {
            return Ok(());
        }
        self.check_topic(topic, TF_MESSAGE)?;
        let index = Cell::new(0usize);
        self.for_each_message(
            |f, m| {
                if m.channel.topic == topic {
                    let data = self.data(f, m, topic, index.get())?;
                    let tfs =
                        decode_tf_message(&data).map_err(self.message_error(topic, index.get()))?;
                    for t in tfs {
                        visit(m.log_time, t);
                    }
                    index.set(index.get() + 1);
                }
                Ok(true)
            },
            || format!("topic `{topic}` after message {}", index.get()),
        )
    }

    /// The transform from `frame` to `bin_frame` from the bag's `/tf_static`, chaining
    /// child-to-parent transforms (each `TransformStamped` is the child's pose in its parent).
    pub fn static_transform(&self, frame: &str, bin_frame: &str) -> Result<CameraToBin, BagError> {
        let mut parents: BTreeMap<String, Transform> = BTreeMap::new();
        self.read_transforms("/tf_static", |_, t| {
            parents.insert(t.child.clone(), t);
        })?;
        self.chain(&parents, frame, bin_frame, "/tf_static")
    }

    /// The transform from `frame` to `bin_frame` at log time `at` (ns): `/tf_static`'s
    /// transforms, and for each frame `/tf` gives but `/tf_static` does not, the one of the
    /// `/tf` message logged nearest `at` (of two as near, the earlier), chained as in
    /// [`Self::static_transform`]. A moving camera or bin is read at the cloud's time.
    pub fn transform(
        &self,
        frame: &str,
        bin_frame: &str,
        at: u64,
    ) -> Result<CameraToBin, BagError> {
        let mut parents: BTreeMap<String, Transform> = BTreeMap::new();
        self.read_transforms("/tf_static", |_, t| {
            parents.insert(t.child.clone(), t);
        })?;
        let mut moving: BTreeMap<String, (u64, Transform)> = BTreeMap::new();
        self.read_transforms("/tf", |logged, t| {
            let d = logged.abs_diff(at);
            if moving.get(&t.child).is_none_or(|(best, _)| d < *best) {
                moving.insert(t.child.clone(), (d, t));
            }
        })?;
        for (child, (_, t)) in moving {
            parents.entry(child).or_insert(t);
        }
        self.chain(&parents, frame, bin_frame, "/tf_static and /tf")
    }

    /// Chains child-to-parent transforms from `frame` up to `bin_frame`.
    fn chain(
        &self,
        parents: &BTreeMap<String, Transform>,
        frame: &str,
        bin_frame: &str,
        topics: &str,
    ) -> Result<CameraToBin, BagError> {
        let mut m = CameraToBin::IDENTITY.matrix;
        let mut at = frame.to_owned();
        let mut chain = vec![at.clone()];
        // A frame tree is shallow; the bound stops a cycle.
        for _ in 0..64 {
            if at == bin_frame {
                return Ok(CameraToBin { matrix: m });
            }
            let Some(t) = parents.get(&at) else { break };
            m = compose(&transform_matrix(t), &m);
            at.clone_from(&t.parent);
            chain.push(at.clone());
        }
        Err(BagError::Transform {
            path: self.path.clone(),
            message: format!(
                "no chain of transforms in {topics} from the cloud's frame `{frame}` to --bin-frame `{bin_frame}` (followed {}; {} frames with a parent in the bag)",
                chain.join(" -> "),
                parents.len()
            ),
        })
    }
}

/// The 4 x 4 matrix of a transform (its quaternion normalised; the identity rotation for a
/// zero one).
fn transform_matrix(t: &Transform) -> [[f64; 4]; 4] {
    let [x, y, z, w] = t.rotation_xyzw;
    let n = (x * x + y * y + z * z + w * w).sqrt();
    let (x, y, z, w) = if n > 0.0 {
        (x / n, y / n, z / n, w / n)
    } else {
        (0.0, 0.0, 0.0, 1.0)
    };
    let tr = t.translation;
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
            tr[0],
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
            tr[1],
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
            tr[2],
        ],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// The matrix product `a b`.
fn compose(a: &[[f64; 4]; 4], b: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut out = [[0.0; 4]; 4];
    for r in 0..4 {
        for c in 0..4 {
            out[r][c] = (0..4).map(|k| a[r][k] * b[k][c]).sum();
        }
    }
    out
}
