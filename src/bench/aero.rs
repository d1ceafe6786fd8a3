//! `bench aero` and `bench dlm`: the steady influence matrix (assembly, LU, one pressure
//! solve) on the reference aircraft re-panelled to 920, 1840 and 4000 panels, half model with
//! images or explicit full model; and the doublet-lattice method's oscillatory matrix at
//! k = 0.5 with both kernels, then the gust tables' passes over every reduced frequency.

use super::median;
use crate::aero::dlm::{Approximation, Kernel, Oscillatory};
use crate::aero::{Influence, Lattice, Symmetry};
use crate::model::{Aircraft, InputError, reference_aircraft_with_panels};
use std::time::Instant;

/// One row of the `bench aero` table, times in seconds.
#[derive(Debug, Clone)]
pub struct AeroTiming {
    pub panels: usize,
    pub full: bool,
    pub unknowns: usize,
    pub assemble_s: f64,
    pub factor_s: f64,
    pub solve_s: f64,
}

/// Times assembly, factorisation and one solve for one lattice size and model.
pub fn time_aero(
    panels: usize,
    full: bool,
    mach: f64,
    repeats: usize,
) -> anyhow::Result<AeroTiming> {
    let aircraft = reference_aircraft_with_panels(panels).ok_or_else(|| {
        InputError::flag(
            "panels",
            panels,
            "benchmarks exist for 920, 1840 and 4000 panels",
        )
    })?;
    let lattice = Lattice::new(&aircraft, full)?;
    let w: Vec<f64> = lattice.panels.iter().map(|p| p.normal.z).collect();
    let (mut assemble, mut factor, mut solve) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..repeats.max(1) {
        let start = Instant::now();
        let influence = Influence::assemble(&lattice, mach, Symmetry::Symmetric)?;
        assemble.push(start.elapsed().as_secs_f64());
        let start = Instant::now();
        let vlm = influence.factor(crate::aero::faer_par())?;
        factor.push(start.elapsed().as_secs_f64());
        let start = Instant::now();
        let dcp = vlm.dcp(&w);
        solve.push(start.elapsed().as_secs_f64());
        std::hint::black_box(dcp);
    }
    Ok(AeroTiming {
        panels,
        full,
        unknowns: lattice.len(),
        assemble_s: median(assemble),
        factor_s: median(factor),
        solve_s: median(solve),
    })
}

/// The reduced frequency of `bench dlm`'s single-frequency rows.
pub const DLM_REDUCED_FREQUENCY: f64 = 0.5;

/// The two DLM kernels compared, with their names.
pub const DLM_KERNELS: [(Kernel, &str); 2] = [(Kernel::Scalar, "scalar"), (Kernel::Lanes, "lanes")];

/// One kernel's row of `bench dlm` at [`DLM_REDUCED_FREQUENCY`]: panels of the whole aircraft,
/// median seconds of the assembly and of the complex LU with one solve.
#[derive(Debug, Clone)]
pub struct DlmTiming {
    pub panels: usize,
    pub full: bool,
    pub kernel: &'static str,
    pub assemble_s: f64,
    pub solve_s: f64,
}

/// One kernel's time per reduced frequency over the gust tables' frequencies, assembled in
/// passes of 10 that share the frequency-independent part of the kernel (`gust::gaf`).
#[derive(Debug, Clone)]
pub struct DlmManyTiming {
    pub panels: usize,
    pub kernel: &'static str,
    pub per_k_s: f64,
    pub frequencies: usize,
}

fn assemble(
    lattice: &Lattice,
    mach: f64,
    frequencies: &[f64],
    kernel: Kernel,
) -> anyhow::Result<Vec<Oscillatory>> {
    Ok(Oscillatory::assemble_many_with(
        lattice,
        mach,
        frequencies,
        Symmetry::Symmetric,
        Approximation::Desmarais,
        kernel,
    )?)
}

/// Both kernels at [`DLM_REDUCED_FREQUENCY`] on `aircraft`'s half or full lattice, medians of
/// `repeats`.
pub fn time_dlm(
    aircraft: &Aircraft,
    full: bool,
    mach: f64,
    repeats: usize,
) -> anyhow::Result<Vec<DlmTiming>> {
    let frequency = 2.0 * DLM_REDUCED_FREQUENCY / aircraft.reference.chord;
    let lattice = Lattice::new(aircraft, full)?;
    let w: Vec<faer::c64> = lattice
        .panels
        .iter()
        .map(|p| faer::c64::new(p.normal.z, 0.0))
        .collect();
    // The two kernels alternate, so that a busy machine slows both alike.
    let mut times = vec![(Vec::new(), Vec::new()); DLM_KERNELS.len()];
    for _ in 0..repeats.max(1) {
        for ((kernel, _), (assembly, solve)) in DLM_KERNELS.iter().zip(&mut times) {
            let start = Instant::now();
            let a = assemble(&lattice, mach, &[frequency], *kernel)?.remove(0);
            assembly.push(start.elapsed().as_secs_f64());
            let start = Instant::now();
            std::hint::black_box(a.dcp(&w));
            solve.push(start.elapsed().as_secs_f64());
        }
    }
    Ok(DLM_KERNELS
        .iter()
        .zip(times)
        .map(|((_, name), (assembly, solve))| DlmTiming {
            panels: lattice.len() * if full { 1 } else { 2 },
            full,
            kernel: name,
            assemble_s: median(assembly),
            solve_s: median(solve),
        })
        .collect())
}

/// Both kernels over every positive default reduced frequency of the gust tables, on the half
/// lattice, medians of `repeats`.
pub fn time_dlm_many(
    aircraft: &Aircraft,
    mach: f64,
    repeats: usize,
) -> anyhow::Result<Vec<DlmManyTiming>> {
    let lattice = Lattice::new(aircraft, false)?;
    let frequencies: Vec<f64> = crate::gust::gaf::DEFAULT_REDUCED_FREQUENCIES
        .iter()
        .filter(|k| **k > 0.0)
        .map(|k| 2.0 * k / aircraft.reference.chord)
        .collect();
    let mut many = vec![Vec::new(); DLM_KERNELS.len()];
    for _ in 0..repeats.max(1) {
        for ((kernel, _), samples) in DLM_KERNELS.iter().zip(&mut many) {
            let start = Instant::now();
            for chunk in frequencies.chunks(10) {
                std::hint::black_box(assemble(&lattice, mach, chunk, *kernel)?);
            }
            samples.push(start.elapsed().as_secs_f64() / frequencies.len() as f64);
        }
    }
    Ok(DLM_KERNELS
        .iter()
        .zip(many)
        .map(|((_, name), samples)| DlmManyTiming {
            panels: 2 * lattice.len(),
            kernel: name,
            per_k_s: median(samples),
            frequencies: frequencies.len(),
        })
        .collect())
}
