//! Curve shortening with a driving force in its general form, β = −ε(x, ν)·φ(k) + F(x, ν, t)
//! along the outer normal, in the flowing-finite-volume discretisation (2.1)–(2.3) of
//! Balažovjech & Mikula: ε(x, ν) = ε·g(x)·μ(ν)(γ + γ'')(ν) and φ(k) = sign(k)|k|^p.
//!
//! The curvature term is written `a·∂s² r` with the coefficient `a = ε(x, ν)|k|^{p−1}`
//! (Mikula & Ševčovič's form of a nonlinear, anisotropic curvature flow), so that the
//! scheme's implicit part stays the diffusion operator and only its coefficient changes:
//! `a` is made per segment `i` from the segment's outer normal (its angle θ), its
//! curvature k_{i−1/2} of (2.3) and the mean weight of its end nodes, and the node row
//! takes the mean `c_i = (a_i + a_{i+1})/2` of its two segments,
//! `c_i((r_{i+1} − r_i)/h_{i+1} − (r_i − r_{i−1})/h_i)`. Taking one coefficient for both
//! sides, rather than the divergence form `a_{i+1}(…)/h_{i+1} − a_i(…)/h_i`, keeps the
//! discretisation of `a ∂s² r` free of the tangential term `(∂s a) T` that the divergence
//! form `∂s(a ∂s r)` adds, so that the nodes slide along the curve by the redistribution's
//! α alone. With the defaults (no weight, no anisotropy, p = 1) the coefficient is ε and
//! every formula is the paper's, evaluated as before.
//!
//! [`Frame`] holds everything the four time discretisations need from one curve state:
//! the spatial operator `(L r)_i = c_i((r_{i+1} − r_i)/h_{i+1} − (r_i − r_{i−1})/h_i)
//! + α_i (r_{i+1} − r_{i−1})/2`, the force at the nodes for the force term `F_i n_i`
//! ([`force_term`], from the nodes the frame was made of) and the dual lengths
//! `h_i + h_{i+1}`. Each scheme combines frames; none repeats these formulas.

use crate::anisotropy::Anisotropy;
use crate::error::{Cause, Error, Result, Shown};
use crate::force::DrivingForce;
use crate::geometry;
use crate::numeric;
use crate::redistribution::{
    bound_speed, tangential_velocity, Averages, SegmentData, TangentialVelocity,
};
use crate::workspace;

/// β = −ε(x, ν)φ(k) + F with ε ≥ 0, the curvature term's options and a driving force.
pub struct CurvatureFlow {
    /// Weight of the curvature term.
    pub eps: f64,
    /// The driving force F (positive expands).
    pub force: Box<dyn DrivingForce>,
    /// Position weight, anisotropy and power of the curvature term.
    pub term: CurvatureTerm,
}

/// What the curvature term has beside ε: `−ε·g(x)·μ(ν)(γ + γ'')(ν)·sign(k)|k|^p`.
pub struct CurvatureTerm {
    /// The position weight g (a force that depends on position only); `None` is g = 1.
    pub weight: Option<Box<dyn DrivingForce>>,
    /// The anisotropy; `None` is isotropic.
    pub anisotropy: Option<Anisotropy>,
    /// An anisotropy given as a function: `μ(γ + γ'')` evaluated at the segments (their
    /// midpoints and outer unit normals, its "nodes"), each value finite and > 0; it
    /// multiplies the curvature term as the built-in one does.
    pub anisotropy_function: Option<Box<dyn DrivingForce>>,
    /// The power p > 0 of the curvature; other than 1 it needs a convex curve.
    pub power: f64,
}

impl Default for CurvatureTerm {
    fn default() -> Self {
        Self {
            weight: None,
            anisotropy: None,
            anisotropy_function: None,
            power: 1.0,
        }
    }
}

impl std::fmt::Debug for CurvatureFlow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CurvatureFlow")
            .field("eps", &self.eps)
            .field("force", &self.force.constant())
            .field("weight", &self.term.weight.as_ref().map(|w| w.constant()))
            .field("anisotropy", &self.term.anisotropy)
            .field(
                "anisotropy_function",
                &self.term.anisotropy_function.is_some(),
            )
            .field("power", &self.term.power)
            .finish()
    }
}

impl CurvatureFlow {
    /// β = −εk + F, today's flow: no weight, no anisotropy, p = 1.
    pub fn new(eps: f64, force: Box<dyn DrivingForce>) -> Self {
        Self {
            eps,
            force,
            term: CurvatureTerm::default(),
        }
    }

    /// Rejects a negative or non-finite ε, a constant force or weight that is not finite
    /// (a weight must be >= 0), and a power that is not finite and > 0.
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
        if let Some(g) = self.term.weight.as_ref().and_then(|w| w.constant()) {
            if !(g.is_finite() && g >= 0.0) {
                return Err(Error::InvalidParameter {
                    name: "weight",
                    value: g,
                    allowed: "a constant weight must be finite and >= 0",
                });
            }
        }
        let p = self.term.power;
        if !(p.is_finite() && p > 0.0) {
            return Err(Error::InvalidParameter {
                name: "power",
                value: p,
                allowed: "the power p of |k|^p must be finite and > 0 (1/3 is the affine flow)",
            });
        }
        Ok(())
    }

    /// The coefficient of the curvature term when it is the same at every node: ε times a
    /// constant weight, without anisotropy and with p = 1. Then every formula is the
    /// paper's with this ε.
    pub fn uniform_coefficient(&self) -> Option<f64> {
        let term = &self.term;
        if term.anisotropy.is_some() || term.anisotropy_function.is_some() || term.power != 1.0 {
            return None;
        }
        match &term.weight {
            None => Some(self.eps),
            Some(w) => w.constant().map(|g| self.eps * g),
        }
    }

    /// The position weight when it varies.
    fn varying_weight(&mut self) -> Option<&mut Box<dyn DrivingForce>> {
        self.term.weight.as_mut().filter(|w| w.constant().is_none())
    }

    /// Checks that the force and the weight can be evaluated on the curve `(x, y)`.
    pub fn check_domain(&self, x: &[f64], y: &[f64]) -> Result<()> {
        self.force.check_domain(x, y)?;
        match &self.term.weight {
            Some(w) => w.check_domain(x, y),
            None => Ok(()),
        }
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
    /// Time of the state the frame is made of, which a time-dependent force sees; the
    /// stepper sets it before [`Frame::evaluate`].
    pub time: f64,
    /// The constant driving force, if it is one.
    constant_force: Option<f64>,
    /// Driving force at the nodes (left untouched for a constant force).
    f: Vec<f64>,
    /// The coefficient of the curvature term when it is uniform (ε with the defaults).
    uniform: Option<f64>,
    /// Otherwise: the coefficient `a_i` of each segment and `c_i` of each node (the mean of
    /// its two segments'), and the position weight at the nodes.
    segment_coefficient: Vec<f64>,
    node_coefficient: Vec<f64>,
    weight: Vec<f64>,
    /// `∫ a k ds = Σ a_i k_i h_i`, the rate at which the curvature term removes area, for a
    /// coefficient that is not uniform (with a uniform one it is 2πIε).
    curvature_rate: f64,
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
            time: 0.0,
            constant_force: None,
            f: z()?,
            uniform: None,
            segment_coefficient: z()?,
            node_coefficient: z()?,
            weight: z()?,
            curvature_rate: 0.0,
            length: 0.0,
            nx: z()?,
            ny: z()?,
            rkb: z()?,
            scratch: z()?,
            segment_buffers: geometry::SegmentBuffers::new(),
            eta: z()?,
        })
    }

    /// Fills the frame from the nodes `(x, y)`, of the frame's n, at the frame's
    /// [`Frame::time`]; fewer nodes are not caught and give a frame of no meaning.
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
        let uniform = flow.uniform_coefficient();
        let redistributed = matches!(
            tangential,
            TangentialVelocity::Redistribution(_) | TangentialVelocity::Bounded(..)
        );
        let needs_normals = constant.is_none() || flow.varying_weight().is_some();
        // A constant force needs no normals here: the force term takes them from the
        // nodes where it is used, which saves writing two arrays and reading them back.
        self.constant_force = constant;
        self.uniform = uniform;
        let segments = geometry::SegmentFrame {
            h: &mut self.h,
            inv_h: &mut self.inv_h,
            turn: (redistributed || uniform.is_none()).then_some(&mut self.rkb[..]),
            normals: needs_normals.then_some([&mut self.nx[..], &mut self.ny[..]]),
            buffers: &mut self.segment_buffers,
        };
        // With a constant force and coefficient the turns become `h_i k_i β_i` for α as
        // they are made.
        let sums = match (constant, uniform) {
            (Some(c), Some(eps)) if redistributed => {
                geometry::segment_frame(x, y, segments, |turn, inv_h| {
                    length_curvature_speed(eps, c, turn, inv_h)
                })
            }
            _ => geometry::segment_frame(x, y, segments, |turn, _| turn),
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
        if needs_normals {
            self.unit_normals(n);
        }
        if constant.is_none() {
            self.evaluate_force(flow, x, y)?;
        }
        if uniform.is_none() {
            self.evaluate_coefficient(flow, x, y)?;
        }
        match tangential {
            TangentialVelocity::None => self.alpha.fill(0.0),
            TangentialVelocity::Prescribed(values) => self.alpha.copy_from_slice(values),
            TangentialVelocity::Redistribution(weights)
            | TangentialVelocity::Bounded(weights, _) => {
                // A force that is not constant is known only now, at the nodes: β at a
                // segment takes the mean of its ends.
                let (turn, inv) = (&mut self.rkb[..n], &self.inv_h[..n]);
                let rkb_sum = match (constant, uniform) {
                    (Some(_), Some(_)) => sums.turns,
                    (None, Some(eps)) => {
                        let f = &self.f[..n];
                        let mut f_prev = f[n - 1];
                        numeric::sum(n, |i| {
                            let f_mid = 0.5 * (f_prev + f[i]);
                            turn[i] = length_curvature_speed(eps, f_mid, turn[i], inv[i]);
                            f_prev = f[i];
                            turn[i]
                        })
                    }
                    (Some(c), None) => {
                        let a = &self.segment_coefficient[..n];
                        numeric::sum(n, |i| {
                            turn[i] = length_curvature_speed(a[i], c, turn[i], inv[i]);
                            turn[i]
                        })
                    }
                    (None, None) => {
                        let (a, f) = (&self.segment_coefficient[..n], &self.f[..n]);
                        let mut f_prev = f[n - 1];
                        numeric::sum(n, |i| {
                            let f_mid = 0.5 * (f_prev + f[i]);
                            turn[i] = length_curvature_speed(a[i], f_mid, turn[i], inv[i]);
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
                if let TangentialVelocity::Bounded(_, limit) = tangential {
                    bound_speed(&mut self.alpha[..n], *limit);
                }
            }
        }
        Ok(())
    }

    /// The unit normals a varying force or weight sees, in `scratch` and `eta` (free until
    /// α needs `eta`), made from the normals in `nx`, `ny`.
    fn unit_normals(&mut self, n: usize) {
        let (ux, uy) = (&mut self.scratch, &mut self.eta);
        for i in 0..n {
            let norm = (self.nx[i] * self.nx[i] + self.ny[i] * self.ny[i]).sqrt();
            ux[i] = self.nx[i] / norm;
            uy[i] = self.ny[i] / norm;
        }
    }

    /// Evaluates a force that is not constant at the nodes, with the unit normals of
    /// [`Frame::unit_normals`].
    fn evaluate_force(
        &mut self,
        flow: &mut CurvatureFlow,
        x: &[f64],
        y: &[f64],
    ) -> std::result::Result<(), Cause> {
        let (ux, uy) = (&self.scratch, &self.eta);
        flow.force.evaluate(self.time, x, y, ux, uy, &mut self.f)?;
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

    /// The coefficient `a_i = ε ḡ_i μ(γ + γ'')(θ_i) |k_i|^{p−1}` of each segment, from the
    /// mean weight ḡ_i of its end nodes, its outer normal `(t_y, −t_x)` and its curvature
    /// `turn_i/(2h_i)` of (2.3) (the turns are in `rkb`), the node coefficients `c_i`, and
    /// `Σ a_i k_i h_i`. A power other than 1 refuses a segment that is not convex.
    ///
    /// One pass a factor, each over plain slices without a branch or a cyclic index inside
    /// (segment 0, whose start node is n − 1, is made on its own), so that they vectorise.
    fn evaluate_coefficient(
        &mut self,
        flow: &mut CurvatureFlow,
        x: &[f64],
        y: &[f64],
    ) -> std::result::Result<(), Cause> {
        let n = x.len();
        let time = self.time;
        let a = &mut self.segment_coefficient[..n];
        match flow.varying_weight() {
            Some(w) => {
                let g = &mut self.weight[..n];
                w.evaluate(time, x, y, &self.scratch, &self.eta, g)?;
                if let Some(i) = g.iter().position(|g| !(*g >= 0.0 && g.is_finite())) {
                    return Err(Cause::Force(format!(
                        "the weight of the curvature term is {} at node {i} ({}, {}); it must \
                         be finite and >= 0",
                        Shown(g[i]),
                        Shown(x[i]),
                        Shown(y[i])
                    )));
                }
                let eps = flow.eps;
                a[0] = eps * 0.5 * (g[n - 1] + g[0]);
                for ((a, &g0), &g1) in a[1..].iter_mut().zip(&g[..n - 1]).zip(&g[1..]) {
                    *a = eps * 0.5 * (g0 + g1);
                }
            }
            None => {
                let g = flow.term.weight.as_ref().and_then(|w| w.constant());
                a.fill(flow.eps * g.unwrap_or(1.0));
            }
        }
        let inv_h = &self.inv_h[..n];
        if let Some(anisotropy) = &flow.term.anisotropy {
            anisotropy.scale_segments(x, y, inv_h, a);
        }
        if let Some(function) = flow.term.anisotropy_function.as_mut() {
            // The node buffers are free once the force and the weight are known: the
            // segments' midpoints go to `scratch`, `eta`, their normals to `nx`, `ny`.
            let (mx, my) = (&mut self.scratch[..n], &mut self.eta[..n]);
            let (sx, sy) = (&mut self.nx[..n], &mut self.ny[..n]);
            let mut prev = n - 1;
            for i in 0..n {
                (mx[i], my[i]) = (0.5 * (x[i] + x[prev]), 0.5 * (y[i] + y[prev]));
                (sx[i], sy[i]) = ((y[i] - y[prev]) * inv_h[i], (x[prev] - x[i]) * inv_h[i]);
                prev = i;
            }
            let values = &mut self.weight[..n];
            function.evaluate(time, mx, my, sx, sy, values)?;
            if let Some(i) = values.iter().position(|v| !(*v > 0.0 && v.is_finite())) {
                return Err(Cause::Force(format!(
                    "the anisotropy's μ(γ + γ'') is {} at segment {i} (outer normal ({}, {})); \
                     it must be finite and > 0",
                    Shown(values[i]),
                    Shown(sx[i]),
                    Shown(sy[i])
                )));
            }
            for (a, v) in a.iter_mut().zip(values.iter()) {
                *a *= v;
            }
        }
        let turn = &self.rkb[..n];
        let power = flow.term.power;
        if power != 1.0 {
            for i in 0..n {
                let k = turn[i] * 0.5 * inv_h[i];
                if k.is_nan() || k <= 0.0 {
                    return Err(Cause::NotConvex {
                        segment: i,
                        curvature: k,
                    });
                }
                a[i] *= k.powf(power - 1.0);
            }
        }
        // k_i h_i = turn_i / 2.
        self.curvature_rate = numeric::sum(n, |i| a[i] * turn[i] * 0.5);
        let c = &mut self.node_coefficient[..n];
        for ((c, &a0), &a1) in c.iter_mut().zip(&a[..n - 1]).zip(&a[1..]) {
            *c = 0.5 * (a0 + a1);
        }
        c[n - 1] = 0.5 * (a[n - 1] + a[0]);
        Ok(())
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

    /// `∫ a k ds`, the rate at which the curvature term removes area, where the
    /// coefficient is not uniform (`None` where it is: then it is 2πIε).
    pub fn curvature_rate(&self) -> Option<f64> {
        self.uniform.is_none().then_some(self.curvature_rate)
    }

    /// The driving force at the nodes: the constant, or one value per node.
    pub fn force(&self) -> NodeValues<'_> {
        match self.constant_force {
            Some(c) => NodeValues::Constant(c),
            None => NodeValues::Values(&self.f),
        }
    }

    /// The coefficient `c_i` of the curvature term at the nodes: ε with the defaults.
    pub fn coefficient(&self) -> NodeValues<'_> {
        match self.uniform {
            Some(c) => NodeValues::Constant(c),
            None => NodeValues::Values(&self.node_coefficient),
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
    pub fn operator_row(&self, i: usize, next: usize) -> (f64, f64, f64) {
        operator_coefficients(
            self.coefficient().at(i),
            self.inv_h[i],
            self.inv_h[next],
            self.alpha[i],
        )
    }

    /// Writes `(L r)_i + f_i n_i`, the semidiscrete right-hand side of (2.1), at every
    /// node; `(x, y)` are the nodes the frame was made of.
    ///
    /// # Panics
    ///
    /// If `x` is longer than the frame, or `y`, `vx` or `vy` shorter than `x`.
    pub fn velocity(&self, x: &[f64], y: &[f64], vx: &mut [f64], vy: &mut [f64]) {
        let n = x.len();
        let force = self.force();
        let mut prev = n - 1;
        for i in 0..n {
            let next = cyclic_next(i, n);
            let (a, b, c) = self.operator_row(i, next);
            let (fx, fy) = force_term(force.at(i), (x[prev], y[prev]), (x[next], y[next]));
            vx[i] = a * x[prev] + b * x[i] + c * x[next] + fx;
            vy[i] = a * y[prev] + b * y[i] + c * y[next] + fy;
            prev = i;
        }
    }
}

/// A quantity at the nodes of a [`Frame`] (the driving force, the curvature term's
/// coefficient): the same everywhere, or one value per node.
#[derive(Debug, Clone, Copy)]
pub enum NodeValues<'a> {
    /// The same at every node.
    Constant(f64),
    /// One value per node.
    Values(&'a [f64]),
}

impl NodeValues<'_> {
    /// The value at node `i`.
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

/// `h_i k_i β_i` of α (2.2) at segment `i`, from its turn of (2.3), `1/h_i`, the
/// coefficient `eps` of the curvature term there and the force `f` there:
/// `k_i = turn_i / (2 h_i)` and `β_i = εk_i − f`, so it is `(turn_i / 2) β_i`.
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

/// A row of the operator L, `c_i((r_{i+1} − r_i)/h_{i+1} − (r_i − r_{i−1})/h_i)
/// + α_i (r_{i+1} − r_{i−1})/2`, as (coefficient of r_{i−1}, of r_i, of r_{i+1}), from
/// the node's coefficient `eps` = c_i (ε with the defaults), `1/h_i`, `1/h_{i+1}` and `α_i`.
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
