//! The crossings of a sweep: the flutter and divergence speeds, each the lowest zero of a
//! root's damping from below, refined by bisection on the speed (module docs of [`super`]).

use super::{FlutterError, PkProblem, Sweep};

/// A root's damping crossing zero from below.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    pub velocity_m_s: f64,
    pub frequency_hz: f64,
    /// The index of the track that crosses.
    pub mode: usize,
    /// `dg/dU` over the sweep's interval that holds the crossing [s/m].
    pub slope: f64,
    /// Whether both roots that bracket it settled on their `k` ([`PkRoot::settled`]).
    pub settled: bool,
}

impl PkProblem<'_> {
    /// The flutter crossing of `sweep`: the lowest speed at which a root with a frequency turns
    /// undamped, refined by bisection; `None` when none does within it.
    pub fn flutter(&self, sweep: &Sweep) -> Result<Option<Crossing>, FlutterError> {
        let mut found: Option<Crossing> = None;
        for (mode, track) in sweep.tracks.iter().enumerate() {
            let interval = track.roots.windows(2).position(|w| {
                let oscillates = w[1].k > self.settings.k_floor;
                w[0].damping_g <= self.settings.neutral_g
                    && w[1].damping_g > self.settings.neutral_g
                    && oscillates
            });
            let Some(i) = interval else { continue };
            if found.is_some_and(|f| f.velocity_m_s <= sweep.speeds_m_s[i]) {
                continue;
            }
            let (mut lo, mut hi) = (sweep.speeds_m_s[i], sweep.speeds_m_s[i + 1]);
            let (mut low_root, mut high_root) =
                (track.roots[i].clone(), track.roots[i + 1].clone());
            while hi - lo > self.settings.speed_tolerance * hi {
                let mid = 0.5 * (lo + hi);
                let root = self.root_of(mode, mid, &low_root)?;
                if root.damping_g <= 0.0 {
                    (lo, low_root) = (mid, root);
                } else {
                    (hi, high_root) = (mid, root);
                }
            }
            // The zero of g between the last bracket's ends.
            let (g0, g1) = (low_root.damping_g, high_root.damping_g);
            let share = if g1 > g0 { -g0 / (g1 - g0) } else { 0.5 };
            let velocity_m_s = lo + share * (hi - lo);
            let frequency_hz =
                low_root.frequency_hz + share * (high_root.frequency_hz - low_root.frequency_hz);
            if found.is_some_and(|f| f.velocity_m_s <= velocity_m_s) {
                continue;
            }
            let (u0, u1) = (sweep.speeds_m_s[i], sweep.speeds_m_s[i + 1]);
            found = Some(Crossing {
                velocity_m_s,
                frequency_hz,
                mode,
                slope: (track.roots[i + 1].damping_g - track.roots[i].damping_g) / (u1 - u0),
                settled: low_root.settled && high_root.settled,
            });
        }
        Ok(found)
    }

    /// The divergence crossing of `sweep`: the lowest speed at which a real root turns
    /// undamped, from [`Sweep::real_damping_g`] and refined by bisection on the speed (every
    /// real root, tracked or not: a track that follows a pair until it splits follows one of
    /// the two real roots, and a controller can drive another one unstable); `None` when none
    /// does within it. Its mode is the track whose root lies nearest the diverging one.
    pub fn divergence(&self, sweep: &Sweep) -> Result<Option<Crossing>, FlutterError> {
        let neutral = self.settings.neutral_g;
        let g = &sweep.real_damping_g;
        let Some(i) = g.windows(2).position(|w| w[0] <= neutral && w[1] > neutral) else {
            return Ok(None);
        };
        let (mut lo, mut hi) = (sweep.speeds_m_s[i], sweep.speeds_m_s[i + 1]);
        let (mut g_lo, mut g_hi) = (g[i], g[i + 1]);
        let mut p_hi = self.least_stable_real(hi)?.1;
        while hi - lo > self.settings.speed_tolerance * hi {
            let mid = 0.5 * (lo + hi);
            let (g_mid, p_mid) = self.least_stable_real(mid)?;
            if g_mid <= 0.0 {
                (lo, g_lo) = (mid, g_mid);
            } else {
                (hi, g_hi, p_hi) = (mid, g_mid, p_mid);
            }
        }
        let share = if g_hi > g_lo && g_lo.is_finite() {
            -g_lo / (g_hi - g_lo)
        } else {
            0.5
        };
        let nearest = sweep.nearest_track(i + 1, p_hi);
        let (u0, u1) = (sweep.speeds_m_s[i], sweep.speeds_m_s[i + 1]);
        // Over the sweep's interval; over the last bracket where the lower speed had no real
        // root (a pair that splits into a growing one).
        let slope = if g[i].is_finite() {
            (g[i + 1] - g[i]) / (u1 - u0)
        } else if g_lo.is_finite() {
            (g_hi - g_lo) / (hi - lo)
        } else {
            0.0
        };
        Ok(Some(Crossing {
            velocity_m_s: lo + share * (hi - lo),
            frequency_hz: 0.0,
            mode: nearest,
            slope,
            settled: true,
        }))
    }
}
