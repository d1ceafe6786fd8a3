//! The manoeuvres of the paper's Table 5 (after Pusch et al.) and a steady roll at a given rate.

use serde::Serialize;
use std::fmt;

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Manoeuvre {
    /// M0, level flight: 1 g.
    LevelFlight,
    /// M1a, push-over: -1 g.
    PushOver,
    /// M1b, pull-up: 2.5 g.
    PullUp,
    /// M2a, roll and push: 0 g with the steady roll rate at full aileron.
    RollAndPush,
    /// M2b, roll and pull: 2/3 x 2.5 g with the steady roll rate at full aileron.
    RollAndPull,
    /// A steady roll at the given rate [rad/s] in 1 g flight (aileron unknown).
    SteadyRoll { p_rad_s: f64 },
}

/// How the roll is specified in a manoeuvre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Roll {
    None,
    /// The steady roll rate reached at the reference aileron's full deflection.
    FullAileron,
    Rate(f64),
}

impl Manoeuvre {
    /// The manoeuvres of the limit-load envelope (Table 5).
    pub const TABLE_5: [Manoeuvre; 5] = [
        Manoeuvre::LevelFlight,
        Manoeuvre::PushOver,
        Manoeuvre::PullUp,
        Manoeuvre::RollAndPush,
        Manoeuvre::RollAndPull,
    ];

    /// Parses `M0`, `M1a`, `M1b`, `M2a`, `M2b` or `roll` (with its rate given separately).
    pub fn parse(name: &str, roll_rate_rad_s: Option<f64>) -> Option<Self> {
        Some(match name.to_ascii_lowercase().as_str() {
            "m0" => Self::LevelFlight,
            "m1a" => Self::PushOver,
            "m1b" => Self::PullUp,
            "m2a" => Self::RollAndPush,
            "m2b" => Self::RollAndPull,
            "roll" => Self::SteadyRoll {
                p_rad_s: roll_rate_rad_s?,
            },
            _ => return None,
        })
    }

    pub fn id(&self) -> &'static str {
        match self {
            Self::LevelFlight => "M0",
            Self::PushOver => "M1a",
            Self::PullUp => "M1b",
            Self::RollAndPush => "M2a",
            Self::RollAndPull => "M2b",
            Self::SteadyRoll { .. } => "roll",
        }
    }

    pub fn load_factor(&self) -> f64 {
        match self {
            Self::LevelFlight | Self::SteadyRoll { .. } => 1.0,
            Self::PushOver => -1.0,
            Self::PullUp => 2.5,
            Self::RollAndPush => 0.0,
            Self::RollAndPull => 2.0 / 3.0 * 2.5,
        }
    }

    pub fn roll(&self) -> Roll {
        match self {
            Self::RollAndPush | Self::RollAndPull => Roll::FullAileron,
            Self::SteadyRoll { p_rad_s } => Roll::Rate(*p_rad_s),
            _ => Roll::None,
        }
    }
}

impl fmt::Display for Manoeuvre {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.id())
    }
}
