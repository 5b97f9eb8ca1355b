//! Algorithm 1: bin dataset generation.
