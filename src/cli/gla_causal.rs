//! The causal controller's files of `downwash gla`: written by [`crate::report::gla_causal`]
//! (`causal.csv`, the taps, the realised controller's response and its figure).

pub use crate::report::gla_causal::{CausalRow, RESPONSE_TOP_HZ, summary_row, write_causal};
