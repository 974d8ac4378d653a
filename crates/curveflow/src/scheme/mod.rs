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

use crate::banded::{CyclicTridiagonal, RowBlocks, Tridiagonal, TridiagonalRows, BLOCK_ROWS};
use crate::checkpoint::Checkpoint;
use crate::error::{Cause, Error, Result};
use crate::evolve::{StepControl, StepReport, Stepper};
use crate::flow::curvature_force::{
    dual_length, force_term, operator_coefficients, CurvatureFlow, Frame, NodeValues,
};
use crate::geometry;
use crate::redistribution::TangentialVelocity;
use crate::workspace;
use crate::Curve;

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
    /// the length test is met after fewer solves (2.18 a step against 3.85 in the Table 4.14
    /// gold run); the accepted state differs from the paper's only by what the tolerance
    /// allows. The default.
    ///
    /// Its state is the stepper's own: the accepted r^{m−1}, r^{m−2} and the number of
    /// consecutive accepted steps of the current Δt (a refused step changes none of them).
    /// A new stepper, as a run restarted from a saved state makes, starts from r^m again.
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

/// What a step does when two neighbouring nodes have overtaken each other: a fold in the
/// polygon, two consecutive segments pointing (nearly) opposite ways.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CrossingPolicy {
    /// Stop with [`Cause::NodesCrossed`] (the default): a folded polygon no longer
    /// describes the curve, and what follows is the scheme's noise.
    Raise,
    /// Accept the step and go on. The papers' codes had no such check: the n = 160 rows of
    /// Tables 4.1/4.2 are the errors at T of the explicit run that went unstable, folds and
    /// all, and this reproduces them. Merged nodes and non-finite values still stop the run.
    Ignore,
}

impl CrossingPolicy {
    /// The name used in the Python API.
    pub fn name(self) -> &'static str {
        match self {
            Self::Raise => "raise",
            Self::Ignore => "ignore",
        }
    }

    /// Parses a name; the error lists the valid ones.
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "raise" => Ok(Self::Raise),
            "ignore" => Ok(Self::Ignore),
            _ => Err(Error::Unsupported(format!(
                "unknown crossing policy \"{name}\": choose \"raise\" or \"ignore\""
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
            initial_guess: InitialGuess::Extrapolate,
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

/// The system `(m_i/Δt) r_i − (L r)_i = (m_i/Δt) r^m_i + e_i` of an implicit step, row by
/// row: `m_i = H_i/2` and `e_i = f_i n_i` from the implicit frame (L's frame), or for the
/// higher-order scheme `m_i = (H^m_i + H_i)/4` and `e_i = (L^m r^m + f^m n^m)_i + f_i n_i`
/// with the explicit half. The force term is made here from the nodes of the implicit
/// frame ([`force_term`]), not read from stored arrays.
///
/// Everything is held as slices and handed to [`assemble_rows`] as its arguments: that is
/// what tells the compiler that the rows it writes overlap none of its inputs. Read
/// through the frames and closures instead, it guarded every block with some 500
/// instructions of run-time overlap checks, 5 % of an iteration at n = 100.
struct Assembly<'a> {
    dt: f64,
    /// The implicit frame: lengths, their reciprocals, α, the force and the coefficient of
    /// the curvature term.
    h: &'a [f64],
    inv_h: &'a [f64],
    alpha: &'a [f64],
    force: NodeValues<'a>,
    coefficient: NodeValues<'a>,
    /// The nodes the implicit frame was made of.
    px: &'a [f64],
    py: &'a [f64],
    /// r^m.
    x: &'a [f64],
    y: &'a [f64],
    explicit: Option<ExplicitHalf<'a>>,
}

/// The explicit half of the higher-order scheme: the old frame's lengths, averaged into the
/// mass, and `L^m r^m + f^m n^m`, added to the right-hand side.
struct ExplicitHalf<'a> {
    h: &'a [f64],
    vx: &'a [f64],
    vy: &'a [f64],
}

impl<'a> Assembly<'a> {
    /// The rows with L, f and the mass from `implicit`, made of the nodes
    /// `implicit_nodes`, and r^m = `(x, y)`.
    fn new(
        dt: f64,
        implicit: &'a Frame,
        (px, py): (&'a [f64], &'a [f64]),
        (x, y): (&'a [f64], &'a [f64]),
    ) -> Self {
        Self {
            dt,
            h: &implicit.h,
            inv_h: implicit.inv_h(),
            alpha: &implicit.alpha,
            force: implicit.force(),
            coefficient: implicit.coefficient(),
            px,
            py,
            x,
            y,
            explicit: None,
        }
    }

    /// The same rows with the higher-order scheme's explicit half.
    fn with_explicit_half(self, old: &'a Frame, (vx, vy): (&'a [f64], &'a [f64])) -> Self {
        Self {
            explicit: Some(ExplicitHalf { h: &old.h, vx, vy }),
            ..self
        }
    }

    /// Assembles `rows` into `block` and their right-hand sides into `u` and `v`; returns
    /// the first of them that is not strictly diagonally dominant, which is the condition
    /// (3.6)/(3.15) in the form the solver needs. All but the first and the last row of
    /// the curve go to [`assemble_rows`] as one run of slices without a cyclic index, so
    /// that its loop vectorises; rows 0 and n − 1, whose neighbours wrap around, are made
    /// on their own.
    fn fill(
        &self,
        rows: Range<usize>,
        block: &mut RowBlock,
        u: &mut [f64],
        v: &mut [f64],
    ) -> Option<usize> {
        let (start, n) = (rows.start, self.x.len());
        let len = rows.len();
        let first = start.max(1);
        let run = first..rows.end.min(n - 1).max(first);
        let local = run.start - start..run.end - start;
        let out = [
            &mut block.lower[local.clone()],
            &mut block.diag[local.clone()],
            &mut block.upper[local],
            &mut u[run.clone()],
            &mut v[run.clone()],
        ];
        let mut all_dominant = match &self.explicit {
            Some(e) => self.assemble::<true>(run, out, [e.h, e.vx, e.vy]),
            None => self.assemble::<false>(run, out, [self.h, self.x, self.y]),
        };
        let cyclic = [(0, n - 1, 1), (n - 1, n - 2, 0)];
        for (i, prev, next) in cyclic.into_iter().filter(|&(i, ..)| rows.contains(&i)) {
            let k = i - start;
            let row = match &self.explicit {
                None => system_row::<false>(self.at(i, prev, next), RowInputs::default(), self.dt),
                Some(e) => system_row::<true>(self.at(i, prev, next), e.at(i, next), self.dt),
            };
            [block.lower[k], block.diag[k], block.upper[k], u[i], v[i]] = row;
            all_dominant &= dominant(row[0], row[1], row[2]);
        }
        if all_dominant {
            None
        } else {
            (0..len)
                .find(|&k| !dominant(block.lower[k], block.diag[k], block.upper[k]))
                .map(|k| start + k)
        }
    }

    /// [`assemble_rows`] on `run` into `out` (lower, diagonal, upper, right-hand sides),
    /// with the explicit half's lengths and velocity (any slices without `EXPLICIT_HALF`).
    fn assemble<const EXPLICIT_HALF: bool>(
        &self,
        run: Range<usize>,
        out: [&mut [f64]; 5],
        [old_h, vx, vy]: [&[f64]; 3],
    ) -> bool {
        // The segments the run reads: its own and the right neighbour of its last; the
        // nodes of the implicit frame: its own and one either side.
        let segments = run.start..run.end + 1;
        let nodes = run.start - 1..run.end + 1;
        let rows = RowSlices {
            h: &self.h[segments.clone()],
            inv_h: &self.inv_h[segments.clone()],
            alpha: &self.alpha[run.clone()],
            px: &self.px[nodes.clone()],
            py: &self.py[nodes],
            x: &self.x[run.clone()],
            y: &self.y[run.clone()],
            old_h: &old_h[segments],
            vx: &vx[run.clone()],
            vy: &vy[run.clone()],
        };
        let [lower, diag, upper, u, v] = out;
        let dt = self.dt;
        // Each output a parameter of its own (not one array of them), so that the compiler
        // keeps knowing that they overlap nothing.
        match (self.force, self.coefficient) {
            (NodeValues::Constant(f), NodeValues::Constant(c)) => {
                assemble_rows::<EXPLICIT_HALF, f64, f64>(lower, diag, upper, u, v, rows, f, c, dt)
            }
            (NodeValues::Values(f), NodeValues::Constant(c)) => {
                let f = &f[run];
                assemble_rows::<EXPLICIT_HALF, &[f64], f64>(
                    lower, diag, upper, u, v, rows, f, c, dt,
                )
            }
            (NodeValues::Constant(f), NodeValues::Values(c)) => {
                let c = &c[run];
                assemble_rows::<EXPLICIT_HALF, f64, &[f64]>(
                    lower, diag, upper, u, v, rows, f, c, dt,
                )
            }
            (NodeValues::Values(f), NodeValues::Values(c)) => {
                let (f, c) = (&f[run.clone()], &c[run]);
                assemble_rows::<EXPLICIT_HALF, &[f64], &[f64]>(
                    lower, diag, upper, u, v, rows, f, c, dt,
                )
            }
        }
    }

    /// The arrays indexed like the rows that [`Assembly::fill`] reads (for the solver to
    /// load ahead, see [`RowBlocks::inputs`]), as a list and its length.
    fn inputs(&self) -> ([&'a [f64]; INPUTS], usize) {
        // The semi-implicit scheme's implicit frame is that of r^m.
        let own_nodes = !std::ptr::eq(self.px, self.x);
        let values = |v: NodeValues<'a>| match v {
            NodeValues::Values(f) => Some(f),
            NodeValues::Constant(_) => None,
        };
        let (force, coefficient) = (values(self.force), values(self.coefficient));
        let explicit = self.explicit.as_ref();
        let candidates = [
            Some(self.h),
            Some(self.inv_h),
            Some(self.alpha),
            Some(self.x),
            Some(self.y),
            own_nodes.then_some(self.px),
            own_nodes.then_some(self.py),
            force,
            coefficient,
            explicit.map(|e| e.h),
            explicit.map(|e| e.vx),
            explicit.map(|e| e.vy),
        ];
        let (mut list, mut count) = ([self.h; INPUTS], 0);
        for input in candidates.into_iter().flatten() {
            list[count] = input;
            count += 1;
        }
        (list, count)
    }

    /// What row `i` takes from the implicit frame and r^m; `prev` and `next` are its
    /// neighbours, taken cyclically.
    #[inline(always)]
    fn at(&self, i: usize, prev: usize, next: usize) -> RowInputs {
        RowInputs {
            h: [self.h[i], self.h[next]],
            inv_h: [self.inv_h[i], self.inv_h[next]],
            alpha: self.alpha[i],
            coefficient: self.coefficient.at(i),
            f: force_term(
                self.force.at(i),
                (self.px[prev], self.py[prev]),
                (self.px[next], self.py[next]),
            )
            .into(),
            r: [self.x[i], self.y[i]],
        }
    }
}

/// Most arrays an [`Assembly`] reads per row.
const INPUTS: usize = 12;

/// Whether a row is strictly diagonally dominant.
#[inline(always)]
fn dominant(lower: f64, diag: f64, upper: f64) -> bool {
    diag > lower.abs() + upper.abs()
}

impl ExplicitHalf<'_> {
    /// What row `i` takes from the explicit half: the old lengths and `L^m r^m + f^m n^m`.
    #[inline(always)]
    fn at(&self, i: usize, next: usize) -> RowInputs {
        RowInputs {
            h: [self.h[i], self.h[next]],
            f: [self.vx[i], self.vy[i]],
            ..RowInputs::default()
        }
    }
}

/// The values one row of the system is made of: the lengths and reciprocals of the
/// segments either side of the node, α, the coefficient of the curvature term, a
/// force-like term added to the right-hand side, and the node.
#[derive(Debug, Clone, Copy, Default)]
struct RowInputs {
    h: [f64; 2],
    inv_h: [f64; 2],
    alpha: f64,
    coefficient: f64,
    f: [f64; 2],
    r: [f64; 2],
}

/// A row as (lower, diagonal, upper, right-hand side for x, for y), from the implicit
/// frame's `own` inputs and, with `EXPLICIT_HALF`, the explicit half's (only its `h` and
/// `f` are read): the single definition [`assemble_rows`] and the cyclic rows share.
#[inline(always)]
fn system_row<const EXPLICIT_HALF: bool>(own: RowInputs, explicit: RowInputs, dt: f64) -> [f64; 5] {
    let dual = dual_length(own.h[0], own.h[1]);
    let (mass, ex, ey) = if EXPLICIT_HALF {
        let mean = dual_length(explicit.h[0], explicit.h[1]) + dual;
        (
            0.5 * mean / dt,
            explicit.f[0] + own.f[0],
            explicit.f[1] + own.f[1],
        )
    } else {
        (0.5 * dual / dt, own.f[0], own.f[1])
    };
    let (a, b, c) = operator_coefficients(own.coefficient, own.inv_h[0], own.inv_h[1], own.alpha);
    [-a, mass - b, -c, mass * own.r[0] + ex, mass * own.r[1] + ey]
}

/// The inputs of a run of consecutive rows of [`assemble_rows`]: `h`, `inv_h` and
/// `old_h` hold one segment more than there are rows (each row also takes its right
/// neighbour), the implicit frame's nodes `px`, `py` one node either side (its force term
/// takes both neighbours), the rest one value per row. Without the explicit half `old_h`,
/// `vx` and `vy` are not read (the caller passes any slices of the right lengths).
struct RowSlices<'a> {
    h: &'a [f64],
    inv_h: &'a [f64],
    alpha: &'a [f64],
    px: &'a [f64],
    py: &'a [f64],
    x: &'a [f64],
    y: &'a [f64],
    old_h: &'a [f64],
    vx: &'a [f64],
    vy: &'a [f64],
}

/// A quantity of [`assemble_rows`]' rows (the driving force, the curvature term's
/// coefficient): a constant, or a value per row; one monomorphised loop each, so that a
/// constant is not read from memory.
trait RowValues: Copy {
    /// The first `m` values (a slice is cut so that the loop knows its bounds).
    fn first(self, m: usize) -> Self;
    /// The value of row `k`.
    fn at(self, k: usize) -> f64;
}

impl RowValues for f64 {
    #[inline(always)]
    fn first(self, _: usize) -> Self {
        self
    }

    #[inline(always)]
    fn at(self, _: usize) -> f64 {
        self
    }
}

impl RowValues for &[f64] {
    #[inline(always)]
    fn first(self, m: usize) -> Self {
        &self[..m]
    }

    #[inline(always)]
    fn at(self, k: usize) -> f64 {
        self[k]
    }
}

/// Rows `k` of the system into `lower`, `diag`, `upper` and the right-hand sides into `u`,
/// `v`, for a run of consecutive rows from `rows`, the force `force`
/// and the curvature term's coefficient `coefficient`. With `EXPLICIT_HALF` the mass
/// averages `old_h`'s duals in and the right-hand side adds `vx`, `vy`. Returns whether
/// every row is strictly diagonally dominant.
///
/// Not inlined, so that its slice parameters keep the compiler's knowledge that they do
/// not overlap (see [`Assembly`]).
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn assemble_rows<const EXPLICIT_HALF: bool, F: RowValues, C: RowValues>(
    lower: &mut [f64],
    diag: &mut [f64],
    upper: &mut [f64],
    u: &mut [f64],
    v: &mut [f64],
    rows: RowSlices<'_>,
    force: F,
    coefficient: C,
    dt: f64,
) -> bool {
    let m = lower.len();
    let (diag, upper, u, v) = (&mut diag[..m], &mut upper[..m], &mut u[..m], &mut v[..m]);
    let (h, inv_h, alpha) = (&rows.h[..m + 1], &rows.inv_h[..m + 1], &rows.alpha[..m]);
    let (px, py, x, y) = (
        &rows.px[..m + 2],
        &rows.py[..m + 2],
        &rows.x[..m],
        &rows.y[..m],
    );
    let (force, coefficient) = (force.first(m), coefficient.first(m));
    let (old_h, vx, vy) = if EXPLICIT_HALF {
        (&rows.old_h[..m + 1], &rows.vx[..m], &rows.vy[..m])
    } else {
        (h, x, y)
    };
    let mut all_dominant = true;
    for k in 0..m {
        let own = RowInputs {
            h: [h[k], h[k + 1]],
            inv_h: [inv_h[k], inv_h[k + 1]],
            alpha: alpha[k],
            coefficient: coefficient.at(k),
            f: force_term(force.at(k), (px[k], py[k]), (px[k + 2], py[k + 2])).into(),
            r: [x[k], y[k]],
        };
        let explicit = RowInputs {
            h: [old_h[k], old_h[k + 1]],
            f: [vx[k], vy[k]],
            ..RowInputs::default()
        };
        let row = system_row::<EXPLICIT_HALF>(own, explicit, dt);
        [lower[k], diag[k], upper[k], u[k], v[k]] = row;
        all_dominant &= dominant(row[0], row[1], row[2]);
    }
    all_dominant
}

/// An [`Assembly`] as the solver reads it, with its inputs for the solver to load ahead,
/// recording in `violation` the first row that failed the dominance test.
struct AssembledRows<'a> {
    assembly: Assembly<'a>,
    inputs: ([&'a [f64]; INPUTS], usize),
    blocks: &'a mut [RowBlock; 2],
    violation: &'a mut Option<usize>,
}

impl TridiagonalRows for AssembledRows<'_> {
    fn order(&self) -> usize {
        self.assembly.x.len()
    }

    fn blocks(
        &mut self,
        top: Range<usize>,
        bottom: Range<usize>,
        u: &mut [f64],
        v: &mut [f64],
    ) -> RowBlocks<'_> {
        let (top_len, bottom_len) = (top.len(), bottom.len());
        let [a, b] = &mut *self.blocks;
        for (rows, block) in [(top, &mut *a), (bottom, &mut *b)] {
            if let Some(i) = self.assembly.fill(rows, block, u, v) {
                *self.violation = Some(self.violation.map_or(i, |j| j.min(i)));
            }
        }
        let (inputs, count) = &self.inputs;
        RowBlocks {
            top: a.rows(top_len),
            bottom: b.rows(bottom_len),
            inputs: &inputs[..*count],
        }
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
    fn new(n: usize) -> Result<Self> {
        Ok(Self {
            blocks: [RowBlock::new(), RowBlock::new()],
            solver: CyclicTridiagonal::new(n)?,
        })
    }

    /// Solves the system `assembly` describes for `r = (u, v)`.
    fn solve(&mut self, assembly: Assembly<'_>, (u, v): (&mut [f64], &mut [f64])) -> Solved {
        let mut violation = None;
        let rows = AssembledRows {
            inputs: assembly.inputs(),
            assembly,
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
    crossing: CrossingPolicy,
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
    /// Where the iterated schemes solve, swapped with the iterate after each solve: the
    /// system's force term is made from the nodes of the iterate while it is solved.
    jx: Vec<f64>,
    jy: Vec<f64>,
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
    /// The initial length and rotation index, for the collapse test.
    initial_length: f64,
    rotation_index: i64,
    /// Polygon length and signed area of r^m, for the collapse test and the area law's
    /// check of a step; made when a step is committed.
    length: f64,
    area: f64,
    /// Time of r^m, which a time-dependent force sees: the sum of the steps taken.
    time: f64,
}

impl CurvatureStepper {
    /// Validates the parameters against the curve and builds the workspace.
    pub fn new(
        curve: &Curve,
        flow: CurvatureFlow,
        tangential: TangentialVelocity,
        scheme: Scheme,
        iteration: Iteration,
    ) -> Result<Self> {
        flow.validate()?;
        iteration.validate()?;
        let n = curve.len();
        tangential.validate(n)?;
        flow.check_domain(curve.x(), curve.y())?;
        let z = || workspace::zeros(n);
        let mut stepper = Self {
            flow,
            tangential,
            scheme,
            iteration,
            crossing: CrossingPolicy::Raise,
            x: workspace::copied(curve.x())?,
            y: workspace::copied(curve.y())?,
            old: Frame::new(n)?,
            old_valid: false,
            ix: z()?,
            iy: z()?,
            iterate: Frame::new(n)?,
            jx: z()?,
            jy: z()?,
            ex: z()?,
            ey: z()?,
            system: System::new(n)?,
            px: z()?,
            py: z()?,
            ppx: z()?,
            ppy: z()?,
            last_dt: None,
            same_dt_steps: 0,
            system_h: z()?,
            initial_length: geometry::length(curve.x(), curve.y()),
            rotation_index: geometry::rotation_index(curve.x(), curve.y()),
            length: geometry::length(curve.x(), curve.y()),
            area: geometry::polygon_area(curve.x(), curve.y()),
            time: 0.0,
        };
        // A force that cannot be evaluated on the initial curve is bad input. Any other
        // failure is numerical: the first step meets it again and reports a breakdown
        // with the initial state kept.
        match stepper.ensure_old_frame() {
            Err(Cause::Force(msg)) => return Err(Error::Force(msg)),
            Err(Cause::NotConvex { segment, curvature }) => {
                return Err(Error::NotConvex { segment, curvature })
            }
            _ => {}
        }
        Ok(stepper)
    }

    /// The stepper with `policy` for crossed nodes (made with [`CrossingPolicy::Raise`]).
    pub fn with_crossing(self, policy: CrossingPolicy) -> Self {
        Self {
            crossing: policy,
            ..self
        }
    }

    fn ensure_old_frame(&mut self) -> std::result::Result<(), Cause> {
        if !self.old_valid {
            self.old.time = self.time;
            self.old
                .evaluate(&mut self.flow, &self.tangential, &self.x, &self.y)?;
            self.old_valid = true;
        }
        Ok(())
    }

    /// Accepts the iterate `(ix, iy)` as r^{m+1} after checking that it is finite and
    /// within ±[`Curve::MAX_COORDINATE`] (as every curve is: a huge force took a unit
    /// circle to 6e300 in one step, whose area overflowed to NaN), that
    /// no node crossed a neighbour and that it kept the area the area law leaves it
    /// ([`Self::check_area_law`]). A crossing shows as a fold: two consecutive segments
    /// pointing (nearly) opposite ways, or a segment of zero length. The test is geometric,
    /// so a rigid rotation by any angle per step (Theorem 3.2) passes it.
    fn commit(&mut self, dt: f64) -> std::result::Result<(), Cause> {
        self.check_iterate()?;
        let area = geometry::polygon_area(&self.ix, &self.iy);
        self.check_area_law(area, dt)?;
        self.length = geometry::length(&self.ix, &self.iy);
        self.area = area;
        std::mem::swap(&mut self.ppx, &mut self.px);
        std::mem::swap(&mut self.ppy, &mut self.py);
        std::mem::swap(&mut self.px, &mut self.x);
        std::mem::swap(&mut self.py, &mut self.y);
        std::mem::swap(&mut self.x, &mut self.ix);
        std::mem::swap(&mut self.y, &mut self.iy);
        self.same_dt_steps = if self.continues_with(dt) {
            self.same_dt_steps + 1
        } else {
            1
        };
        self.last_dt = Some(dt);
        self.time += dt;
        self.old_valid = false;
        self.prepare_collapse_test();
        Ok(())
    }

    /// Checks the iterate `(ix, iy)`: finite, within the coordinate bound, no fold and
    /// no merged nodes (see [`Self::commit`]).
    fn check_iterate(&self) -> std::result::Result<(), Cause> {
        let (nx, ny) = (&self.ix, &self.iy);
        let n = nx.len();
        // Under `Ignore` no turn is too sharp: only merged nodes and non-finite values stop.
        let fold_cosine = match self.crossing {
            CrossingPolicy::Raise => FOLD_COSINE,
            CrossingPolicy::Ignore => f64::INFINITY,
        };
        let (mut ax, mut ay) = (nx[n - 1] - nx[n - 2], ny[n - 1] - ny[n - 2]);
        let mut a = (ax * ax + ay * ay).sqrt();
        let mut j = n - 1;
        for i in 0..n {
            let (bx, by) = (nx[i] - nx[j], ny[i] - ny[j]);
            let b = (bx * bx + by * by).sqrt();
            let dot = ax * bx + ay * by;
            // The product of the two lengths, not the root of the product of their squares:
            // h⁴ underflows to 0 below h ~ 1e-81 (and overflows above 1e77), and every
            // segment of a curve that small read as merged nodes.
            let norms = a * b;
            // `!(<=)` and `!(>)` also catch NaN, so this one pass checks finiteness too.
            let within = nx[i].abs().max(ny[i].abs()) <= Curve::MAX_COORDINATE;
            if !(within && dot > -fold_cosine * norms && norms > 0.0 && dot.is_finite()) {
                return Err(if within && dot.is_finite() && norms.is_finite() {
                    Cause::NodesCrossed { node: j, next: i }
                } else {
                    Cause::NonFinite
                });
            }
            (ax, ay, a) = (bx, by, b);
            j = i;
        }
        Ok(())
    }
}

impl CurvatureStepper {
    /// The least and the greatest rate `−dA/dt = 2πIε − ∫ f ds` at which the flow may
    /// remove r^m's signed area, for rotation index I (`∫ k ds = 2πI`); `∫ f ds` is taken
    /// as the mean force at the nodes times the length, give or take the mean's round-off
    /// ([`Frame::mean_force`]), and as 0 for a varying force whose values at r^m are not
    /// yet known. The collapse test takes the least, so that a loss made of round-off never
    /// declares the curve gone; the area-law check the greatest, so that it only refuses
    /// a step whose area loss no reading of the force explains.
    fn area_loss_rates(&self) -> (f64, f64) {
        let (mean_force, rounding) = if self.old_valid {
            self.old.mean_force(&self.flow)
        } else {
            (self.flow.force.constant().unwrap_or(0.0), 0.0)
        };
        let curvature = match self.flow.uniform_coefficient() {
            Some(eps) => 2.0 * std::f64::consts::PI * self.rotation_index as f64 * eps,
            None => self.old.curvature_rate().unwrap_or(0.0),
        };
        (
            curvature - (mean_force + rounding) * self.length,
            curvature - (mean_force - rounding) * self.length,
        )
    }

    /// With a coefficient that is not uniform the curvature term's rate of area loss,
    /// `∫ a k ds`, is known only from a frame of r^m: this makes that frame now, for the
    /// collapse test before the next step (which then uses it). A failure is left to the
    /// step, which meets it again.
    fn prepare_collapse_test(&mut self) {
        if self.flow.uniform_coefficient().is_none() {
            let _ = self.ensure_old_frame();
        }
    }

    /// Refuses an iterate that has all but vanished (signed area `new_area`) where the
    /// area law leaves r^m more than half its area after `dt`.
    ///
    /// The iterated schemes' fixed point can be a spurious one: with Δt a fifth to a
    /// third of the extinction time, the iterations settled on a point (a length of 2e-12
    /// for a curve of length 9), which the collapse test then took for the curve's
    /// extinction, at a fifth of its lifetime. The check is deliberately coarse (a
    /// thousandth of the area left), so that the schemes' own time error at large Δt,
    /// which removed up to 40 % more area than the law, never trips it. A curve without
    /// area (a figure-eight) has no law to hold it to.
    fn check_area_law(&self, new_area: f64, dt: f64) -> std::result::Result<(), Cause> {
        let (area, length) = (self.area, self.length);
        let loss = self.area_loss_rates().1 * dt;
        if area <= 0.0 || geometry::area_vanishes(length, area) || 2.0 * loss >= area {
            return Ok(());
        }
        if new_area.abs() <= 1e-3 * area {
            return Err(Cause::Degenerate(format!(
                "the step shrank the curve to (almost) nothing, area {new_area:.3e}, where \
                 the area law leaves about {:.3e}: the iterations settled on a spurious \
                 solution; reduce dt",
                area - loss
            )));
        }
        Ok(())
    }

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
        self.iterate.time = self.time + dt;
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

    /// Vanishes within `dt` when the signed area is at most what the flow removes in `dt`
    /// (the area law `dA/dt = −2πIε + ∫ f ds`, I the rotation index), or when the length
    /// has fallen to a round-off fraction of the initial one. A figure-eight (I = 0)
    /// starts with zero area and loses none, so only its length can tell.
    fn is_collapsing(&self, dt: f64) -> bool {
        let loss_rate = self.area_loss_rates().0;
        (loss_rate > 0.0 && self.area <= loss_rate * dt)
            || self.length <= 1e-10 * self.initial_length
    }

    fn system_lengths(&self) -> &[f64] {
        &self.system_h
    }

    fn order(&self) -> u32 {
        self.scheme.order()
    }

    /// The three first-order schemes. Their extrapolation `T₃₂ = 2 r_{Δt/4 ×4} − r_{Δt/2 ×2}`
    /// is second order and, on the linear modes `r' = λr` (λ ≤ 0) the flow damps, stable:
    /// forward Euler's becomes `2(1 + z/4)⁴ − (1 + z/2)²` (`z = λΔt`), bounded by 1 for
    /// `−4 ≤ z ≤ 0`, and that of the semi-implicit and the fully implicit step (backward
    /// Euler on such a mode), `2/(1 − z/4)⁴ − 1/(1 − z/2)²`, lies between −0.016 and 1 for
    /// every `z ≤ 0` and tends to 0 as `z → −∞`, so the stiff staircase modes of a traced
    /// contour stay damped. The higher-order scheme does not extrapolate: its amplification
    /// tends to −1 as `z → −∞`, and its extrapolation `(4R(z/2)² − R(z))/3` to 5/3, which
    /// would amplify those modes.
    fn extrapolates(&self) -> bool {
        self.scheme.order() == 1
    }

    /// The nodes are checked as a step's are (finite, no fold, no merged nodes); the time
    /// and the history of accepted steps stay those of the last quarter step.
    fn accept_extrapolation(&mut self, x: &[f64], y: &[f64]) -> std::result::Result<(), Cause> {
        debug_assert!(self.extrapolates());
        self.ix.copy_from_slice(x);
        self.iy.copy_from_slice(y);
        self.check_iterate()?;
        self.length = geometry::length(&self.ix, &self.iy);
        self.area = geometry::polygon_area(&self.ix, &self.iy);
        std::mem::swap(&mut self.x, &mut self.ix);
        std::mem::swap(&mut self.y, &mut self.iy);
        self.old_valid = false;
        self.prepare_collapse_test();
        Ok(())
    }

    /// The fastest normal velocity is about `ε max|k| + |f|` (a varying force counts as 0
    /// here: the first step's error estimate corrects for it).
    fn time_to_move(&self, distance: f64) -> Option<f64> {
        let (k_max, _) = geometry::max_curvature_and_shortest_segment(&self.x, &self.y);
        let speed = self.flow.eps * k_max + self.flow.force.constant().unwrap_or(0.0).abs();
        (speed > 0.0).then(|| distance / speed)
    }

    /// The nodes and the two states before them (the extrapolated first iterate's), how
    /// many equal steps led here, and what the collapse and area-law tests keep. The frame
    /// of r^m is not kept: every step makes it again from the nodes.
    fn checkpoint(&self) -> Checkpoint {
        let mut checkpoint = Checkpoint::default();
        self.save_into(&mut checkpoint);
        checkpoint
    }

    fn save_into(&self, into: &mut Checkpoint) {
        into.rewrite(self.scheme.name())
            .array("x", &self.x)
            .array("y", &self.y)
            .array("px", &self.px)
            .array("py", &self.py)
            .array("ppx", &self.ppx)
            .array("ppy", &self.ppy)
            .array("system_h", &self.system_h)
            .optional("last_dt", self.last_dt)
            .number("same_dt_steps", self.same_dt_steps as f64)
            .number("initial_length", self.initial_length)
            .number("rotation_index", self.rotation_index as f64)
            .number("length", self.length)
            .number("area", self.area)
            .number("time", self.time);
    }

    fn restore(&mut self, checkpoint: &Checkpoint) -> Result<()> {
        checkpoint.expect_kind(self.scheme.name())?;
        checkpoint.read_arrays([
            ("x", &mut self.x),
            ("y", &mut self.y),
            ("px", &mut self.px),
            ("py", &mut self.py),
            ("ppx", &mut self.ppx),
            ("ppy", &mut self.ppy),
            ("system_h", &mut self.system_h),
        ])?;
        self.last_dt = checkpoint.read_optional("last_dt")?;
        self.same_dt_steps = checkpoint.read_number("same_dt_steps")? as usize;
        self.initial_length = checkpoint.read_number("initial_length")?;
        self.rotation_index = checkpoint.read_number("rotation_index")? as i64;
        self.length = checkpoint.read_number("length")?;
        self.area = checkpoint.read_number("area")?;
        // A checkpoint written before forces could depend on time has none: it was at a
        // time no force of its run could see.
        self.time = checkpoint.read_number("time").unwrap_or(0.0);
        self.old_valid = false;
        self.prepare_collapse_test();
        Ok(())
    }

    fn renew_frame(&mut self) -> std::result::Result<(), Cause> {
        self.old_valid = false;
        self.ensure_old_frame()
    }
}
