//! Surface diffusion of curves, β = −∂s²k along the inner normal, by the tangentially
//! stabilised Lagrangian scheme of Mikula & Ševčovič (2005), §4.
//!
//! The scheme evolves four quantities side by side, each on its own grid: per flowing
//! finite volume `i` (segment `i`, from node `i−1` to node `i`) the local length
//! `r_i = exp η_i`, the curvature `k_i` and the tangent angle `ν_i`; per node the
//! position `x_i`. Dual volumes around node `i` have length `q_i = (r_i + r_{i+1})/2`.
//! One step, in the order of NOTES item 1:
//!
//! 1. α from the discrete (4.1) with the old `r, k, β, η` ([`tangential_velocity`]; β is
//!    the scheme's own `β_i = −(1/r_i)((k_{i+1}−k_i)/q_i − (k_i−k_{i−1})/q_{i−1})`);
//! 2. η from the discrete (4.4): explicit for ε2 = 0, a cyclic tridiagonal system
//!    otherwise; then `r = exp η` — never reset from the polygon (NOTES item 2);
//! 3. the pentadiagonal k-system (with the corrected `b_i`, NOTES item 3);
//! 4. the ν-system, with the period shift 2π·I (NOTES item 5);
//! 5. the x-system, one pentadiagonal matrix for both coordinates (NOTES item 4 fix).
//!
//! Every fourth-order part is [`fourth_order_operator`] with the appropriate weights;
//! the systems add mass, advection and reaction terms to its five diagonals.

use std::f64::consts::PI;

use crate::banded::{
    Bands, CyclicPentadiagonal, CyclicTridiagonal, GaussSeidel, GaussSeidelFailure,
    PentadiagonalMatrix, SingularPivot,
};
use crate::curve::Curve;
use crate::error::{Cause, Error, Result};
use crate::evolve::{StepControl, StepReport, Stepper};
use crate::redistribution::{tangential_velocity, Averages, Redistribution, SegmentData};
use crate::{geometry, numeric};

/// Smallest `min r / max r` a step may produce before the run is declared broken down.
///
/// The fourth-order coefficients scale like `1/r³`, so at this ratio they already span
/// nine orders of magnitude along the curve and the local time scales `r⁴` twelve: the
/// grid no longer resolves the curve. Healthy runs stay far above it (the paper's
/// unredistributed ellipse bottoms out at 0.21, Table 5.1).
pub const MIN_SPACING_RATIO: f64 = 1e-3;

/// How the pentadiagonal systems are solved.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum PentadiagonalSolver {
    /// Banded elimination ([`CyclicPentadiagonal`]): exact to round-off and faster.
    #[default]
    Direct,
    /// The paper's Gauss–Seidel, started from the previous time level and stopped once a
    /// sweep changes no unknown by more than `tol`.
    GaussSeidel {
        /// Max-norm increment of the final sweep (the paper's TOL = 1e-10).
        tol: f64,
        /// Most sweeps per system before the step fails.
        max_sweeps: u32,
    },
}

impl PentadiagonalSolver {
    /// Gauss–Seidel with the paper's TOL = 1e-10 and [`GaussSeidel::default`]'s cap.
    pub fn paper_gauss_seidel() -> Self {
        let gs = GaussSeidel::default();
        Self::GaussSeidel {
            tol: gs.tol,
            max_sweeps: gs.max_sweeps,
        }
    }
}

/// Parameters of a surface-diffusion run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceDiffusionOptions {
    /// Weights of the tangential velocity (4.1); β in it is the inner-normal `−∂s²k`.
    pub redistribution: Redistribution,
    /// Solver of the pentadiagonal systems.
    pub solver: PentadiagonalSolver,
}

impl Default for SurfaceDiffusionOptions {
    /// Asymptotically uniform redistribution ε1 = 1, κ1 = 1 (the AU column of Table 5.4,
    /// the paper's recommendation) and the direct solver.
    fn default() -> Self {
        Self {
            redistribution: Redistribution::with_relaxation(1.0),
            solver: PentadiagonalSolver::Direct,
        }
    }
}

/// Writes the five diagonals of `Δ diag(mass) Δ`, where
/// `(Δu)_i = weight_i (u_{i+1} − u_i) − weight_{i−1} (u_i − u_{i−1})` (cyclic): the
/// fourth-order part of every system of the scheme, multiplied by its control length.
///
/// With `weight_i = 1/q_i` and `mass_i = 1/r_i` it is `r_i ∂s⁴` on the finite volumes
/// (the k- and ν-systems); with `weight_i = 1/r_{i+1}` and `mass_i = 1/q_i` it is
/// `q_i ∂s⁴` on the dual volumes (the x-system). The operator is symmetric — bit for bit,
/// by the order of the products — and its rows sum to zero up to round-off. The diagonal
/// is assembled from its positive terms rather than as minus the off-diagonal sum, which
/// would cancel.
pub fn fourth_order_operator(weight: &[f64], mass: &[f64], m: &mut PentadiagonalMatrix) {
    let n = weight.len();
    assert_eq!(m.len(), n, "sizes differ");
    let [a, b, c, d, e] = m.bands_mut();
    for_each_fourth_order_row!(weight, mass, |i, row, _neighbours| {
        [a[i], b[i], c[i], d[i], e[i]] = row;
    });
}

/// Row `i` of [`fourth_order_operator`] from `weight[i−2..=i+1]` and `mass[i−1..=i+1]`.
#[inline(always)]
fn fourth_order_row([wmm, wm, w, wp]: [f64; 4], [mm, mi, mp]: [f64; 3]) -> [f64; 5] {
    [
        (wm * wmm) * mm,
        -wm * (mm * (wm + wmm) + mi * (wm + w)),
        w * w * mp + mi * (w + wm) * (w + wm) + wm * wm * mm,
        -w * (mp * (w + wp) + mi * (w + wm)),
        (w * wp) * mp,
    ]
}

/// Runs `body` for every row `i` of [`fourth_order_operator`] with `row` bound to its
/// five diagonals and `neighbours` to `[i − 1, i + 1]` (cyclic), so that a system adds its own terms and stores the row in the same
/// pass (one pass over the matrix instead of two; it counts once the arrays leave the
/// cache). The rows without wrapped neighbours come in one branch-free loop, which
/// vectorises, then the three that wrap. A macro rather than a function taking a
/// closure: the body is pasted into both loops, where a closure called from two places
/// was not inlined and the loops stopped vectorising.
macro_rules! for_each_fourth_order_row {
    ($weight:expr, $mass:expr, |$i:ident, $row:ident, $neighbours:pat_param| $body:block) => {{
        let (weight, mass): (&[f64], &[f64]) = ($weight, $mass);
        let n = weight.len();
        assert!(n >= 4 && mass.len() == n, "sizes differ");
        let (weight, mass) = (&weight[..n], &mass[..n]);
        for $i in 2..n - 1 {
            let $row = fourth_order_row(
                [weight[$i - 2], weight[$i - 1], weight[$i], weight[$i + 1]],
                [mass[$i - 1], mass[$i], mass[$i + 1]],
            );
            let $neighbours: [usize; 2] = [$i - 1, $i + 1];
            $body
        }
        for $i in [0, 1, n - 1] {
            let at = |offset: usize| ($i + n + offset - 2) % n;
            let $row = fourth_order_row(
                [weight[at(0)], weight[at(1)], weight[$i], weight[at(3)]],
                [mass[at(1)], mass[$i], mass[at(3)]],
            );
            let $neighbours: [usize; 2] = [at(1), at(3)];
            $body
        }
    }};
}
use for_each_fourth_order_row;

/// State and workspace of a surface-diffusion run (β = −∂s²k), Mikula & Ševčovič 2005.
///
/// # Initial quantities (NOTES item 6; the paper defers to another paper)
///
/// From the polygon: `r_i = |x_i − x_{i−1}|`, `η_i = ln r_i`; the signed turning angles
/// `φ_i = atan2(h_{i−1} × h_i, h_{i−1} · h_i)` between consecutive segments; the tangent
/// angle `ν_0 = atan2` of segment 0 and `ν_i = ν_{i−1} + φ_i` (unwrapped); the rotation
/// index `I = Σφ_i / 2π` (rounded; the sum is a multiple of 2π up to round-off); and
/// `k_i = (ν_{i+1} − ν_{i−1}) / (2 r_i) = (φ_i + φ_{i+1}) / (2 r_i)`, the turn between the
/// neighbouring volumes over twice the volume, which gives `Σ r_i k_i = 2πI` and matched
/// the tables best. Nodes may run either way round: the scheme is orientation-free
/// (a clockwise curve just has I < 0 and k < 0).
///
/// # Failure
///
/// A step fails, leaving the state untouched, when a value becomes non-finite, a system
/// is singular, Gauss–Seidel does not converge within its cap ([`Cause::NotConverged`],
/// `iterations` counting sweeps), `min r / max r` falls below [`MIN_SPACING_RATIO`]
/// ([`Cause::Degenerate`]), or the curve shrinks below what its conserved area allows
/// (`L² < 2π|A⁰|`, also [`Cause::Degenerate`]; see [`Stepper::is_collapsing`] for the
/// curves that may vanish). The diagonal-dominance policy of the loop does not apply:
/// fourth-order systems are never diagonally dominant.
///
/// # Cost
///
/// A step eliminates three pentadiagonal matrices and solves four right-hand sides. The
/// k- and ν-systems are independent, so their back substitutions run interleaved
/// ([`CyclicPentadiagonal::solve_pair`]), as do those of the x and y coordinates. The
/// reciprocals `1/r` and `1/q` of a level are computed once, when it is made, and serve
/// its systems and the next step's β and α; a step divides only there. Each system is
/// assembled in one vectorised pass that computes the fourth-order rows and adds the
/// system's own terms in the same loop.
pub struct SurfaceDiffusionStepper {
    redistribution: Redistribution,
    gauss_seidel: Option<GaussSeidel>,
    rotation_index: i64,
    /// The state: nodes, and per volume η, r = exp η, 1/r, k, ν, and 1/q per dual volume.
    now: Level,
    /// The next state, built here and swapped in when the step succeeds.
    next: Level,
    /// Tangential velocity of the last step (at the nodes).
    alpha: Vec<f64>,
    /// Old-level β of the step being taken.
    beta: Vec<f64>,
    /// Right-hand sides, solved in place and then swapped into `next` (direct solver).
    rhs: [Vec<f64>; 2],
    /// The x-system's weights `1/r_{i+1}`, and the ν-system's diagonal.
    weight: Vec<f64>,
    diag_nu: Vec<f64>,
    matrix: PentadiagonalMatrix,
    penta: [CyclicPentadiagonal; 2],
    /// The η-system (ε2 > 0) and its unused second right-hand side.
    tri_lower: Vec<f64>,
    tri_diag: Vec<f64>,
    tri_upper: Vec<f64>,
    tri_scratch: Vec<f64>,
    tri: CyclicTridiagonal,
    last_sweeps: u32,
    /// `4π |A⁰|` with A⁰ the initial polygon area, which the flow conserves: no curve of
    /// the flow is shorter than its square root (the isoperimetric inequality).
    isoperimetric_floor: f64,
    /// Polygon length now, and how fast its fourth power fell in the last step.
    length: f64,
    length4_rate: Option<f64>,
}

/// One time level of the scheme.
struct Level {
    x: Vec<f64>,
    y: Vec<f64>,
    eta: Vec<f64>,
    r: Vec<f64>,
    inv_r: Vec<f64>,
    /// `q_i = (r_i + r_{i+1})/2` and `1/q_i`.
    q: Vec<f64>,
    inv_q: Vec<f64>,
    k: Vec<f64>,
    nu: Vec<f64>,
}

impl Level {
    fn zeros(n: usize) -> Self {
        let z = || vec![0.0; n];
        Self {
            x: z(),
            y: z(),
            eta: z(),
            r: z(),
            inv_r: z(),
            q: z(),
            inv_q: z(),
            k: z(),
            nu: z(),
        }
    }

    /// `r = exp η`, `1/r`, `q` and `1/q` from `η`, in one pass (the `exp` call keeps it
    /// scalar anyway); returns `(min r, max r)`.
    fn lengths_from_eta(&mut self) -> (f64, f64) {
        let n = self.eta.len();
        let (eta, r, inv_r) = (&self.eta[..n], &mut self.r[..n], &mut self.inv_r[..n]);
        let (q, inv_q) = (&mut self.q[..n], &mut self.inv_q[..n]);
        let mut dual = |i: usize, left: f64, right: f64| {
            q[i] = 0.5 * (left + right);
            inv_q[i] = 1.0 / q[i];
        };
        let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
        for i in 0..n {
            let ri = eta[i].exp();
            (r[i], inv_r[i]) = (ri, 1.0 / ri);
            lo = lo.min(ri);
            hi = hi.max(ri);
            if i > 0 {
                dual(i - 1, r[i - 1], ri);
            }
        }
        dual(n - 1, r[n - 1], r[0]);
        (lo, hi)
    }
}

impl SurfaceDiffusionStepper {
    /// Validates the options and builds the initial quantities from the polygon.
    pub fn new(curve: &Curve, options: SurfaceDiffusionOptions) -> Result<Self> {
        options.redistribution.validate()?;
        let gauss_seidel = match options.solver {
            PentadiagonalSolver::Direct => None,
            PentadiagonalSolver::GaussSeidel { tol, max_sweeps } => {
                if !(tol.is_finite() && tol > 0.0) {
                    return Err(Error::InvalidParameter {
                        name: "tol",
                        value: tol,
                        allowed: "the Gauss-Seidel tolerance must be finite and > 0",
                    });
                }
                if max_sweeps == 0 {
                    return Err(Error::InvalidParameter {
                        name: "max_sweeps",
                        value: 0.0,
                        allowed: "max_sweeps must be at least 1",
                    });
                }
                Some(GaussSeidel { tol, max_sweeps })
            }
        };
        let (x, y) = (curve.x().to_vec(), curve.y().to_vec());
        let n = x.len();
        let z = || vec![0.0; n];
        let (mut dx, mut dy, mut r) = (z(), z(), z());
        for i in 0..n {
            let p = (i + n - 1) % n;
            dx[i] = x[i] - x[p];
            dy[i] = y[i] - y[p];
            // Never zero: `Curve::new` rejects coincident consecutive nodes
            // (`Error::DuplicateNode`), so every turning angle is defined.
            r[i] = dx[i].hypot(dy[i]);
            if !r[i].is_finite() {
                return Err(Error::InvalidParameter {
                    name: "segment length",
                    value: r[i],
                    allowed: "segment lengths must be finite (coordinates too large)",
                });
            }
        }
        let turn: Vec<f64> = (0..n)
            .map(|i| {
                let p = (i + n - 1) % n;
                geometry::turning_angle(dx[p], dy[p], dx[i], dy[i], r[p] * r[i])
            })
            .collect();
        let rotation_index = (turn.iter().sum::<f64>() / (2.0 * PI)).round() as i64;
        let mut nu = z();
        nu[0] = dy[0].atan2(dx[0]);
        for i in 1..n {
            nu[i] = nu[i - 1] + turn[i];
        }
        let k: Vec<f64> = (0..n)
            .map(|i| (turn[i] + turn[(i + 1) % n]) / (2.0 * r[i]))
            .collect();
        let eta: Vec<f64> = r.iter().map(|v| v.ln()).collect();
        let length = geometry::length(&x, &y);
        let isoperimetric_floor = 4.0 * PI * geometry::polygon_area(&x, &y).abs();
        let mut now = Level {
            x,
            y,
            eta,
            r,
            inv_r: z(),
            q: z(),
            inv_q: z(),
            k,
            nu,
        };
        // r = exp(ln r) differs from the polygon's lengths only by round-off, and this
        // way the scheme's invariant r = exp η holds from the start.
        now.lengths_from_eta();
        Ok(Self {
            redistribution: options.redistribution,
            gauss_seidel,
            rotation_index,
            now,
            next: Level::zeros(n),
            alpha: z(),
            beta: z(),
            rhs: [z(), z()],
            weight: z(),
            diag_nu: z(),
            matrix: PentadiagonalMatrix::zeros(n),
            penta: [CyclicPentadiagonal::new(n), CyclicPentadiagonal::new(n)],
            tri_lower: z(),
            tri_diag: z(),
            tri_upper: z(),
            tri_scratch: z(),
            tri: CyclicTridiagonal::new(n),
            last_sweeps: 0,
            isoperimetric_floor,
            length,
            length4_rate: None,
        })
    }

    /// Local lengths `r_i = exp η_i` of the finite volumes (segment `i` joins node `i−1`
    /// to node `i`); they approximate, but are not, the polygon's segment lengths.
    pub fn lengths(&self) -> &[f64] {
        &self.now.r
    }

    /// `η_i = ln r_i`, the quantity the scheme evolves.
    pub fn log_lengths(&self) -> &[f64] {
        &self.now.eta
    }

    /// Curvature `k_i` of each finite volume (positive where a counter-clockwise curve
    /// turns left).
    pub fn curvature(&self) -> &[f64] {
        &self.now.k
    }

    /// Tangent angle `ν_i` of each finite volume, unwrapped: `ν_{i+n} = ν_i + 2π I`.
    pub fn tangent_angle(&self) -> &[f64] {
        &self.now.nu
    }

    /// Rotation index I of the initial polygon (the period shift of ν; it is invariant).
    pub fn rotation_index(&self) -> i64 {
        self.rotation_index
    }

    /// Tangential velocity α at the nodes of the last step attempted (zero before the
    /// first).
    pub fn tangential_velocity(&self) -> &[f64] {
        &self.alpha
    }

    /// Gauss–Seidel sweeps of the last step, over all its systems (0 for the direct solver).
    pub fn last_sweeps(&self) -> u32 {
        self.last_sweeps
    }

    /// Steps 1–2: α and the new η, r, 1/r, 1/q.
    fn lengths_step(&mut self, dt: f64) -> std::result::Result<(), Cause> {
        let n = self.now.r.len();
        let Level {
            r,
            inv_r,
            inv_q,
            k,
            eta,
            ..
        } = &self.now;
        let (r, inv_r, inv_q, k, eta) = (&r[..n], &inv_r[..n], &inv_q[..n], &k[..n], &eta[..n]);
        let beta = &mut self.beta[..n];
        let beta_at = |im1: usize, i: usize, ip1: usize| {
            -((k[ip1] - k[i]) * inv_q[i] - (k[i] - k[im1]) * inv_q[im1]) * inv_r[i]
        };
        beta[0] = beta_at(n - 1, 0, 1);
        for i in 1..n - 1 {
            beta[i] = beta_at(i - 1, i, i + 1);
        }
        beta[n - 1] = beta_at(n - 2, n - 1, 0);
        let beta = &self.beta[..n];
        let w = self.redistribution;
        let segments = SegmentData {
            len: r,
            curvature: k,
            beta_inner: beta,
            eta,
        };
        let averages = Averages::of(&w, &segments);
        tangential_velocity(&w, &segments, &averages, &mut self.alpha);
        let Averages {
            mean_kb,
            omega,
            mean_len,
            ..
        } = averages;

        // (4.4): r_i (η_i − η_i^old)/τ = (ε1−1) r k β − ε1 r ⟨kβ⟩ + ω (L/n − r) + ε2 Δη.
        let source = |i: usize| {
            (w.eps1 - 1.0) * r[i] * k[i] * beta[i] - w.eps1 * r[i] * mean_kb
                + omega * (mean_len - r[i])
        };
        let next_eta = &mut self.next.eta[..n];
        if w.eps2 == 0.0 {
            for i in 0..n {
                next_eta[i] = eta[i] + dt * source(i) * inv_r[i];
            }
        } else {
            let mut im1 = n - 1;
            for i in 0..n {
                let (left, right) = (w.eps2 * inv_q[im1], w.eps2 * inv_q[i]);
                self.tri_lower[i] = -left;
                self.tri_upper[i] = -right;
                self.tri_diag[i] = r[i] / dt + left + right;
                next_eta[i] = r[i] / dt * eta[i] + source(i);
                im1 = i;
            }
            self.tri_scratch.fill(0.0);
            self.tri
                .solve2(
                    &self.tri_lower,
                    &self.tri_diag,
                    &self.tri_upper,
                    next_eta,
                    &mut self.tri_scratch,
                )
                .map_err(singular)?;
        }
        let (lo, hi) = self.next.lengths_from_eta();
        if !(lo > 0.0 && hi.is_finite()) {
            return Err(Cause::NonFinite);
        }
        if lo < MIN_SPACING_RATIO * hi {
            return Err(Cause::Degenerate(format!(
                "min r / max r = {:.3e} fell below {MIN_SPACING_RATIO:e}: enable redistribution or reduce dt",
                lo / hi
            )));
        }
        Ok(())
    }

    /// Steps 3–4: the k- and ν-systems on the new lengths; returns the sweeps.
    fn angle_step(&mut self, dt: f64) -> std::result::Result<u32, Cause> {
        let n = self.now.r.len();
        let (now, next) = (&self.now, &mut self.next);
        // r_i ∂s⁴ (its b_i has the first term 1/(r_i q_i q_{i−1}) of NOTES item 3), the
        // central −∂s(αk), and the reaction −k(kβ − ∂sα) with the old r, k, β: (4.2).
        let m = &mut self.matrix;
        let inv_dt = 1.0 / dt;
        let [rhs_k, rhs_nu] = &mut self.rhs;
        {
            // Local slices: no store can then alias another array's pointer, so the loop
            // vectorises.
            let [a, b, c, d, e] = m.bands_mut();
            let (diag_nu, rhs_k, rhs_nu) =
                (&mut self.diag_nu[..n], &mut rhs_k[..n], &mut rhs_nu[..n]);
            let (alpha, beta, next_r) = (&self.alpha[..n], &self.beta[..n], &next.r[..n]);
            let (r, k, nu) = (&now.r[..n], &now.k[..n], &now.nu[..n]);
            for_each_fourth_order_row!(&next.inv_q, &next.inv_r, |i, row, [im1, _]| {
                let [ai, bi, ci, di, ei] = row;
                let (alpha, alpha_m) = (0.5 * alpha[i], 0.5 * alpha[im1]);
                let mass = next_r[i] * inv_dt;
                (a[i], b[i], d[i], e[i]) = (ai, bi + alpha_m, di - alpha, ei);
                let c_nu = ci + mass + alpha - alpha_m;
                diag_nu[i] = c_nu;
                c[i] = c_nu - r[i] * k[i] * beta[i];
                rhs_k[i] = mass * k[i];
                rhs_nu[i] = mass * nu[i];
            });
        }
        // The ν-system differs only in the diagonal (no reaction term) and in the period
        // shift ν_{j±n} = ν_j ± 2πI, which moves the wrapped neighbours' shares to the
        // right-hand side.
        let shift = 2.0 * PI * self.rotation_index as f64;
        rhs_nu[0] += shift * (m.a[0] + m.b[0]);
        rhs_nu[1] += shift * m.a[1];
        rhs_nu[n - 2] -= shift * m.e[n - 2];
        rhs_nu[n - 1] -= shift * (m.d[n - 1] + m.e[n - 1]);
        let k_system = m.bands();
        let nu_system = k_system.with_diagonal(&self.diag_nu);
        match self.gauss_seidel {
            None => {
                let [penta_k, penta_nu] = &mut self.penta;
                penta_k
                    .solve_pair(penta_nu, (k_system, rhs_k), (nu_system, rhs_nu))
                    .map_err(singular)?;
                std::mem::swap(rhs_k, &mut next.k);
                std::mem::swap(rhs_nu, &mut next.nu);
                Ok(0)
            }
            Some(gs) => {
                next.k.copy_from_slice(&now.k);
                next.nu.copy_from_slice(&now.nu);
                Ok(gauss_seidel(gs, k_system, rhs_k, &mut next.k)?
                    + gauss_seidel(gs, nu_system, rhs_nu, &mut next.nu)?)
            }
        }
    }

    /// Step 5: the x-system (both coordinates) on the new lengths and curvatures.
    fn position_step(&mut self, dt: f64) -> std::result::Result<u32, Cause> {
        let n = self.now.r.len();
        let (now, next) = (&self.now, &mut self.next);
        self.weight[..n - 1].copy_from_slice(&next.inv_r[1..]);
        self.weight[n - 1] = next.inv_r[0];
        let m = &mut self.matrix;
        let inv_dt = 1.0 / dt;
        let [rhs_x, rhs_y] = &mut self.rhs;
        {
            // Local slices, as in the angle step.
            let [a, b, c, d, e] = m.bands_mut();
            let (rhs_x, rhs_y) = (&mut rhs_x[..n], &mut rhs_y[..n]);
            let inv_r_right = &self.weight[..n];
            let (k, q, inv_r, inv_q) = (
                &next.k[..n],
                &next.q[..n],
                &next.inv_r[..n],
                &next.inv_q[..n],
            );
            let (alpha, x, y) = (&self.alpha[..n], &now.x[..n], &now.y[..n]);
            for_each_fourth_order_row!(inv_r_right, inv_q, |i, row, [_, ip1]| {
                let [ai, bi, ci, di, ei] = row;
                let (k2, k2p) = (k[i] * k[i], k[ip1] * k[ip1]);
                let mean_k2 = 0.5 * (k2 + k2p);
                let (left, right) = (mean_k2 * inv_r[i], mean_k2 * inv_r_right[i]);
                // −(3/2) ∂s(k²) ∂s x, centred: 3 (k²_{i+1} − k²_i) / (4 q_i) (NOTES item 4).
                let gradient = 0.75 * (k2p - k2) * inv_q[i];
                let alpha = 0.5 * alpha[i];
                let mass = q[i] * inv_dt;
                a[i] = ai;
                b[i] = bi + (left + alpha - gradient);
                // 𝒞 = q/τ − (𝒜 + 𝓑 + 𝒟 + 𝓔), without cancelling the fourth-order part.
                c[i] = ci + (mass - (left + right));
                d[i] = di + (right - alpha + gradient);
                e[i] = ei;
                rhs_x[i] = mass * x[i];
                rhs_y[i] = mass * y[i];
            });
        }
        let system = m.bands();
        match self.gauss_seidel {
            None => {
                self.penta[0]
                    .solve2(system, rhs_x, rhs_y)
                    .map_err(singular)?;
                std::mem::swap(rhs_x, &mut next.x);
                std::mem::swap(rhs_y, &mut next.y);
                Ok(0)
            }
            Some(gs) => {
                next.x.copy_from_slice(&now.x);
                next.y.copy_from_slice(&now.y);
                Ok(gauss_seidel(gs, system, rhs_x, &mut next.x)?
                    + gauss_seidel(gs, system, rhs_y, &mut next.y)?)
            }
        }
    }
}

/// Gauss–Seidel on `matrix · u = rhs` from the previous level in `u`; returns the sweeps.
fn gauss_seidel(
    gs: GaussSeidel,
    matrix: Bands<'_>,
    rhs: &[f64],
    u: &mut [f64],
) -> std::result::Result<u32, Cause> {
    gs.solve(matrix, rhs, u).map_err(|failure| match failure {
        GaussSeidelFailure::ZeroDiagonal(p) => singular(p),
        GaussSeidelFailure::NotConverged { sweeps, change } => Cause::NotConverged {
            iterations: sweeps as usize,
            change,
        },
    })
}

fn singular(p: SingularPivot) -> Cause {
    Cause::SingularSystem { row: p.row }
}

impl Stepper for SurfaceDiffusionStepper {
    fn x(&self) -> &[f64] {
        &self.now.x
    }

    fn y(&self) -> &[f64] {
        &self.now.y
    }

    fn step(&mut self, dt: f64, _control: &StepControl) -> std::result::Result<StepReport, Cause> {
        self.lengths_step(dt)?;
        let mut sweeps = self.angle_step(dt)?;
        sweeps += self.position_step(dt)?;
        let next = &self.next;
        // A non-finite value anywhere makes these sums non-finite (finite values that
        // overflow them are past any use too).
        let angles = numeric::sum(next.k.len(), |i| next.k[i] + next.nu[i]);
        let length = geometry::length(&next.x, &next.y);
        if !(angles.is_finite() && length.is_finite()) {
            return Err(Cause::NonFinite);
        }
        if 2.0 * length * length < self.isoperimetric_floor {
            return Err(Cause::Degenerate(format!(
                "the length fell to {length:.3e}, far below sqrt(4π|A⁰|) = {:.3e} that the \
                 conserved area allows: reduce dt",
                self.isoperimetric_floor.sqrt()
            )));
        }
        std::mem::swap(&mut self.now, &mut self.next);
        self.length4_rate = Some((self.length.powi(4) - length.powi(4)) / dt);
        self.length = length;
        self.last_sweeps = sweeps;
        let solves = 3 + u32::from(self.redistribution.eps2 != 0.0);
        Ok(StepReport {
            solves,
            sweeps,
            ..StepReport::default()
        })
    }

    /// `min r / max r` with `r = exp η`, the paper's column (not the polygon's segments).
    fn spacing_ratio(&self) -> f64 {
        geometry::spacing_ratio(&self.now.r)
    }

    /// Whether the curve shrinks to a point within `dt`.
    ///
    /// Surface diffusion has no length scale of its own, so a curve shrinking to a point
    /// does so self-similarly, with `L⁴` (its time scale) falling linearly to zero. The
    /// last step's fall rate of the polygon's `L⁴` extrapolates to the extinction time,
    /// and the curve collapses if that lies within `dt`. This needs no threshold on the
    /// size of the curve or on `dt`: far from extinction the extrapolated time is of the
    /// order of the curve's own time scale, and it falls within one step only once `L⁴`
    /// halves in a step. A large step can do that to a long simple curve relaxing to a
    /// circle, so the test also requires the conserved area to be negligible at the
    /// current size, `4π|A⁰| ≤ L²/100`: `|A| ≤ L²/(4π)` holds for every closed curve, so
    /// a curve with a fair share of area keeps a length scale, and only curves of
    /// (almost) zero area, such as a figure-eight, can vanish.
    ///
    /// The converse failure, a curve of nonzero area shrinking numerically (a step far
    /// too large for the curve's time scale can do that), is a breakdown: a step fails
    /// once `L² < 2π|A⁰|`, half the isoperimetric bound.
    fn is_collapsing(&self, dt: f64) -> bool {
        let length4 = self.length.powi(4);
        self.isoperimetric_floor <= 0.01 * self.length * self.length
            && matches!(self.length4_rate, Some(rate) if rate > 0.0 && length4 <= rate * dt)
    }

    /// The local lengths `r = exp η` of the last step's systems (the current state's).
    fn system_lengths(&self) -> &[f64] {
        &self.now.r
    }
}
