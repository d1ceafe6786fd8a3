//! The per-aircraft and per-flight-point set-up of the trim: the flexible aircraft (lattice,
//! beams, coupling, section-load maps) and the trim controls once per aircraft; per flight point
//! the factored flexible operators (symmetric and antisymmetric in the half model, one in the full
//! model) and the responses to a unit value of every trim variable. A trim is then a 2 x 2 solve
//! and a linear combination.

use super::TrimError;
use super::downwash;
use crate::aero::analysis::{alpha_downwash, twist_downwash};
use crate::aero::loads::resultants;
use crate::aero::{Lattice, LatticeModel, SteadyVlm, Symmetry};
use crate::aeroelastic::{FlexibleAircraft, FlexibleOperator};
use crate::geometry::{Side, Vec3};
use crate::model::{Aircraft, Control, FlightPoint, InputError, Mass};
use crate::structure::Structure;
use faer::{Mat, MatRef};

/// An aircraft ready to be trimmed.
pub struct TrimSetup {
    pub aircraft: Aircraft,
    pub mass: Mass,
    pub flexible: FlexibleAircraft,
    /// Aerodynamics feel the deformation (false with `--rigid`).
    pub coupled: bool,
    elevator: (usize, Control),
    aileron: Option<(usize, Control)>,
}

/// Section loads at one station of one wing.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StationLoad {
    pub side: Side,
    pub eta: f64,
    pub y: f64,
    pub fz: f64,
    pub mx: f64,
    pub my: f64,
}

/// Outputs of one unit trim variable, or of a trimmed state (a linear combination of them).
#[derive(Debug, Clone, PartialEq)]
pub struct Outputs {
    /// Body-z force [N].
    pub fz_n: f64,
    /// Pitching moment about the CG, nose up positive [N m].
    pub pitch_moment_nm: f64,
    /// Rolling moment about the x axis through the CG, starboard wing down positive [N m].
    pub roll_moment_nm: f64,
    /// Both wings, starboard stations first.
    pub loads: Vec<StationLoad>,
    pub tip_deflection_m: f64,
    /// Nose up positive [rad].
    pub tip_twist_rad: f64,
    /// Pressure coefficients of the solved lattice (the starboard half in the half model).
    pub dcp: Vec<f64>,
    /// Structural displacements (global DOF order; empty without a structure).
    pub displacements: Vec<f64>,
}

impl Outputs {
    /// `sum c_i outputs_i`.
    pub fn combine(terms: &[(f64, &Outputs)]) -> Outputs {
        let first = terms[0].1;
        let mut out = Outputs {
            fz_n: 0.0,
            pitch_moment_nm: 0.0,
            roll_moment_nm: 0.0,
            loads: first
                .loads
                .iter()
                .map(|l| StationLoad {
                    fz: 0.0,
                    mx: 0.0,
                    my: 0.0,
                    ..*l
                })
                .collect(),
            tip_deflection_m: 0.0,
            tip_twist_rad: 0.0,
            dcp: vec![0.0; first.dcp.len()],
            displacements: vec![0.0; first.displacements.len()],
        };
        for &(c, o) in terms {
            out.fz_n += c * o.fz_n;
            out.pitch_moment_nm += c * o.pitch_moment_nm;
            out.roll_moment_nm += c * o.roll_moment_nm;
            out.tip_deflection_m += c * o.tip_deflection_m;
            out.tip_twist_rad += c * o.tip_twist_rad;
            for (a, b) in out.loads.iter_mut().zip(&o.loads) {
                a.fz += c * b.fz;
                a.mx += c * b.mx;
                a.my += c * b.my;
            }
            for (a, b) in out.dcp.iter_mut().zip(&o.dcp) {
                *a += c * b;
            }
            for (a, b) in out.displacements.iter_mut().zip(&o.displacements) {
                *a += c * b;
            }
        }
        out
    }
}

/// Unit responses of one flight point.
pub struct FlightPointSetup {
    pub index: usize,
    pub flight: FlightPoint,
    pub speed_m_s: f64,
    /// Per unit alpha [rad], elevator [rad], pitch rate [rad/s], the twist as built, and n_z = 1.
    pub symmetric: [Outputs; 5],
    /// Per unit reference aileron [rad] (zero without one) and roll rate [rad/s].
    pub antisymmetric: Option<[Outputs; 2]>,
    symmetric_operator: FlexibleOperator,
    /// The half model's antisymmetric operator (the full model uses the symmetric one).
    antisymmetric_operator: Option<FlexibleOperator>,
}

/// Outputs of an additional downwash (a movable's), split into its symmetric part and the
/// antisymmetric part.
#[derive(Debug, Clone)]
pub struct ExtraOutputs {
    pub symmetric: Outputs,
    pub antisymmetric: Option<Outputs>,
}

pub const ALPHA: usize = 0;
pub const ELEVATOR: usize = 1;
pub const PITCH_RATE: usize = 2;
pub const TWIST: usize = 3;
pub const INERTIA: usize = 4;

impl TrimSetup {
    /// `source` names the model in errors. `full` solves the explicit full model; `rigid` keeps
    /// the aerodynamics rigid.
    pub fn new(
        aircraft: &Aircraft,
        source: &str,
        full: bool,
        rigid: bool,
    ) -> Result<Self, InputError> {
        let mass = aircraft.mass.clone().ok_or_else(|| {
            InputError::new(
                source,
                "mass",
                "(missing)",
                "trim needs [mass] with total and cg",
            )
        })?;
        let flexible =
            FlexibleAircraft::new(aircraft, full).map_err(|e| e.into_input_error(source))?;
        let find_control = |name: &str| -> Option<(usize, Control)> {
            let control = aircraft.control(name)?.clone();
            let surface = aircraft
                .surfaces
                .iter()
                .position(|s| s.name == control.surface)?;
            Some((surface, control))
        };
        let elevator = find_control("elevator").ok_or_else(|| {
            InputError::new(
                source,
                "control",
                "(no elevator)",
                "trim needs a [[control]] named \"elevator\"",
            )
        })?;
        let aileron = find_control("aileron");
        Ok(Self {
            aircraft: aircraft.clone(),
            mass,
            flexible,
            coupled: !rigid,
            elevator,
            aileron,
        })
    }

    pub fn aileron(&self) -> Option<&Control> {
        self.aileron.as_ref().map(|(_, c)| c)
    }

    pub fn lattice(&self) -> &Lattice {
        &self.flexible.lattice
    }

    pub fn structure(&self) -> Option<&Structure> {
        self.flexible.structure()
    }

    fn operator(&self, vlm: SteadyVlm, q_pa: f64) -> Result<FlexibleOperator, TrimError> {
        Ok(self.flexible.operator(vlm, q_pa, self.coupled)?)
    }

    fn flight(&self, index: usize) -> Result<FlightPoint, TrimError> {
        self.aircraft
            .flight_points
            .get(index)
            .cloned()
            .ok_or(TrimError::NoFlightPoint(index))
    }

    /// The factored steady VLMs of flight point `index` (0-based): symmetric, and in the half
    /// model the antisymmetric one for roll.
    pub fn aerodynamics(&self, index: usize) -> Result<(SteadyVlm, Option<SteadyVlm>), TrimError> {
        let flight = self.flight(index)?;
        let symmetric = SteadyVlm::new(&self.flexible.lattice, flight.mach, Symmetry::Symmetric)?;
        let antisymmetric = if self.flexible.lattice.model == LatticeModel::Half {
            Some(SteadyVlm::new(
                &self.flexible.lattice,
                flight.mach,
                Symmetry::Antisymmetric,
            )?)
        } else {
            None
        };
        Ok((symmetric, antisymmetric))
    }

    /// Factors the operators of flight point `index` (0-based) and computes the unit responses.
    pub fn flight_point(&self, index: usize) -> Result<FlightPointSetup, TrimError> {
        let aerodynamics = self.aerodynamics(index)?;
        self.flight_point_with(index, aerodynamics)
    }

    /// As [`Self::flight_point`], on VLMs from [`Self::aerodynamics`].
    pub fn flight_point_with(
        &self,
        index: usize,
        (symmetric_vlm, antisymmetric_vlm): (SteadyVlm, Option<SteadyVlm>),
    ) -> Result<FlightPointSetup, TrimError> {
        let flight = self.flight(index)?;
        let speed = flight.speed_m_s();
        if speed <= 0.0 {
            return Err(TrimError::ZeroSpeed(index));
        }
        let cg = Vec3::from(self.mass.cg);
        let lattice = &self.flexible.lattice;
        let (elevator_surface, elevator) = &self.elevator;
        let symmetric_w = [
            alpha_downwash(lattice),
            downwash::control(lattice, elevator, *elevator_surface, false),
            downwash::pitch_rate(lattice, cg, speed),
            twist_downwash(lattice),
            vec![0.0; lattice.len()],
        ];
        let symmetric_op = self.operator(symmetric_vlm, flight.q_pa)?;
        let symmetric = self.unit_outputs(
            &symmetric_op,
            &symmetric_w,
            Symmetry::Symmetric,
            Some(INERTIA),
        );
        let antisymmetric_operator = antisymmetric_vlm
            .map(|vlm| self.operator(vlm, flight.q_pa))
            .transpose()?;
        // Roll damping exists without an aileron (a movable's aileron part needs it); without
        // a reference aileron its column is zero and rolls at full aileron are refused.
        let aileron_w = match &self.aileron {
            Some((surface, aileron)) => downwash::control(lattice, aileron, *surface, true),
            None => vec![0.0; lattice.len()],
        };
        let w = [aileron_w, downwash::roll_rate(lattice, cg, speed)];
        // The full model solves both symmetries with one operator.
        let op = antisymmetric_operator.as_ref().unwrap_or(&symmetric_op);
        let antisymmetric = Some(self.unit_outputs(op, &w, Symmetry::Antisymmetric, None));
        Ok(FlightPointSetup {
            index,
            flight,
            speed_m_s: speed,
            symmetric,
            antisymmetric,
            symmetric_operator: symmetric_op,
            antisymmetric_operator,
        })
    }

    /// Outputs of an additional downwash at a flight point: `symmetric` alike on both wings,
    /// `antisymmetric` opposite (in the full model its port entries already carry the sign).
    pub fn extra_outputs(
        &self,
        point: &FlightPointSetup,
        symmetric: &[f64],
        antisymmetric: Option<&[f64]>,
    ) -> ExtraOutputs {
        let [symmetric] = self.unit_outputs(
            &point.symmetric_operator,
            &[symmetric.to_vec()],
            Symmetry::Symmetric,
            None,
        );
        let antisymmetric = antisymmetric.map(|w| {
            let op = point
                .antisymmetric_operator
                .as_ref()
                .unwrap_or(&point.symmetric_operator);
            let [out] = self.unit_outputs(op, &[w.to_vec()], Symmetry::Antisymmetric, None);
            out
        });
        ExtraOutputs {
            symmetric,
            antisymmetric,
        }
    }

    /// Outputs for each downwash column; `inertia_case` also carries the unit inertia load.
    fn unit_outputs<const N: usize>(
        &self,
        operator: &FlexibleOperator,
        w: &[Vec<f64>; N],
        symmetry: Symmetry,
        inertia_case: Option<usize>,
    ) -> [Outputs; N] {
        let n = self.flexible.lattice.len();
        let w_mat = Mat::from_fn(n, N, |i, c| w[c][i]);
        let mut outputs = self
            .respond(operator, w_mat.as_ref(), symmetry, inertia_case)
            .into_iter();
        std::array::from_fn(|_| outputs.next().expect("one output per column"))
    }

    /// Outputs of every column of `w` (a downwash per lattice panel) at a flight point, as a
    /// symmetric case (alike on both wings) or an antisymmetric one: one multi-column solve of
    /// the flexible operator, as the affine models of the optimiser need.
    pub fn column_outputs(
        &self,
        point: &FlightPointSetup,
        w: MatRef<'_, f64>,
        symmetry: Symmetry,
    ) -> Vec<Outputs> {
        let operator = match symmetry {
            Symmetry::Symmetric => &point.symmetric_operator,
            Symmetry::Antisymmetric => point
                .antisymmetric_operator
                .as_ref()
                .unwrap_or(&point.symmetric_operator),
        };
        self.respond(operator, w, symmetry, None)
    }

    fn respond(
        &self,
        operator: &FlexibleOperator,
        w: MatRef<'_, f64>,
        symmetry: Symmetry,
        inertia_case: Option<usize>,
    ) -> Vec<Outputs> {
        let (n, columns) = (w.nrows(), w.ncols());
        let n_dof = operator.n_dof();
        let loads = Mat::from_fn(n_dof, columns, |d, c| {
            if Some(c) == inertia_case {
                self.flexible.unit_inertia()[d]
            } else {
                0.0
            }
        });
        let response = operator.respond(w, loads.as_ref());
        (0..columns)
            .map(|c| {
                let dcp: Vec<f64> = (0..n).map(|i| response.dcp[(i, c)]).collect();
                let u: Vec<f64> = (0..response.u.nrows())
                    .map(|d| response.u[(d, c)])
                    .collect();
                let load_factor = if Some(c) == inertia_case { 1.0 } else { 0.0 };
                self.outputs(&dcp, &u, operator.q_pa, symmetry, load_factor)
            })
            .collect()
    }

    /// Outputs of pressures `dcp` and displacements `u`; `load_factor` scales the inertia of the
    /// beam masses that `u` was solved with.
    fn outputs(
        &self,
        dcp: &[f64],
        u: &[f64],
        q_pa: f64,
        symmetry: Symmetry,
        load_factor: f64,
    ) -> Outputs {
        let r = resultants(
            &self.flexible.lattice,
            dcp,
            Vec3::from(self.mass.cg),
            symmetry,
        );
        let mut out = Outputs {
            fz_n: q_pa * r.force.z,
            pitch_moment_nm: q_pa * r.moment.y,
            roll_moment_nm: -q_pa * r.moment.x,
            loads: Vec::new(),
            tip_deflection_m: 0.0,
            tip_twist_rad: 0.0,
            dcp: dcp.to_vec(),
            displacements: u.to_vec(),
        };
        if let (Some(structure), Some((stations, station_loads))) = (
            self.flexible.structure(),
            self.flexible.section_loads(dcp, u, q_pa, load_factor),
        ) {
            out.loads = stations
                .iter()
                .zip(&station_loads)
                .map(|(s, l)| StationLoad {
                    side: s.side,
                    eta: s.eta,
                    y: s.y,
                    fz: l.fz,
                    mx: l.mx,
                    my: l.my,
                })
                .collect();
            if structure.beams.len() == 1 {
                // The half model: the port wing is the image, alike or opposite.
                let parity = if symmetry == Symmetry::Symmetric {
                    1.0
                } else {
                    -1.0
                };
                let port: Vec<StationLoad> = out
                    .loads
                    .iter()
                    .map(|l| StationLoad {
                        side: Side::Left,
                        y: -l.y,
                        fz: parity * l.fz,
                        mx: parity * l.mx,
                        my: parity * l.my,
                        ..*l
                    })
                    .collect();
                out.loads.extend(port);
            }
            let beam = &structure.beams[0];
            let (translation, rotation) = beam.node_motion(beam.tip(), u);
            out.tip_deflection_m = translation.z;
            out.tip_twist_rad = rotation.dot(beam.elements[beam.elements.len() - 1].axes.e1);
        }
        out
    }
}
