//! Gust loads (issue 20; DESIGN.md §4b): the CS-25 discrete gusts ([`cs25`]). The response
//! (generalised aerodynamic forces on the modes, the time histories and their envelope) builds
//! on these and on the doublet-lattice method.
//!
//! The layer sits above `model` and below `optimise`; [`cs25`] needs the model alone.

pub mod cs25;
