//! The doublet lattice's generalised forces on a modal model's coordinates, as the p-k method
//! takes them ([`super::GeneralisedAero`]).
//!
//! The tables are the gust response's ([`crate::gust::gaf::AeroTables`] of a
//! [`crate::gust::FlightPointTables`]): their first rows are the coordinates' generalised
//! forces ([`crate::gust::response::output_rows`]), and at a reduced frequency `k` on the
//! reference semi-chord `b` the motion's downwash is `slope + i (k / b) heave` per coordinate.
//! Between the tabulated `k` the forces are the same Lagrange cubic the gust response uses;
//! beyond the last one they are the last one's ([`crate::gust::gaf::AeroTables::weights`]
//! clamps), so a sweep whose roots reach past it needs a longer table
//! ([`super::FlutterModel::analyse`] refuses one).

use super::GeneralisedAero;
use crate::gust::gaf::{AeroTables, lagrange_weights};
use faer::{Mat, c64};

/// `Q(k)` of the first `coordinates` rows of `tables` (module docs).
pub struct DlmForces<'a> {
    pub tables: &'a AeroTables,
    pub coordinates: usize,
    /// `c_ref / 2` of the tables' `k` [m].
    pub semi_chord_m: f64,
}

impl GeneralisedAero for DlmForces<'_> {
    fn forces(&self, k: f64) -> Mat<c64> {
        let (slope, heave) = self.tables.motion_with(&self.tables.weights(k));
        let rate = c64::new(0.0, k / self.semi_chord_m);
        let n = self.coordinates;
        Mat::from_fn(n, n, |r, c| slope[(r, c)] + heave[(r, c)] * rate)
    }

    fn semi_chord_m(&self) -> f64 {
        self.semi_chord_m
    }
}

/// The forces of a matched point ([`super::FlutterModel::analyse_matched`]): tables of one set
/// of coordinates and one `k` grid at several Mach numbers, and at each speed the Mach number
/// of the altitude's speed of sound, `U / a`, between them by the Lagrange cubic through the
/// four nearest (as in `k`); a speed outside the tables' Mach numbers takes the nearest end's.
pub struct MatchedDlmForces<'a> {
    /// `(Mach, tables)`, in increasing Mach.
    pub tables: Vec<(f64, &'a AeroTables)>,
    pub coordinates: usize,
    pub semi_chord_m: f64,
    pub speed_of_sound_m_s: f64,
}

impl MatchedDlmForces<'_> {
    fn at_mach(&self, mach: f64, k: f64) -> Mat<c64> {
        let grid: Vec<f64> = self.tables.iter().map(|(m, _)| *m).collect();
        let mut out = Mat::<c64>::zeros(self.coordinates, self.coordinates);
        for (i, w) in lagrange_weights(&grid, mach) {
            let forces = DlmForces {
                tables: self.tables[i].1,
                coordinates: self.coordinates,
                semi_chord_m: self.semi_chord_m,
            }
            .forces(k);
            for c in 0..self.coordinates {
                for r in 0..self.coordinates {
                    out[(r, c)] += forces[(r, c)] * w;
                }
            }
        }
        out
    }
}

impl GeneralisedAero for MatchedDlmForces<'_> {
    /// The lowest Mach number's forces (a matched point's depend on the speed:
    /// [`GeneralisedAero::forces_at`]).
    fn forces(&self, k: f64) -> Mat<c64> {
        self.at_mach(self.tables.first().map_or(0.0, |(m, _)| *m), k)
    }

    fn forces_at(&self, speed_m_s: f64, k: f64) -> Mat<c64> {
        self.at_mach(speed_m_s / self.speed_of_sound_m_s, k)
    }

    fn semi_chord_m(&self) -> f64 {
        self.semi_chord_m
    }
}
