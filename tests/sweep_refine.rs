//! The refinement of layouts: the envelope-theorem gradient of the exact MLA value against
//! central finite differences of fresh exact solves (HQ and MLA re-solved at every perturbed
//! region, where the envelope gradient solves the MLA program once).

use downwash::movables::Region;
use downwash::sweep::execute::{LayoutOutputs, LayoutProbe};
use downwash::sweep::spec;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Three layouts at 12.8 kPa, away from panel-strip edges (where the value has kinks): every
/// component within 1 % of the gradient's norm of the central difference with h = 1e-4.
#[test]
fn envelope_gradient_matches_finite_differences() {
    let path = format!("{ROOT}/sweeps/layout.toml");
    let sweep = spec::load(std::path::Path::new(&path)).unwrap();
    let probe = LayoutProbe::new(&sweep, 8).unwrap();
    let region = |y1, y2, c_mov, dy_cp| Region {
        y1,
        y2,
        c_mov,
        dy_cp,
    };
    let cases = [
        (region(0.1234, 0.8123, 0.237, 3.0), [0.55, 0.55]),
        (region(0.2117, 0.9021, 0.2711, 2.0), [1.05, 0.05]),
        (region(0.0517, 0.7013, 0.1833, 4.0), [0.05, 1.05]),
    ];
    let h = 1e-4;
    for (at, w) in cases {
        let gradient = probe.gradient(at, w).unwrap();
        let norm = gradient.iter().map(|g| g * g).sum::<f64>().sqrt();
        assert!(
            norm > 1e-3,
            "{at:?}: a gradient worth checking, {gradient:?}"
        );
        for (k, g) in gradient.iter().enumerate() {
            let moved = |step: f64| {
                let mut r = at;
                *[&mut r.y1, &mut r.y2, &mut r.c_mov][k] += step;
                r
            };
            let plus = probe.value(moved(h), w).unwrap();
            let minus = probe.value(moved(-h), w).unwrap();
            let difference = (plus - minus) / (2.0 * h);
            assert!(
                (g - difference).abs() <= 1e-2 * norm,
                "{at:?} {w:?} parameter {k}: envelope {g} against finite difference {difference}"
            );
        }
    }
}

/// The outputs' derivatives along the optimum (its active set held, no re-solve) against
/// central differences of fresh HQ and MLA solves, h = 1e-6: within 1e-5 of each output's
/// largest derivative. The outputs are smooth only between the switches of the HQ
/// tie-break's vertex (jumps of about 1e-7 of the roll's hinge moment, 1e-5 apart in `y1`
/// here), so this layout was scanned to have none within 1e-5.
#[test]
fn output_jacobian_matches_fresh_solves() {
    let path = format!("{ROOT}/sweeps/layout.toml");
    let sweep = spec::load(std::path::Path::new(&path)).unwrap();
    let probe = LayoutProbe::new(&sweep, 8).unwrap();
    let at = Region {
        y1: 0.1234,
        y2: 0.8123,
        c_mov: 0.237,
        dy_cp: 3.0,
    };
    let h = 1e-6;
    for w in [[0.0, 1.0], [0.55, 0.55]] {
        let jacobian = probe.output_jacobian(at, w, h).unwrap();
        let centre = probe.outputs(at, w).unwrap();
        for k in 0..3 {
            let moved = |step: f64| {
                let mut r = at;
                *[&mut r.y1, &mut r.y2, &mut r.c_mov][k] += step;
                probe.outputs(r, w).unwrap().as_array()
            };
            let (plus, minus) = (moved(h), moved(-h));
            for o in 0..LayoutOutputs::COUNT {
                let largest = jacobian[o].iter().fold(0.0_f64, |m, g| m.max(g.abs()));
                let difference = (plus[o] - minus[o]) / (2.0 * h);
                assert!(
                    (jacobian[o][k] - difference).abs() <= 1e-5 * largest.max(1e-12),
                    "{w:?} output {o} parameter {k}: {} against {difference} ({centre:?})",
                    jacobian[o][k]
                );
            }
        }
    }
}
