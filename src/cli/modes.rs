//! `downwash modes`: the normal modes of the wing's beam ([`crate::structure::dynamics`]).

use super::{emit, finite_json, int_flag};
use crate::model::{Aircraft, InputError};
use crate::report::modes::{ModeShape, ModesJson, modes_json};
use crate::structure::Structure;
use crate::structure::dynamics::ModesError;
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct ModesArgs {
    /// Aircraft model (TOML).
    pub model: PathBuf,
    /// The wing clamped at its root, instead of the free aircraft's symmetric modes (which need
    /// `[mass] pitch_inertia`).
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

pub fn run(args: &ModesArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    if let Some(path) = &args.out {
        super::output_path(path, "--out")?;
    }
    let count = int_flag("--count", args.count, 1)?;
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
    let explain = |e: ModesError| {
        let (key, value) = match &e {
            ModesError::Stiffness => ("structure", "(stiffness)".to_string()),
            ModesError::NoMass => ("structure", "(mass_per_length)".to_string()),
            ModesError::Solver => ("structure", "(modes)".to_string()),
            ModesError::RollBody { .. } => ("mass.roll_inertia", "(too small)".to_string()),
            ModesError::RigidBody { .. } => (
                "mass",
                aircraft
                    .mass
                    .as_ref()
                    .map_or("(missing)".to_string(), |m| format!("total = {}", m.total)),
            ),
        };
        InputError::new(&file, key, value, e.to_string())
    };
    let shapes: Vec<ModeShape> = if args.clamped {
        structure
            .clamped_modes(count)
            .map_err(explain)?
            .into_iter()
            .map(|m| (m.frequency_hz, None, m.shape))
            .collect()
    } else {
        let mass = aircraft.mass.as_ref().ok_or_else(|| {
            InputError::new(
                &file,
                "mass",
                "(missing)",
                "the free aircraft's modes need [mass] total, cg and pitch_inertia; or give --clamped",
            )
        })?;
        let inertia = mass.pitch_inertia.ok_or_else(|| {
            InputError::new(
                &file,
                "mass.pitch_inertia",
                "(missing)",
                "the free aircraft's modes need the aircraft's pitch inertia about its CG [kg m^2]; or give --clamped",
            )
        })?;
        structure
            .free_modes(mass.total, mass.cg, inertia, count)
            .map_err(explain)?
            .into_iter()
            .map(|m| (m.frequency_hz, Some(m.rigid), m.elastic))
            .collect()
    };
    let json = modes_json(&structure, args.clamped, &shapes);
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
    let what = if json.clamped {
        "of the wing clamped at its root"
    } else {
        "of the free aircraft, symmetric (tip motion relative to the fuselage)"
    };
    let mut text = format!(
        "{} modes {what}, unit generalised mass\n  mode  frequency [Hz]   tip uz [m]   tip ry [rad]   tip uy [m]   plunge [m]   pitch [rad]\n",
        json.modes.len()
    );
    for (i, mode) in json.modes.iter().enumerate() {
        let tip = mode.nodes.last().expect("a beam has a tip");
        let [plunge, pitch] = mode.rigid.map_or(["-".to_string(), "-".to_string()], |r| {
            [format!("{:.3e}", r[0]), format!("{:.3e}", r[1])]
        });
        text.push_str(&format!(
            "  {:>4}  {:>14.4}  {:>11.3e}  {:>13.3e}  {:>11.3e}  {plunge:>11}  {pitch:>12}\n",
            i + 1,
            mode.frequency_hz,
            tip.translation[2],
            tip.rotation[1],
            tip.translation[1]
        ));
    }
    text
}
