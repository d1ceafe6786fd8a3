//! A movable: a region's B-spline surface on one lifting surface, its basis on the lattice, its
//! control nets and the downwash they give (paper Eq. 10); its outputs at a flight point, and the
//! hinge moments of a trimmed state (paper Eq. 12) with the port wing's strips mirrored in the
//! half model. This is where the movables meet the trim: the trim knows nothing of B-splines,
//! and a movable hands it a fixed downwash.

use super::MovableError;
use super::basis::{BasisMatrix, SurfacePanels};
use super::hinge::{self, HingeLoad, StripMoment};
use super::region::{Region, SplineSurface, SurfaceSpec};
use super::surfaces::{ControlNets, MovableDownwash};
use crate::aero::LatticeModel;
use crate::geometry::Side;
use crate::trim::{ExtraOutputs, FlightPointSetup, TrimResult, TrimSetup};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// A region on a lattice with its nets, ready to give downwash.
#[derive(Debug, Clone)]
pub struct Movable {
    pub region: Region,
    pub spline: SplineSurface,
    pub panels: SurfacePanels,
    pub basis: BasisMatrix,
    pub nets: ControlNets,
    pub downwash: MovableDownwash,
}

/// What a `trim --region` result records so that `discretise` can redo the case.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MovableCase {
    /// The aircraft model, relative to the result file's folder (or absolute).
    pub model: PathBuf,
    /// 1-based, in file order.
    pub flight_point: usize,
    pub manoeuvre: String,
    pub roll_rate_deg_s: Option<f64>,
    pub full: bool,
    pub rigid: bool,
    pub lifting_surface: String,
    pub region: Region,
    #[serde(default)]
    pub spec: Option<SurfaceSpec>,
    pub nets: ControlNets,
}

impl Movable {
    /// Builds the basis of `spline` on `panels` and the downwash of `nets`, which must have one
    /// value per control point.
    pub fn new(
        spline: SplineSurface,
        panels: SurfacePanels,
        nets: ControlNets,
    ) -> Result<Self, MovableError> {
        for (part, net) in [("flap", &nets.flap), ("aileron", &nets.aileron)] {
            if let Some(net) = net
                && net.len() != spline.n_ctrl()
            {
                return Err(MovableError::NetSize {
                    part,
                    values: net.len(),
                    control_points: spline.n_ctrl(),
                });
            }
        }
        let basis = BasisMatrix::build(&spline, &panels)?;
        let downwash = MovableDownwash::new(&basis, &panels, &nets);
        Ok(Self {
            region: spline.region,
            spline,
            panels,
            basis,
            nets,
            downwash,
        })
    }

    /// The same movable with another downwash on its panels (a discretised one).
    pub fn with_downwash(&self, downwash: MovableDownwash) -> Self {
        Self {
            downwash,
            ..self.clone()
        }
    }

    /// The starboard strips the region covers.
    pub fn n_strips(&self) -> usize {
        self.basis
            .rows
            .iter()
            .filter(|r| self.panels.strips[r.strip].side == Side::Right)
            .map(|r| r.strip)
            .collect::<std::collections::BTreeSet<_>>()
            .len()
    }

    /// Its outputs at a flight point, for [`crate::trim::trim_with`].
    pub fn outputs(&self, setup: &TrimSetup, point: &FlightPointSetup) -> ExtraOutputs {
        let antisymmetric = self
            .nets
            .aileron
            .as_ref()
            .map(|_| self.downwash.antisymmetric.as_slice());
        setup.extra_outputs(point, &self.downwash.symmetric, antisymmetric)
    }

    /// Strip hinge moments of a trimmed state under `load` ([`HingeLoad`]) on both wings
    /// (paper Eq. 12 sums over every strip of the movable; a symmetric case's port strips
    /// mirror the starboard ones). `extra` is the movable's own response at the flight point
    /// ([`Self::outputs`]), the load `control` counts. In the half model the port wing's panel
    /// forces are the symmetric part minus the antisymmetric part.
    pub fn hinge_moments(
        &self,
        setup: &TrimSetup,
        result: &TrimResult,
        load: HingeLoad,
        extra: &ExtraOutputs,
    ) -> Vec<StripMoment> {
        let (symmetric, antisymmetric): (&[f64], &[f64]) = match load {
            HingeLoad::Total => (&result.dcp_symmetric, &result.dcp_antisymmetric),
            HingeLoad::Control => (
                &extra.symmetric.dcp,
                if result.dcp_antisymmetric.is_empty() {
                    &[]
                } else {
                    extra.antisymmetric.as_ref().map_or(&[][..], |a| &a.dcp[..])
                },
            ),
        };
        let lattice = setup.lattice();
        let hinge_fraction = 1.0 - self.region.c_mov;
        let antisymmetric_case = !result.dcp_antisymmetric.is_empty();
        let q_pa = result.q_pa;
        let force = |parity: f64| -> Vec<f64> {
            lattice
                .panels
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let anti = antisymmetric.get(i).copied().unwrap_or(0.0);
                    q_pa * p.area * (symmetric[i] + parity * anti)
                })
                .collect()
        };
        let strips = |force: &[f64], side: Side| {
            hinge::strip_moments(&self.basis, &self.panels, hinge_fraction, force, &[side])
        };
        let mut moments = strips(&force(1.0), Side::Right);
        match lattice.model {
            LatticeModel::Full => moments.extend(strips(&force(1.0), Side::Left)),
            LatticeModel::Half => {
                // The port wing is the mirror image: the symmetric part alike, the
                // antisymmetric part of opposite sign.
                let parity = if antisymmetric_case { -1.0 } else { 1.0 };
                let port = strips(&force(parity), Side::Right);
                moments.extend(port.into_iter().map(|m| StripMoment {
                    side: Side::Left,
                    y: -m.y,
                    ..m
                }));
            }
        }
        moments
    }
}
