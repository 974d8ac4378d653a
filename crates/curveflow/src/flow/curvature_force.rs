//! Curve shortening with a driving force, β = −εk + f along the outer normal, in the
//! flowing-finite-volume discretisation (2.1)–(2.3) of Balažovjech & Mikula.
//!
//! [`Frame`] holds everything the four time discretisations need from one curve state:
//! the spatial operator `(L r)_i = ε((r_{i+1} − r_i)/h_{i+1} − (r_i − r_{i−1})/h_i)
//! + α_i (r_{i+1} − r_{i−1})/2`, the force term `f_i n_i` and the dual lengths
//! `h_i + h_{i+1}`. Each scheme combines frames; none repeats these formulas.

use crate::error::{Cause, Error, Result};
use crate::force::DrivingForce;
use crate::geometry;
use crate::numeric;
use crate::redistribution::{tangential_velocity, Averages, SegmentData, TangentialVelocity};

/// β = −εk + f with ε ≥ 0 and a driving force.
pub struct CurvatureFlow {
    /// Weight of the curvature term.
    pub eps: f64,
    /// The driving force f (positive expands).
    pub force: Box<dyn DrivingForce>,
}

impl std::fmt::Debug for CurvatureFlow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CurvatureFlow")
            .field("eps", &self.eps)
            .field("force", &self.force.constant())
            .finish()
    }
}

impl CurvatureFlow {
    /// Rejects a negative or non-finite ε.
    pub fn validate(&self) -> Result<()> {
        if !(self.eps.is_finite() && self.eps >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "eps",
                value: self.eps,
                allowed: "eps must be finite and >= 0",
            });
        }
        if let Some(c) = self.force.constant() {
            if !c.is_finite() {
                return Err(Error::InvalidParameter {
                    name: "force",
                    value: c,
                    allowed: "a constant force must be finite",
                });
            }
        }
        Ok(())
    }
}

/// Discretisation data of one curve state.
#[derive(Debug, Clone)]
pub struct Frame {
    /// Segment lengths `h_i = |r_i − r_{i−1}|`.
    pub h: Vec<f64>,
    inv_h: Vec<f64>,
    /// Tangential velocity at the nodes.
    pub alpha: Vec<f64>,
    /// Force term `f_i n_i` (unnormalised normal, as in (2.1)).
    pub fnx: Vec<f64>,
    /// See `fnx`.
    pub fny: Vec<f64>,
    /// Driving force at the nodes (left untouched for a constant force).
    f: Vec<f64>,
    /// Length `Σ h_i`.
    pub length: f64,
    nx: Vec<f64>,
    ny: Vec<f64>,
    /// The turning angles of (2.3), then in place `h_i k_i β_i` for α.
    rkb: Vec<f64>,
    /// `ln h_i` for the locally diffusive term of α; before that, with `scratch`, the unit
    /// normals a callable force sees.
    eta: Vec<f64>,
    scratch: Vec<f64>,
    segment_buffers: geometry::SegmentBuffers,
}

impl Frame {
    /// Empty frame for `n` nodes.
    pub fn new(n: usize) -> Self {
        let z = || vec![0.0; n];
        Self {
            h: z(),
            inv_h: z(),
            alpha: z(),
            fnx: z(),
            fny: z(),
            f: z(),
            length: 0.0,
            nx: z(),
            ny: z(),
            rkb: z(),
            scratch: z(),
            segment_buffers: geometry::SegmentBuffers::new(),
            eta: z(),
        }
    }

    /// Fills the frame from the nodes `(x, y)`.
    pub fn evaluate(
        &mut self,
        flow: &mut CurvatureFlow,
        tangential: &TangentialVelocity,
        x: &[f64],
        y: &[f64],
    ) -> std::result::Result<(), Cause> {
        let n = x.len();
        let constant = flow.force.constant();
        let redistributed = matches!(tangential, TangentialVelocity::Redistribution(_));
        // A constant force times the normals is the whole force term of (2.1).
        let (scale, nx, ny) = match constant {
            Some(c) => (c, &mut self.fnx, &mut self.fny),
            None => (1.0, &mut self.nx, &mut self.ny),
        };
        let segments = geometry::SegmentFrame {
            h: &mut self.h,
            inv_h: &mut self.inv_h,
            turn: redistributed.then_some(&mut self.rkb[..]),
            nx,
            ny,
            buffers: &mut self.segment_buffers,
        };
        let Some(length) = geometry::segment_frame(x, y, scale, segments) else {
            let i = self
                .h
                .iter()
                .position(|&h| !(h > 0.0 && h.is_finite()))
                .unwrap_or(0);
            return Err(if self.h[i] == 0.0 {
                Cause::NodesCrossed {
                    node: (i + n - 1) % n,
                    next: i,
                }
            } else {
                Cause::NonFinite
            });
        };
        self.length = length;
        if constant.is_none() {
            self.evaluate_force(flow, x, y)?;
        }
        match tangential {
            TangentialVelocity::None => self.alpha.fill(0.0),
            TangentialVelocity::Prescribed(values) => self.alpha.copy_from_slice(values),
            TangentialVelocity::Redistribution(weights) => {
                // k_i = turn_i / (2 h_i) (2.3) and β_i = εk_i − f at the segment, so
                // h_i k_i β_i = (turn_i / 2) β_i; the sum is the one the averages need.
                let (turn, inv) = (&mut self.rkb[..n], &self.inv_h[..n]);
                let eps = flow.eps;
                let rkb_sum = match constant {
                    Some(c) => numeric::sum(n, |i| {
                        let k = turn[i] * 0.5 * inv[i];
                        turn[i] *= 0.5 * (eps * k - c);
                        turn[i]
                    }),
                    None => {
                        let f = &self.f[..n];
                        let mut f_prev = f[n - 1];
                        numeric::sum(n, |i| {
                            let k = turn[i] * 0.5 * inv[i];
                            let f_mid = 0.5 * (f_prev + f[i]);
                            turn[i] *= 0.5 * (eps * k - f_mid);
                            f_prev = f[i];
                            turn[i]
                        })
                    }
                };
                if weights.eps2 != 0.0 {
                    for (e, h) in self.eta.iter_mut().zip(&self.h) {
                        *e = h.ln();
                    }
                }
                let segments = SegmentData {
                    len: &self.h,
                    rkb: &self.rkb,
                    eta: &self.eta,
                };
                let averages = Averages::from_sums(weights, n, length, rkb_sum);
                tangential_velocity(weights, &segments, &averages, &mut self.alpha);
            }
        }
        Ok(())
    }

    /// Writes `f_i n_i` for a force that is not constant, from the normals in `nx`, `ny`.
    /// The callable sees unit normals (in `scratch` and `eta`, which are free until α
    /// needs `eta`); the frame keeps the unnormalised ones.
    fn evaluate_force(
        &mut self,
        flow: &mut CurvatureFlow,
        x: &[f64],
        y: &[f64],
    ) -> std::result::Result<(), Cause> {
        let (ux, uy) = (&mut self.scratch, &mut self.eta);
        for i in 0..x.len() {
            let norm = (self.nx[i] * self.nx[i] + self.ny[i] * self.ny[i]).sqrt();
            ux[i] = self.nx[i] / norm;
            uy[i] = self.ny[i] / norm;
        }
        flow.force.evaluate(x, y, ux, uy, &mut self.f)?;
        if let Some(i) = self.f.iter().position(|v| !v.is_finite()) {
            return Err(Cause::Force(format!(
                "the force is {} at node {i} ({}, {}); it must be finite",
                self.f[i], x[i], y[i]
            )));
        }
        for i in 0..x.len() {
            self.fnx[i] = self.f[i] * self.nx[i];
            self.fny[i] = self.f[i] * self.ny[i];
        }
        Ok(())
    }

    /// Mean driving force over the nodes.
    pub fn mean_force(&self, flow: &CurvatureFlow) -> f64 {
        flow.force
            .constant()
            .unwrap_or_else(|| self.f.iter().sum::<f64>() / self.f.len() as f64)
    }

    /// Reciprocals `1/h_i` of the segment lengths.
    pub fn inv_h(&self) -> &[f64] {
        &self.inv_h
    }

    /// Dual length `h_i + h_{i+1}` around node `i` (twice the finite-volume length);
    /// `next` is `i + 1` taken cyclically.
    #[inline]
    pub fn dual(&self, i: usize, next: usize) -> f64 {
        dual_length(self.h[i], self.h[next])
    }

    /// Row `i` of the operator L as (coefficient of r_{i−1}, of r_i, of r_{i+1}).
    #[inline]
    pub fn operator_row(&self, eps: f64, i: usize, next: usize) -> (f64, f64, f64) {
        operator_coefficients(eps, self.inv_h[i], self.inv_h[next], self.alpha[i])
    }

    /// Writes `(L r)_i + f_i n_i`, the semidiscrete right-hand side of (2.1), at every node.
    pub fn velocity(&self, eps: f64, x: &[f64], y: &[f64], vx: &mut [f64], vy: &mut [f64]) {
        let n = x.len();
        let mut prev = n - 1;
        for i in 0..n {
            let next = cyclic_next(i, n);
            let (a, b, c) = self.operator_row(eps, i, next);
            vx[i] = a * x[prev] + b * x[i] + c * x[next] + self.fnx[i];
            vy[i] = a * y[prev] + b * y[i] + c * y[next] + self.fny[i];
            prev = i;
        }
    }
}

/// Dual length `h_i + h_{i+1}` from the segments either side of a node.
#[inline(always)]
pub fn dual_length(h: f64, h_next: f64) -> f64 {
    h + h_next
}

/// A row of the operator L, `ε((r_{i+1} − r_i)/h_{i+1} − (r_i − r_{i−1})/h_i)
/// + α_i (r_{i+1} − r_{i−1})/2`, as (coefficient of r_{i−1}, of r_i, of r_{i+1}), from
/// `1/h_i`, `1/h_{i+1}` and `α_i`.
#[inline(always)]
pub fn operator_coefficients(eps: f64, inv_h: f64, inv_h_next: f64, alpha: f64) -> (f64, f64, f64) {
    let left = eps * inv_h;
    let right = eps * inv_h_next;
    let adv = 0.5 * alpha;
    (left - adv, -(left + right), right + adv)
}

/// `i + 1` modulo `n` without a division (the loops run over `0..n`).
#[inline]
pub fn cyclic_next(i: usize, n: usize) -> usize {
    if i + 1 == n {
        0
    } else {
        i + 1
    }
}
