//! # curveflow
//!
//! Evolution of closed plane curves by geometric flows with the Lagrangian
//! (flowing-finite-volume) method and tangential redistribution of grid points.
//!
//! A run combines orthogonal choices: the *flow* (normal velocity β), the *tangential
//! velocity* α that keeps the nodes well spread, the *scheme* (time discretisation), and
//! the [`RunOptions`] (Δt, final time, what to save). [`evolve`] is the one time loop; a
//! [`Stepper`] is a flow with its scheme: [`CurvatureStepper`] for β = −ε(x, ν)φ(k) + F(x, ν, t)
//! (today's β = −εk + f with the defaults of [`CurvatureTerm`])
//! (Balažovjech & Mikula 2011, four schemes) and [`SurfaceDiffusionStepper`] for β = −∂s²k
//! (Mikula & Ševčovič 2005), or [`StructurePreservingStepper`] for the same flow with its
//! area kept exactly.
//!
//! ```
//! use curveflow::{evolve, shapes, ConstantForce, CurvatureFlow, CurvatureStepper, Iteration,
//!                 NoObserver, Redistribution, RunOptions, Scheme, TangentialVelocity};
//!
//! // A unit circle shrinking by curvature: the area decreases at exactly 2π.
//! let flow = CurvatureFlow::new(1.0, Box::new(ConstantForce(0.0)));
//! let alpha = TangentialVelocity::Redistribution(Redistribution::with_relaxation(1.0));
//! let mut stepper = CurvatureStepper::new(
//!     &shapes::circle(200, 1.0), flow, alpha, Scheme::HigherOrder, Iteration::default(),
//! )?;
//! let sol = evolve(&mut stepper, &RunOptions::new(1e-3, 0.1), &mut NoObserver)?;
//! let lost = sol.area[0] - sol.area.last().unwrap();
//! assert!((lost - 0.2 * std::f64::consts::PI).abs() < 1e-6);
//! # Ok::<(), curveflow::Error>(())
//! ```

mod anisotropy;
pub mod banded;
mod chan_vese;
mod checkpoint;
mod curve;
pub mod diagnostics;
mod error;
mod evolve;
pub mod flow;
mod force;
pub mod geometry;
mod numeric;
mod raster;
mod redistribution;
mod region;
mod region_statistics;
mod scheme;
pub mod shapes;
mod solution;
mod stationary;
pub mod step_size;
pub mod topology;
mod wind;
mod workspace;

pub use anisotropy::{Anisotropy, Mobility};
pub use chan_vese::{ChanVeseForce, ChanVeseParameters, Polarity};
pub use checkpoint::Checkpoint;
pub use curve::Curve;
pub use error::{Breakdown, Cause, Error, Result};
pub use evolve::{
    evolve, AdaptiveIteration, ConditionPolicy, Control, NoObserver, Observer, RunOptions,
    SavedState, StepControl, StepReport, StepSize, StepView, Stepper,
};
pub use flow::curvature_force::{CurvatureFlow, CurvatureTerm};
pub use flow::structure_preserving::StructurePreservingStepper;
pub use flow::surface_diffusion::{
    PentadiagonalSolver, SurfaceDiffusionOptions, SurfaceDiffusionScheme, SurfaceDiffusionStepper,
};
pub use force::{
    ConstantForce, DrivingForce, GridField, HoleSide, LinearForce, ScalarFieldForce,
    VectorFieldForce,
};
pub use raster::{label_polygons, PolygonRings};
pub use redistribution::{
    tangential_velocity, Averages, Redistribution, SegmentData, TangentialVelocity,
};
pub use region::{BeforeStep, CurvePart, Lineage, MakeStepper, RegionStepper};
pub use region_statistics::RegionStatistics;
pub use scheme::{CrossingPolicy, CurvatureStepper, InitialGuess, Iteration, Scheme};
pub use solution::{Solution, Stats, StopReason};
pub use stationary::{Stationary, StationaryMeasure};
pub use step_size::{Adaptive, AdaptiveState, Rejections};
pub use topology::{EventKind, TopologyEvent, TopologyMode, TopologyOptions};
pub use wind::WindSpread;
