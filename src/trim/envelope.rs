//! Limit loads: the envelope (minimum and maximum per station and component) of the section loads
//! of both wings over the manoeuvres of the paper's Table 5 at every flight point of the model
//! (its Table 2), for the clean aircraft with its reference aileron.

use super::TrimError;
use super::manoeuvre::Manoeuvre;
use super::setup::TrimSetup;
use super::solve::trim;
use serde::Serialize;

/// One bound with the case that sets it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Bound {
    pub value: f64,
    /// `M1b@3`: manoeuvre and 1-based flight point.
    pub case: String,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnvelopeStation {
    pub eta: f64,
    /// Starboard position of the station [m].
    pub y: f64,
    /// `[min, max]` of Fz, Mx and My.
    pub fz: [Bound; 2],
    pub mx: [Bound; 2],
    pub my: [Bound; 2],
}

/// The envelope over Table 5 x all flight points; `progress` is told after each flight point.
pub fn limit_loads(
    setup: &TrimSetup,
    mut progress: impl FnMut(usize, usize),
) -> Result<Vec<EnvelopeStation>, TrimError> {
    let mut envelope: Vec<EnvelopeStation> = Vec::new();
    let n = setup.aircraft.flight_points.len();
    if n == 0 {
        return Err(TrimError::NoFlightPoint(0));
    }
    for index in 0..n {
        let point = setup.flight_point(index)?;
        for manoeuvre in Manoeuvre::TABLE_5 {
            let result = trim(setup, &point, manoeuvre)?;
            let case = format!("{}@{}", manoeuvre.id(), index + 1);
            let stations_per_side = result
                .section_loads
                .iter()
                .filter(|l| l.side == crate::geometry::Side::Right)
                .count();
            if envelope.is_empty() {
                envelope = result.section_loads[..stations_per_side]
                    .iter()
                    .map(|l| {
                        let pair = |v: f64| {
                            [
                                Bound {
                                    value: v,
                                    case: case.clone(),
                                },
                                Bound {
                                    value: v,
                                    case: case.clone(),
                                },
                            ]
                        };
                        EnvelopeStation {
                            eta: l.eta,
                            y: l.y,
                            fz: pair(l.fz),
                            mx: pair(l.mx),
                            my: pair(l.my),
                        }
                    })
                    .collect();
            }
            for (s, load) in result.section_loads.iter().enumerate() {
                let station = &mut envelope[s % stations_per_side];
                for (bounds, value) in [
                    (&mut station.fz, load.fz),
                    (&mut station.mx, load.mx),
                    (&mut station.my, load.my),
                ] {
                    if value < bounds[0].value {
                        bounds[0] = Bound {
                            value,
                            case: case.clone(),
                        };
                    }
                    if value > bounds[1].value {
                        bounds[1] = Bound {
                            value,
                            case: case.clone(),
                        };
                    }
                }
            }
        }
        progress(index + 1, n);
    }
    Ok(envelope)
}
