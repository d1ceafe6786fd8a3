//! The 3-D Euler-Bernoulli frame element: axial, torsion and bending in two planes.
//!
//! Local axes: `e1` along the element from node a to node b, `e3` up (the wing's normal,
//! orthogonalised against `e1`), `e2 = e3 x e1` (forward on the starboard wing). DOFs per node
//! `[u1, u2, u3, th1, th2, th3]`. Bending out of the wing plane (`u3`, `th2`) uses `EI_flap`,
//! bending in the plane (`u2`, `th3`) `EI_chord`, torsion (`th1`) `GJ`, stretching (`u1`) `EA`.
//! With cubic Hermite bending and linear axial/torsion shape functions, nodal loads give the
//! exact Euler-Bernoulli solution (the cantilever closed forms hold to round-off).

use crate::geometry::Vec3;

/// Stiffnesses of one element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameProperties {
    pub ea: f64,
    pub gj: f64,
    pub ei_flap: f64,
    pub ei_chord: f64,
}

/// Orthonormal element axes (rows of the global-to-local rotation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElementAxes {
    pub e1: Vec3,
    pub e2: Vec3,
    pub e3: Vec3,
}

impl ElementAxes {
    /// Axes of an element from `a` to `b` with `up` as the reference for `e3`.
    pub fn new(a: Vec3, b: Vec3, up: Vec3) -> Self {
        let e1 = (b - a).normalized();
        let e3 = (up - e1 * up.dot(e1)).normalized();
        let e2 = e3.cross(e1);
        Self { e1, e2, e3 }
    }

    fn rows(&self) -> [Vec3; 3] {
        [self.e1, self.e2, self.e3]
    }
}

/// 12 x 12 stiffness in local axes, row-major.
pub fn local_stiffness(length: f64, p: &FrameProperties) -> [[f64; 12]; 12] {
    let mut k = [[0.0; 12]; 12];
    let l = length;
    let mut add = |i: usize, j: usize, v: f64| {
        k[i][j] += v;
        if i != j {
            k[j][i] += v;
        }
    };
    // Axial (u1) and torsion (th1): two-node bars.
    for (dof, stiffness) in [(0, p.ea / l), (3, p.gj / l)] {
        add(dof, dof, stiffness);
        add(dof + 6, dof + 6, stiffness);
        add(dof, dof + 6, -stiffness);
    }
    // Bending with deflection `w` and slope dof `th`; `sign` is +1 when th = dw/dx (u2, th3) and
    // -1 when th = -dw/dx (u3, th2), by the right-hand rule.
    for (w, th, ei, sign) in [(1, 5, p.ei_chord, 1.0), (2, 4, p.ei_flap, -1.0)] {
        let c = ei / (l * l * l);
        add(w, w, 12.0 * c);
        add(w + 6, w + 6, 12.0 * c);
        add(w, w + 6, -12.0 * c);
        add(th, th, 4.0 * l * l * c);
        add(th + 6, th + 6, 4.0 * l * l * c);
        add(th, th + 6, 2.0 * l * l * c);
        add(w, th, sign * 6.0 * l * c);
        add(w, th + 6, sign * 6.0 * l * c);
        add(w + 6, th, -sign * 6.0 * l * c);
        add(w + 6, th + 6, -sign * 6.0 * l * c);
    }
    k
}

/// 12 x 12 consistent mass matrix in local axes, row-major, for `mass_per_length` `m`, the
/// torsional inertia per length about the elastic axis `j` and the centre of gravity `e` behind
/// it along `-e2` (aft on the starboard wing): linear shape functions for stretching (`m l / 6 [2 1; 1 2]`) and twist
/// (`j l / 6 [2 1; 1 2]`), the cubic Hermite ones of the stiffness for bending in both planes
/// (`m l / 420 [156 22l 54 -13l; ...]`, Przemieniecki, Theory of Matrix Structural Analysis,
/// 1968, §11), with the slope signs of [`local_stiffness`].
///
/// The offset couples plunge and twist: a twist `th1` moves the centre of gravity at `-e e2` by
/// `-e th1` along `e3`, and the kinetic energy's cross term `-m e u3' th1'` gives `-m e` times the
/// integrals of the Hermite against the linear shape functions (7/20, 3/20; l/20, l/30 for the
/// slopes).
pub fn local_mass(length: f64, m: f64, j: f64, e: f64) -> [[f64; 12]; 12] {
    let mut k = [[0.0; 12]; 12];
    let l = length;
    let mut add = |i: usize, jj: usize, v: f64| {
        k[i][jj] += v;
        if i != jj {
            k[jj][i] += v;
        }
    };
    for (dof, density) in [(0, m), (3, j)] {
        add(dof, dof, density * l / 3.0);
        add(dof + 6, dof + 6, density * l / 3.0);
        add(dof, dof + 6, density * l / 6.0);
    }
    for (w, th, sign) in [(1, 5, 1.0), (2, 4, -1.0)] {
        let c = m * l / 420.0;
        add(w, w, 156.0 * c);
        add(w + 6, w + 6, 156.0 * c);
        add(w, w + 6, 54.0 * c);
        add(th, th, 4.0 * l * l * c);
        add(th + 6, th + 6, 4.0 * l * l * c);
        add(th, th + 6, -3.0 * l * l * c);
        add(w, th, sign * 22.0 * l * c);
        add(w + 6, th + 6, -sign * 22.0 * l * c);
        add(w, th + 6, -sign * 13.0 * l * c);
        add(w + 6, th, sign * 13.0 * l * c);
    }
    // Plunge-twist coupling: rows w = u3 (2, 8) and its slopes th2 (4, 10, th2 = -dw/dx),
    // columns th1 (3, 9).
    let c = -m * e * l;
    let slope = -1.0;
    for (row, [near, far]) in [
        (2, [7.0 / 20.0, 3.0 / 20.0]),
        (8, [3.0 / 20.0, 7.0 / 20.0]),
        (4, [slope * l / 20.0, slope * l / 30.0]),
        (10, [-slope * l / 30.0, -slope * l / 20.0]),
    ] {
        add(row, 3, c * near);
        add(row, 9, c * far);
    }
    k
}

/// 12 x 12 stiffness in global axes: `T^T K_local T` with `T = diag(R, R, R, R)`.
pub fn global_stiffness(length: f64, p: &FrameProperties, axes: &ElementAxes) -> [[f64; 12]; 12] {
    to_global(&local_stiffness(length, p), axes)
}

/// A 12 x 12 element matrix from local to global axes: `T^T A T`.
pub fn to_global(local: &[[f64; 12]; 12], axes: &ElementAxes) -> [[f64; 12]; 12] {
    let rows = axes.rows();
    // t[i][j]: local dof i from global dof j.
    let mut t = [[0.0; 12]; 12];
    for block in 0..4 {
        for (r, row) in rows.iter().enumerate() {
            for c in 0..3 {
                t[3 * block + r][3 * block + c] = row.component(c);
            }
        }
    }
    let mut kt = [[0.0; 12]; 12];
    for i in 0..12 {
        for j in 0..12 {
            kt[i][j] = (0..12).map(|m| local[i][m] * t[m][j]).sum();
        }
    }
    let mut global = [[0.0; 12]; 12];
    for i in 0..12 {
        for j in 0..12 {
            global[i][j] = (0..12).map(|m| t[m][i] * kt[m][j]).sum();
        }
    }
    global
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rigid_body_motions_cost_no_energy() {
        let props = FrameProperties {
            ea: 3.0,
            gj: 5.0,
            ei_flap: 7.0,
            ei_chord: 11.0,
        };
        let (a, b) = (Vec3::new(0.3, 1.0, 0.1), Vec3::new(1.1, 3.0, 0.4));
        let axes = ElementAxes::new(a, b, Vec3::new(0.0, 0.0, 1.0));
        let k = global_stiffness((b - a).norm(), &props, &axes);
        // A small rotation omega about the origin: u = omega x r, theta = omega.
        let omega = Vec3::new(0.2, -0.7, 0.4);
        let mut u = [0.0; 12];
        for (node, r) in [(0, a), (1, b)] {
            let d = omega.cross(r);
            for c in 0..3 {
                u[6 * node + c] = d.component(c) + 0.3 * (c as f64 + 1.0);
                u[6 * node + 3 + c] = omega.component(c);
            }
        }
        for row in &k {
            let f: f64 = row.iter().zip(&u).map(|(k, u)| k * u).sum();
            assert!(f.abs() < 1e-12, "rigid motion produced force {f}");
        }
    }
}
