//! The measurements behind `downwash bench STAGE`: each stage's problems built, timed on the
//! global rayon pool (or on pools of a given size) and summarised as medians. Speed is
//! measured here and in `cargo bench`, never asserted in tests.
//!
//! A layer above [`crate::sweep`] and below [`crate::cli`]: it calls any domain module and
//! returns the measured rows as values; the CLI formats and prints the tables.

pub mod aero;
pub mod backends;
pub mod basis;
pub mod flutter;
pub mod gust;
pub mod optimise;
pub mod trim;

use std::time::Instant;

/// The median of `samples` (the upper one of an even count).
pub(crate) fn median(mut samples: Vec<f64>) -> f64 {
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

/// Median wall time of `repeats` runs of `f` [s].
pub(crate) fn time_median<T>(repeats: usize, mut f: impl FnMut() -> T) -> f64 {
    let samples = (0..repeats)
        .map(|_| {
            let start = Instant::now();
            std::hint::black_box(f());
            start.elapsed().as_secs_f64()
        })
        .collect();
    median(samples)
}
