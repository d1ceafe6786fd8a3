//! The p-k iteration, the tracking of roots over a speed sweep and the crossings (module docs
//! of [`super`]).

use super::control::ControlLoop;
use faer::linalg::solvers::Solve;
use faer::{Mat, c64};

/// The generalised structure: mass, viscous damping and stiffness of the coordinates, `n x n`.
#[derive(Debug, Clone)]
pub struct Structure {
    pub mass: Mat<f64>,
    pub damping: Mat<f64>,
    pub stiffness: Mat<f64>,
}

/// Generalised aerodynamic forces for harmonic motion `x e^(i omega t)`.
pub trait GeneralisedAero: Sync {
    /// `Q(k)`, `n x n`: the generalised forces per unit coordinate and unit dynamic pressure at
    /// the reduced frequency `k = omega b / U`.
    fn forces(&self, k: f64) -> Mat<c64>;
    /// `Q(k)` at true air speed `speed_m_s`: [`Self::forces`], unless the forces depend on the
    /// speed too (a matched point's Mach number, [`super::MatchedDlmForces`]).
    fn forces_at(&self, speed_m_s: f64, k: f64) -> Mat<c64> {
        let _ = speed_m_s;
        self.forces(k)
    }
    /// The reference semi-chord `b` of `k` [m].
    fn semi_chord_m(&self) -> f64;
}

/// How far the iterations go.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PkSettings {
    /// A root is consistent when its `k` moves by less than this from one iteration to the next.
    pub k_tolerance: f64,
    pub max_iterations: usize,
    /// The bisection of a crossing stops when the speeds bracketing it are this close,
    /// relative to the speed.
    pub speed_tolerance: f64,
    /// The least `k` at which `Q_I / k` is evaluated: a root without frequency takes the
    /// aerodynamic damping of this `k`, the limit of `Q_I / k` as `k -> 0`.
    pub k_floor: f64,
    /// A root whose `g` stays within this of zero is neutral, not unstable: a mode the air does
    /// not load (the in-plane bending of a flat wing) has `g = 0` to round-off, and so has
    /// the free aircraft's altitude root (`p = 0` exactly; the eigen solver's round-off gave it
    /// `g` up to 3e-8 on the reference aircraft). Its sign says nothing.
    pub neutral_g: f64,
}

impl Default for PkSettings {
    fn default() -> Self {
        Self {
            k_tolerance: 1e-9,
            max_iterations: 100,
            speed_tolerance: 1e-9,
            k_floor: 1e-6,
            neutral_g: 1e-6,
        }
    }
}

/// One consistent root of the p-k equation at a speed.
#[derive(Debug, Clone, PartialEq)]
pub struct PkRoot {
    /// The eigenvalue [1/s].
    pub p: c64,
    pub k: f64,
    /// Nastran's `g = 2 Re(p) / Im(p)`; for a root without frequency `2 Re(p) b / U`.
    pub damping_g: f64,
    pub frequency_hz: f64,
    /// The root's eigenvector in the state `[x, x', z]`: the coordinates, their velocities,
    /// then the controller's states.
    pub vector: Vec<c64>,
    /// Whether the iteration settled on one `k` ([`PkSettings::k_tolerance`]). A root that did
    /// not is the iterate closest to consistent: where a pair turns from oscillating to real
    /// (as a controller can make the short period do), `k(p(k))` jumps from a small `k` to 0
    /// and no `k` is its own image.
    pub settled: bool,
}

#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum FlutterError {
    #[error("the generalised mass is singular, or the matrices are not square and of one size")]
    Mass,
    #[error("the eigenvalue solver did not converge at {speed_m_s} m/s")]
    Eigen { speed_m_s: f64 },
    #[error(
        "mode {mode}'s root at {speed_m_s} m/s did not settle on one reduced frequency in {iterations} iterations (last k {k})"
    )]
    NotConsistent {
        mode: usize,
        speed_m_s: f64,
        iterations: usize,
        k: f64,
    },
    #[error(
        "the controller's matrices do not fit one another, the coordinates or its movables' forces"
    )]
    Controller,
    #[error("the speeds must be positive, finite and increasing (found {found})")]
    Speeds { found: String },
}

/// How many plain steps the k iteration takes before the secant, and how many steps in all
/// before it only relaxes ([`PkProblem::roots`]).
const SECANT_AFTER: usize = 3;
const RELAXED_AFTER: usize = 40;

/// Two tracks' roots closer than this, relative to their size (and alike in shape), are one
/// root ([`PkProblem::roots`]); the k iteration's own tolerance is far tighter.
const SAME_ROOT: f64 = 1e-4;

/// An eigenvalue of the p-k equation at one `k`, with its right and left eigenvectors in the
/// state `[x, x', z]`.
struct Candidate {
    p: c64,
    right: Vec<c64>,
    left: Vec<c64>,
}

/// The modal assurance criterion of two complex vectors, `|a^H b|^2 / (|a|^2 |b|^2)`.
fn mac(a: &[c64], b: &[c64]) -> f64 {
    let dot = a
        .iter()
        .zip(b)
        .fold(c64::new(0.0, 0.0), |s, (x, y)| s + x.conj() * y);
    let norm = |v: &[c64]| v.iter().map(|x| x.norm_sqr()).sum::<f64>();
    dot.norm_sqr() / (norm(a) * norm(b)).max(f64::MIN_POSITIVE)
}

/// The generalised forces a control system adds for harmonic motion `x e^(i omega t)`: a
/// loop from sensors through a controller and actuators to the movables' pressures, closed
/// around the coordinates. The p-k equation takes them as it takes the aerodynamic forces, at
/// `p = i omega` of the root's own frequency (Nastran's aeroservoelastic PK, with the
/// controller's transfer functions evaluated on the imaginary axis).
pub trait Feedback: Sync {
    /// `n x n`: the forces per unit coordinate at true air speed `speed_m_s` and angular
    /// frequency `omega` [rad/s] (whole forces, not per unit dynamic pressure).
    fn forces(&self, speed_m_s: f64, omega: f64) -> Mat<c64>;
}

/// A p-k problem: the structure, its aerodynamics, the air density at each speed (constant for
/// a sweep at a flight point's density; from an altitude along the sweep for a matched point)
/// and, for the closed loop, a controller's [`Feedback`].
pub struct PkProblem<'a> {
    pub structure: &'a Structure,
    pub aero: &'a dyn GeneralisedAero,
    pub density_kg_m3: &'a (dyn Fn(f64) -> f64 + Sync),
    pub settings: PkSettings,
    /// `None`: the open loop.
    pub feedback: Option<&'a dyn Feedback>,
    /// A controller in the state vector ([`super::control`]); `None`: none.
    pub control: Option<&'a ControlLoop<'a>>,
}

/// The roots of one mode over a sweep, in the sweep's order of speeds.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Track {
    pub roots: Vec<PkRoot>,
}

impl Track {
    pub fn damping_g(&self) -> Vec<f64> {
        self.roots.iter().map(|r| r.damping_g).collect()
    }

    pub fn frequency_hz(&self) -> Vec<f64> {
        self.roots.iter().map(|r| r.frequency_hz).collect()
    }
}

/// Every mode's roots over the speeds of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    pub speeds_m_s: Vec<f64>,
    /// One per coordinate, in the in-vacuo roots' order of frequency at the first speed.
    pub tracks: Vec<Track>,
    /// Each track's in-vacuo frequency [Hz], where it starts.
    pub in_vacuo_hz: Vec<f64>,
    /// Per speed, the damping `g` of the least stable real root, tracked or not (`-inf`: no
    /// real root), and that root: what divergence is read from ([`PkProblem::divergence`]).
    pub real_damping_g: Vec<f64>,
    pub real_root: Vec<c64>,
}

impl Sweep {
    /// The first track whose root is undamped at the sweep's first speed, or where a real root
    /// no track follows is, the track nearest it; `None` when every root is damped there.
    pub fn undamped_at_first_speed(&self, neutral_g: f64) -> Option<usize> {
        self.tracks
            .iter()
            .position(|t| t.roots.first().is_some_and(|r| r.damping_g > neutral_g))
            .or_else(|| {
                let g = *self.real_damping_g.first()?;
                (g > neutral_g).then(|| self.nearest_track(0, self.real_root[0]))
            })
    }

    /// The track whose root at speed `i` lies nearest `p`.
    pub fn nearest_track(&self, i: usize, p: c64) -> usize {
        self.tracks
            .iter()
            .enumerate()
            .filter_map(|(m, t)| Some((m, (t.roots.get(i)?.p - p).norm())))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(0, |(m, _)| m)
    }
}

impl PkProblem<'_> {
    fn size(&self) -> usize {
        self.structure.mass.nrows()
    }

    /// The eigenvalues with `Im(p) >= 0` and their right and left vectors, of the p-k
    /// equation with the aerodynamics of `k` at `speed_m_s`.
    fn eigen(&self, speed_m_s: f64, k: f64) -> Result<Vec<Candidate>, FlutterError> {
        let n = self.size();
        let s = self.structure;
        let square = |m: &Mat<f64>| m.nrows() == n && m.ncols() == n;
        if !(square(&s.mass) && square(&s.damping) && square(&s.stiffness)) {
            return Err(FlutterError::Mass);
        }
        let b = self.aero.semi_chord_m();
        let q = 0.5 * (self.density_kg_m3)(speed_m_s) * speed_m_s * speed_m_s;
        // Below the floor, the stiffness is that of `k` itself (the steady forces at k = 0)
        // and the damping `Q_I / k` that of the floor, its limit.
        let k_damping = k.max(self.settings.k_floor);
        let in_phase_and_quadrature = |forces: &dyn Fn(f64) -> Mat<c64>| {
            let in_phase = forces(k);
            let quadrature = if k >= k_damping {
                in_phase.clone()
            } else {
                forces(k_damping)
            };
            (in_phase, quadrature)
        };
        let (in_phase, quadrature) = if q == 0.0 {
            (Mat::zeros(n, n), Mat::zeros(n, n))
        } else {
            in_phase_and_quadrature(&|k| self.aero.forces_at(speed_m_s, k))
        };
        let mut stiffness =
            Mat::from_fn(n, n, |i, j| s.stiffness[(i, j)] - q * in_phase[(i, j)].re);
        let mut damping = Mat::from_fn(n, n, |i, j| {
            s.damping[(i, j)] - q * b / (speed_m_s * k_damping) * quadrature[(i, j)].im
        });
        if let Some(feedback) = self.feedback {
            // As the aerodynamic forces: the in-phase part a stiffness, the quadrature part a
            // damping at the root's frequency (the floor's below it).
            let omega_damping = k_damping * speed_m_s / b;
            let (in_phase, quadrature) =
                in_phase_and_quadrature(&|k| feedback.forces(speed_m_s, k * speed_m_s / b));
            if in_phase.nrows() != n || in_phase.ncols() != n {
                return Err(FlutterError::Mass);
            }
            for i in 0..n {
                for j in 0..n {
                    stiffness[(i, j)] -= in_phase[(i, j)].re;
                    damping[(i, j)] -= quadrature[(i, j)].im / omega_damping;
                }
            }
        }
        // `E [x''; z'] = R [x; x'; z]` (the controller's states z: super::control).
        let states = self.control.map_or(0, ControlLoop::states);
        let (rows, columns) = (n + states, 2 * n + states);
        let mut lhs = Mat::<f64>::zeros(rows, rows);
        let mut rhs = Mat::<f64>::zeros(rows, columns);
        for i in 0..n {
            for j in 0..n {
                lhs[(i, j)] = s.mass[(i, j)];
                rhs[(i, j)] = -stiffness[(i, j)];
                rhs[(i, n + j)] = -damping[(i, j)];
            }
        }
        if let Some(control) = self.control {
            let forces = in_phase_and_quadrature(&|k| control.movables.forces(k));
            let rate_scale = q * b / (speed_m_s * k_damping);
            if !control.close_around(n, &forces, [q, rate_scale], &mut lhs, &mut rhs) {
                return Err(FlutterError::Controller);
            }
        }
        let solved = lhs.partial_piv_lu().solve(&rhs);
        if solved.has_nan() {
            return Err(FlutterError::Mass);
        }
        // Rows: x' (the identity on x'), then x'' and z' as solved.
        let state = Mat::from_fn(columns, columns, |i, j| {
            if i < n {
                f64::from(u8::from(j == n + i))
            } else {
                solved[(i - n, j)]
            }
        });
        let eigen = state
            .eigen()
            .map_err(|_| FlutterError::Eigen { speed_m_s })?;
        let values = eigen.S().column_vector();
        let vectors = eigen.U();
        // The left eigenvectors are the rows of V^-1, conjugated.
        let rows_of_inverse = vectors
            .partial_piv_lu()
            .solve(Mat::<c64>::identity(columns, columns));
        Ok((0..columns)
            .filter(|&r| values[r].im >= -1e-12 * values[r].norm().max(1.0))
            .map(|r| Candidate {
                p: values[r],
                right: (0..columns).map(|i| vectors[(i, r)]).collect(),
                left: (0..columns)
                    .map(|i| rows_of_inverse[(r, i)].conj())
                    .collect(),
            })
            .collect())
    }

    /// How alike a candidate's vector is to a start's, both in the state `[x, x', z]`: the mean
    /// of the MACs of the coordinates and of the controller's states, over the blocks the
    /// start has (a block that is round-off, as a decoupled controller's states in a
    /// structural root, or the coordinates of a controller's root in vacuo, is left out). The
    /// velocities `p x` are left out: they would tell apart the two real roots a pair splits
    /// into, which share one shape. Each block counts on its own, whatever its phase against
    /// the other: a controller's lag near a real structural root has coordinates that are
    /// mostly that root's, forced near its resonance, whose sign flips as the two pass each
    /// other, and only its states tell them apart.
    fn correlation(&self, candidate: &[c64], start: &[c64]) -> f64 {
        let n = self.size();
        let norm = |v: &[c64]| v.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
        let (x, z) = (&start[..n], &start[2 * n..]);
        let (size_x, size_z) = (norm(x), norm(z));
        let mut blocks = Vec::with_capacity(2);
        if size_x > 1e-12 * size_z {
            blocks.push(mac(&candidate[..n], x));
        }
        if size_z > 1e-12 * size_x {
            blocks.push(mac(&candidate[2 * n..], z));
        }
        blocks.iter().sum::<f64>() / blocks.len().max(1) as f64
    }

    /// The least stable real root at `speed_m_s`, `(g, p)` with `g = 2 Re(p) b / U`; `g` is
    /// `-inf` where there is none. Every real root is consistent at `k = 0`, so the real
    /// eigenvalues of that one problem are all of them, whatever the tracks follow.
    pub(super) fn least_stable_real(&self, speed_m_s: f64) -> Result<(f64, c64), FlutterError> {
        let b = self.aero.semi_chord_m();
        Ok(self
            .eigen(speed_m_s, 0.0)?
            .into_iter()
            .filter(|c| c.p.im.abs() <= 1e-9 * c.p.norm())
            .map(|c| (2.0 * c.p.re * b / speed_m_s, c.p))
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap_or((f64::NEG_INFINITY, c64::new(0.0, 0.0))))
    }

    /// The root of `p` at `speed_m_s` as it is reported.
    fn root(&self, speed_m_s: f64, p: c64, vector: Vec<c64>) -> PkRoot {
        let b = self.aero.semi_chord_m();
        let omega = p.im.max(0.0);
        let k = omega * b / speed_m_s;
        let damping_g = if k > self.settings.k_floor {
            2.0 * p.re / omega
        } else {
            2.0 * p.re * b / speed_m_s
        };
        PkRoot {
            p,
            k,
            damping_g,
            frequency_hz: omega / std::f64::consts::TAU,
            vector,
            settled: true,
        }
    }

    /// The consistent root at `speed_m_s` of each root in `starts` (one per mode, from the
    /// last speed): its `k` iterated until the root that correlates best with the start's
    /// vector has that `k`. No two of the structure's tracks end on one root: where two do,
    /// the one that correlates less with it iterates again with that root barred, so that no
    /// root is lost from the sweep (a root no track follows could flutter unseen).
    pub fn roots(&self, speed_m_s: f64, starts: &[PkRoot]) -> Result<Vec<PkRoot>, FlutterError> {
        let mut roots = starts
            .iter()
            .enumerate()
            .map(|(mode, start)| self.root_of(mode, speed_m_s, start))
            .collect::<Result<Vec<_>, _>>()?;
        let mut barred: Vec<Vec<Vec<c64>>> = vec![Vec::new(); roots.len()];
        // Each pass settles one shared root; a track moved on may meet another, so the passes
        // are bounded by the number of pairs a track can meet.
        for _ in 0..roots.len() * roots.len() {
            let Some((keep, give)) = self.shared_root(&roots, starts) else {
                break;
            };
            barred[give].push(roots[keep].vector.clone());
            match self.root_avoiding(give, speed_m_s, &starts[give], &barred[give])? {
                Some(root) => roots[give] = root,
                // Every candidate is another track's: the mode keeps the shared root.
                None => break,
            }
        }
        Ok(roots)
    }

    /// Two of the structure's tracks on one root, `(keep, give)`: the one whose start
    /// correlates better with it keeps it. The controller's tracks are left out: with one
    /// state, every candidate that moves it correlates fully with its start, so the
    /// correlation cannot say which root is the controller's (a real one is seen at `k = 0`
    /// in any case, [`Self::least_stable_real`]).
    fn shared_root(&self, roots: &[PkRoot], starts: &[PkRoot]) -> Option<(usize, usize)> {
        let structural = self.size().min(roots.len());
        for a in 0..structural {
            for b in a + 1..structural {
                let (ra, rb) = (&roots[a], &roots[b]);
                let scale = ra.p.norm().max(rb.p.norm()).max(f64::MIN_POSITIVE);
                if (ra.p - rb.p).norm() <= SAME_ROOT * scale && mac(&ra.vector, &rb.vector) > 0.99 {
                    let (fit_a, fit_b) = (
                        self.correlation(&ra.vector, &starts[a].vector),
                        self.correlation(&rb.vector, &starts[b].vector),
                    );
                    return Some(if fit_a >= fit_b { (a, b) } else { (b, a) });
                }
            }
        }
        None
    }

    /// Mode `mode`'s consistent root at `speed_m_s` from `start` ([`Self::roots`]). Where two
    /// candidates correlate alike with the start (the two real roots a pair splits into at
    /// divergence have one vector), the less stable one is taken, so that no divergence is
    /// missed.
    pub(super) fn root_of(
        &self,
        mode: usize,
        speed_m_s: f64,
        start: &PkRoot,
    ) -> Result<PkRoot, FlutterError> {
        self.root_avoiding(mode, speed_m_s, start, &[])?
            .ok_or(FlutterError::Eigen { speed_m_s })
    }

    /// [`Self::root_of`], passing over every candidate that correlates better with one of the
    /// `barred` roots' vectors than with the start: `None` when none is left.
    fn root_avoiding(
        &self,
        mode: usize,
        speed_m_s: f64,
        start: &PkRoot,
        barred: &[Vec<c64>],
    ) -> Result<Option<PkRoot>, FlutterError> {
        let mut k = start.k;
        let mut last: Option<(f64, f64)> = None;
        let mut closest: Option<(f64, PkRoot)> = None;
        for iteration in 0..self.settings.max_iterations {
            let candidates = self.eigen(speed_m_s, k)?;
            // A candidate whose left eigenvector is orthogonal to the start is no part of it,
            // however alike their right vectors: a controller's lag, decoupled from the
            // structure, has a vector that near a real structural root is that root's, forced
            // near its resonance, but a left vector on the controller's states alone.
            let participation: Vec<f64> = candidates
                .iter()
                .map(|c| mac(&c.left, &start.vector))
                .collect();
            let most = participation.iter().copied().fold(0.0, f64::max);
            let correlation: Vec<f64> = candidates
                .iter()
                .zip(&participation)
                .map(|(c, &part)| {
                    let fit = self.correlation(&c.right, &start.vector);
                    let taken = barred
                        .iter()
                        .any(|other| self.correlation(&c.right, other) > fit);
                    if part > 1e-12 * most && !taken {
                        fit
                    } else {
                        f64::NEG_INFINITY
                    }
                })
                .collect();
            let best = correlation
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max);
            let Some(Candidate {
                p, right: vector, ..
            }) = candidates
                .into_iter()
                .zip(&correlation)
                .filter(|(_, c)| **c >= best - 1e-6)
                .map(|(candidate, _)| candidate)
                .max_by(|a, b| a.p.re.total_cmp(&b.p.re))
            else {
                return Ok(None);
            };
            let root = self.root(speed_m_s, p, vector);
            if (root.k - k).abs() <= self.settings.k_tolerance * k.max(1.0) {
                return Ok(Some(root));
            }
            // The plain step `k <- k(p)` converges linearly, slowly where a root is heavily
            // damped (its k barely feeds back); after a few plain steps the secant on
            // `k(p) - k` takes over, and halving steps where the secant has no footing (two
            // roots whose correlation with the start swaps with k make it cycle).
            let residual = root.k - k;
            if closest.as_ref().is_none_or(|(r, _)| residual.abs() < *r) {
                closest = Some((residual.abs(), root.clone()));
            }
            let next = match last {
                Some((k0, r0)) if iteration >= SECANT_AFTER && residual != r0 => {
                    let secant = k - residual * (k - k0) / (residual - r0);
                    if iteration < RELAXED_AFTER && secant >= 0.0 && secant.is_finite() {
                        secant
                    } else {
                        0.5 * (k + root.k)
                    }
                }
                _ => root.k,
            };
            last = Some((k, residual));
            k = next;
        }
        match closest {
            Some((_, root)) => Ok(Some(PkRoot {
                settled: false,
                ..root
            })),
            None => Err(FlutterError::NotConsistent {
                mode,
                speed_m_s,
                iterations: self.settings.max_iterations,
                k,
            }),
        }
    }

    /// The undamped in-vacuo roots, one per coordinate in order of frequency: the eigenpairs
    /// of `M^-1 K`, `p = i omega` (a rigid coordinate has `omega = 0`, once); then the
    /// controller's own roots, the eigenvalues of its `A` with `Im >= 0`. Every track starts
    /// from one.
    fn in_vacuo(&self, speed_m_s: f64) -> Result<Vec<PkRoot>, FlutterError> {
        let s = self.structure;
        let n = self.size();
        let states = self.control.map_or(0, ControlLoop::states);
        let dynamic = s.mass.partial_piv_lu().solve(&s.stiffness);
        if dynamic.has_nan() {
            return Err(FlutterError::Mass);
        }
        let eigen = dynamic
            .eigen()
            .map_err(|_| FlutterError::Eigen { speed_m_s })?;
        let values = eigen.S().column_vector();
        let vectors = eigen.U();
        let zero = c64::new(0.0, 0.0);
        let mut roots: Vec<PkRoot> = (0..n)
            .map(|r| {
                let omega = values[r].re.max(0.0).sqrt();
                let shape: Vec<c64> = (0..n).map(|i| vectors[(i, r)]).collect();
                let rate = c64::new(0.0, omega);
                let vector = shape
                    .iter()
                    .copied()
                    .chain(shape.iter().map(|x| x * rate))
                    .chain(std::iter::repeat_n(zero, states))
                    .collect();
                self.root(speed_m_s, c64::new(0.0, omega), vector)
            })
            .collect();
        roots.sort_by(|a, b| a.p.im.total_cmp(&b.p.im));
        if let Some(control) = self.control {
            let own = control
                .dynamics
                .eigen()
                .map_err(|_| FlutterError::Eigen { speed_m_s })?;
            let (values, vectors) = (own.S().column_vector(), own.U());
            for r in 0..states {
                if values[r].im < -1e-12 * values[r].norm().max(1.0) {
                    continue;
                }
                let vector = std::iter::repeat_n(zero, 2 * n)
                    .chain((0..states).map(|i| vectors[(i, r)]))
                    .collect();
                roots.push(self.root(speed_m_s, values[r], vector));
            }
        }
        Ok(roots)
    }

    /// Every mode's roots at `speeds_m_s`, followed from speed to speed by their eigenvectors
    /// (module docs).
    pub fn sweep(&self, speeds_m_s: &[f64]) -> Result<Sweep, FlutterError> {
        let ordered = speeds_m_s.windows(2).all(|w| w[1] > w[0]);
        if speeds_m_s.is_empty()
            || !ordered
            || speeds_m_s.iter().any(|u| !(u.is_finite() && *u > 0.0))
        {
            return Err(FlutterError::Speeds {
                found: format!("{speeds_m_s:?}"),
            });
        }
        let mut last = self.in_vacuo(speeds_m_s[0])?;
        let in_vacuo_hz = last.iter().map(|r| r.frequency_hz).collect();
        let mut tracks = vec![Track::default(); last.len()];
        let (mut real_damping_g, mut real_root) = (Vec::new(), Vec::new());
        for &speed in speeds_m_s {
            last = self.roots(speed, &last)?;
            for (track, root) in tracks.iter_mut().zip(&last) {
                track.roots.push(root.clone());
            }
            let (g, p) = self.least_stable_real(speed)?;
            real_damping_g.push(g);
            real_root.push(p);
        }
        Ok(Sweep {
            speeds_m_s: speeds_m_s.to_vec(),
            tracks,
            in_vacuo_hz,
            real_damping_g,
            real_root,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A real aerodynamic stiffness that steps at `k = 0.9`: below it the root's image is
    /// `k = 1`, above it `sqrt(1/2)`, so no `k` is its own image.
    struct Step;

    impl GeneralisedAero for Step {
        fn forces(&self, k: f64) -> Mat<c64> {
            Mat::from_fn(1, 1, |_, _| c64::new(if k < 0.9 { 0.0 } else { 0.5 }, 0.0))
        }

        fn semi_chord_m(&self) -> f64 {
            1.0
        }
    }

    #[test]
    fn a_root_with_no_consistent_k_is_reported_unsettled_at_the_iterate_closest_to_one() {
        let structure = Structure {
            mass: Mat::identity(1, 1),
            damping: Mat::zeros(1, 1),
            stiffness: Mat::identity(1, 1),
        };
        let density = |_: f64| 2.0;
        let problem = PkProblem {
            structure: &structure,
            aero: &Step,
            density_kg_m3: &density,
            settings: PkSettings::default(),
            feedback: None,
            control: None,
        };
        let sweep = problem.sweep(&[1.0]).unwrap();
        let root = &sweep.tracks[0].roots[0];
        assert!(!root.settled);
        // Each candidate is the root of its side's stiffness: omega = 1 or sqrt(1/2).
        let image = root.p.im;
        assert!(
            (image - 1.0).abs() < 1e-12 || (image - 0.5f64.sqrt()).abs() < 1e-12,
            "{image}"
        );
        assert!(root.damping_g.abs() < 1e-12, "undamped either way");
        // A consistent problem settles.
        let zero = Uncoupled;
        let settled = PkProblem {
            aero: &zero,
            ..problem
        };
        assert!(settled.sweep(&[1.0]).unwrap().tracks[0].roots[0].settled);
    }

    struct Uncoupled;

    impl GeneralisedAero for Uncoupled {
        fn forces(&self, _k: f64) -> Mat<c64> {
            Mat::zeros(1, 1)
        }

        fn semi_chord_m(&self) -> f64 {
            1.0
        }
    }

    #[test]
    fn the_mac_of_a_vector_with_itself_scaled_is_one_and_of_orthogonal_ones_zero() {
        let a = [c64::new(1.0, 2.0), c64::new(-0.5, 0.25)];
        let scaled: Vec<c64> = a.iter().map(|x| x * c64::new(0.0, -3.0)).collect();
        assert!((mac(&a, &scaled) - 1.0).abs() < 1e-15);
        let e1 = [c64::new(1.0, 0.0), c64::new(0.0, 0.0)];
        let e2 = [c64::new(0.0, 0.0), c64::new(0.0, 1.0)];
        assert_eq!(mac(&e1, &e2), 0.0);
    }
}
