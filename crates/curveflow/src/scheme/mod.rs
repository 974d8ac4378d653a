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

use std::ops::Range;

use crate::banded::{CyclicTridiagonal, Tridiagonal, TridiagonalRows, BLOCK_ROWS};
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

/// The cyclic tridiagonal solve of the implicit schemes. Its rows are assembled a block at
/// a time while the solver eliminates (see [`TridiagonalRows`]), so that the three
/// diagonals and two right-hand sides never go through memory: at large n, writing them
/// and reading them back was a fifth of an iteration's traffic.
#[derive(Debug, Clone)]
struct System {
    blocks: [RowBlock; 2],
    solver: CyclicTridiagonal,
}

/// Storage of one block of assembled rows, reused from solve to solve.
#[derive(Debug, Clone)]
struct RowBlock {
    lower: Vec<f64>,
    diag: Vec<f64>,
    upper: Vec<f64>,
}

impl RowBlock {
    fn new() -> Self {
        let z = || vec![0.0; BLOCK_ROWS];
        Self {
            lower: z(),
            diag: z(),
            upper: z(),
        }
    }

    fn rows(&self, len: usize) -> Tridiagonal<'_> {
        Tridiagonal {
            lower: &self.lower[..len],
            diag: &self.diag[..len],
            upper: &self.upper[..len],
        }
    }
}

/// The system `(mass_i/Δt) r_i − (L r)_i = (mass_i/Δt) r^m_i + extra_i`, with L from
/// `implicit`, row by row.
struct Assembly<'a, M, E> {
    eps: f64,
    implicit: &'a Frame,
    mass_over_dt: M,
    x: &'a [f64],
    y: &'a [f64],
    extra: E,
}

impl<M: Fn(usize, usize) -> f64, E: Fn(usize) -> (f64, f64)> Assembly<'_, M, E> {
    /// Row `i` as (lower, diagonal, upper, right-hand side for x, for y); `next` is `i + 1`
    /// taken cyclically.
    #[inline(always)]
    fn row(&self, i: usize, next: usize) -> (f64, f64, f64, f64, f64) {
        let m = (self.mass_over_dt)(i, next);
        let (a, b, c) = self.implicit.operator_row(self.eps, i, next);
        let (ex, ey) = (self.extra)(i);
        (-a, m - b, -c, m * self.x[i] + ex, m * self.y[i] + ey)
    }

    /// Assembles `rows` into `block` and their right-hand sides into `u` and `v`; returns
    /// the first of them that is not strictly diagonally dominant, which is the condition
    /// (3.6)/(3.15) in the form the solver needs. The interior loop has no cyclic index and
    /// no branch, so that it vectorises.
    fn fill(
        &self,
        rows: Range<usize>,
        block: &mut RowBlock,
        u: &mut [f64],
        v: &mut [f64],
    ) -> Option<usize> {
        let (start, n) = (rows.start, self.x.len());
        let len = rows.len();
        let (lower, diag, upper) = (
            &mut block.lower[..len],
            &mut block.diag[..len],
            &mut block.upper[..len],
        );
        let (u, v) = (&mut u[rows.clone()], &mut v[rows.clone()]);
        let mut all_dominant = true;
        let mut put = |k: usize, (l, d, c, bu, bv): (f64, f64, f64, f64, f64)| {
            (lower[k], diag[k], upper[k], u[k], v[k]) = (l, d, c, bu, bv);
            d > l.abs() + c.abs()
        };
        for i in start..rows.end.min(n - 1) {
            all_dominant &= put(i - start, self.row(i, i + 1));
        }
        if rows.end == n {
            all_dominant &= put(n - 1 - start, self.row(n - 1, 0));
        }
        if all_dominant {
            None
        } else {
            (0..len)
                .find(|&k| diag[k] <= lower[k].abs() + upper[k].abs())
                .map(|k| start + k)
        }
    }
}

/// An [`Assembly`] as the solver reads it, recording in `violation` the first row that
/// failed the dominance test.
struct AssembledRows<'a, M, E> {
    assembly: Assembly<'a, M, E>,
    blocks: &'a mut [RowBlock; 2],
    violation: &'a mut Option<usize>,
}

impl<M: Fn(usize, usize) -> f64, E: Fn(usize) -> (f64, f64)> TridiagonalRows
    for AssembledRows<'_, M, E>
{
    fn order(&self) -> usize {
        self.assembly.x.len()
    }

    fn blocks(
        &mut self,
        top: Range<usize>,
        bottom: Range<usize>,
        u: &mut [f64],
        v: &mut [f64],
    ) -> [Tridiagonal<'_>; 2] {
        let (top_len, bottom_len) = (top.len(), bottom.len());
        let [a, b] = &mut *self.blocks;
        for (rows, block) in [(top, &mut *a), (bottom, &mut *b)] {
            if let Some(i) = self.assembly.fill(rows, block, u, v) {
                *self.violation = Some(self.violation.map_or(i, |j| j.min(i)));
            }
        }
        [a.rows(top_len), b.rows(bottom_len)]
    }
}

/// What [`System::solve`] found: the first row violating (3.6)/(3.15), and whether the
/// solve succeeded. The violation is reported first, as the cause of a failed solve.
struct Solved {
    violation: Option<usize>,
    result: std::result::Result<(), Cause>,
}

impl Solved {
    /// Counts or raises the violation as `control` says, then passes on the solve's error
    /// or counts the solve.
    fn check(
        self,
        control: &StepControl,
        dt: f64,
        report: &mut StepReport,
    ) -> std::result::Result<(), Cause> {
        control.check_condition(self.violation, dt, report)?;
        self.result?;
        report.solves += 1;
        Ok(())
    }
}

impl System {
    fn new(n: usize) -> Self {
        Self {
            blocks: [RowBlock::new(), RowBlock::new()],
            solver: CyclicTridiagonal::new(n),
        }
    }

    /// Solves `(mass_i/Δt) r_i − (L r)_i = (mass_i/Δt) r^m_i + extra_i` with L from
    /// `implicit` for `r = (u, v)`; `(x, y)` is r^m.
    fn solve(
        &mut self,
        eps: f64,
        implicit: &Frame,
        mass_over_dt: impl Fn(usize, usize) -> f64,
        (x, y): (&[f64], &[f64]),
        extra: impl Fn(usize) -> (f64, f64),
        (u, v): (&mut [f64], &mut [f64]),
    ) -> Solved {
        let mut violation = None;
        let rows = AssembledRows {
            assembly: Assembly {
                eps,
                implicit,
                mass_over_dt,
                x,
                y,
                extra,
            },
            blocks: &mut self.blocks,
            violation: &mut violation,
        };
        let result = self
            .solver
            .solve2(rows, u, v)
            .map_err(|p| Cause::SingularSystem { row: p.row });
        Solved { violation, result }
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
    /// Iterate r^{m(l)} and its frame; every solve writes its solution into the iterate.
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

    /// Accepts the iterate `(ix, iy)` as r^{m+1} after checking that it is finite and that
    /// no node crossed a neighbour. A crossing shows as a fold: two consecutive segments
    /// pointing (nearly) opposite ways, or a segment of zero length. The test is geometric,
    /// so a rigid rotation by any angle per step (Theorem 3.2) passes it.
    fn commit(&mut self, dt: f64) -> std::result::Result<(), Cause> {
        let (nx, ny) = (&mut self.ix, &mut self.iy);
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
        self.commit(dt)?;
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
