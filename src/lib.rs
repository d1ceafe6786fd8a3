//! `downwash`: continuous B-spline movables on flexible wings.
//!
//! The library behind the `downwash` command. Layers, lowest first (DESIGN.md §3): [`model`]
//! (the aircraft description), [`aero`] (steady vortex lattice), and [`cli`] (commands, the only
//! layer that prints). Lower layers never import higher ones.

pub mod aero;
pub mod aeroelastic;
pub mod cli;
pub mod geometry;
pub mod model;
pub mod movables;
pub mod report;
pub mod structure;
pub mod trim;
