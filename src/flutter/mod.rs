//! Flutter and divergence by the p-k method (issue 35), on any generalised structure and any
//! generalised aerodynamic forces `Q(k)`: the DLM tables of [`crate::gust::gaf`] on the
//! aircraft's modes, or Theodorsen's function on a typical section in a test.
//!
//! **The equation.** With the generalised coordinates `x`, their mass `M`, viscous damping `B`
//! (the structure's `g`: [`crate::gust::modal`]) and stiffness `K`, at a true air speed `U` and
//! dynamic pressure `q = rho U^2 / 2`, harmonic motion at `k = omega b / U` (`b` the reference
//! semi-chord, Nastran's `c_ref / 2`) loads the coordinates with `q Q(k) x`. The p-k method
//! (Hassig, J. Aircraft 8(11), 1971; Nastran's PK) writes the motion as `x e^(p t)` and splits
//! `Q = Q_R + i Q_I`, the imaginary part taken as a damping (`i omega x = p x` on the flutter
//! boundary):
//!
//! `[M p^2 + (B - q b Q_I / (U k)) p + (K - q Q_R)] x = 0`,
//!
//! solved as the eigenvalues of the first-order system of `[x, x']`, and iterated per root on
//! `k = Im(p) b / U` until it is consistent ([`PkSettings::k_tolerance`]): plain steps first,
//! then the secant on `k(p) - k` (a heavily damped root's plain iteration contracts by 0.98 a
//! step on the Goland wing past flutter), then halved steps where the secant would step to a
//! negative `k`, and after 40 steps; a root that still finds no consistent `k` is reported
//! unsettled ([`PkRoot::settled`]). A root's damping is
//! Nastran's `g = 2 Re(p) / Im(p)` and its frequency `Im(p) / 2 pi`. Where damping is zero the
//! motion is harmonic and the equation is exact, so the flutter speed is that of the k (V-g)
//! method (`tests/flutter.rs` checks it on Theodorsen's typical section); away from it, `g` is
//! the p-k method's estimate of the true decay rate. A root with no frequency (divergence, the
//! free aircraft's rigid modes) has `k = 0`; its `g` is `2 Re(p) b / U`, the growth per
//! semi-chord of travel, so that its sign still says stable or not.
//!
//! **The DLM's forces.** [`DlmForces`] takes them from the gust response's tables on its
//! modal coordinates, interpolated in `k` as the gust response does. `tests/flutter.rs` puts a
//! rigid wing of aspect ratio 30 on springs and finds its flutter point within the tip
//! relief's bound of the one Theodorsen's strips give (1.1 % in speed).
//!
//! **Tracking.** Each root is followed from speed to speed by its eigenvector: a mode's root
//! at the next speed is the one whose coordinates correlate best with its last (the modal
//! assurance criterion, MAC), not the one of the same rank in frequency, so two modes whose
//! frequencies cross keep their names ([`PkProblem::sweep`]). With a controller in the loop
//! the controller's states are a second block, correlated on its own, and a candidate whose
//! left eigenvector is orthogonal to the start (no part of it) is passed over
//! ([`ControlLoop`]'s docs say why). No two of the structure's tracks end on one root: the
//! one that correlates less with it iterates again with that root barred
//! ([`PkProblem::roots`]); on the reference aircraft a twist mode's root, turning real, went
//! unfollowed otherwise (`tests/flutter.rs`). The controller's tracks may still share one, as
//! one state correlates fully with any candidate; every real root is read at `k = 0` in any
//! case.
//!
//! **The closed loop.** A controller enters in one of two forms. In state space
//! ([`ControlLoop`], `src/flutter/control.rs`): its states join the p-k state
//! vector, its lag and its sensors' accelerations exact in `p`, its movables' DLM forces taken
//! at `k` as the motion's are; GLA's load-factor law is closed this way
//! ([`ControlLoop::load_factor_law`]), and at a closed-loop crossing the loop's return
//! difference from the gust response's transfer functions vanishes (`tests/flutter_loop.rs`).
//! As forces at `p = i omega` ([`Feedback`], Nastran's aeroservoelastic PK with the
//! controller's transfer functions on the imaginary axis), split as the aerodynamic ones are:
//! the in-phase part a stiffness, the quadrature part a damping. A zero controller leaves
//! every root as it was, bit for bit, and a rate gain on one coordinate of the typical section
//! moves the flutter point to the root of the flutter determinant written out by hand
//! (`tests/flutter.rs`). At `g = 0` that split is exact, but away from it a controller whose
//! forces grow with `p` (an acceleration, `p^2`) is misread on a root without frequency, where
//! `omega = 0` leaves nothing of it: such a controller belongs in the state vector.
//!
//! **Crossings.** The flutter speed is the lowest speed at which a root with a frequency turns
//! from damped to undamped (`g` through 0 from below), divergence the same for a root without
//! one; both are found between the speeds of the sweep and then refined by bisection on the
//! speed, re-solving the p-k equation ([`PkProblem::flutter`], [`PkProblem::divergence`]). A
//! root whose `g` never leaves [`PkSettings::neutral_g`] of zero is neutral, not unstable.
//!
//! **A model's analysis.** [`FlutterModel`] builds the coordinates (the clamped wing or the
//! free aircraft) and the DLM's tables on a grid that reaches the sweep's highest `k`, and
//! `downwash flutter` prints or writes its sweep ([`crate::report::flutter`]). The Goland
//! wing (`sweeps/aircraft/goland.toml`) checks it against Goland's published flutter point
//! and its divergence against `downwash divergence`.

mod analysis;
mod control;
mod crossing;
mod dlm;
pub mod margin;
mod pk;
pub mod sweep_case;

pub use analysis::{
    FlutterAnalysis, FlutterModel, FlutterModelError, MATCHED_MACH_STEP, MAX_MATCHED_MACH,
    MAX_REDUCED_FREQUENCY, default_speeds, default_speeds_below, matched_machs, matched_sweep_at,
    reduced_frequencies_to, speed_of_sound_m_s, sweep_at,
};
pub use control::{ControlLoop, DlmMovables, MovableForces};
pub use crossing::Crossing;
pub use dlm::{DlmForces, MatchedDlmForces};
pub use pk::{
    Feedback, FlutterError, GeneralisedAero, PkProblem, PkRoot, PkSettings, Structure, Sweep, Track,
};
