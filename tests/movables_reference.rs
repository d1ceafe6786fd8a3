//! B-spline movables against the NURBS Book, invariants of the basis, continuity of B in the
//! region's geometry, hand-computed hinge moments and the exactness of the discretisation.

mod common;

use common::Sequence;
use downwash::aero::Lattice;
use downwash::geometry::Side;
use downwash::model::{Aircraft, reference_aircraft};
use downwash::movables::discrete::{SpanwiseSample, fit};
use downwash::movables::hinge::{strip_moments, total};
use downwash::movables::{
    BasisMatrix, ControlNets, KnotVector, MovableDownwash, Region, SplineSurface, SurfacePanels,
    SurfaceSpec,
};
use std::collections::HashMap;

#[test]
fn nurbs_book_example_2_3() {
    // Piegl & Tiller, The NURBS Book, Ex. 2.3: U = {0,0,0,1,2,3,4,4,5,5,5}, degree 2, at u = 5/2:
    // N_2,2 = 1/8, N_3,2 = 6/8, N_4,2 = 1/8 (normalised here to [0, 1], u = 0.5).
    let knots = KnotVector {
        degree: 2,
        knots: [0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 4.0, 4.0, 5.0, 5.0, 5.0]
            .map(|k| k / 5.0)
            .to_vec(),
    };
    let n = knots.all_basis(0.5);
    let expected = [0.0, 0.0, 1.0 / 8.0, 6.0 / 8.0, 1.0 / 8.0, 0.0, 0.0, 0.0];
    for (i, (a, e)) in n.iter().zip(expected).enumerate() {
        assert!((a - e).abs() <= 1e-15, "N_{i},2(0.5) = {a}, expected {e}");
    }
}

fn reference_surface(region: Region) -> (Lattice, SurfacePanels, SplineSurface) {
    let aircraft = reference_aircraft().unwrap();
    let lattice = Lattice::half(&aircraft).unwrap();
    let panels = SurfacePanels::new(&lattice, 0);
    let spline = SplineSurface::new(region, SurfaceSpec::default(), panels.span_m).unwrap();
    (lattice, panels, spline)
}

const PAPER_REGION: Region = Region {
    y1: 0.0,
    y2: 1.0,
    c_mov: 0.2,
    dy_cp: 3.0,
}; // Table 3

#[test]
fn partition_of_unity_and_non_negativity() {
    let (_, _, spline) = reference_surface(PAPER_REGION);
    let mut random = Sequence::new(3);
    for _ in 0..100_000 {
        let (u, v) = (0.5 * (random.next() + 1.0), 0.5 * (random.next() + 1.0));
        let (nu, nv) = (spline.knots_u.all_basis(u), spline.knots_v.all_basis(v));
        let mut sum = 0.0;
        for a in &nu {
            for b in &nv {
                assert!(a * b >= 0.0, "negative basis at ({u}, {v})");
                sum += a * b;
            }
        }
        assert!((sum - 1.0).abs() <= 1e-14, "sum {sum} at ({u}, {v})");
    }
    let at_one = spline.knots_v.all_basis(1.0);
    assert_eq!(at_one.last(), Some(&1.0));
    assert!(
        at_one[..at_one.len() - 1].iter().all(|v| *v == 0.0),
        "u = 1 belongs to the last knot span"
    );
}

#[test]
fn corner_control_points_are_reproduced_at_the_corners() {
    let (_, _, spline) = reference_surface(PAPER_REGION);
    let (n_u, n_v) = (spline.n_ctrl_u(), spline.n_ctrl_v());
    let net: Vec<f64> = (0..spline.n_ctrl())
        .map(|k| 0.01 * k as f64 + 0.1)
        .collect();
    for (u, v, index) in [
        (0.0, 0.0, 0),
        (1.0, 0.0, n_u - 1),
        (0.0, 1.0, n_u * (n_v - 1)),
        (1.0, 1.0, n_u * n_v - 1),
    ] {
        let value = spline.evaluate(&net, u, v);
        assert!(
            (value - net[index]).abs() <= 1e-15,
            "corner ({u}, {v}): {value} vs {}",
            net[index]
        );
    }
}

fn dense(region: Region) -> HashMap<usize, Vec<f64>> {
    let (_, panels, spline) = reference_surface(region);
    let basis = BasisMatrix::build(&spline, &panels).unwrap();
    basis
        .rows
        .iter()
        .map(|r| r.panel)
        .zip(basis.dense_rows())
        .collect()
}

fn max_difference(a: &HashMap<usize, Vec<f64>>, b: &HashMap<usize, Vec<f64>>) -> f64 {
    let mut worst: f64 = 0.0;
    for key in a.keys().chain(b.keys()) {
        let n = a.get(key).or(b.get(key)).unwrap().len();
        let zero = vec![0.0; n];
        let (x, y) = (a.get(key).unwrap_or(&zero), b.get(key).unwrap_or(&zero));
        worst = worst.max(
            x.iter()
                .zip(y)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max),
        );
    }
    worst
}

#[test]
fn basis_is_continuous_in_the_region_geometry() {
    // Edges inside panels and edges on panel edges (y1 = 0.25 = 18 / 72, c_mov = 0.2).
    for base in [
        Region {
            y1: 0.13,
            y2: 0.87,
            c_mov: 0.23,
            dy_cp: 3.0,
        },
        Region {
            y1: 0.25,
            y2: 0.75,
            c_mov: 0.2,
            dy_cp: 3.0,
        },
    ] {
        let reference = dense(base);
        let step = 1e-6;
        for (name, moved) in [
            (
                "y1",
                Region {
                    y1: base.y1 + step,
                    ..base
                },
            ),
            (
                "y2",
                Region {
                    y2: base.y2 - step,
                    ..base
                },
            ),
            (
                "c_mov",
                Region {
                    c_mov: base.c_mov + step,
                    ..base
                },
            ),
        ] {
            let change = max_difference(&reference, &dense(moved));
            eprintln!("{name}: max |dB| = {change:.3e} for a step of {step:e}");
            // O(step): the largest change seen is 3.7e-5 for a step of 1e-6 (a panel's coverage
            // changes by the step over its own span fraction, 1/72); a jump would be O(1).
            assert!(change <= 1e2 * step, "{name}: B jumps by {change}");
            assert!(change > 0.0, "{name}: B does not depend on it");
        }
    }
}

#[test]
fn constant_net_gives_its_value_on_fully_covered_panels() {
    let region = Region {
        y1: 0.1,
        y2: 0.9,
        c_mov: 0.25,
        dy_cp: 2.5,
    };
    let (_, panels, spline) = reference_surface(region);
    let basis = BasisMatrix::build(&spline, &panels).unwrap();
    let w0 = 0.37;
    let w = basis.row_downwash(&vec![w0; basis.n_ctrl]);
    for (row, w) in basis.rows.iter().zip(&w) {
        assert!(
            (w - w0 * row.coverage).abs() <= 1e-14,
            "panel {}: {w} vs {}",
            row.panel,
            w0 * row.coverage
        );
    }
    assert!(
        basis.rows.iter().any(|r| r.coverage == 1.0) && basis.rows.iter().any(|r| r.coverage < 1.0)
    );
    assert!(
        basis.rows.iter().all(|r| r.end - r.start <= 9),
        "at most 9 control points act on a panel"
    );
}

#[test]
fn flaperon_is_flap_plus_aileron_on_the_right_and_minus_on_the_left() {
    let aircraft = reference_aircraft().unwrap();
    let lattice = Lattice::full(&aircraft);
    let panels = SurfacePanels::new(&lattice, 0);
    let spline = SplineSurface::new(PAPER_REGION, SurfaceSpec::default(), panels.span_m).unwrap();
    let basis = BasisMatrix::build(&spline, &panels).unwrap();
    let (flap, aileron) = (0.3, 0.12);
    let nets = ControlNets {
        flap: Some(vec![flap; basis.n_ctrl]),
        aileron: Some(vec![aileron; basis.n_ctrl]),
    };
    let w = MovableDownwash::new(&basis, &panels, &nets).total();
    let mut seen = [false; 2];
    for row in basis.rows.iter().filter(|r| r.coverage == 1.0) {
        let side = panels.strips[row.strip].side;
        let expected = if side == Side::Right {
            flap + aileron
        } else {
            flap - aileron
        };
        assert!(
            (w[row.panel] - expected).abs() <= 1e-14,
            "{side:?} panel {}: {}",
            row.panel,
            w[row.panel]
        );
        seen[side as usize] = true;
    }
    assert_eq!(seen, [true, true]);
}

fn one_strip_wing() -> Aircraft {
    let text = r#"
[reference]
area = 4.0
chord = 2.0
span = 2.0
moment_point = [0.0, 0.0, 0.0]
[[surface]]
name = "wing"
n_chord = 4
[[surface.section]]
leading_edge = [0.0, 0.0, 0.0]
chord = 2.0
n_span = 1
[[surface.section]]
leading_edge = [0.0, 1.0, 0.0]
chord = 2.0
"#;
    Aircraft::from_toml(text, "one strip").unwrap()
}

#[test]
fn hinge_moment_of_a_hand_computed_strip() {
    // One strip of chord 2 m, four panels, hinge at half chord: the aft panels cover chord
    // fractions [0.5, 0.75] and [0.75, 1], load points at 0.5625 and 0.8125, arms 0.125 m and
    // 0.625 m. Forces 100 N and -40 N: M = 100 * 0.125 - 40 * 0.625 = -12.5 N m.
    let aircraft = one_strip_wing();
    let region = Region {
        y1: 0.0,
        y2: 1.0,
        c_mov: 0.5,
        dy_cp: 0.5,
    };
    for (lattice, sides) in [
        (Lattice::half(&aircraft).unwrap(), vec![Side::Right]),
        (Lattice::full(&aircraft), vec![Side::Right, Side::Left]),
    ] {
        let panels = SurfacePanels::new(&lattice, 0);
        let spline = SplineSurface::new(region, SurfaceSpec::default(), panels.span_m).unwrap();
        let basis = BasisMatrix::build(&spline, &panels).unwrap();
        let mut force = vec![0.0; lattice.len()];
        for (i, p) in lattice.panels.iter().enumerate() {
            // Opposite loads on the port wing: its strip moment is the negative.
            let parity = p.side.parity();
            if p.chord_fraction[0] == 0.5 {
                force[i] = parity * 100.0;
            }
            if p.chord_fraction[0] == 0.75 {
                force[i] = parity * -40.0;
            }
        }
        let moments = strip_moments(&basis, &panels, 0.5, &force, &sides);
        assert_eq!(moments.len(), sides.len());
        for m in &moments {
            let expected = -12.5 * m.side.parity();
            assert!(
                (m.m - expected).abs() <= 1e-12,
                "{:?}: {} vs {expected}",
                m.side,
                m.m
            );
        }
        // Eq. 12's absolute value: the opposite strips add, they do not cancel.
        assert!((total(&moments) - 12.5 * sides.len() as f64).abs() <= 1e-12);
    }
}

fn samples(values: &[f64]) -> Vec<SpanwiseSample> {
    let n = values.len() as f64;
    values
        .iter()
        .enumerate()
        .map(|(i, w)| SpanwiseSample {
            strip: i,
            eta: [i as f64 / n, (i + 1) as f64 / n],
            y: i as f64,
            weight: 1.0 + 0.1 * i as f64,
            w: *w,
        })
        .collect()
}

#[test]
fn piecewise_constant_distribution_is_recovered_exactly() {
    let mut values = vec![0.4; 7];
    values.extend([-0.1; 5]);
    values.extend([0.25; 8]);
    let fit3 = fit(&samples(&values), 3);
    assert!(fit3.squared_error <= 1e-24, "error {}", fit3.squared_error);
    let cuts: Vec<(usize, usize)> = fit3.segments.iter().map(|s| (s.first, s.end)).collect();
    assert_eq!(cuts, vec![(0, 7), (7, 12), (12, 20)]);
    for (segment, w) in fit3.segments.iter().zip([0.4, -0.1, 0.25]) {
        assert!((segment.w - w).abs() <= 1e-15);
    }
}

#[test]
fn discretisation_error_does_not_grow_with_k() {
    let values: Vec<f64> = (0..30).map(|i| (0.3 * i as f64).sin() * 0.4).collect();
    let s = samples(&values);
    let errors: Vec<f64> = (1..=30).map(|k| fit(&s, k).squared_error).collect();
    for pair in errors.windows(2) {
        assert!(
            pair[1] <= pair[0] + 1e-15,
            "error grew: {} -> {}",
            pair[0],
            pair[1]
        );
    }
    // One movable per strip is exact, up to the cancellation in the prefix-sum form of the cost.
    let energy: f64 = s.iter().map(|x| x.weight * x.w * x.w).sum();
    assert!(
        errors[29] <= 1e-14 * energy,
        "one movable per strip: error {}",
        errors[29]
    );
}

#[test]
fn a_region_that_covers_no_panel_is_an_error() {
    let aircraft = reference_aircraft().unwrap();
    let lattice = Lattice::half(&aircraft).unwrap();
    // A surface index with no strips: nothing to cover.
    let panels = SurfacePanels::new(&lattice, 7);
    let spline = SplineSurface::new(PAPER_REGION, SurfaceSpec::default(), 31.0).unwrap();
    let error = BasisMatrix::build(&spline, &panels).unwrap_err();
    assert!(error.to_string().contains("covers no panel"), "{error}");
}

/// The rate term of Eq. 7 (`BasisMatrix::panel_rate_columns`) against closed forms, on a region
/// whose hinge line and spanwise edges cut panels (partial coverage in both directions):
///
/// - a rigid chordwise movable (every control point alike) turns about its hinge, so each
///   covered row's normalwash from the rate is its coverage times its collocation point's arm
///   `u c_mov c` (1e-12);
/// - a chordwise-linear downwash `s = u` (the degree-2 spline reproduces it with control values
///   at the Greville abscissae) bends the camber line to `z = int_hinge^x s = u^2 c_mov c / 2`;
///   the panel-wise rule (each covered part ahead at its own collocation value) misses that by
///   at most `len_i^2 / 4` for each part `i` ahead and `0.3 len^2` for the row's own (the
///   linear function's offset from the 3/4 point, `len` a covered chord over `c_mov c`), in
///   units of `c_mov c`.
#[test]
fn the_rate_term_is_the_camber_line_s_motion() {
    let region = Region {
        y1: 0.13,
        y2: 0.71,
        c_mov: 0.23,
        dy_cp: 3.0,
    };
    let (lattice, panels, spline) = reference_surface(region);
    let basis = BasisMatrix::build(&spline, &panels).unwrap();
    let n = lattice.len();
    let (b, r) = (basis.panel_columns(n), basis.panel_rate_columns(&panels, n));
    let n_u = spline.n_ctrl_u();
    let u_knots = &spline.knots_u;
    let greville: Vec<f64> = (0..n_u)
        .map(|i| {
            (1..=u_knots.degree)
                .map(|k| u_knots.knots[i + k])
                .sum::<f64>()
                / u_knots.degree as f64
        })
        .collect();
    let linear: Vec<f64> = (0..basis.n_ctrl).map(|c| greville[c % n_u]).collect();
    let apply = |m: &faer::Mat<f64>, j: usize, net: &[f64]| -> f64 {
        (0..basis.n_ctrl).map(|c| m[(j, c)] * net[c]).sum()
    };
    let ones = vec![1.0; basis.n_ctrl];
    let mut partial_chord = 0;
    // Per strip, the sum of len_i^2 over the covered parts ahead of the row.
    let mut ahead_in_strip: HashMap<usize, f64> = HashMap::new();
    // The rows of a strip come from the trailing edge forward.
    let mut rows = basis.rows.clone();
    rows.sort_by(|a, b| (a.strip, a.u).partial_cmp(&(b.strip, b.u)).unwrap());
    for row in &rows {
        let strip = &panels.strips[row.strip];
        let scale = region.c_mov * strip.chord;
        let j = row.panel;
        let rigid = apply(&r, j, &ones);
        let arm = row.coverage * row.u * scale;
        assert!(
            (rigid - arm).abs() <= 1e-12 * scale,
            "rigid, panel {j}: {rigid} against {arm}"
        );
        assert!(
            (apply(&b, j, &linear) - row.coverage * row.u).abs() <= 1e-12,
            "s = u at panel {j}"
        );
        let len = (row.chord_fraction[1] - row.chord_fraction[0]) / region.c_mov;
        if row.chord_fraction[0] > lattice.panels[j].chord_fraction[0] + 1e-12 {
            partial_chord += 1;
        }
        let ahead = ahead_in_strip.entry(row.strip).or_insert(0.0);
        let exact = row.coverage * row.u * row.u * scale / 2.0;
        let bound = row.coverage * scale * (*ahead / 4.0 + 0.3 * len * len);
        let camber = apply(&r, j, &linear);
        assert!(
            (camber - exact).abs() <= bound,
            "s = u, panel {j}: {camber} against {exact} (bound {bound})"
        );
        *ahead += len * len;
    }
    assert!(partial_chord > 0, "the hinge cuts panels");
}

/// The outline of a region on a swept, tapered wing is the planform's closed form: the hinge
/// line at `le(y) + (1 - c_mov) c(y)` from `y1` to `y2` and the trailing edge `le(y) + c(y)`
/// back, with `le = 0.4 y` and `c = 3 - 0.2 y` on a 10 m span.
#[test]
fn a_region_outline_follows_the_hinge_line_and_the_trailing_edge() {
    let text = r#"
[reference]
area = 20.0
chord = 2.0
span = 20.0
moment_point = [0.0, 0.0, 0.0]
[[surface]]
name = "wing"
n_chord = 4
[[surface.section]]
leading_edge = [0.0, 0.0, 0.0]
chord = 3.0
n_span = 10
[[surface.section]]
leading_edge = [4.0, 10.0, 0.0]
chord = 1.0
"#;
    let aircraft = Aircraft::from_toml(text, "tapered").unwrap();
    let lattice = Lattice::half(&aircraft).unwrap();
    let panels = SurfacePanels::new(&lattice, 0);
    let region = Region {
        y1: 0.25,
        y2: 0.8,
        c_mov: 0.3,
        dy_cp: 1.0,
    };
    let outline = panels.region_outline(&region);
    let (le, chord) = (|y: f64| 0.4 * y, |y: f64| 3.0 - 0.2 * y);
    let hinge = |y: f64| le(y) + 0.7 * chord(y);
    let edge = |y: f64| le(y) + chord(y);
    let n = outline.len();
    assert!(n >= 4 && n.is_multiple_of(2), "{n} points");
    let close = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs() + (a[1] - b[1]).abs() <= 1e-9;
    assert!(close(outline[0], [hinge(2.5), 2.5]), "{:?}", outline[0]);
    assert!(
        close(outline[n / 2 - 1], [hinge(8.0), 8.0]),
        "{:?}",
        outline[n / 2 - 1]
    );
    assert!(
        close(outline[n / 2], [edge(8.0), 8.0]),
        "{:?}",
        outline[n / 2]
    );
    assert!(
        close(outline[n - 1], [edge(2.5), 2.5]),
        "{:?}",
        outline[n - 1]
    );
    for (k, [x, y]) in outline.iter().copied().enumerate() {
        let expected = if k < n / 2 { hinge(y) } else { edge(y) };
        assert!(
            (x - expected).abs() <= 1e-9,
            "point {k}: x {x} at y {y}, expected {expected}"
        );
        assert!((2.5 - 1e-9..=8.0 + 1e-9).contains(&y), "point {k}: y {y}");
    }
}
