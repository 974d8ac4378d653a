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
    dx: Vec<f64>,
    dy: Vec<f64>,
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
    /// The turning angles of (2.3), then in place `h_i k_i β_i` for α (also scratch for
    /// the unit normals a callable force sees, with `scratch`).
    rkb: Vec<f64>,
    scratch: Vec<f64>,
    eta: Vec<f64>,
}

impl Frame {
    /// Empty frame for `n` nodes.
    pub fn new(n: usize) -> Self {
        let z = || vec![0.0; n];
        Self {
            h: z(),
            inv_h: z(),
            dx: z(),
            dy: z(),
            alpha: z(),
            fnx: z(),
            fny: z(),
            f: z(),
            length: 0.0,
            nx: z(),
            ny: z(),
            rkb: z(),
            scratch: z(),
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
        // A NaN anywhere in the nodes shows up in h too, so no separate finiteness pass.
        let valid = geometry::segments_and_reciprocals(
            x,
            y,
            [&mut self.dx, &mut self.dy, &mut self.h, &mut self.inv_h],
        );
        let length = numeric::sum(n, |i| self.h[i]);
        if !valid {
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
        }
        self.length = length;
        self.evaluate_force(flow, x, y)?;
        match tangential {
            TangentialVelocity::None => self.alpha.fill(0.0),
            TangentialVelocity::Prescribed(values) => self.alpha.copy_from_slice(values),
            TangentialVelocity::Redistribution(weights) => {
                geometry::segment_turning_angles(&self.dx, &self.dy, &self.h, &mut self.rkb);
                // k_i = turn_i / (2 h_i) (2.3) and β_i = εk_i − f at the segment, so
                // h_i k_i β_i = (turn_i / 2) β_i.
                let (turn, inv) = (&mut self.rkb[..n], &self.inv_h[..n]);
                match flow.force.constant() {
                    Some(c) => {
                        for i in 0..n {
                            let k = turn[i] * 0.5 * inv[i];
                            turn[i] *= 0.5 * (flow.eps * k - c);
                        }
                    }
                    None => {
                        let mut f_prev = self.f[n - 1];
                        for i in 0..n {
                            let k = turn[i] * 0.5 * inv[i];
                            let f_mid = 0.5 * (f_prev + self.f[i]);
                            turn[i] *= 0.5 * (flow.eps * k - f_mid);
                            f_prev = self.f[i];
                        }
                    }
                }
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
                let averages = Averages::of(weights, &segments);
                tangential_velocity(weights, &segments, &averages, &mut self.alpha);
            }
        }
        Ok(())
    }

    /// Writes `f_i n_i`; a constant force needs neither the per-node values nor the
    /// normals on their own, which keeps the frame small in cache.
    fn evaluate_force(
        &mut self,
        flow: &mut CurvatureFlow,
        x: &[f64],
        y: &[f64],
    ) -> std::result::Result<(), Cause> {
        if let Some(c) = flow.force.constant() {
            geometry::scaled_node_normals(x, y, c, &mut self.fnx, &mut self.fny);
            return Ok(());
        }
        geometry::scaled_node_normals(x, y, 1.0, &mut self.nx, &mut self.ny);
        // The callable sees unit normals; the frame keeps the unnormalised ones.
        let (ux, uy) = (&mut self.rkb, &mut self.scratch);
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

    /// Dual length `h_i + h_{i+1}` around node `i` (twice the finite-volume length);
    /// `next` is `i + 1` taken cyclically.
    #[inline]
    pub fn dual(&self, i: usize, next: usize) -> f64 {
        self.h[i] + self.h[next]
    }

    /// Row `i` of the operator L as (coefficient of r_{i−1}, of r_i, of r_{i+1}).
    #[inline]
    pub fn operator_row(&self, eps: f64, i: usize, next: usize) -> (f64, f64, f64) {
        let left = eps * self.inv_h[i];
        let right = eps * self.inv_h[next];
        let adv = 0.5 * self.alpha[i];
        (left - adv, -(left + right), right + adv)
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

/// `i + 1` modulo `n` without a division (the loops run over `0..n`).
#[inline]
pub fn cyclic_next(i: usize, n: usize) -> usize {
    if i + 1 == n {
        0
    } else {
        i + 1
    }
}
