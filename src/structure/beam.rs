//! The wing's beam model: nodes on the elastic axis, frame elements, the strut, the clamps, and
//! the assembled stiffness and nodal masses.
//!
//! Nodes sit at `eta = i / n_elements` of the structural surface's span (root to tip) on the
//! elastic axis (`elastic_axis` of the local chord aft of the leading edge); a node is added at
//! the strut's `wing_eta` when it is not already one. Element properties are those of the stations
//! interpolated linearly to the element's mid-point. The root node is clamped to the rigid
//! fuselage; so is the strut foot. The strut is a bar (axial stiffness only) from its foot to its
//! attachment point, which is tied to the beam node by a rigid arm. Masses per length are lumped
//! half-and-half to the element end nodes, on the elastic axis; a root node's share goes to the
//! fuselage. In the full model the port beam is the mirror image of the starboard one.

use super::frame::{ElementAxes, FrameProperties, global_stiffness};
use crate::geometry::{Side, Vec3};
use crate::model::{Aircraft, BeamStation, Structure as StructureSpec, Surface};
use faer::Mat;

/// One frame element between two consecutive nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// Node indices within the beam, inboard first.
    pub nodes: [usize; 2],
    pub length: f64,
    pub properties: FrameProperties,
    /// Mass and torsional inertia per length [kg/m, kg m], for the consistent mass matrix.
    pub mass_per_length: f64,
    pub torsion_inertia_per_length: f64,
    /// The sections' centre of gravity aft of the elastic axis [m].
    pub cg_offset: f64,
    pub axes: ElementAxes,
    /// 12 x 12 global-axes stiffness.
    pub stiffness: [[f64; 12]; 12],
}

/// The strut as built: a bar from `foot` to the attachment `node` + `arm`.
#[derive(Debug, Clone, PartialEq)]
pub struct StrutBar {
    pub node: usize,
    pub foot: Vec3,
    /// From the beam node to the attachment point (rigid).
    pub arm: Vec3,
    /// Unit vector from the foot to the attachment point.
    pub direction: Vec3,
    pub length: f64,
    pub ea: f64,
}

/// One wing half's beam.
#[derive(Debug, Clone, PartialEq)]
pub struct Beam {
    pub side: Side,
    /// Node positions on the elastic axis, root first.
    pub nodes: Vec<Vec3>,
    /// Span fraction of each node.
    pub eta: Vec<f64>,
    pub elements: Vec<Element>,
    /// Lumped mass per node [kg].
    pub node_mass: Vec<f64>,
    pub strut: Option<StrutBar>,
    /// Global index of the first DOF of node 1 (node 0, the root, is clamped).
    pub dof_offset: usize,
}

/// The structure of the aircraft: one beam (half model) or two (full model).
#[derive(Debug, Clone)]
pub struct Structure {
    /// Name of the lifting surface the beams carry.
    pub surface: String,
    pub beams: Vec<Beam>,
    pub n_dof: usize,
    /// Assembled stiffness of the free DOFs, symmetric positive definite.
    pub stiffness: Mat<f64>,
    /// The elastic modes' structural damping `g` (the model's `structural_damping_g`).
    pub damping_g: f64,
}

/// DOFs per node.
pub const NODE_DOFS: usize = 6;

impl Beam {
    /// Global DOF index of `component` (0..6) of `node`, or `None` for the clamped root.
    pub fn dof(&self, node: usize, component: usize) -> Option<usize> {
        (node > 0).then(|| self.dof_offset + NODE_DOFS * (node - 1) + component)
    }

    pub fn n_free_dofs(&self) -> usize {
        NODE_DOFS * (self.nodes.len() - 1)
    }

    /// Total beam mass including the root node's share [kg].
    pub fn mass(&self) -> f64 {
        self.node_mass.iter().sum()
    }

    pub fn tip(&self) -> usize {
        self.nodes.len() - 1
    }

    fn build(spec: &StructureSpec, surface: &Surface) -> Self {
        let mut eta: Vec<f64> = (0..=spec.n_elements)
            .map(|i| i as f64 / spec.n_elements as f64)
            .collect();
        if let Some(strut) = &spec.strut
            && eta.iter().all(|e| (e - strut.wing_eta).abs() > 1e-9)
        {
            eta.push(strut.wing_eta);
            eta.sort_by(f64::total_cmp);
        }
        let axis_point = |e: f64| {
            let (le, chord) = surface.planform_at(e);
            Vec3::from(le) + Vec3::new(spec.elastic_axis * chord, 0.0, 0.0)
        };
        let nodes: Vec<Vec3> = eta.iter().map(|&e| axis_point(e)).collect();
        let up = Vec3::new(0.0, 0.0, 1.0);
        let mut node_mass = vec![0.0; nodes.len()];
        let elements = (0..nodes.len() - 1)
            .map(|i| {
                let (a, b) = (nodes[i], nodes[i + 1]);
                let length = (b - a).norm();
                let station = interpolate(&spec.stations, 0.5 * (eta[i] + eta[i + 1]));
                let properties = FrameProperties {
                    ea: station.ea,
                    gj: station.gj,
                    ei_flap: station.ei_flap,
                    ei_chord: station.ei_chord,
                };
                let element_mass = station.mass_per_length * length;
                node_mass[i] += 0.5 * element_mass;
                node_mass[i + 1] += 0.5 * element_mass;
                let axes = ElementAxes::new(a, b, up);
                Element {
                    nodes: [i, i + 1],
                    length,
                    properties,
                    mass_per_length: station.mass_per_length,
                    torsion_inertia_per_length: station.torsion_inertia_per_length,
                    cg_offset: station.cg_offset,
                    axes,
                    stiffness: global_stiffness(length, &properties, &axes),
                }
            })
            .collect();
        let strut = spec.strut.as_ref().map(|s| {
            let node = eta
                .iter()
                .position(|e| (e - s.wing_eta).abs() <= 1e-9)
                .expect("strut node inserted above");
            let (le, chord) = surface.planform_at(s.wing_eta);
            let attachment = Vec3::from(le) + Vec3::new(s.wing_chord_fraction * chord, 0.0, 0.0);
            let foot = Vec3::from(s.foot);
            StrutBar {
                node,
                foot,
                arm: attachment - nodes[node],
                direction: (attachment - foot).normalized(),
                length: (attachment - foot).norm(),
                ea: s.ea,
            }
        });
        Beam {
            side: Side::Right,
            nodes,
            eta,
            elements,
            node_mass,
            strut,
            dof_offset: 0,
        }
    }

    fn mirrored(&self, dof_offset: usize) -> Self {
        let nodes: Vec<Vec3> = self.nodes.iter().map(|n| n.mirrored()).collect();
        let up = Vec3::new(0.0, 0.0, 1.0);
        let elements = self
            .elements
            .iter()
            .map(|e| {
                let axes = ElementAxes::new(nodes[e.nodes[0]], nodes[e.nodes[1]], up);
                Element {
                    axes,
                    stiffness: global_stiffness(e.length, &e.properties, &axes),
                    ..e.clone()
                }
            })
            .collect();
        let strut = self.strut.as_ref().map(|s| StrutBar {
            foot: s.foot.mirrored(),
            arm: s.arm.mirrored(),
            direction: s.direction.mirrored(),
            ..s.clone()
        });
        Beam {
            side: Side::Left,
            nodes,
            elements,
            strut,
            dof_offset,
            ..self.clone()
        }
    }

    /// The strut's axial force (tension positive) for the global displacements `u`.
    pub fn strut_force(&self, u: &[f64]) -> Option<f64> {
        let strut = self.strut.as_ref()?;
        let (translation, rotation) = self.node_motion(strut.node, u);
        let displacement = translation + rotation.cross(strut.arm);
        Some(strut.ea / strut.length * displacement.dot(strut.direction))
    }

    /// Translation and rotation of a node from the global displacement vector.
    pub fn node_motion(&self, node: usize, u: &[f64]) -> (Vec3, Vec3) {
        let get = |c: usize| self.dof(node, c).map_or(0.0, |d| u[d]);
        (
            Vec3::new(get(0), get(1), get(2)),
            Vec3::new(get(3), get(4), get(5)),
        )
    }
}

impl Structure {
    /// The beam of the model's structure: the starboard half, and with `full` the port half too.
    /// `None` when the model has no `[structure]`.
    pub fn new(aircraft: &Aircraft, full: bool) -> Option<Self> {
        let spec = aircraft.structure.as_ref()?;
        let surface = aircraft.surface(&spec.surface)?;
        let right = Beam::build(spec, surface);
        let mut beams = vec![right];
        if full && surface.mirror {
            let offset = beams[0].n_free_dofs();
            beams.push(beams[0].mirrored(offset));
        }
        let n_dof = beams.iter().map(Beam::n_free_dofs).sum();
        let mut stiffness = assemble(&beams, n_dof, |e| e.stiffness);
        for beam in &beams {
            if let Some(strut) = &beam.strut {
                // k e e^T on the attachment point's displacement, which is G u_node with
                // G = [I, -[arm]x]: the point moves by t + theta x arm.
                let k = strut.ea / strut.length;
                let g: Vec<(usize, f64)> = (0..NODE_DOFS)
                    .filter_map(|c| {
                        let dof = beam.dof(strut.node, c)?;
                        let along = if c < 3 {
                            strut.direction.component(c)
                        } else {
                            Vec3::unit(c - 3).cross(strut.arm).dot(strut.direction)
                        };
                        Some((dof, along))
                    })
                    .collect();
                for &(di, gi) in &g {
                    for &(dj, gj) in &g {
                        stiffness[(di, dj)] += k * gi * gj;
                    }
                }
            }
        }
        Some(Self {
            surface: spec.surface.clone(),
            beams,
            n_dof,
            stiffness,
            damping_g: spec.structural_damping_g,
        })
    }

    /// Static displacements under nodal `loads` (global DOF order), by Cholesky; `None` when
    /// the stiffness is not positive definite.
    pub fn solve_static(&self, loads: &[f64]) -> Option<Vec<f64>> {
        use faer::linalg::solvers::Solve;
        let llt = self.stiffness.llt(faer::Side::Lower).ok()?;
        let rhs = Mat::from_fn(self.n_dof, 1, |i, _| loads[i]);
        let u = llt.solve(&rhs);
        Some((0..self.n_dof).map(|i| u[(i, 0)]).collect())
    }

    /// The beam on `side`, if there is one.
    pub fn beam(&self, side: Side) -> Option<&Beam> {
        self.beams.iter().find(|b| b.side == side)
    }

    /// Nodal forces of the inertia load of a unit load factor: `-g m_i` along z at every node.
    pub fn unit_inertia_load(&self) -> Vec<f64> {
        let mut f = vec![0.0; self.n_dof];
        for beam in &self.beams {
            for (node, mass) in beam.node_mass.iter().enumerate() {
                if let Some(dof) = beam.dof(node, 2) {
                    f[dof] -= crate::model::STANDARD_GRAVITY * mass;
                }
            }
        }
        f
    }
}

/// The free DOFs' matrix assembled from one 12 x 12 global-axes matrix per element (the
/// clamped root's rows and columns left out).
pub fn assemble(
    beams: &[Beam],
    n_dof: usize,
    element_matrix: impl Fn(&Element) -> [[f64; 12]; 12],
) -> Mat<f64> {
    let mut out = Mat::zeros(n_dof, n_dof);
    for beam in beams {
        for element in &beam.elements {
            let matrix = element_matrix(element);
            let dofs: Vec<Option<usize>> = element
                .nodes
                .iter()
                .flat_map(|&n| (0..NODE_DOFS).map(move |c| (n, c)))
                .map(|(n, c)| beam.dof(n, c))
                .collect();
            for (i, di) in dofs.iter().enumerate() {
                for (j, dj) in dofs.iter().enumerate() {
                    if let (Some(di), Some(dj)) = (di, dj) {
                        out[(*di, *dj)] += matrix[i][j];
                    }
                }
            }
        }
    }
    out
}

/// Station properties at `eta`, interpolated linearly (the stations span [0, 1]).
fn interpolate(stations: &[BeamStation], eta: f64) -> BeamStation {
    if stations.len() == 1 {
        return stations[0].clone();
    }
    let pair = stations
        .windows(2)
        .find(|p| eta <= p[1].eta)
        .unwrap_or(&stations[stations.len() - 2..]);
    let (a, b) = (&pair[0], &pair[1]);
    let t = ((eta - a.eta) / (b.eta - a.eta)).clamp(0.0, 1.0);
    let mix = |x: f64, y: f64| x + t * (y - x);
    BeamStation {
        eta,
        ei_flap: mix(a.ei_flap, b.ei_flap),
        ei_chord: mix(a.ei_chord, b.ei_chord),
        gj: mix(a.gj, b.gj),
        ea: mix(a.ea, b.ea),
        mass_per_length: mix(a.mass_per_length, b.mass_per_length),
        torsion_inertia_per_length: mix(a.torsion_inertia_per_length, b.torsion_inertia_per_length),
        cg_offset: mix(a.cg_offset, b.cg_offset),
    }
}
