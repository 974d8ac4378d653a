//! Adaptive time steps: the tolerances of a run, the step-size controller, and why steps
//! were rejected.
//!
//! The loop of [`crate::evolve()`] drives both kinds of run; this file only decides sizes.
//! A step's error estimate is step doubling's: the distance between two half steps and
//! one full step (the shape distance, [`geometry::shape_distance`]) over `2^p − 1`, or, for
//! a first-order scheme whose extrapolation the run propagates, the distance between the
//! extrapolations of the half and the quarter steps over 3 (the extrapolation tableau),
//! divided by the tolerance `atol · R⁰ + rtol · R`, with `R = L/(2π)` the radius of the
//! circle as long as the current curve and `R⁰` that of the initial one: both tolerances
//! are fractions of the curve's size, so a curve in pixels and the same curve in metres
//! take the same steps. Where the run propagates a second-order solution, a step may
//! leave only its share `Δt/t_end` of the tolerance (error per unit step), so that the
//! steps' errors add up to at most the tolerance under a flow that does not amplify them.
//! Beside it, no segment may change by more than half its length between the two
//! (`AdaptiveRun::SEGMENT_FRACTION`): a shape distance within a tolerance larger than the
//! node spacing does not say whether the polygon is still the curve or a crumpled copy of
//! it.

use crate::checkpoint::Checkpoint;
use crate::error::{Cause, Error, Result};
use crate::evolve::{
    AdaptiveIteration, ConditionPolicy, Failure, RunOptions, StepControl, StepReport, Stepper,
};
use crate::geometry;
use crate::region::{node_ranges, CurvePart};
use crate::solution::Stats;
use crate::workspace;

/// Error-controlled time steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Adaptive {
    /// Largest error of a node position, as a fraction of the current curve's size
    /// `R = L/(2π)`: over the run where a step may leave its share `Δt/t_end` of it (a
    /// second-order solution propagated), of each step otherwise.
    pub rtol: f64,
    /// The same as a fraction of the initial curve's size: the floor of the tolerance as a
    /// shrinking curve's own size goes to zero.
    pub atol: f64,
    /// First step to try; `None` sizes it from the curve ([`crate::Stepper::time_to_move`]).
    pub first_dt: Option<f64>,
}

impl Default for Adaptive {
    /// `rtol = 1e-3`, `atol = 1e-6`: the defaults of SciPy's `solve_ivp`, read here as
    /// fractions of the curve's size; a picture of the curve does not change at 1e-3.
    fn default() -> Self {
        Self {
            rtol: 1e-3,
            atol: 1e-6,
            first_dt: None,
        }
    }
}

impl Adaptive {
    pub(crate) fn validate(&self) -> Result<()> {
        for (name, value) in [("rtol", self.rtol), ("atol", self.atol)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::InvalidParameter {
                    name,
                    value,
                    allowed: "rtol and atol must be finite and > 0 (fractions of the curve's size)",
                });
            }
        }
        if let Some(dt) = self.first_dt {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(Error::InvalidParameter {
                    name: "first_dt",
                    value: dt,
                    allowed: "the first step of an adaptive run must be finite and > 0",
                });
            }
        }
        Ok(())
    }

    /// The distance a node may be off after one step, for a curve of length `length` whose
    /// initial length was `initial_length`.
    pub(crate) fn tolerance(&self, initial_length: f64, length: f64) -> f64 {
        let size = |l: f64| l / (2.0 * std::f64::consts::PI);
        self.atol * size(initial_length) + self.rtol * size(length)
    }
}

/// How many step attempts an adaptive run rejected, by reason.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Rejections {
    /// The error estimate was above the tolerance, or a segment changed by more than half
    /// its length between the step's two solutions (part of the estimate).
    pub error: usize,
    /// The iterations (semi-implicit, Newton or Gauss–Seidel) did not converge.
    pub convergence: usize,
    /// A system failed the diagonal-dominance condition under [`crate::ConditionPolicy::Halve`].
    pub condition: usize,
    /// Neighbouring nodes crossed.
    pub crossing: usize,
    /// The grid degenerated (a scheme's own test, or the spacing ratio falling below
    /// [`Rejections::DEGENERATE_SPACING`]).
    pub degenerate: usize,
    /// The curve would vanish within the step, which was shortened to find when.
    pub collapse: usize,
    /// A singular or inaccurately solved system, or a non-finite state.
    pub other: usize,
}

impl Rejections {
    /// A step that takes the spacing ratio (shortest over longest local length) below this
    /// from above is rejected: the grid no longer resolves the curve.
    pub const DEGENERATE_SPACING: f64 = 1e-4;

    /// Total rejected attempts.
    pub fn total(&self) -> usize {
        self.error
            + self.convergence
            + self.condition
            + self.crossing
            + self.degenerate
            + self.collapse
            + self.other
    }

    pub(crate) fn count(&mut self, cause: &Cause) {
        let counter = match cause {
            Cause::NotConverged { .. }
            | Cause::NewtonNotConverged { .. }
            | Cause::SweepsNotConverged { .. } => &mut self.convergence,
            Cause::ConditionViolated { .. } => &mut self.condition,
            Cause::NodesCrossed { .. } => &mut self.crossing,
            Cause::Degenerate(_) => &mut self.degenerate,
            Cause::StepSizeTooSmall { .. } => &mut self.error,
            _ => &mut self.other,
        };
        *counter += 1;
    }
}

/// Whether a smaller step can cure what made a step fail: a force that cannot be
/// evaluated, a node outside a field's grid, or a condition violation the policy says to
/// raise cannot.
pub(crate) fn is_retryable(cause: &Cause, raise_on_condition: bool) -> bool {
    match cause {
        Cause::Force(_) | Cause::OutsideField { .. } => false,
        Cause::ConditionViolated { .. } => !raise_on_condition,
        _ => true,
    }
}

/// The PI step-size controller of Gustafsson, Lundh and Söderlind with the gains Hairer and
/// Wanner recommend for it, `Δt_new = Δt · s · err^(−0.7/k) · err_prev^(0.4/k)`, where
/// `err` is the error estimate over the tolerance and `k` is one more than the order of the
/// companion solution (its local error is `O(Δt^k)`); diffrax's `PIDController` with
/// `pcoeff = 0.4`, `icoeff = 0.3` is the same law. The integral part (`0.7/k`) sizes the
/// step to the error; the proportional part damps the step-size oscillation that a pure
/// `err^(−1/k)` rule shows where stability, not accuracy, limits the step, as it does
/// for the explicit scheme and for the stiff start of a traced contour.
///
/// Safety factor `s = 0.9`; a step grows at most 5 times and shrinks at most 5 times
/// (Hairer–Nørsett–Wanner's `facmax`, `facmin`), and does not grow in the step after a
/// rejection. A failed step (no estimate: the iterations did not converge, the nodes
/// crossed, …) is retried at a quarter of its size, CVODE's reduction after a failed
/// nonlinear solve.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Controller {
    previous_error: Option<f64>,
    after_rejection: bool,
}

impl Controller {
    const SAFETY: f64 = 0.9;
    const MAX_GROWTH: f64 = 5.0;
    const MAX_SHRINK: f64 = 0.2;
    /// Reduction after a failure without an estimate.
    pub(crate) const FAILURE_SHRINK: f64 = 0.25;
    /// Errors are floored here so that an exact step (a circle under the higher-order
    /// scheme) grows by the bounded factor instead of by infinity.
    const ERROR_FLOOR: f64 = 1e-10;

    /// The next step after an accepted one of `dt` with scaled error `error ≤ 1`, of an
    /// estimate whose local error is `O(Δt^k)`.
    pub(crate) fn accepted(&mut self, dt: f64, error: f64, k: f64) -> f64 {
        let error = error.max(Self::ERROR_FLOOR);
        let previous = self.previous_error.unwrap_or(error);
        let factor = Self::SAFETY * error.powf(-0.7 / k) * previous.powf(0.4 / k);
        let ceiling = if self.after_rejection {
            1.0
        } else {
            Self::MAX_GROWTH
        };
        self.previous_error = Some(error);
        self.after_rejection = false;
        dt * factor.clamp(Self::MAX_SHRINK, ceiling)
    }

    /// The retry after a step of `dt` rejected with scaled error `error > 1`.
    pub(crate) fn rejected(&mut self, dt: f64, error: f64, k: f64) -> f64 {
        self.after_rejection = true;
        let factor = Self::SAFETY * error.powf(-1.0 / k);
        dt * factor.clamp(Self::MAX_SHRINK, 1.0)
    }

    /// The retry after a step of `dt` that failed without an estimate.
    pub(crate) fn failed(&mut self, dt: f64) -> f64 {
        self.after_rejection = true;
        dt * Self::FAILURE_SHRINK
    }
}

/// What an adaptive run carries from one accepted step to the next besides the stepper's
/// state: saved with it in every [`Checkpoint`] of the run, so that a run continued from a
/// saved state (`RunOptions::resume_adaptive`) takes the steps the run it continues would
/// have taken, bit for bit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveState {
    /// Time of the state: an adaptive run's times are not on a grid `k · dt`.
    pub time: f64,
    /// The step the controller proposed to try next.
    pub proposed: f64,
    /// The controller's error history (`None` before the first accepted step).
    pub previous_error: Option<f64>,
    /// Whether the last attempt was rejected (true only in a breakdown's last state).
    pub after_rejection: bool,
    /// Length of the run's initial curve, whose size `R⁰` scales `atol`.
    pub initial_length: f64,
    /// Whether a region's contact search has limited a step, which caps the growth of
    /// every later step.
    pub contact_limited: bool,
}

impl AdaptiveState {
    const TIME: &'static str = "adaptive_time";
    const PROPOSED: &'static str = "adaptive_proposed";
    const PREVIOUS_ERROR: &'static str = "adaptive_previous_error";
    const AFTER_REJECTION: &'static str = "adaptive_after_rejection";
    const INITIAL_LENGTH: &'static str = "adaptive_initial_length";
    const CONTACT_LIMITED: &'static str = "adaptive_contact_limited";

    /// Adds the state's numbers to a stepper's checkpoint (the steppers' own names never
    /// begin with `adaptive_`).
    pub fn write(&self, checkpoint: Checkpoint) -> Checkpoint {
        checkpoint
            .number(Self::TIME, self.time)
            .number(Self::PROPOSED, self.proposed)
            .optional(Self::PREVIOUS_ERROR, self.previous_error)
            .number(
                Self::AFTER_REJECTION,
                f64::from(u8::from(self.after_rejection)),
            )
            .number(Self::INITIAL_LENGTH, self.initial_length)
            .number(
                Self::CONTACT_LIMITED,
                f64::from(u8::from(self.contact_limited)),
            )
    }

    /// The state [`Self::write`] added to `checkpoint`, `None` for a fixed-step run's.
    pub fn read(checkpoint: &Checkpoint) -> Result<Option<Self>> {
        if checkpoint.read_number(Self::TIME).is_err() {
            return Ok(None);
        }
        Ok(Some(Self {
            time: checkpoint.read_number(Self::TIME)?,
            proposed: checkpoint.read_number(Self::PROPOSED)?,
            previous_error: checkpoint.read_optional(Self::PREVIOUS_ERROR)?,
            after_rejection: checkpoint.read_number(Self::AFTER_REJECTION)? != 0.0,
            initial_length: checkpoint.read_number(Self::INITIAL_LENGTH)?,
            // A checkpoint written before the flag was kept has none: read as unlimited,
            // which is what its run's continuation assumed then.
            contact_limited: checkpoint
                .read_number(Self::CONTACT_LIMITED)
                .is_ok_and(|v| v != 0.0),
        }))
    }
}

/// The state of an adaptive run between its steps: the controller, the step to try next,
/// and the buffers an attempt needs, allocated once.
pub(crate) struct AdaptiveRun {
    tolerances: Adaptive,
    policy: ConditionPolicy,
    controller: Controller,
    /// The step to try next.
    proposed: f64,
    /// Below this a step is not tried: the run breaks down (or, near extinction, collapses).
    floor: f64,
    /// The run's span `T`, over which the tolerance is shared out (error per unit step, and
    /// the iterations').
    span: f64,
    initial_length: f64,
    /// Spacing ratio of the current state.
    spacing: f64,
    /// The state before the attempt, to return to when it is rejected.
    backup: Checkpoint,
    /// Step doubling's companion: the nodes after one step of the full size, and the
    /// curves they form (a region's; empty for one curve).
    cx: Vec<f64>,
    cy: Vec<f64>,
    layout: Vec<CurvePart>,
    /// [`AdaptiveRun::SEGMENT_FRACTION`] of each segment's length in the state the step
    /// starts from: how far step doubling's two solutions may differ in it.
    segment_limit: Vec<f64>,
    /// The curves the limits were made for (a region's; empty for one curve).
    limit_layout: Vec<CurvePart>,
    /// Whether a region's contact search has limited a step: the steps then grow at most
    /// by [`AdaptiveRun::CONTACT_GROWTH`].
    contact_limited: bool,
    /// The half steps, then the extrapolation of the quarter steps
    /// ([`AdaptiveRun::attempt`]).
    hx: Vec<f64>,
    hy: Vec<f64>,
}

impl AdaptiveRun {
    /// Most solves of an iterated scheme's step before it is retried smaller.
    const MAX_SOLVES: usize = 10;
    /// Most growth of a step after one that a region's contact search refused.
    const CONTACT_GROWTH: f64 = 1.1;
    /// The iterations stop at this fraction of the step's position tolerance.
    const ITERATION_FRACTION: f64 = 0.1;
    /// Relative round-off of a polygon's length below which the iterations' length test
    /// cannot go (a sum of n terms rounds to about n · 1.1e-16 of it; 1e-12 holds to
    /// n = 10⁴ and beyond).
    const LENGTH_ROUNDING: f64 = 1e-12;
    /// How far the step's two solutions (its half steps and its full step) may differ in a
    /// segment, as a fraction of the segment's length, whatever the tolerance. The shape
    /// distance cannot tell a crumpled polygon from the curve when the crumples are smaller
    /// than the tolerance, and a tolerance of the curve's size can exceed the node spacing
    /// (`rtol · n / 2π` spacings on an evenly spaced curve: 1.3 for the traced horse's 2644
    /// nodes at rtol 3e-3, where the explicit scheme folded the polygon within it). The
    /// change of a segment is what turns or shortens it: at half its length it turns by at
    /// most 27° a step, and a zigzag at the stability limit, which the estimate sees as
    /// twice its amplitude, stays below a quarter of the spacing (turns of 53°; the fold
    /// test is 172°). A displacement shared by neighbouring nodes is not limited.
    const SEGMENT_FRACTION: f64 = 0.5;

    /// Sizes the first step from the curve: the time in which its fastest node moves by
    /// the tolerance ([`Stepper::time_to_move`]), or a millionth of the run when the
    /// stepper cannot tell; the controller grows it fivefold a step from there.
    pub(crate) fn new(
        tolerances: Adaptive,
        stepper: &dyn Stepper,
        options: &RunOptions,
    ) -> Result<Self> {
        let x = stepper.x();
        let initial_length = total_length(stepper);
        let tolerance = tolerances.tolerance(initial_length, initial_length);
        let span = options.t_end;
        let floor = RunOptions::MIN_TIME.max(1e-12 * span);
        let first = tolerances
            .first_dt
            .or_else(|| stepper.time_to_move(tolerance))
            .unwrap_or(1e-6 * span);
        let mut backup = Checkpoint::default();
        stepper.save_into(&mut backup);
        Ok(Self {
            tolerances,
            policy: options.condition,
            controller: Controller::default(),
            proposed: first.clamp(floor, span.max(floor)),
            floor,
            span: span.max(floor),
            initial_length,
            spacing: stepper.spacing_ratio(),
            backup,
            cx: workspace::zeros(x.len())?,
            cy: workspace::zeros(x.len())?,
            layout: Vec::new(),
            segment_limit: workspace::zeros(x.len())?,
            limit_layout: Vec::new(),
            contact_limited: false,
            hx: workspace::zeros(x.len())?,
            hy: workspace::zeros(x.len())?,
        })
    }

    /// The state to save with the stepper's at `time`.
    pub(crate) fn state(&self, time: f64) -> AdaptiveState {
        AdaptiveState {
            time,
            proposed: self.proposed,
            previous_error: self.controller.previous_error,
            after_rejection: self.controller.after_rejection,
            initial_length: self.initial_length,
            contact_limited: self.contact_limited,
        }
    }

    /// Goes on from a saved [`AdaptiveState`] instead of the first step sized from the curve.
    pub(crate) fn restore(&mut self, state: &AdaptiveState) {
        self.proposed = state.proposed;
        self.controller = Controller {
            previous_error: state.previous_error,
            after_rejection: state.after_rejection,
        };
        self.initial_length = state.initial_length;
        self.contact_limited = state.contact_limited;
    }

    /// Takes one accepted step from `time` towards `limit` (a save time or `t_end`, which
    /// it does not pass), rejecting and retrying smaller as often as it takes; returns the
    /// time reached and the work of the accepted attempt.
    pub(crate) fn step(
        &mut self,
        stepper: &mut dyn Stepper,
        time: f64,
        limit: f64,
        stats: &mut Stats,
    ) -> std::result::Result<(f64, StepReport), Failure> {
        let length = total_length(stepper);
        let tolerance = self.tolerances.tolerance(self.initial_length, length);
        loop {
            // A proposal too small to move the time (a continued state's: the fuzz driver
            // found steps of 0) is raised to the floor. Only then: the halving that locates a
            // collapse goes below the floor on purpose.
            let proposed = if time + self.proposed > time {
                self.proposed
            } else {
                self.floor
            };
            // A step within 10 % of the limit is stretched to it rather than leave a sliver.
            let target = if time + 1.1 * proposed >= limit {
                limit
            } else {
                time + proposed
            };
            let dt = target - time;
            // The collapse time is located to `rtol` of the time: the run ends once the
            // curve would vanish within that, and a step that would cross it is halved
            // until the curve survives it.
            if stepper.is_collapsing((self.tolerances.rtol * target).max(self.floor)) {
                return Err(Failure::Collapsed);
            }
            if stepper.is_collapsing(dt) {
                stats.rejected.collapse += 1;
                self.proposed = 0.5 * dt;
                continue;
            }
            // Error per unit step where the run propagates a second-order solution whose error
            // the estimate is (`Self::per_unit_step`): a step may leave its share dt/T of the
            // tolerance, so that the steps' errors add up to at most the tolerance over the run
            // of a flow that does not amplify them. Not below what the iterations deliver:
            // they stop at a tenth of the step's tolerance, and not below the round-off of a
            // length sum.
            let share = (tolerance * dt / self.span)
                .max(Self::LENGTH_ROUNDING / Self::ITERATION_FRACTION * length);
            let per_unit_step = Self::per_unit_step(stepper);
            let control = StepControl::adaptive(
                self.policy,
                AdaptiveIteration {
                    tol: Self::ITERATION_FRACTION * share,
                    max_solves: Self::MAX_SOLVES,
                },
            );
            stepper.save_into(&mut self.backup);
            self.set_segment_limits(stepper);
            let step_tolerance = if per_unit_step { share } else { tolerance };
            let failure = match self.attempt(stepper, dt, step_tolerance, &control) {
                Ok((report, error, k)) => {
                    // A step that changed a region's topology counts as one at the tolerance.
                    let error = error.unwrap_or(1.0);
                    // The error over the share falls one order slower than the error.
                    let k = if per_unit_step { k - 1.0 } else { k };
                    let spacing = stepper.spacing_ratio();
                    // A NaN ratio counts as degenerate, but for a region whose curves all
                    // vanished in the step (the run then ends as collapsed).
                    let degenerates = (spacing < Rejections::DEGENERATE_SPACING
                        || spacing.is_nan())
                        && self.spacing >= Rejections::DEGENERATE_SPACING
                        && !stepper.x().is_empty();
                    if error <= 1.0 && !degenerates {
                        self.spacing = spacing;
                        self.proposed = self.controller.accepted(dt, error, k);
                        if self.contact_limited {
                            self.proposed = self.proposed.min(Self::CONTACT_GROWTH * dt);
                        }
                        return Ok((target, report));
                    }
                    self.put_back(stepper)?;
                    if degenerates {
                        self.proposed = self.controller.failed(dt);
                        Cause::Degenerate(format!(
                            "the step took the spacing ratio to {spacing:.2e}, below {}: \
                             redistribute or take more nodes",
                            Rejections::DEGENERATE_SPACING
                        ))
                    } else if error.is_finite() {
                        self.proposed = self.controller.rejected(dt, error, k);
                        Cause::StepSizeTooSmall { dt, error }
                    } else {
                        self.proposed = self.controller.failed(dt);
                        Cause::NonFinite
                    }
                }
                Err(cause) => {
                    self.put_back(stepper)?;
                    if !is_retryable(&cause, self.policy == ConditionPolicy::Raise) {
                        return Err(Failure::Breakdown(cause));
                    }
                    self.proposed = match cause {
                        // Sized to the limit it broke; the steps after it grow slowly, so
                        // that a front of constant speed is not refused every other step.
                        Cause::ContactStepTooLong { moved, limit } => {
                            self.contact_limited = true;
                            self.controller.failed(dt).max(0.9 * dt * limit / moved)
                        }
                        _ => self.controller.failed(dt),
                    };
                    cause
                }
            };
            stats.rejected.count(&failure);
            // A NaN proposal ends the run too instead of looping.
            if self.proposed < self.floor || self.proposed.is_nan() {
                return Err(if stepper.is_collapsing(2.0 * dt) {
                    Failure::Collapsed
                } else {
                    Failure::Breakdown(failure)
                });
            }
        }
    }

    /// [`Self::SEGMENT_FRACTION`] of each segment of the current state, for the next step.
    fn set_segment_limits(&mut self, stepper: &dyn Stepper) {
        let (x, y) = (stepper.x(), stepper.y());
        self.limit_layout.clear();
        self.limit_layout
            .extend_from_slice(stepper.curves().unwrap_or_default());
        self.segment_limit.clear();
        self.segment_limit.resize(x.len(), 0.0);
        let mut limit = |r: std::ops::Range<usize>| {
            let (x, y) = (&x[r.clone()], &y[r.clone()]);
            let m = x.len();
            let mut j = m.wrapping_sub(1);
            for (i, l) in self.segment_limit[r].iter_mut().enumerate() {
                *l = Self::SEGMENT_FRACTION * (x[i] - x[j]).hypot(y[i] - y[j]);
                j = i;
            }
        };
        match stepper.curves().filter(|p| p.len() > 1) {
            Some(parts) => node_ranges(parts).for_each(limit),
            None => limit(0..x.len()),
        }
    }

    /// Whether a step's error is tested per unit step: where the run propagates a
    /// second-order solution and the estimate is that solution's error, the higher-order
    /// scheme's half steps or a first-order scheme's extrapolation ([`Self::attempt`]). A
    /// first-order solution's estimate is `O(Δt²)`: a share `Δt/T` of the tolerance makes
    /// `Δt ∝ rtol` and the steps of a run `∝ 1/rtol` (surface diffusion of Figure 5.2 at
    /// rtol 1e-3: 89 888 steps against 110, measured), and a run over many time scales
    /// cannot start (the traced horse under surface diffusion to t = 2e9: the error 1e6
    /// times the share at the floor `1e-12 · t_end`). Those runs (surface diffusion, a
    /// region of several curves of a first-order scheme) test error per step.
    fn per_unit_step(stepper: &dyn Stepper) -> bool {
        stepper.order() >= 2 || stepper.extrapolates()
    }

    /// One attempt of `dt`: the step, its error estimate over `tolerance` and the `k` of
    /// the estimate's local error `O(Δt^k)`. The step of `dt` is the companion of two steps
    /// of `dt/2`: Richardson's estimate of their error is their distance over `2^p − 1` for
    /// a scheme of order `p`, and `k = p + 1`. A stepper that propagates a first-order
    /// scheme's extrapolation ([`Stepper::extrapolates`]) takes four steps of `dt/4` as
    /// well, the third row of the extrapolation tableau: `T₂₂ = 2 r_{dt/2} − r_{dt}` and
    /// `T₃₂ = 2 r_{dt/4} − r_{dt/2}` are second order, the run goes on from `T₃₂`, and its
    /// error is estimated as `|T₃₂ − T₂₂| / 3` with `k = 3`. The estimate of the half steps
    /// alone would be that of the first-order solution, not of the one propagated.
    /// Beside the distance, the largest change of a segment between the half steps and the
    /// full step over `2^p − 1` and the segment's limit ([`Self::SEGMENT_FRACTION`]), where
    /// that is larger. The error is `None` where the two end with different curves (a
    /// region's contact reconnected in one and not in the other): the change of topology is
    /// no error of the time discretisation, and the half steps, the finer, are kept.
    fn attempt(
        &mut self,
        stepper: &mut dyn Stepper,
        dt: f64,
        tolerance: f64,
        control: &StepControl,
    ) -> std::result::Result<(StepReport, Option<f64>, f64), Cause> {
        let mut report = stepper.step(dt, control)?;
        // A topological change alters the number of nodes; the buffers grow only then.
        self.cx.clear();
        self.cx.extend_from_slice(stepper.x());
        self.cy.clear();
        self.cy.extend_from_slice(stepper.y());
        self.layout.clear();
        self.layout
            .extend_from_slice(stepper.curves().unwrap_or_default());
        self.put_back(stepper).map_err(|_| Cause::NonFinite)?;
        report.absorb(stepper.step(0.5 * dt, control)?);
        report.absorb(stepper.step(0.5 * dt, control)?);
        if stepper.curves().unwrap_or_default() != self.layout.as_slice() {
            return Ok((report, None, 2.0));
        }
        let p = stepper.order();
        let richardson = f64::from((1u32 << p) - 1);
        // A region's step that changed its curves alike in both solutions is measured by the
        // segments of the half steps' curves, the only ones it has.
        if self.limit_layout != self.layout {
            self.set_segment_limits(stepper);
        }
        let parts = (!self.layout.is_empty()).then_some(self.layout.as_slice());
        let change =
            largest_change(stepper, &self.cx, &self.cy, parts, &self.segment_limit) / richardson;
        if !stepper.extrapolates() {
            let distance = largest_distance(stepper, &self.cx, &self.cy, parts) / tolerance;
            return Ok((
                report,
                Some(nan_max(distance / richardson, change)),
                f64::from(p + 1),
            ));
        }
        // One curve (a region extrapolates only one): T₂₂ into c, the half steps into h.
        for (c, &h) in self.cx.iter_mut().zip(stepper.x()) {
            *c = h + (h - *c);
        }
        for (c, &h) in self.cy.iter_mut().zip(stepper.y()) {
            *c = h + (h - *c);
        }
        self.hx.clear();
        self.hx.extend_from_slice(stepper.x());
        self.hy.clear();
        self.hy.extend_from_slice(stepper.y());
        self.put_back(stepper).map_err(|_| Cause::NonFinite)?;
        for _ in 0..4 {
            report.absorb(stepper.step(0.25 * dt, control)?);
        }
        if stepper.curves().unwrap_or_default() != self.layout.as_slice() {
            return Ok((report, None, 2.0));
        }
        // T₃₂ into h.
        for (h, &q) in self.hx.iter_mut().zip(stepper.x()) {
            *h = q + (q - *h);
        }
        for (h, &q) in self.hy.iter_mut().zip(stepper.y()) {
            *h = q + (q - *h);
        }
        let distance = geometry::shape_distance(&self.hx, &self.hy, &self.cx, &self.cy) / tolerance;
        stepper.accept_extrapolation(&self.hx, &self.hy)?;
        Ok((report, Some(nan_max(distance / 3.0, change)), 3.0))
    }

    /// Returns the stepper to the state before the attempt.
    fn put_back(&self, stepper: &mut dyn Stepper) -> std::result::Result<(), Failure> {
        stepper.restore(&self.backup).map_err(|e| {
            Failure::Breakdown(Cause::Degenerate(format!(
                "the state before a rejected step could not be restored: {e}"
            )))
        })
    }
}

/// [`geometry::shape_distance`] of the stepper's curve from the companion's, curve by curve
/// for a region's `parts` (whose nodes follow one another).
fn largest_distance(
    stepper: &dyn Stepper,
    cx: &[f64],
    cy: &[f64],
    parts: Option<&[CurvePart]>,
) -> f64 {
    let (x, y) = (stepper.x(), stepper.y());
    largest_per_curve(x.len(), parts, |r| {
        geometry::shape_distance(&x[r.clone()], &y[r.clone()], &cx[r.clone()], &cy[r])
    })
}

/// [`geometry::largest_segment_change`] between the stepper's curve and the companion's,
/// against `limit`, curve by curve for a region's `parts`.
fn largest_change(
    stepper: &dyn Stepper,
    cx: &[f64],
    cy: &[f64],
    parts: Option<&[CurvePart]>,
    limit: &[f64],
) -> f64 {
    let (x, y) = (stepper.x(), stepper.y());
    largest_per_curve(x.len(), parts, |r| {
        geometry::largest_segment_change(
            &x[r.clone()],
            &y[r.clone()],
            &cx[r.clone()],
            &cy[r.clone()],
            &limit[r],
        )
    })
}

/// The largest of `measure` over the node ranges of a region's `parts`, or of the one curve
/// of `n` nodes; 0 for no nodes (a region whose last curves vanished in the step).
fn largest_per_curve(
    n: usize,
    parts: Option<&[CurvePart]>,
    measure: impl Fn(std::ops::Range<usize>) -> f64,
) -> f64 {
    if n == 0 {
        return 0.0;
    }
    match parts.filter(|p| p.len() > 1) {
        Some(parts) => node_ranges(parts).map(measure).fold(0.0, nan_max),
        None => measure(0..n),
    }
}

/// The larger of the two, or NaN where either is (`f64::max` would drop a NaN).
fn nan_max(a: f64, b: f64) -> f64 {
    if b > a || b.is_nan() {
        b
    } else {
        a
    }
}

/// The length of the stepper's curve, or the sum of a region's.
fn total_length(stepper: &dyn Stepper) -> f64 {
    let (x, y) = (stepper.x(), stepper.y());
    match stepper.curves().filter(|p| p.len() != 1) {
        None => geometry::length(x, y),
        Some(parts) => node_ranges(parts)
            .map(|r| geometry::length(&x[r.clone()], &y[r]))
            .sum(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_controller_sizes_the_step_to_the_error_and_bounds_the_change() {
        let mut c = Controller::default();
        // err = 0.25, k = 2, no history: 0.9 · 0.25^(−0.35) · 0.25^(0.2) = 0.9 · 4^0.15.
        let next = c.accepted(1.0, 0.25, 2.0);
        assert!((next - 0.9 * 4f64.powf(0.15)).abs() < 1e-15, "{next}");
        // An exact step grows by the bound, not by infinity.
        assert_eq!(c.accepted(1.0, 0.0, 2.0), 5.0);
        // A rejection at err = 16 shrinks by 0.9 / 4 = 0.225, and the next step may not grow.
        assert!((c.rejected(1.0, 16.0, 2.0) - 0.225).abs() < 1e-15);
        assert_eq!(c.accepted(1.0, 1e-6, 2.0), 1.0);
        // A huge error shrinks by at most 5.
        assert_eq!(c.rejected(1.0, 1e30, 2.0), 0.2);
        assert_eq!(c.failed(1.0), 0.25);
    }

    #[test]
    fn the_tolerance_is_a_fraction_of_the_curve_size() {
        let a = Adaptive::default();
        let two_pi = 2.0 * std::f64::consts::PI;
        let tol = a.tolerance(two_pi, 0.5 * two_pi);
        assert!((tol - (1e-6 + 0.5e-3)).abs() < 1e-18, "{tol}");
        // A curve scaled by 100 has a tolerance 100 times larger.
        assert!((a.tolerance(100.0 * two_pi, 50.0 * two_pi) - 100.0 * tol).abs() < 1e-15);
    }

    #[test]
    fn the_adaptive_state_comes_back_from_its_checkpoint_with_the_contact_limit() {
        let state = AdaptiveState {
            time: 0.25,
            proposed: 1e-3,
            previous_error: Some(0.5),
            after_rejection: false,
            initial_length: 7.0,
            contact_limited: true,
        };
        let checkpoint = state.write(Checkpoint::new("higher-order"));
        assert_eq!(AdaptiveState::read(&checkpoint).unwrap(), Some(state));
        // A checkpoint written before the flag was kept reads as not limited.
        let mut old = checkpoint.clone();
        old.numbers
            .retain(|(name, _)| name != AdaptiveState::CONTACT_LIMITED);
        let read = AdaptiveState::read(&old).unwrap().unwrap();
        assert_eq!(
            read,
            AdaptiveState {
                contact_limited: false,
                ..state
            }
        );
    }

    #[test]
    fn bad_tolerances_are_refused_with_their_name() {
        for (rtol, atol, first_dt, name) in [
            (0.0, 1e-6, None, "rtol"),
            (f64::NAN, 1e-6, None, "rtol"),
            (1e-3, -1.0, None, "atol"),
            (1e-3, f64::INFINITY, None, "atol"),
            (1e-3, 1e-6, Some(0.0), "first_dt"),
        ] {
            let a = Adaptive {
                rtol,
                atol,
                first_dt,
            };
            match a.validate() {
                Err(Error::InvalidParameter { name: got, .. }) => assert_eq!(got, name),
                other => panic!("{name}: {other:?}"),
            }
        }
    }
}
