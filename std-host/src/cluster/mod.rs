//! Euclidean cluster extraction with PCL's semantics (`pcl::EuclideanClusterExtraction`):
//! clusters are the connected components of the graph joining points at most `tolerance`
//! apart; components smaller than `min_size` or larger than `max_size` are dropped (not
//! split); the rest come largest first.
//!
//! Three ways to find the same components:
//! - [`kdtree_clusters`]: radius queries on a kd-tree (kiddo), as PCL does; any cloud.
//! - [`grid_clusters`] (`grid.rs`): a union-find over cells of a tolerance-sized grid; any
//!   cloud whose extent the grid can hold.
//! - [`organised_clusters`]: for an organised scan, every point within `tolerance` of a
//!   pixel's point lies inside an image window whose half-size follows from the pinhole
//!   model (see [`window_half_size`]), so candidates are read off the raster with no tree.
//!   The window is widened by the measured reprojection error of the scan, so it never
//!   misses a neighbour, and the two functions return identical clusters (tested).

use kiddo::{ImmutableKdTree, SquaredEuclidean};

mod grid;
mod organised;

pub use grid::grid_clusters;
pub use organised::{
    organised_clusters, window_half_size, MAX_OUTLIER_FRACTION, MAX_REPROJECTION_ERROR,
};

/// Clusters as sorted point indices (into the `BinPoints` given), largest first; ties by
/// smallest member index, so the order is a pure function of the input.
pub type ClusterList = Vec<Vec<u32>>;

pub(crate) fn dist2(a: &[f32; 3], b: &[f32; 3]) -> f32 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
}

/// Keeps components within the size limits, each sorted, largest first.
pub(crate) fn finish(mut clusters: ClusterList, min_size: usize, max_size: usize) -> ClusterList {
    clusters.retain(|c| c.len() >= min_size && c.len() <= max_size);
    for c in &mut clusters {
        c.sort_unstable();
    }
    clusters.sort_by(|a, b| b.len().cmp(&a.len()).then(a[0].cmp(&b[0])));
    clusters
}

/// PCL's breadth-first extraction over kiddo radius queries. `O(n log n)` build plus one
/// radius query per point.
#[allow(clippy::cast_possible_truncation)]
pub fn kdtree_clusters(
    points: &[[f32; 3]],
    tolerance: f32,
    min_size: usize,
    max_size: usize,
) -> ClusterList {
    if points.is_empty() {
        return Vec::new();
    }
    let Ok(tree) = ImmutableKdTree::<f32, 3>::new_from_slice(points) else {
        return Vec::new();
    };
    let r2 = tolerance * tolerance;
    let mut processed = vec![false; points.len()];
    let mut clusters = Vec::new();
    let mut queue: Vec<u32> = Vec::new();
    for seed in 0..points.len() {
        if processed[seed] {
            continue;
        }
        processed[seed] = true;
        queue.clear();
        queue.push(seed as u32);
        let mut head = 0;
        while head < queue.len() {
            let p = points[queue[head] as usize];
            head += 1;
            let found = tree
                .query(&p)
                .within::<SquaredEuclidean<f32>>(r2)
                .unsorted()
                .execute();
            for n in found {
                let j = n.item as usize;
                if let Some(done) = processed.get_mut(j) {
                    if !*done {
                        *done = true;
                        queue.push(n.item);
                    }
                }
            }
        }
        clusters.push(queue.clone());
    }
    finish(clusters, min_size, max_size)
}

/// Disjoint sets with path halving and union by size. Hand-written: twenty lines, and the
/// crates that offer it (petgraph, disjoint-sets) would add a dependency for this alone.
pub(crate) struct Dsu {
    parent: Vec<u32>,
    size: Vec<u32>,
}

impl Dsu {
    #[allow(clippy::cast_possible_truncation)]
    pub(crate) fn new(n: usize) -> Self {
        Self {
            parent: (0..n as u32).collect(),
            size: vec![1; n],
        }
    }
    pub(crate) fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let g = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = g;
            x = g;
        }
        x
    }
    /// Joins two roots; returns the root of the union.
    pub(crate) fn link(&mut self, mut a: u32, mut b: u32) -> u32 {
        if a == b {
            return a;
        }
        if self.size[a as usize] < self.size[b as usize] {
            core::mem::swap(&mut a, &mut b);
        }
        self.parent[b as usize] = a;
        self.size[a as usize] += self.size[b as usize];
        a
    }
}
