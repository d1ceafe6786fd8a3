//! The optimisation spec (`sweeps/paper.toml`): which aircraft, flight points, region and
//! surface, the limits of Table 4 beyond the model's `[movable_limits]`, the MLA weightings
//! and the Pareto front to map. Unknown keys are errors; every error names the file, the key
//! and the value.

use crate::model::InputError;
use crate::model::parse::from_toml;
use crate::movables::Region;
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OptimiseSpec {
    /// The aircraft model, relative to the spec file.
    pub aircraft: PathBuf,
    /// `"all"` or a list of 1-based flight points.
    #[serde(default)]
    pub flight_points: FlightPoints,
    /// Only `"flaperon"`: HQ rolls with its aileron part, MLA deflects it alike on both wings.
    #[serde(default = "flaperon")]
    pub surface: String,
    /// The lifting surface that carries the region (default: the structure's).
    #[serde(default)]
    pub lifting_surface: Option<String>,
    pub region: Region,
    /// `"free"` (the paper's chordwise control points, a morphing movable that can reflex) or
    /// `"rigid"` (equal chordwise control points: a plain flap's constant chordwise downwash).
    #[serde(default = "free")]
    pub chordwise: String,
    #[serde(default)]
    pub hq: HqSpec,
    #[serde(default)]
    pub limits: LimitsSpec,
    #[serde(default)]
    pub mla: MlaSpec,
    #[serde(default)]
    pub pareto: Option<ParetoSpec>,
    /// One scale [N m] for the hinge-moment term of Eq. 13 in place of the region's own
    /// `M_beta,max` (paper §4.2), so that an `optimise` and a `sweep` spec pose the same problem.
    #[serde(default)]
    pub hinge_scale_nm: Option<f64>,
    /// What the hinge moments of Eq. 12 count: `"control"`, the force due to the movable's own
    /// downwash (Eq. 6), or `"total"`, the panels' whole trimmed force
    /// ([`crate::movables::hinge::HingeLoad`]).
    #[serde(default)]
    pub hinge_load: crate::movables::hinge::HingeLoad,
    /// The limit-load envelope of `C_loads`: `"manoeuvre"` (the paper's Table 5 at every
    /// flight point) or `"manoeuvre+gust"` (with the CS-25 discrete gusts of
    /// [`crate::gust::envelope`], several minutes more on the reference aircraft).
    #[serde(default)]
    pub envelope: LoadsEnvelope,
    /// Gust load alleviation ([`super::gla`]): with this table the study solves, at every
    /// flight point, the least peak root bending moment in each CS-25 gust within the budgets
    /// that HQ leaves, and tunes a load-factor feedback law against it.
    #[serde(default)]
    pub gla: Option<GlaSpec>,
}

/// The `[gla]` table.
#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GlaSpec {
    /// Gust gradients H [m], 9 to 107 (default: ten from 9 to 107).
    #[serde(default = "default_gradients")]
    pub gradients_m: Vec<f64>,
    /// `"up"`, `"down"` or `"both"`.
    #[serde(default = "both")]
    pub sign: String,
    /// The actuator's rate as downwash per second (60 deg/s of a plain flap).
    #[serde(default = "default_rate")]
    pub downwash_rate_per_s: f64,
    /// The schedules' knot spacing [s]: N knots per gust is its passage plus `settle_s` over it.
    #[serde(default = "default_spacing")]
    pub knot_spacing_s: f64,
    /// Knots over the gust's length `2 H / V` while it is on the aircraft (the spacing then
    /// no coarser than `knot_spacing_s`, which holds after the gust).
    #[serde(default = "default_knots_per_gust")]
    pub knots_per_gust: f64,
    /// How long the schedule may act after the gust has left the aircraft [s].
    #[serde(default = "default_settle")]
    pub settle_s: f64,
    /// `[w_hinge, w_rbm]` of the GLA objective (Eqs. 13-14 with the gust's peak RBM).
    #[serde(default = "default_gla_weights")]
    pub weights: [f64; 2],
    /// `"each"`: one program per gust; `"worst"`: one program per flight point whose
    /// objective is the envelope's over all the gusts, one schedule per gust
    /// ([`super::gla::solve_worst`]).
    #[serde(default = "each")]
    pub mode: String,
    /// Monitoring stations of C_loads (fractions of the semi-span, the nearest station taken;
    /// default every station of the limit-load envelope).
    #[serde(default)]
    pub load_stations: Option<Vec<f64>>,
    /// Rounds of lazily added rows before a program is reported `not converged` with the rows
    /// it still breaks.
    #[serde(default = "default_max_rounds")]
    pub max_rounds: usize,
    /// The causal controller's sensors (`"nz_cg"`, `"nz_wing:ETA"`, `"vane:X"`,
    /// [`crate::gust::sensors`]); none: no causal bound.
    #[serde(default)]
    pub sensors: Vec<String>,
    /// The causal controller's FIR taps and their spacing [s] ([`super::gla_causal`]).
    #[serde(default = "default_taps")]
    pub n_taps: usize,
    #[serde(default = "default_tap_spacing")]
    pub tap_spacing_s: f64,
    /// A first-order actuator lag's bandwidth [Hz] on the causal controller's command; none:
    /// an ideal actuator.
    #[serde(default)]
    pub actuator_bandwidth_hz: Option<f64>,
}

impl GlaSpec {
    /// Whether the gusts share one program (`mode = "worst"`).
    pub fn worst(&self) -> bool {
        self.mode == "worst"
    }

    /// The gust signs asked for: +1 up, -1 down.
    pub fn signs(&self) -> Vec<f64> {
        match self.sign.as_str() {
            "up" => vec![1.0],
            "down" => vec![-1.0],
            _ => vec![1.0, -1.0],
        }
    }
}

fn default_gradients() -> Vec<f64> {
    crate::gust::envelope::DEFAULT_GRADIENTS_M.to_vec()
}

fn both() -> String {
    "both".to_string()
}

fn each() -> String {
    "each".to_string()
}

fn default_rate() -> f64 {
    super::gla::DEFAULT_DOWNWASH_RATE_PER_S
}

fn default_spacing() -> f64 {
    super::gla::DEFAULT_KNOT_SPACING_S
}

fn default_knots_per_gust() -> f64 {
    super::gla::DEFAULT_KNOTS_PER_GUST
}

fn default_settle() -> f64 {
    super::gla::DEFAULT_SETTLE_S
}

fn default_max_rounds() -> usize {
    super::gla::DEFAULT_MAX_ROUNDS
}

fn default_taps() -> usize {
    super::gla_causal::DEFAULT_TAPS
}

fn default_tap_spacing() -> f64 {
    super::gla_causal::DEFAULT_TAP_SPACING_S
}

fn default_gla_weights() -> [f64; 2] {
    [1.0, 1.0]
}

/// Checks a `[gla]` table; errors name `source` and the key.
pub(crate) fn check_gla(source: &str, gla: &GlaSpec) -> Result<(), InputError> {
    use crate::gust::cs25::{GRADIENT_MAX_M, GRADIENT_MIN_M};
    if gla.gradients_m.is_empty() {
        return Err(InputError::new(
            source,
            "gla.gradients_m",
            "[]",
            "lists no gust gradient",
        ));
    }
    for (k, h) in gla.gradients_m.iter().enumerate() {
        if !(h.is_finite() && (GRADIENT_MIN_M..=GRADIENT_MAX_M).contains(h)) {
            return Err(InputError::new(
                source,
                format!("gla.gradients_m[{k}]"),
                h,
                format!("must be from {GRADIENT_MIN_M} to {GRADIENT_MAX_M} m (CS-25.341(a)(3))"),
            ));
        }
    }
    if !["up", "down", "both"].contains(&gla.sign.as_str()) {
        return Err(InputError::new(
            source,
            "gla.sign",
            &gla.sign,
            "expected \"up\", \"down\" or \"both\"",
        ));
    }
    if !["each", "worst"].contains(&gla.mode.as_str()) {
        return Err(InputError::new(
            source,
            "gla.mode",
            &gla.mode,
            "expected \"each\" (one program per gust) or \"worst\" (the envelope of all)",
        ));
    }
    positive(
        source,
        "gla.downwash_rate_per_s",
        gla.downwash_rate_per_s,
        100.0,
    )?;
    positive(source, "gla.knot_spacing_s", gla.knot_spacing_s, 1.0)?;
    positive(source, "gla.knots_per_gust", gla.knots_per_gust, 200.0)?;
    positive(source, "gla.settle_s", gla.settle_s, 10.0)?;
    check_weights(source, "gla.weights", &[gla.weights])?;
    if gla.max_rounds == 0 {
        return Err(InputError::new(
            source,
            "gla.max_rounds",
            gla.max_rounds,
            "must be at least 1 (the first round solves the program's starting rows)",
        ));
    }
    for (k, sensor) in gla.sensors.iter().enumerate() {
        if let Err(why) = sensor.parse::<crate::gust::sensors::Sensor>() {
            return Err(InputError::new(
                source,
                format!("gla.sensors[{k}]"),
                sensor,
                why,
            ));
        }
    }
    if !(1..=400).contains(&gla.n_taps) {
        return Err(InputError::new(
            source,
            "gla.n_taps",
            gla.n_taps,
            "must be from 1 to 400",
        ));
    }
    positive(source, "gla.tap_spacing_s", gla.tap_spacing_s, 1.0)?;
    if let Some(f) = gla.actuator_bandwidth_hz {
        positive(source, "gla.actuator_bandwidth_hz", f, 1000.0)?;
    }
    for (k, eta) in gla.load_stations.iter().flatten().enumerate() {
        if !(eta.is_finite() && (0.0..=1.0).contains(eta)) {
            return Err(InputError::new(
                source,
                format!("gla.load_stations[{k}]"),
                eta,
                "a station is a fraction of the semi-span, 0 to 1",
            ));
        }
    }
    Ok(())
}

/// Which cases the limit-load envelope holds.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, Deserialize, schemars::JsonSchema,
)]
pub enum LoadsEnvelope {
    #[default]
    #[serde(rename = "manoeuvre")]
    Manoeuvre,
    #[serde(rename = "manoeuvre+gust")]
    ManoeuvreAndGust,
}

impl LoadsEnvelope {
    /// This envelope at flight points already set up: the manoeuvres', and the gusts' with
    /// `"manoeuvre+gust"` (the flexible aircraft, [`crate::gust::envelope`]).
    pub fn at(
        self,
        setup: &crate::trim::TrimSetup,
        points: &[crate::trim::FlightPointSetup],
    ) -> Result<Vec<crate::trim::EnvelopeStation>, super::OptimiseError> {
        match self {
            Self::Manoeuvre => crate::trim::limit_loads_at(setup, points)
                .map_err(|e| super::OptimiseError::FlightPoint(0, e)),
            Self::ManoeuvreAndGust => Ok(crate::gust::envelope::limit_loads_with_gusts_at(
                setup,
                points,
                crate::gust::modal::Freedom::Flexible,
                |_, _| {},
            )?),
        }
    }
}

fn free() -> String {
    "free".to_string()
}

fn flaperon() -> String {
    "flaperon".to_string()
}

#[derive(Debug, Clone, PartialEq, Deserialize, Default, schemars::JsonSchema)]
#[serde(untagged)]
pub enum FlightPoints {
    #[default]
    #[serde(skip)]
    All,
    Named(String),
    List(Vec<i64>),
}

#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HqSpec {
    /// C_p [deg/s].
    pub roll_rate_deg_s: f64,
}

impl Default for HqSpec {
    fn default() -> Self {
        Self {
            roll_rate_deg_s: 15.0,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// C_AoA [deg].
    pub alpha_deg: f64,
    /// C_eta [deg].
    pub elevator_deg: f64,
}

impl Default for LimitsSpec {
    fn default() -> Self {
        Self {
            alpha_deg: 10.0,
            elevator_deg: 15.0,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MlaSpec {
    pub load_factor: f64,
    /// `[w_hinge, w_rbm]` pairs, one MLA row each.
    pub weights: Vec<[f64; 2]>,
}

impl Default for MlaSpec {
    fn default() -> Self {
        Self {
            load_factor: 2.5,
            weights: vec![[1.0, 1.0]],
        }
    }
}

#[derive(Debug, Clone, PartialEq, Deserialize, Default, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ParetoSpec {
    /// `"exact"`: every vertex of the front; `"none"`: only the listed points.
    #[serde(default)]
    pub method: Option<String>,
    #[serde(default)]
    pub weights: Vec<[f64; 2]>,
    #[serde(default)]
    pub epsilon: Vec<f64>,
}

impl ParetoSpec {
    pub fn exact(&self) -> bool {
        self.method.as_deref() == Some("exact")
    }
}

/// A spec read and checked, with the aircraft path resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedSpec {
    pub path: PathBuf,
    pub spec: OptimiseSpec,
    pub aircraft_path: PathBuf,
}

impl LoadedSpec {
    pub fn chordwise(&self) -> crate::optimise::problem::Chordwise {
        if self.spec.chordwise == "rigid" {
            crate::optimise::problem::Chordwise::Rigid
        } else {
            crate::optimise::problem::Chordwise::Free
        }
    }

    pub fn source(&self) -> String {
        self.path.display().to_string()
    }

    /// 0-based flight points of a model with `count` of them.
    pub fn flight_points(&self, count: usize) -> Result<Vec<usize>, InputError> {
        self.spec.flight_points.resolve(&self.source(), count)
    }
}

impl FlightPoints {
    /// 0-based flight points of a model with `count` of them; errors name `source`.
    pub fn resolve(&self, source: &str, count: usize) -> Result<Vec<usize>, InputError> {
        let bad =
            |value: String, reason: String| InputError::new(source, "flight_points", value, reason);
        match self {
            FlightPoints::All => Ok((0..count).collect()),
            FlightPoints::Named(name) if name == "all" => Ok((0..count).collect()),
            FlightPoints::Named(name) => Err(bad(
                format!("\"{name}\""),
                "expected \"all\" or a list of flight points counted from 1".to_string(),
            )),
            FlightPoints::List(list) => {
                if list.is_empty() {
                    return Err(bad("[]".to_string(), "lists no flight point".to_string()));
                }
                let mut points = Vec::new();
                for n in list {
                    match usize::try_from(*n) {
                        Ok(k) if (1..=count).contains(&k) && !points.contains(&(k - 1)) => {
                            points.push(k - 1)
                        }
                        Ok(k) if points.contains(&(k.wrapping_sub(1))) => {
                            return Err(bad(n.to_string(), "is listed twice".to_string()));
                        }
                        _ => {
                            return Err(bad(
                                n.to_string(),
                                format!("the model has {count} flight points, counted from 1"),
                            ));
                        }
                    }
                }
                Ok(points)
            }
        }
    }
}

/// `value` in `(0, max]`, or an error naming the key.
pub(crate) fn positive(source: &str, key: &str, value: f64, max: f64) -> Result<(), InputError> {
    if value.is_finite() && value > 0.0 && value <= max {
        Ok(())
    } else {
        Err(InputError::new(
            source,
            key,
            value,
            format!("must lie in (0, {max}]"),
        ))
    }
}

/// The HQ, limits and MLA settings that an optimisation spec and a sweep spec share.
pub(crate) fn check_settings(
    source: &str,
    hq: &HqSpec,
    limits: &LimitsSpec,
    mla: &MlaSpec,
) -> Result<(), InputError> {
    positive(source, "hq.roll_rate_deg_s", hq.roll_rate_deg_s, 360.0)?;
    positive(source, "limits.alpha_deg", limits.alpha_deg, 45.0)?;
    positive(source, "limits.elevator_deg", limits.elevator_deg, 45.0)?;
    positive(source, "mla.load_factor", mla.load_factor, 10.0)?;
    if mla.weights.is_empty() {
        return Err(InputError::new(
            source,
            "mla.weights",
            "[]",
            "needs at least one [w_hinge, w_rbm] pair",
        ));
    }
    check_weights(source, "mla.weights", &mla.weights)
}

/// `hinge_scale_nm`, when given, is a positive number of N m.
pub(crate) fn check_hinge_scale(source: &str, scale: Option<f64>) -> Result<(), InputError> {
    match scale {
        Some(v) => positive(source, "hinge_scale_nm", v, 1e12),
        None => Ok(()),
    }
}

pub(crate) fn check_weights(source: &str, key: &str, pairs: &[[f64; 2]]) -> Result<(), InputError> {
    for (k, [hinge, rbm]) in pairs.iter().enumerate() {
        let value = format!("[{hinge}, {rbm}]");
        let key = format!("{key}[{k}]");
        if !(hinge.is_finite() && rbm.is_finite()) || *hinge < 0.0 || *rbm < 0.0 {
            return Err(InputError::new(
                source,
                key,
                value,
                "weights [w_hinge, w_rbm] must be finite and non-negative",
            ));
        }
        if hinge + rbm <= 0.0 {
            return Err(InputError::new(
                source,
                key,
                value,
                "weights must sum to a positive number",
            ));
        }
        if let Some(first) = pairs[..k].iter().position(|p| p == &[*hinge, *rbm]) {
            return Err(InputError::new(
                source,
                key,
                value,
                format!("repeats weighting [{first}]; each weighting is solved once"),
            ));
        }
    }
    Ok(())
}

/// Reads and checks a spec file.
pub fn load(path: &Path) -> Result<LoadedSpec, InputError> {
    let source = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| InputError::file(path, format!("cannot read the spec: {e}")))?;
    let spec: OptimiseSpec = from_toml(&text, &source)?;
    if spec.surface != "flaperon" {
        return Err(InputError::new(
            &source,
            "surface",
            &spec.surface,
            "the HQ-MLA study needs \"flaperon\": HQ rolls with its aileron part and MLA deflects it alike on both wings",
        ));
    }
    if spec.chordwise != "free" && spec.chordwise != "rigid" {
        return Err(InputError::new(
            &source,
            "chordwise",
            &spec.chordwise,
            "expected \"free\" or \"rigid\"",
        ));
    }
    spec.region
        .validate()
        .map_err(|e| InputError::new(&source, "region", spec.region, e.to_string()))?;
    check_settings(&source, &spec.hq, &spec.limits, &spec.mla)?;
    check_hinge_scale(&source, spec.hinge_scale_nm)?;
    if let Some(gla) = &spec.gla {
        check_gla(&source, gla)?;
    }
    if let Some(pareto) = &spec.pareto {
        if let Some(method) = &pareto.method
            && method != "exact"
            && method != "none"
        {
            return Err(InputError::new(
                &source,
                "pareto.method",
                method,
                "expected \"exact\" or \"none\"",
            ));
        }
        check_weights(&source, "pareto.weights", &pareto.weights)?;
        for (k, e) in pareto.epsilon.iter().enumerate() {
            if !(e.is_finite() && *e > 0.0) {
                return Err(InputError::new(
                    &source,
                    format!("pareto.epsilon[{k}]"),
                    e,
                    "an RBM ratio bound must be a positive number",
                ));
            }
        }
    }
    let folder = path.parent().unwrap_or(Path::new(""));
    Ok(LoadedSpec {
        aircraft_path: folder.join(&spec.aircraft),
        path: path.to_path_buf(),
        spec,
    })
}
