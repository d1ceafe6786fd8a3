//! The roll (HQ) nets of chosen layouts, solved again as the exact stage solves them (Eqs.
//! 11-12 in two stages), for the figures that show a layout's two nets: the journal keeps only
//! a row's MLA net, which is what resuming and merging need.

use super::{Row, SWEEP_ENGINE, context};
use crate::movables::{SplineSurface, SurfaceSpec};
use crate::optimise::outcome::{HqState, hq_state};
use crate::optimise::study::solve_hq;
use crate::optimise::{AffineModel, OptimiseError};
use crate::sweep::spec::LoadedSweep;
use rayon::prelude::*;

/// The HQ roll of each row's layout at its flight point, or `None` where its HQ program has no
/// optimum. One set-up of the sweep's aircraft serves all rows.
pub fn roll_states(
    sweep: &LoadedSweep,
    rows: &[&Row],
) -> Result<Vec<Option<HqState>>, OptimiseError> {
    let (context, points) = context(sweep)?;
    let roll_rate_rad_s = sweep.spec.hq.roll_rate_deg_s.to_radians();
    rows.par_iter()
        .map(|row| {
            let point = &points[row.flight_point - 1];
            let spline =
                SplineSurface::new(row.region, SurfaceSpec::default(), context.panels.span_m)?;
            let model = AffineModel::new(&context.setup, point, spline, context.panels.clone())?
                .with_hinge_load(sweep.spec.hinge_load);
            let (hq, index, _) = solve_hq(
                &model,
                &context.limits,
                roll_rate_rad_s,
                sweep.chordwise,
                &context.envelope,
                SWEEP_ENGINE,
                |_, _, _| {},
            )?;
            Ok(hq.is_optimal().then(|| hq_state(&model, &index, &hq.x)))
        })
        .collect()
}
