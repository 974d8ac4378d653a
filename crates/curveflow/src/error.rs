//! Every way a run can fail, as data.
//!
//! Two families: input that cannot describe a run ([`Error`] variants other than
//! [`Error::Breakdown`]) is rejected before any step is taken, by the constructors (of
//! the [`Curve`], the shapes, the fields and the steppers) and by [`evolve`], which
//! checks its [`RunOptions`] first; a run that breaks down numerically returns
//! [`Error::Breakdown`], which keeps the [`Solution`] computed up to the last good step
//! so that nothing already paid for is lost.
//!
//! [`Curve`]: crate::Curve
//! [`evolve`]: crate::evolve()
//! [`RunOptions`]: crate::RunOptions

use crate::solution::Solution;

/// A number as a message shows it: the shortest digits that read back exactly, switching to
/// exponent form outside [1e-4, 1e15), where `f64`'s `Display` would write out hundreds of
/// zeros (`1e-300` as `0.000…0001`).
pub(crate) struct Shown(pub(crate) f64);

impl std::fmt::Display for Shown {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let size = self.0.abs();
        if size == 0.0 || !size.is_finite() || (1e-4..1e15).contains(&size) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

/// Result alias of the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Why curveflow refused the input or stopped a run.
#[derive(Debug, Clone, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The curve has fewer nodes than the discretisation needs.
    #[error("a closed curve needs at least {min} nodes, got {n}: sample the curve more finely")]
    TooFewNodes {
        /// Nodes given.
        n: usize,
        /// Nodes needed.
        min: usize,
    },
    /// The curve has more nodes than any run should allocate.
    #[error(
        "a curve of {n} nodes is more than the {max} curveflow takes: give fewer nodes \
         (Curve.resample(n) resamples a curve)"
    )]
    TooManyNodes {
        /// Nodes given.
        n: usize,
        /// Most nodes allowed.
        max: usize,
    },
    /// A coordinate so large that squared lengths or the area would overflow.
    #[error(
        "node {node} at ({}, {}) is too far out: coordinates beyond ±1e150 overflow when \
         squared; rescale the curve",
        Shown(*.x),
        Shown(*.y)
    )]
    CoordinateTooLarge {
        /// Index of the node.
        node: usize,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
    },
    /// Consecutive nodes so close that the squared segment length underflows.
    #[error(
        "nodes {node} and {next} are only {} apart: below 1e-150 squared lengths underflow; \
         rescale the curve or drop one of the nodes",
        Shown(*.distance)
    )]
    NodesTooClose {
        /// Index of the first node.
        node: usize,
        /// Index of the second one.
        next: usize,
        /// Their distance.
        distance: f64,
    },
    /// A segment too short for surface diffusion, whose time scale is a length to the
    /// fourth power: below 1e-75 it leaves the range of `f64`.
    #[error(
        "nodes {node} and {next} are only {} apart: surface diffusion takes segments of at \
         least 1e-75, since its time scale, a length to the fourth power, underflows below; \
         rescale the curve (x → s·x evolves the same way with t → s⁴·t)",
        Shown(*.distance)
    )]
    SegmentTooShort {
        /// Index of the first node.
        node: usize,
        /// Index of the second one.
        next: usize,
        /// Their distance.
        distance: f64,
    },
    /// A curve too long for surface diffusion: its length to the fourth power, the time
    /// scale of the flow and of its collapse test, overflows above 1e75.
    #[error(
        "the curve is {} long: surface diffusion takes curves of length at most 1e75, since \
         its time scale, the length to the fourth power, overflows above; rescale the curve \
         (x → s·x evolves the same way with t → s⁴·t)",
        Shown(*.length)
    )]
    CurveTooLong {
        /// The polygon's length.
        length: f64,
    },
    /// The x and y coordinate arrays differ in length.
    #[error("x has {nx} values but y has {ny}: give one (x, y) pair per node")]
    LengthMismatch {
        /// Length of x.
        nx: usize,
        /// Length of y.
        ny: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("node {node} has a non-finite coordinate ({}, {}): every coordinate must be a finite number",
        Shown(*.x),
        Shown(*.y))]
    NonFiniteNode {
        /// Index of the node.
        node: usize,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
    },
    /// Two consecutive nodes coincide, so the segment between them has no direction.
    #[error(
        "nodes {node} and {next} coincide at ({}, {}): remove the repeated node \
         (a closed curve must not repeat its first node at the end either)",
        Shown(*.x),
        Shown(*.y)
    )]
    DuplicateNode {
        /// Index of the first node of the zero-length segment.
        node: usize,
        /// Index of the second one.
        next: usize,
        /// Shared x.
        x: f64,
        /// Shared y.
        y: f64,
    },
    /// A numeric parameter is outside its allowed range.
    #[error("{name} = {} is not allowed: {allowed}", Shown(*.value))]
    InvalidParameter {
        /// Parameter name as the user spells it.
        name: &'static str,
        /// Value given.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// Per-node data of the wrong length.
    #[error("{name} has {got} values for a curve of {n} nodes: give one value per node")]
    WrongNodeCount {
        /// What the data is.
        name: &'static str,
        /// Values given.
        got: usize,
        /// Nodes of the curve.
        n: usize,
    },
    /// A flow, scheme or option combination that does not exist.
    #[error("{0}")]
    Unsupported(String),
    /// The grid of a sampled field is unusable.
    #[error("field grid: {0}")]
    FieldGrid(String),
    /// A node of the initial curve lies outside a sampled field.
    #[error(
        "node {node} at ({}, {}) lies outside the field grid [{}, {}] x [{}, {}]: \
         extend the grid so that it covers the curve",
        Shown(*.x),
        Shown(*.y),
        Shown(*.x_min),
        Shown(*.x_max),
        Shown(*.y_min),
        Shown(*.y_max)
    )]
    OutsideField {
        /// Index of the node.
        node: usize,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
        /// Grid extent.
        x_min: f64,
        /// Grid extent.
        x_max: f64,
        /// Grid extent.
        y_min: f64,
        /// Grid extent.
        y_max: f64,
    },
    /// The driving force could not be evaluated on the initial curve.
    #[error("driving force: {0}")]
    Force(String),
    /// An anisotropy whose surface energy or stiffness is not positive in every direction.
    #[error("anisotropy: {0}")]
    Anisotropy(String),
    /// A power law of curvature on a curve that is not convex.
    #[error(
        "the power law |k|^p needs a convex curve, but segment {segment} has curvature {}: \
         start from a convex curve (k > 0 everywhere), or use power = 1",
        Shown(*.curvature)
    )]
    NotConvex {
        /// The segment (between nodes `segment − 1` and `segment`).
        segment: usize,
        /// Its curvature.
        curvature: f64,
    },
    /// A workspace could not be allocated (the memory, or the process's limit on it, is
    /// used up).
    #[error(
        "cannot allocate {bytes} bytes for the run's workspace: not enough memory is free \
         (or the process's limit, ulimit -v, is lower); give fewer nodes (Curve.resample(n)) \
         or free memory"
    )]
    OutOfMemory {
        /// Size of the allocation that failed.
        bytes: usize,
    },
    /// The run broke down; the solution up to the last good step is attached.
    #[error("{}", .0)]
    Breakdown(Box<Breakdown>),
}

/// A numerical breakdown: what happened, when, and everything computed before it.
#[derive(Debug, Clone)]
pub struct Breakdown {
    /// What went wrong.
    pub cause: Cause,
    /// Time of the last good state (the failing step started there).
    pub time: f64,
    /// Number of the step that failed (1-based: step 1 leaves the initial state).
    pub step: usize,
    /// States and diagnostics up to the last good step.
    pub solution: Solution,
}

impl std::fmt::Display for Breakdown {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} in step {} starting at t = {} ({} states saved up to then)",
            self.cause,
            self.step,
            Shown(self.time),
            self.solution.times.len()
        )
    }
}

/// What made a step fail.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Cause {
    /// A coordinate or an intermediate quantity became NaN or infinite, or a coordinate
    /// left ±[`crate::Curve::MAX_COORDINATE`], beyond which squared lengths and the area
    /// overflow.
    #[error(
        "the solution became non-finite (NaN or infinite, or coordinates beyond ±1e150): \
         reduce dt or enable redistribution"
    )]
    NonFinite,
    /// Two neighbouring nodes swapped order or merged.
    #[error("nodes {node} and {next} crossed or merged: reduce dt or enable redistribution")]
    NodesCrossed {
        /// First node of the segment that reversed or vanished.
        node: usize,
        /// Second node.
        next: usize,
    },
    /// The semi-implicit iterations of an implicit scheme did not settle (counted in
    /// linear solves).
    #[error(
        "the iterations did not converge in {iterations} iteration{} (last change {} is above the \
         tolerance): reduce dt, raise the iteration cap max_iter or loosen tol",
        if *.iterations == 1 { "" } else { "s" },
        Shown(*.change)
    )]
    NotConverged {
        /// Iterations made.
        iterations: usize,
        /// Last change of the iterated quantity.
        change: f64,
    },
    /// The Newton iterations of the structure-preserving surface-diffusion scheme did not
    /// settle, from the extrapolated first iterate nor from the old curve.
    #[error(
        "Newton's method did not converge in {iterations} iterations (last relative update {} \
         is above 1e-8): reduce dt",
        Shown(*.change)
    )]
    NewtonNotConverged {
        /// Iterations made, over both starts.
        iterations: usize,
        /// Relative size of the last update.
        change: f64,
    },
    /// Surface diffusion's Gauss–Seidel did not settle within its cap of sweeps.
    #[error(
        "Gauss–Seidel did not converge in {sweeps} sweep{} (last change {} is above its tol): \
         reduce dt, raise max_sweeps, or use the direct solver",
        if *.sweeps == 1 { "" } else { "s" },
        Shown(*.change)
    )]
    SweepsNotConverged {
        /// Sweeps made.
        sweeps: usize,
        /// Largest change of an unknown in the last sweep.
        change: f64,
    },
    /// A linear system had a zero or non-finite pivot.
    #[error("the linear system is singular at row {row}: reduce dt")]
    SingularSystem {
        /// Row of the failing pivot.
        row: usize,
    },
    /// The direct pentadiagonal solver met a system its ordering cannot solve accurately
    /// ([`crate::banded::SolveFailure::BorderCoupling`]).
    #[error(
        "the direct solver cannot solve the linear system accurately: unknown {row} depends on \
         the last two by a factor {} (more than 1e8): reduce dt, or use the Gauss–Seidel solver",
        Shown(*.coupling)
    )]
    InaccurateSolve {
        /// The row where the coupling was found too strong.
        row: usize,
        /// Its coupling to the border unknowns.
        coupling: f64,
    },
    /// The diagonal-dominance condition (3.6)/(3.15) failed and the policy says to stop.
    #[error(
        "the diagonal-dominance condition (3.6)/(3.15) fails at node {node} for dt = {}: reduce dt",
        Shown(*.dt)
    )]
    ConditionViolated {
        /// First failing node.
        node: usize,
        /// Step size of the failing solve.
        dt: f64,
    },
    /// A node left the grid of a sampled field.
    #[error("node {node} at ({}, {}) left the field grid: extend the grid", Shown(*.x), Shown(*.y))]
    OutsideField {
        /// Index of the node.
        node: usize,
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
    },
    /// The driving force failed to evaluate.
    #[error("driving force: {0}")]
    Force(String),
    /// A power law of curvature met a segment that is not convex.
    #[error(
        "the curve lost its convexity, which the power law |k|^p needs: segment {segment} has \
         curvature {}; reduce dt or use power = 1",
        Shown(*.curvature)
    )]
    NotConvex {
        /// The segment (between nodes `segment − 1` and `segment`).
        segment: usize,
        /// Its curvature.
        curvature: f64,
    },
    /// An adaptive run's error estimate stayed above the tolerance down to its smallest step.
    #[error(
        "the error estimate is {} times the tolerance even at dt = {}, the smallest step an \
         adaptive run takes: loosen rtol and atol",
        Shown(*.error),
        Shown(*.dt)
    )]
    StepSizeTooSmall {
        /// The last step tried.
        dt: f64,
        /// Its error estimate over the tolerance.
        error: f64,
    },
    /// An adaptive run's step of a region moved a node further than its contact search can
    /// follow (the step is retried smaller).
    #[error(
        "a node moved {} in one step, more than the {} the contact search of a region can \
         follow: the step is retried smaller",
        Shown(*.moved),
        Shown(*.limit)
    )]
    ContactStepTooLong {
        /// The farthest a node moved.
        moved: f64,
        /// A quarter of the contact distance of the shortest segment.
        limit: f64,
    },
    /// Two parts of a region's boundary still cross after every reconnection allowed was
    /// tried.
    #[error(
        "the boundary crosses itself at ({}, {}) after the topological change that should \
         have resolved it (or, with topology \"keep apart\", two curves went through each \
         other): reduce dt (the fronts moved through each other within one step)",
        Shown(*.x),
        Shown(*.y)
    )]
    UnresolvedContact {
        /// Where.
        x: f64,
        /// Where.
        y: f64,
    },
    /// The grid degenerated (a flow-specific quality measure fell below its threshold).
    #[error("the grid degenerated: {0}")]
    Degenerate(String),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_show_tiny_and_huge_numbers_in_exponent_form() {
        let shown = |v: f64| Shown(v).to_string();
        assert_eq!(shown(0.0), "0");
        assert_eq!(shown(-0.25), "-0.25");
        assert_eq!(shown(1e-4), "0.0001");
        assert_eq!(shown(3.5e-5), "3.5e-5");
        assert_eq!(shown(1e-300), "1e-300");
        assert_eq!(shown(123456.789), "123456.789");
        assert_eq!(shown(-2e15), "-2e15");
        assert_eq!(shown(f64::NAN), "NaN");
        assert_eq!(shown(f64::NEG_INFINITY), "-inf");
        let duplicate = Error::DuplicateNode {
            node: 0,
            next: 1,
            x: 3.5e-104,
            y: 0.0,
        };
        assert!(duplicate
            .to_string()
            .starts_with("nodes 0 and 1 coincide at (3.5e-104, 0): "));
    }

    #[test]
    fn newton_says_what_to_change() {
        let cause = Cause::NewtonNotConverged {
            iterations: 60,
            change: 3.5e-5,
        };
        assert_eq!(
            cause.to_string(),
            "Newton's method did not converge in 60 iterations (last relative update 3.5e-5 is \
             above 1e-8): reduce dt"
        );
    }

    #[test]
    fn an_inaccurate_solve_is_not_called_singular() {
        let cause = Cause::InaccurateSolve {
            row: 61,
            coupling: 2.66e8,
        };
        assert_eq!(
            cause.to_string(),
            "the direct solver cannot solve the linear system accurately: unknown 61 depends on \
             the last two by a factor 266000000 (more than 1e8): reduce dt, or use the \
             Gauss–Seidel solver"
        );
    }
}
