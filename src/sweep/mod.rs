//! The design-space sweeper (DESIGN.md §1 and §5, module `sweep`): candidate regions x
//! weightings x flight points, screened in batches on a backend, the best solved exactly.
//!
//! - [`candidates`]: the candidate regions (grid or Latin hypercube) and sharding.

pub mod candidates;
