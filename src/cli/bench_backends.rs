//! `downwash bench backends`: prints what [`crate::bench::backends`] measured (the backend's
//! bases, influence products, screening rates and quality at the reference aircraft's flight
//! point 8) as a table, or as one JSON object with `--json`.

use crate::backend;
use crate::backend::cpu::{CpuBackend, SimdLevel};
use crate::backend::screen::ITERATIONS;
use crate::backend::select::{BackendChoice, Selected};
use crate::bench::backends::{BackendsBench, measure, weightings};

/// The backend `--backend` picks; `gpu` without an adapter is an input error (exit code 2).
pub fn select(choice: BackendChoice, cpu: CpuBackend) -> anyhow::Result<Selected> {
    backend::select::select(choice, cpu).map_err(|error| {
        crate::model::InputError::flag(
            "--backend",
            "gpu",
            format!("{error}; use --backend cpu or auto"),
        )
        .into()
    })
}

/// `bench backends`: `regions` sample regions screened by the `choice` backend, rates the
/// medians of `repeats`; the table, or with `json` one JSON object.
pub fn run(
    regions: usize,
    choice: BackendChoice,
    json: bool,
    repeats: usize,
    out: &mut dyn std::io::Write,
) -> anyhow::Result<()> {
    let cpu = super::cpu_backend()?;
    let simd = cpu.simd;
    let pdhg = CpuBackend::pdhg(simd);
    let selected = select(choice, cpu)?;
    let backend = selected.backend.as_ref();
    let measured = measure(regions, &selected, &cpu, &pdhg, repeats)?;
    let BackendsBench {
        stages: stage,
        rates: rate,
        screened_by,
        sample,
        within,
        pdhg_within,
    } = measured;
    let all = rayon::current_num_threads();
    if json {
        let value = serde_json::json!({
            "backend": selected.ran_on(),
            "adapter": selected.adapter,
            "threads": all,
            "screened_by": screened_by,
            "regions": regions,
            "candidates_per_s": rate.selected,
            "cpu_candidates_per_s": rate.cpu_all,
            "cpu_candidates_per_s_one_thread": rate.cpu_one,
            "cpu_screen": cpu.screen.name(),
            "cpu_pdhg_candidates_per_s": rate.pdhg_all,
            "cpu_pdhg_candidates_per_s_one_thread": rate.pdhg_one,
            "cpu_pdhg_quality_within_1pct": pdhg_within,
            "influence_gflops": stage.influence_gflops,
            "faer_gemm_gflops": stage.gemm_gflops,
            "faer_gemm_threads": all,
            "quality_within_1pct": within,
            "pdhg_iterations": ITERATIONS,
            "simd": simd.name(),
            "simd_levels": SimdLevel::available().iter().map(|l| l.name()).collect::<Vec<_>>(),
        });
        writeln!(out, "{}", super::finite_json(&value, "bench backends")?)?;
        return Ok(());
    }
    writeln!(out, "{}", selected.note)?;
    writeln!(
        out,
        "bench backends: {}, reference aircraft, flight point 8, {regions} regions x {} weightings, at most {ITERATIONS} PDHG iterations",
        backend.name(),
        weightings().len()
    )?;
    writeln!(
        out,
        "  bases                          {:>10.3} ms ({:.0} regions/s)",
        1e3 * stage.basis_s,
        regions as f64 / stage.basis_s
    )?;
    writeln!(
        out,
        "  influence products             {:>10.3} ms ({:.1} GFLOP/s of the flops it performs; faer's GEMM alone on the same shapes, {all} threads {:.1} GFLOP/s)",
        1e3 * stage.influence_s,
        stage.influence_gflops,
        stage.gemm_gflops
    )?;
    writeln!(
        out,
        "  screening, cpu {:<7} 1 thread {:>10.0} candidates/s",
        cpu.screen.name(),
        rate.cpu_one
    )?;
    writeln!(
        out,
        "  screening, cpu {:<7} {all} threads{:>10.0} candidates/s (goal >= 10^4 on 2 cores)",
        cpu.screen.name(),
        rate.cpu_all
    )?;
    if pdhg != cpu {
        writeln!(
            out,
            "  screening, cpu pdhg    {all} threads{:>10.0} candidates/s (1 thread {:.0}; {simd}, the GPU kernel's twin; {:.1} % within 1 %)",
            rate.pdhg_all,
            rate.pdhg_one,
            100.0 * pdhg_within
        )?;
    }
    if selected.kind == "gpu" {
        writeln!(
            out,
            "  screening, {:<19} {:>10.0} candidates/s ({:.2e} x the CPU on {all} threads)",
            "gpu",
            rate.selected,
            rate.selected / rate.cpu_all
        )?;
    }
    writeln!(
        out,
        "  screened by                    gpu {} problems, cpu {}",
        screened_by.gpu, screened_by.cpu
    )?;
    writeln!(
        out,
        "  quality (sample of {sample} regions)   {:>9.1} % within 1 % of clarabel (goal >= 95 %)",
        100.0 * within
    )?;
    Ok(())
}
