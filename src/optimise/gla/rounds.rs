//! The rounds of a lazily grown GLA program (module docs of [`super`], "Rows"): one solver
//! takes each round's new rows as cuts until no sample breaks a row or `max_rounds` is
//! reached, and each gust's outcome is read from the program solved last, with its schedule
//! re-simulated by a fresh forward response.

use super::breaches::{breaches, broken};
use super::program::{Block, program};
use super::{GlaOutcome, GlaPoint, Gust, largest_magnitude};
use crate::optimise::lp::{Engine, Lp, LpSolver, Solution, Status, default_engine};
use crate::optimise::problem::MLA_WINGS;

/// The program solved last, its solver, and the work of every round.
struct Rounds {
    solver: LpSolver,
    solution: Solution,
    rounds: usize,
    pivots: u64,
}

/// The size of the program solved last and the time every round took, shared by the gusts'
/// outcomes.
struct Size {
    variables: usize,
    rows: usize,
    nonzeros: usize,
    seconds: f64,
}

pub(super) fn solve_gusts(
    point: &GlaPoint,
    gusts: &[Gust],
    mut record: impl FnMut(&LpSolver, &Solution),
) -> Result<Vec<GlaOutcome>, String> {
    let clock = std::time::Instant::now();
    let (mut lp, mut blocks, rbm_scale) = program(point, gusts);
    let rounds = solve_lazily(point, &mut lp, &mut blocks, rbm_scale, engine_for(gusts))?;
    record(&rounds.solver, &rounds.solution);
    let nonzeros = lp.rows.iter().map(|r| r.coefficients.len()).sum();
    let seconds = clock.elapsed().as_secs_f64();
    let size = Size {
        variables: lp.variables.len(),
        rows: lp.rows.len(),
        nonzeros,
        seconds,
    };
    let several = blocks.len() > 1;
    Ok(blocks
        .into_iter()
        .map(|block| outcome(point, block, &rounds, &size, several, rbm_scale))
        .collect())
}

/// The engine of every round. The envelope of several gusts goes to clarabel unless the user
/// named an engine: at flight point 8, 50 m up and down (513 variables, 10318 rows at the
/// end), the simplex took 46 s over its rounds against clarabel's 22.6 s, as its pivots
/// each cost in proportion to rows times variables; one gust's program (293 variables,
/// 4156 rows) is the other way round, 3.4-3.7 s against 6.1-6.5 s (`bench gla`).
fn engine_for(gusts: &[Gust]) -> Engine {
    match default_engine() {
        Engine::Auto if gusts.len() > 1 => Engine::InteriorPoint,
        named => named,
    }
}

/// Solves `lp` round by round, taking in the rows each round's optimum breaks, with one
/// solver for every round: the simplex takes each round's new rows as cuts from the last
/// round's basis.
fn solve_lazily(
    point: &GlaPoint,
    lp: &mut Lp,
    blocks: &mut [Block],
    rbm_scale: f64,
    engine: Engine,
) -> Result<Rounds, String> {
    let mut rounds = 0;
    let mut pivots = 0u64;
    let mut solver = LpSolver::with_engine(lp.clone(), engine)?.cold_by_simplex();
    let solution = loop {
        rounds += 1;
        let seen = solver.lp().rows.len();
        solver.add_rows(&lp.rows[seen..]);
        let solution = solver.solve();
        pivots += u64::from(solution.iterations);
        // A round that stops just short of clarabel's tolerances (`AlmostSolved`, refused by
        // the checks) is near its optimum: the rows its iterate breaks are the ones the next
        // round needs anyway, and that round is another program (on the reference aircraft,
        // 1 of 160 first attempts at flight point 2, 9 m up).
        let nearly = solution.solver_status == "AlmostSolved";
        if !(solution.is_optimal() || nearly) {
            break solution;
        }
        if rounds >= point.max_rounds {
            break last_round(point, blocks, solution, rbm_scale);
        }
        let mut added = false;
        for block in blocks.iter_mut() {
            let more = broken(point, block, &solution.x, rbm_scale);
            added |= !more.is_empty();
            block.take_in(lp, point, &more, rbm_scale);
        }
        if !added {
            break solution;
        }
    };
    Ok(Rounds {
        solver,
        solution,
        rounds,
        pivots,
    })
}

/// The solution of the last allowed round: [`Status::NotConverged`] where an optimum still
/// breaks rows. The same test as a round's (`broken`), so a program whose last allowed round
/// converges is optimal; a round that stopped short of the solver's tolerances keeps its own
/// status.
fn last_round(
    point: &GlaPoint,
    blocks: &[Block],
    mut solution: Solution,
    rbm_scale: f64,
) -> Solution {
    let open = blocks
        .iter()
        .any(|block| !broken(point, block, &solution.x, rbm_scale).is_empty());
    if solution.is_optimal() && open {
        let (mut count, mut worst) = (0, 0.0_f64);
        for block in blocks {
            let (n, w) = breaches(point, block, &solution.x, rbm_scale);
            count += n;
            worst = worst.max(w);
        }
        solution.status = Status::NotConverged {
            broken: count,
            worst,
        };
    }
    solution
}

/// One gust's outcome from the program solved last; at an optimum, with its schedule's
/// peaks from a fresh forward response.
fn outcome(
    point: &GlaPoint,
    block: Block,
    rounds: &Rounds,
    size: &Size,
    several: bool,
    rbm_scale: f64,
) -> GlaOutcome {
    let solution = &rounds.solution;
    let gust = block.gust;
    let direction = gust.amplitude_m_s.signum();
    let mut outcome = GlaOutcome {
        gust,
        rbm_one_g_nm: point.rbm_one_g,
        rbm_clean_peak_nm: point.rbm_one_g + direction * block.clean_increment,
        rbm_bound_peak_nm: None,
        rbm_resimulated_peak_nm: None,
        hinge_peak_nm: None,
        hinge_clean_peaks_nm: Vec::new(),
        hinge_bound_peaks_nm: Vec::new(),
        objective_rbm: None,
        schedule: None,
        clean_increments: block.responses.clean[0].clone(),
        bound_increments: Vec::new(),
        spacings_s: block.knots.spacings_s,
        dt_s: block.knots.dt_s,
        rounds: rounds.rounds,
        pivots: rounds.pivots,
        variables: size.variables,
        rows: size.rows,
        nonzeros: size.nonzeros,
        seconds: size.seconds,
        solution: solution.clone(),
    };
    let first_hinge = 1 + point.monitors.len();
    let hinge_peaks = |increments: &[Vec<f64>]| -> Vec<f64> {
        point
            .hinges
            .iter()
            .zip(increments)
            .map(|(h, y)| y.iter().fold(0.0_f64, |m, v| m.max((h.one_g + v).abs())))
            .collect()
    };
    outcome.hinge_clean_peaks_nm = hinge_peaks(&block.responses.clean[first_hinge..]);
    if solution.is_optimal() {
        let x = &solution.x;
        let schedule = block.index.schedule(x, block.knots.times_s());
        let mut cs: Vec<usize> = vec![0];
        cs.extend(first_hinge..first_hinge + point.hinges.len());
        let mut forward = block.forward(point, &schedule, &cs);
        let hinge_increments = forward.split_off(1);
        let forward = forward.remove(0);
        // Alone, the gust's peak is the epigraph; among several, only the worst
        // gust's is, and each gust's own is its largest sample on the program's
        // columns.
        let peak = if several {
            largest_magnitude(&block.responses.controlled(&block.index, 0, x))
        } else {
            x[block.index.rbm] * rbm_scale
        };
        outcome.rbm_bound_peak_nm = Some(point.rbm_one_g + direction * peak);
        outcome.objective_rbm = Some(point.weights.rbm * x[block.index.rbm]);
        outcome.rbm_resimulated_peak_nm =
            Some(point.rbm_one_g + direction * largest_magnitude(&forward));
        outcome.bound_increments = forward;
        outcome.hinge_bound_peaks_nm = hinge_peaks(&hinge_increments);
        outcome.hinge_peak_nm = Some(MLA_WINGS * outcome.hinge_bound_peaks_nm.iter().sum::<f64>());
        outcome.schedule = Some(schedule);
    }
    outcome
}
