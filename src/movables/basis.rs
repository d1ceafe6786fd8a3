//! The sparse basis matrix `B` of a region on the lattice (paper Eq. 10): the downwash of a panel
//! is `w_j = sum_c B[j, c] D_CP[c]`, built straight from the region with no dense intermediate.
//!
//! A panel partly inside the region is weighted by the fraction of its area inside (its coverage,
//! exact in the surface's parameter space where every panel is a rectangle), and the basis is
//! evaluated at the collocation point of the covered part (3/4 of its chord, middle of its span).
//! Both are continuous in `y1`, `y2` and `c_mov`, so `B` is; when the region's edges lie on panel
//! edges this is the paper's point evaluation at the panel's own collocation point. At most
//! `(p + 1)(q + 1)` (9 for degree 2) control points act on a panel.

use super::MovableError;
use super::knots::MAX_DEGREE;
use super::region::{Region, SplineSurface};
use crate::aero::Lattice;
use crate::geometry::Side;

/// One chordwise strip of the lifting surface, with what the basis and hinge moments need.
#[derive(Debug, Clone, PartialEq)]
pub struct StripPanels {
    pub side: Side,
    /// Spanwise extent, fractions of the surface's span.
    pub eta: [f64; 2],
    /// Mid-span position [m].
    pub y: f64,
    /// Leading-edge x and chord at mid-span [m].
    pub le_x: f64,
    pub chord: f64,
    /// Width projected on y [m].
    pub width: f64,
    /// Lattice index and chordwise extent (fractions of the chord) of each panel, leading edge first.
    pub panels: Vec<(usize, [f64; 2])>,
}

/// The panels of one lifting surface, by strip: starboard strips from root to tip, then (in the
/// full model) the port ones.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfacePanels {
    pub surface: usize,
    /// Span of the surface from root to tip [m].
    pub span_m: f64,
    pub n_lattice_panels: usize,
    pub strips: Vec<StripPanels>,
}

impl SurfacePanels {
    pub fn new(lattice: &Lattice, surface: usize) -> Self {
        let mut strips: Vec<StripPanels> = lattice
            .strips
            .iter()
            .filter(|s| s.surface == surface)
            .map(|s| {
                let first = &lattice.panels[s.panels.start];
                let le_mid = first.corners[0].lerp(first.corners[3], 0.5);
                StripPanels {
                    side: s.side,
                    eta: first.eta,
                    y: s.y,
                    le_x: le_mid.x,
                    chord: s.chord,
                    width: s.width,
                    panels: s
                        .panels
                        .clone()
                        .map(|i| (i, lattice.panels[i].chord_fraction))
                        .collect(),
                }
            })
            .collect();
        strips.sort_by(|a, b| {
            (a.side as u8, a.eta[0])
                .partial_cmp(&(b.side as u8, b.eta[0]))
                .expect("finite")
        });
        let (root, tip) = strips
            .iter()
            .filter(|s| s.side == Side::Right)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
                (lo.min(s.y - 0.5 * s.width), hi.max(s.y + 0.5 * s.width))
            });
        Self {
            surface,
            span_m: tip - root,
            n_lattice_panels: lattice.len(),
            strips,
        }
    }

    /// The outline of `region` on the starboard wing seen from above, as `[x, y]` points [m]:
    /// along the hinge line (`1 - c_mov` of the chord) from `y1` to `y2`, then back along the
    /// trailing edge. Between the strips' mid-spans the spanwise position, the leading edge and
    /// the chord are interpolated linearly in the span fraction (exact on a straight-tapered
    /// segment), and beyond the end strips extrapolated from the two nearest. For figures: the
    /// basis itself weights panels by their exact coverage.
    pub fn region_outline(&self, region: &Region) -> Vec<[f64; 2]> {
        let stations: Vec<(f64, [f64; 3])> = self
            .strips
            .iter()
            .filter(|s| s.side == Side::Right)
            .map(|s| (0.5 * (s.eta[0] + s.eta[1]), [s.y, s.le_x, s.chord]))
            .collect();
        let at = |eta: f64| -> [f64; 3] {
            if stations.len() < 2 {
                return stations.first().map_or([0.0; 3], |s| s.1);
            }
            let k = stations
                .iter()
                .position(|s| s.0 > eta)
                .unwrap_or(stations.len())
                .clamp(1, stations.len() - 1);
            let ((e0, a), (e1, b)) = (stations[k - 1], stations[k]);
            let t = (eta - e0) / (e1 - e0);
            [0, 1, 2].map(|i| a[i] + t * (b[i] - a[i]))
        };
        let mut etas = vec![region.y1];
        etas.extend(
            stations
                .iter()
                .map(|s| s.0)
                .filter(|&e| e > region.y1 && e < region.y2),
        );
        etas.push(region.y2);
        let hinge = etas.iter().map(|&eta| {
            let [y, le, chord] = at(eta);
            [le + (1.0 - region.c_mov) * chord, y]
        });
        let trailing_edge = etas.iter().rev().map(|&eta| {
            let [y, le, chord] = at(eta);
            [le + chord, y]
        });
        hinge.chain(trailing_edge).collect()
    }
}

/// One panel's row of `B`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BasisRow {
    pub panel: usize,
    /// Index into [`SurfacePanels::strips`].
    pub strip: usize,
    pub coverage: f64,
    pub u: f64,
    pub v: f64,
    /// Chord fraction of the covered part's load point (1/4 of its chord), for hinge arms.
    pub load_chord_fraction: f64,
    /// The covered part's chordwise extent, fractions of the chord (from the hinge line or
    /// the panel's leading edge to the panel's trailing edge).
    pub chord_fraction: [f64; 2],
    /// Range into [`BasisMatrix::columns`] and [`BasisMatrix::values`].
    pub start: u32,
    pub end: u32,
}

/// `B` in compressed rows, only for panels with coverage > 0.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BasisMatrix {
    pub n_ctrl: usize,
    pub rows: Vec<BasisRow>,
    pub columns: Vec<u32>,
    /// `coverage * N_i(u) N_l(v)`.
    pub values: Vec<f64>,
}

impl BasisMatrix {
    /// Builds `B` of `surface` (a region's spline) on `panels`; errors when no panel is covered.
    pub fn build(surface: &SplineSurface, panels: &SurfacePanels) -> Result<Self, MovableError> {
        let mut basis = BasisMatrix::default();
        basis.build_into(surface, panels);
        if basis.rows.is_empty() {
            return Err(MovableError::EmptyRegion(surface.region));
        }
        Ok(basis)
    }

    /// Rebuilds `self` in place, reusing its allocations (for sweeps over many regions).
    pub fn build_into(&mut self, surface: &SplineSurface, panels: &SurfacePanels) {
        let r = surface.region;
        let hinge = 1.0 - r.c_mov;
        let (p, q) = (surface.knots_u.degree, surface.knots_v.degree);
        let n_u = surface.n_ctrl_u();
        self.n_ctrl = surface.n_ctrl();
        self.rows.clear();
        self.columns.clear();
        self.values.clear();
        let (mut bu, mut bv) = ([0.0; MAX_DEGREE + 1], [0.0; MAX_DEGREE + 1]);
        for (strip_index, strip) in panels.strips.iter().enumerate() {
            let (e0, e1) = (strip.eta[0].max(r.y1), strip.eta[1].min(r.y2));
            if e1 <= e0 {
                continue;
            }
            let span_fraction = (e1 - e0) / (strip.eta[1] - strip.eta[0]);
            let v = (0.5 * (e0 + e1) - r.y1) / (r.y2 - r.y1);
            let iv = surface.knots_v.basis(v, &mut bv);
            for &(panel, [c0, c1]) in strip.panels.iter().rev() {
                if c1 <= hinge {
                    break;
                }
                let f0 = c0.max(hinge);
                let coverage = span_fraction * (c1 - f0) / (c1 - c0);
                let u = ((f0 + 0.75 * (c1 - f0)) - hinge) / r.c_mov;
                let iu = surface.knots_u.basis(u, &mut bu);
                let start = self.columns.len() as u32;
                for (b, nv) in bv[..=q].iter().enumerate() {
                    for (a, nu) in bu[..=p].iter().enumerate() {
                        self.columns.push(((iu + a) + n_u * (iv + b)) as u32);
                        self.values.push(coverage * nu * nv);
                    }
                }
                self.rows.push(BasisRow {
                    panel,
                    strip: strip_index,
                    coverage,
                    u,
                    v,
                    load_chord_fraction: f0 + 0.25 * (c1 - f0),
                    chord_fraction: [f0, c1],
                    start,
                    end: self.columns.len() as u32,
                });
            }
        }
    }

    /// The downwash of each covered row for a control net.
    pub fn row_downwash(&self, net: &[f64]) -> Vec<f64> {
        self.rows
            .iter()
            .map(|row| {
                let range = row.start as usize..row.end as usize;
                self.columns[range.clone()]
                    .iter()
                    .zip(&self.values[range])
                    .map(|(c, v)| v * net[*c as usize])
                    .sum()
            })
            .collect()
    }

    /// `B` on the lattice's panels: `n_panels x n_ctrl`, each column a control point's unit
    /// downwash (the columns the flexible solves and the gust response take).
    pub fn panel_columns(&self, n_panels: usize) -> faer::Mat<f64> {
        let mut w = faer::Mat::<f64>::zeros(n_panels, self.n_ctrl);
        for row in &self.rows {
            for k in row.start as usize..row.end as usize {
                w[(row.panel, self.columns[k] as usize)] += self.values[k];
            }
        }
        w
    }

    /// The rate term of the paper's Eq. 7 on the lattice's panels (`n_panels x n_ctrl`) [m].
    /// A movable's downwash `w(x, t)` is the slope of its camber line, which turns about the
    /// hinge line (where the region starts), so the line is `z(x) = int_hinge^x w dx'` and its
    /// motion adds `(1 / U) dz/dt` to each panel's normalwash: `w_j = B_j u + R_j du/dt / U`.
    /// Column `c` holds `int_hinge^x N_c dx'` at each covered row's collocation point, weighted
    /// by the row's coverage as `B` is: over the covered parts ahead of the row, each at its
    /// own basis value (the lattice's panel-wise rule), and over the row's own part to its
    /// collocation point. For a rigid chordwise movable (its chordwise points alike) it is
    /// `(x - x_hinge) w`: a plain flap's `(x - x_hinge) delta_dot / U`.
    pub fn panel_rate_columns(&self, panels: &SurfacePanels, n_panels: usize) -> faer::Mat<f64> {
        let mut out = faer::Mat::<f64>::zeros(n_panels, self.n_ctrl);
        let mut integral = vec![0.0; self.n_ctrl];
        // The control points acting anywhere ahead of a row in its strip: their integrals
        // reach the row even where their basis is zero there.
        let mut touched: Vec<usize> = Vec::new();
        let mut first = 0;
        while first < self.rows.len() {
            let strip = self.rows[first].strip;
            let end = (first..self.rows.len())
                .find(|&r| self.rows[r].strip != strip)
                .unwrap_or(self.rows.len());
            let chord = panels.strips[strip].chord;
            for &c in &touched {
                integral[c] = 0.0;
            }
            touched.clear();
            // A strip's rows run from the trailing edge forward: the hinge's comes last.
            for row in self.rows[first..end].iter().rev() {
                let length = (row.chord_fraction[1] - row.chord_fraction[0]) * chord;
                let range = row.start as usize..row.end as usize;
                for &c in &touched {
                    out[(row.panel, c)] += row.coverage * integral[c];
                }
                for (&c, &value) in self.columns[range.clone()].iter().zip(&self.values[range]) {
                    let c = c as usize;
                    let basis = value / row.coverage;
                    out[(row.panel, c)] += row.coverage * 0.75 * length * basis;
                    integral[c] += length * basis;
                    if !touched.contains(&c) {
                        touched.push(c);
                    }
                }
            }
            first = end;
        }
        out
    }

    /// `B` as a dense `rows x n_ctrl` table (tests and exports).
    pub fn dense_rows(&self) -> Vec<Vec<f64>> {
        self.rows
            .iter()
            .map(|row| {
                let mut dense = vec![0.0; self.n_ctrl];
                for k in row.start as usize..row.end as usize {
                    dense[self.columns[k] as usize] += self.values[k];
                }
                dense
            })
            .collect()
    }
}
