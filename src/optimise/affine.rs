//! The affine model of one movable region at one flight point (DESIGN.md §4, Optimisation).
//!
//! With linear aerodynamics and structure every output of a trim is affine in the trim
//! variables and the control-point downwash. This module stores that map as two dense matrices
//! over one row layout:
//!
//! - the symmetric case, columns `[alpha, eta, flap control points...]`, plus the fixed terms of
//!   a load factor `n_z` (pitch rate `(n_z - 1) g / U`, the twist as built, `n_z` times the
//!   inertia of the beam masses);
//! - the antisymmetric case, columns `[p, aileron control points...]` (reference aileron at 0).
//!
//! Rows: body-z force, pitching moment about the CG, rolling moment, then Fz, Mx, My at every
//! starboard monitoring station (root first), then the hinge moment of every starboard strip
//! the region covers (paper Eqs. 11-12, before the absolute value). In the half model the port
//! wing's values are the symmetric ones plus (or minus) the antisymmetric ones.
//!
//! The control-point columns are one multi-column solve of the flight point's factored flexible
//! operators on the dense columns of the region's sparse basis `B` (paper Eq. 10): the flexible
//! response to `B` is `G = H B`, never one trim per control point.

use super::OptimiseError;
use super::operator::SurfaceOperator;
pub use super::rows::{Component, FZ, HingeStrip, PITCH, ROLL, StationPosition};
use super::rows::{Layout, hinge_strips, stations};
use crate::aero::{LatticeModel, Symmetry};
use crate::model::STANDARD_GRAVITY;
use crate::movables::hinge::HingeLoad;
use crate::movables::{BasisMatrix, SplineSurface, SurfacePanels};
use crate::trim::setup::{ALPHA, ELEVATOR, INERTIA, PITCH_RATE, TWIST};
use crate::trim::{FlightPointSetup, Outputs, TrimSetup};
use faer::{Col, Mat};

/// The affine model of a region at a flight point.
#[derive(Debug, Clone)]
pub struct AffineModel {
    pub spline: SplineSurface,
    pub panels: SurfacePanels,
    pub basis: BasisMatrix,
    pub flight_point: usize,
    pub q_pa: f64,
    pub mach: f64,
    pub speed_m_s: f64,
    pub weight_n: f64,
    pub stations: Vec<StationPosition>,
    pub strips: Vec<HingeStrip>,
    /// Rows x `[alpha, eta, flap...]`.
    pub symmetric: Mat<f64>,
    /// Rows x `[p, aileron...]`.
    pub antisymmetric: Mat<f64>,
    /// Per unit pitch rate [rad/s], the twist, per unit load factor (inertia).
    fixed: [Col<f64>; 3],
    hinge_load: HingeLoad,
}

impl AffineModel {
    /// Builds the model of the region `spline` on `panels` at a set-up flight point by one
    /// multi-column solve of the flexible operators on the basis columns; the set-up must be
    /// the half model with a structure.
    pub fn new(
        setup: &TrimSetup,
        point: &FlightPointSetup,
        spline: SplineSurface,
        panels: SurfacePanels,
    ) -> Result<Self, OptimiseError> {
        check_setup(setup)?;
        let lattice = setup.lattice();
        let basis = BasisMatrix::build(&spline, &panels)?;
        let w = basis.panel_columns(lattice.len());
        let strips = hinge_strips(setup, &basis, &panels, spline.region.c_mov, point);
        let layout = Layout {
            stations: stations(point).len(),
            strips: &strips,
        };
        let columns = |symmetry| {
            let outputs = setup.column_outputs(point, w.as_ref(), symmetry);
            layout.matrix(&outputs.iter().collect::<Vec<_>>())
        };
        let cp = [
            columns(Symmetry::Symmetric),
            columns(Symmetry::Antisymmetric),
        ];
        Self::assemble(setup, point, spline, panels, basis, strips, cp)
    }

    /// The same model from a flight point's surface operator: `G = H[:, region] B`, one sparse
    /// product per symmetry and no solve (what a sweep over many regions does).
    pub fn from_operator(
        setup: &TrimSetup,
        point: &FlightPointSetup,
        operator: &SurfaceOperator,
        spline: SplineSurface,
        panels: SurfacePanels,
    ) -> Result<Self, OptimiseError> {
        check_setup(setup)?;
        let basis = BasisMatrix::build(&spline, &panels)?;
        let strips = hinge_strips(setup, &basis, &panels, spline.region.c_mov, point);
        let cp = [
            operator.affine_columns(&operator.symmetric, &basis, &strips),
            operator.affine_columns(&operator.antisymmetric, &basis, &strips),
        ];
        Self::assemble(setup, point, spline, panels, basis, strips, cp)
    }

    /// [`Self::from_operator`] with the products `H B` of the operator's symmetric and
    /// antisymmetric parts already computed, in f32, by a backend
    /// ([`crate::backend::Backend::influence`]): the sweep's path, where the products of many
    /// regions come from one batched call.
    pub fn from_influence(
        setup: &TrimSetup,
        point: &FlightPointSetup,
        operator: &SurfaceOperator,
        spline: SplineSurface,
        panels: SurfacePanels,
        [symmetric, antisymmetric]: [&crate::backend::DenseF32; 2],
    ) -> Result<Self, OptimiseError> {
        check_setup(setup)?;
        for g in [symmetric, antisymmetric] {
            if g.rows != operator.symmetric.nrows() || g.columns != spline.n_ctrl() {
                return Err(OptimiseError::InfluenceShape {
                    rows: g.rows,
                    columns: g.columns,
                    expected_rows: operator.symmetric.nrows(),
                    expected_columns: spline.n_ctrl(),
                });
            }
        }
        let basis = BasisMatrix::build(&spline, &panels)?;
        let strips = hinge_strips(setup, &basis, &panels, spline.region.c_mov, point);
        let widen = |g: &crate::backend::DenseF32| {
            Mat::from_fn(g.rows, g.columns, |r, c| f64::from(g.get(r, c)))
        };
        let cp = [
            operator.affine_columns_of(&widen(symmetric), &strips),
            operator.affine_columns_of(&widen(antisymmetric), &strips),
        ];
        Self::assemble(setup, point, spline, panels, basis, strips, cp)
    }

    /// The model from the control-point columns `[symmetric, antisymmetric]` (rows in the
    /// model's layout) and the flight point's unit responses.
    fn assemble(
        setup: &TrimSetup,
        point: &FlightPointSetup,
        spline: SplineSurface,
        panels: SurfacePanels,
        basis: BasisMatrix,
        strips: Vec<HingeStrip>,
        [symmetric_cp, antisymmetric_cp]: [Mat<f64>; 2],
    ) -> Result<Self, OptimiseError> {
        let stations = stations(point);
        let layout = Layout {
            stations: stations.len(),
            strips: &strips,
        };
        let s = &point.symmetric;
        let anti = point.antisymmetric.as_ref().ok_or(OptimiseError::NoRoll)?;
        let leading = |outputs: &[&Outputs], cp: &Mat<f64>| {
            let first = layout.matrix(outputs);
            let k = first.ncols();
            Mat::from_fn(first.nrows(), k + cp.ncols(), |r, c| {
                if c < k { first[(r, c)] } else { cp[(r, c - k)] }
            })
        };
        Ok(Self {
            flight_point: point.index + 1,
            q_pa: point.flight.q_pa,
            mach: point.flight.mach,
            speed_m_s: point.speed_m_s,
            weight_n: setup.mass.total * STANDARD_GRAVITY,
            symmetric: leading(&[&s[ALPHA], &s[ELEVATOR]], &symmetric_cp),
            antisymmetric: leading(&[&anti[1]], &antisymmetric_cp),
            fixed: [
                layout.column(&s[PITCH_RATE]),
                layout.column(&s[TWIST]),
                layout.column(&s[INERTIA]),
            ],
            stations,
            strips,
            spline,
            panels,
            basis,
            hinge_load: HingeLoad::Total,
        })
    }

    /// The model with its strip rows counting `load` ([`HingeLoad`]): under `control` a strip's
    /// hinge moment is that of the movable's own downwash with its elastic response (Eq. 6), so
    /// the trim variables (alpha, eta, p) and the fixed terms (pitch rate, twist, inertia) drop
    /// out of the strip rows; every other row is unchanged.
    pub fn with_hinge_load(mut self, load: HingeLoad) -> Self {
        if load == HingeLoad::Control {
            for j in 0..self.strips.len() {
                let r = self.strip_row(j);
                for c in 0..2 {
                    self.symmetric[(r, c)] = 0.0;
                }
                self.antisymmetric[(r, 0)] = 0.0;
                for fixed in &mut self.fixed {
                    fixed[r] = 0.0;
                }
            }
        }
        self.hinge_load = load;
        self
    }

    /// What the strip rows count.
    pub fn hinge_load(&self) -> HingeLoad {
        self.hinge_load
    }

    pub fn n_ctrl(&self) -> usize {
        self.basis.n_ctrl
    }

    pub fn n_rows(&self) -> usize {
        self.symmetric.nrows()
    }

    /// Row of a section-load component at starboard station `k`.
    pub fn station_row(&self, k: usize, component: Component) -> usize {
        3 + 3 * k + component as usize
    }

    /// Row of the root bending moment (Mx at the starboard root station).
    pub fn rbm_row(&self) -> usize {
        self.station_row(0, Component::Mx)
    }

    /// Row of the hinge moment of strip `j` of [`Self::strips`].
    pub fn strip_row(&self, j: usize) -> usize {
        3 + 3 * self.stations.len() + j
    }

    /// The pitch rate of a pull-up at `n_z` [rad/s].
    pub fn pitch_rate(&self, n_z: f64) -> f64 {
        (n_z - 1.0) * STANDARD_GRAVITY / self.speed_m_s
    }

    /// The fixed symmetric terms at load factor `n_z`.
    pub fn constant(&self, n_z: f64) -> Col<f64> {
        let [rate, twist, inertia] = &self.fixed;
        rate * self.pitch_rate(n_z) + twist + inertia * n_z
    }

    /// The symmetric outputs of a state.
    pub fn evaluate_symmetric(&self, n_z: f64, alpha: f64, eta: f64, flap: &[f64]) -> Col<f64> {
        let x = Col::from_fn(2 + flap.len(), |c| match c {
            0 => alpha,
            1 => eta,
            _ => flap[c - 2],
        });
        self.constant(n_z) + &self.symmetric * x
    }

    /// The antisymmetric outputs of a state.
    pub fn evaluate_antisymmetric(&self, p: f64, aileron: &[f64]) -> Col<f64> {
        let x = Col::from_fn(
            1 + aileron.len(),
            |c| if c == 0 { p } else { aileron[c - 1] },
        );
        &self.antisymmetric * x
    }
}

fn check_setup(setup: &TrimSetup) -> Result<(), OptimiseError> {
    if setup.lattice().model != LatticeModel::Half {
        return Err(OptimiseError::FullModel);
    }
    if setup.structure().is_none() {
        return Err(OptimiseError::NoStructure);
    }
    Ok(())
}
