//! Charts of the study: means and standard errors per policy and metric (paper Fig. 2 and 3).
