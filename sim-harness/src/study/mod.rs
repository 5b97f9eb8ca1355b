//! The paper's simulation study (§VI): Algorithm 1 builds a dataset of heaps on which no good
//! grasp is left, every push policy is rolled out on each from the identical state, the §IV
//! metrics are measured, non-improvable heaps are rejected, and the policies are compared
//! (means and standard errors, repeated-measures ANOVA, robust regression with heap fixed
//! effects, Fig. 2 and Fig. 3 style charts).

pub mod dataset;
pub mod figures;
pub mod rollout;
pub mod stats;
