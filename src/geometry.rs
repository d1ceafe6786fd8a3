//! Geometry shared by the aerodynamic and structural layers: a small 3-vector (the heavy
//! numerics live in faer matrices) and the side of the aircraft a part lies on.

use serde::{Deserialize, Serialize};

/// Which half of the aircraft a panel or a beam lies on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// Starboard, `y >= 0`: the half that is written in the model and solved in the half model.
    Right,
    /// Port, the mirror image of a mirrored surface.
    Left,
}

impl Side {
    /// +1 on the right, -1 on the left: the parity of antisymmetric quantities.
    pub fn parity(self) -> f64 {
        match self {
            Side::Right => 1.0,
            Side::Left => -1.0,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Side::Right => "right",
            Side::Left => "left",
        }
    }
}
use std::ops::{Add, Mul, Neg, Sub};

#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(from = "[f64; 3]", into = "[f64; 3]")]
pub struct Vec3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Vec3 {
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Self { x, y, z }
    }

    pub fn dot(self, other: Self) -> f64 {
        self.x * other.x + self.y * other.y + self.z * other.z
    }

    pub fn cross(self, other: Self) -> Self {
        Self::new(
            self.y * other.z - self.z * other.y,
            self.z * other.x - self.x * other.z,
            self.x * other.y - self.y * other.x,
        )
    }

    pub fn norm_squared(self) -> f64 {
        self.dot(self)
    }

    pub fn norm(self) -> f64 {
        self.norm_squared().sqrt()
    }

    pub fn normalized(self) -> Self {
        self * (1.0 / self.norm())
    }

    /// Component `axis` (0 x, 1 y, 2 z).
    pub fn component(self, axis: usize) -> f64 {
        [self.x, self.y, self.z][axis]
    }

    /// The unit vector along axis `axis`.
    pub fn unit(axis: usize) -> Self {
        let mut e = [0.0; 3];
        e[axis] = 1.0;
        e.into()
    }

    /// The mirror image about the symmetry plane `y = 0`.
    pub fn mirrored(self) -> Self {
        // `0.0 - y` rather than `-y`: the symmetry plane stays +0.0, never -0.0.
        Self::new(self.x, 0.0 - self.y, self.z)
    }

    /// Prandtl-Glauert stretching: `x / beta`, `y` and `z` unchanged.
    pub fn stretched(self, inverse_beta: f64) -> Self {
        Self::new(self.x * inverse_beta, self.y, self.z)
    }

    /// Linear interpolation `self + t (other - self)`.
    pub fn lerp(self, other: Self, t: f64) -> Self {
        self + (other - self) * t
    }
}

impl From<[f64; 3]> for Vec3 {
    fn from(a: [f64; 3]) -> Self {
        Self::new(a[0], a[1], a[2])
    }
}

impl From<Vec3> for [f64; 3] {
    fn from(v: Vec3) -> Self {
        [v.x, v.y, v.z]
    }
}

impl Add for Vec3 {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl Sub for Vec3 {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl Mul<f64> for Vec3 {
    type Output = Self;
    fn mul(self, s: f64) -> Self {
        Self::new(self.x * s, self.y * s, self.z * s)
    }
}

impl Neg for Vec3 {
    type Output = Self;
    fn neg(self) -> Self {
        Self::new(-self.x, -self.y, -self.z)
    }
}
