//! `downwash`: continuous B-spline movables on flexible wings.
//!
//! The library behind the `downwash` command. The map of the code (data flow, what each
//! folder owns, the invariants, where each of the paper's equations lives) is `ARCHITECTURE.md`
//! at the repository's top. Layers, lowest first: [`model`]
//! (the aircraft description) and [`geometry`]; [`aero`] (the steady vortex lattice and the
//! doublet lattice) and [`structure`] (beam, strut, spline, modes, section loads);
//! [`aeroelastic`] (flexible operator per flight point); [`trim`] (manoeuvres, trim, limit
//! loads); [`movables`] (B-spline downwash regions, hinge moments, discrete movables);
//! [`gust`] (CS-25 gusts, the modal gust response, sensors, the tuned law); [`flutter`] (the
//! p-k method on any generalised structure and aerodynamic forces); [`optimise`] (HQ, MLA and
//! GLA as exact programs) and [`backend`] (the screening kernels); [`sweep`] (the layout
//! sweeper); [`report`] (plots and output files); [`bench`] (the timed stages of `downwash
//! bench`); and [`cli`] (commands, the only layer that prints). Lower
//! layers never import higher ones.
//!
//! The rigid lift slope of the built-in reference aircraft, half model with images:
//!
//! ```
//! use downwash::aero::{Lattice, SteadyVlm, Symmetry, analysis::lift_slope};
//!
//! let aircraft = downwash::model::reference_aircraft().unwrap();
//! let lattice = Lattice::half(&aircraft).unwrap();
//! assert_eq!(lattice.len(), 920); // 1840 panels on both halves (paper Table 1)
//! let vlm = SteadyVlm::new(&lattice, 0.78, Symmetry::Symmetric).unwrap();
//! let cl_alpha = lift_slope(&aircraft, &lattice, &vlm);
//! // PanelAero's VLM on the same lattice: 7.642731626 per rad.
//! assert!((cl_alpha - 7.642731626).abs() < 1e-8);
//! ```

pub mod aero;
pub mod aeroelastic;
pub mod backend;
pub mod bench;
pub mod cli;
pub mod flutter;
pub mod geometry;
pub mod gust;
pub mod model;
pub mod movables;
pub mod optimise;
pub mod report;
pub mod structure;
pub mod sweep;
pub mod trim;
