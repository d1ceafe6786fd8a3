//! The p-k solver (issue 35, §1) against paths it does not share:
//!
//! - on Theodorsen's typical section, the flutter speed and frequency of the k (V-g) method,
//!   written here: at zero damping the motion is harmonic and both methods solve the same
//!   equation, by different algorithms (an iteration on `k` per root at each speed, against a
//!   search in `k` of the 2 x 2 eigenproblem's artificial damping);
//! - two uncoupled modes whose frequencies cross as the speed grows keep their names (the
//!   eigenvectors' correlation, not the rank in frequency), each following its closed form;
//! - a mode with the structure's `g` (a viscous `g omega_n m`) has the damping of its closed
//!   form, `-g / sqrt(1 - g^2 / 4)`: Nastran's sign (a decaying root's `g` is negative) and,
//!   to first order, the structure's `g`.

mod common;

use common::theodorsen::theodorsen;
use downwash::flutter::{GeneralisedAero, PkProblem, PkSettings, Structure};
use faer::{Mat, c64};
use std::f64::consts::PI;

/// Theodorsen's typical section (NACA Report 496) in plunge `h` (down) and pitch `alpha` (nose
/// up) about the elastic axis at `a b` behind mid-chord, per unit span. The generalised forces
/// are `[-L, M_alpha]`; their coefficients per unit dynamic pressure for motion at `e^(i omega
/// t)` follow from Theodorsen's lift and moment with `d/dt = i k U / b`.
struct TypicalSection {
    semi_chord_m: f64,
    a: f64,
}

impl TypicalSection {
    fn c(k: f64) -> c64 {
        if k == 0.0 {
            c64::new(1.0, 0.0)
        } else {
            theodorsen(k)
        }
    }
}

impl GeneralisedAero for TypicalSection {
    fn forces(&self, k: f64) -> Mat<c64> {
        let (b, a) = (self.semi_chord_m, self.a);
        let c = Self::c(k);
        let i = c64::new(0.0, 1.0);
        let pi = c64::new(PI, 0.0);
        let k2 = c64::new(k * k, 0.0);
        let ik = i * k;
        let mut q = Mat::zeros(2, 2);
        q[(0, 0)] = 2.0 * pi * k2 - 4.0 * pi * ik * c;
        q[(0, 1)] =
            (-2.0 * pi * ik - 2.0 * pi * k2 * a - 4.0 * pi * c - 4.0 * pi * ik * c * (0.5 - a)) * b;
        q[(1, 0)] = (-2.0 * pi * k2 * a + 4.0 * pi * ik * (a + 0.5) * c) * b;
        q[(1, 1)] = (-2.0 * pi * ik * (0.5 - a)
            + 2.0 * pi * k2 * (0.125 + a * a)
            + 4.0 * pi * (a + 0.5) * c
            + 4.0 * pi * ik * (a + 0.5) * (0.5 - a) * c)
            * (b * b);
        q
    }

    fn semi_chord_m(&self) -> f64 {
        self.semi_chord_m
    }
}

/// The classic case of the textbooks (Hodges and Pierce, "Introduction to Structural Dynamics
/// and Aeroelasticity", §5.5): mass ratio 20, radius of gyration squared 6/25, frequency
/// ratio 2/5, centre of mass 1/10 of the semi-chord behind the elastic axis, the elastic axis
/// at a = -1/5; b = 1 m, omega_theta = 1 rad/s, rho = 1 kg/m^3.
struct Case {
    section: TypicalSection,
    structure: Structure,
    density_kg_m3: f64,
}

fn hodges_case() -> Case {
    let (b, a, rho) = (1.0, -0.2, 1.0);
    let (mu, r2, sigma, x_alpha, omega_theta) = (20.0, 0.24, 0.4, 0.1, 1.0);
    let m = mu * PI * rho * b * b;
    let (s_alpha, i_alpha) = (m * x_alpha * b, m * r2 * b * b);
    let mut mass = Mat::zeros(2, 2);
    mass[(0, 0)] = m;
    mass[(0, 1)] = s_alpha;
    mass[(1, 0)] = s_alpha;
    mass[(1, 1)] = i_alpha;
    let mut stiffness = Mat::zeros(2, 2);
    stiffness[(0, 0)] = m * (sigma * omega_theta) * (sigma * omega_theta);
    stiffness[(1, 1)] = i_alpha * omega_theta * omega_theta;
    Case {
        section: TypicalSection { semi_chord_m: b, a },
        structure: Structure {
            mass,
            damping: Mat::zeros(2, 2),
            stiffness,
        },
        density_kg_m3: rho,
    }
}

/// The k method: at each `k` the eigenvalues `lambda = (1 + i g) / omega^2` of
/// `K^-1 (M + rho b^2 Q(k) / (2 k^2))`, the 2 x 2 problem solved by its characteristic
/// quadratic; `(omega, g)` of each, ordered by frequency.
fn k_method(case: &Case, k: f64) -> [(f64, f64); 2] {
    let b = case.section.semi_chord_m;
    let q = case.section.forces(k);
    let scale = case.density_kg_m3 * b * b / (2.0 * k * k);
    let s = &case.structure;
    let a = |i: usize, j: usize| -> c64 {
        (c64::new(s.mass[(i, j)], 0.0) + q[(i, j)] * scale) / s.stiffness[(i, i)]
    };
    let (trace, det) = (a(0, 0) + a(1, 1), a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0));
    let root = (trace * trace - 4.0 * det).sqrt();
    let mut out = [(trace + root) / 2.0, (trace - root) / 2.0].map(|lambda: c64| {
        let omega = 1.0 / lambda.re.sqrt();
        (omega, lambda.im / lambda.re)
    });
    out.sort_by(|x, y| x.0.total_cmp(&y.0));
    out
}

/// The flutter point of the k method: the lowest speed at which a branch's artificial damping
/// is zero, by bisection in `k` from a scan (a sign change where the branches swap their order
/// in frequency is not a zero, and is left out); `(U, omega)`.
fn k_method_flutter(case: &Case) -> (f64, f64) {
    let ks: Vec<f64> = (0..400).map(|i| 2.0 - i as f64 * 0.0049).collect();
    let mut found: Vec<(f64, f64)> = Vec::new();
    for branch in 0..2 {
        let g = |k: f64| k_method(case, k)[branch].1;
        for w in ks.windows(2) {
            if g(w[0]) * g(w[1]) > 0.0 {
                continue;
            }
            let (mut lo, mut hi) = (w[0], w[1]);
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                if g(lo) * g(mid) <= 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let k = 0.5 * (lo + hi);
            if g(k).abs() < 1e-9 {
                let omega = k_method(case, k)[branch].0;
                found.push((omega * case.section.semi_chord_m / k, omega));
            }
        }
    }
    found
        .into_iter()
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .expect("the k method found no flutter point")
}

#[test]
fn the_pk_flutter_point_of_theodorsens_typical_section_is_the_k_methods() {
    let case = hodges_case();
    let density = |_: f64| case.density_kg_m3;
    let problem = PkProblem {
        structure: &case.structure,
        aero: &case.section,
        density_kg_m3: &density,
        settings: PkSettings {
            k_floor: 1e-3,
            ..PkSettings::default()
        },
        feedback: None,
        control: None,
    };
    let speeds: Vec<f64> = (1..=50).map(|i| 0.05 * i as f64).collect();
    let sweep = problem.sweep(&speeds).unwrap();
    assert_eq!(sweep.tracks.len(), 2);
    let flutter = problem
        .flutter(&sweep)
        .unwrap()
        .expect("the section flutters below U = 2.5 b omega_theta");
    let (speed, omega) = k_method_flutter(&case);
    common::say(&format!(
        "typical section: p-k U_F = {:.6} b omega_theta at {:.6} omega_theta; k method {speed:.6} at {omega:.6}",
        flutter.velocity_m_s,
        flutter.frequency_hz * 2.0 * PI
    ));
    common::assert_close(flutter.velocity_m_s, speed, 1e-6, "flutter speed");
    common::assert_close(
        flutter.frequency_hz * 2.0 * PI,
        omega,
        1e-6,
        "flutter frequency",
    );
    assert!(flutter.slope > 0.0, "damping rises through the crossing");
    // Below flutter every root is damped; the in-vacuo frequencies start the tracks.
    let first = &sweep.tracks[0].roots[0];
    assert!(first.damping_g < 0.0 && sweep.tracks[1].roots[0].damping_g < 0.0);
    assert!(first.frequency_hz < sweep.tracks[1].roots[0].frequency_hz);
}

/// `Q = diag(c, 0)`: a real, uncoupled aerodynamic stiffness on the first mode only.
struct Uncoupled {
    c: f64,
}

impl GeneralisedAero for Uncoupled {
    fn forces(&self, _k: f64) -> Mat<c64> {
        let mut q = Mat::zeros(2, 2);
        q[(0, 0)] = c64::new(-self.c, 0.0);
        q
    }

    fn semi_chord_m(&self) -> f64 {
        1.0
    }
}

#[test]
fn two_uncoupled_modes_whose_frequencies_cross_keep_their_names() {
    // omega_1 = 1, omega_2 = 2 rad/s; the first stiffens by q c, so its frequency passes the
    // second's at q c = 3 (U = sqrt(6) with rho = 1, c = 1). The second carries g = 0.04.
    let g = 0.04;
    let mut damping = Mat::zeros(2, 2);
    damping[(1, 1)] = g * 2.0;
    let structure = Structure {
        mass: Mat::identity(2, 2),
        damping,
        stiffness: Mat::from_fn(2, 2, |i, j| if i == j { [1.0, 4.0][i] } else { 0.0 }),
    };
    let aero = Uncoupled { c: 1.0 };
    let density = |_: f64| 1.0;
    let problem = PkProblem {
        structure: &structure,
        aero: &aero,
        density_kg_m3: &density,
        settings: PkSettings::default(),
        feedback: None,
        control: None,
    };
    let speeds: Vec<f64> = (1..=40).map(|i| 0.1 * i as f64).collect();
    let sweep = problem.sweep(&speeds).unwrap();
    let (first, second) = (&sweep.tracks[0], &sweep.tracks[1]);
    for (s, &u) in speeds.iter().enumerate() {
        let omega = (1.0 + 0.5 * u * u).sqrt();
        common::assert_close(
            first.roots[s].frequency_hz * 2.0 * PI,
            omega,
            1e-9,
            "the stiffened mode's frequency",
        );
        assert!(
            first.roots[s].vector[1].norm() < 1e-9 * first.roots[s].vector[0].norm(),
            "the first track stays the first mode at {u} m/s"
        );
        common::assert_close(
            second.roots[s].damping_g,
            -g / (1.0 - g * g / 4.0).sqrt(),
            1e-9,
            "the damped mode's g (negative: it decays)",
        );
    }
    let last = speeds.len() - 1;
    assert!(
        first.roots[last].frequency_hz > second.roots[last].frequency_hz,
        "the frequencies crossed: sorting by frequency would have swapped the names"
    );
    assert_eq!(problem.flutter(&sweep).unwrap(), None, "nothing flutters");
}

/// `Q = i k diag(d)`: an aerodynamic damping `-q b d / (U k) k = -rho U b d / 2` on each
/// mode, uncoupled, which cancels a structural damping `B` at `U = 2 B / (rho b d)`.
struct NegativeDamping;

impl GeneralisedAero for NegativeDamping {
    fn forces(&self, k: f64) -> Mat<c64> {
        Mat::from_fn(2, 2, |i, j| {
            if i == j {
                c64::new(0.0, k)
            } else {
                c64::new(0.0, 0.0)
            }
        })
    }

    fn semi_chord_m(&self) -> f64 {
        1.0
    }
}

#[test]
fn the_flutter_speed_is_the_lowest_crossing_even_within_one_interval() {
    // The first mode (1 rad/s) loses its damping at 1.02 m/s, the second (2 rad/s) at 1.04
    // m/s: both inside the sweep's interval [1.0, 1.05], the first found first.
    let structure = Structure {
        mass: Mat::identity(2, 2),
        damping: Mat::from_fn(2, 2, |i, j| if i == j { [0.51, 0.52][i] } else { 0.0 }),
        stiffness: Mat::from_fn(2, 2, |i, j| if i == j { [1.0, 4.0][i] } else { 0.0 }),
    };
    let density = |_: f64| 1.0;
    let problem = PkProblem {
        structure: &structure,
        aero: &NegativeDamping,
        density_kg_m3: &density,
        settings: PkSettings::default(),
        feedback: None,
        control: None,
    };
    let speeds: Vec<f64> = (1..=30).map(|i| 0.05 * i as f64).collect();
    let sweep = problem.sweep(&speeds).unwrap();
    let flutter = problem.flutter(&sweep).unwrap().expect("both modes cross");
    assert_eq!(flutter.mode, 0);
    common::assert_close(flutter.velocity_m_s, 1.02, 1e-8, "the lowest crossing");
    common::assert_close(
        flutter.frequency_hz * 2.0 * PI,
        1.0,
        1e-8,
        "undamped, the mode's own frequency",
    );
    assert!(flutter.slope > 0.0);
}

/// Strip theory on a span: Theodorsen's section forces in the section's coordinates (`h` down
/// at the elastic axis, `alpha`), which are `x_section = S x` of the coordinates `x`, carried
/// to them by virtual work, `span S^T Q S`.
struct Strip {
    section: TypicalSection,
    to_section: [[f64; 2]; 2],
    span_m: f64,
}

impl GeneralisedAero for Strip {
    fn forces(&self, k: f64) -> Mat<c64> {
        let q = self.section.forces(k);
        let s = &self.to_section;
        Mat::from_fn(2, 2, |i, j| {
            let mut sum = c64::new(0.0, 0.0);
            for r in 0..2 {
                for c in 0..2 {
                    sum += q[(r, c)] * (s[r][i] * s[c][j]);
                }
            }
            sum * self.span_m
        })
    }

    fn semi_chord_m(&self) -> f64 {
        self.section.semi_chord_m
    }
}

/// The second, independent path of issue 35 §2 on a case where strip theory holds: a rigid,
/// rectangular wing of aspect ratio 30 (chord 1 m, 60 x 8 boxes of 0.25 x 0.125 m per half) on
/// springs at its elastic axis, with the typical section's parameters of [`hodges_case`] per
/// unit span (omega_theta = 20 rad/s, sea level, Mach 0.05). Its coordinates are the gust
/// response's rigid plunge and pitch about the CG (`Freedom::HeavePitch`), its forces the
/// DLM's tables through [`DlmForces`]; the same p-k solver with Theodorsen's strips (whose
/// flutter point is the section's) gives the point the DLM must reach, within the tip
/// relief's bound (measured: 1.1 % high in speed and 0.9 % in frequency, against the bound
/// 5.0 % of the DLM's own r = 0.907).
#[test]
fn a_wing_of_aspect_ratio_30_on_springs_flutters_where_strip_theory_says() {
    use downwash::aeroelastic::FlexibleAircraft;
    use downwash::flutter::DlmForces;
    use downwash::gust::FlightPointTables;
    use downwash::gust::modal::Freedom;
    let (b, a, x_alpha, mu, r2): (f64, f64, f64, f64, f64) = (0.5, -0.2, 0.1, 20.0, 0.24);
    let (sigma, omega_theta, rho, span, mach): (f64, f64, f64, f64, f64) =
        (0.4, 20.0, 1.225, 15.0, 0.05);
    let mass_per_span = mu * PI * rho * b * b;
    // The leading edge at x = 0: the elastic axis at b (1 + a), the CG x_alpha b behind it.
    let x_axis = b + a * b;
    let x_cg = x_axis + x_alpha * b;
    let inertia_axis = mass_per_span * r2 * b * b;
    let inertia_cg = inertia_axis - mass_per_span * (x_alpha * b).powi(2);
    let speed = mach * 340.294;
    let q = 0.5 * rho * speed * speed;
    let aircraft = downwash::model::Aircraft::from_toml(
        &format!(
            "
[reference]
area = {area}
chord = 1.0
span = {full_span}
moment_point = [0.25, 0.0, 0.0]

[[surface]]
name = \"wing\"
mirror = true
n_chord = 8

[[surface.section]]
leading_edge = [0.0, 0.0, 0.0]
chord = 1.0
twist_deg = 0.0
n_span = {n_span}

[[surface.section]]
leading_edge = [0.0, {span}, 0.0]
chord = 1.0
twist_deg = 0.0

[mass]
total = {}
cg = [{x_cg}, 0.0, 0.0]
pitch_inertia = {}

[[flight_point]]
mach = {mach}
altitude_m = 0.0
q_pa = {q}
",
            2.0 * span * mass_per_span,
            2.0 * span * inertia_cg,
            area = 2.0 * span,
            full_span = 2.0 * span,
            n_span = (4.0 * span) as usize,
        ),
        "spring_mounted_wing.toml",
    )
    .unwrap();
    let flexible = FlexibleAircraft::new(&aircraft, false).unwrap();
    let grid = [
        0.0, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.65, 0.8, 1.0, 1.25, 1.5,
    ];
    let tables = FlightPointTables::new(
        &flexible,
        aircraft.mass.as_ref().unwrap(),
        1.0,
        &aircraft.flight_points[0],
        Freedom::HeavePitch,
        &grid,
    )
    .unwrap();
    let modal = &tables.modal;
    common::assert_close(modal.mass[(0, 0)], span * mass_per_span, 1e-12, "half mass");
    common::assert_close(modal.mass[(1, 1)], span * inertia_cg, 1e-12, "half inertia");
    // A point at x rises by h - theta (x - x_cg): the springs act on the axis's rise.
    let d = x_axis - x_cg;
    let (k_h, k_theta) = (
        span * mass_per_span * (sigma * omega_theta).powi(2),
        span * inertia_axis * omega_theta * omega_theta,
    );
    let stiffness = Mat::from_fn(2, 2, |i, j| match (i, j) {
        (0, 0) => k_h,
        (1, 1) => k_h * d * d + k_theta,
        _ => -k_h * d,
    });
    let structure = Structure {
        mass: modal.mass.clone(),
        damping: Mat::zeros(2, 2),
        stiffness,
    };
    let dlm = DlmForces {
        tables: &tables.tables,
        coordinates: 2,
        semi_chord_m: b,
    };
    // The section's plunge is down at the axis, its pitch the wing's.
    let strip = Strip {
        section: TypicalSection { semi_chord_m: b, a },
        to_section: [[-1.0, d], [0.0, 1.0]],
        span_m: span,
    };
    let density = |_: f64| rho;
    let speeds: Vec<f64> = (0..=56).map(|i| 12.0 + 0.5 * i as f64).collect();
    let flutter = |aero: &dyn GeneralisedAero| {
        let problem = PkProblem {
            structure: &structure,
            aero,
            density_kg_m3: &density,
            settings: PkSettings {
                k_floor: 1e-3,
                ..PkSettings::default()
            },
            feedback: None,
            control: None,
        };
        let sweep = problem.sweep(&speeds).unwrap();
        let highest_k = sweep
            .tracks
            .iter()
            .flat_map(|t| t.roots.iter().map(|r| r.k))
            .fold(0.0, f64::max);
        assert!(
            highest_k < 1.5,
            "every root within the table: k {highest_k}"
        );
        problem.flutter(&sweep).unwrap().expect("it flutters")
    };
    let (with_dlm, with_strips) = (flutter(&dlm), flutter(&strip));
    common::say(&format!(
        "aspect ratio 30 on springs: the DLM flutters at {:.4} m/s, {:.4} Hz; strip theory at {:.4} m/s, {:.4} Hz",
        with_dlm.velocity_m_s,
        with_dlm.frequency_hz,
        with_strips.velocity_m_s,
        with_strips.frequency_hz
    ));
    // Theodorsen's flutter speed of the section, scaled: U_F = 2.1839 b omega_theta.
    common::assert_close(
        with_strips.velocity_m_s,
        2.183915 * b * omega_theta,
        1e-5,
        "strip theory's flutter speed is the section's",
    );
    // The tip relief: the DLM's steady lift per unit pitch is a fraction r of the strips'
    // (about AR / (AR + 2)). Were every force scaled by r, the flutter dynamic pressure would
    // grow by 1 / r and the speed by 1 / sqrt(r); the relief is not uniform (the tip's strips
    // lose most), so the DLM's point must lie within that of the strips'.
    let lift = |aero: &dyn GeneralisedAero| aero.forces(0.0)[(0, 1)].re;
    let r = lift(&dlm) / lift(&strip);
    let bound = 1.0 / r.sqrt() - 1.0;
    common::say(&format!(
        "tip relief r = {r:.4}: within {:.2} % of strip theory",
        100.0 * bound
    ));
    assert!(r > 0.9 && r < 1.0, "the DLM's lift is a little less: {r}");
    common::assert_close(
        with_dlm.velocity_m_s,
        with_strips.velocity_m_s,
        bound,
        "the DLM's flutter speed against strip theory's",
    );
    common::assert_close(
        with_dlm.frequency_hz,
        with_strips.frequency_hz,
        bound,
        "the DLM's flutter frequency against strip theory's",
    );
}

/// Theodorsen's strips on a cantilever's modes: each coordinate's plunge (down) and pitch at
/// the elastic axis along the span, by three-point Gauss quadrature on every beam element
/// (the element's own shape functions: Hermite cubics for the plunge, linear for the twist).
struct StripWing {
    section: TypicalSection,
    /// Per quadrature point: its weight [m] and per coordinate `[h down, alpha]`.
    points: Vec<(f64, Vec<[f64; 2]>)>,
}

impl StripWing {
    fn of(
        structure: &downwash::structure::Structure,
        shapes: &[Vec<f64>],
        section: TypicalSection,
    ) -> Self {
        let beam = &structure.beams[0];
        let (gauss, weights) = (
            [-(0.6f64).sqrt(), 0.0, (0.6f64).sqrt()],
            [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0],
        );
        let mut points = Vec::new();
        for node in 0..beam.nodes.len() - 1 {
            let length = (beam.nodes[node + 1] - beam.nodes[node]).norm();
            for (xi, w) in gauss.iter().zip(weights) {
                let s = 0.5 * (1.0 + xi);
                let (h1, h2, h3, h4) = (
                    1.0 - 3.0 * s * s + 2.0 * s * s * s,
                    length * (s - 2.0 * s * s + s * s * s),
                    3.0 * s * s - 2.0 * s * s * s,
                    length * (-s * s + s * s * s),
                );
                let per_mode = shapes
                    .iter()
                    .map(|shape| {
                        let (t0, r0) = beam.node_motion(node, shape);
                        let (t1, r1) = beam.node_motion(node + 1, shape);
                        // Along +y, a rotation about x lifts the beam: dz/dy = rx.
                        let rise = h1 * t0.z + h2 * r0.x + h3 * t1.z + h4 * r1.x;
                        let twist = (1.0 - s) * r0.y + s * r1.y;
                        [-rise, twist]
                    })
                    .collect();
                points.push((0.5 * w * length, per_mode));
            }
        }
        Self { section, points }
    }
}

impl GeneralisedAero for StripWing {
    fn forces(&self, k: f64) -> Mat<c64> {
        let q = self.section.forces(k);
        let n = self.points[0].1.len();
        let mut out = Mat::zeros(n, n);
        for (weight, s) in &self.points {
            for i in 0..n {
                for j in 0..n {
                    for r in 0..2 {
                        for c in 0..2 {
                            out[(i, j)] += q[(r, c)] * (s[i][r] * s[j][c] * weight);
                        }
                    }
                }
            }
        }
        out
    }

    fn semi_chord_m(&self) -> f64 {
        self.section.semi_chord_m
    }
}

const GOLAND: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/aircraft/goland.toml");

/// The Goland wing's model.
fn goland() -> downwash::model::Aircraft {
    downwash::model::Aircraft::from_file(std::path::Path::new(GOLAND)).unwrap()
}

/// `downwash flutter --json` of the clamped Goland wing at sea level, incompressible, at the
/// speeds `velocities` (`FIRST:LAST:COUNT`), with `more` flags.
fn goland_at_sea_level(velocities: &str, more: &[&str]) -> serde_json::Value {
    let mut args = clamped_goland_at_sea_level("0", velocities, &["--json"]);
    args.extend_from_slice(more);
    common::json(&args)
}

/// Issue 35 §2: the Goland wing (`sweeps/aircraft/goland.toml`) at sea level, incompressible.
///
/// - Its three modes below 40 Hz with Theodorsen's strips, by the p-k solver, flutter where
///   Goland's exact solution of the same strip theory does: 137.2 m/s at 70.7 rad/s (Goland,
///   J. Appl. Mech. 12, 1945, as quoted by Patil, Hodges and Cesnik, J. Aircraft 38(1), 2001,
///   Table 2, whose own beam model gives 135.6 m/s and 70.2 rad/s). Measured 0.24 % low in
///   speed and 0.9 % in frequency; the tolerance, 1.5 %, is about the spread of the published
///   strip-theory results (Patil's is 1.2 % below Goland's): three finite-element modes stand
///   in for Goland's exact, untruncated solution.
/// - `downwash flutter` (the DLM on the same modes) flutters later: the strips ignore the tip
///   relief, which on a semi-span of aspect ratio 3.3 is large. Its speed must lie within the
///   bound `1/sqrt(r) - 1` of the strips', with `r` the DLM's steady aerodynamic stiffness of
///   the torsion mode over the strips' (r = 0.59, a bound of 30 %; measured 15 % above the
///   strips at 8 x 20 boxes per half, and 12 x 30 boxes move it by 0.4 %, 16 x 40 by 0.2 %
///   more: the lattice is converged well within the bound). Its frequency stays within 3 % of
///   the strips' (measured 1.3 %).
#[test]
fn the_goland_wing_flutters_where_goland_says_and_the_dlm_within_the_tip_relief() {
    use downwash::flutter::Crossing;
    let aircraft = goland();
    let structure = downwash::structure::Structure::new(&aircraft, false).unwrap();
    let modes: Vec<_> = structure
        .clamped_modes(10)
        .unwrap()
        .into_iter()
        .filter(|m| m.frequency_hz <= 40.0)
        .collect();
    assert_eq!(modes.len(), 3, "bending, torsion, second bending");
    let b = 0.5 * 1.8288;
    let strips = StripWing::of(
        &structure,
        &modes.iter().map(|m| m.shape.clone()).collect::<Vec<_>>(),
        TypicalSection {
            semi_chord_m: b,
            // The elastic axis at 33 % of the chord: (0.66 b - b) / b behind mid-chord.
            a: -0.34,
        },
    );
    let omega = |m: &downwash::structure::dynamics::Mode| 2.0 * PI * m.frequency_hz;
    let n = modes.len();
    let structure_matrices = Structure {
        mass: Mat::identity(n, n),
        damping: Mat::zeros(n, n),
        stiffness: Mat::from_fn(n, n, |i, j| {
            if i == j {
                omega(&modes[i]).powi(2)
            } else {
                0.0
            }
        }),
    };
    let density = |_: f64| 1.225;
    let problem = PkProblem {
        structure: &structure_matrices,
        aero: &strips,
        density_kg_m3: &density,
        settings: PkSettings::default(),
        feedback: None,
        control: None,
    };
    let speeds: Vec<f64> = (0..=24).map(|i| 100.0 + 5.0 * f64::from(i)).collect();
    let sweep = problem.sweep(&speeds).unwrap();
    let strip_point: Crossing = problem
        .flutter(&sweep)
        .unwrap()
        .expect("the strips flutter");
    let strip_omega = 2.0 * PI * strip_point.frequency_hz;
    common::say(&format!(
        "Goland, strips: {:.2} m/s at {strip_omega:.2} rad/s",
        strip_point.velocity_m_s
    ));
    common::assert_close(
        strip_point.velocity_m_s,
        137.2,
        0.015,
        "Goland's flutter speed",
    );
    common::assert_close(strip_omega, 70.7, 0.015, "Goland's flutter frequency");

    let value = goland_at_sea_level("100:220:25", &[]);
    assert_eq!(value["modes"].as_array().unwrap().len(), 3);
    let flutter = &value["flutter"];
    let dlm_speed = flutter["velocity_m_s"].as_f64().unwrap();
    let dlm_omega = 2.0 * PI * flutter["frequency_hz"].as_f64().unwrap();
    assert_eq!(flutter["mode"], 2, "the torsion mode flutters");
    assert!(value["divergence"].is_null(), "no divergence below 220 m/s");
    // The torsion mode's aerodynamic stiffness, DLM over strips, from the DLM's own tables.
    let flexible = downwash::aeroelastic::FlexibleAircraft::new(&aircraft, false).unwrap();
    let model = downwash::flutter::FlutterModel::new(
        &flexible,
        None,
        1.8288,
        0.0,
        downwash::gust::modal::Freedom::Clamped,
        40.0,
        &downwash::flutter::reduced_frequencies_to(2.0),
    )
    .unwrap();
    let r = model.forces().forces(0.0)[(1, 1)].re / strips.forces(0.0)[(1, 1)].re;
    let bound = 1.0 / r.sqrt() - 1.0;
    common::say(&format!(
        "Goland, DLM: {dlm_speed:.2} m/s at {dlm_omega:.2} rad/s; tip relief r = {r:.4}, bound {:.1} %",
        100.0 * bound
    ));
    assert!(r > 0.5 && r < 1.0, "the DLM loads the twist less: {r}");
    assert!(
        dlm_speed > strip_point.velocity_m_s
            && dlm_speed < strip_point.velocity_m_s * (1.0 + bound),
        "the DLM's flutter speed {dlm_speed} within the tip relief's bound above the strips' {}",
        strip_point.velocity_m_s
    );
    common::assert_close(dlm_omega, strip_omega, 0.03, "the DLM's flutter frequency");
}

/// Issue 35 §2: the p-k sweep's zero-frequency crossing of the Goland wing is `downwash
/// divergence`'s speed at the same Mach to 1e-3. The two share the lattice and the beam but
/// nothing after them: the static path solves the aeroelastic eigenproblem on every DOF of
/// the beam with the steady VLM; the p-k path projects the DLM's k = 0 forces on the modes
/// below 200 Hz and follows a root of the dynamic equation to its zero-frequency crossing
/// by bisection (measured 3e-5 apart; with the modes below 40 Hz alone, 9e-3).
#[test]
fn the_goland_wings_pk_divergence_is_the_static_divergence() {
    let static_q =
        common::json(&["divergence", GOLAND, "--mach", "0", "--json"])["q_divergence_symmetric_pa"]
            .as_f64()
            .unwrap();
    let static_speed = (2.0 * static_q / 1.225).sqrt();
    let value = goland_at_sea_level("100:450:36", &["--max-frequency-hz", "200"]);
    common::assert_close(
        value["density_kg_m3"].as_f64().unwrap(),
        1.225,
        1e-12,
        "ISA at sea level",
    );
    let divergence = &value["divergence"];
    common::say(&format!(
        "Goland: static divergence {static_speed:.3} m/s, p-k {:.3} m/s",
        divergence["velocity_m_s"]
    ));
    common::assert_close(
        divergence["velocity_m_s"].as_f64().unwrap(),
        static_speed,
        1e-3,
        "the p-k divergence speed against downwash divergence",
    );
    assert_eq!(divergence["frequency_hz"].as_f64().unwrap(), 0.0);
}

/// Issue 35 §1: the tables' grid in k is converged. Every interval of the flutter table halved
/// (its midpoints solved, not interpolated) moves the Goland wing's flutter point by under
/// 1e-3 in speed and frequency (measured 1e-6).
#[test]
fn halving_the_reduced_frequency_grid_moves_the_flutter_point_by_under_1e_3() {
    use downwash::flutter::{FlutterModel, PkSettings, reduced_frequencies_to};
    let aircraft = goland();
    let flexible = downwash::aeroelastic::FlexibleAircraft::new(&aircraft, false).unwrap();
    let grid = reduced_frequencies_to(3.0);
    let mut halved = vec![grid[0]];
    for w in grid.windows(2) {
        halved.push(0.5 * (w[0] + w[1]));
        halved.push(w[1]);
    }
    let speeds: Vec<f64> = (0..=24).map(|i| 100.0 + 5.0 * f64::from(i)).collect();
    let point = |grid: &[f64]| {
        let model = FlutterModel::new(
            &flexible,
            None,
            1.8288,
            0.0,
            downwash::gust::modal::Freedom::Clamped,
            40.0,
            grid,
        )
        .unwrap();
        let analysis = model
            .analyse(&speeds, 1.225, PkSettings::default())
            .unwrap();
        analysis.flutter.expect("it flutters")
    };
    let (coarse, fine) = (point(&grid), point(&halved));
    common::say(&format!(
        "Goland's flutter point: {:.5} m/s {:.5} Hz on {} k, {:.5} m/s {:.5} Hz on {}",
        coarse.velocity_m_s,
        coarse.frequency_hz,
        grid.len(),
        fine.velocity_m_s,
        fine.frequency_hz,
        halved.len()
    ));
    common::assert_close(coarse.velocity_m_s, fine.velocity_m_s, 1e-3, "speed");
    common::assert_close(coarse.frequency_hz, fine.frequency_hz, 1e-3, "frequency");
}

/// `downwash flutter --out`: the JSON on standard output is the folder's; the CSV holds every
/// mode at every speed with the JSON's numbers; both figures name the flight point and the
/// units, mark the crossing, and have a legend key per line; bad flags are input errors that
/// name the flag.
#[test]
fn flutter_writes_its_json_csv_and_figures_and_names_bad_flags() {
    let scratch = common::Scratch::new("flutter-out");
    let folder = scratch.0.join("goland");
    let folder_text = folder.display().to_string();
    let printed = common::json(&[
        "flutter",
        GOLAND,
        "--symmetry",
        "clamped",
        "--velocities",
        "100:200:11",
        "--json",
        "--out",
        &folder_text,
    ]);
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(folder.join("flutter.json")).unwrap())
            .unwrap();
    assert_eq!(printed, written);
    assert_eq!(printed["condition"], "flight point 1");
    common::assert_close(
        printed["mach"].as_f64().unwrap(),
        0.3,
        1e-15,
        "flight point 1's Mach",
    );
    let modes = printed["modes"].as_array().unwrap();
    let rows = common::read_csv(&folder.join("flutter.csv"));
    assert_eq!(rows.len(), modes.len() * 11, "every mode at every speed");
    for row in &rows {
        let mode: usize = row["mode"].parse().unwrap();
        let speed: f64 = row["velocity_m_s"].parse().unwrap();
        let i = ((speed - 100.0) / 10.0).round() as usize;
        let json_mode = &modes[mode - 1];
        common::assert_close(
            speed,
            json_mode["velocity_m_s"][i].as_f64().unwrap(),
            1e-14,
            "speed",
        );
        let g: f64 = row["damping_g"].parse().unwrap();
        assert_eq!(
            g,
            json_mode["damping_g"][i].as_f64().unwrap(),
            "g of mode {mode} at {speed}"
        );
    }
    let flutter_speed = printed["flutter"]["velocity_m_s"].as_f64().unwrap();
    for name in ["v_g.svg", "v_f.svg"] {
        let svg = std::fs::read_to_string(folder.join(name)).unwrap();
        common::figures::assert_trustworthy_figure(name, &svg);
        let marked = format!("flutter {flutter_speed:.1} m/s");
        assert!(
            common::figures::texts(&svg)
                .iter()
                .any(|t| t.starts_with(&marked)),
            "{name} marks {marked}"
        );
    }
    common::assert_input_error(
        &["flutter", GOLAND, "--velocities", "200:100:5"],
        &["--velocities", "200:100:5", "0 < FIRST < LAST"],
    );
    common::assert_input_error(
        &["flutter", GOLAND, "--velocities", "100:200"],
        &["--velocities", "FIRST:LAST:COUNT"],
    );
    common::assert_input_error(
        &["flutter", GOLAND, "--symmetry", "anti"],
        &["--symmetry", "anti", "roll"],
    );
    common::assert_input_error(
        &[
            "flutter",
            GOLAND,
            "--mach",
            "0",
            "--altitude-m",
            "0",
            "--symmetry",
            "clamped",
        ],
        &["--velocities", "Mach 0"],
    );
    common::assert_input_error(
        &["flutter", GOLAND, "--symmetry", "sym"],
        &["mass.pitch_inertia", "--symmetry clamped"],
    );
    common::assert_input_error(
        &[
            "flutter",
            GOLAND,
            "--symmetry",
            "clamped",
            "--velocities",
            "1e-306:1:2",
        ],
        &["--velocities", "more than the 50"],
    );
    common::assert_input_error(
        &[
            "flutter",
            GOLAND,
            "--symmetry",
            "clamped",
            "--max-frequency-hz",
            "1e308",
        ],
        &["--max-frequency-hz", "up to 10000 Hz"],
    );
    common::assert_input_error(
        &["flutter", GOLAND, "--flight-point", "2"],
        &["--flight-point", "1 flight points"],
    );
}

/// A controller that feeds back nothing, and one that feeds one coordinate's rate back as a
/// moment on it: `F = -c x_j'` at `p = i omega` is `-i omega c` on the diagonal.
struct RateGain {
    coordinate: usize,
    gain: f64,
    size: usize,
}

impl downwash::flutter::Feedback for RateGain {
    fn forces(&self, _speed_m_s: f64, omega: f64) -> Mat<c64> {
        let mut f = Mat::zeros(self.size, self.size);
        f[(self.coordinate, self.coordinate)] = c64::new(0.0, -omega * self.gain);
        f
    }
}

/// The typical section's flutter determinant with a pitch-rate gain, written out for its two
/// coordinates: `det(K - omega^2 M + i omega c E_11 - q Q(k)) = 0`, `k = omega b / U`,
/// solved for `(U, omega)` by Newton's method from `start` (finite-difference Jacobian).
fn determinant_flutter(case: &Case, gain: f64, start: (f64, f64)) -> (f64, f64) {
    let b = case.section.semi_chord_m;
    let s = &case.structure;
    let residual = |u: f64, omega: f64| -> c64 {
        let q = 0.5 * case.density_kg_m3 * u * u;
        let aero = case.section.forces(omega * b / u);
        let entry = |i: usize, j: usize| {
            let rate = if (i, j) == (1, 1) {
                c64::new(0.0, omega * gain)
            } else {
                c64::new(0.0, 0.0)
            };
            c64::new(s.stiffness[(i, j)] - omega * omega * s.mass[(i, j)], 0.0) + rate
                - aero[(i, j)] * q
        };
        entry(0, 0) * entry(1, 1) - entry(0, 1) * entry(1, 0)
    };
    let (mut u, mut omega) = start;
    for _ in 0..50 {
        let r = residual(u, omega);
        let (du, dw) = (1e-7 * u, 1e-7 * omega);
        let ru = (residual(u + du, omega) - r) / du;
        let rw = (residual(u, omega + dw) - r) / dw;
        // [ru.re rw.re; ru.im rw.im] [delta_u, delta_w] = -[r.re, r.im]
        let det = ru.re * rw.im - rw.re * ru.im;
        let step_u = -(r.re * rw.im - rw.re * r.im) / det;
        let step_w = -(ru.re * r.im - r.re * ru.im) / det;
        u += step_u;
        omega += step_w;
        if step_u.abs() < 1e-13 * u && step_w.abs() < 1e-13 * omega {
            break;
        }
    }
    assert!(
        residual(u, omega).norm() < 1e-9 * residual(0.5 * u, omega).norm(),
        "Newton converged on the determinant"
    );
    (u, omega)
}

/// Issue 35 §3, the closed loop's closed forms: a zero controller gives the open loop exactly
/// (every root of the sweep, bit for bit), and a pitch-rate gain on Theodorsen's typical
/// section moves the flutter point to the root of the flutter determinant written out by hand,
/// to 1e-6 (the determinant is harmonic, so at `g = 0` it is the p-k equation's, solved here by
/// Newton's method on `(U, omega)` rather than by the eigenproblem iterated on `k`).
#[test]
fn a_zero_controller_is_the_open_loop_and_a_rate_gain_moves_flutter_as_the_determinant_says() {
    let case = hodges_case();
    let density = |_: f64| case.density_kg_m3;
    let settings = PkSettings {
        k_floor: 1e-3,
        ..PkSettings::default()
    };
    let speeds: Vec<f64> = (1..=60).map(|i| 0.05 * i as f64).collect();
    fn problem<'a>(
        case: &'a Case,
        density: &'a (dyn Fn(f64) -> f64 + Sync),
        settings: PkSettings,
        feedback: Option<&'a dyn downwash::flutter::Feedback>,
    ) -> PkProblem<'a> {
        PkProblem {
            structure: &case.structure,
            aero: &case.section,
            density_kg_m3: density,
            settings,
            feedback,
            control: None,
        }
    }
    let open = problem(&case, &density, settings, None);
    let open_sweep = open.sweep(&speeds).unwrap();
    let zero = RateGain {
        coordinate: 1,
        gain: 0.0,
        size: 2,
    };
    assert_eq!(
        problem(&case, &density, settings, Some(&zero))
            .sweep(&speeds)
            .unwrap(),
        open_sweep
    );
    let open_point = open.flutter(&open_sweep).unwrap().unwrap();
    // About 5 % of critical damping on the pitch: c = 2 zeta I_alpha omega_theta.
    let gain = 2.0 * 0.05 * case.structure.mass[(1, 1)];
    let damper = RateGain {
        coordinate: 1,
        gain,
        size: 2,
    };
    let closed = problem(&case, &density, settings, Some(&damper));
    let closed_point = closed
        .flutter(&closed.sweep(&speeds).unwrap())
        .unwrap()
        .unwrap();
    let (speed, omega) = determinant_flutter(
        &case,
        gain,
        (open_point.velocity_m_s, 2.0 * PI * open_point.frequency_hz),
    );
    common::say(&format!(
        "typical section with a pitch damper: p-k {:.6} at {:.6}, determinant {speed:.6} at {omega:.6} (open loop {:.6})",
        closed_point.velocity_m_s,
        2.0 * PI * closed_point.frequency_hz,
        open_point.velocity_m_s
    ));
    assert!(
        (closed_point.velocity_m_s / open_point.velocity_m_s - 1.0).abs() > 0.01,
        "the gain moves the flutter point"
    );
    common::assert_close(
        closed_point.velocity_m_s,
        speed,
        1e-6,
        "closed-loop flutter speed",
    );
    common::assert_close(
        2.0 * PI * closed_point.frequency_hz,
        omega,
        1e-6,
        "closed-loop flutter frequency",
    );
}

/// Issue 35 §1: `downwash check` reports CS-25.629's flutter margin at every flight point flown
/// at V_D: the speed `downwash flutter` finds there (the same sweep) against 1.15 V_D, and says
/// whether it clears it. The Goland wing at Mach 0.3 (V_D 102.1 m/s) clears it; at Mach 0.45
/// (153.1 m/s) it does not. A model without a point at V_D says so.
#[test]
fn check_reports_the_flutter_margin_against_1_15_v_d() {
    let scratch = common::Scratch::new("flutter-check");
    let text = std::fs::read_to_string(GOLAND).unwrap();
    let at = |mach: f64, q: f64| {
        text.replace(
            "mach = 0.3\naltitude_m = 0.0\nq_pa = 6383.5",
            &format!("mach = {mach}\naltitude_m = 0.0\nq_pa = {q}\ndesign_speed = \"dive\""),
        )
    };
    for (name, mach, verdict) in [
        ("slow.toml", 0.3, "clear"),
        ("fast.toml", 0.45, "NOT CLEAR"),
    ] {
        let speed = mach * 340.294;
        let model = scratch.file(name, &at(mach, 0.5 * 1.225 * speed * speed));
        let flutter = common::json(&["flutter", &model, "--symmetry", "clamped", "--json"]);
        let v_f = flutter["flutter"]["velocity_m_s"].as_f64().unwrap();
        let check = String::from_utf8(common::downwash_ok(&["check", &model]).stdout).unwrap();
        let line = check
            .lines()
            .find(|l| l.contains("flutter margin at flight point 1"))
            .unwrap_or_else(|| panic!("no margin in: {check}"));
        assert!(line.contains("(clamped,"), "{line}");
        assert!(line.contains(&format!("flutter at {v_f:.1} m/s")), "{line}");
        let margin = v_f / (1.15 * speed);
        assert!(
            line.contains(&format!("{margin:.3} x 1.15 V_D: {verdict}")),
            "{line}"
        );
    }
    let check = String::from_utf8(common::downwash_ok(&["check", GOLAND]).stdout).unwrap();
    assert!(check.contains("no flight point is flown at V_D"), "{check}");
}

/// Issue 35 §1, the free aircraft's antisymmetric case: a stiff Goland wing (every elastic mode
/// above 40 Hz) on a fuselage free to roll has one coordinate, the rigid roll. Its aerodynamic
/// damping in the DLM's tables, `b Im Q(k) / k` at k = 1e-4 (solved there, not interpolated),
/// is the roll damping the steady VLM gives with the half model's antisymmetric images: the
/// test rolls the lattice itself (each panel's collocation point rises by `phi y`, its load
/// point's force does work on `phi y`) and solves `dcp` once. 1e-3 (the DLM's `O(k log k)`
/// departure from the steady limit); with the symmetric images the damping differs by far
/// more, so the test tells the images apart.
#[test]
fn the_rigid_rolls_damping_in_the_antisymmetric_tables_is_the_steady_vlms() {
    use downwash::aero::{SteadyVlm, Symmetry};
    use downwash::flutter::FlutterModel;
    use downwash::gust::modal::Freedom;
    let stiff = std::fs::read_to_string(GOLAND)
        .unwrap()
        .replace("ei_flap = 9.77e6", "ei_flap = 9.77e9")
        .replace("gj = 0.987e6", "gj = 0.987e9")
        + "\n[mass]\ntotal = 2000.0\ncg = [0.6, 0.0, 0.0]\npitch_inertia = 5000.0\nroll_inertia = 20000.0\n";
    let aircraft = downwash::model::Aircraft::from_toml(&stiff, "stiff_goland.toml").unwrap();
    let flexible = downwash::aeroelastic::FlexibleAircraft::new(&aircraft, false).unwrap();
    let k = 1e-4;
    let model = FlutterModel::new(
        &flexible,
        aircraft.mass.as_ref(),
        1.8288,
        0.0,
        Freedom::Antisymmetric,
        40.0,
        &[0.0, k, 1e-3],
    )
    .unwrap();
    assert_eq!(model.modal.len(), 1, "the rigid roll alone");
    let b = 0.5 * 1.8288;
    let tables = model.forces().forces(k)[(0, 0)];
    // A roll angle makes no downwash: the in-phase part is the rate's lag, of order k.
    assert!(tables.re.abs() < 1e-3 * tables.im.abs(), "{tables}");
    let from_tables = b * tables.im / k;
    // The roll's amplitude at unit generalised mass: the half aircraft's roll inertia.
    let roll = 1.0 / (0.5 * 20000.0f64).sqrt();
    let lattice = &flexible.lattice;
    let heave: Vec<f64> = lattice
        .panels
        .iter()
        .map(|p| -roll * p.k.y * p.normal.z)
        .collect();
    let damping = |symmetry: Symmetry| -> f64 {
        let dcp = SteadyVlm::new(lattice, 0.0, symmetry).unwrap().dcp(&heave);
        lattice
            .panels
            .iter()
            .zip(&dcp)
            .map(|(p, d)| p.area * roll * p.l.y * p.normal.z * d)
            .sum()
    };
    let (anti, sym) = (
        damping(Symmetry::Antisymmetric),
        damping(Symmetry::Symmetric),
    );
    common::say(&format!(
        "roll damping: tables {from_tables:.6e}, steady VLM {anti:.6e} (with symmetric images {sym:.6e})"
    ));
    assert!(anti < 0.0, "the roll is damped");
    common::assert_close(from_tables, anti, 1e-3, "the roll's damping");
    assert!((sym / anti - 1.0).abs() > 0.05, "the images matter");
}

/// The free aircraft's antisymmetric modes ([`downwash::structure::Structure::free_roll_modes`])
/// against two theorems of the clamped wing's: freeing the roll is removing one constraint, so
/// the frequencies interlace (Cauchy, Rayleigh: `f_free[i] <= f_clamped[i] <= f_free[i + 1]`,
/// the rigid roll `f_free[0] = 0`), and as the fuselage's roll inertia grows without bound the
/// free wing's elastic modes become the clamped ones (1e-6 at 1e12 kg m^2).
#[test]
fn the_antisymmetric_modes_interlace_the_clamped_ones_and_tend_to_them() {
    let aircraft = goland();
    let structure = downwash::structure::Structure::new(&aircraft, false).unwrap();
    let clamped: Vec<f64> = structure
        .clamped_modes(8)
        .unwrap()
        .iter()
        .map(|m| m.frequency_hz)
        .collect();
    let cg = [0.6, 0.0, 0.0];
    let free = |inertia: f64| -> Vec<f64> {
        structure
            .free_roll_modes(cg, inertia, 9)
            .unwrap()
            .iter()
            .map(|m| m.frequency_hz)
            .collect()
    };
    let light = free(20000.0);
    assert!(light[0] < 1e-6, "the rigid roll: {}", light[0]);
    for i in 0..8 {
        assert!(
            light[i] <= clamped[i] * (1.0 + 1e-9) && clamped[i] <= light[i + 1] * (1.0 + 1e-9),
            "interlacing at {i}: {light:?} against {clamped:?}"
        );
    }
    assert!(
        light[1] > clamped[0] * 1.001,
        "the roll stiffens the first bending"
    );
    let heavy = free(1e12);
    for i in 0..8 {
        common::assert_close(
            heavy[i + 1],
            clamped[i],
            1e-6,
            "a fuselage that cannot roll",
        );
    }
    assert!(matches!(
        structure.free_roll_modes(cg, 1.0, 4),
        Err(downwash::structure::dynamics::ModesError::RollBody { .. })
    ));
}

/// Issue 35 §1's matched point: every speed at sea level, its density and the Mach number
/// `U / a`, against the Mach-only sweep, a path with one table and no interpolation in Mach.
/// A matched flutter point is a fixed point of the Mach-only sweep: the Mach-only sweep at the
/// matched point's own Mach number flutters at the same speed and frequency (1e-4 and 1e-3:
/// the matched tables are 0.05 apart in Mach, interpolated by a cubic). Halving the Mach step
/// moves the matched speed by under 1e-3. A matched sweep past Mach 0.95 is refused.
#[test]
fn a_matched_points_flutter_is_a_fixed_point_of_the_mach_only_sweep() {
    use downwash::flutter::{matched_sweep_at, speed_of_sound_m_s};
    use downwash::gust::modal::Freedom;
    let matched = common::json(&clamped_goland_at_sea_level(
        "0.3",
        "100:200:21",
        &["--matched", "--json"],
    ));
    assert_eq!(matched["matching"], "matched-point");
    let machs: Vec<f64> = matched["table_machs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_f64().unwrap())
        .collect();
    let sound = speed_of_sound_m_s(0.0);
    common::assert_close(machs[0], 100.0 / sound, 1e-12, "the first table's Mach");
    common::assert_close(*machs.last().unwrap(), 200.0 / sound, 1e-12, "the last's");
    assert!(
        machs
            .windows(2)
            .all(|w| w[1] > w[0] && w[1] - w[0] <= 0.05 + 1e-12)
    );
    let (u_m, f_m) = (
        matched["flutter"]["velocity_m_s"].as_f64().unwrap(),
        matched["flutter"]["frequency_hz"].as_f64().unwrap(),
    );
    let mach = format!("{}", u_m / sound);
    let fixed = goland_mach_only(&mach);
    common::say(&format!(
        "Goland at sea level: matched {u_m:.4} m/s at {f_m:.4} Hz; Mach-only at Mach {mach}: {:.4} m/s at {:.4} Hz",
        fixed.0, fixed.1
    ));
    common::assert_close(
        fixed.0,
        u_m,
        1e-4,
        "the Mach-only speed at the matched Mach",
    );
    common::assert_close(fixed.1, f_m, 1e-3, "and its frequency");
    // Mach matters here: at Mach 0.3 the frequency is 3 % higher.
    let at_03 = goland_mach_only("0.3");
    assert!((at_03.1 / f_m - 1.0).abs() > 0.01, "{at_03:?}");
    let aircraft = goland();
    let flexible = downwash::aeroelastic::FlexibleAircraft::new(&aircraft, false).unwrap();
    let speeds: Vec<f64> = (0..21).map(|i| 100.0 + 5.0 * f64::from(i)).collect();
    let fine = matched_sweep_at(
        &flexible,
        None,
        1.8288,
        0.0,
        Freedom::Clamped,
        40.0,
        &speeds,
        0.025,
    )
    .unwrap()
    .2
    .flutter
    .unwrap();
    common::assert_close(fine.velocity_m_s, u_m, 1e-3, "half the Mach step");
    common::assert_input_error(
        &clamped_goland_at_sea_level("0.3", "100:400:11", &["--matched"]),
        &["--velocities", "subsonic"],
    );
}

/// `downwash flutter`'s arguments for the clamped Goland wing at sea level at Mach `mach` and
/// the speeds `velocities`, with `more`.
fn clamped_goland_at_sea_level<'a>(
    mach: &'a str,
    velocities: &'a str,
    more: &[&'a str],
) -> Vec<&'a str> {
    let mut args = vec![
        "flutter",
        GOLAND,
        "--symmetry",
        "clamped",
        "--mach",
        mach,
        "--altitude-m",
        "0",
        "--velocities",
        velocities,
    ];
    args.extend_from_slice(more);
    args
}

/// The clamped Goland wing's flutter speed and frequency at sea level and Mach `mach`, Mach
/// only, from 100 to 200 m/s.
fn goland_mach_only(mach: &str) -> (f64, f64) {
    let value = common::json(&clamped_goland_at_sea_level(
        mach,
        "100:200:21",
        &["--json"],
    ));
    (
        value["flutter"]["velocity_m_s"].as_f64().unwrap(),
        value["flutter"]["frequency_hz"].as_f64().unwrap(),
    )
}

/// No two of the structure's tracks follow one root (`PkProblem::roots`), on the reference
/// aircraft at flight point 8, where the 5.84 Hz and 8.64 Hz modes' tracks met on one root
/// from 314 m/s before they were kept apart: the twist mode's root, turning real, went
/// unfollowed. Two tracks on one root have the same damping and frequency at that speed.
#[test]
fn no_two_tracks_of_the_reference_aircraft_follow_one_root() {
    let model = format!("{}/sweeps/aircraft/uharw.toml", env!("CARGO_MANIFEST_DIR"));
    let flutter = common::json(&["flutter", &model, "--flight-point", "8", "--json"]);
    let modes = flutter["modes"].as_array().unwrap();
    let series = |mode: &serde_json::Value, key: &str| -> Vec<f64> {
        mode[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    let tracks: Vec<(Vec<f64>, Vec<f64>)> = modes
        .iter()
        .map(|m| (series(m, "damping_g"), series(m, "frequency_hz")))
        .collect();
    let speeds = series(&modes[0], "velocity_m_s");
    assert!(tracks.len() >= 12, "the modes to 40 Hz: {}", tracks.len());
    for (i, speed) in speeds.iter().enumerate() {
        for a in 0..tracks.len() {
            for b in a + 1..tracks.len() {
                let (ga, fa) = (tracks[a].0[i], tracks[a].1[i]);
                let (gb, fb) = (tracks[b].0[i], tracks[b].1[i]);
                let same = (ga - gb).abs() <= 1e-6 * ga.abs().max(1e-3)
                    && (fa - fb).abs() <= 1e-6 * fa.abs().max(1e-3);
                assert!(
                    !same,
                    "modes {} and {} on one root at {speed:.1} m/s (g {ga}, {fb} Hz)",
                    a + 1,
                    b + 1
                );
            }
        }
    }
}
