//! Curve shortening with a driving force, β = −εk + f along the outer normal, in the
//! flowing-finite-volume discretisation (2.1)–(2.3) of Balažovjech & Mikula.
//!
//! [`Frame`] holds everything the four time discretisations need from one curve state:
//! the spatial operator `(L r)_i = ε((r_{i+1} − r_i)/h_{i+1} − (r_i − r_{i−1})/h_i)
//! + α_i (r_{i+1} − r_{i−1})/2`, the force at the nodes for the force term `f_i n_i`
//! ([`force_term`], from the nodes the frame was made of) and the dual lengths
//! `h_i + h_{i+1}`. Each scheme combines frames; none repeats these formulas.

use crate::error::{Cause, Error, Result, Shown};
use crate::force::DrivingForce;
use crate::geometry;
use crate::numeric;
use crate::redistribution::{tangential_velocity, Averages, SegmentData, TangentialVelocity};
use crate::workspace;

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
    /// The constant driving force, if it is one.
    constant_force: Option<f64>,
    /// Driving force at the nodes (left untouched for a constant force).
    f: Vec<f64>,
    /// Length `Σ h_i`.
    pub length: f64,
    /// The node normals a force that is not constant needs.
    nx: Vec<f64>,
    ny: Vec<f64>,
    /// `h_i k_i β_i` for α: with a constant force written so by `segment_frame`, with
    /// another the turning angles of (2.3) first, made into it in place once f is known.
    rkb: Vec<f64>,
    /// `ln h_i` for the locally diffusive term of α; before that, with `scratch`, the unit
    /// normals a callable force sees.
    eta: Vec<f64>,
    scratch: Vec<f64>,
    segment_buffers: geometry::SegmentBuffers,
}

impl Frame {
    /// Empty frame for `n` nodes: the methods take nodes and outputs of this length.
    pub fn new(n: usize) -> Result<Self> {
        let z = || workspace::zeros(n);
        Ok(Self {
            h: z()?,
            inv_h: z()?,
            alpha: z()?,
            constant_force: None,
            f: z()?,
            length: 0.0,
            nx: z()?,
            ny: z()?,
            rkb: z()?,
            scratch: z()?,
            segment_buffers: geometry::SegmentBuffers::new(),
            eta: z()?,
        })
    }

    /// Fills the frame from the nodes `(x, y)`, of the frame's n; fewer nodes are not
    /// caught and give a frame of no meaning.
    ///
    /// # Panics
    ///
    /// If `x` is longer than the frame or `y` shorter than `x`, or a
    /// [`TangentialVelocity::Prescribed`] has not the frame's n values (not checked
    /// here; [`CurvatureStepper::new`](crate::CurvatureStepper::new) rejects it).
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
        // A constant force needs no normals here: the force term takes them from the
        // nodes where it is used, which saves writing two arrays and reading them back.
        self.constant_force = constant;
        let segments = geometry::SegmentFrame {
            h: &mut self.h,
            inv_h: &mut self.inv_h,
            turn: redistributed.then_some(&mut self.rkb[..]),
            normals: constant
                .is_none()
                .then_some([&mut self.nx[..], &mut self.ny[..]]),
            buffers: &mut self.segment_buffers,
        };
        // With a constant force the turns become `h_i k_i β_i` for α as they are made.
        let eps = flow.eps;
        let sums = match constant.filter(|_| redistributed) {
            Some(c) => geometry::segment_frame(x, y, segments, |turn, inv_h| {
                length_curvature_speed(eps, c, turn, inv_h)
            }),
            None => geometry::segment_frame(x, y, segments, |turn, _| turn),
        };
        let Some(sums) = sums else {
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
        let length = sums.length;
        self.length = length;
        if constant.is_none() {
            self.evaluate_force(flow, x, y)?;
        }
        match tangential {
            TangentialVelocity::None => self.alpha.fill(0.0),
            TangentialVelocity::Prescribed(values) => self.alpha.copy_from_slice(values),
            TangentialVelocity::Redistribution(weights) => {
                // A force that is not constant is known only now, at the nodes: β at a
                // segment takes the mean of its ends.
                let rkb_sum = match constant {
                    Some(_) => sums.turns,
                    None => {
                        let (turn, inv) = (&mut self.rkb[..n], &self.inv_h[..n]);
                        let f = &self.f[..n];
                        let mut f_prev = f[n - 1];
                        numeric::sum(n, |i| {
                            let f_mid = 0.5 * (f_prev + f[i]);
                            turn[i] = length_curvature_speed(eps, f_mid, turn[i], inv[i]);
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

    /// Evaluates a force that is not constant at the nodes. The callable sees unit normals
    /// (in `scratch` and `eta`, which are free until α needs `eta`), made from the
    /// normals in `nx`, `ny`.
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
        match self.f.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(Cause::Force(format!(
                "the force is {} at node {i} ({}, {}); it must be finite",
                self.f[i],
                Shown(x[i]),
                Shown(y[i])
            ))),
            None => Ok(()),
        }
    }

    /// Mean driving force over the nodes, and a bound on its round-off.
    ///
    /// The bound matters where the forces cancel: a uniform vector field's `f = V·n` sums
    /// to zero around a closed curve, and with |V| = 1e100 its sum's round-off alone was
    /// some 1e86, which the collapse test read as an area loss that empties the curve in
    /// no time. The bound is that of a summation, `n u Σ|f_i|` (u the unit round-off),
    /// times 4 for the round-off already in each `f_i = V·n_i`.
    pub fn mean_force(&self, flow: &CurvatureFlow) -> (f64, f64) {
        match flow.force.constant() {
            Some(c) => (c, 0.0),
            None => {
                let n = self.f.len() as f64;
                let (sum, size) = self
                    .f
                    .iter()
                    .fold((0.0, 0.0), |(s, a), &f| (s + f, a + f.abs()));
                (sum / n, 4.0 * f64::EPSILON * size)
            }
        }
    }

    /// The driving force at the nodes: the constant, or one value per node.
    pub fn force(&self) -> NodeForce<'_> {
        match self.constant_force {
            Some(c) => NodeForce::Constant(c),
            None => NodeForce::Values(&self.f),
        }
    }

    /// Reciprocals `1/h_i` of the segment lengths.
    pub fn inv_h(&self) -> &[f64] {
        &self.inv_h
    }

    /// Dual length `h_i + h_{i+1}` around node `i` (twice the finite-volume length);
    /// `next` is `i + 1` taken cyclically.
    ///
    /// # Panics
    ///
    /// If `i` or `next` is not below the frame's n.
    #[inline]
    pub fn dual(&self, i: usize, next: usize) -> f64 {
        dual_length(self.h[i], self.h[next])
    }

    /// Row `i` of the operator L as (coefficient of r_{i−1}, of r_i, of r_{i+1}).
    ///
    /// # Panics
    ///
    /// If `i` or `next` is not below the frame's n.
    #[inline]
    pub fn operator_row(&self, eps: f64, i: usize, next: usize) -> (f64, f64, f64) {
        operator_coefficients(eps, self.inv_h[i], self.inv_h[next], self.alpha[i])
    }

    /// Writes `(L r)_i + f_i n_i`, the semidiscrete right-hand side of (2.1), at every
    /// node; `(x, y)` are the nodes the frame was made of.
    ///
    /// # Panics
    ///
    /// If `x` is longer than the frame, or `y`, `vx` or `vy` shorter than `x`.
    pub fn velocity(&self, eps: f64, x: &[f64], y: &[f64], vx: &mut [f64], vy: &mut [f64]) {
        let n = x.len();
        let force = self.force();
        let mut prev = n - 1;
        for i in 0..n {
            let next = cyclic_next(i, n);
            let (a, b, c) = self.operator_row(eps, i, next);
            let (fx, fy) = force_term(force.at(i), (x[prev], y[prev]), (x[next], y[next]));
            vx[i] = a * x[prev] + b * x[i] + c * x[next] + fx;
            vy[i] = a * y[prev] + b * y[i] + c * y[next] + fy;
            prev = i;
        }
    }
}

/// The driving force at the nodes of a [`Frame`].
#[derive(Debug, Clone, Copy)]
pub enum NodeForce<'a> {
    /// The same at every node.
    Constant(f64),
    /// One value per node.
    Values(&'a [f64]),
}

impl NodeForce<'_> {
    /// The force at node `i`.
    #[inline]
    pub fn at(&self, i: usize) -> f64 {
        match *self {
            Self::Constant(c) => c,
            Self::Values(f) => f[i],
        }
    }
}

/// The force term `f_i n_i` of (2.1) at a node, from the force there and the neighbouring
/// nodes: `n_i` is the unnormalised outer normal of [`geometry::node_normal`].
#[inline(always)]
pub fn force_term(f: f64, prev: (f64, f64), next: (f64, f64)) -> (f64, f64) {
    let (nx, ny) = geometry::node_normal(prev, next);
    (f * nx, f * ny)
}

/// `h_i k_i β_i` of α (2.2) at segment `i`, from its turn of (2.3), `1/h_i` and the
/// force `f` there: `k_i = turn_i / (2 h_i)` and `β_i = εk_i − f`, so it is
/// `(turn_i / 2) β_i`.
#[inline(always)]
fn length_curvature_speed(eps: f64, f: f64, turn: f64, inv_h: f64) -> f64 {
    let k = turn * 0.5 * inv_h;
    turn * 0.5 * (eps * k - f)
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
