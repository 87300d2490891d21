//! URDF loading, spatial algebra and the virtual decomposition.
