//! What `downwash modes` prints as JSON: the normal modes of the wing's beam
//! ([`crate::structure::dynamics`]), each with the motion of every starboard node.

use crate::structure::Structure;
use serde::Serialize;

#[derive(Serialize)]
pub struct ModesJson {
    pub clamped: bool,
    pub frequencies_hz: Vec<f64>,
    pub modes: Vec<ModeJson>,
}

#[derive(Serialize)]
pub struct ModeJson {
    pub frequency_hz: f64,
    /// The free aircraft's `[plunge m, pitch rad]` of the fuselage (absent when clamped).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rigid: Option<[f64; 2]>,
    /// Starboard beam nodes, root first: `[ux, uy, uz]` [m] and `[rx, ry, rz]` [rad] for unit
    /// generalised mass; for the free aircraft, relative to the fuselage.
    pub nodes: Vec<NodeJson>,
}

#[derive(Serialize)]
pub struct NodeJson {
    pub eta: f64,
    pub position_m: [f64; 3],
    pub translation: [f64; 3],
    pub rotation: [f64; 3],
}

/// A mode: its frequency [Hz], the fuselage's `[plunge, pitch]` if free, its shape.
pub type ModeShape = (f64, Option<[f64; 2]>, Vec<f64>);

/// The modes of `structure`'s first beam, node by node.
pub fn modes_json(structure: &Structure, clamped: bool, shapes: &[ModeShape]) -> ModesJson {
    let beam = &structure.beams[0];
    ModesJson {
        clamped,
        frequencies_hz: shapes.iter().map(|m| m.0).collect(),
        modes: shapes
            .iter()
            .map(|(frequency_hz, rigid, shape)| ModeJson {
                frequency_hz: *frequency_hz,
                rigid: *rigid,
                nodes: (0..beam.nodes.len())
                    .map(|node| {
                        let (t, r) = beam.node_motion(node, shape);
                        let p = beam.nodes[node];
                        NodeJson {
                            eta: beam.eta[node],
                            position_m: [p.x, p.y, p.z],
                            translation: [t.x, t.y, t.z],
                            rotation: [r.x, r.y, r.z],
                        }
                    })
                    .collect(),
            })
            .collect(),
    }
}
