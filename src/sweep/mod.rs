//! The design-space sweeper (DESIGN.md §1 and §5, module `sweep`): candidate regions x
//! weightings x flight points, screened in batches on a backend, the best solved exactly.
//!
//! - [`candidates`]: the candidate regions (grid or Latin hypercube) and sharding.
//! - [`spec`]: the sweep spec.
//! - [`execute`]: the stages, one file each (screen, exact, refine, report), and their driver.
//! - [`row`]: the record of a sweep, one row per region, weighting and flight point.
//! - [`store`]: the journal of finished batches (`results.sqlite`), for resuming.
//! - [`refine`]: the trust-region SQP on the geometry of the best layouts, on slopes that
//!   know their kinks.
//! - [`discretise`]: the Pareto layouts as K rigid movables, re-trimmed.
//! - [`merge`]: shards back into one sweep, streamed.

pub mod candidates;
pub mod discretise;
pub mod execute;
pub mod merge;
pub mod refine;
pub mod row;
pub mod spec;
pub mod store;

/// What can stop a sweep.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error(transparent)]
    Optimise(#[from] crate::optimise::OptimiseError),
    #[error(transparent)]
    Store(#[from] store::StoreError),
    /// Stopped on request ([`execute::Progress::stop_requested`]) between batches.
    #[error("interrupted; the finished batches are in the store: run again with --resume to go on")]
    Interrupted,
}
