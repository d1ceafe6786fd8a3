//! The optimiser against references it cannot reach: a hand-solved LP, the trim it replaces
//! (`trim_with` on a movable, the path of `downwash trim --region`), brute force over a grid and
//! over bang-bang nets, random feasible nets, and the geometry of the Pareto front.

mod common;

use common::Sequence;
use common::simplex::{self, Simplex};
use downwash::movables::hinge::HingeLoad;
use downwash::movables::{ControlNets, Movable, Region, SplineSurface, SurfacePanels, SurfaceSpec};
use downwash::optimise::affine::Component;
use downwash::optimise::lp::{Family, Lp, LpSolver, Sense, Status};
use downwash::optimise::pareto::{Method, ParetoSolver};
use downwash::optimise::problem::{self, Chordwise, Limits, MlaData, Weights};
use downwash::optimise::spec::{self, LoadedSpec};
use downwash::optimise::{AffineModel, study};
use downwash::trim::{Manoeuvre, TrimSetup, trim_with};

const PAPER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/paper.toml");

/// min -x1 - 2 x2 s.t. x1 + x2 <= 4, x1 + 3 x2 <= 6, x >= 0, x1 - x2 = 2 - 2 x3, x3 = 0:
/// by hand, the vertex x = (3, 1) where both resource rows bind; the multipliers y solve
/// [1 1; 1 3]' y = (1, 2) on those rows: y = (1/2, 1/2), so d(objective)/d(bound) = -1/2 each.
#[test]
fn a_hand_solved_lp_gives_its_optimum_and_duals() {
    let mut lp = Lp::default();
    let x1 = lp.variable("x1", -1.0);
    let x2 = lp.variable("x2", -2.0);
    let x3 = lp.variable("x3", 0.0);
    lp.push(
        Sense::AtMost,
        vec![(x1, 1.0), (x2, 1.0)],
        4.0,
        Family::Loads,
        "a",
    );
    lp.push(
        Sense::AtMost,
        vec![(x1, 1.0), (x2, 3.0)],
        6.0,
        Family::Deflection,
        "b",
    );
    lp.push(
        Sense::AtMost,
        vec![(x1, -1.0)],
        0.0,
        Family::AngleOfAttack,
        "x1 >= 0",
    );
    lp.push(
        Sense::AtMost,
        vec![(x2, -1.0)],
        0.0,
        Family::AngleOfAttack,
        "x2 >= 0",
    );
    lp.push(Sense::Equal, vec![(x3, 1.0)], 0.0, Family::Trim, "x3 = 0");
    let solution = LpSolver::new(lp.clone()).unwrap().solve();
    assert_eq!(solution.status, Status::Optimal);
    for (value, reference, what) in [
        (solution.x[x1], 3.0, "x1"),
        (solution.x[x2], 1.0, "x2"),
        (solution.objective, -5.0, "objective"),
    ] {
        assert!(
            (value - reference).abs() < 1e-9,
            "{what}: {value} vs {reference}"
        );
    }
    let dual = |label: &str| {
        solution
            .binding
            .iter()
            .find(|b| b.label == label)
            .unwrap_or_else(|| panic!("{label} should bind: {:?}", solution.binding))
            .dual
    };
    assert!((dual("a") + 0.5).abs() < 1e-9, "dual of a: {}", dual("a"));
    assert!((dual("b") + 0.5).abs() < 1e-9, "dual of b: {}", dual("b"));
    assert_eq!(
        solution.binding.len(),
        2,
        "only a and b bind: {:?}",
        solution.binding
    );
    assert!(solution.primal_residual <= 1e-9 && solution.gap <= 1e-9);

    // The vertex through the active rows a, b and x3 = 0 is (3, 1, 0) to rounding (the
    // interior-point x is within its tolerance of it). With b's bound moved to 7 and the same
    // rows held, by hand x1 + x2 = 4, x1 + 3 x2 = 7: (2.5, 1.5, 0).
    let active = lp.active_rows(&solution.x, &solution.duals);
    assert_eq!(active, [0, 1, 4], "a, b and the equality are active");
    let vertex = lp.through_active(&active, &solution.x).unwrap();
    for (value, reference) in vertex.iter().zip([3.0, 1.0, 0.0]) {
        assert!((value - reference).abs() < 1e-14, "{vertex:?}");
    }
    let mut moved = lp.clone();
    moved.rows[1].rhs = 7.0;
    let vertex = moved.through_active(&active, &solution.x).unwrap();
    for (value, reference) in vertex.iter().zip([2.5, 1.5, 0.0]) {
        assert!((value - reference).abs() < 1e-14, "{vertex:?}");
    }

    // x1 + x2 >= 5 contradicts a; dropping either a (C_loads) or the new row makes it feasible.
    lp.push(
        Sense::AtMost,
        vec![(x1, -1.0), (x2, -1.0)],
        -5.0,
        Family::Elevator,
        "c",
    );
    // By hand, the least widening of each: c to x1 + x2 >= 5 (1 - t) with x1 + x2 <= 4 gives
    // t = 0.2; a to x1 + x2 <= 4 (1 + t) with x1 + x2 >= 5 gives t = 0.25 (x = (5, 0) keeps b).
    match LpSolver::new(lp).unwrap().solve().status {
        Status::Infeasible {
            culprits,
            relaxations,
        } => {
            assert_eq!(
                culprits,
                vec![vec![Family::Elevator], vec![Family::Loads]],
                "the families whose removal restores feasibility"
            );
            let least: Vec<(Family, f64, &str)> = relaxations
                .iter()
                .map(|r| (r.family, r.widening, r.binding.as_str()))
                .collect();
            assert_eq!(least.len(), 2, "{relaxations:?}");
            for ((family, fraction, binding), (want, by_hand, row)) in least
                .iter()
                .zip([(Family::Elevator, 0.2, "c"), (Family::Loads, 0.25, "a")])
            {
                assert_eq!((*family, *binding), (want, row));
                assert!((fraction - by_hand).abs() < 1e-7, "{family:?}: {fraction}");
            }
        }
        other => panic!("expected infeasible, got {other}"),
    }
}

struct Case {
    setup: TrimSetup,
    point: downwash::trim::FlightPointSetup,
    spline: SplineSurface,
    panels: SurfacePanels,
}

fn case(flight_point: usize, region: Region) -> Case {
    let aircraft = downwash::model::reference_aircraft().unwrap();
    let setup = TrimSetup::new(&aircraft, "reference", false, false).unwrap();
    let point = setup.flight_point(flight_point - 1).unwrap();
    let panels = SurfacePanels::new(setup.lattice(), 0);
    let spline = SplineSurface::new(region, SurfaceSpec::default(), panels.span_m).unwrap();
    Case {
        setup,
        point,
        spline,
        panels,
    }
}

fn paper_region() -> Region {
    Region {
        y1: 0.0,
        y2: 1.0,
        c_mov: 0.2,
        dy_cp: 3.0,
    }
}

fn scale(values: impl Iterator<Item = f64>) -> f64 {
    values.fold(0.0_f64, |m, v| m.max(v.abs()))
}

/// The affine model against the trim of the same movable: alpha and eta of the 2 x 2 trim,
/// the roll rate of the rolling-moment balance, section loads of both wings, the root bending
/// moment and every strip's hinge moment (both wings), on random flaperon nets.
#[test]
fn the_affine_model_equals_the_trim_of_the_movable_on_random_nets() {
    let c = case(8, paper_region());
    let model = AffineModel::new(&c.setup, &c.point, c.spline.clone(), c.panels.clone()).unwrap();
    let n = model.n_ctrl();
    let mut random = Sequence::new(7);
    for (trial, manoeuvre) in [Manoeuvre::LevelFlight, Manoeuvre::PullUp]
        .into_iter()
        .enumerate()
    {
        let flap: Vec<f64> = (0..n).map(|_| 0.3 * random.next()).collect();
        let aileron: Vec<f64> = (0..n).map(|_| 0.3 * random.next()).collect();
        let nets = ControlNets {
            flap: Some(flap.clone()),
            aileron: Some(aileron.clone()),
        };
        let movable = Movable::new(c.spline.clone(), c.panels.clone(), nets).unwrap();
        let extra = movable.outputs(&c.setup, &c.point);
        let result = trim_with(&c.setup, &c.point, manoeuvre, Some(&extra)).unwrap();
        let strips = movable.hinge_moments(&c.setup, &result, HingeLoad::Total, &extra);

        let n_z = manoeuvre.load_factor();
        let (alpha, eta) = problem::trim_symmetric(&model, n_z, &flap).unwrap();
        let a = &model.antisymmetric;
        let roll: f64 = (0..n).map(|k| a[(2, 1 + k)] * aileron[k]).sum();
        let p = -roll / a[(2, 0)];
        let symmetric = model.evaluate_symmetric(n_z, alpha, eta, &flap);
        let antisymmetric = model.evaluate_antisymmetric(p, &aileron);
        let what = format!("trial {trial} ({manoeuvre})");
        let close = |value: f64, reference: f64, magnitude: f64, name: &str| {
            let error = (value - reference).abs() / magnitude;
            assert!(
                error <= 1e-9,
                "{what} {name}: {value} vs trim {reference} (error {error:.1e} of {magnitude:.3e})"
            );
        };
        close(alpha, result.alpha_deg.to_radians(), 1.0, "alpha");
        close(eta, result.eta_deg.to_radians(), 1.0, "eta");
        close(p, result.p_deg_s.to_radians(), 1.0, "p");
        let stations = model.stations.len();
        let load_scale = scale(result.section_loads.iter().map(|l| l.mx));
        for (k, load) in result.section_loads.iter().enumerate() {
            let (station, parity) = if k < stations {
                (k, 1.0)
            } else {
                (k - stations, -1.0)
            };
            for (component, value) in [
                (Component::Fz, load.fz),
                (Component::Mx, load.mx),
                (Component::My, load.my),
            ] {
                let r = model.station_row(station, component);
                close(
                    symmetric[r] + parity * antisymmetric[r],
                    value,
                    load_scale,
                    "section load",
                );
            }
        }
        let hinge_scale = scale(strips.iter().map(|s| s.m));
        let n_strips = model.strips.len();
        assert_eq!(strips.len(), 2 * n_strips, "both wings' strips");
        // Strips come starboard then port; a port strip mirrors starboard strip `k - n`.
        let starboard_strip = |k: usize| {
            if k < n_strips {
                (k, 1.0)
            } else {
                (k - n_strips, -1.0)
            }
        };
        for (k, strip) in strips.iter().enumerate() {
            let (j, parity) = starboard_strip(k);
            let r = model.strip_row(j);
            assert!(
                (strip.y - parity * model.strips[j].y).abs() < 1e-12,
                "strip order"
            );
            close(
                symmetric[r] + parity * antisymmetric[r],
                strip.m,
                hinge_scale,
                "strip hinge moment",
            );
        }
        // The movable's own load: the trim's response to the movable alone against the model
        // whose strip rows drop the trim variables and the fixed terms.
        let control = model.clone().with_hinge_load(HingeLoad::Control);
        let own = movable.hinge_moments(&c.setup, &result, HingeLoad::Control, &extra);
        let symmetric = control.evaluate_symmetric(n_z, alpha, eta, &flap);
        let antisymmetric = control.evaluate_antisymmetric(p, &aileron);
        let own_scale = scale(own.iter().map(|s| s.m));
        for (k, strip) in own.iter().enumerate() {
            let (j, parity) = starboard_strip(k);
            let r = control.strip_row(j);
            close(
                symmetric[r] + parity * antisymmetric[r],
                strip.m,
                own_scale,
                "control strip hinge moment",
            );
        }
    }
}

fn limits() -> Limits {
    Limits {
        alpha_rad: 10f64.to_radians(),
        elevator_rad: 15f64.to_radians(),
        movable: downwash::model::reference_aircraft()
            .unwrap()
            .movable_limits
            .unwrap(),
    }
}

/// The MLA program's objective and feasibility of a net, evaluated on the affine model
/// directly (not through the LP): trim, attitude limits, budgets, envelope.
fn evaluate_mla(model: &AffineModel, data: &MlaData, weights: Weights, net: &[f64]) -> Option<f64> {
    let (alpha, eta) = problem::trim_symmetric(model, data.load_factor, net)?;
    // The LP's rows hold to 1e-7 relative (lp::ACCEPT).
    let tolerance = 1e-7;
    if alpha.abs() > data.limits.alpha_rad + tolerance
        || eta.abs() > data.limits.elevator_rad + tolerance
    {
        return None;
    }
    for (w, [lo, hi]) in net.iter().zip(data.budgets) {
        if *w < lo - tolerance || *w > hi + tolerance {
            return None;
        }
    }
    let out = model.evaluate_symmetric(data.load_factor, alpha, eta, net);
    for (k, station) in data.envelope.iter().enumerate() {
        for (component, bounds) in [
            (Component::Fz, &station.fz),
            (Component::Mx, &station.mx),
            (Component::My, &station.my),
        ] {
            let v = out[model.station_row(k, component)];
            let slack = 1e-7 * (bounds[0].value.abs() + bounds[1].value.abs());
            if v < bounds[0].value - slack || v > bounds[1].value + slack {
                return None;
            }
        }
    }
    let hinge: f64 = (0..model.strips.len())
        .map(|j| out[model.strip_row(j)].abs())
        .sum();
    let ratio = out[model.rbm_row()].abs() / data.rbm_clean_nm;
    Some(weights.hinge * (data.hinge_roll_nm + hinge) / data.hinge_max_nm + weights.rbm * ratio)
}

/// The paper's 1:1 weighting.
const EQUAL: Weights = Weights {
    hinge: 1.0,
    rbm: 1.0,
};

/// The net of the MLA optimum at 1:1 weights.
fn mla_optimum(model: &AffineModel, data: &MlaData) -> Vec<f64> {
    let (lp, index) = problem::mla(model, data, EQUAL, None);
    let solution = LpSolver::new(lp).unwrap().solve();
    assert_eq!(solution.status, Status::Optimal);
    index.net.values(&solution.x)
}

struct MlaCase {
    model: AffineModel,
    envelope: Vec<downwash::trim::EnvelopeStation>,
    rbm_clean_nm: f64,
}

fn mla_case(c: &Case) -> MlaCase {
    let model = AffineModel::new(&c.setup, &c.point, c.spline.clone(), c.panels.clone()).unwrap();
    let points: Vec<_> = (0..9).map(|i| c.setup.flight_point(i).unwrap()).collect();
    let envelope = downwash::trim::limit_loads_at(&c.setup, &points).unwrap();
    let zero = vec![0.0; model.n_ctrl()];
    let (a, e) = problem::trim_symmetric(&model, 2.5, &zero).unwrap();
    let rbm_clean_nm = model.evaluate_symmetric(2.5, a, e, &zero)[model.rbm_row()].abs();
    MlaCase {
        model,
        envelope,
        rbm_clean_nm,
    }
}

fn data<'a>(m: &'a MlaCase, budgets: &'a [[f64; 2]], chordwise: Chordwise) -> MlaData<'a> {
    MlaData {
        limits: limits(),
        load_factor: 2.5,
        budgets,
        envelope: &m.envelope,
        rbm_clean_nm: m.rbm_clean_nm,
        hinge_roll_nm: 1.0e4,
        hinge_max_nm: problem::hinge_reach_nm(&m.model, 2.5, budgets).unwrap() + 1.0e4,
        chordwise,
    }
}

/// Two spanwise stations of control points free (rigid chordwise), the rest held at zero: the
/// LP's optimum against the best point of a 201 x 201 grid of the two values.
#[test]
fn a_two_control_point_mla_problem_matches_brute_force_on_a_grid() {
    let c = case(8, paper_region());
    let m = mla_case(&c);
    let n_u = m.model.spline.n_ctrl_u();
    let free = [2usize, 8];
    let budgets: Vec<[f64; 2]> = (0..m.model.n_ctrl())
        .map(|k| {
            if free.contains(&(k / n_u)) {
                [-0.4, 0.55]
            } else {
                [0.0, 0.0]
            }
        })
        .collect();
    let data = data(&m, &budgets, Chordwise::Rigid);
    let weights = EQUAL;
    let net = &mla_optimum(&m.model, &data);
    let lp_value = evaluate_mla(&m.model, &data, weights, net).expect("the LP's net is feasible");
    let steps = 200;
    let mut best = f64::INFINITY;
    for i in 0..=steps {
        for j in 0..=steps {
            let value = |k: usize| -0.4 + 0.95 * k as f64 / steps as f64;
            let net: Vec<f64> = (0..m.model.n_ctrl())
                .map(|k| match k / n_u {
                    l if l == free[0] => value(i),
                    l if l == free[1] => value(j),
                    _ => 0.0,
                })
                .collect();
            if let Some(v) = evaluate_mla(&m.model, &data, weights, &net) {
                best = best.min(v);
            }
        }
    }
    eprintln!("LP {lp_value:.9}, grid best {best:.9}");
    assert!(best.is_finite(), "some grid point is feasible");
    assert!(lp_value <= best + 1e-9, "the LP is no worse than the grid");
    // The objective changes by at most |gradient| * half a grid step; the gradient is bounded
    // by the sum of the objective's sensitivities, well under 1 per unit downwash here.
    assert!(
        best - lp_value <= 0.95 / steps as f64,
        "the grid comes within its resolution: {}",
        best - lp_value
    );
}

/// The MLA optimum on the reference aircraft against 10^3 random feasible nets and every
/// bang-bang net of a small region (12 control points: 4096 nets).
#[test]
fn the_mla_optimum_beats_random_and_bang_bang_nets() {
    let small = Region {
        y1: 0.55,
        y2: 0.9,
        c_mov: 0.2,
        dy_cp: 10.0,
    };
    for (region, random_nets) in [(paper_region(), true), (small, false)] {
        let c = case(8, region);
        let m = mla_case(&c);
        let n = m.model.n_ctrl();
        // Small enough a box that bang-bang nets keep the loads within the envelope.
        let (lo, hi) = if random_nets {
            (-0.4, 0.55)
        } else {
            (-0.05, 0.05)
        };
        let budgets = vec![[lo, hi]; n];
        let data = data(&m, &budgets, Chordwise::Free);
        let weights = EQUAL;
        let optimum =
            evaluate_mla(&m.model, &data, weights, &mla_optimum(&m.model, &data)).unwrap();
        let mut tried = 0;
        let mut feasible = 0;
        let mut best = f64::INFINITY;
        if random_nets {
            let mut random = Sequence::new(11);
            while feasible < 1000 {
                tried += 1;
                // Small nets around zero stay inside the envelope and the attitude limits.
                let amplitude = 0.05 + 0.1 * (random.next() + 1.0);
                let net: Vec<f64> = (0..n).map(|_| amplitude * random.next()).collect();
                if let Some(v) = evaluate_mla(&m.model, &data, weights, &net) {
                    feasible += 1;
                    best = best.min(v);
                }
                assert!(tried < 100_000, "random nets are rarely feasible");
            }
        } else {
            assert_eq!(n, 12, "the small region has 4 x 3 control points");
            for bits in 0..(1u32 << n) {
                let net: Vec<f64> = (0..n)
                    .map(|k| if bits >> k & 1 == 1 { hi } else { lo })
                    .collect();
                tried += 1;
                if let Some(v) = evaluate_mla(&m.model, &data, weights, &net) {
                    feasible += 1;
                    best = best.min(v);
                }
            }
        }
        eprintln!("optimum {optimum:.6}, best of {feasible} feasible of {tried} nets {best:.6}");
        assert!(feasible > 0);
        assert!(
            optimum <= best + 1e-9,
            "optimum {optimum} vs best net {best}"
        );
    }
}

fn paper_spec(pareto: &str, flight_points: &str) -> LoadedSpec {
    let text = std::fs::read_to_string(PAPER).unwrap();
    let text = text.replace(
        "flight_points = \"all\"",
        &format!("flight_points = {flight_points}"),
    );
    let text = match text.find("[pareto]") {
        Some(k) => format!("{}{pareto}", &text[..k]),
        None => text + pareto,
    };
    let folder = std::env::temp_dir().join(format!("downwash-optimise-{}", std::process::id()));
    std::fs::create_dir_all(&folder).unwrap();
    let path = folder.join(format!("spec-{}.toml", text.len()));
    let text = text.replace(
        "aircraft/uharw.toml",
        concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/aircraft/uharw.toml"),
    );
    std::fs::write(&path, text).unwrap();
    spec::load(&path).unwrap()
}

/// The exact front at 12.8 kPa: every weighting's optimum by an independent simplex lies on
/// it, and so do the weighted-sum and epsilon points.
#[test]
fn the_exact_front_is_every_weightings_simplex_optimum_and_holds_the_weighted_and_epsilon_points() {
    let spec = paper_spec(
        "[pareto]\nmethod = \"exact\"\nweights = [[1.0, 1.0], [1.0, 4.0], [3.0, 1.0]]\nepsilon = [0.97, 0.99]\n",
        "[8]",
    );
    let result = study::run(&spec, None).unwrap();
    let point = &result.points[0];
    let front = &point.front;
    assert!(front.error.is_none(), "{:?}", front.error);
    let h_max = point.hinge_max_nm.unwrap();
    let vertices: Vec<[f64; 2]> = front
        .points
        .iter()
        .filter(|p| p.method == Method::Exact)
        .map(|p| [p.state.rbm_ratio, p.hinge_all_nm / h_max])
        .collect();
    eprintln!("{} vertices: {vertices:?}", vertices.len());
    assert!(vertices.len() >= 2, "a trade-off exists");
    // Completeness against an independent simplex: for any weighting, the weighted MLA LP's
    // optimum (plus the constant roll part) is the least weighted value over the vertices. A
    // missing vertex, or a vertex that is not optimal, makes the front's value too high.
    let hq = point.hq.state.as_ref().unwrap();
    let budgets = point.budgets.as_ref().unwrap();
    let data = MlaData {
        limits: result.limits,
        load_factor: spec.spec.mla.load_factor,
        budgets,
        envelope: &result.envelope,
        rbm_clean_nm: point.rbm_clean_nm,
        hinge_roll_nm: hq.hinge_nm,
        hinge_max_nm: h_max,
        chordwise: spec.chordwise(),
    };
    for k in 0..=12 {
        let angle = std::f64::consts::FRAC_PI_2 * (k as f64 + 0.5) / 13.0;
        let weights = Weights {
            hinge: angle.sin(),
            rbm: angle.cos(),
        };
        let (lp, _) = problem::mla(&point.model, &data, weights, None);
        let Simplex::Optimal(simplex) = simplex::solve_lp(&lp, "weighted MLA") else {
            panic!("the weighted MLA LP at {weights:?} has no optimum for the simplex");
        };
        let simplex = simplex + weights.hinge * hq.hinge_nm / h_max;
        let front = vertices
            .iter()
            .map(|f| weights.rbm * f[0] + weights.hinge * f[1])
            .fold(f64::INFINITY, f64::min);
        // The front keeps vertices that lie 1e-6 (relative) below an edge: the solves' accuracy.
        assert!(
            (front - simplex).abs() <= 2e-6 * (1.0 + simplex.abs()),
            "at {weights:?}: the front's least value {front:.9} against the simplex {simplex:.9}"
        );
    }
    // The front's lower envelope at an RBM ratio.
    let on_front = |ratio: f64| -> Option<f64> {
        // The end vertices are lexicographic optima whose second stage holds the first
        // objective to `lexicographic_cap` (1e-6), so a point of the same least value can sit
        // beyond an end: there the front is flat, at the end vertex's value.
        let (first, last) = (vertices[0], vertices[vertices.len() - 1]);
        if ratio <= first[0] {
            return Some(first[1]);
        }
        if ratio >= last[0] {
            return Some(last[1]);
        }
        vertices
            .windows(2)
            .find(|w| ratio >= w[0][0] && ratio <= w[1][0])
            .map(|w| {
                let t = (ratio - w[0][0]) / (w[1][0] - w[0][0]);
                w[0][1] + t * (w[1][1] - w[0][1])
            })
    };
    let others: Vec<_> = front
        .points
        .iter()
        .filter(|p| p.method != Method::Exact)
        .collect();
    assert_eq!(others.len(), 5);
    for p in others {
        let f = [p.state.rbm_ratio, p.hinge_all_nm / h_max];
        let envelope = on_front(f[0])
            .unwrap_or_else(|| panic!("{:?} point {f:?} is outside the front's range", p.method));
        // Vertices within 1e-6 of an edge are dropped (the solves' accuracy, pareto.rs).
        assert!(
            (f[1] - envelope).abs() <= 2e-6,
            "{:?} point {f:?} is off the front ({envelope})",
            p.method
        );
        if let Some(e) = p.epsilon {
            assert!(f[0] <= e + 1e-9, "epsilon point within its bound");
        }
    }
}

/// A Pareto solver's weighted point equals a fresh MLA solve with the same weights.
#[test]
fn the_pareto_solver_reuses_one_solver_without_changing_the_answer() {
    let c = case(8, paper_region());
    let m = mla_case(&c);
    let budgets = vec![[-0.4, 0.55]; m.model.n_ctrl()];
    let data = data(&m, &budgets, Chordwise::Rigid);
    let mut pareto = ParetoSolver::new(&m.model, data.clone()).unwrap();
    for weights in [
        Weights {
            hinge: 1.0,
            rbm: 1.0,
        },
        Weights {
            hinge: 0.2,
            rbm: 1.0,
        },
    ] {
        let reused = pareto.weighted(weights).unwrap();
        let (lp, index) = problem::mla(&m.model, &data, weights, None);
        let fresh = LpSolver::new(lp).unwrap().solve();
        let net = &index.net.values(&fresh.x);
        let a = evaluate_mla(&m.model, &data, weights, &reused.state.net).unwrap();
        let b = evaluate_mla(&m.model, &data, weights, net).unwrap();
        assert!(
            (a - b).abs() <= 1e-7 * (1.0 + b.abs()),
            "reused {a} vs fresh {b}"
        );
    }
}

/// The surface operator's product `H[:, region] B` against the direct solve on the basis
/// columns, for the paper's region and one whose edges cut panels.
#[test]
fn the_surface_operator_product_equals_the_direct_solve_of_the_basis() {
    use downwash::optimise::operator::SurfaceOperator;
    let c = case(8, paper_region());
    let start = std::time::Instant::now();
    let operator = SurfaceOperator::new(&c.setup, &c.point, 0);
    eprintln!(
        "surface operator: {} columns in {:?}",
        operator.panels.len(),
        start.elapsed()
    );
    let cut = Region {
        y1: 0.137,
        y2: 0.861,
        c_mov: 0.23,
        dy_cp: 2.5,
    };
    for region in [paper_region(), cut] {
        let spline = SplineSurface::new(region, SurfaceSpec::default(), c.panels.span_m).unwrap();
        let direct =
            AffineModel::new(&c.setup, &c.point, spline.clone(), c.panels.clone()).unwrap();
        let product =
            AffineModel::from_operator(&c.setup, &c.point, &operator, spline, c.panels.clone())
                .unwrap();
        for (a, b, what) in [
            (&direct.symmetric, &product.symmetric, "symmetric"),
            (
                &direct.antisymmetric,
                &product.antisymmetric,
                "antisymmetric",
            ),
        ] {
            assert_eq!((a.nrows(), a.ncols()), (b.nrows(), b.ncols()));
            for r in 0..a.nrows() {
                let magnitude = (0..a.ncols())
                    .fold(0.0_f64, |m, k| m.max(a[(r, k)].abs()))
                    .max(1e-300);
                for k in 0..a.ncols() {
                    let error = (a[(r, k)] - b[(r, k)]).abs() / magnitude;
                    assert!(
                        error <= 1e-9,
                        "{region} {what} row {r} column {k}: {} vs {} ({error:.1e})",
                        b[(r, k)],
                        a[(r, k)]
                    );
                }
            }
        }
    }
}

/// `hinge_reach_nm`, the closed form of `M_beta,max`'s MLA part (each strip's largest
/// `|M_strip|` over the budget box, alpha and eta trimmed, both wings), against brute force:
/// every vertex of the box of a 12-point region, trimmed by the 2 x 2 solve and evaluated on
/// the model (an affine function's largest magnitude over a box is at a vertex).
#[test]
fn the_hinge_reach_is_the_largest_strip_moment_over_the_budget_box_by_brute_force() {
    let region = Region {
        y1: 0.75,
        y2: 1.0,
        c_mov: 0.2,
        dy_cp: 6.0,
    };
    let c = case(8, region);
    for load in [HingeLoad::Total, HingeLoad::Control] {
        let model = AffineModel::new(&c.setup, &c.point, c.spline.clone(), c.panels.clone())
            .unwrap()
            .with_hinge_load(load);
        let n = model.n_ctrl();
        assert_eq!(n, 12, "a region small enough to enumerate");
        // Budgets as an HQ net would leave them: uneven, some one-sided.
        let budgets: Vec<[f64; 2]> = (0..n)
            .map(|k| [-0.4 + 0.03 * k as f64, 0.55 - 0.04 * k as f64])
            .collect();
        let closed = problem::hinge_reach_nm(&model, 2.5, &budgets).unwrap();
        let mut largest = vec![0.0_f64; model.strips.len()];
        for corner in 0..1u32 << n {
            let net: Vec<f64> = (0..n)
                .map(|k| budgets[k][((corner >> k) & 1) as usize])
                .collect();
            let (alpha, eta) = problem::trim_symmetric(&model, 2.5, &net).unwrap();
            let out = model.evaluate_symmetric(2.5, alpha, eta, &net);
            for (j, m) in largest.iter_mut().enumerate() {
                *m = m.max(out[model.strip_row(j)].abs());
            }
        }
        let brute = problem::MLA_WINGS * largest.iter().sum::<f64>();
        assert!(
            (closed - brute).abs() <= 1e-9 * brute,
            "{load:?}: closed form {closed} against the vertices' {brute}"
        );
    }
}

/// The least relaxations an infeasible status reports, checked on programs built afresh with
/// the limits changed (no relaxation variable): partial TE (`y2 = 0.85`) at 9.4 kPa, whose MLA
/// program is infeasible with the budgets its roll leaves. The angle-of-attack limit widened by
/// the reported fraction (plus 1e-4 of it) makes the program feasible and by 1 % less does
/// not; likewise every budget widened by the reported downwash.
#[test]
fn the_least_relaxations_of_an_infeasible_mla_program_are_the_least_that_restore_it() {
    let mut region = paper_region();
    region.y2 = 0.85;
    let c = case(3, region);
    let m = mla_case(&c);
    let roll_rate = 15f64.to_radians();
    let (hq, hq_index, _) = study::solve_hq(
        &m.model,
        &limits(),
        roll_rate,
        Chordwise::Rigid,
        &m.envelope,
        downwash::optimise::lp::Engine::Auto,
        |_, _, _| {},
    )
    .unwrap();
    assert!(hq.is_optimal(), "{}", hq.status);
    let roll = downwash::optimise::outcome::hq_state(&m.model, &hq_index, &hq.x);
    let budgets = problem::budgets(&limits().movable, &roll.flap, &roll.aileron);
    let solve = |limits: Limits, budgets: &[[f64; 2]]| {
        let mut data = data(&m, budgets, Chordwise::Rigid);
        data.limits = limits;
        let (lp, _) = problem::mla(&m.model, &data, EQUAL, None);
        LpSolver::new(lp).unwrap().solve()
    };
    let Status::Infeasible { relaxations, .. } = solve(limits(), &budgets).status else {
        panic!("partial TE at 9.4 kPa should be infeasible");
    };
    let widening = |family: Family| {
        relaxations
            .iter()
            .find(|r| r.family == family)
            .unwrap_or_else(|| panic!("no {family:?} relaxation in {relaxations:?}"))
            .widening
    };
    let aoa = widening(Family::AngleOfAttack);
    let with_aoa = |factor: f64| {
        let mut l = limits();
        l.alpha_rad *= 1.0 + factor * aoa;
        solve(l, &budgets).is_optimal()
    };
    assert!(
        with_aoa(1.0 + 1e-4),
        "alpha limit {aoa} wider is not enough"
    );
    assert!(
        !with_aoa(0.99),
        "alpha limit 0.99 x {aoa} wider is already enough"
    );
    let defl = widening(Family::Deflection);
    let with_defl = |factor: f64| {
        let t = factor * defl;
        let wider: Vec<[f64; 2]> = budgets.iter().map(|[lo, hi]| [lo - t, hi + t]).collect();
        solve(limits(), &wider).is_optimal()
    };
    assert!(with_defl(1.0 + 1e-4), "budgets {defl} wider are not enough");
    assert!(
        !with_defl(0.99),
        "budgets 0.99 x {defl} wider are already enough"
    );
}

/// The hinge arms against the lattice's geometry, on the reference wing (tapered and swept) with
/// a region whose hinge line cuts panels (`c_mov = 0.23`) and whose ends cut strips: for every
/// covered starboard panel, the hinge moment per newton on that panel alone, from the trim side
/// (`hinge::strip_moments`) and from the affine model's strip weights (`coverage q A r` over
/// `q A`), equals the panel's geometric coverage times the chordwise distance from the hinge
/// line (`x = le + (1 - c_mov) c` at the strip's mid-span) to the covered part's load point,
/// taken from the panel's corners: its 1/4-chord point where the panel is wholly aft of the
/// hinge, 1/4 of the part aft of the hinge where the hinge cuts it.
#[test]
fn hinge_arms_are_the_distances_from_the_hinge_line_in_the_lattice_geometry() {
    let region = Region {
        y1: 0.13,
        y2: 0.71,
        c_mov: 0.23,
        dy_cp: 3.0,
    };
    let c = case(8, region);
    let lattice = c.setup.lattice();
    let model = AffineModel::new(&c.setup, &c.point, c.spline.clone(), c.panels.clone()).unwrap();
    let basis = downwash::movables::BasisMatrix::build(&c.spline, &c.panels).unwrap();
    let hinge_fraction = 1.0 - region.c_mov;
    let q = c.point.flight.q_pa;
    let (mut checked, mut cut) = (0, 0);
    for (j, hinge_strip) in model.strips.iter().enumerate() {
        let strip = &c.panels.strips[hinge_strip.strip];
        let hinge_x = strip.le_x + hinge_fraction * strip.chord;
        for &(p, weight) in &hinge_strip.weights {
            let panel = &lattice.panels[p];
            let coverage = common::region_coverage(panel, region.y1, region.y2, region.c_mov);
            assert!(coverage > 0.0, "strip {j}: panel {p} is not covered");
            // The panel's chordwise extent at mid-span from its 1/4-chord point and its chord.
            let (front, aft) = (
                panel.l.x - 0.25 * panel.chord,
                panel.l.x + 0.75 * panel.chord,
            );
            let load_x = if front >= hinge_x - 1e-9 {
                panel.l.x
            } else {
                cut += 1;
                hinge_x + 0.25 * (aft - hinge_x)
            };
            let arm = load_x - hinge_x;
            let expected = coverage * arm;
            let affine = weight / (q * panel.area);
            let mut force = vec![0.0; lattice.len()];
            force[p] = 1.0;
            let trim_side: f64 = downwash::movables::hinge::strip_moments(
                &basis,
                &c.panels,
                hinge_fraction,
                &force,
                &[downwash::geometry::Side::Right],
            )
            .iter()
            .map(|m| m.m)
            .sum();
            for (what, value) in [("affine model", affine), ("strip_moments", trim_side)] {
                assert!(
                    (value - expected).abs() <= 1e-9 * (1.0 + expected.abs()),
                    "{what}, strip {j}, panel {p}: {value} against the geometry's {expected}"
                );
            }
            checked += 1;
        }
    }
    assert!(
        cut > 0 && checked > cut,
        "{checked} panels, {cut} cut by the hinge"
    );
}
