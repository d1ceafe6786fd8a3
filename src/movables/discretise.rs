//! From a continuous movable to K rigid movables and what that costs: for each K the optimal
//! K-segment fit of each part's spanwise distribution ([`super::discrete::fit`]), the downwash of
//! those rigid segments on the region's panels, and the re-trim of the same case with it. Each
//! rigid movable is reported with its extent, its mean chord and its equivalent deflection: a
//! constant downwash `w` on a panel rotated about its hinge line is `w = delta cos(Lambda_h)`
//! (the steady part of paper Eq. 7), so `delta = w / cos(Lambda_h)` with the mean hinge slope
//! of the region's panels.

use super::discrete::{Fit, SpanwiseSample, fit, segment_row_downwash, spanwise_samples};
use super::hinge::{self, HingeLoad};
use super::movable::Movable;
use super::surfaces::MovableDownwash;
use crate::trim::downwash::hinge_slope;
use crate::trim::{FlightPointSetup, Manoeuvre, TrimError, TrimResult, TrimSetup, trim_with};
use serde::Serialize;

/// What a trimmed state with a movable gives.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MovableTrim {
    pub alpha_deg: f64,
    /// Starboard root bending moment [N m].
    pub root_bending_moment_nm: f64,
    /// `M_beta`, paper Eq. 12 [N m].
    pub hinge_moment_total: f64,
    pub p_deg_s: f64,
}

/// One rigid movable.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RigidMovable {
    /// Spanwise extent, fractions of the surface's span.
    pub eta: [f64; 2],
    pub y_m: [f64; 2],
    pub chord_fraction: f64,
    /// Mean movable chord over its strips [m].
    pub chord_m: f64,
    pub w: f64,
    pub deflection_deg: f64,
}

/// The rigid movables of each part of the movable (`None` where the movable has no such part).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct RigidParts {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flap: Option<Vec<RigidMovable>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub aileron: Option<Vec<RigidMovable>>,
}

/// K rigid movables per part, re-trimmed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Discrete {
    pub k: usize,
    /// Sum over the parts of the weighted squared error of the fit.
    pub fit_squared_error: f64,
    #[serde(flatten)]
    pub trim: MovableTrim,
    pub movables: RigidParts,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Discretisation {
    pub continuous: MovableTrim,
    pub discrete: Vec<Discrete>,
}

/// Trims `movable` and reads off what [`MovableTrim`] reports, its hinge moment under `load`.
pub fn evaluate(
    setup: &TrimSetup,
    point: &FlightPointSetup,
    manoeuvre: Manoeuvre,
    movable: &Movable,
    load: HingeLoad,
) -> Result<(TrimResult, MovableTrim), TrimError> {
    let extra = movable.outputs(setup, point);
    let result = trim_with(setup, point, manoeuvre, Some(&extra))?;
    let summary = MovableTrim {
        alpha_deg: result.alpha_deg,
        root_bending_moment_nm: result.section_loads.first().map_or(0.0, |l| l.mx),
        hinge_moment_total: hinge::total(&movable.hinge_moments(setup, &result, load, &extra)),
        p_deg_s: result.p_deg_s,
    };
    Ok((result, summary))
}

/// The continuous movable and its K = 1..=`k_max` rigid discretisations, each re-trimmed in the
/// same case, hinge moments under `load`. `k_max` must not exceed [`Movable::n_strips`].
pub fn discretise(
    setup: &TrimSetup,
    point: &FlightPointSetup,
    manoeuvre: Manoeuvre,
    movable: &Movable,
    k_max: usize,
    load: HingeLoad,
) -> Result<Discretisation, TrimError> {
    assert!(
        (1..=movable.n_strips()).contains(&k_max),
        "1 <= K <= strips, checked by the caller"
    );
    let (_, continuous) = evaluate(setup, point, manoeuvre, movable, load)?;
    let lattice = setup.lattice();
    let areas: Vec<f64> = lattice.panels.iter().map(|p| p.area).collect();
    let slopes: Vec<f64> = movable
        .basis
        .rows
        .iter()
        .map(|r| hinge_slope(&lattice.panels[r.panel]))
        .collect();
    let mean_hinge_slope = slopes.iter().sum::<f64>() / slopes.len() as f64;
    let parts = [&movable.nets.flap, &movable.nets.aileron].map(|net| {
        net.as_ref().map(|net| {
            let rows = movable.basis.row_downwash(net);
            spanwise_samples(&movable.basis, &movable.panels, &areas, &rows)
        })
    });
    let mut discrete = Vec::with_capacity(k_max);
    for k in 1..=k_max {
        let fits = parts.each_ref().map(|samples| {
            samples.as_ref().map(|samples| {
                let best = fit(samples, k);
                let rows = segment_row_downwash(&movable.basis, &movable.panels, samples, &best);
                (samples, best, rows)
            })
        });
        let [flap, aileron] = &fits;
        let downwash = MovableDownwash::from_rows(
            &movable.basis,
            &movable.panels,
            flap.as_ref().map(|(_, _, rows)| rows.as_slice()),
            aileron.as_ref().map(|(_, _, rows)| rows.as_slice()),
        );
        let (_, trim) = evaluate(
            setup,
            point,
            manoeuvre,
            &movable.with_downwash(downwash),
            load,
        )?;
        let rigid = |part: &Option<(&Vec<SpanwiseSample>, Fit, Vec<f64>)>| {
            part.as_ref()
                .map(|(samples, best, _)| rigid_movables(movable, samples, best, mean_hinge_slope))
        };
        discrete.push(Discrete {
            k,
            fit_squared_error: fits.iter().flatten().map(|(_, f, _)| f.squared_error).sum(),
            trim,
            movables: RigidParts {
                flap: rigid(flap),
                aileron: rigid(aileron),
            },
        });
    }
    Ok(Discretisation {
        continuous,
        discrete,
    })
}

fn rigid_movables(
    movable: &Movable,
    samples: &[SpanwiseSample],
    fit: &Fit,
    mean_hinge_slope: f64,
) -> Vec<RigidMovable> {
    let span = movable.panels.span_m;
    let c_mov = movable.region.c_mov;
    fit.segments
        .iter()
        .map(|segment| {
            let strips = &samples[segment.first..segment.end];
            let chord_m = strips
                .iter()
                .map(|s| c_mov * movable.panels.strips[s.strip].chord)
                .sum::<f64>()
                / strips.len() as f64;
            RigidMovable {
                eta: segment.eta,
                y_m: [segment.eta[0] * span, segment.eta[1] * span],
                chord_fraction: c_mov,
                chord_m,
                w: segment.w,
                deflection_deg: (segment.w / mean_hinge_slope).to_degrees(),
            }
        })
        .collect()
}
