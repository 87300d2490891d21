//! Virtual Decomposition Control for URDF robots.
//!
//! The library re-exports the two core crates — [`graph`] (URDF loading, spatial algebra, U-matrices,
//! the decomposition graph, kinematics) and [`dynamics`] (rigid-body dynamics in VDC form, inverse and
//! forward dynamics) — and holds the `vdc` command line in [`cli`].

pub mod cli;
pub mod error;
pub mod report;
pub mod scenario;

pub use vdc_dynamics as dynamics;
pub use vdc_graph as graph;
