//! Flap, aileron and flaperon (paper Fig. 5): each has its own control net over the same region.
//! The flap acts alike on both wings (symmetric), the aileron opposite (antisymmetric), and the
//! flaperon is their sum: `flap + aileron` on the starboard wing, `flap - aileron` on the port
//! wing. The downwash limits of the paper's Table 4 are data of the model (`[movable_limits]`).

use super::basis::{BasisMatrix, SurfacePanels};
use crate::geometry::Side;
use crate::model::MovableLimits;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MovableKind {
    Flap,
    Aileron,
    Flaperon,
}

impl MovableKind {
    pub fn parse(name: &str) -> Option<Self> {
        match name.to_ascii_lowercase().as_str() {
            "flap" => Some(Self::Flap),
            "aileron" => Some(Self::Aileron),
            "flaperon" => Some(Self::Flaperon),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Flap => "flap",
            Self::Aileron => "aileron",
            Self::Flaperon => "flaperon",
        }
    }
}

/// The control nets of one movable: the flap net, the aileron net, or both for a flaperon.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ControlNets {
    pub flap: Option<Vec<f64>>,
    pub aileron: Option<Vec<f64>>,
}

impl ControlNets {
    pub fn kind(&self) -> MovableKind {
        match (&self.flap, &self.aileron) {
            (Some(_), Some(_)) => MovableKind::Flaperon,
            (None, Some(_)) => MovableKind::Aileron,
            _ => MovableKind::Flap,
        }
    }
}

/// Downwash per lattice panel, split into the part that is alike on both wings and the part that
/// is opposite (the starboard value; the port one is its negative).
#[derive(Debug, Clone, PartialEq)]
pub struct MovableDownwash {
    pub symmetric: Vec<f64>,
    pub antisymmetric: Vec<f64>,
}

impl MovableDownwash {
    pub fn new(basis: &BasisMatrix, panels: &SurfacePanels, nets: &ControlNets) -> Self {
        let flap = nets.flap.as_ref().map(|net| basis.row_downwash(net));
        let aileron = nets.aileron.as_ref().map(|net| basis.row_downwash(net));
        Self::from_rows(basis, panels, flap.as_deref(), aileron.as_deref())
    }

    /// From the downwash of each basis row (the starboard sense) of the flap part and of the
    /// aileron part, the port rows of the aileron part negated.
    pub fn from_rows(
        basis: &BasisMatrix,
        panels: &SurfacePanels,
        flap: Option<&[f64]>,
        aileron: Option<&[f64]>,
    ) -> Self {
        let n = panels.n_lattice_panels;
        let mut out = Self {
            symmetric: vec![0.0; n],
            antisymmetric: vec![0.0; n],
        };
        let parts = [
            (flap, &mut out.symmetric, 1.0),
            (aileron, &mut out.antisymmetric, -1.0),
        ];
        for (rows, target, port_parity) in parts {
            let Some(rows) = rows else { continue };
            for (row, w) in basis.rows.iter().zip(rows) {
                let parity = match panels.strips[row.strip].side {
                    Side::Right => 1.0,
                    Side::Left => port_parity,
                };
                target[row.panel] = parity * w;
            }
        }
        out
    }

    /// The total downwash the panels of a full lattice see (both parts on their own sides).
    pub fn total(&self) -> Vec<f64> {
        self.symmetric
            .iter()
            .zip(&self.antisymmetric)
            .map(|(s, a)| s + a)
            .collect()
    }
}

/// Whether every control point of `nets` is inside the limits (flaperon: flap + aileron and
/// flap - aileron at each point).
pub fn within_limits(limits: &MovableLimits, nets: &ControlNets) -> bool {
    let inside = |v: f64, [lo, hi]: [f64; 2]| v >= lo && v <= hi;
    match (&nets.flap, &nets.aileron) {
        (Some(f), Some(a)) => f
            .iter()
            .zip(a)
            .all(|(f, a)| inside(f + a, limits.flaperon) && inside(f - a, limits.flaperon)),
        (Some(f), None) => f.iter().all(|v| inside(*v, limits.flap)),
        (None, Some(a)) => a.iter().all(|v| inside(*v, limits.aileron)),
        (None, None) => true,
    }
}
