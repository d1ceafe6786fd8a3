//! One suite for every backend: each test runs on the CPU backend (and on the GPU backend when
//! it exists and an adapter is there), against references outside the backend: the coverage of
//! each panel computed geometrically (partition of unity), the f64 basis of the movables layer,
//! and the direct flexible solve of each region's basis columns (`AffineModel::new`).

mod common;

use common::region_coverage;
use downwash::backend::cpu::{CpuBackend, SimdLevel};
use downwash::backend::{Backend, DenseF32, Device};
use downwash::movables::{BasisMatrix, Region, SplineSurface, SurfacePanels, SurfaceSpec};
use downwash::optimise::AffineModel;
use downwash::optimise::operator::SurfaceOperator;
use downwash::trim::TrimSetup;

/// The CPU backend with its simplex screen, the CPU's PDHG twin at every SIMD level this CPU
/// has, scalar included (the levels it lacks are named by
/// `every_simd_level_screens_as_the_scalar_level`), and the GPU backend when there is an
/// adapter (see `common::gpu_backend`).
fn backends(test: &str) -> Vec<Box<dyn Backend>> {
    let mut all: Vec<Box<dyn Backend>> = vec![Box::new(CpuBackend::default())];
    all.extend(
        SimdLevel::available()
            .into_iter()
            .map(|level| Box::new(CpuBackend::pdhg(level)) as Box<dyn Backend>),
    );
    if let Some(gpu) = common::gpu_backend(test) {
        all.push(Box::new(gpu));
    }
    all
}

/// Regions spread over the design space (golden-ratio sequences), edges cutting panels.
fn regions(n: usize) -> Vec<Region> {
    (0..n)
        .map(|k| {
            let frac = |a: f64| (k as f64 * a + 0.31).fract();
            let y1 = 0.6 * frac(0.618_033_988_75);
            Region {
                y1,
                y2: (y1 + 0.2 + 0.8 * frac(0.754_877_666_25)).min(1.0),
                c_mov: 0.1 + 0.25 * frac(0.569_840_290_99),
                dy_cp: 1.5 + 3.0 * frac(0.438_579_837_11),
            }
        })
        .collect()
}

#[test]
fn bases_match_the_movables_basis_and_sum_to_the_coverage() {
    let aircraft = downwash::model::reference_aircraft().unwrap();
    let lattice = downwash::aero::Lattice::half(&aircraft).unwrap();
    let panels = SurfacePanels::new(&lattice, 0);
    // The paper's degree 2, and degrees 3 and 5 (beyond the kernel's former limit of 3), on
    // the regions that have enough control points for them.
    let higher = SurfaceSpec {
        degree_u: 3,
        degree_v: 5,
        n_ctrl_u: 4,
    };
    for (spec, backend) in [SurfaceSpec::default(), higher]
        .into_iter()
        .flat_map(|spec| {
            backends("bases_match_the_movables_basis_and_sum_to_the_coverage")
                .into_iter()
                .map(move |backend| (spec, backend))
        })
    {
        let regions: Vec<Region> = regions(64)
            .into_iter()
            .filter(|r| SplineSurface::new(*r, spec, panels.span_m).is_ok())
            .collect();
        assert!(
            regions.len() >= 32,
            "{} regions for {spec:?}",
            regions.len()
        );
        let bases = backend.bases(&panels, &regions, spec).unwrap();
        assert_eq!(bases.len(), regions.len());
        for (region, basis) in regions.iter().zip(&bases) {
            let spline = SplineSurface::new(*region, spec, panels.span_m).unwrap();
            let reference = BasisMatrix::build(&spline, &panels).unwrap();
            assert_eq!(basis.n_ctrl, reference.n_ctrl);
            assert_eq!(
                basis.n_rows(),
                reference.rows.len(),
                "{} rows",
                backend.name()
            );
            for (r, row) in reference.rows.iter().enumerate() {
                let range = basis.row_start[r] as usize..basis.row_start[r + 1] as usize;
                let most = (spec.degree_u + 1) * (spec.degree_v + 1);
                assert!(
                    range.len() <= most,
                    "at most {most} control points act on a panel"
                );
                let sum: f64 = basis.values[range].iter().map(|v| f64::from(*v)).sum();
                let coverage = region_coverage(
                    &lattice.panels[row.panel],
                    region.y1,
                    region.y2,
                    region.c_mov,
                );
                let sum_tolerance = if backend.name().starts_with("cpu") {
                    1e-6
                } else {
                    1e-5
                };
                assert!(
                    (sum - coverage).abs() <= sum_tolerance,
                    "{}: row sum {sum} vs geometric coverage {coverage}",
                    backend.name()
                );
            }
            // f64 values rounded to f32 on the CPU; f32 arithmetic on the GPU.
            let tolerance = if backend.name().starts_with("cpu") {
                1e-7
            } else {
                1e-5
            };
            for (r, reference_row) in reference.dense_rows().iter().enumerate() {
                let mut row = vec![0.0_f64; basis.n_ctrl];
                for e in basis.row_start[r] as usize..basis.row_start[r + 1] as usize {
                    row[basis.columns[e] as usize] += f64::from(basis.values[e]);
                }
                for (v, reference) in row.iter().zip(reference_row) {
                    assert!(
                        (v - reference).abs() <= tolerance * (1.0 + reference.abs()),
                        "{}: {region} row {r}: {v} vs {reference}",
                        backend.name()
                    );
                }
            }
        }
    }
}

#[test]
fn influence_products_equal_the_direct_solve_of_each_basis() {
    let aircraft = downwash::model::reference_aircraft().unwrap();
    let setup = TrimSetup::new(&aircraft, "reference", false, false).unwrap();
    let point = setup.flight_point(7).unwrap();
    let operator = SurfaceOperator::new(&setup, &point, 0);
    let h = DenseF32::from_f64(&operator.symmetric);
    let panels = SurfacePanels::new(setup.lattice(), 0);
    let regions = regions(6);
    let head = 3 + 3 * operator.n_stations;
    for backend in backends("influence_products_equal_the_direct_solve_of_each_basis") {
        let bases = backend
            .bases(&panels, &regions, SurfaceSpec::default())
            .unwrap();
        let products = backend.influence(&h, &bases).unwrap();
        let anti = backend
            .influence(&DenseF32::from_f64(&operator.antisymmetric), &bases)
            .unwrap();
        for ((region, g), a) in regions.iter().zip(&products).zip(&anti) {
            let spline =
                SplineSurface::new(*region, SurfaceSpec::default(), panels.span_m).unwrap();
            let direct = AffineModel::new(&setup, &point, spline.clone(), panels.clone()).unwrap();
            // The model a sweep builds from the backend's products: every row (strip hinge
            // moments included) of both parts against the direct solve.
            let swept = AffineModel::from_influence(
                &setup,
                &point,
                &operator,
                spline,
                panels.clone(),
                [g, a],
            )
            .unwrap();
            for (built, exact) in [
                (&swept.symmetric, &direct.symmetric),
                (&swept.antisymmetric, &direct.antisymmetric),
            ] {
                let first = exact.ncols() - g.columns;
                for r in 0..exact.nrows() {
                    let magnitude = (first..exact.ncols())
                        .fold(0.0_f64, |m, c| m.max(exact[(r, c)].abs()))
                        .max(1e-300);
                    for c in 0..exact.ncols() {
                        let error = (built[(r, c)] - exact[(r, c)]).abs()
                            / magnitude.max(exact[(r, c)].abs());
                        assert!(
                            error <= 1e-5,
                            "{}: {region} model row {r} column {c}: {} vs {} ({error:.1e})",
                            backend.name(),
                            built[(r, c)],
                            exact[(r, c)]
                        );
                    }
                }
            }
            for r in 0..head {
                let magnitude = (0..g.columns)
                    .fold(0.0_f64, |m, c| m.max(direct.symmetric[(r, 2 + c)].abs()))
                    .max(1e-300);
                for c in 0..g.columns {
                    let reference = direct.symmetric[(r, 2 + c)];
                    let error = (f64::from(g.get(r, c)) - reference).abs() / magnitude;
                    assert!(
                        error <= 1e-5,
                        "{}: {region} row {r} control point {c}: {} vs {reference} ({error:.1e})",
                        backend.name(),
                        g.get(r, c)
                    );
                }
            }
        }
    }
}

/// The achieved objective and worst relative violation of a screened net, evaluated on the f64
/// affine model (trim re-solved), not on the f32 screening problem.
fn achieved(
    model: &AffineModel,
    data: &downwash::optimise::problem::MlaData,
    net: &[f64],
    w: [f64; 2],
) -> (f64, f64) {
    let n_z = data.load_factor;
    let (alpha, eta) = downwash::optimise::problem::trim_symmetric(model, n_z, net).unwrap();
    let out = model.evaluate_symmetric(n_z, alpha, eta, net);
    let hinge: f64 = (0..model.strips.len())
        .map(|j| out[model.strip_row(j)].abs())
        .sum();
    let objective = w[0] * (data.hinge_roll_nm + hinge) / data.hinge_max_nm
        + w[1] * out[model.rbm_row()].abs() / data.rbm_clean_nm;
    let mut violation = 0.0_f64;
    let mut check = |v: f64, lo: f64, hi: f64| {
        let scale = lo.abs().max(hi.abs()).max(1.0);
        violation = violation.max((lo - v).max(v - hi).max(0.0) / scale);
    };
    check(alpha, -data.limits.alpha_rad, data.limits.alpha_rad);
    check(eta, -data.limits.elevator_rad, data.limits.elevator_rad);
    use downwash::optimise::affine::Component;
    for (k, s) in data.envelope.iter().enumerate() {
        for (c, b) in [
            (Component::Fz, &s.fz),
            (Component::Mx, &s.mx),
            (Component::My, &s.my),
        ] {
            check(out[model.station_row(k, c)], b[0].value, b[1].value);
        }
    }
    (objective, violation)
}

/// The reference aircraft at 12.8 kPa: set-up, the envelope of all flight points, Table 4's
/// limits, and 20 regions' affine models with budgets `[-0.4, 0.55]`, `|RBM_clean|` and
/// `M_beta,max` (no roll part).
struct ScreenCases {
    envelope: Vec<downwash::trim::EnvelopeStation>,
    limits: downwash::optimise::problem::Limits,
    cases: Vec<ScreenCase>,
}

/// A region's model, with what the screening tests compare against.
type ScreenCase = (AffineModel, Vec<[f64; 2]>, f64, f64);

fn screen_cases() -> ScreenCases {
    use downwash::optimise::problem::{self, Limits};
    let aircraft = downwash::model::reference_aircraft().unwrap();
    let setup = TrimSetup::new(&aircraft, "reference", false, false).unwrap();
    let points: Vec<_> = (0..9).map(|i| setup.flight_point(i).unwrap()).collect();
    let envelope = downwash::trim::limit_loads_at(&setup, &points).unwrap();
    let point = &points[7];
    let operator = SurfaceOperator::new(&setup, point, 0);
    let panels = SurfacePanels::new(setup.lattice(), 0);
    let limits = Limits {
        alpha_rad: 10f64.to_radians(),
        elevator_rad: 15f64.to_radians(),
        movable: aircraft.movable_limits.unwrap(),
    };
    let mut cases = Vec::new();
    for region in regions(20) {
        let spline = SplineSurface::new(region, SurfaceSpec::default(), panels.span_m).unwrap();
        let model =
            AffineModel::from_operator(&setup, point, &operator, spline, panels.clone()).unwrap();
        let budgets = vec![[-0.4, 0.55]; model.n_ctrl()];
        let zero = vec![0.0; model.n_ctrl()];
        let (a, e) = problem::trim_symmetric(&model, 2.5, &zero).unwrap();
        let rbm_clean = model.evaluate_symmetric(2.5, a, e, &zero)[model.rbm_row()].abs();
        let hinge_max = problem::hinge_reach_nm(&model, 2.5, &budgets).unwrap() + 1.0e4;
        cases.push((model, budgets, rbm_clean, hinge_max));
    }
    ScreenCases {
        envelope,
        limits,
        cases,
    }
}

/// The MLA data of one of `screen_cases`' cases (hinge moment of the roll 1e4 N m).
fn data_of<'a>(
    case: &'a (AffineModel, Vec<[f64; 2]>, f64, f64),
    envelope: &'a [downwash::trim::EnvelopeStation],
    limits: downwash::optimise::problem::Limits,
) -> downwash::optimise::problem::MlaData<'a> {
    downwash::optimise::problem::MlaData {
        limits,
        load_factor: 2.5,
        budgets: &case.1,
        envelope,
        rbm_clean_nm: case.2,
        hinge_roll_nm: 1.0e4,
        hinge_max_nm: case.3,
        chordwise: downwash::optimise::problem::Chordwise::Rigid,
    }
}

/// How far (relative) a screened score may fall below the exact optimum of its problem: f32
/// rounding and the dual estimate's error, not a constraint left.
const UNDERCUT: f64 = 1e-4;

/// How far (relative to the optimum, or to 1e-3 where it is smaller) the simplex's screened
/// score may be from clarabel's optimum of the f64 model: the f32 rounding of the problem and
/// of the point, and the simplex's 1e-7 perturbation of its kinks.
const EXACT_SCREEN: f64 = 1e-4;

/// 20 regions x 11 weightings at 12.8 kPa: the screened score within 1 % (or 1e-3) of
/// clarabel's optimum with violation <= 1e-3 for at least 95 % of them, and no score better
/// than what its point achieves on the f64 model plus its violation.
#[test]
fn screening_comes_within_one_percent_of_the_exact_optimum() {
    use downwash::optimise::lp::LpSolver;
    use downwash::optimise::outcome::mla_state;
    use downwash::optimise::problem::{self, Weights};
    use downwash::optimise::screen;
    let ScreenCases {
        envelope,
        limits,
        cases,
    } = screen_cases();
    let weights: Vec<[f32; 2]> = (0..11)
        .map(|k| [1.05 - k as f32 / 10.0, 0.05 + k as f32 / 10.0])
        .collect();
    let problems: Vec<_> = cases
        .iter()
        .map(|c| screen::mla(&c.0, &data_of(c, &envelope, limits)).unwrap())
        .collect();
    // The simplex finishes every descent of the sample: none ends on its iteration cap.
    for problem in &problems {
        let (_, work) = downwash::backend::cpu::simplex::simplex_counted(problem, &weights);
        assert_eq!(work.capped, 0, "{work:?}");
    }
    for backend in backends("screening_comes_within_one_percent_of_the_exact_optimum") {
        let screened = backend
            .screen(&problems, &weights, downwash::backend::screen::ITERATIONS)
            .unwrap();
        let (mut within, mut total, mut worst) = (0, 0, 0.0_f64);
        let mut worst_undercut = f64::NEG_INFINITY;
        let mut worst_error = 0.0_f64;
        for (case, results) in cases.iter().zip(&screened) {
            let (model, data) = (&case.0, data_of(case, &envelope, limits));
            let n_u = model.spline.n_ctrl_u();
            for (w, s) in weights.iter().zip(results) {
                let w64 = [f64::from(w[0]), f64::from(w[1])];
                let (lp, index) = problem::mla(
                    model,
                    &data,
                    Weights {
                        hinge: w64[0],
                        rbm: w64[1],
                    },
                    None,
                );
                let exact = LpSolver::new(lp).unwrap().solve();
                assert!(exact.is_optimal(), "{}", exact.status);
                let state = mla_state(model, 2.5, &index, &exact.x, data.rbm_clean_nm);
                let optimum = w64[0] * (data.hinge_roll_nm + state.hinge_nm) / data.hinge_max_nm
                    + w64[1] * state.rbm_ratio;
                // Rigid chordwise: one screening variable per spanwise station.
                let net: Vec<f64> = (0..model.n_ctrl())
                    .map(|c| f64::from(s.x[c / n_u]))
                    .collect();
                let (objective, violation) = achieved(model, &data, &net, w64);
                assert!(
                    s.score >= objective + violation - 1e-4 * (1.0 + objective),
                    "{}: score {} better than the point achieves ({objective} + {violation})",
                    backend.name(),
                    s.score
                );
                // What the sweep ranks on may not undercut what the region can achieve: the
                // exact optimum, for every point the sweep would count feasible.
                if s.violation <= 1e-3 {
                    let undercut = (optimum - s.score) / optimum.abs().max(1e-3);
                    worst_undercut = worst_undercut.max(undercut);
                }
                worst = worst.max(violation);
                total += 1;
                let error = (s.score - optimum).abs();
                worst_error = worst_error.max(error / optimum.abs().max(1e-3));
                if (error <= 0.01 * optimum.abs() || error <= 1e-3) && violation <= 1e-3 {
                    within += 1;
                }
            }
        }
        eprintln!(
            "{}: {within} of {total} candidates within 1 % of clarabel, worst violation \
             {worst:.1e}, worst undercut of the optimum {worst_undercut:.1e}, worst error \
             {worst_error:.1e}",
            backend.name()
        );
        // The simplex solves each screening LP exactly: what is left is the f32 rounding of
        // the problem and of the point, against clarabel on the f64 model.
        if backend.name().contains("simplex") {
            assert!(
                worst_error <= EXACT_SCREEN,
                "{}: a screened score {worst_error:.1e} (relative) off the optimum",
                backend.name()
            );
        }
        assert!(
            worst_undercut <= UNDERCUT,
            "{}: a screened score {worst_undercut:.1e} (relative) below its exact optimum",
            backend.name()
        );
        assert!(total >= 200);
        assert!(
            within as f64 >= 0.95 * total as f64,
            "{within} of {total} within 1 %"
        );
    }
}

/// Every SIMD level this CPU has screens to the scalar level's scores (the same iteration on
/// the same data; only fused against unfused multiply-adds round differently), on both
/// layouts: weightings as lanes and problems as lanes. One line names each level it cannot run.
#[test]
fn every_simd_level_screens_as_the_scalar_level() {
    use downwash::backend::cpu::pdhg::pdhg;
    use downwash::backend::cpu::pooled::pdhg_pooled;
    use downwash::backend::screen::HQ_ITERATIONS;
    for level in SimdLevel::ALL {
        if !level.is_available() {
            common::say(&format!(
                "skipped SIMD level {level} in every_simd_level_screens_as_the_scalar_level: this CPU does not have it"
            ));
        }
    }
    let ScreenCases {
        envelope,
        limits,
        cases,
    } = screen_cases();
    let weights: Vec<[f32; 2]> = (0..11)
        .map(|k| [1.05 - k as f32 / 10.0, 0.05 + k as f32 / 10.0])
        .collect();
    let hq: Vec<_> = hq_problems(&cases, &limits)
        .into_iter()
        .map(|p| p.with_objective_rows_first().unwrap_or(p))
        .collect();
    let hq: Vec<_> = hq.iter().collect();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-3 * (1.0 + b.abs());
    let iterations = downwash::backend::screen::ITERATIONS;
    let mla: Vec<_> = cases[..4]
        .iter()
        .map(|case| {
            downwash::optimise::screen::mla(&case.0, &data_of(case, &envelope, limits)).unwrap()
        })
        .collect();
    let scalar_mla: Vec<_> = mla
        .iter()
        .map(|p| pdhg(SimdLevel::Scalar, p, &weights, iterations))
        .collect();
    let scalar_hq = pdhg_pooled(SimdLevel::Scalar, &hq, [1.0, 0.0], HQ_ITERATIONS);
    for level in SimdLevel::available() {
        common::say(&format!(
            "every_simd_level_screens_as_the_scalar_level: ran level {level}"
        ));
        for (problem, reference) in mla.iter().zip(&scalar_mla) {
            for (a, b) in pdhg(level, problem, &weights, iterations)
                .iter()
                .zip(reference)
            {
                assert!(
                    close(a.score, b.score),
                    "{level} {} vs scalar {}",
                    a.score,
                    b.score
                );
            }
        }
        let pooled = pdhg_pooled(level, &hq, [1.0, 0.0], HQ_ITERATIONS);
        assert_eq!(pooled.len(), hq.len());
        for (a, b) in pooled.iter().zip(&scalar_hq) {
            assert!(
                close(a.score, b.score),
                "{level} pooled {} vs scalar {}",
                a.score,
                b.score
            );
        }
    }
}

#[test]
fn bench_backends_prints_its_documented_keys() {
    let value = common::json(&["bench", "backends", "--regions", "8", "--json"]);
    for key in [
        "backend",
        "adapter",
        "threads",
        "regions",
        "candidates_per_s",
        "influence_gflops",
        "faer_gemm_gflops",
        "quality_within_1pct",
        "cpu_screen",
        "cpu_pdhg_candidates_per_s",
        "cpu_pdhg_quality_within_1pct",
    ] {
        assert!(value.get(key).is_some(), "missing {key}: {value}");
    }
    assert_eq!(value["cpu_screen"], "simplex");
    assert!(
        value["backend"] == "cpu" || value["backend"] == "gpu",
        "{}",
        value["backend"]
    );
    assert_eq!(value["regions"], 8);
    let quality = value["quality_within_1pct"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&quality));
}

#[test]
fn a_gpu_backend_without_an_adapter_is_refused() {
    // WGPU_BACKEND names a backend this build does not have, so no adapter is found.
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_downwash"))
        .args(["bench", "backends", "--regions", "2", "--backend", "gpu"])
        .env("WGPU_BACKEND", "gl")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    for needle in ["--backend = gpu", "no GPU adapter"] {
        assert!(stderr.contains(needle), "missing {needle:?} in {stderr}");
    }
}

#[test]
fn bench_backends_on_the_gpu_reports_the_adapter() {
    let Some(gpu) = common::gpu_backend("bench_backends_on_the_gpu_reports_the_adapter") else {
        return;
    };
    let value = common::json(&[
        "bench",
        "backends",
        "--regions",
        "2",
        "--backend",
        "gpu",
        "--json",
    ]);
    assert_eq!(value["backend"], "gpu");
    assert_eq!(value["adapter"], gpu.adapter());
    assert!(value["candidates_per_s"].as_f64().unwrap() > 0.0);
}

/// `auto` never takes a software adapter: on a machine whose only adapter is lavapipe it runs
/// on the CPU and says why.
#[test]
fn auto_takes_only_a_hardware_adapter() {
    use downwash::backend::select::{BackendChoice, select};
    let selected = select(BackendChoice::Auto, CpuBackend::default()).unwrap();
    match selected.kind {
        "cpu" => assert!(
            selected.note.contains("no hardware GPU adapter"),
            "{}",
            selected.note
        ),
        "gpu" => assert!(
            !selected.adapter.contains("software"),
            "auto took {}",
            selected.adapter
        ),
        other => panic!("unknown backend kind {other}"),
    }
}

/// A backend whose device fails from its second call on, as a GPU that is lost mid-run.
struct FailsAfterOneCall {
    calls: std::sync::atomic::AtomicUsize,
}

impl Backend for FailsAfterOneCall {
    fn name(&self) -> String {
        "failing".into()
    }

    fn screen_device(&self, _: &downwash::backend::screen::ScreenProblem) -> Device {
        Device::Gpu
    }

    fn bases(
        &self,
        panels: &SurfacePanels,
        regions: &[Region],
        spec: SurfaceSpec,
    ) -> Result<Vec<downwash::backend::SparseBasis>, downwash::backend::BackendError> {
        if self.calls.fetch_add(1, std::sync::atomic::Ordering::SeqCst) > 0 {
            return Err(downwash::backend::BackendError::Device(
                "device lost (injected)".into(),
            ));
        }
        // A wrong answer, so that a result from this backend is recognisable.
        let mut bases = CpuBackend::default().bases(panels, regions, spec)?;
        bases.iter_mut().for_each(|b| b.values.fill(0.0));
        Ok(bases)
    }

    fn influence(
        &self,
        _: &DenseF32,
        _: &[downwash::backend::SparseBasis],
    ) -> Result<Vec<DenseF32>, downwash::backend::BackendError> {
        Err(downwash::backend::BackendError::Device(
            "unreachable".into(),
        ))
    }

    fn screen(
        &self,
        _: &[downwash::backend::screen::ScreenProblem],
        _: &[[f32; 2]],
        _: usize,
    ) -> Result<Vec<Vec<downwash::backend::screen::Screened>>, downwash::backend::BackendError>
    {
        Err(downwash::backend::BackendError::Device(
            "unreachable".into(),
        ))
    }
}

/// A device error mid-run: one warning, the failed batch and every later one on the CPU, with
/// the CPU's results; the batch before the failure kept the primary's.
#[test]
fn a_device_failure_mid_run_falls_back_to_the_cpu() {
    use downwash::backend::select::Fallback;
    use std::sync::{Arc, Mutex};
    let aircraft = downwash::model::reference_aircraft().unwrap();
    let lattice = downwash::aero::Lattice::half(&aircraft).unwrap();
    let panels = SurfacePanels::new(&lattice, 0);
    let regions = regions(8);
    let spec = SurfaceSpec::default();
    let cpu = CpuBackend::default()
        .bases(&panels, &regions, spec)
        .unwrap();
    let warnings = Arc::new(Mutex::new(Vec::<String>::new()));
    let sink = warnings.clone();
    let fallback = Fallback::new(
        Box::new(FailsAfterOneCall {
            calls: Default::default(),
        }),
        CpuBackend::default(),
        move |w| sink.lock().unwrap().push(w.to_string()),
    );
    let first = fallback.bases(&panels, &regions, spec).unwrap();
    assert!(first.iter().all(|b| b.values.iter().all(|v| *v == 0.0)));
    assert!(!fallback.has_fallen_back());
    assert_eq!(fallback.name(), "failing");
    for _ in 0..2 {
        assert_eq!(fallback.bases(&panels, &regions, spec).unwrap(), cpu);
    }
    assert!(fallback.has_fallen_back());
    // Reports name what ran, and count its screens on the CPU.
    assert_eq!(
        fallback.name(),
        "cpu (fallback from gpu: device lost (injected))"
    );
    assert_eq!(
        fallback.fallback_reason().as_deref(),
        Some("device lost (injected)")
    );
    let problem = {
        let ScreenCases {
            envelope,
            limits,
            cases,
        } = screen_cases();
        downwash::optimise::screen::mla(&cases[0].0, &data_of(&cases[0], &envelope, limits))
            .unwrap()
    };
    let mut screened_by = downwash::backend::ScreenedBy::default();
    screened_by.add(&fallback, std::slice::from_ref(&problem));
    assert_eq!((screened_by.gpu, screened_by.cpu), (0, 1));
    let warnings = warnings.lock().unwrap();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("device lost (injected)") && warnings[0].contains("CPU"),
        "{}",
        warnings[0]
    );
}

/// The same on a real device: a GPU backend of its own whose device is destroyed between two
/// batches.
#[test]
fn a_destroyed_gpu_device_falls_back_to_the_cpu() {
    use downwash::backend::gpu::{AdapterPolicy, GpuBackend};
    use downwash::backend::select::Fallback;
    if common::gpu_backend("a_destroyed_gpu_device_falls_back_to_the_cpu").is_none() {
        return;
    }
    let gpu = GpuBackend::private(AdapterPolicy::AnyIncludingSoftware).unwrap();
    let aircraft = downwash::model::reference_aircraft().unwrap();
    let lattice = downwash::aero::Lattice::half(&aircraft).unwrap();
    let panels = SurfacePanels::new(&lattice, 0);
    let regions = regions(8);
    let spec = SurfaceSpec::default();
    let cpu = CpuBackend::default()
        .bases(&panels, &regions, spec)
        .unwrap();
    let warned = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let count = warned.clone();
    let fallback = Fallback::new(Box::new(gpu.clone()), CpuBackend::default(), move |_| {
        count.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    });
    fallback.bases(&panels, &regions, spec).unwrap();
    assert!(!fallback.has_fallen_back());
    gpu.destroy_device();
    assert_eq!(fallback.bases(&panels, &regions, spec).unwrap(), cpu);
    assert!(fallback.has_fallen_back());
    assert_eq!(warned.load(std::sync::atomic::Ordering::SeqCst), 1);
}

/// The GPU's bases and products equal the CPU's within 1e-5 (relative to each column's
/// largest entry) and its screened scores are within the screening tolerance of the CPU's.
#[test]
fn the_gpu_agrees_with_the_cpu() {
    let Some(gpu) = common::gpu_backend("the_gpu_agrees_with_the_cpu") else {
        return;
    };
    let aircraft = downwash::model::reference_aircraft().unwrap();
    let setup = TrimSetup::new(&aircraft, "reference", false, false).unwrap();
    let point = setup.flight_point(7).unwrap();
    let operator = SurfaceOperator::new(&setup, &point, 0);
    let h = DenseF32::from_f64(&operator.symmetric);
    let panels = SurfacePanels::new(setup.lattice(), 0);
    let regions = regions(24);
    let spec = SurfaceSpec::default();
    let (cpu_bases, gpu_bases) = (
        CpuBackend::default()
            .bases(&panels, &regions, spec)
            .unwrap(),
        gpu.bases(&panels, &regions, spec).unwrap(),
    );
    let dense = |b: &downwash::backend::SparseBasis| -> Vec<Vec<f64>> {
        (0..b.n_rows())
            .map(|r| {
                let mut row = vec![0.0; b.n_ctrl];
                for e in b.row_start[r] as usize..b.row_start[r + 1] as usize {
                    row[b.columns[e] as usize] += f64::from(b.values[e]);
                }
                row
            })
            .collect()
    };
    for (c, g) in cpu_bases.iter().zip(&gpu_bases) {
        assert_eq!(
            c.row_column, g.row_column,
            "the same panels, in the same order"
        );
        for (rc, rg) in dense(c).iter().zip(&dense(g)) {
            for (a, b) in rc.iter().zip(rg) {
                assert!((a - b).abs() <= 1e-5 * a.abs().max(1.0), "basis {a} vs {b}");
            }
        }
    }
    let (cpu_g, gpu_g) = (
        CpuBackend::default().influence(&h, &cpu_bases).unwrap(),
        gpu.influence(&h, &cpu_bases).unwrap(),
    );
    let mut worst = 0.0_f64;
    for (c, g) in cpu_g.iter().zip(&gpu_g) {
        for r in 0..c.rows {
            let scale = (0..c.columns)
                .map(|k| f64::from(c.get(r, k).abs()))
                .fold(1e-30, f64::max);
            for k in 0..c.columns {
                let error = f64::from((c.get(r, k) - g.get(r, k)).abs()) / scale;
                worst = worst.max(error);
            }
        }
    }
    assert!(worst <= 1e-5, "influence products differ by {worst:.1e}");
    let cases = screen_cases();
    let problems: Vec<_> = cases
        .cases
        .iter()
        .map(|c| {
            downwash::optimise::screen::hq(
                &c.0,
                &cases.limits,
                15f64.to_radians(),
                downwash::optimise::problem::Chordwise::Rigid,
            )
            .unwrap()
        })
        .collect();
    let iterations = downwash::backend::screen::ITERATIONS;
    let weights = [[1.0, 0.0]];
    let (a, b) = (
        CpuBackend::default()
            .screen(&problems, &weights, iterations)
            .unwrap(),
        gpu.screen(&problems, &weights, iterations).unwrap(),
    );
    for (a, b) in a.iter().zip(&b) {
        let (a, b) = (a[0].score, b[0].score);
        assert!(
            (a - b).abs() <= 0.01 * a.abs() || (a - b).abs() <= 1e-3,
            "screened scores: cpu {a} vs gpu {b}"
        );
    }
}

/// The 15 deg/s HQ screening problem (rigid chordwise) of every case.
fn hq_problems(
    cases: &[ScreenCase],
    limits: &downwash::optimise::problem::Limits,
) -> Vec<downwash::backend::screen::ScreenProblem> {
    use downwash::optimise::problem::Chordwise;
    let roll = 15f64.to_radians();
    cases
        .iter()
        .map(|c| downwash::optimise::screen::hq(&c.0, limits, roll, Chordwise::Rigid).unwrap())
        .collect()
}

/// The HQ problems of the same 20 regions (15 deg/s at 1 g), screened with the sweep's
/// `HQ_ITERATIONS`: the screened hinge moment within 1 % of clarabel's least hinge moment for
/// at least 95 % of them.
#[test]
fn hq_screening_comes_within_one_percent_of_the_exact_optimum() {
    use downwash::optimise::lp::LpSolver;
    use downwash::optimise::outcome::hq_state;
    use downwash::optimise::problem::{self, Chordwise, HINGE_UNIT_NM};
    let ScreenCases { limits, cases, .. } = screen_cases();
    let roll = 15f64.to_radians();
    let problems = hq_problems(&cases, &limits);
    for backend in backends("hq_screening_comes_within_one_percent_of_the_exact_optimum") {
        let screened = backend
            .screen(
                &problems,
                &[[1.0, 0.0]],
                downwash::backend::screen::HQ_ITERATIONS,
            )
            .unwrap();
        let (mut within, mut worst, mut worst_error) = (0, 0.0_f64, 0.0_f64);
        for (case, result) in cases.iter().zip(&screened) {
            // The screen poses HQ without load rows: the LP it is measured against, too.
            let (lp, index) = problem::hq(&case.0, &limits, roll, Chordwise::Rigid, &[]);
            let exact = LpSolver::new(lp).unwrap().solve();
            assert!(exact.is_optimal(), "{}", exact.status);
            let optimum = hq_state(&case.0, &index, &exact.x).hinge_nm / HINGE_UNIT_NM;
            let s = &result[0];
            assert!(
                s.score >= optimum * (1.0 - UNDERCUT),
                "{}: screened {} below the optimum {optimum}",
                backend.name(),
                s.score
            );
            worst = worst.max(s.violation);
            worst_error = worst_error.max((s.score - optimum).abs() / optimum.max(1e-3));
            if (s.score - optimum).abs() <= 0.01 * optimum && s.violation <= 1e-3 {
                within += 1;
            }
        }
        eprintln!(
            "{}: HQ {within} of {} within 1 %, worst violation {worst:.1e}, worst error \
             {worst_error:.1e}",
            backend.name(),
            cases.len()
        );
        if backend.name().contains("simplex") {
            assert!(
                worst_error <= EXACT_SCREEN,
                "{}: an HQ score {worst_error:.1e} (relative) off the optimum",
                backend.name()
            );
        }
        assert!(
            within as f64 >= 0.95 * cases.len() as f64,
            "{within} of {}",
            cases.len()
        );
    }
}

/// A two-variable screening LP solved by hand: minimise `w0 |x0 - 1| + w1 |x1 + 0.5|` over
/// `[-1, 1]^2` with `-0.2 <= x0 + x1 <= 0.3`. The unconstrained optimum (1, -0.5) sums to 0.5,
/// so the cheaper variable gives up 0.2: the optimum is `0.2 min(w0, w1)`. Every backend gets it
/// within 1e-4, with the interval row first or last (the order of rows does not matter).
#[test]
fn a_hand_solved_screening_lp() {
    use downwash::backend::screen::{RowKind, ScreenProblem};
    let objective = |group| RowKind::Objective { group };
    let interval = RowKind::Interval { lo: -0.2, hi: 0.3 };
    let problem = |interval_first: bool| {
        let mut rows = vec![
            ([1.0, 0.0], -1.0, objective(0)),
            ([0.0, 1.0], 0.5, objective(1)),
        ];
        let sum = ([1.0, 1.0], 0.0, interval);
        if interval_first {
            rows.insert(0, sum);
        } else {
            rows.push(sum);
        }
        let mut k = DenseF32::zeros(3, 2);
        for (r, (g, _, _)) in rows.iter().enumerate() {
            k.column_mut(0)[r] = g[0];
            k.column_mut(1)[r] = g[1];
        }
        ScreenProblem {
            k,
            offset: rows.iter().map(|r| r.1).collect(),
            kinds: rows.iter().map(|r| r.2).collect(),
            lower: vec![-1.0; 2],
            upper: vec![1.0; 2],
            constant_per_hinge_weight: 0.0,
        }
    };
    let weights = [[1.0, 1.0], [1.0, 3.0], [2.0, 0.5]];
    for backend in backends("a_hand_solved_screening_lp") {
        // Each backend solves it itself: the GPU hands no problem of this size to its CPU twin.
        for p in [problem(false), problem(true)] {
            assert_eq!(
                backend.screen_device(&p),
                if backend.name().starts_with("gpu") {
                    downwash::backend::Device::Gpu
                } else {
                    downwash::backend::Device::Cpu
                },
                "{}",
                backend.name()
            );
        }
        let screened = backend
            .screen(
                &[problem(false), problem(true)],
                &weights,
                downwash::backend::screen::ITERATIONS,
            )
            .unwrap();
        for results in &screened {
            for (w, s) in weights.iter().zip(results) {
                let optimum = 0.2 * f64::from(w[0].min(w[1]));
                assert!(
                    (s.score - optimum).abs() <= 1e-4,
                    "{}: weights {w:?}: {} vs {optimum}",
                    backend.name(),
                    s.score
                );
            }
        }
    }
}

/// A constraint whose multiplier is far above 1 in objective units, as the HQ screen's
/// roll-rate row is: minimise `30 |x0| + 20 |x1|` over `[-3, 3]^2` with `x0 + x1 >= 1`. The
/// optimum is 20 (x1 = 1), the row's multiplier 20. A score of objective plus violation would
/// rank `x1 = 1 - v` at `20 - 19 v`, below the optimum; with the dual penalty no backend's
/// score falls below the optimum by more than f32 rounding, and each is within 1 % of it.
#[test]
fn a_row_with_a_large_multiplier_cannot_lower_a_score_below_the_optimum() {
    use downwash::backend::screen::{RowKind, ScreenProblem};
    let mut k = DenseF32::zeros(3, 2);
    for (r, row) in [[30.0, 0.0], [0.0, 20.0], [1.0, 1.0]].iter().enumerate() {
        k.column_mut(0)[r] = row[0];
        k.column_mut(1)[r] = row[1];
    }
    let problem = ScreenProblem {
        k,
        offset: vec![0.0; 3],
        kinds: vec![
            RowKind::Objective { group: 0 },
            RowKind::Objective { group: 0 },
            RowKind::Interval {
                lo: 1.0,
                hi: f32::INFINITY,
            },
        ],
        lower: vec![-3.0; 2],
        upper: vec![3.0; 2],
        constant_per_hinge_weight: 0.0,
    };
    let optimum = 20.0;
    for backend in backends("a_row_with_a_large_multiplier_cannot_lower_a_score_below_the_optimum")
    {
        for iterations in [100, 500, downwash::backend::screen::ITERATIONS] {
            let screened = backend
                .screen(std::slice::from_ref(&problem), &[[1.0, 0.0]], iterations)
                .unwrap();
            let s = &screened[0][0];
            assert!(
                s.score >= optimum * (1.0 - 1e-5) && s.score <= optimum * 1.01,
                "{} at {iterations} iterations: score {} (objective {}, violation {:.1e}, \
                 penalty {:.1e}) against the optimum {optimum}",
                backend.name(),
                s.score,
                s.objective,
                s.violation,
                s.penalty
            );
        }
    }
}

/// Batches cut into many chunks (storage bindings of 4 MiB for the bases and products, 64 KiB
/// for the screens, instead of the adapter's 128 MiB) give the same bases, products and screens
/// as whole batches.
#[test]
fn chunked_gpu_batches_equal_whole_ones() {
    use downwash::backend::gpu::{AdapterPolicy, GpuBackend};
    let Some(whole) = common::gpu_backend("chunked_gpu_batches_equal_whole_ones") else {
        return;
    };
    let limited = |bytes| {
        GpuBackend::private_with_binding_limit(AdapterPolicy::AnyIncludingSoftware, bytes).unwrap()
    };
    let chunked = limited(4 << 20);
    let aircraft = downwash::model::reference_aircraft().unwrap();
    let setup = TrimSetup::new(&aircraft, "reference", false, false).unwrap();
    let point = setup.flight_point(7).unwrap();
    let operator = SurfaceOperator::new(&setup, &point, 0);
    let h = DenseF32::from_f64(&operator.symmetric);
    let panels = SurfacePanels::new(setup.lattice(), 0);
    // About 26 kB of basis values and 130 kB of products per region.
    let regions = regions(400);
    let spec = SurfaceSpec::default();
    let bases = whole.bases(&panels, &regions, spec).unwrap();
    assert_eq!(chunked.bases(&panels, &regions, spec).unwrap(), bases);
    let bases = &bases[..100];
    assert_eq!(
        chunked.influence(&h, bases).unwrap(),
        whole.influence(&h, bases).unwrap()
    );
    let chunked = limited(64 << 10);
    let ScreenCases {
        envelope,
        limits,
        cases,
    } = screen_cases();
    let problems: Vec<_> = cases
        .iter()
        .map(|c| downwash::optimise::screen::mla(&c.0, &data_of(c, &envelope, limits)).unwrap())
        .collect();
    let weights = [[1.0, 0.5], [0.5, 1.0]];
    let iterations = 256;
    let (a, b) = (
        whole.screen(&problems, &weights, iterations).unwrap(),
        chunked.screen(&problems, &weights, iterations).unwrap(),
    );
    for (a, b) in a.iter().zip(&b) {
        for (a, b) in a.iter().zip(b) {
            assert_eq!(a.x, b.x);
        }
    }
}

/// The HQ screens pool 16 problems to a register (one problem per lane): the same iteration
/// per lane as one problem with its weighting alone in the register, so the same scores to
/// f32 rounding, at the best SIMD level and at the scalar one; pools of 16, of fewer (the last
/// one) and problems of different sizes in one pool.
#[test]
fn pooled_screens_equal_one_problem_at_a_time() {
    use downwash::backend::cpu::pdhg::pdhg;
    use downwash::backend::cpu::pooled::pdhg_pooled;
    use downwash::backend::screen::HQ_ITERATIONS;
    let ScreenCases { limits, cases, .. } = screen_cases();
    let problems: Vec<_> = hq_problems(&cases, &limits)
        .into_iter()
        .map(|p| p.with_objective_rows_first().unwrap_or(p))
        .collect();
    let sizes: std::collections::BTreeSet<_> = problems
        .iter()
        .map(|p| (p.n_rows(), p.n_variables()))
        .collect();
    assert!(sizes.len() > 1, "problems of different sizes share a pool");
    let refs: Vec<_> = problems.iter().collect();
    let reversed: Vec<_> = problems.iter().rev().collect();
    let weight = [1.0, 0.0];
    for level in [SimdLevel::best(), SimdLevel::Scalar] {
        let pooled = pdhg_pooled(level, &refs, weight, HQ_ITERATIONS);
        let mut other_mates = pdhg_pooled(level, &reversed, weight, HQ_ITERATIONS);
        other_mates.reverse();
        assert_eq!(pooled.len(), problems.len());
        for (k, p) in problems.iter().enumerate() {
            // Alone, among the first 16 or among the last 16 in the other order: the same
            // point to the bit, whatever the pool-mates.
            let alone = &pdhg_pooled(level, &[p], weight, HQ_ITERATIONS)[0];
            assert_eq!(
                &pooled[k], alone,
                "{level}: problem {k} pooled against alone"
            );
            assert_eq!(
                &other_mates[k], alone,
                "{level}: problem {k} among other mates"
            );
            // The weightings layout runs the same iteration on the unpadded problem.
            let unpooled = &pdhg(level, p, &[weight], HQ_ITERATIONS)[0];
            assert!(
                (alone.score - unpooled.score).abs() <= 1e-4 * unpooled.score.abs(),
                "{level}: pooled {} against one problem {}",
                alone.score,
                unpooled.score
            );
        }
    }
}

/// Problems beyond the kernel's former workgroup arrays (224 rows, 64 variables): the HQ and
/// MLA problems of the cases with free chordwise points (four times the variables; the MLA
/// ones with their interval rows given twice, for more rows than any case has), screened
/// on the GPU kernel, not handed to the CPU. The kernel's scores equal its CPU twin's (a
/// separate implementation, in Rust) within 1e-3, and none is below clarabel's HQ optimum.
/// (Neither comes within 1 % of that optimum for most of these problems in the sweep's 500 HQ
/// iterations: free chordwise screening converges slowly, on both backends alike.)
#[test]
fn the_gpu_kernel_screens_problems_of_any_size() {
    use downwash::backend::screen::{HQ_ITERATIONS, ITERATIONS, ScreenProblem};
    use downwash::optimise::lp::LpSolver;
    use downwash::optimise::outcome::hq_state;
    use downwash::optimise::problem::{self, Chordwise, HINGE_UNIT_NM};
    use downwash::optimise::screen;
    let Some(gpu) = common::gpu_backend("the_gpu_kernel_screens_problems_of_any_size") else {
        return;
    };
    let ScreenCases {
        envelope,
        limits,
        cases,
    } = screen_cases();
    let roll = 15f64.to_radians();
    let hq: Vec<_> = cases
        .iter()
        .map(|c| screen::hq(&c.0, &limits, roll, Chordwise::Free).unwrap())
        .collect();
    // Interval rows given twice: the same LP, with more rows than any case has.
    let stacked = |p: ScreenProblem| {
        let objective = p.objective_rows();
        let rows: Vec<usize> = (0..p.n_rows()).chain(objective..p.n_rows()).collect();
        let mut k = DenseF32::zeros(rows.len(), p.n_variables());
        for c in 0..p.n_variables() {
            for (to, &from) in rows.iter().enumerate() {
                k.column_mut(c)[to] = p.k.get(from, c);
            }
        }
        ScreenProblem {
            k,
            offset: rows.iter().map(|&r| p.offset[r]).collect(),
            kinds: rows.iter().map(|&r| p.kinds[r]).collect(),
            ..p
        }
    };
    let mla: Vec<_> = cases[..6]
        .iter()
        .map(|c| {
            let mut data = data_of(c, &envelope, limits);
            data.chordwise = Chordwise::Free;
            stacked(screen::mla(&c.0, &data).unwrap())
        })
        .collect();
    let most = |problems: &[ScreenProblem]| {
        let variables = problems.iter().map(|p| p.n_variables()).max().unwrap();
        let rows = problems.iter().map(|p| p.n_rows()).max().unwrap();
        (variables, rows)
    };
    let ((hq_variables, _), (_, mla_rows)) = (most(&hq), most(&mla));
    assert!(
        hq_variables > 64,
        "no HQ case beyond 64 variables ({hq_variables})"
    );
    assert!(mla_rows > 224, "no MLA case beyond 224 rows ({mla_rows})");
    let agree = |problems: &[ScreenProblem], weights: &[[f32; 2]], iterations| {
        for problem in problems {
            assert_eq!(gpu.screen_device(problem), Device::Gpu);
        }
        let screened = gpu.screen(problems, weights, iterations).unwrap();
        let twin = CpuBackend::pdhg(SimdLevel::Scalar)
            .screen(problems, weights, iterations)
            .unwrap();
        // These free-chordwise problems converge slowly (see above), and the CPU twin ends on a
        // stall where the kernel runs the whole budget: where a point is still outside the
        // sweep's feasibility tolerance the two hold different unfinished iterates, so only
        // pairs feasible on both are compared.
        let (mut worst, mut compared, mut pairs) = (0.0_f64, 0, 0);
        for (g, c) in screened.iter().flatten().zip(twin.iter().flatten()) {
            pairs += 1;
            if g.violation > 1e-3 || c.violation > 1e-3 {
                continue;
            }
            compared += 1;
            worst = worst.max((g.score - c.score).abs() / c.score.abs().max(1.0));
        }
        assert!(
            2 * compared >= pairs,
            "{compared} of {pairs} pairs feasible on both"
        );
        assert!(worst <= 1e-3, "gpu and cpu twin differ by {worst:.1e}");
        screened
    };
    let screened = agree(&hq, &[[1.0, 0.0]], HQ_ITERATIONS);
    agree(&mla, &[[1.0, 0.05], [0.05, 1.0]], ITERATIONS);
    for (case, result) in cases.iter().zip(&screened) {
        let (lp, index) = problem::hq(&case.0, &limits, roll, Chordwise::Free, &[]);
        let exact = LpSolver::new(lp).unwrap().solve();
        assert!(exact.is_optimal(), "{}", exact.status);
        let optimum = hq_state(&case.0, &index, &exact.x).hinge_nm / HINGE_UNIT_NM;
        assert!(
            result[0].score >= optimum * (1.0 - UNDERCUT),
            "a screened score {} below the exact optimum {optimum}",
            result[0].score
        );
    }
}

/// The environment's choices of CPU screen and SIMD level are checked like any input: a value
/// that is not one is refused in one line naming the variable and the value (exit code 2).
#[test]
fn bad_screening_choices_in_the_environment_are_refused_by_name() {
    for (variable, value, hint) in [
        ("DOWNWASH_CPU_SCREEN", "fastest", "use simplex or pdhg"),
        ("DOWNWASH_SIMD", "avx9", "not a SIMD level"),
    ] {
        let output = std::process::Command::new(env!("CARGO_BIN_EXE_downwash"))
            .args(["bench", "backends", "--regions", "2", "--backend", "cpu"])
            .env(variable, value)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(
            output.status.code(),
            Some(2),
            "{variable}={value}: {stderr}"
        );
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
        for needle in ["environment", variable, value, hint] {
            assert!(stderr.contains(needle), "'{needle}' not in: {stderr}");
        }
    }
}
