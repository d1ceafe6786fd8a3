//! The refinement of layouts, against fresh exact solves (HQ and MLA solved again at every
//! region, polished to their vertices), which the slopes under test never make: they move the
//! optima along their active sets.
//!
//! - The slopes at random layouts against central differences of fresh solves, where the
//!   fresh solves keep their active sets within the step.
//! - At a kink of the programs' data (a region edge on a panel edge, placed from the model
//!   file's own uniform panelling), both one-sided slopes, each against fresh differences
//!   taken wholly on its side.
//! - A refined layout is a local optimum: a compass search over fresh solves finds nothing
//!   better by more than 1e-5 (relative) near it.
//! - The outputs' Jacobian against fresh solves.

mod common;

use downwash::backend::cpu::CpuBackend;
use downwash::movables::Region;
use downwash::sweep::candidates::Shard;
use downwash::sweep::execute::{self, DATA_STEP, LayoutOutputs, LayoutProbe, Slope, Stage};
use downwash::sweep::spec;
use downwash::sweep::store::MemoryJournal;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The reference aircraft's wing: 72 uniform strips from the root to the tip at 31 m, 10
/// uniform chordwise panels (`sweeps/aircraft/uharw.toml`).
const STRIPS: f64 = 72.0;
const SEMI_SPAN_M: f64 = 31.0;

fn layout_sweep() -> spec::LoadedSweep {
    spec::load(std::path::Path::new(&format!("{ROOT}/sweeps/layout.toml"))).unwrap()
}

fn moved(region: Region, k: usize, step: f64) -> Region {
    let mut r = region;
    *[&mut r.y1, &mut r.y2, &mut r.c_mov][k] += step;
    r
}

/// A small generator for reproducible draws in [0, 1).
struct Draws(u64);

impl Draws {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// At layouts drawn at random at two flight points, where fresh solves at `theta +- h` in
/// each parameter keep the centre's active sets (so that the value is smooth across the
/// step), every slope of the objective agrees with the central difference of the fresh
/// solves, `h = 1e-5`: within 1e-3 relative, or 1e-6 absolute where it is near zero, and with
/// the same sign. At least 20 layouts take part.
#[test]
fn slopes_match_central_differences_of_fresh_solves() {
    let sweep = layout_sweep();
    let probes = [6, 8].map(|fp| LayoutProbe::new(&sweep, fp).unwrap());
    let weights = [[0.65, 0.45], [0.35, 0.75], [0.15, 0.95], [1.05, 0.05]];
    let h = 1e-5;
    let mut draws = Draws(0x5eed_0032);
    let (mut checked, mut drawn) = (0, 0);
    while checked < 24 && drawn < 90 {
        drawn += 1;
        let probe = &probes[drawn % 2];
        let region = Region {
            y1: 0.02 + 0.4 * draws.next(),
            y2: 0.58 + 0.4 * draws.next(),
            c_mov: 0.16 + 0.18 * draws.next(),
            dy_cp: [2.0, 3.0, 4.0][(3.0 * draws.next()) as usize],
        };
        let w = weights[(4.0 * draws.next()) as usize];
        let Some(centre) = probe.active_sets(region, w) else {
            continue;
        };
        let sides: Option<Vec<[f64; 2]>> = (0..3)
            .map(|k| {
                let at = |s: f64| {
                    let r = moved(region, k, s);
                    (probe.active_sets(r, w)? == centre)
                        .then(|| probe.outputs(r, w).map(|o| o.objective))?
                };
                Some([at(-h)?, at(h)?])
            })
            .collect();
        let Some(sides) = sides else {
            continue;
        };
        let sensitivity = probe.sensitivity(region, w, DATA_STEP).unwrap();
        for (k, [minus, plus]) in sides.iter().enumerate() {
            let fresh = (plus - minus) / (2.0 * h);
            let Slope::Smooth(slope) = sensitivity.slopes[k] else {
                panic!(
                    "{region:?} {w:?} parameter {k}: a kink reported where fresh solves keep their active sets: {:?}",
                    sensitivity.slopes[k]
                );
            };
            let error = (slope[0] - fresh).abs();
            assert!(
                error <= 1e-3 * fresh.abs() || error <= 1e-6,
                "{region:?} {w:?} parameter {k}: slope {} against fresh {fresh}",
                slope[0]
            );
            if fresh.abs() > 1e-6 {
                assert_eq!(slope[0].signum(), fresh.signum(), "{region:?} {w:?} {k}");
            }
        }
        checked += 1;
    }
    assert!(
        checked >= 20,
        "only {checked} of {drawn} layouts kept their active sets within the step"
    );
}

/// Region edges on panel edges: `y2` on a strip edge (60 of the 72 uniform strips: the next
/// strip enters the region), and the hinge line on a chordwise panel edge (`c_mov = 0.2`, 2 of
/// the 10 uniform panels). The slope is reported as a kink with both sides, each equal to the
/// central difference of fresh solves taken wholly on its side (centred 2e-6 from the edge,
/// step 1e-6), to 1e-3; the two sides differ by far more than that, so a slope averaged
/// across the edge would fail both.
#[test]
fn a_kink_reports_both_one_sided_slopes_and_averages_neither() {
    let sweep = layout_sweep();
    let probe = LayoutProbe::new(&sweep, 8).unwrap();
    let on_strip_edge = Region {
        y1: 0.1,
        y2: 60.0 / STRIPS,
        c_mov: 0.237,
        dy_cp: 3.0,
    };
    let on_chord_edge = Region {
        y1: 0.1,
        y2: 0.8,
        c_mov: 0.2,
        dy_cp: 3.0,
    };
    let w = [0.55, 0.55];
    let h = 1e-6;
    for (region, k) in [(on_strip_edge, 1), (on_chord_edge, 2)] {
        let objective = |s: f64| probe.outputs(moved(region, k, s), w).unwrap().objective;
        let left = (objective(-h) - objective(-3.0 * h)) / (2.0 * h);
        let right = (objective(3.0 * h) - objective(h)) / (2.0 * h);
        let sensitivity = probe.sensitivity(region, w, DATA_STEP).unwrap();
        let (backward, forward) = sensitivity.slopes[k].sides(0);
        assert!(
            matches!(sensitivity.slopes[k], Slope::Kink { .. }),
            "{region:?} parameter {k}: {:?}",
            sensitivity.slopes[k]
        );
        let (backward, forward) = (backward.unwrap(), forward.unwrap());
        let tolerance = |reference: f64| 1e-3 * reference.abs() + 1e-6;
        assert!(
            (backward - left).abs() <= tolerance(left),
            "{region:?} parameter {k}: backward {backward} against fresh {left}"
        );
        assert!(
            (forward - right).abs() <= tolerance(right),
            "{region:?} parameter {k}: forward {forward} against fresh {right}"
        );
        let average = 0.5 * (left + right);
        assert!(
            (average - left).abs() > 10.0 * tolerance(left)
                && (average - right).abs() > 10.0 * tolerance(right),
            "{region:?} parameter {k}: the sides {left} and {right} are too close to tell an average"
        );
    }
}

/// A small sweep at flight points 6 and 8 (three weightings, the best of each refined); from
/// each refined layout a compass search over fresh exact solves (polls of 2e-3 of span and
/// chord halved down to 1.25e-4, inside the sweep's ranges and the band of spans that keeps
/// the count of spanwise control points) finds no layout better by more than 1e-5 relative.
/// Every refinement stopped for a reason other than running out of trials.
#[test]
fn a_refined_layout_is_a_local_optimum() {
    let scratch = common::Scratch::new("refine-local");
    let text = format!(
        "aircraft = \"{ROOT}/sweeps/aircraft/uharw.toml\"\nflight_points = [6, 8]\nchordwise = \"rigid\"\nbackend = \"cpu\"\n\
         [regions]\nsampling = \"grid\"\ny1 = {{ min = 0.0, max = 0.4, n = 3 }}\ny2 = {{ min = 0.6, max = 1.0, n = 3 }}\n\
         c_mov = [0.15, 0.25, 0.35]\ndy_cp = [3.0]\n[hq]\nroll_rate_deg_s = 15.0\n[limits]\nalpha_deg = 10.0\nelevator_deg = 15.0\n\
         [mla]\nload_factor = 2.5\nweights = [[0.65, 0.45], [0.35, 0.75], [0.15, 0.95]]\n[screening]\ntop_k = 3\n\
         [refinement]\nmax_iter = 40\n[outputs]\ndiscretise_k_max = 0\nmaps = false\n"
    );
    let path = scratch.file("local.toml", &text);
    let sweep = spec::load(std::path::Path::new(&path)).unwrap();
    let result = execute::run(
        &sweep,
        &CpuBackend::default(),
        Shard::WHOLE,
        &mut MemoryJournal::default(),
    )
    .unwrap();
    let refined: Vec<_> = result
        .rows
        .iter()
        .filter(|r| r.stage == Stage::Refined)
        .collect();
    assert_eq!(refined.len(), 6);
    let (lower, upper) = ([0.0, 0.6, 0.15], [0.4, 1.0, 0.35]);
    for row in refined {
        let stop = row.refine_stop.as_deref().unwrap_or_default();
        assert!(
            ["converged", "at a bound", "at a kink"].contains(&stop),
            "{}",
            row.status
        );
        let probe = LayoutProbe::new(&sweep, row.flight_point).unwrap();
        let region = row.region;
        let spacing = region.dy_cp / SEMI_SPAN_M;
        let count = ((region.y2 - region.y1) / spacing).round();
        let inside = |r: &Region| {
            let t = [r.y1, r.y2, r.c_mov];
            (0..3).all(|k| t[k] >= lower[k] && t[k] <= upper[k])
                && ((r.y2 - r.y1) / spacing).round() == count
        };
        let value = |r: Region| probe.outputs(r, row.weights).map(|o| o.objective);
        let start = value(region).unwrap();
        assert!(
            (start - row.objective.unwrap()).abs() <= 1e-9 * start.abs(),
            "the row's objective {} is its layout's fresh value {start}",
            row.objective.unwrap()
        );
        let (mut best, mut at) = (start, region);
        let mut poll = 2e-3;
        while poll >= 1.25e-4 {
            let found = (0..6)
                .map(|i| moved(at, i / 2, if i % 2 == 0 { -poll } else { poll }))
                .filter(|r| inside(r))
                .filter_map(|r| Some((value(r)?, r)))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            match found {
                Some((v, r)) if v < best => (best, at) = (v, r),
                _ => poll /= 2.0,
            }
        }
        assert!(
            best >= start * (1.0 - 1e-5),
            "fp {} w {:?}: the compass search found {best} at {at:?}, {:.2e} below the refined {start} at {region:?} ({})",
            row.flight_point,
            row.weights,
            (start - best) / start,
            row.status
        );
    }
}

/// The outputs' derivatives along the optimum (its active sets held, no re-solve) against
/// central differences of fresh HQ and MLA solves, h = 1e-6: within 1e-5 of each output's
/// largest derivative, at a layout whose active sets hold within the step.
#[test]
fn output_jacobian_matches_fresh_solves() {
    let sweep = layout_sweep();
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
        let centre = probe.active_sets(at, w).unwrap();
        for k in 0..3 {
            let outputs = |step: f64| {
                let r = moved(at, k, step);
                assert!(
                    probe.active_sets(r, w).unwrap() == centre,
                    "{w:?} parameter {k}: the active sets switch within the step"
                );
                probe.outputs(r, w).unwrap().as_array()
            };
            let (plus, minus) = (outputs(h), outputs(-h));
            for o in 0..LayoutOutputs::COUNT {
                let largest = jacobian[o].iter().fold(0.0_f64, |m, g| m.max(g.abs()));
                let difference = (plus[o] - minus[o]) / (2.0 * h);
                assert!(
                    (jacobian[o][k] - difference).abs() <= 1e-5 * largest.max(1e-12),
                    "{w:?} output {o} parameter {k}: {} against {difference}",
                    jacobian[o][k]
                );
            }
        }
    }
}
