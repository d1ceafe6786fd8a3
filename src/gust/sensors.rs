//! The sensors a gust load alleviation controller may read (issue 34, §1), as linear functions
//! of the generalised coordinates of [`super::modal`] and of the gust.
//!
//! - `nz_cg`: the vertical load-factor increment at the CG, `-omega^2 h / g` (the history
//!   channel [`super::response::DN_Z`]).
//! - `nz_wing:ETA`: the vertical load-factor increment of the beam at span fraction `ETA`
//!   (linear between its nodes): the fuselage's rigid motion there plus the deformation.
//! - `vane:X`: an angle-of-attack vane at body `x = X` m on the fuselage's axis, `alpha =
//!   theta + (w_gust(X, t) - dz/dt) / U` with `z = h - theta (X - x_cg)` [rad]. Ahead of the
//!   foremost collocation point the gust reaches it `(x_0 - X) / U` before the wing: its
//!   preview. The wing's own upwash at the vane is left out (the boom of a real vane puts it
//!   out of most of it, and what remains is a calibration factor on the same signal).
//!
//! Each sensor's transfer function at `omega` is `sum_m xi_m (d_m + i omega v_m - omega^2 a_m)`
//! plus, for the vane, the gust's own `exp(-i omega (X - x_0) / U) / U` per unit `W(omega)`
//! ([`SensorRow`]); [`super::response::TransferFunctions::with_sensors`] evaluates it.

use super::modal::ModalModel;
use crate::model::STANDARD_GRAVITY;

/// A sensor, as the spec names it (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sensor {
    NzCg,
    NzWing { eta: f64 },
    Vane { x_m: f64 },
}

impl std::fmt::Display for Sensor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NzCg => f.write_str("nz_cg"),
            Self::NzWing { eta } => write!(f, "nz_wing:{eta}"),
            Self::Vane { x_m } => write!(f, "vane:{x_m}"),
        }
    }
}

impl std::str::FromStr for Sensor {
    type Err = String;

    /// `"nz_cg"`, `"nz_wing:ETA"` with `0 <= ETA <= 1`, or `"vane:X"` with `X` in metres.
    fn from_str(text: &str) -> Result<Self, String> {
        let number = |value: &str, what: &str| -> Result<f64, String> {
            value
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("`{text}`: {what} `{value}` is not a number"))
        };
        match text.trim().split_once(':') {
            None if text.trim() == "nz_cg" => Ok(Self::NzCg),
            Some(("nz_wing", eta)) => {
                let eta = number(eta, "the span fraction")?;
                if (0.0..=1.0).contains(&eta) {
                    Ok(Self::NzWing { eta })
                } else {
                    Err(format!(
                        "`{text}`: the span fraction {eta} is outside 0 to 1"
                    ))
                }
            }
            Some(("vane", x)) => Ok(Self::Vane {
                x_m: number(x, "the body x")?,
            }),
            _ => Err(format!(
                "`{text}` is not a sensor: use \"nz_cg\", \"nz_wing:ETA\" (ETA a fraction of \
                 the semi-span) or \"vane:X\" (X the body x in metres)"
            )),
        }
    }
}

/// One sensor as a linear function of the coordinates (module docs): per coordinate, the
/// coefficients of the displacement `d`, of the velocity `v` and of the acceleration `a`, and,
/// for a vane, its body x where it sees the gust.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorRow {
    pub displacement: Vec<f64>,
    pub velocity: Vec<f64>,
    pub acceleration: Vec<f64>,
    pub gust_at_x_m: Option<f64>,
}

impl Sensor {
    /// This sensor on `modal`'s coordinates at speed `speed_m_s`.
    ///
    /// # Errors
    /// A wing accelerometer on a model without a beam.
    pub fn row(&self, modal: &ModalModel, speed_m_s: f64) -> Result<SensorRow, String> {
        let n = modal.len();
        let zero = vec![0.0; n];
        Ok(match *self {
            Self::NzCg => SensorRow {
                displacement: zero.clone(),
                velocity: zero,
                acceleration: modal.plunge.iter().map(|h| h / STANDARD_GRAVITY).collect(),
                gust_at_x_m: None,
            },
            Self::NzWing { eta } => {
                let etas = &modal.node_eta;
                if etas.len() < 2 {
                    return Err(format!(
                        "sensor `{self}` needs the wing's beam ([structure]); this model has none"
                    ));
                }
                let i = etas
                    .windows(2)
                    .position(|w| eta <= w[1])
                    .unwrap_or(etas.len() - 2);
                let t = ((eta - etas[i]) / (etas[i + 1] - etas[i])).clamp(0.0, 1.0);
                SensorRow {
                    displacement: zero.clone(),
                    velocity: zero,
                    acceleration: (0..n)
                        .map(|m| {
                            ((1.0 - t) * modal.node_heave[(i, m)]
                                + t * modal.node_heave[(i + 1, m)])
                                / STANDARD_GRAVITY
                        })
                        .collect(),
                    gust_at_x_m: None,
                }
            }
            Self::Vane { x_m } => {
                let arm = x_m - modal.cg_x_m;
                SensorRow {
                    displacement: modal.pitch.clone(),
                    velocity: (0..n)
                        .map(|m| -(modal.plunge[m] - modal.pitch[m] * arm) / speed_m_s)
                        .collect(),
                    acceleration: zero,
                    gust_at_x_m: Some(x_m),
                }
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sensors_read_back_as_written() {
        for text in ["nz_cg", "nz_wing:0.75", "vane:-4.5"] {
            let sensor: Sensor = text.parse().expect("a sensor");
            assert_eq!(sensor.to_string(), text);
        }
    }

    #[test]
    fn a_bad_sensor_is_named() {
        let err = "nz_wing:1.5".parse::<Sensor>().unwrap_err();
        assert!(err.contains("1.5") && err.contains("0 to 1"), "{err}");
        let err = "pitot".parse::<Sensor>().unwrap_err();
        assert!(err.contains("`pitot`") && err.contains("vane:X"), "{err}");
        let err = "vane:ahead".parse::<Sensor>().unwrap_err();
        assert!(err.contains("`ahead`"), "{err}");
    }
}
