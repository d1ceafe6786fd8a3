//! The checks of a causal outcome (module docs of [`super`], "Checks"): the realised
//! controller `K = Q (I + P_yu Q)^-1` per bin, every gust's peaks re-simulated through the
//! closed loop, the disk margin from the return difference, and the gain and phase margins
//! it gives.

use super::{Design, Plant};
use crate::gust::response::{gust_spectrum, hat_spectrum, synthesise};
use crate::optimise::gla::{Gust, largest_magnitude};
use faer::{Mat, c64};
use std::f64::consts::TAU;

/// The realised controller of taps `taps` (`[control][sensor][tap]`) on `plant`: per bin, the
/// filter `Q` from the innovation to the movables' downwash (hold, delay and lag included), and
/// `K = Q (I + P_yu Q)^-1` from the sensors.
pub struct Realised<'a> {
    pub plant: &'a Plant,
    /// Per bin, `n_controls x n_sensors`.
    pub q: Vec<Mat<c64>>,
    pub k: Vec<Mat<c64>>,
}

impl<'a> Realised<'a> {
    pub fn new(plant: &'a Plant, design: &Design, taps: &[Vec<Vec<f64>>]) -> Self {
        let dt = plant.dt_s();
        let step = ((design.tap_spacing_s / dt).round() as usize).max(1);
        let (n_c, n_s) = (plant.n_controls(), plant.n_sensors());
        let mut q = Vec::with_capacity(plant.omega.len());
        let mut k = Vec::with_capacity(plant.omega.len());
        for b in 0..plant.omega.len() {
            let w = plant.omega[b];
            let lag = design
                .actuator_bandwidth_hz
                .map_or(c64::new(1.0, 0.0), |f| {
                    c64::new(1.0, 0.0) / c64::new(1.0, w / (TAU * f))
                });
            let hold = hat_spectrum(w, dt, dt) / dt * plant.shift(b, 1) * lag;
            let qb = Mat::from_fn(n_c, n_s, |g, s| {
                taps[g][s]
                    .iter()
                    .enumerate()
                    .map(|(j, v)| plant.shift(b, j * step) * *v)
                    .sum::<c64>()
                    * hold
            });
            let p_yu = Mat::from_fn(n_s, n_c, |s, g| plant.sensor_control[s][g][b]);
            let sensitivity_inverse = Mat::<c64>::identity(n_s, n_s) + &p_yu * &qb;
            // K = Q (I + P_yu Q)^-1, as (I + P_yu Q)^-T Q^T transposed.
            let kb = {
                use faer::linalg::solvers::Solve;
                let lu = sensitivity_inverse.transpose().to_owned().partial_piv_lu();
                lu.solve(qb.transpose().to_owned()).transpose().to_owned()
            };
            q.push(qb);
            k.push(kb);
        }
        Self { plant, q, k }
    }

    /// The closed loop `u = K y` around the plant's open-loop transfer functions in the gust
    /// `gust` (module docs, "Checks"): the peak `|increment|` of each output over the samples.
    pub fn closed_loop_peaks(&self, gust: &Gust) -> Vec<f64> {
        use faer::linalg::solvers::Solve;
        let plant = self.plant;
        let (n_c, n_s) = (plant.n_controls(), plant.n_sensors());
        let duration = 2.0 * gust.gradient_m / plant.speed_m_s;
        let mut outputs =
            vec![vec![c64::new(0.0, 0.0); plant.omega.len()]; plant.output_gust.len()];
        for b in 0..plant.omega.len() {
            let w = gust_spectrum(plant.omega[b], duration, gust.amplitude_m_s);
            let p_yu = Mat::from_fn(n_s, n_c, |s, g| plant.sensor_control[s][g][b]);
            let loop_matrix = Mat::<c64>::identity(n_s, n_s) - &p_yu * &self.k[b];
            let p_yw = Mat::from_fn(n_s, 1, |s, _| plant.sensor_gust[s][b] * w);
            let y = loop_matrix.partial_piv_lu().solve(&p_yw);
            let u = &self.k[b] * &y;
            for (c, out) in outputs.iter_mut().enumerate() {
                out[b] = plant.output_gust[c][b] * w
                    + (0..n_c)
                        .map(|g| plant.output_control[c][g][b] * u[(g, 0)])
                        .sum::<c64>();
            }
        }
        outputs
            .iter()
            .map(|s| largest_magnitude(&synthesise(plant.samples, plant.window_s, s)))
            .collect()
    }

    /// The disk margin `alpha`: the least singular value over the bins of the return
    /// difference `I - P_yu K` at the sensors, which is `(I + P_yu Q)^-1`, so `alpha = 1 /
    /// max_b sigma_max(I + P_yu Q)` without inverting anything. The loop keeps its stability
    /// for gains in `[1 / (1 + alpha), 1 / (1 - alpha)]` and phases within `2 asin(alpha / 2)`
    /// applied simultaneously and independently in each sensor channel. Evaluated on the
    /// window's bins only (1 / window apart, up to the tables' last `k`); a bin whose singular
    /// values cannot be computed gives 0.
    pub fn disk_margin(&self) -> f64 {
        let plant = self.plant;
        let (n_c, n_s) = (plant.n_controls(), plant.n_sensors());
        let mut largest = 0.0_f64;
        for b in 0..plant.omega.len() {
            let p_yu = Mat::from_fn(n_s, n_c, |s, g| plant.sensor_control[s][g][b]);
            let d = Mat::<c64>::identity(n_s, n_s) + &p_yu * &self.q[b];
            let top = d
                .singular_values()
                .ok()
                .and_then(|v| v.into_iter().reduce(f64::max))
                .filter(|v| v.is_finite());
            match top {
                Some(v) => largest = largest.max(v),
                None => return 0.0,
            }
        }
        if largest > 0.0 { 1.0 / largest } else { 0.0 }
    }
}

/// The gain margins `[low, high]` [dB] and the phase margin [deg] of a disk margin `alpha`.
pub fn margins(alpha: f64) -> ([f64; 2], f64) {
    let db = |v: f64| 20.0 * v.log10();
    let high = if alpha < 1.0 {
        db(1.0 / (1.0 - alpha))
    } else {
        f64::INFINITY
    };
    let phase = 2.0 * (alpha.min(2.0) / 2.0).asin().to_degrees();
    ([db(1.0 / (1.0 + alpha)), high], phase)
}
