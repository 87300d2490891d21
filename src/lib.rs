//! Virtual Decomposition Control for URDF robots.
pub use vdc_dynamics as dynamics;
pub use vdc_graph as graph;
