//! One model's flutter analysis (issue 35 §1): its generalised coordinates, the DLM's tables on
//! them at one Mach number, and the p-k sweep over speeds with its crossings.
//!
//! **Coordinates.** The clamped wing's normal modes ([`Freedom::Clamped`]), the free
//! aircraft's symmetric ones with its rigid plunge and pitch ([`Freedom::Flexible`]) or its
//! antisymmetric ones with its rigid roll ([`Freedom::Antisymmetric`], on the DLM's
//! antisymmetric images), up to a frequency, each with the structure's damping `g` ([`crate::gust::modal`]). The generalised
//! forces are the coordinates' own rows of the gust response's tables: the same DLM, the same
//! interpolation in `k` ([`DlmForces`]).
//!
//! **Reduced frequencies.** A flutter sweep reaches further in `k = omega b / U` than a gust
//! does: at its lowest speed the highest mode sits at `omega_max b / U_min`, well beyond the gust
//! table's k = 2 on an aircraft with modes to 40 Hz. [`reduced_frequencies_to`] extends the gust
//! table geometrically, 25 % a step, where the forces are smooth (the apparent mass's `k^2` and
//! the circulation's slow phase), and [`FlutterModel::analyse`] refuses a sweep with a root past
//! the table's end rather than read the clamped last value. `tests/flutter.rs` checks that
//! halving every interval of the table moves the Goland wing's flutter point by under 1e-3.
//!
//! **Density and Mach.** A sweep is matched in Mach only, as Nastran's PK ([`sweep_at`]): the
//! tables are one Mach number's, and the density is one value for every speed (the flight
//! point's, or the ISA's at an altitude). A matched point ([`matched_sweep_at`]) flies every
//! speed at one ISA altitude: its density is the altitude's and its Mach number `U / a`, so the
//! tables are built at Mach numbers [`MATCHED_MACH_STEP`] apart over the sweep's range, on one
//! set of coordinates and one `k` grid, and interpolated in Mach by the Lagrange cubic
//! ([`MatchedDlmForces`]). The DLM is a subsonic method, so a matched sweep stops at
//! [`MAX_MATCHED_MACH`]. `tests/flutter.rs` checks that a matched point's flutter speed is a
//! fixed point of the Mach-only sweep (the Mach-only sweep at the matched flutter point's own
//! Mach number flutters there) and that halving the Mach step moves it by under 1e-3.

use super::control::{ControlLoop, DlmMovables};
use super::{
    Crossing, DlmForces, FlutterError, GeneralisedAero, MatchedDlmForces, PkProblem, PkSettings,
    Structure, Sweep,
};
use crate::aero::{AeroError, Symmetry};
use crate::aeroelastic::FlexibleAircraft;
use crate::gust::gaf::{AeroTables, DEFAULT_REDUCED_FREQUENCIES};
use crate::gust::modal::{Freedom, ModalError, ModalModel};
use crate::gust::response::ControlColumns;
use crate::model::Mass;

/// A model's coordinates and their DLM tables at one Mach number (module docs).
pub struct FlutterModel {
    pub modal: ModalModel,
    pub tables: AeroTables,
    /// `c_ref / 2` [m].
    pub semi_chord_m: f64,
    pub mach: f64,
}

/// One sweep's roots and crossings.
#[derive(Debug, Clone, PartialEq)]
pub struct FlutterAnalysis {
    pub sweep: Sweep,
    pub flutter: Option<Crossing>,
    pub divergence: Option<Crossing>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FlutterModelError {
    #[error(transparent)]
    Modal(#[from] ModalError),
    #[error(transparent)]
    Aero(#[from] AeroError),
    #[error("the structure has no mode at or below {max_frequency_hz} Hz")]
    NoModes { max_frequency_hz: f64 },
    #[error(transparent)]
    Pk(#[from] FlutterError),
    #[error(
        "the sweep needs the tables to k = {needed:.4e} (its highest mode at its lowest speed), more than the {MAX_REDUCED_FREQUENCY} they can reach"
    )]
    TooHighReducedFrequency { needed: f64 },
    #[error(
        "a matched sweep reaches Mach {mach:.4}, past the DLM's subsonic limit of {MAX_MATCHED_MACH}"
    )]
    Supersonic { mach: f64 },
    #[error(
        "mode {mode}'s root at {speed_m_s:.4} m/s has k = {k:.4}, past the table's end at k = {k_max:.4}"
    )]
    BeyondTable {
        mode: usize,
        speed_m_s: f64,
        k: f64,
        k_max: f64,
    },
}

/// The spacing of a matched point's tables in Mach (module docs): on the Goland wing at sea
/// level, halving it moves the flutter speed by under 1e-3 (`tests/flutter.rs`).
pub const MATCHED_MACH_STEP: f64 = 0.05;

/// The highest Mach number a matched sweep reaches: the DLM is subsonic.
pub const MAX_MATCHED_MACH: f64 = 0.95;

/// A matched point's tables beyond its model's own, `(Mach, tables)`.
pub type MachTables = Vec<(f64, AeroTables)>;

/// The Mach numbers of a matched point's tables from `first` to `last`, evenly spaced at most
/// `step` apart (two at least).
pub fn matched_machs(first: f64, last: f64, step: f64) -> Vec<f64> {
    let intervals = (((last - first) / step).ceil() as usize).max(1);
    (0..=intervals)
        .map(|i| first + (last - first) * i as f64 / intervals as f64)
        .collect()
}

/// A matched point's model and sweep: [`FlutterModel::for_sweep`] at the first speed's Mach
/// number, its tables at [`matched_machs`] over the sweep's Mach numbers at the ISA altitude
/// `altitude_m` (spaced at most `mach_step`), and [`FlutterModel::analyse_matched`]. Refused
/// where a speed's Mach number passes [`MAX_MATCHED_MACH`].
#[allow(clippy::too_many_arguments)]
pub fn matched_sweep_at(
    flexible: &FlexibleAircraft,
    mass: Option<&Mass>,
    c_ref: f64,
    altitude_m: f64,
    freedom: Freedom,
    max_frequency_hz: f64,
    speeds_m_s: &[f64],
    mach_step: f64,
) -> Result<(FlutterModel, MachTables, FlutterAnalysis), FlutterModelError> {
    let sound = speed_of_sound_m_s(altitude_m);
    let (first, last) = (
        speeds_m_s.first().copied().unwrap_or(f64::NAN) / sound,
        speeds_m_s.last().copied().unwrap_or(f64::NAN) / sound,
    );
    if last.is_nan() || last > MAX_MATCHED_MACH {
        return Err(FlutterModelError::Supersonic { mach: last });
    }
    let machs = matched_machs(first, last, mach_step);
    let model = FlutterModel::for_sweep(
        flexible,
        mass,
        c_ref,
        machs[0],
        freedom,
        max_frequency_hz,
        speeds_m_s,
    )?;
    let mut tables = Vec::with_capacity(machs.len() - 1);
    for &mach in &machs[1..] {
        tables.push((mach, model.tables_at(flexible, c_ref, mach)?));
    }
    let analysis = model.analyse_matched(speeds_m_s, altitude_m, &tables, PkSettings::default())?;
    Ok((model, tables, analysis))
}

/// The ISA's speed of sound at `altitude_m` [m/s].
pub fn speed_of_sound_m_s(altitude_m: f64) -> f64 {
    crate::model::FlightPoint {
        mach: 1.0,
        altitude_m,
        q_pa: 1.0,
        design_speed: Default::default(),
    }
    .speed_of_sound_m_s()
}

/// The highest reduced frequency a flutter table is built to: at 25 % steps from k = 2, 15
/// more tables (a sweep that needs more starts at too low a speed for its modes).
pub const MAX_REDUCED_FREQUENCY: f64 = 50.0;

/// The gust table's reduced frequencies, extended by steps of 25 % until one reaches `k_max`
/// (module docs).
pub fn reduced_frequencies_to(k_max: f64) -> Vec<f64> {
    let mut grid = DEFAULT_REDUCED_FREQUENCIES.to_vec();
    while let Some(&last) = grid.last()
        && last < k_max
    {
        grid.push(1.25 * last);
    }
    grid
}

/// The default sweep of a condition flown at `speed_m_s`: 40 speeds from a quarter to twice it.
pub fn default_speeds(speed_m_s: f64) -> Vec<f64> {
    default_speeds_below(speed_m_s, f64::INFINITY)
}

/// [`default_speeds`] ending at `top_m_s` where that is below twice the speed (a matched
/// point's subsonic limit).
pub fn default_speeds_below(speed_m_s: f64, top_m_s: f64) -> Vec<f64> {
    let (first, last) = (0.25 * speed_m_s, (2.0 * speed_m_s).min(top_m_s));
    (0..40)
        .map(|i| first + (last - first) * f64::from(i) / 39.0)
        .collect()
}

/// [`FlutterModel::for_sweep`] and its open-loop sweep at `density_kg_m3`: what
/// `downwash flutter` and `downwash check` run.
#[allow(clippy::too_many_arguments)]
pub fn sweep_at(
    flexible: &FlexibleAircraft,
    mass: Option<&Mass>,
    c_ref: f64,
    mach: f64,
    density_kg_m3: f64,
    freedom: Freedom,
    max_frequency_hz: f64,
    speeds_m_s: &[f64],
) -> Result<(FlutterModel, FlutterAnalysis), FlutterModelError> {
    let model = FlutterModel::for_sweep(
        flexible,
        mass,
        c_ref,
        mach,
        freedom,
        max_frequency_hz,
        speeds_m_s,
    )?;
    let analysis = model.analyse(speeds_m_s, density_kg_m3, PkSettings::default())?;
    Ok((model, analysis))
}

/// The DLM tables of `modal`'s coordinates at `mach` on `reduced_frequencies`, with the
/// images of their symmetry (antisymmetric for [`Freedom::Antisymmetric`]).
fn tables_of(
    modal: &ModalModel,
    flexible: &FlexibleAircraft,
    c_ref: f64,
    mach: f64,
    reduced_frequencies: &[f64],
) -> Result<AeroTables, FlutterModelError> {
    let symmetry = if modal.freedom == Freedom::Antisymmetric {
        Symmetry::Antisymmetric
    } else {
        Symmetry::Symmetric
    };
    Ok(AeroTables::compute_with(
        &flexible.lattice,
        mach,
        c_ref,
        reduced_frequencies,
        &modal.force,
        modal,
        symmetry,
    )?)
}

impl FlutterModel {
    /// The coordinates of `freedom` ([`Freedom::Clamped`], [`Freedom::Flexible`] or
    /// [`Freedom::Antisymmetric`], whose tables take the antisymmetric images: module docs), elastic modes up to `max_frequency_hz`, of the half model `flexible` (reference
    /// chord `c_ref`), and their tables at `mach` on `reduced_frequencies`. The clamped wing
    /// needs no `mass`.
    pub fn new(
        flexible: &FlexibleAircraft,
        mass: Option<&Mass>,
        c_ref: f64,
        mach: f64,
        freedom: Freedom,
        max_frequency_hz: f64,
        reduced_frequencies: &[f64],
    ) -> Result<Self, FlutterModelError> {
        // The clamped wing's coordinates read nothing of the aircraft's mass.
        let unused = Mass {
            total: 0.0,
            cg: [0.0; 3],
            pitch_inertia: None,
            roll_inertia: None,
        };
        let mass = match (freedom, mass) {
            (Freedom::Clamped, _) => &unused,
            (_, Some(mass)) => mass,
            (Freedom::Antisymmetric, None) => return Err(ModalError::NoRollInertia.into()),
            (_, None) => return Err(ModalError::NoPitchInertia.into()),
        };
        let modal = ModalModel::new(flexible, mass, freedom, max_frequency_hz)?;
        if modal.is_empty() {
            return Err(FlutterModelError::NoModes { max_frequency_hz });
        }
        let tables = tables_of(&modal, flexible, c_ref, mach, reduced_frequencies)?;
        Ok(Self {
            modal,
            tables,
            semi_chord_m: 0.5 * c_ref,
            mach,
        })
    }

    /// [`Self::new`] on the grid that `speeds_m_s` needs ([`Self::needed_reduced_frequency`]),
    /// refused past [`MAX_REDUCED_FREQUENCY`].
    pub fn for_sweep(
        flexible: &FlexibleAircraft,
        mass: Option<&Mass>,
        c_ref: f64,
        mach: f64,
        freedom: Freedom,
        max_frequency_hz: f64,
        speeds_m_s: &[f64],
    ) -> Result<Self, FlutterModelError> {
        let lowest = speeds_m_s.first().copied().unwrap_or(f64::NAN);
        let needed = Self::needed_reduced_frequency(max_frequency_hz, 0.5 * c_ref, lowest);
        if needed.is_nan() || needed > MAX_REDUCED_FREQUENCY {
            return Err(FlutterModelError::TooHighReducedFrequency { needed });
        }
        Self::new(
            flexible,
            mass,
            c_ref,
            mach,
            freedom,
            max_frequency_hz,
            &reduced_frequencies_to(needed),
        )
    }

    /// The coordinates' mass, damping and stiffness.
    pub fn structure(&self) -> Structure {
        Structure {
            mass: self.modal.mass.clone(),
            damping: self.modal.damping.clone(),
            stiffness: self.modal.stiffness.clone(),
        }
    }

    /// The coordinates' generalised aerodynamic forces.
    pub fn forces(&self) -> DlmForces<'_> {
        DlmForces {
            tables: &self.tables,
            coordinates: self.modal.len(),
            semi_chord_m: self.semi_chord_m,
        }
    }

    /// The reduced frequency a sweep from `lowest_speed_m_s` needs its table to reach: the
    /// highest mode's in vacuo, with a quarter to spare for the aerodynamic stiffening.
    pub fn needed_reduced_frequency(
        max_frequency_hz: f64,
        semi_chord_m: f64,
        lowest_speed_m_s: f64,
    ) -> f64 {
        1.25 * std::f64::consts::TAU * max_frequency_hz * semi_chord_m / lowest_speed_m_s
    }

    /// The p-k sweep at `speeds_m_s` and density `density_kg_m3`, and its flutter and
    /// divergence crossings; an error where a root leaves the table (module docs).
    pub fn analyse(
        &self,
        speeds_m_s: &[f64],
        density_kg_m3: f64,
        settings: PkSettings,
    ) -> Result<FlutterAnalysis, FlutterModelError> {
        self.analyse_with(speeds_m_s, density_kg_m3, settings, None)
    }

    /// The forces of downwash inputs `controls` (columns on the lattice's panels) on the
    /// coordinates, for a [`ControlLoop`].
    pub fn movables(&self, controls: &ControlColumns) -> DlmMovables<'_> {
        DlmMovables::new(&self.tables, self.modal.len(), controls, self.semi_chord_m)
    }

    /// [`Self::analyse`] with `control`'s loop closed around the coordinates (`None`: the
    /// open loop). Its tracks follow the structure's.
    pub fn analyse_with(
        &self,
        speeds_m_s: &[f64],
        density_kg_m3: f64,
        settings: PkSettings,
        control: Option<&ControlLoop>,
    ) -> Result<FlutterAnalysis, FlutterModelError> {
        let forces = self.forces();
        let density = move |_: f64| density_kg_m3;
        self.analyse_problem(speeds_m_s, &forces, &density, settings, control)
    }

    /// The tables of these coordinates on the same `k` grid at another Mach number `mach`
    /// (for a matched point).
    pub fn tables_at(
        &self,
        flexible: &FlexibleAircraft,
        c_ref: f64,
        mach: f64,
    ) -> Result<AeroTables, FlutterModelError> {
        tables_of(
            &self.modal,
            flexible,
            c_ref,
            mach,
            &self.tables.reduced_frequencies,
        )
    }

    /// The matched point's sweep at `speeds_m_s` at the ISA altitude `altitude_m`: its density
    /// at every speed, and the Mach number `U / a` between this model's tables (at
    /// [`Self::mach`]) and `more` (module docs).
    pub fn analyse_matched(
        &self,
        speeds_m_s: &[f64],
        altitude_m: f64,
        more: &[(f64, AeroTables)],
        settings: PkSettings,
    ) -> Result<FlutterAnalysis, FlutterModelError> {
        let mut tables: Vec<(f64, &AeroTables)> = std::iter::once((self.mach, &self.tables))
            .chain(more.iter().map(|(m, t)| (*m, t)))
            .collect();
        tables.sort_by(|a, b| a.0.total_cmp(&b.0));
        let forces = MatchedDlmForces {
            tables,
            coordinates: self.modal.len(),
            semi_chord_m: self.semi_chord_m,
            speed_of_sound_m_s: speed_of_sound_m_s(altitude_m),
        };
        let density = crate::gust::cs25::isa_density(altitude_m);
        let density = move |_: f64| density;
        self.analyse_problem(speeds_m_s, &forces, &density, settings, None)
    }

    fn analyse_problem(
        &self,
        speeds_m_s: &[f64],
        forces: &dyn GeneralisedAero,
        density: &(dyn Fn(f64) -> f64 + Sync),
        settings: PkSettings,
        control: Option<&ControlLoop>,
    ) -> Result<FlutterAnalysis, FlutterModelError> {
        let structure = self.structure();
        let problem = PkProblem {
            structure: &structure,
            aero: forces,
            density_kg_m3: density,
            settings,
            feedback: None,
            control,
        };
        let sweep = problem.sweep(speeds_m_s)?;
        let k_max = self.tables.max_reduced_frequency();
        for (mode, track) in sweep.tracks.iter().enumerate() {
            for (root, &speed_m_s) in track.roots.iter().zip(&sweep.speeds_m_s) {
                if root.k > k_max {
                    return Err(FlutterModelError::BeyondTable {
                        mode: mode + 1,
                        speed_m_s,
                        k: root.k,
                        k_max,
                    });
                }
            }
        }
        Ok(FlutterAnalysis {
            flutter: problem.flutter(&sweep)?,
            divergence: problem.divergence(&sweep)?,
            sweep,
        })
    }
}
