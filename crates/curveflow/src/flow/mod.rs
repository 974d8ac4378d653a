//! Flows: what normal velocity β moves the curve, in its spatial discretisation.

pub mod curvature_force;
pub mod fourth_order;
pub mod structure_preserving;
pub mod surface_diffusion;
