//! Statistics of the study: per-policy means and standard errors, one-way repeated-measures ANOVA, robust regression with heap fixed effects.
