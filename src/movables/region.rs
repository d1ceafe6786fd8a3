//! The movable region (paper Fig. 4, Table 3) and the B-spline surface it carries.
//!
//! A region is given by its spanwise start `y1` and stop `y2` as fractions of the surface's span
//! (root 0 to tip 1), the chord fraction `c_mov` (from the hinge line at `(1 - c_mov) c` to the
//! trailing edge) and the spanwise control-point spacing `dy_cp` in metres. The surface has
//! degree 2 in both directions by default, 4 chordwise control points (what a reflex needs, paper
//! §2.2) and `max(3, round(span / dy_cp) + 1)` spanwise ones, on clamped uniform knots.
//! Local coordinates: `u` chordwise from the hinge line (0) to the trailing edge (1), `v`
//! spanwise from `y1` (0) to `y2` (1). Control point `(i, l)` (i chordwise, l spanwise, from 0)
//! is column `i + n_ctrl_u l` of the basis matrix.

use super::MovableError;
use super::knots::{KnotVector, MAX_DEGREE};
use serde::{Deserialize, Serialize};

/// The most control points in one direction: far more than a lattice can resolve.
pub const MAX_CONTROL_POINTS: usize = 1000;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Region {
    pub y1: f64,
    pub y2: f64,
    pub c_mov: f64,
    pub dy_cp: f64,
}

impl Region {
    /// The paper's region (Table 3): the full trailing edge, 20 % chord, control points 3 m
    /// apart. A sweep's hinge moments are scaled by its `M_beta,max` unless told otherwise.
    pub const PAPER: Region = Region {
        y1: 0.0,
        y2: 1.0,
        c_mov: 0.2,
        dy_cp: 3.0,
    };
}

/// Degrees and the chordwise count of control points.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SurfaceSpec {
    pub degree_u: usize,
    pub degree_v: usize,
    pub n_ctrl_u: usize,
}

impl Default for SurfaceSpec {
    fn default() -> Self {
        Self {
            degree_u: 2,
            degree_v: 2,
            n_ctrl_u: 4,
        }
    }
}

impl std::fmt::Display for Region {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "y1 = {}, y2 = {}, c_mov = {}, dy_cp = {} m",
            self.y1, self.y2, self.c_mov, self.dy_cp
        )
    }
}

impl Region {
    /// Parses `y1=0,y2=1,c_mov=0.2,dy_cp=3` (every key once, any order).
    pub fn parse(text: &str) -> Result<Self, MovableError> {
        let mut values = [None; 4];
        const KEYS: [&str; 4] = ["y1", "y2", "c_mov", "dy_cp"];
        for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let (key, value) = part
                .split_once('=')
                .ok_or_else(|| MovableError::RegionSyntax(part.to_string()))?;
            let index = KEYS
                .iter()
                .position(|k| *k == key.trim())
                .ok_or_else(|| MovableError::RegionKey(key.trim().to_string()))?;
            if values[index].is_some() {
                return Err(MovableError::RegionRepeated(KEYS[index]));
            }
            let number: f64 = value
                .trim()
                .parse()
                .map_err(|_| MovableError::RegionValue {
                    key: KEYS[index],
                    value: value.trim().to_string(),
                })?;
            values[index] = Some(number);
        }
        let get = |i: usize| values[i].ok_or(MovableError::RegionMissing(KEYS[i]));
        let region = Region {
            y1: get(0)?,
            y2: get(1)?,
            c_mov: get(2)?,
            dy_cp: get(3)?,
        };
        region.validate()?;
        Ok(region)
    }

    pub fn validate(&self) -> Result<(), MovableError> {
        let bad = |key: &'static str, value: f64, reason: &'static str| {
            Err(MovableError::Region { key, value, reason })
        };
        for (key, value) in [
            ("y1", self.y1),
            ("y2", self.y2),
            ("c_mov", self.c_mov),
            ("dy_cp", self.dy_cp),
        ] {
            if !value.is_finite() {
                return bad(key, value, "must be a finite number");
            }
        }
        if !(0.0..1.0).contains(&self.y1) {
            return bad("y1", self.y1, "must lie in [0, 1)");
        }
        if !(self.y2 > self.y1 && self.y2 <= 1.0) {
            return bad("y2", self.y2, "must lie in (y1, 1]");
        }
        if !(self.c_mov > 0.0 && self.c_mov < 1.0) {
            return bad("c_mov", self.c_mov, "must lie strictly between 0 and 1");
        }
        if self.dy_cp <= 0.0 {
            return bad("dy_cp", self.dy_cp, "must be positive");
        }
        Ok(())
    }

    /// Spanwise control points for a surface span of `surface_span_m` metres (saturating, so
    /// that an absurd spacing is caught by the cap in [`SplineSurface::new`]).
    pub fn n_ctrl_v(&self, surface_span_m: f64) -> usize {
        let span = (self.y2 - self.y1) * surface_span_m;
        let count = (span / self.dy_cp).round() + 1.0;
        if count >= MAX_CONTROL_POINTS as f64 {
            MAX_CONTROL_POINTS + 1
        } else {
            (count as usize).max(3)
        }
    }
}

/// The B-spline surface of one region on one lifting surface.
#[derive(Debug, Clone, PartialEq)]
pub struct SplineSurface {
    pub region: Region,
    pub knots_u: KnotVector,
    pub knots_v: KnotVector,
}

impl SplineSurface {
    pub fn new(
        region: Region,
        spec: SurfaceSpec,
        surface_span_m: f64,
    ) -> Result<Self, MovableError> {
        region.validate()?;
        let n_ctrl_v = region.n_ctrl_v(surface_span_m);
        for (direction, n) in [("chordwise", spec.n_ctrl_u), ("spanwise", n_ctrl_v)] {
            if n > MAX_CONTROL_POINTS {
                return Err(MovableError::TooManyControlPoints {
                    direction,
                    max: MAX_CONTROL_POINTS,
                });
            }
        }
        for (direction, degree, n) in [
            ("chordwise", spec.degree_u, spec.n_ctrl_u),
            ("spanwise", spec.degree_v, n_ctrl_v),
        ] {
            if degree == 0 || degree > MAX_DEGREE {
                return Err(MovableError::Degree { direction, degree });
            }
            if n < degree + 1 {
                return Err(MovableError::TooFewControlPoints {
                    direction,
                    n,
                    degree,
                });
            }
        }
        Ok(Self {
            region,
            knots_u: KnotVector::clamped_uniform(spec.degree_u, spec.n_ctrl_u),
            knots_v: KnotVector::clamped_uniform(spec.degree_v, n_ctrl_v),
        })
    }

    pub fn n_ctrl_u(&self) -> usize {
        self.knots_u.n_basis()
    }

    pub fn n_ctrl_v(&self) -> usize {
        self.knots_v.n_basis()
    }

    pub fn n_ctrl(&self) -> usize {
        self.n_ctrl_u() * self.n_ctrl_v()
    }

    /// The surface's value at `(u, v)` for a control net (column order of the module docs).
    pub fn evaluate(&self, net: &[f64], u: f64, v: f64) -> f64 {
        let (mut bu, mut bv) = ([0.0; MAX_DEGREE + 1], [0.0; MAX_DEGREE + 1]);
        let iu = self.knots_u.basis(u, &mut bu);
        let iv = self.knots_v.basis(v, &mut bv);
        let n_u = self.n_ctrl_u();
        let mut value = 0.0;
        for (b, nv) in bv[..=self.knots_v.degree].iter().enumerate() {
            for (a, nu) in bu[..=self.knots_u.degree].iter().enumerate() {
                value += nu * nv * net[(iu + a) + n_u * (iv + b)];
            }
        }
        value
    }
}
