//! `downwash modes`: the normal modes of the wing's beam ([`crate::structure::dynamics`]).

use super::{emit, finite_json, int_flag};
use crate::model::{Aircraft, InputError};
use crate::structure::Structure;
use crate::structure::dynamics::ModesError;
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct ModesArgs {
    /// Aircraft model (TOML).
    pub model: PathBuf,
    /// The wing clamped at its root (the free aircraft's modes need the fuselage's mass and
    /// inertia, which the model does not have yet: this flag is required for now).
    #[arg(long)]
    pub clamped: bool,
    /// How many modes, lowest first.
    #[arg(long, default_value_t = 10, allow_negative_numbers = true)]
    pub count: i64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Write to this file instead of standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Serialize)]
struct ModesJson {
    clamped: bool,
    frequencies_hz: Vec<f64>,
    modes: Vec<ModeJson>,
}

#[derive(Serialize)]
struct ModeJson {
    frequency_hz: f64,
    /// Starboard beam nodes, root first: `[ux, uy, uz]` [m] and `[rx, ry, rz]` [rad] for unit
    /// generalised mass.
    nodes: Vec<NodeJson>,
}

#[derive(Serialize)]
struct NodeJson {
    eta: f64,
    position_m: [f64; 3],
    translation: [f64; 3],
    rotation: [f64; 3],
}

pub fn run(args: &ModesArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    if let Some(path) = &args.out {
        super::output_path(path, "--out")?;
    }
    let count = int_flag("--count", args.count, 1)?;
    if !args.clamped {
        return Err(InputError::flag(
            "--clamped",
            "(missing)",
            "only the wing clamped at its root has modes so far (the free aircraft needs the fuselage's mass and inertia): give --clamped",
        )
        .into());
    }
    let file = args.model.display().to_string();
    let aircraft = Aircraft::from_file(&args.model)?;
    let structure = Structure::new(&aircraft, false).ok_or_else(|| {
        InputError::new(
            &file,
            "structure",
            "(missing)",
            "the model has no [structure]: no beam, no modes",
        )
    })?;
    let modes = structure.clamped_modes(count).map_err(|e| {
        let value = match e {
            ModesError::Stiffness => "(stiffness)",
            ModesError::NoMass => "(mass_per_length)",
            ModesError::Solver => "(modes)",
        };
        InputError::new(&file, "structure", value, e.to_string())
    })?;
    let beam = &structure.beams[0];
    let json = ModesJson {
        clamped: true,
        frequencies_hz: modes.iter().map(|m| m.frequency_hz).collect(),
        modes: modes
            .iter()
            .map(|m| ModeJson {
                frequency_hz: m.frequency_hz,
                nodes: (0..beam.nodes.len())
                    .map(|node| {
                        let (t, r) = beam.node_motion(node, &m.shape);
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
    };
    let text = if args.json {
        let mut text = finite_json(&json, "modes")?;
        text.push('\n');
        text
    } else {
        table(&json)
    };
    emit(args.out.as_ref(), "--out", &text, out)
}

/// One line per mode: its frequency and where its tip moves most.
fn table(json: &ModesJson) -> String {
    let mut text = format!(
        "{} modes of the wing clamped at its root (unit generalised mass)\n  mode  frequency [Hz]   tip uz [m]   tip ry [rad]   tip uy [m]\n",
        json.modes.len()
    );
    for (i, mode) in json.modes.iter().enumerate() {
        let tip = mode.nodes.last().expect("a beam has a tip");
        text.push_str(&format!(
            "  {:>4}  {:>14.4}  {:>11.3e}  {:>13.3e}  {:>11.3e}\n",
            i + 1,
            mode.frequency_hz,
            tip.translation[2],
            tip.rotation[1],
            tip.translation[1]
        ));
    }
    text
}
