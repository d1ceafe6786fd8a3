//! A realisable gust load alleviation law (issue 21, §2): the movable's downwash follows the
//! measured load-factor increment at the CG through a first-order lag,
//!
//! `u_g(s) = -K shape_g / (1 + tau s) dn_z(s)`,
//!
//! two parameters (`K`, `tau`) and a fixed spanwise shape: each station's share is its steady
//! root-bending-moment effectiveness (the flexible aircraft's RBM per unit downwash at fixed
//! incidence), scaled to a largest magnitude of 1, so that every station moves the way that
//! unloads the root, in proportion to how well it does.
//!
//! **Closed loop.** The law is linear and time-invariant, so the loop closes per frequency on
//! the open-loop transfer functions of [`super::response`]: `dn_z = T_nz,gust W / (1 - L)`,
//! `L = C sum_g shape_g T_nz,g`, `C = -K / (1 + i omega tau)`; every other channel follows by
//! linearity. A law is kept only when its loop is stable at the flight point's speed, by two
//! tests that see different things:
//! - **Nyquist.** The open loop is stable at the flight point (its gust response is causal),
//!   so the closed loop is stable exactly when the return difference `1 - L(i omega)` does not
//!   wind around the origin over the frequency axis ([`encirclements`]). This sees every mode
//!   the loop reaches, whether a gust excites it or not: a law that destabilises a 13 Hz wing
//!   mode, which a 50 m gust hardly excites, fails here (found on the reference aircraft once
//!   its sections had torsional inertia; the p-k sweep with the law in the loop,
//!   `optimise::gla_flutter`, agreed). The law must also keep the disk margin
//!   [`DISK_MARGIN`]: `|1 - L|` at least 0.5 at every bin.
//! - **Causality.** The periodic window turns an unstable loop into a response before the gust
//!   arrives (the growing part, run backwards); a law is refused when the last eighth of the
//!   window (the time just before arrival) holds more than 1e-2 of a history's spread. It
//!   sees only what the gust excites and the command and RBM show.
//!
//! **Limits.** A law is admissible when, for every gust of the study, each station's downwash
//! stays within its C_defl interval (the HQ budgets of Eq. 16) and changes at most at the
//! actuator's rate, at every sample: the same limits as the bound's schedules, with no
//! saturation (which would make the law nonlinear).
//!
//! **Tuning.** For each lag of [`LAGS_S`], the largest admissible gain is found by bisection in
//! `log K`; then gains from a tenth of it up to it are tried, and the law with the least worst
//! peak `|RBM|` over the study's gusts is kept. Peaks are over the same samples as the bound's.

use super::response::{DN_Z, TransferFunctions, gust_spectrum};
use faer::c64;

/// The lags tried [s].
pub const LAGS_S: [f64; 5] = [0.02, 0.05, 0.1, 0.2, 0.4];

/// Bisection steps for the largest admissible gain, and the gains tried below it.
const BISECTIONS: usize = 10;
const GAIN_FRACTIONS: [f64; 7] = [0.1, 0.2, 0.35, 0.5, 0.65, 0.8, 1.0];

/// The largest gain searched [downwash per unit load factor].
const GAIN_MAX: f64 = 10.0;

/// The least distance of the return difference `1 - L(i omega)` from the origin a law must
/// keep: a disk margin of 0.5 lets the loop's gain change by -3.5 to +6 dB, or its phase by 29
/// deg, without instability (6 dB being MIL-F-9490D's gain margin for flight controls). Without
/// it the tuner, which takes the largest admissible gain's best fraction, keeps laws at the
/// edge of stability at the flight point's speed.
pub const DISK_MARGIN: f64 = 0.5;

/// The fraction of a history's spread allowed before the gust arrives.
const CAUSALITY: f64 = 1e-2;

/// A load-factor feedback law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Law {
    pub gain: f64,
    pub lag_s: f64,
}

/// What a law gives in one gust.
#[derive(Debug, Clone, PartialEq)]
pub struct LawResponse {
    /// The peak RBM: 1 g plus the largest `|dRBM|` over the samples, in the gust's direction
    /// (as the bound's) [N m].
    pub peak_rbm_nm: f64,
    pub rbm_nm: Vec<f64>,
    /// `u[g][s]`.
    pub downwash: Vec<Vec<f64>>,
    pub dt_s: f64,
    /// Whether the response is causal (quiet before the gust arrives).
    pub causal: bool,
    /// Whether the loop is stable by Nyquist's criterion on its return difference, with the
    /// disk margin [`DISK_MARGIN`] (module docs).
    pub stable: bool,
}

/// How many times `1 - L(i omega)`, sampled from `omega = 0` up, winds clockwise around the
/// origin over the whole axis: by Nyquist's criterion, the closed loop's roots in the right
/// half plane when the open loop has none. It is twice the phase change over the positive
/// half, which conjugate symmetry gives; a sample step of the phase is taken as its principal value, so the bins must resolve
/// every resonance, which the window's 1/32 Hz spacing does for the damped modes). The loop is
/// taken to be closed beyond the last bin (`|L| < 1` there: the law's lag rolls it off).
pub fn encirclements(return_difference: &[c64]) -> i64 {
    let turned: f64 = return_difference
        .windows(2)
        .map(|w| (w[1] / w[0]).arg())
        .sum();
    (-2.0 * turned / std::f64::consts::TAU).round() as i64
}

/// The gusts and limits a law is tuned for.
pub struct Tuning<'a> {
    pub transfer: &'a TransferFunctions,
    /// Per station, the law's spanwise share.
    pub shape: Vec<f64>,
    /// Per station, the C_defl interval.
    pub budgets: Vec<[f64; 2]>,
    pub rate_per_s: f64,
    pub rbm_channel: usize,
    pub rbm_one_g: f64,
    /// `(gradient [m], signed design velocity [m/s])`.
    pub gusts: Vec<(f64, f64)>,
}

impl Tuning<'_> {
    /// The closed-loop response of `law` in the gust `(gradient, amplitude)`.
    pub fn respond(&self, law: Law, gradient_m: f64, amplitude_m_s: f64) -> LawResponse {
        let t = self.transfer;
        let (samples, dt) = t.grid(gradient_m);
        let duration = 2.0 * gradient_m / t.speed_m_s;
        let n_bins = t.omega.len();
        let mut command = vec![c64::new(0.0, 0.0); n_bins];
        let mut rbm = vec![c64::new(0.0, 0.0); n_bins];
        let mut return_difference = Vec::with_capacity(n_bins);
        for b in 0..n_bins {
            let w = t.omega[b];
            let gust = gust_spectrum(w, duration, amplitude_m_s);
            let c = c64::new(-law.gain, 0.0) / c64::new(1.0, w * law.lag_s);
            let loop_nz: c64 = (0..t.n_controls())
                .map(|g| t.control_at(g, DN_Z, b) * self.shape[g])
                .sum::<c64>()
                * c;
            return_difference.push(c64::new(1.0, 0.0) - loop_nz);
            let nz = t.at(DN_Z, b) * gust / return_difference[b];
            command[b] = c * nz;
            let controlled: c64 = (0..t.n_controls())
                .map(|g| t.control_at(g, self.rbm_channel, b) * self.shape[g])
                .sum();
            rbm[b] = t.at(self.rbm_channel, b) * gust + controlled * command[b];
        }
        let signal = super::response::synthesise(samples, t.window_s, &command);
        let rbm_increment = super::response::synthesise(samples, t.window_s, &rbm);
        let before = samples - samples / 8;
        // The spread, not the value: a free aircraft's load factor keeps a constant offset
        // over the window (its vertical speed changes in the gust), which is no instability.
        let spread = |y: &[f64]| {
            let (lo, hi) = y
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                    (l.min(*v), h.max(*v))
                });
            hi - lo
        };
        let quiet = |y: &[f64]| spread(&y[before..]) <= CAUSALITY * spread(y);
        let causal = quiet(&signal) && quiet(&rbm_increment);
        let disk_margin = return_difference
            .iter()
            .fold(f64::INFINITY, |m, d| m.min(d.norm()));
        let stable = encirclements(&return_difference) == 0 && disk_margin >= DISK_MARGIN;
        let increment =
            amplitude_m_s.signum() * rbm_increment.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let rbm_nm: Vec<f64> = rbm_increment.iter().map(|v| v + self.rbm_one_g).collect();
        LawResponse {
            peak_rbm_nm: self.rbm_one_g + increment,
            rbm_nm,
            downwash: self
                .shape
                .iter()
                .map(|s| signal.iter().map(|v| v * s).collect())
                .collect(),
            dt_s: dt,
            causal,
            stable,
        }
    }

    /// Whether a response keeps every station within its budget and rate.
    fn admissible(&self, response: &LawResponse) -> bool {
        response.causal
            && response.stable
            && response
                .downwash
                .iter()
                .zip(&self.budgets)
                .all(|(u, [lo, hi])| {
                    let step = self.rate_per_s * response.dt_s * (1.0 + 1e-9);
                    u.iter().all(|v| *v >= lo - 1e-12 && *v <= hi + 1e-12)
                        && u.windows(2).all(|w| (w[1] - w[0]).abs() <= step)
                })
    }

    /// The worst peak RBM increment `|dRBM|` of `law` over the gusts, when it is admissible
    /// in all.
    pub fn worst(&self, law: Law) -> Option<f64> {
        let mut worst: f64 = 0.0;
        for &(h, a) in &self.gusts {
            let r = self.respond(law, h, a);
            if !self.admissible(&r) {
                return None;
            }
            worst = worst.max((r.peak_rbm_nm - self.rbm_one_g).abs());
        }
        Some(worst)
    }

    /// The tuned law (module docs) and its worst peak; `None` when no gain is admissible.
    pub fn tune(&self) -> Option<(Law, f64)> {
        let mut best: Option<(Law, f64)> = None;
        for lag_s in LAGS_S {
            let law = |gain| Law { gain, lag_s };
            let mut admissible = GAIN_MAX * 1e-4;
            if self.worst(law(admissible)).is_none() {
                continue;
            }
            let mut refused = GAIN_MAX;
            if self.worst(law(refused)).is_some() {
                admissible = refused;
            } else {
                for _ in 0..BISECTIONS {
                    let mid = (admissible * refused).sqrt();
                    if self.worst(law(mid)).is_some() {
                        admissible = mid;
                    } else {
                        refused = mid;
                    }
                }
            }
            for fraction in GAIN_FRACTIONS {
                let candidate = law(admissible * fraction);
                if let Some(w) = self.worst(candidate)
                    && best.is_none_or(|(_, b)| w < b)
                {
                    best = Some((candidate, w));
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `L(s) = -K / (1 + s)^3` closes to `(1 + s)^3 + K = 0`, which Routh-Hurwitz says is
    /// stable exactly for `K < 8` (`3 * 3 > 1 + K`); past it a pair of roots crosses into the
    /// right half plane, which the return difference winds around twice.
    #[test]
    fn the_return_difference_winds_around_the_origin_exactly_when_routh_hurwitz_says_unstable() {
        let winding = |gain: f64| {
            let return_difference: Vec<c64> = (0..200_000)
                .map(|b| {
                    let s = c64::new(0.0, 1e-3 * b as f64);
                    let lag = c64::new(1.0, 0.0) + s;
                    c64::new(1.0, 0.0) + gain / (lag * lag * lag)
                })
                .collect();
            encirclements(&return_difference)
        };
        for gain in [0.5, 4.0, 7.9] {
            assert_eq!(winding(gain), 0, "K = {gain}");
        }
        for gain in [8.1, 20.0, 100.0] {
            assert_eq!(winding(gain), 2, "K = {gain}");
        }
    }
}
