//! Time discretisations of the curvature–force flow (§3 of Balažovjech & Mikula).
//!
//! [`CurvatureStepper`] owns the state and every buffer; each scheme file implements one
//! step on it. The four schemes differ only in which [`Frame`] enters the mass, the
//! implicit operator and the explicit part:
//!
//! | scheme | mass | implicit | explicit |
//! |---|---|---|---|
//! | explicit (3.1) | H^m | — | L^m r^m + f^m n^m |
//! | semi-implicit (3.4) | H^m | L^m | f^m n^m |
//! | fully implicit (3.7) | H^l | L^l | f^l n^l |
//! | higher-order (3.13) | (H^l + H^m)/2 | L^l | L^m r^m + f^m n^m + f^l n^l |
//!
//! with `H_i = h_i + h_{i+1}` and `l` the semi-implicit iterate of (3.9)–(3.12).

mod explicit;
mod fully_implicit;
mod higher_order;
mod iteration;
mod semi_implicit;

use crate::banded::CyclicTridiagonal;
use crate::error::{Cause, Error, Result};
use crate::evolve::{StepControl, StepReport, Stepper};
use crate::flow::curvature_force::{CurvatureFlow, Frame};
use crate::geometry;
use crate::redistribution::TangentialVelocity;

/// The time discretisation of the curvature–force flow.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scheme {
    /// Forward Euler (3.1)–(3.3).
    Explicit,
    /// Linearly implicit backward Euler (3.4)–(3.5).
    SemiImplicit,
    /// Backward Euler (3.7)–(3.12), solved by semi-implicit iterations.
    FullyImplicit,
    /// The Crank–Nicolson-type scheme (3.13)–(3.14).
    HigherOrder,
}

impl Scheme {
    /// All schemes, in the paper's order.
    pub const ALL: [Scheme; 4] = [
        Self::Explicit,
        Self::SemiImplicit,
        Self::FullyImplicit,
        Self::HigherOrder,
    ];

    /// The name used in the Python API and run files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Explicit => "explicit",
            Self::SemiImplicit => "semi-implicit",
            Self::FullyImplicit => "fully-implicit",
            Self::HigherOrder => "higher-order",
        }
    }

    /// Parses a scheme name; the error lists the valid ones.
    pub fn from_name(name: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|s| s.name() == name)
            .ok_or_else(|| {
                let names: Vec<_> = Self::ALL
                    .iter()
                    .map(|s| format!("\"{}\"", s.name()))
                    .collect();
                Error::Unsupported(format!(
                    "unknown scheme \"{name}\": choose one of {}",
                    names.join(", ")
                ))
            })
    }

    /// Order of accuracy in time the scheme is designed for (a test fits it).
    pub fn order(self) -> u32 {
        match self {
            Self::HigherOrder => 2,
            _ => 1,
        }
    }
}

/// First iterate of the semi-implicit iterations of the iterated schemes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InitialGuess {
    /// `r^{m(0)} = r^m`, as in the paper (used for the reproductions).
    Previous,
    /// Polynomial extrapolation of the last accepted states with the same Δt:
    /// `3 r^m − 3 r^{m−1} + r^{m−2}` (linear after a single such step, `r^m` on the first
    /// step and after a change of Δt). The iterations start closer to their fixed point, so
    /// the length test is met after fewer solves; the accepted state differs from the
    /// paper's only by what the tolerance allows.
    Extrapolate,
}

impl InitialGuess {
    /// The name used in the Python API.
    pub fn name(self) -> &'static str {
        match self {
            Self::Previous => "previous",
            Self::Extrapolate => "extrapolate",
        }
    }

    /// Parses a name.
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "previous" => Ok(Self::Previous),
            "extrapolate" => Ok(Self::Extrapolate),
            _ => Err(Error::Unsupported(format!(
                "unknown initial guess \"{name}\": choose \"previous\" or \"extrapolate\""
            ))),
        }
    }
}

/// Stopping rule of the semi-implicit iterations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Iteration {
    /// Stop once `|L^{m(l)} − L^{m(l+1)}| ≤ tol` (then one more solve, NOTES item 7).
    pub tol: f64,
    /// Most linear solves in one step.
    pub max_iter: usize,
    /// First iterate.
    pub initial_guess: InitialGuess,
}

impl Default for Iteration {
    fn default() -> Self {
        Self {
            tol: 1e-8,
            max_iter: 100,
            initial_guess: InitialGuess::Previous,
        }
    }
}

impl Iteration {
    fn validate(&self) -> Result<()> {
        if !(self.tol.is_finite() && self.tol > 0.0) {
            return Err(Error::InvalidParameter {
                name: "tol",
                value: self.tol,
                allowed: "tol must be finite and > 0",
            });
        }
        if self.max_iter < 2 {
            return Err(Error::InvalidParameter {
                name: "max_iter",
                value: self.max_iter as f64,
                allowed: "max_iter must be at least 2 (the stopping rule needs two solves)",
            });
        }
        Ok(())
    }
}

/// Coefficients and right-hand sides of one cyclic tridiagonal solve.
#[derive(Debug, Clone)]
struct System {
    lower: Vec<f64>,
    diag: Vec<f64>,
    upper: Vec<f64>,
    bx: Vec<f64>,
    by: Vec<f64>,
    solver: CyclicTridiagonal,
}

impl System {
    fn new(n: usize) -> Self {
        Self {
            lower: vec![0.0; n],
            diag: vec![0.0; n],
            upper: vec![0.0; n],
            bx: vec![0.0; n],
            by: vec![0.0; n],
            solver: CyclicTridiagonal::new(n),
        }
    }

    /// Writes `(mass_i/Δt) r_i − (L r)_i` with L from `implicit`, and the right-hand side
    /// `(mass_i/Δt) r^m_i + extra_i`. Returns whether every row is strictly diagonally
    /// dominant, which is the condition (3.6)/(3.15) in the form the solver needs.
    fn assemble(
        &mut self,
        eps: f64,
        implicit: &Frame,
        mass_over_dt: impl Fn(usize, usize) -> f64,
        x: &[f64],
        y: &[f64],
        extra: impl Fn(usize) -> (f64, f64),
    ) -> Option<usize> {
        let n = x.len();
        let mut all_dominant = true;
        for i in 0..n - 1 {
            all_dominant &= self.row(eps, implicit, &mass_over_dt, x, y, &extra, i, i + 1);
        }
        all_dominant &= self.row(eps, implicit, &mass_over_dt, x, y, &extra, n - 1, 0);
        if all_dominant {
            None
        } else {
            (0..n).find(|&i| self.diag[i] <= self.lower[i].abs() + self.upper[i].abs())
        }
    }

    /// Row `i` of [`System::assemble`], and whether it is strictly diagonally dominant;
    /// forced inline so that the interior loop vectorises.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn row(
        &mut self,
        eps: f64,
        implicit: &Frame,
        mass_over_dt: &impl Fn(usize, usize) -> f64,
        x: &[f64],
        y: &[f64],
        extra: &impl Fn(usize) -> (f64, f64),
        i: usize,
        next: usize,
    ) -> bool {
        let m = mass_over_dt(i, next);
        let (a, b, c) = implicit.operator_row(eps, i, next);
        let (lower, diag, upper) = (-a, m - b, -c);
        (self.lower[i], self.diag[i], self.upper[i]) = (lower, diag, upper);
        let (ex, ey) = extra(i);
        self.bx[i] = m * x[i] + ex;
        self.by[i] = m * y[i] + ey;
        diag > lower.abs() + upper.abs()
    }

    fn solve(&mut self) -> std::result::Result<(), Cause> {
        self.solver
            .solve2(
                &self.lower,
                &self.diag,
                &self.upper,
                &mut self.bx,
                &mut self.by,
            )
            .map_err(|p| Cause::SingularSystem { row: p.row })
    }
}

/// Cosine of the sharpest turn between consecutive segments still accepted (about 172°):
/// anything sharper is a fold, the trace of a node overtaking its neighbour.
const FOLD_COSINE: f64 = 0.99;

/// State and workspace of a curvature–force run with one of the four schemes.
pub struct CurvatureStepper {
    flow: CurvatureFlow,
    tangential: TangentialVelocity,
    scheme: Scheme,
    iteration: Iteration,
    /// The accepted state r^m.
    x: Vec<f64>,
    y: Vec<f64>,
    /// Frame of r^m; `None` until evaluated after a commit.
    old: Frame,
    old_valid: bool,
    /// Iterate r^{m(l)} and its frame.
    ix: Vec<f64>,
    iy: Vec<f64>,
    iterate: Frame,
    /// Explicit part of the right-hand side, fixed within a step.
    ex: Vec<f64>,
    ey: Vec<f64>,
    system: System,
    /// r^{m−1}, r^{m−2} and how many accepted steps in a row had the current Δt, for the
    /// extrapolated first iterate.
    px: Vec<f64>,
    py: Vec<f64>,
    ppx: Vec<f64>,
    ppy: Vec<f64>,
    last_dt: Option<f64>,
    same_dt_steps: usize,
    /// Segment lengths of the last linear system (the weights of the papers' norms).
    system_h: Vec<f64>,
    /// The initial length, for the collapse test.
    initial_length: f64,
}

impl CurvatureStepper {
    /// Validates the parameters against the curve and builds the workspace.
    pub fn new(
        curve: &crate::Curve,
        flow: CurvatureFlow,
        tangential: TangentialVelocity,
        scheme: Scheme,
        iteration: Iteration,
    ) -> Result<Self> {
        flow.validate()?;
        iteration.validate()?;
        let n = curve.len();
        tangential.validate(n)?;
        flow.force.check_domain(curve.x(), curve.y())?;
        let z = || vec![0.0; n];
        let mut stepper = Self {
            flow,
            tangential,
            scheme,
            iteration,
            x: curve.x().to_vec(),
            y: curve.y().to_vec(),
            old: Frame::new(n),
            old_valid: false,
            ix: z(),
            iy: z(),
            iterate: Frame::new(n),
            ex: z(),
            ey: z(),
            system: System::new(n),
            px: z(),
            py: z(),
            ppx: z(),
            ppy: z(),
            last_dt: None,
            same_dt_steps: 0,
            system_h: z(),
            initial_length: geometry::length(curve.x(), curve.y()),
        };
        stepper.ensure_old_frame().map_err(|cause| match cause {
            Cause::Force(msg) => Error::Force(msg),
            other => Error::Force(other.to_string()),
        })?;
        Ok(stepper)
    }

    fn ensure_old_frame(&mut self) -> std::result::Result<(), Cause> {
        if !self.old_valid {
            self.old
                .evaluate(&mut self.flow, &self.tangential, &self.x, &self.y)?;
            self.old_valid = true;
        }
        Ok(())
    }

    /// Accepts `(nx, ny)` as r^{m+1} after checking that it is finite and that no node
    /// crossed a neighbour. A crossing shows as a fold: two consecutive segments pointing
    /// (nearly) opposite ways, or a segment of zero length. The test is geometric, so a
    /// rigid rotation by any angle per step (Theorem 3.2) passes it.
    fn commit(&mut self, dt: f64, from_system: bool) -> std::result::Result<(), Cause> {
        let (nx, ny) = if from_system {
            (&mut self.system.bx, &mut self.system.by)
        } else {
            (&mut self.ix, &mut self.iy)
        };
        let n = nx.len();
        let (mut ax, mut ay) = (nx[n - 1] - nx[n - 2], ny[n - 1] - ny[n - 2]);
        let mut j = n - 1;
        for i in 0..n {
            let (bx, by) = (nx[i] - nx[j], ny[i] - ny[j]);
            let dot = ax * bx + ay * by;
            let norms = ((ax * ax + ay * ay) * (bx * bx + by * by)).sqrt();
            // `!(>)` also catches NaN, so this one pass checks finiteness too.
            if !(dot > -FOLD_COSINE * norms && norms > 0.0) {
                return Err(if dot.is_finite() && norms.is_finite() {
                    Cause::NodesCrossed { node: j, next: i }
                } else {
                    Cause::NonFinite
                });
            }
            (ax, ay) = (bx, by);
            j = i;
        }
        std::mem::swap(&mut self.ppx, &mut self.px);
        std::mem::swap(&mut self.ppy, &mut self.py);
        std::mem::swap(&mut self.px, &mut self.x);
        std::mem::swap(&mut self.py, &mut self.y);
        std::mem::swap(&mut self.x, nx);
        std::mem::swap(&mut self.y, ny);
        self.same_dt_steps = if self.continues_with(dt) {
            self.same_dt_steps + 1
        } else {
            1
        };
        self.last_dt = Some(dt);
        self.old_valid = false;
        Ok(())
    }
}

impl CurvatureStepper {
    /// Whether a step of `dt` continues the run of equal steps that extrapolation needs.
    /// The loop's steps are differences of rounded times, so they agree only to round-off.
    fn continues_with(&self, dt: f64) -> bool {
        self.last_dt
            .is_some_and(|last| (last - dt).abs() <= 1e-9 * dt)
    }
}

impl Stepper for CurvatureStepper {
    fn x(&self) -> &[f64] {
        &self.x
    }

    fn y(&self) -> &[f64] {
        &self.y
    }

    fn step(&mut self, dt: f64, control: &StepControl) -> std::result::Result<StepReport, Cause> {
        self.ensure_old_frame()?;
        let report = match self.scheme {
            Scheme::Explicit => explicit::step(self, dt)?,
            Scheme::SemiImplicit => semi_implicit::step(self, dt, control)?,
            Scheme::FullyImplicit => fully_implicit::step(self, dt, control)?,
            Scheme::HigherOrder => higher_order::step(self, dt, control)?,
        };
        self.commit(dt, self.scheme != Scheme::Explicit)?;
        Ok(report)
    }

    fn spacing_ratio(&self) -> f64 {
        let n = self.x.len();
        let mut lo = f64::INFINITY;
        let mut hi = 0.0_f64;
        let mut j = n - 1;
        for i in 0..n {
            let (dx, dy) = (self.x[i] - self.x[j], self.y[i] - self.y[j]);
            let h = (dx * dx + dy * dy).sqrt();
            lo = lo.min(h);
            hi = hi.max(h);
            j = i;
        }
        lo / hi
    }

    /// Vanishes within `dt` when the area is at most what the flow removes in `dt`:
    /// `dA/dt = −2πε + ∫ f ds` for a simple curve, or when the length has fallen to a
    /// round-off fraction of the initial one.
    fn is_collapsing(&self, dt: f64) -> bool {
        let area = geometry::polygon_area(&self.x, &self.y);
        let length = geometry::length(&self.x, &self.y);
        let mean_force = if self.old_valid {
            self.old.mean_force(&self.flow)
        } else {
            self.flow.force.constant().unwrap_or(0.0)
        };
        let loss_rate = 2.0 * std::f64::consts::PI * self.flow.eps - mean_force * length;
        (loss_rate > 0.0 && area <= loss_rate * dt) || length <= 1e-10 * self.initial_length
    }

    fn system_lengths(&self) -> &[f64] {
        &self.system_h
    }
}
