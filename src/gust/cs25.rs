//! The discrete design gusts of CS-25.341(a) (EASA Certification Specifications for Large
//! Aeroplanes), as published:
//!
//! - (2) the gust shape `U = U_ds / 2 (1 - cos(pi s / H))` for `0 <= s <= 2H`, with `s` the
//!   distance penetrated into the gust and `H` the gust gradient;
//! - (3) `H` from 9 m to 107 m (30 to 350 ft);
//! - (4) the design gust velocity `U_ds = U_ref F_g (H / 107)^(1/6)`, in equivalent airspeed;
//! - (5) the reference gust velocity at `V_C`: 17.07 m/s EAS at sea level, reduced linearly to
//!   13.41 m/s at 4572 m (15000 ft), then linearly to 6.36 m/s at 18288 m (60000 ft); at `V_D`
//!   half of these. Above 18288 m the rule is silent; the velocity is held at 6.36 m/s there;
//! - (6) the flight profile alleviation factor `F_g = (F_gz + F_gm) / 2` at sea level,
//!   increasing linearly to 1 at the maximum operating altitude `Z_mo`, with
//!   `F_gz = 1 - Z_mo / 76200 m` and `F_gm = sqrt(R2 tan(pi R1 / 4))`,
//!   `R1 = MLW / MTOW`, `R2 = MZFW / MTOW`.
//!
//! Velocities become true airspeed through the density ratio: `U_TAS = U_EAS sqrt(rho_0 / rho)`,
//! with `rho_0 = 1.225 kg/m^3` (ISA sea level) and `rho` the flight point's own, `2 q / V^2`.

use crate::model::{Aircraft, FlightPoint, GustData};

/// The shortest and longest gust gradients [m] (CS-25.341(a)(3)).
pub const GRADIENT_MIN_M: f64 = 9.0;
pub const GRADIENT_MAX_M: f64 = 107.0;

/// ISA sea-level density [kg/m^3], the reference of equivalent airspeed.
pub const SEA_LEVEL_DENSITY: f64 = 1.225;

/// The altitude [m] above which `F_gz` would be negative (CS-25.341(a)(6)).
const F_GZ_ALTITUDE_M: f64 = 76_200.0;

/// The reference gust velocity's published points: altitude [m], `U_ref` at `V_C` [m/s EAS].
const REFERENCE_VELOCITY: [(f64, f64); 3] = [(0.0, 17.07), (4_572.0, 13.41), (18_288.0, 6.36)];

pub use crate::model::DesignSpeed;

/// `U_ref` [m/s EAS] at `altitude_m` (CS-25.341(a)(5)); below sea level, the sea-level value.
pub fn reference_velocity_eas(altitude_m: f64, speed: DesignSpeed) -> f64 {
    let [(z0, u0), (z1, u1), (z2, u2)] = REFERENCE_VELOCITY;
    let at_cruise = if altitude_m <= z0 {
        u0
    } else if altitude_m <= z1 {
        u0 + (u1 - u0) * (altitude_m - z0) / (z1 - z0)
    } else if altitude_m <= z2 {
        u1 + (u2 - u1) * (altitude_m - z1) / (z2 - z1)
    } else {
        u2
    };
    match speed {
        DesignSpeed::Cruise => at_cruise,
        DesignSpeed::Dive => 0.5 * at_cruise,
    }
}

/// `F_g` at `altitude_m` for an aircraft of maximum take-off mass `mtow_kg`
/// (CS-25.341(a)(6)); 1 at and above `Z_mo`.
pub fn alleviation_factor(data: &GustData, mtow_kg: f64, altitude_m: f64) -> f64 {
    let r1 = data.max_landing_mass / mtow_kg;
    let r2 = data.max_zero_fuel_mass / mtow_kg;
    let f_gm = (r2 * (std::f64::consts::FRAC_PI_4 * r1).tan()).sqrt();
    let f_gz = 1.0 - data.max_operating_altitude_m / F_GZ_ALTITUDE_M;
    let at_sea_level = 0.5 * (f_gz + f_gm);
    let share = (altitude_m / data.max_operating_altitude_m).clamp(0.0, 1.0);
    at_sea_level + (1.0 - at_sea_level) * share
}

/// `U_ds = U_ref F_g (H / 107)^(1/6)` [m/s EAS] (CS-25.341(a)(4)).
pub fn design_velocity_eas(reference_eas: f64, alleviation: f64, gradient_m: f64) -> f64 {
    reference_eas * alleviation * (gradient_m / GRADIENT_MAX_M).powf(1.0 / 6.0)
}

/// A gust gradient outside CS-25's range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GustError {
    #[error("must be from {GRADIENT_MIN_M} to {GRADIENT_MAX_M} m (CS-25.341(a)(3))")]
    Gradient,
    #[error(
        "the aircraft has no [gust] table (max_landing_mass, max_zero_fuel_mass, max_operating_altitude_m)"
    )]
    NoGustData,
    #[error("the aircraft has no [mass] table (the maximum take-off mass)")]
    NoMass,
}

/// One `1 - cos` gust met at a flight point: its gradient, its sign (+1 up, -1 down) and its
/// design velocity in true airspeed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteGust {
    pub gradient_m: f64,
    pub sign: f64,
    /// `U_ds` in equivalent airspeed [m/s], and in true airspeed at the flight point.
    pub design_eas_m_s: f64,
    pub design_tas_m_s: f64,
}

impl DiscreteGust {
    /// The gust of gradient `gradient_m` and `sign` at flight point `point` of `aircraft`, met
    /// at the point's design speed (`V_C` unless the model says `V_D`).
    pub fn at(
        aircraft: &Aircraft,
        point: &FlightPoint,
        gradient_m: f64,
        sign: f64,
    ) -> Result<Self, GustError> {
        if !(GRADIENT_MIN_M..=GRADIENT_MAX_M).contains(&gradient_m) {
            return Err(GustError::Gradient);
        }
        let data = aircraft.gust.as_ref().ok_or(GustError::NoGustData)?;
        let mass = aircraft.mass.as_ref().ok_or(GustError::NoMass)?;
        let reference = reference_velocity_eas(point.altitude_m, point.design_speed);
        let alleviation = alleviation_factor(data, mass.total, point.altitude_m);
        let design_eas_m_s = design_velocity_eas(reference, alleviation, gradient_m);
        Ok(Self {
            gradient_m,
            sign: sign.signum(),
            design_eas_m_s,
            design_tas_m_s: design_eas_m_s * (SEA_LEVEL_DENSITY / density(point)).sqrt(),
        })
    }

    /// The vertical gust velocity [m/s TAS, up positive] at `s` metres into the gust
    /// (CS-25.341(a)(2)); 0 before it and after `2H`.
    pub fn velocity_at(&self, s: f64) -> f64 {
        if (0.0..=2.0 * self.gradient_m).contains(&s) {
            let shape = 0.5 * (1.0 - (std::f64::consts::PI * s / self.gradient_m).cos());
            self.sign * self.design_tas_m_s * shape
        } else {
            0.0
        }
    }

    /// The distance over which the gust acts [m].
    pub fn length_m(&self) -> f64 {
        2.0 * self.gradient_m
    }
}

/// The flight point's density [kg/m^3] from its own dynamic pressure and speed, or, at Mach 0
/// (where `q` says nothing about it), the ISA density at its altitude.
pub fn density(point: &FlightPoint) -> f64 {
    let v = point.speed_m_s();
    if v > 0.0 {
        2.0 * point.q_pa / (v * v)
    } else {
        isa_density(point.altitude_m)
    }
}

/// The ISA density [kg/m^3] (ICAO Doc 7488): `rho_0 (T / T_0)^(g / (R L) - 1)` in the
/// troposphere (T = 288.15 K - 6.5 K/km), then `exp(-g (h - 11 km) / (R T_11))` above it.
pub fn isa_density(altitude_m: f64) -> f64 {
    const G: f64 = 9.806_65;
    const GAS: f64 = 287.052_87;
    const LAPSE: f64 = 0.0065;
    const T0: f64 = 288.15;
    let exponent = G / (GAS * LAPSE) - 1.0;
    let troposphere = |h: f64| SEA_LEVEL_DENSITY * ((T0 - LAPSE * h) / T0).powf(exponent);
    if altitude_m <= 11_000.0 {
        troposphere(altitude_m)
    } else {
        let t11 = T0 - LAPSE * 11_000.0;
        troposphere(11_000.0) * (-G * (altitude_m - 11_000.0) / (GAS * t11)).exp()
    }
}
