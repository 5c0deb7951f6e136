//! Property tests (proptest): invariants that hold for random valid scenarios.
