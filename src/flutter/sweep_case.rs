//! One sweep as `downwash flutter` asks for it: matched in Mach only (Nastran's PK: one Mach
//! number's tables and one density at every speed, [`sweep_at`]) or a matched point (every
//! speed at one ISA altitude, its density and the Mach number `U / a`, [`matched_sweep_at`]),
//! with the Mach numbers of the tables it used.

use super::{
    FlutterAnalysis, FlutterModel, FlutterModelError, MATCHED_MACH_STEP, matched_sweep_at, sweep_at,
};
use crate::aeroelastic::FlexibleAircraft;
use crate::gust::modal::Freedom;
use crate::model::Mass;

/// How a sweep's speeds are flown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Matching {
    /// One Mach number's tables and one density at every speed.
    MachOnly { mach: f64, density_kg_m3: f64 },
    /// Every speed at one ISA altitude, with tables every [`MATCHED_MACH_STEP`] in Mach.
    Matched { altitude_m: f64 },
}

/// The sweep of `freedom` (elastic modes up to `max_frequency_hz`) over `speeds_m_s`: its
/// model, the Mach numbers of its tables (the model's first) and its analysis.
pub fn sweep(
    (flexible, mass, c_ref): (&FlexibleAircraft, Option<&Mass>, f64),
    matching: Matching,
    freedom: Freedom,
    max_frequency_hz: f64,
    speeds_m_s: &[f64],
) -> Result<(FlutterModel, Vec<f64>, FlutterAnalysis), FlutterModelError> {
    match matching {
        Matching::Matched { altitude_m } => {
            let (model, more, analysis) = matched_sweep_at(
                flexible,
                mass,
                c_ref,
                altitude_m,
                freedom,
                max_frequency_hz,
                speeds_m_s,
                MATCHED_MACH_STEP,
            )?;
            let machs = std::iter::once(model.mach)
                .chain(more.iter().map(|(m, _)| *m))
                .collect();
            Ok((model, machs, analysis))
        }
        Matching::MachOnly {
            mach,
            density_kg_m3,
        } => {
            let (model, analysis) = sweep_at(
                flexible,
                mass,
                c_ref,
                mach,
                density_kg_m3,
                freedom,
                max_frequency_hz,
                speeds_m_s,
            )?;
            Ok((model, vec![mach], analysis))
        }
    }
}
