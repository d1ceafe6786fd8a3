//! The flexible wing's structure (DESIGN.md §4, Structure): 3-D Euler-Bernoulli frame elements
//! along the elastic axis, the strut, the clamps to the rigid fuselage, inertia loads, the
//! rigid-arm spline to aerodynamic points, and section loads at monitoring stations.
//!
//! It knows points in space, not panels: the aeroelastic layer decides which aerodynamic points
//! to attach. The horizontal tail and the fuselage are rigid and have no structure here.

pub mod beam;
pub mod dynamics;
pub mod frame;
pub mod sections;
pub mod spline;

pub use beam::{Beam, NODE_DOFS, Structure};
pub use frame::FrameProperties;
pub use sections::{STATIONS_PER_HALF, SectionLoad, SectionLoadOperator, Station};
pub use spline::{Attachment, Coupling};
