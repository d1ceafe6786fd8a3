//! The design-space sweeper (DESIGN.md §1 and §5, module `sweep`): candidate regions x
//! weightings x flight points, screened in batches on a backend, the best solved exactly.
//!
//! - [`candidates`]: the candidate regions (grid or Latin hypercube) and sharding.
//! - [`spec`]: the sweep spec.
//! - [`execute`]: the screen and the exact solves, and the Pareto rows.
//! - [`store`]: the journal of finished batches (`results.sqlite`), for resuming.
//! - [`merge`]: shards back into one sweep.

pub mod candidates;
pub mod execute;
pub mod merge;
pub mod spec;
pub mod store;

/// What can stop a sweep.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error(transparent)]
    Optimise(#[from] crate::optimise::OptimiseError),
    #[error(transparent)]
    Store(#[from] store::StoreError),
}
