//! One suite for every backend: each test runs on the CPU backend (and on the GPU backend when
//! it exists and an adapter is there), against references outside the backend: the coverage of
//! each panel computed geometrically (partition of unity), the f64 basis of the movables layer,
//! and the direct flexible solve of each region's basis columns (`AffineModel::new`).

mod common;

use common::region_coverage;
use downwash::backend::cpu::CpuBackend;
use downwash::backend::{Backend, DenseF32};
use downwash::movables::{BasisMatrix, Region, SplineSurface, SurfacePanels, SurfaceSpec};
use downwash::optimise::AffineModel;
use downwash::optimise::operator::SurfaceOperator;
use downwash::trim::TrimSetup;

fn backends() -> Vec<Box<dyn Backend>> {
    vec![Box::new(CpuBackend)]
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
    let regions = regions(64);
    for backend in backends() {
        let bases = backend
            .bases(&panels, &regions, SurfaceSpec::default())
            .unwrap();
        assert_eq!(bases.len(), regions.len());
        for (region, basis) in regions.iter().zip(&bases) {
            let spline =
                SplineSurface::new(*region, SurfaceSpec::default(), panels.span_m).unwrap();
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
                assert!(range.len() <= 9, "at most 9 control points act on a panel");
                let sum: f64 = basis.values[range].iter().map(|v| f64::from(*v)).sum();
                let coverage = region_coverage(
                    &lattice.panels[row.panel],
                    region.y1,
                    region.y2,
                    region.c_mov,
                );
                assert!(
                    (sum - coverage).abs() <= 1e-6,
                    "{}: row sum {sum} vs geometric coverage {coverage}",
                    backend.name()
                );
            }
            for (k, v) in reference.values.iter().enumerate() {
                assert!((f64::from(basis.values[k]) - v).abs() <= 1e-7 * (1.0 + v.abs()));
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
    for backend in backends() {
        let bases = backend
            .bases(&panels, &regions, SurfaceSpec::default())
            .unwrap();
        let products = backend.influence(&h, &bases).unwrap();
        for (region, g) in regions.iter().zip(&products) {
            let spline =
                SplineSurface::new(*region, SurfaceSpec::default(), panels.span_m).unwrap();
            let direct = AffineModel::new(&setup, &point, spline, panels.clone()).unwrap();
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
