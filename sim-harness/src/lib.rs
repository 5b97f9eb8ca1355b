//! budge simulation harness.
