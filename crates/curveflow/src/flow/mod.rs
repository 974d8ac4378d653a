//! Flows: what normal velocity β moves the curve, in its spatial discretisation.

pub mod curvature_force;
pub mod fourth_order;
pub mod surface_diffusion;
