//! The HQ and MLA problems of the paper (§4, Eqs. 12-16, Table 4) as linear programs on the
//! affine model of a flaperon region at a flight point.
//!
//! **HQ** (§4, §5.1): the aircraft trimmed at 1 g in a steady roll with the reference aileron at
//! zero. Variables alpha, eta, the roll rate p, the flap net f and the aileron net a (the
//! flaperon: `f + a` on the starboard wing, `f - a` on the port wing) and one epigraph variable
//! per strip and wing. Minimise `M_beta,roll = sum |M_strip|` over both wings subject to lift =
//! weight, pitching and rolling moment zero, `p >= p_req` (C_p), `|alpha| <= 10 deg` (C_AoA),
//! `|eta| <= 15 deg` (C_eta), C_loads (Fz, Mx and My at every station of both wings within the
//! clean aircraft's limit-load envelope: Eq. 15 applies to both problems) and C_defl at every
//! control point: `f` within the flap limits,
//! `a` within the aileron limits, `f + a` and `f - a` within the flaperon limits. The flap part
//! is free, so it is used (as a high-lift device) only where the trim needs it.
//!
//! **MLA** (§4.2, §5.2): the pull-up at `n_z` (2.5 g) with one symmetric net m (the flaperon
//! deflected alike on both wings; no roll). Minimise
//! `w_hinge M_beta,all / M_beta,max + w_rbm |RBM| / |RBM_clean|` (Eqs. 13-14) with
//! `M_beta,all = M_beta,roll + M_beta,MLA`, `M_beta,MLA` the `sum |M_strip|` over both wings
//! (the starboard strips counted twice, [`MLA_WINGS`], as `downwash trim` counts a symmetric
//! case), subject to the trim, C_AoA,
//! C_eta, the budgets of Eq. 16 and C_loads (every starboard station's Fz, Mx and My within the
//! clean aircraft's limit-load envelope). The root bending moment enters through an epigraph
//! `r >= +-RBM / |RBM_clean|`, so a sign change can never pass for a reduction.
//!
//! **Budgets (Eq. 16).** At control point j the HQ solution deflects `f_j + a_j` on one wing
//! and `f_j - a_j` on the other; the MLA net keeps both inside the flaperon limits `[lo, hi]`:
//! `lo - min(w_j^HQ) <= m_j <= hi - max(w_j^HQ)`, and C_defl holds for the MLA net on its own
//! (`lo <= m_j <= hi`): the budget is the intersection. The interval always contains 0.
//!
//! **M_beta,max**, the paper's "maximum achievable" hinge moment that scales Eq. 13, is defined
//! here as `M_beta,roll + sum_j max |M_j(m)|`: each starboard strip's largest hinge-moment
//! magnitude over the MLA budget box, with alpha and eta trimmed (the 2 x 2 trim eliminated,
//! so `M_j` is affine in m and its maximum over the box is in closed form; C_AoA, C_eta and
//! C_loads ignored). It bounds every feasible `M_beta,all`, so the scaled term lies in [0, 1]
//! like the RBM ratio.

use super::affine::{AffineModel, Component, FZ, PITCH, ROLL};
#[cfg(doc)]
use super::lp::lexicographic_cap;
use super::lp::{Family, Lp, Sense};
use crate::model::MovableLimits;
use crate::trim::EnvelopeStation;
use std::ops::Range;

/// Epigraph variables are in units of this many N m (clarabel equilibrates the rest).
pub const HINGE_UNIT_NM: f64 = 1e4;

/// The wings a symmetric (MLA) net's starboard strips stand for: the net acts alike on both, so
/// `M_beta,MLA` counts each starboard strip twice, as `M_beta,roll` counts both wings' strips
/// (Eq. 12 sums over every strip of the movable).
pub const MLA_WINGS: f64 = 2.0;

/// The limits of Table 4 other than the loads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    pub alpha_rad: f64,
    pub elevator_rad: f64,
    pub movable: MovableLimits,
}

/// Weights of the MLA objective.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights {
    pub hinge: f64,
    pub rbm: f64,
}

/// Where the variables of the HQ program are.
#[derive(Debug, Clone, PartialEq)]
pub struct HqIndex {
    pub alpha: usize,
    pub eta: usize,
    pub p: usize,
    pub flap: NetVariables,
    pub aileron: NetVariables,
    pub t_right: Range<usize>,
    pub t_left: Range<usize>,
    /// `u >= |aileron|` per aileron variable, for the tie-break stage.
    pub u: Range<usize>,
}

/// How the chordwise control points of one spanwise station may differ.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Chordwise {
    /// Free: the paper's parameterisation (a morphing movable; 4 points can reflex).
    Free,
    /// All equal: constant chordwise downwash, a plain rigid flap.
    Rigid,
}

/// The LP variables of a control net: one per control point (free chordwise), or one per
/// spanwise station that all its chordwise points take (rigid: no equality rows, and a dense
/// block a quarter as wide, which is what an interior-point iteration pays for).
#[derive(Debug, Clone, PartialEq)]
pub struct NetVariables {
    pub vars: Range<usize>,
    /// The variable of each control point.
    pub of_point: Vec<usize>,
}

impl NetVariables {
    fn new(lp: &mut Lp, prefix: &str, model: &AffineModel, chordwise: Chordwise) -> Self {
        let n = model.n_ctrl();
        let n_u = model.spline.n_ctrl_u();
        let (count, group) = match chordwise {
            Chordwise::Free => (n, 1),
            Chordwise::Rigid => (n / n_u, n_u),
        };
        let vars = range(lp, prefix, count, 0.0);
        let of_point = (0..n).map(|c| vars.start + c / group).collect();
        Self { vars, of_point }
    }

    /// The net's value at every control point.
    pub fn values(&self, x: &[f64]) -> Vec<f64> {
        self.of_point.iter().map(|&j| x[j]).collect()
    }

    /// Each variable with the first control point it stands for.
    fn variables(&self) -> Vec<(usize, usize)> {
        let mut seen = Vec::new();
        for (c, &j) in self.of_point.iter().enumerate() {
            if seen.last().is_none_or(|&(v, _)| v != j) {
                seen.push((j, c));
            }
        }
        seen
    }

    /// `sum_c coefficient(c) x[var(c)]`, merged per variable.
    fn terms(&self, sign: f64, coefficient: impl Fn(usize) -> f64) -> Vec<(usize, f64)> {
        let mut terms: Vec<(usize, f64)> = Vec::with_capacity(self.vars.len());
        for (c, &j) in self.of_point.iter().enumerate() {
            match terms.last_mut() {
                Some((v, a)) if *v == j => *a += sign * coefficient(c),
                _ => terms.push((j, sign * coefficient(c))),
            }
        }
        terms
    }
}

/// Where the variables of the MLA program are.
#[derive(Debug, Clone, PartialEq)]
pub struct MlaIndex {
    pub alpha: usize,
    pub eta: usize,
    pub net: NetVariables,
    pub t: Range<usize>,
    pub rbm: usize,
    /// The epsilon row on the RBM ratio, when built.
    pub epsilon_row: Option<usize>,
}

/// A control point's label: `(i, l)`, chordwise and spanwise.
fn control_point(model: &AffineModel, c: usize) -> String {
    let n_u = model.spline.n_ctrl_u();
    format!("(i={}, l={})", c % n_u, c / n_u)
}

fn range(lp: &mut Lp, prefix: &str, n: usize, cost: f64) -> Range<usize> {
    let start = lp.variables.len();
    for k in 0..n {
        lp.variable(format!("{prefix}[{k}]"), cost);
    }
    start..start + n
}

/// Coefficients of output row `r` of `matrix` (columns: the `leading` variables, then the
/// net's control points), scaled by `sign`.
fn row_terms(
    matrix: &faer::Mat<f64>,
    r: usize,
    leading: &[usize],
    net: &NetVariables,
    sign: f64,
) -> Vec<(usize, f64)> {
    let k = leading.len();
    let mut terms: Vec<(usize, f64)> = leading
        .iter()
        .enumerate()
        .map(|(c, &j)| (j, sign * matrix[(r, c)]))
        .collect();
    terms.extend(net.terms(sign, |c| matrix[(r, k + c)]));
    terms
}

/// Symmetric output row `r` on `[alpha, eta, net...]`.
fn symmetric_terms(
    model: &AffineModel,
    r: usize,
    alpha: usize,
    eta: usize,
    net: &NetVariables,
    sign: f64,
) -> Vec<(usize, f64)> {
    row_terms(&model.symmetric, r, &[alpha, eta], net, sign)
}

/// Antisymmetric output row `r` on `[p, net...]`.
fn antisymmetric_terms(
    model: &AffineModel,
    r: usize,
    p: usize,
    net: &NetVariables,
    sign: f64,
) -> Vec<(usize, f64)> {
    row_terms(&model.antisymmetric, r, &[p], net, sign)
}

/// `|terms . x + offset| <= scale t` as two rows, `t` being `(variable, scale)`.
fn push_epigraph(
    lp: &mut Lp,
    terms: Vec<(usize, f64)>,
    offset: f64,
    (t, scale): (usize, f64),
    label: &str,
) {
    for sign in [1.0, -1.0] {
        let mut row: Vec<(usize, f64)> = terms.iter().map(|&(j, a)| (j, sign * a)).collect();
        row.push((t, -scale));
        lp.push(Sense::AtMost, row, -sign * offset, Family::Epigraph, label);
    }
}

/// Trim rows at load factor `n_z`.
fn push_trim(
    lp: &mut Lp,
    model: &AffineModel,
    n_z: f64,
    alpha: usize,
    eta: usize,
    net: &NetVariables,
) {
    let constant = model.constant(n_z);
    lp.push(
        Sense::Equal,
        symmetric_terms(model, FZ, alpha, eta, net, 1.0),
        n_z * model.weight_n - constant[FZ],
        Family::Trim,
        format!("lift = {n_z} m g"),
    );
    lp.push(
        Sense::Equal,
        symmetric_terms(model, PITCH, alpha, eta, net, 1.0),
        -constant[PITCH],
        Family::Trim,
        "pitching moment = 0",
    );
}

fn push_attitude(lp: &mut Lp, limits: &Limits, alpha: usize, eta: usize) {
    let a = limits.alpha_rad;
    lp.push_range(
        vec![(alpha, 1.0)],
        [-a, a],
        Family::AngleOfAttack,
        "alpha [rad]",
    );
    let e = limits.elevator_rad;
    lp.push_range(vec![(eta, 1.0)], [-e, e], Family::Elevator, "eta [rad]");
}

/// C_defl of a flaperon at every control point (variable): the flap part within the flap
/// limits, the aileron part within the aileron limits, `flap +- aileron` within the flaperon
/// limits; and `u >= |aileron|` for the tie-break.
fn push_flaperon_limits(
    lp: &mut Lp,
    model: &AffineModel,
    m: &MovableLimits,
    [flap, aileron]: [&NetVariables; 2],
    u: &Range<usize>,
) {
    for (k, ((f, c), (a, _))) in flap
        .variables()
        .into_iter()
        .zip(aileron.variables())
        .enumerate()
    {
        let cp = control_point(model, c);
        for sign in [1.0, -1.0] {
            lp.push(
                Sense::AtMost,
                vec![(a, sign), (u.start + k, -1.0)],
                0.0,
                Family::Epigraph,
                format!("|aileron{cp}| <= u"),
            );
        }
        lp.push_range(
            vec![(f, 1.0)],
            m.flap,
            Family::Deflection,
            &format!("flap{cp}"),
        );
        lp.push_range(
            vec![(a, 1.0)],
            m.aileron,
            Family::Deflection,
            &format!("aileron{cp}"),
        );
        for (wing, sign) in [("starboard", 1.0), ("port", -1.0)] {
            lp.push_range(
                vec![(f, 1.0), (a, sign)],
                m.flaperon,
                Family::Deflection,
                &format!("flaperon{cp} {wing}"),
            );
        }
    }
}

/// The HQ program of a flaperon at 1 g with the steady roll rate at least `roll_rate_rad_s`,
/// every station's loads on both wings inside the clean limit-load `envelope` (C_loads).
pub fn hq(
    model: &AffineModel,
    limits: &Limits,
    roll_rate_rad_s: f64,
    chordwise: Chordwise,
    envelope: &[EnvelopeStation],
) -> (Lp, HqIndex) {
    let n_strips = model.strips.len();
    let mut lp = Lp::default();
    let alpha = lp.variable("alpha", 0.0);
    let eta = lp.variable("eta", 0.0);
    let p = lp.variable("p", 0.0);
    let flap = NetVariables::new(&mut lp, "flap", model, chordwise);
    let aileron = NetVariables::new(&mut lp, "aileron", model, chordwise);
    let t_right = range(&mut lp, "t_right", n_strips, 1.0);
    let t_left = range(&mut lp, "t_left", n_strips, 1.0);
    let u = range(&mut lp, "u", aileron.vars.len(), 0.0);
    push_trim(&mut lp, model, 1.0, alpha, eta, &flap);
    lp.push(
        Sense::Equal,
        antisymmetric_terms(model, ROLL, p, &aileron, 1.0),
        0.0,
        Family::Trim,
        "rolling moment = 0",
    );
    lp.push(
        Sense::AtMost,
        vec![(p, -1.0)],
        -roll_rate_rad_s,
        Family::RollRate,
        format!("p >= {:.4} deg/s", roll_rate_rad_s.to_degrees()),
    );
    push_attitude(&mut lp, limits, alpha, eta);
    push_flaperon_limits(&mut lp, model, &limits.movable, [&flap, &aileron], &u);
    let constant = model.constant(1.0);
    for (k, station) in envelope.iter().enumerate() {
        for component in Component::ALL {
            let r = model.station_row(k, component);
            let [lo, hi] = component_bounds(station, component);
            for (parity, wing) in [(1.0, "starboard"), (-1.0, "port")] {
                let mut terms = symmetric_terms(model, r, alpha, eta, &flap, 1.0);
                terms.extend(antisymmetric_terms(model, r, p, &aileron, parity));
                lp.push_range(
                    terms,
                    [lo - constant[r], hi - constant[r]],
                    Family::Loads,
                    &format!(
                        "{} - clean part at eta {:.3} {wing}",
                        component.name(),
                        station.eta
                    ),
                );
            }
        }
    }
    for (j, strip) in model.strips.iter().enumerate() {
        let r = model.strip_row(j);
        for (t, parity, wing) in [
            (t_right.start + j, 1.0, "starboard"),
            (t_left.start + j, -1.0, "port"),
        ] {
            let mut terms = symmetric_terms(model, r, alpha, eta, &flap, 1.0);
            terms.extend(antisymmetric_terms(model, r, p, &aileron, parity));
            let label = format!("|M_strip| at y {:.3} m {wing}", strip.y);
            push_epigraph(&mut lp, terms, constant[r], (t, HINGE_UNIT_NM), &label);
        }
    }
    let index = HqIndex {
        alpha,
        eta,
        p,
        flap,
        aileron,
        t_right,
        t_left,
        u,
    };
    (lp, index)
}

/// The tie-break weights tried, largest first ([`hq_tiebreak_objective`]).
pub const TIEBREAK_WEIGHTS: [f64; 4] = [1e-2, 1e-3, 1e-4, 1e-5];

/// The tie-break stage among HQ optima: `M_beta,roll` (in [`HINGE_UNIT_NM`]) plus `weight`
/// times the deflection `sum f + sum |a|`. The least hinge moment is often reached by many
/// nets (the problem is degenerate), and an interior-point solver returns one from the middle
/// of that face; this stage makes the choice definite. For an LP a small enough weight gives
/// exactly the least-deflection net among the least-hinge ones; the caller tries
/// [`TIEBREAK_WEIGHTS`] in turn and keeps the first whose hinge moment stays within
/// [`lexicographic_cap`] of the first stage's. (A cap row `sum t <= least` with the deflection
/// alone as objective poses the same choice, but its dual, the deflection one more N m would
/// save, is large enough here to turn the solver's 1e-8 feasibility into 1e-5 of the
/// objective: measured against an independent simplex.) Least deflection moves each control
/// point's Eq. 16 interval towards the MLA's zero (the HQ deflection it leaves is smaller in
/// magnitude); it does not make the interval wider, whose width is fixed by the limits and
/// `|a|`.
pub fn hq_tiebreak_objective(lp: &Lp, index: &HqIndex, weight: f64) -> Vec<f64> {
    let mut objective = lp.objective.clone();
    for j in index.flap.vars.clone().chain(index.u.clone()) {
        objective[j] = weight;
    }
    objective
}

/// The MLA budgets of Eq. 16 from an HQ solution's nets, within C_defl: the MLA net `m` keeps
/// `m + f +- a` inside the flaperon limits `[lo, hi]` (Eq. 16) and is itself a flaperon
/// deflection inside them (Table 4). Where the HQ flap part exceeds its aileron part (high
/// lift), Eq. 16 alone would let `m` reach `lo - (f - |a|)`, below `lo`.
pub fn budgets(limits: &MovableLimits, flap: &[f64], aileron: &[f64]) -> Vec<[f64; 2]> {
    let [lo, hi] = limits.flaperon;
    flap.iter()
        .zip(aileron)
        .map(|(f, a)| {
            let (low, high) = (f - a.abs(), f + a.abs());
            [(lo - low).clamp(lo, 0.0), (hi - high).clamp(0.0, hi)]
        })
        .collect()
}

/// Everything the MLA program needs besides the model.
#[derive(Debug, Clone, PartialEq)]
pub struct MlaData<'a> {
    pub limits: Limits,
    pub load_factor: f64,
    pub budgets: &'a [[f64; 2]],
    pub envelope: &'a [EnvelopeStation],
    /// |RBM| of the clean aircraft in the same pull-up [N m].
    pub rbm_clean_nm: f64,
    pub hinge_roll_nm: f64,
    pub hinge_max_nm: f64,
    pub chordwise: Chordwise,
}

/// The objective vector of the MLA program for `weights`.
pub fn mla_objective(lp: &Lp, index: &MlaIndex, data: &MlaData, weights: Weights) -> Vec<f64> {
    let mut objective = vec![0.0; lp.variables.len()];
    for j in index.t.clone() {
        objective[j] = weights.hinge * MLA_WINGS * HINGE_UNIT_NM / data.hinge_max_nm;
    }
    objective[index.rbm] = weights.rbm;
    objective
}

/// The MLA program; `epsilon` adds the row `|RBM| / |RBM_clean| <= epsilon` (its bound can
/// be changed in place later).
pub fn mla(
    model: &AffineModel,
    data: &MlaData,
    weights: Weights,
    epsilon: Option<f64>,
) -> (Lp, MlaIndex) {
    let mut lp = Lp::default();
    let alpha = lp.variable("alpha", 0.0);
    let eta = lp.variable("eta", 0.0);
    let net = NetVariables::new(&mut lp, "net", model, data.chordwise);
    let t = range(&mut lp, "t", model.strips.len(), 0.0);
    let rbm = lp.variable("rbm_ratio", 0.0);
    let n_z = data.load_factor;
    push_trim(&mut lp, model, n_z, alpha, eta, &net);
    push_attitude(&mut lp, &data.limits, alpha, eta);
    for (j, first) in net.variables() {
        // A variable standing for several control points takes the tightest of their budgets.
        let [mut lo, mut hi] = [f64::NEG_INFINITY, f64::INFINITY];
        for (c, bounds) in data.budgets.iter().enumerate() {
            if net.of_point[c] == j {
                lo = lo.max(bounds[0]);
                hi = hi.min(bounds[1]);
            }
        }
        let cp = control_point(model, first);
        lp.push_range(
            vec![(j, 1.0)],
            [lo, hi],
            Family::Deflection,
            &format!("budget{cp}"),
        );
    }
    let constant = model.constant(n_z);
    for (k, station) in data.envelope.iter().enumerate() {
        for component in Component::ALL {
            let r = model.station_row(k, component);
            let [lo, hi] = component_bounds(station, component);
            lp.push_range(
                symmetric_terms(model, r, alpha, eta, &net, 1.0),
                [lo - constant[r], hi - constant[r]],
                Family::Loads,
                &format!(
                    "{} - clean part at eta {:.3}",
                    component.name(),
                    station.eta
                ),
            );
        }
    }
    for (j, strip) in model.strips.iter().enumerate() {
        let r = model.strip_row(j);
        let terms = symmetric_terms(model, r, alpha, eta, &net, 1.0);
        let label = format!("|M_strip| at y {:.3} m", strip.y);
        push_epigraph(
            &mut lp,
            terms,
            constant[r],
            (t.start + j, HINGE_UNIT_NM),
            &label,
        );
    }
    let r = model.rbm_row();
    let terms = symmetric_terms(model, r, alpha, eta, &net, 1.0 / data.rbm_clean_nm);
    let offset = constant[r] / data.rbm_clean_nm;
    push_epigraph(&mut lp, terms, offset, (rbm, 1.0), "|RBM| / |RBM_clean|");
    let epsilon_row = epsilon.map(|e| {
        lp.push(
            Sense::AtMost,
            vec![(rbm, 1.0)],
            e,
            Family::Epsilon,
            "|RBM| / |RBM_clean| <= epsilon",
        )
    });
    let index = MlaIndex {
        alpha,
        eta,
        net,
        t,
        rbm,
        epsilon_row,
    };
    lp.objective = mla_objective(&lp, &index, data, weights);
    (lp, index)
}

/// `[min, max]` of a component at an envelope station.
fn component_bounds(station: &EnvelopeStation, component: Component) -> [f64; 2] {
    let bounds = match component {
        Component::Fz => &station.fz,
        Component::Mx => &station.mx,
        Component::My => &station.my,
    };
    [bounds[0].value, bounds[1].value]
}

/// The trimmed alpha and eta of a symmetric state at `n_z` with the net `net`: the 2 x 2 solve.
pub fn trim_symmetric(model: &AffineModel, n_z: f64, net: &[f64]) -> Option<(f64, f64)> {
    let s = &model.symmetric;
    let mut rest = model.constant(n_z);
    for (c, w) in net.iter().enumerate() {
        for r in [FZ, PITCH] {
            rest[r] += s[(r, 2 + c)] * w;
        }
    }
    let b = [n_z * model.weight_n - rest[FZ], -rest[PITCH]];
    let a = [[s[(FZ, 0)], s[(FZ, 1)]], [s[(PITCH, 0)], s[(PITCH, 1)]]];
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    Some((
        (b[0] * a[1][1] - a[0][1] * b[1]) / det,
        (a[0][0] * b[1] - a[1][0] * b[0]) / det,
    ))
}

/// `sum_j max over the budget box of |M_j(m)|` with alpha and eta trimmed (module docs).
pub fn hinge_reach_nm(model: &AffineModel, n_z: f64, budgets: &[[f64; 2]]) -> Option<f64> {
    let n = model.n_ctrl();
    let (alpha0, eta0) = trim_symmetric(model, n_z, &vec![0.0; n])?;
    // Trimmed sensitivities of alpha and eta to each control point.
    let mut unit = vec![0.0; n];
    let mut sensitivities = Vec::with_capacity(n);
    for c in 0..n {
        unit[c] = 1.0;
        let (a, e) = trim_symmetric(model, n_z, &unit)?;
        sensitivities.push((a - alpha0, e - eta0));
        unit[c] = 0.0;
    }
    let constant = model.constant(n_z);
    let s = &model.symmetric;
    let mut total = 0.0;
    for j in 0..model.strips.len() {
        let r = model.strip_row(j);
        let c0 = constant[r] + s[(r, 0)] * alpha0 + s[(r, 1)] * eta0;
        let (mut high, mut low) = (c0, c0);
        for (c, ((da, de), [lo, hi])) in sensitivities.iter().zip(budgets).enumerate() {
            let g = s[(r, 2 + c)] + s[(r, 0)] * da + s[(r, 1)] * de;
            high += (g * lo).max(g * hi);
            low += (g * lo).min(g * hi);
        }
        total += high.abs().max(low.abs());
    }
    Some(MLA_WINGS * total)
}

#[cfg(test)]
mod tests {
    use super::budgets;
    use crate::model::MovableLimits;

    /// Table 4's limits.
    const TABLE_4: MovableLimits = MovableLimits {
        flap: [0.0, 0.55],
        aileron: [-0.4, 0.4],
        flaperon: [-0.4, 0.55],
    };

    #[test]
    fn a_high_lift_hq_net_leaves_an_mla_budget_inside_c_defl() {
        // f = 0.45 > |a| = 0: Eq. 16 alone gives [-0.4 - 0.45, 0.55 - 0.45] = [-0.85, 0.1].
        // f = 0.3, a = -0.1: Eq. 16 gives [-0.4 - 0.2, 0.55 - 0.4] = [-0.6, 0.15].
        // f = 0, a = 0.3: [-0.4 + 0.3, 0.55 - 0.3] = [-0.1, 0.25], inside C_defl already.
        let got = budgets(&TABLE_4, &[0.45, 0.3, 0.0], &[0.0, -0.1, 0.3]);
        let expected = [[-0.4, 0.1], [-0.4, 0.15], [-0.1, 0.25]];
        for (g, e) in got.iter().zip(expected) {
            assert!(
                (g[0] - e[0]).abs() < 1e-15 && (g[1] - e[1]).abs() < 1e-15,
                "{g:?} vs {e:?}"
            );
        }
    }

    #[test]
    fn every_budget_keeps_both_wings_and_the_mla_net_inside_the_flaperon_limits() {
        let [lo, hi] = TABLE_4.flaperon;
        for f in [0.0, 0.1, 0.3, 0.45, 0.55] {
            for a in [-0.4, -0.2, 0.0, 0.15, 0.4] {
                if f + a > hi || f - a > hi || f + a < lo || f - a < lo {
                    continue;
                }
                let [[m_lo, m_hi]] = budgets(&TABLE_4, &[f], &[a])[..] else {
                    unreachable!()
                };
                assert!(m_lo <= 0.0 && 0.0 <= m_hi, "f {f} a {a}: [{m_lo}, {m_hi}]");
                for m in [m_lo, m_hi] {
                    for w in [m + f + a, m + f - a, m] {
                        assert!(w >= lo - 1e-15 && w <= hi + 1e-15, "f {f} a {a} m {m}: {w}");
                    }
                }
            }
        }
    }
}
