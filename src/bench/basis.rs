//! `bench basis`: the sparse basis matrix `B` of 10^4 different regions on the reference
//! wing, built on all rayon threads (chunks of 256 regions, one reusable matrix each) and on
//! one.

use super::backends::sample_regions;
use super::time_median;
use crate::aero::Lattice;
use crate::model::reference_aircraft;
use crate::movables::{BasisMatrix, Region, SplineSurface, SurfacePanels, SurfaceSpec};
use rayon::prelude::*;

/// The regions of `bench basis`.
const REGIONS: usize = 10_000;

/// `bench basis`'s medians [s], with the problem's size.
#[derive(Debug, Clone)]
pub struct BasisTimings {
    pub regions: usize,
    /// Panels of the wing's half.
    pub panels: usize,
    /// Covered panels (rows of `B`) per region, on average.
    pub rows_per_region: f64,
    pub parallel_s: f64,
    pub serial_s: f64,
}

/// Times `bench basis`, medians of `repeats`.
pub fn time_basis(repeats: usize) -> anyhow::Result<BasisTimings> {
    let aircraft = reference_aircraft()?;
    let lattice = Lattice::half(&aircraft)?;
    let panels = SurfacePanels::new(&lattice, 0);
    let regions = sample_regions(REGIONS);
    let build_all = |parallel: bool| -> usize {
        let work = |(basis, region): (&mut BasisMatrix, &Region)| {
            let spline = SplineSurface::new(*region, SurfaceSpec::default(), panels.span_m)
                .expect("sampled regions are valid");
            basis.build_into(&spline, &panels);
            basis.rows.len()
        };
        if parallel {
            regions
                .par_chunks(256)
                .map(|chunk| {
                    let mut basis = BasisMatrix::default();
                    chunk.iter().map(|r| work((&mut basis, r))).sum::<usize>()
                })
                .sum()
        } else {
            let mut basis = BasisMatrix::default();
            regions.iter().map(|r| work((&mut basis, r))).sum()
        }
    };
    let rows = build_all(true);
    let parallel_s = time_median(repeats, || build_all(true));
    let serial_s = time_median(repeats, || build_all(false));
    Ok(BasisTimings {
        regions: regions.len(),
        panels: panels.strips.iter().map(|s| s.panels.len()).sum::<usize>(),
        rows_per_region: rows as f64 / regions.len() as f64,
        parallel_s,
        serial_s,
    })
}
