//! A flight point's dense output operator over the panels of one lifting surface (DESIGN.md §4,
//! Flexible operator: the output operators are precomputed so that the response to any
//! downwash is one product): column `j` is the flexible aircraft's response to a unit
//! downwash on the surface's `j`-th panel, as a symmetric case and as an antisymmetric one.
//!
//! Rows: body-z force, pitching moment, rolling moment, Fz, Mx and My at every starboard
//! station (the affine model's first rows), then the pressure coefficient of every column's
//! panel (what a region's strip hinge moments are made of). A region's control-point columns
//! are then `G = H[:, region panels] B` (paper Eq. 10's basis, at most 9 entries per panel),
//! and its hinge rows are sparse sums of the pressure rows: no solve per region.

use super::rows::{HingeStrip, head_value};
use crate::aero::Symmetry;
use crate::geometry::Side;
use crate::movables::BasisMatrix;
use crate::trim::{FlightPointSetup, TrimSetup};
use faer::Mat;

/// `H` of one surface at one flight point.
#[derive(Debug, Clone)]
pub struct SurfaceOperator {
    pub surface: usize,
    /// Lattice index of each column's panel.
    pub panels: Vec<usize>,
    /// The column of each lattice panel (`None` off the surface).
    column_of: Vec<Option<usize>>,
    pub n_stations: usize,
    pub symmetric: Mat<f64>,
    pub antisymmetric: Mat<f64>,
}

impl SurfaceOperator {
    /// Solves the flight point's flexible operators for a unit downwash on every panel of
    /// `surface` (one multi-column solve per symmetry).
    pub fn new(setup: &TrimSetup, point: &FlightPointSetup, surface: usize) -> Self {
        let lattice = setup.lattice();
        let panels: Vec<usize> = (0..lattice.len())
            .filter(|&i| lattice.panels[i].surface == surface)
            .collect();
        let mut column_of = vec![None; lattice.len()];
        for (j, &i) in panels.iter().enumerate() {
            column_of[i] = Some(j);
        }
        let w = Mat::from_fn(lattice.len(), panels.len(), |i, j| {
            if panels[j] == i { 1.0 } else { 0.0 }
        });
        let n_stations = point.symmetric[0]
            .loads
            .iter()
            .filter(|l| l.side == Side::Right)
            .count();
        let operator = |symmetry| {
            let outputs = setup.column_outputs(point, w.as_ref(), symmetry);
            let rows = 3 + 3 * n_stations + panels.len();
            Mat::from_fn(rows, panels.len(), |r, j| {
                let o = &outputs[j];
                if r < 3 + 3 * n_stations {
                    head_value(o, r)
                } else {
                    o.dcp[panels[r - 3 - 3 * n_stations]]
                }
            })
        };
        Self {
            surface,
            symmetric: operator(Symmetry::Symmetric),
            antisymmetric: operator(Symmetry::Antisymmetric),
            panels,
            column_of,
            n_stations,
        }
    }

    /// `H[:, region] B`: one column per control point, all of `h`'s rows.
    pub fn times_basis(&self, h: &Mat<f64>, basis: &BasisMatrix) -> Mat<f64> {
        let mut product = Mat::<f64>::zeros(h.nrows(), basis.n_ctrl);
        for row in &basis.rows {
            let Some(j) = self.column_of[row.panel] else {
                continue;
            };
            for k in row.start as usize..row.end as usize {
                let c = basis.columns[k] as usize;
                let v = basis.values[k];
                let mut target = product.col_mut(c);
                target += v * h.col(j);
            }
        }
        product
    }

    /// A region's control-point columns in the affine model's rows: resultants and station
    /// loads as they are, then each strip's hinge moment from the pressure rows.
    pub fn affine_columns(
        &self,
        h: &Mat<f64>,
        basis: &BasisMatrix,
        strips: &[HingeStrip],
    ) -> Mat<f64> {
        self.affine_columns_of(&self.times_basis(h, basis), strips)
    }

    /// [`Self::affine_columns`] from a product `H B` computed elsewhere (a backend's
    /// influence product, rows of `H` by columns of `B`).
    pub fn affine_columns_of(&self, product: &Mat<f64>, strips: &[HingeStrip]) -> Mat<f64> {
        let head = 3 + 3 * self.n_stations;
        Mat::from_fn(head + strips.len(), product.ncols(), |r, c| {
            if r < head {
                return product[(r, c)];
            }
            strips[r - head]
                .weights
                .iter()
                .map(|&(panel, w)| {
                    let j = self.column_of[panel].expect("a region's panel is on its surface");
                    w * product[(head + j, c)]
                })
                .sum()
        })
    }
}
