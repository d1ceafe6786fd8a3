//! Gust loads (issue 20; DESIGN.md §4b): the CS-25 discrete gusts ([`cs25`]), the aircraft's
//! generalised coordinates ([`modal`]), the DLM's generalised aerodynamic forces tabulated in
//! reduced frequency ([`gaf`]) and the frequency-domain response with its time histories
//! ([`response`]). [`FlightPointGusts`] ties them together for one flight point: everything a
//! gust of any gradient needs, factored once.
//!
//! The layer sits above `aeroelastic` and below `optimise`; [`cs25`] needs the model alone.

pub mod cases;
pub mod controller;
pub mod cs25;
pub mod envelope;
pub mod gaf;
pub mod modal;
pub mod response;
pub mod schedule_csv;
pub mod sensors;

use crate::aero::AeroError;
use crate::aeroelastic::FlexibleAircraft;
use crate::model::{FlightPoint, Mass};
use modal::{Freedom, ModalError, ModalModel};
use response::{ControlColumns, TransferFunctions};

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ResponseError {
    #[error(transparent)]
    Modal(#[from] ModalError),
    #[error(transparent)]
    Aero(#[from] AeroError),
    #[error("the flight point has no speed (Mach 0): a gust response needs the speed it is met at")]
    ZeroSpeed,
}

/// One flight point's gust response, factored: the coordinates and the transfer functions.
pub struct FlightPointGusts {
    pub modal: ModalModel,
    pub transfer: TransferFunctions,
    pub reduced_frequencies: Vec<f64>,
}

/// What a flight point's gust response needs whatever the controls: the coordinates and the
/// DLM tables (the costly part, [`gaf::AeroTables`]). A sweep factors them once per flight
/// point and then builds the transfer functions of each candidate region's controls from
/// them ([`Self::transfer`]), which takes a small fraction of the tables' time.
pub struct FlightPointTables<'a> {
    flexible: &'a FlexibleAircraft,
    c_ref: f64,
    speed_m_s: f64,
    q_pa: f64,
    pub modal: ModalModel,
    pub tables: gaf::AeroTables,
    /// The panels whose `dcp` the tables hold (for hinge moments) and the row of the first.
    hinge_panels: Vec<usize>,
    first_panel_row: usize,
}

impl<'a> FlightPointTables<'a> {
    /// The coordinates of `freedom` (elastic modes up to [`modal::MAX_MODE_FREQUENCY_HZ`]) of the
    /// half model `flexible` (reference chord `c_ref`) at `point`, and its tables on
    /// `reduced_frequencies`.
    pub fn new(
        flexible: &'a FlexibleAircraft,
        mass: &Mass,
        c_ref: f64,
        point: &FlightPoint,
        freedom: Freedom,
        reduced_frequencies: &[f64],
    ) -> Result<Self, ResponseError> {
        Self::with_hinge_panels(
            flexible,
            mass,
            c_ref,
            point,
            freedom,
            reduced_frequencies,
            &[],
        )
    }

    /// [`Self::new`] with rows for the `dcp` of `hinge_panels` as well, so that the hinge
    /// moments of any region on them are channels ([`Self::transfer_with_sensors`]). Each
    /// panel costs the factoring about as much as a station's three section loads.
    pub fn with_hinge_panels(
        flexible: &'a FlexibleAircraft,
        mass: &Mass,
        c_ref: f64,
        point: &FlightPoint,
        freedom: Freedom,
        reduced_frequencies: &[f64],
        hinge_panels: &[usize],
    ) -> Result<Self, ResponseError> {
        let speed_m_s = point.speed_m_s();
        if speed_m_s <= 0.0 {
            return Err(ResponseError::ZeroSpeed);
        }
        let modal = ModalModel::new(flexible, mass, freedom, modal::MAX_MODE_FREQUENCY_HZ)?;
        let rows = response::output_rows(flexible, &modal, hinge_panels);
        let first_panel_row = rows.nrows() - hinge_panels.len();
        let tables = gaf::AeroTables::compute(
            &flexible.lattice,
            point.mach,
            c_ref,
            reduced_frequencies,
            &rows,
            &modal,
        )?;
        Ok(Self {
            flexible,
            c_ref,
            speed_m_s,
            q_pa: point.q_pa,
            modal,
            tables,
            hinge_panels: hinge_panels.to_vec(),
            first_panel_row,
        })
    }

    /// The lattice's panels: the rows a control's downwash column has.
    pub fn n_panels(&self) -> usize {
        self.flexible.lattice.len()
    }

    /// The transfer functions of the gust and of `controls` (each input's downwash and rate
    /// term on the panels, [`TransferFunctions::with_controls`]).
    pub fn transfer(&self, controls: &ControlColumns) -> TransferFunctions {
        TransferFunctions::with_sensors(
            self.flexible,
            &self.modal,
            &self.tables,
            [self.c_ref, self.speed_m_s, self.q_pa],
            controls,
            &[],
            &[],
        )
    }

    /// [`Self::transfer`] with the transfer functions of `sensors` and the hinge moments of
    /// `hinges` too: per strip, `(panel, w)` with the strip's moment `sum w dcp_panel` (`w` in
    /// N m per unit `dcp`: `coverage q A r`, as [`crate::movables::hinge`] weighs a panel).
    ///
    /// # Errors
    /// A sensor this model cannot carry ([`sensors::Sensor::row`]), or a hinge panel the
    /// tables do not hold ([`Self::with_hinge_panels`]).
    pub fn transfer_with_sensors(
        &self,
        controls: &ControlColumns,
        sensors: &[sensors::Sensor],
        hinges: &[Vec<(usize, f64)>],
    ) -> Result<TransferFunctions, String> {
        let rows = sensors
            .iter()
            .map(|s| s.row(&self.modal, self.speed_m_s))
            .collect::<Result<Vec<_>, _>>()?;
        let hinge_rows = hinges
            .iter()
            .map(|strip| {
                strip
                    .iter()
                    .map(|&(panel, w)| {
                        self.hinge_panels
                            .iter()
                            .position(|&p| p == panel)
                            .map(|i| (self.first_panel_row + i, w))
                            .ok_or_else(|| {
                                format!(
                                    "panel {panel} carries a hinge moment but the gust tables \
                                     hold no row for it (a region deeper than the tables' zone)"
                                )
                            })
                    })
                    .collect::<Result<Vec<_>, _>>()
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(TransferFunctions::with_sensors(
            self.flexible,
            &self.modal,
            &self.tables,
            [self.c_ref, self.speed_m_s, self.q_pa],
            controls,
            &rows,
            &hinge_rows,
        ))
    }
}

impl FlightPointGusts {
    /// The response of the half model `flexible` (reference chord `c_ref`) at `point` with the
    /// coordinates of `freedom`, elastic modes up to [`modal::MAX_MODE_FREQUENCY_HZ`], on the
    /// reduced frequencies `reduced_frequencies`.
    pub fn new(
        flexible: &FlexibleAircraft,
        mass: &Mass,
        c_ref: f64,
        point: &FlightPoint,
        freedom: Freedom,
        reduced_frequencies: &[f64],
    ) -> Result<Self, ResponseError> {
        Self::with_controls(
            flexible,
            mass,
            c_ref,
            point,
            freedom,
            reduced_frequencies,
            &ControlColumns::none(flexible.lattice.len()),
            &[],
        )
    }

    /// [`Self::new`] with control inputs: each a downwash distribution on the lattice's panels
    /// and its rate term ([`TransferFunctions::with_controls`]), and the strips' hinge
    /// moments `hinges` as channels (each `(panel, w)` with `M = sum w dcp`,
    /// [`FlightPointTables::transfer_with_sensors`]).
    #[allow(clippy::too_many_arguments)]
    pub fn with_controls(
        flexible: &FlexibleAircraft,
        mass: &Mass,
        c_ref: f64,
        point: &FlightPoint,
        freedom: Freedom,
        reduced_frequencies: &[f64],
        controls: &ControlColumns,
        hinges: &[Vec<(usize, f64)>],
    ) -> Result<Self, ResponseError> {
        let mut panels: Vec<usize> = hinges.iter().flatten().map(|&(p, _)| p).collect();
        panels.sort_unstable();
        panels.dedup();
        let tables = FlightPointTables::with_hinge_panels(
            flexible,
            mass,
            c_ref,
            point,
            freedom,
            reduced_frequencies,
            &panels,
        )?;
        let transfer = tables
            .transfer_with_sensors(controls, &[], hinges)
            .expect("every hinge panel is in the tables");
        Ok(Self {
            modal: tables.modal,
            transfer,
            reduced_frequencies: reduced_frequencies.to_vec(),
        })
    }
}
