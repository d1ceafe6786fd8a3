//! The spectra and their histories: the inverse FFT of one-sided spectra (rustfft,
//! [`synthesise`]), the gust's Fourier transform in closed form ([`gust_spectrum`], module
//! docs of [`super`], "Equations"), and the schedules of the controls, degree-1 B-splines in
//! time, with their hats' spectra ([`Schedule`], [`hat_spectrum`]).

use faer::c64;
use std::f64::consts::{PI, TAU};

/// Histories from one-sided spectra by an inverse FFT: a real signal's spectrum is Hermitian,
/// so bin `b` and bin `samples - b` are conjugates.
pub(super) struct Synthesis {
    fft: std::sync::Arc<dyn rustfft::Fft<f64>>,
    buffer: Vec<rustfft::num_complex::Complex<f64>>,
    pub(super) window_s: f64,
}

impl Synthesis {
    pub(super) fn new(samples: usize, window_s: f64) -> Self {
        let mut planner = rustfft::FftPlanner::<f64>::new();
        Self {
            fft: planner.plan_fft_inverse(samples),
            buffer: vec![rustfft::num_complex::Complex::new(0.0, 0.0); samples],
            window_s,
        }
    }

    /// The history of the spectrum `bin(b)` over bins `0..n_bins` (fewer than half the
    /// samples, as [`TransferFunctions::grid`] makes them).
    pub(super) fn run(&mut self, n_bins: usize, bin: impl Fn(usize) -> c64) -> Vec<f64> {
        let samples = self.buffer.len();
        self.buffer
            .iter_mut()
            .for_each(|v| *v = rustfft::num_complex::Complex::new(0.0, 0.0));
        for b in 0..n_bins {
            let y = bin(b);
            self.buffer[b] = rustfft::num_complex::Complex::new(y.re, y.im);
            if b > 0 {
                self.buffer[samples - b] = rustfft::num_complex::Complex::new(y.re, -y.im);
            }
        }
        self.fft.process(&mut self.buffer);
        self.buffer.iter().map(|v| v.re / self.window_s).collect()
    }
}

/// The history of a one-sided spectrum over the first `spectrum.len()` bins, `samples` long
/// over a window of `window_s`.
pub fn synthesise(samples: usize, window_s: f64, spectrum: &[c64]) -> Vec<f64> {
    Synthesis::new(samples, window_s).run(spectrum.len(), |b| spectrum[b])
}

/// Piecewise-linear control histories on knots shared by every control: linear between the
/// knots and, outside them, back to zero over one more interval of the same length as the
/// first's (or the last's). So knot `k`'s value is the height of a hat rising from `t_{k-1}`
/// and falling to `t_{k+1}`, and a limit on the value or on its rate holds everywhere exactly
/// when it holds at the knots. The knots need not be evenly spaced: the GLA programs put them
/// close while the gust is on the aircraft and further apart after it.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    /// The knots' times, increasing [s].
    pub times_s: Vec<f64>,
    /// `values[control][knot]`.
    pub values: Vec<Vec<f64>>,
}

impl Schedule {
    /// Knot `k`'s distances to its neighbours `[t_k - t_{k-1}, t_{k+1} - t_k]` (at the ends,
    /// the one interval there is taken on both sides).
    pub fn widths(&self, k: usize) -> [f64; 2] {
        let t = &self.times_s;
        let n = t.len();
        if n < 2 {
            return [1.0, 1.0];
        }
        let left = if k == 0 { t[1] - t[0] } else { t[k] - t[k - 1] };
        let right = if k + 1 == n {
            t[n - 1] - t[n - 2]
        } else {
            t[k + 1] - t[k]
        };
        [left, right]
    }

    /// The transform of one control's history `knots` at `omega`.
    pub fn spectrum(&self, knots: &[f64], omega: f64) -> c64 {
        knots
            .iter()
            .enumerate()
            .filter(|(_, u)| **u != 0.0)
            .map(|(k, u)| {
                let [left, right] = self.widths(k);
                let phase = -omega * self.times_s[k];
                c64::new(phase.cos(), phase.sin()) * hat_spectrum(omega, left, right) * *u
            })
            .sum()
    }
}

/// The transform of a unit hat centred at `t = 0` that rises over `left` and falls over
/// `right`: `a phi(i omega a) + b phi(-i omega b)` with `phi(z) = (e^z - 1 - z) / z^2`, the
/// integral of each linear side; for `a = b = h` it is `h (sin(omega h / 2) / (omega h / 2))^2`.
pub fn hat_spectrum(omega: f64, left: f64, right: f64) -> c64 {
    fn phi(z: c64) -> c64 {
        if z.norm() < 1e-3 {
            // The series, where the closed form cancels.
            c64::new(0.5, 0.0) + z / 6.0 + z * z / 24.0 + z * z * z / 120.0
        } else {
            (z.exp() - 1.0 - z) / (z * z)
        }
    }
    phi(c64::new(0.0, omega * left)) * left + phi(c64::new(0.0, -omega * right)) * right
}

/// The Fourier transform `int w(t) exp(-i omega t) dt` of a `1 - cos` gust of duration
/// `duration` and peak `amplitude` (module docs).
pub fn gust_spectrum(omega: f64, duration: f64, amplitude: f64) -> c64 {
    let r = omega * duration / TAU;
    let shape = if r.abs() < 1e-9 {
        1.0
    } else if (r.abs() - 1.0).abs() < 1e-7 {
        0.5
    } else {
        (PI * r).sin() / (PI * r * (1.0 - r * r))
    };
    let phase = -omega * duration / 2.0;
    c64::new(phase.cos(), phase.sin()) * (0.5 * amplitude * duration * shape)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `int f(t) exp(-i omega t) dt` by the composite Simpson rule on `[a, b]`.
    fn quadrature(f: impl Fn(f64) -> f64, [a, b]: [f64; 2], omega: f64) -> c64 {
        let n = 20_000;
        let h = (b - a) / n as f64;
        (0..=n)
            .map(|i| {
                let t = a + i as f64 * h;
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                c64::new((omega * t).cos(), -(omega * t).sin()) * (w * f(t) * h / 3.0)
            })
            .sum()
    }

    #[test]
    fn an_even_hat_is_the_squared_sinc() {
        for (omega, h) in [
            (0.0, 0.1),
            (1e-6, 0.1),
            (3.0, 0.05),
            (40.0, 0.1),
            (400.0, 0.02),
        ] {
            let x: f64 = 0.5 * omega * h;
            let sinc = if x == 0.0 { 1.0 } else { x.sin() / x };
            let want = h * sinc * sinc;
            let got = hat_spectrum(omega, h, h);
            assert!(
                (got.re - want).abs() < 1e-14 && got.im.abs() < 1e-14,
                "{got} {want}"
            );
        }
    }

    #[test]
    fn an_uneven_hat_is_its_integral() {
        for (omega, a, b) in [
            (0.0, 0.02, 0.1),
            (0.01, 0.02, 0.1),
            (7.0, 0.1, 0.03),
            (90.0, 0.02, 0.1),
        ] {
            let hat = |t: f64| if t < 0.0 { 1.0 + t / a } else { 1.0 - t / b };
            let want = quadrature(hat, [-a, 0.0], omega) + quadrature(hat, [0.0, b], omega);
            let got = hat_spectrum(omega, a, b);
            assert!(
                (got - want).norm() < 1e-12,
                "omega {omega}: {got} against {want}"
            );
        }
    }

    #[test]
    fn a_schedule_on_uneven_knots_is_its_interpolant() {
        let schedule = Schedule {
            times_s: vec![0.0, 0.02, 0.04, 0.1, 0.2, 0.3],
            values: vec![vec![0.0, 0.3, -0.2, 0.5, 0.1, 0.0]],
        };
        let t = &schedule.times_s;
        let u = &schedule.values[0];
        let interpolant = |s: f64| {
            (0..t.len() - 1)
                .find(|&k| s >= t[k] && s <= t[k + 1])
                .map_or(0.0, |k| {
                    u[k] + (u[k + 1] - u[k]) * (s - t[k]) / (t[k + 1] - t[k])
                })
        };
        for omega in [0.0, 0.5, 12.0, 150.0] {
            let want = quadrature(interpolant, [0.0, 0.3], omega);
            let got = schedule.spectrum(u, omega);
            assert!(
                (got - want).norm() < 1e-12,
                "omega {omega}: {got} against {want}"
            );
        }
    }
}
