//! The one time loop: stepping, saving, observing and stopping, for every flow.

use crate::checkpoint::Checkpoint;
use crate::error::{Breakdown, Cause, Error, Result};
use crate::geometry;
use crate::region::{node_ranges, CurvePart};
use crate::solution::{Solution, StopReason};
use crate::stationary::{Stationary, StationaryMeasure};
use crate::step_size::{Adaptive, AdaptiveRun, AdaptiveState};

/// Counters of one step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StepReport {
    /// Linear solves made.
    pub solves: u32,
    /// Solves whose matrix failed the diagonal-dominance condition.
    pub condition_violations: u32,
    /// Sweeps of iterative linear solvers (Gauss–Seidel); 0 for direct solves.
    pub sweeps: u32,
}

impl StepReport {
    pub(crate) fn absorb(&mut self, other: StepReport) {
        self.solves += other.solves;
        self.condition_violations += other.condition_violations;
        self.sweeps += other.sweeps;
    }
}

/// What to do when a system fails the diagonal-dominance condition (3.6)/(3.15).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConditionPolicy {
    /// Solve anyway and count it (the paper notes the solver is more robust than the
    /// sufficient condition suggests).
    Count,
    /// Stop the run with a breakdown.
    Raise,
    /// Redo the step as two steps of half the size (recursively).
    Halve,
}

impl ConditionPolicy {
    /// The name used in the Python API.
    pub fn name(self) -> &'static str {
        match self {
            Self::Count => "count",
            Self::Raise => "raise",
            Self::Halve => "halve",
        }
    }

    /// Parses a name; the error lists the valid ones.
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "count" => Ok(Self::Count),
            "raise" => Ok(Self::Raise),
            "halve" => Ok(Self::Halve),
            _ => Err(Error::Unsupported(format!(
                "unknown condition policy \"{name}\": choose \"count\", \"raise\" or \"halve\""
            ))),
        }
    }
}

/// Passed to every step so that a scheme can apply the condition policy at each solve,
/// and, in an adaptive run, the iterations' tolerance.
#[derive(Debug, Clone, Copy)]
pub struct StepControl {
    policy: ConditionPolicy,
    adaptive: Option<AdaptiveIteration>,
}

/// How an adaptive run wants the iterated schemes to iterate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveIteration {
    /// Stop once the length changes by at most this (a tenth of the step's share of the
    /// position tolerance, as CVODE's nonlinear convergence coefficient 0.1: the
    /// iteration's error then stays below the time error the controller admits).
    pub tol: f64,
    /// Most solves before the step is rejected and retried smaller (fewer than a fixed run's
    /// cap: iterations that need more are contracting slowly, and a smaller step is cheaper).
    pub max_solves: usize,
}

impl StepControl {
    /// Control that counts violations and never aborts (for driving a stepper by hand).
    pub fn counting() -> Self {
        Self {
            policy: ConditionPolicy::Count,
            adaptive: None,
        }
    }

    /// Control of a step of an adaptive run: the iterated schemes iterate to `iteration`
    /// instead of their own [`crate::Iteration`] rule.
    pub fn adaptive(policy: ConditionPolicy, iteration: AdaptiveIteration) -> Self {
        Self {
            policy,
            adaptive: Some(iteration),
        }
    }

    /// The adaptive run's iteration settings, `None` in a fixed-step run.
    pub fn adaptive_iteration(&self) -> Option<AdaptiveIteration> {
        self.adaptive
    }

    /// Records a violation (`Some(first failing row)`) and aborts the step unless the
    /// policy is to count.
    pub fn check_condition(
        &self,
        violation: Option<usize>,
        dt: f64,
        report: &mut StepReport,
    ) -> std::result::Result<(), Cause> {
        match violation {
            None => Ok(()),
            Some(node) => {
                report.condition_violations += 1;
                if self.policy == ConditionPolicy::Count {
                    Ok(())
                } else {
                    Err(Cause::ConditionViolated { node, dt })
                }
            }
        }
    }
}

/// A flow discretised in space and time: the state and one step of it.
///
/// `step` must leave the state untouched when it fails, so that the loop can keep the
/// last good state and retry with a smaller step.
pub trait Stepper {
    /// x coordinates of the current nodes.
    fn x(&self) -> &[f64];
    /// y coordinates of the current nodes.
    fn y(&self) -> &[f64];
    /// Advances the state by `dt`, which must be finite and > 0. [`evolve`] checks its
    /// [`RunOptions`] before any step; a stepper driven by hand gets no check: a negative
    /// `dt` runs the flow backwards, and a zero, infinite or NaN one ends in an error or a
    /// state of no meaning.
    fn step(&mut self, dt: f64, control: &StepControl) -> std::result::Result<StepReport, Cause>;
    /// Shortest over longest local length, as this discretisation defines it.
    fn spacing_ratio(&self) -> f64;
    /// Whether the curve will shrink to a point within `dt`.
    fn is_collapsing(&self, dt: f64) -> bool;
    /// Segment lengths of the last linear system (the weights of the papers' norms).
    fn system_lengths(&self) -> &[f64];
    /// Everything the next step needs of the current state.
    fn checkpoint(&self) -> Checkpoint;
    /// [`Stepper::checkpoint`] into `into`, reusing its buffers: an adaptive run keeps the
    /// state before every attempt in one checkpoint, to return to it when the attempt is
    /// rejected. The three steppers of the crate allocate nothing once `into` has held one
    /// of their states; this default does.
    fn save_into(&self, into: &mut Checkpoint) {
        *into = self.checkpoint();
    }
    /// Order in time of the step.
    fn order(&self) -> u32 {
        1
    }
    /// Whether an adaptive run propagates the extrapolation of this stepper's steps
    /// ([`Stepper::accept_extrapolation`]) instead of its steps: where that is stable for its
    /// scheme. Such a run takes steps of Δt, Δt/2 and Δt/4 and goes on from the second-order
    /// `T₃₂` of their extrapolation tableau ([`crate::step_size`]).
    fn extrapolates(&self) -> bool {
        false
    }
    /// Takes `(x, y)` as the nodes of the state the last steps made (called only where
    /// [`Stepper::extrapolates`]), checking them as it checks a step's (an `Err` rejects the
    /// attempt).
    fn accept_extrapolation(&mut self, _x: &[f64], _y: &[f64]) -> std::result::Result<(), Cause> {
        Ok(())
    }
    /// About how long the flow takes to move the fastest node by `distance`, from the
    /// current state: the first step of an adaptive run. `None`: unknown (the run then
    /// starts at a millionth of its span and lets the controller grow it).
    fn time_to_move(&self, _distance: f64) -> Option<f64> {
        None
    }
    /// Puts back a state [`Stepper::checkpoint`] took (of a stepper made the same way,
    /// from the same initial curve); the next step is then the one the run would have taken.
    fn restore(&mut self, checkpoint: &Checkpoint) -> Result<()>;
    /// The curves of a region's state, in the order of [`Stepper::x`]; `None` for a
    /// stepper of one curve.
    fn curves(&self) -> Option<&[CurvePart]> {
        None
    }
    /// Evaluates the flow at the current state again, for the next step: something the
    /// flow reads besides the curve (the region seen by a [`crate::region::BeforeStep`])
    /// has changed since the stepper evaluated it. A stepper whose flow reads only its
    /// curve needs nothing.
    fn renew_frame(&mut self) -> std::result::Result<(), Cause> {
        Ok(())
    }
}

/// What an observer sees after each step.
#[derive(Debug)]
pub struct StepView<'a> {
    /// Number of the step just completed (1-based).
    pub step: usize,
    /// Time reached.
    pub time: f64,
    /// Current nodes.
    pub x: &'a [f64],
    /// Current nodes.
    pub y: &'a [f64],
    /// Segment lengths of the last linear system of the step.
    pub system_lengths: &'a [f64],
    /// Linear solves of the step.
    pub solves: u32,
    /// The curves of a region's state, in the order of `x` (`None` for a stepper of one
    /// curve): which nodes belong together.
    pub curves: Option<&'a [CurvePart]>,
}

/// Whether to go on after an observation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// Keep stepping.
    Continue,
    /// End the run with [`StopReason::Callback`].
    Stop,
}

/// A state the run saves, with the diagnostics the [`Solution`] keeps of it, and the
/// stepper it is the state of, whose [`Stepper::checkpoint`] a store keeps to continue from.
pub struct SavedState<'a> {
    /// The stepper, as it is after the saved step.
    pub stepper: &'a dyn Stepper,
    /// Steps taken to the state (of the whole run, a continued one's included).
    pub step: usize,
    /// The run's counters up to the state (of this call: a continuation counts from 0).
    pub stats: &'a crate::Stats,
    /// Time of the state.
    pub time: f64,
    /// Nodes.
    pub x: &'a [f64],
    /// Nodes.
    pub y: &'a [f64],
    /// Fourth-order area (4.7).
    pub area: f64,
    /// Polygon area (4.8).
    pub polygon_area: f64,
    /// Polygon length.
    pub length: f64,
    /// The stepper's [`Stepper::spacing_ratio`].
    pub spacing_ratio: f64,
    /// Linear solves of the step that made the state (0 for the initial one).
    pub solves: u32,
    /// The curves of a region's state ([`Stepper::curves`]).
    pub curves: Option<&'a [CurvePart]>,
    /// An adaptive run's step sizes since the previous saved state (empty for fixed steps
    /// and for the first state), so that a store keeps them all with
    /// [`RunOptions::keep_states`] off.
    pub step_sizes: &'a [f64],
    /// An adaptive run's controller state, which [`SavedState::checkpoint`] adds.
    pub adaptive: Option<AdaptiveState>,
}

impl SavedState<'_> {
    /// Everything a run continued from this state needs: the stepper's checkpoint and, in an
    /// adaptive run, the time and the controller's state ([`AdaptiveState`]).
    pub fn checkpoint(&self) -> Checkpoint {
        with_adaptive(self.stepper.checkpoint(), self.adaptive)
    }
}

/// `checkpoint` with an adaptive run's state added.
fn with_adaptive(checkpoint: Checkpoint, adaptive: Option<AdaptiveState>) -> Checkpoint {
    match adaptive {
        Some(state) => state.write(checkpoint),
        None => checkpoint,
    }
}

/// Called after every step, and with every state the run saves.
pub trait Observer {
    /// Looks at the state after a step.
    fn observe(&mut self, view: &StepView<'_>) -> Control;

    /// Gets each saved state (the initial and the last among them) as it is saved, so that
    /// a long run can stream its states to a file with [`RunOptions::keep_states`] off and
    /// keep its memory flat. [`Control::Stop`] ends the run as a callback's stop does (an
    /// observer that failed to write says so by its own means).
    fn saved(&mut self, _state: &SavedState<'_>) -> Control {
        Control::Continue
    }
}

/// An observer that never stops the run.
pub struct NoObserver;

impl Observer for NoObserver {
    fn observe(&mut self, _view: &StepView<'_>) -> Control {
        Control::Continue
    }
}

/// How long the steps are.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepSize {
    /// Steps of this size (the papers' runs); the last one is shortened to land on `t_end`.
    Fixed(f64),
    /// Steps sized to the error estimate ([`crate::step_size`]).
    Adaptive(Adaptive),
}

/// When to step and what to keep.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// Fixed or adaptive steps.
    pub step_size: StepSize,
    /// Final time; the last step is shortened to land on it.
    pub t_end: f64,
    /// Save every k-th step (the initial and the last state are always saved).
    pub save_every: usize,
    /// Times, increasing and within `(0, t_end]`, at which a state is saved as well: the
    /// step before each is shortened to land on it exactly (in a fixed-step run the next
    /// step then goes on to the grid point `k · dt` it was heading for).
    pub save_at: Vec<f64>,
    /// Reaction to a failed diagonal-dominance condition.
    pub condition: ConditionPolicy,
    /// Deepest recursion of [`ConditionPolicy::Halve`] (Δt / 2^depth) in a fixed-step run.
    pub max_halvings: u32,
    /// Steps already taken when the stepper's state was restored from a [`Checkpoint`]: the
    /// run goes on from step `first_step + 1` at time `first_step · dt`, on the time grid
    /// of the run it continues (step k ends at `k · dt`), and saves where that run would.
    /// In an adaptive run the time and the controller come from [`Self::resume_adaptive`].
    pub first_step: usize,
    /// The state of the adaptive run continued (with `first_step > 0`): its time, proposed
    /// step and error history, read from its checkpoint by [`AdaptiveState::read`]. A run
    /// continued with the `t_end` of the run it continues takes its steps bit for bit.
    pub resume_adaptive: Option<AdaptiveState>,
    /// Whether the [`Solution`] keeps the saved states, their diagnostics and the solves of
    /// every step. Off, it keeps only the counters, and the states reach the observer's
    /// [`Observer::saved`] alone: a run of any length then holds one state in memory.
    pub keep_states: bool,
    /// Stop with [`StopReason::Stationary`] once the curves have stopped moving (as
    /// [`Stationary`] says); evaluated after every accepted step, before the observer, which
    /// still sees that step.
    pub stationary: Option<Stationary>,
}

impl RunOptions {
    /// Most steps a run may take. A run keeps a few bytes of statistics per step, and at a
    /// microsecond a step 10⁹ steps are a quarter of an hour; a `dt` many orders too small
    /// (10⁻³⁰⁰ for `t_end = 1`) is a mistake to report, not a run that never ends.
    pub const MAX_STEPS: usize = 1_000_000_000;

    /// Shortest step (and shortest `t_end` > 0) a run takes. The schemes' systems divide
    /// lengths by the step; a subnormal one (`t_end = 1e-310`, run as one step of that
    /// length) made them infinite and was reported as a singular system.
    pub const MIN_TIME: f64 = 1e-300;

    /// Fixed steps of `dt` to `t_end`, saving every step, counting condition violations.
    pub fn new(dt: f64, t_end: f64) -> Self {
        Self {
            step_size: StepSize::Fixed(dt),
            t_end,
            save_every: 1,
            save_at: Vec::new(),
            condition: ConditionPolicy::Count,
            max_halvings: 20,
            first_step: 0,
            resume_adaptive: None,
            keep_states: true,
            stationary: None,
        }
    }

    /// Adaptive steps to `t_end`, saving every step, counting condition violations.
    pub fn adaptive(adaptive: Adaptive, t_end: f64) -> Self {
        Self {
            step_size: StepSize::Adaptive(adaptive),
            ..Self::new(0.0, t_end)
        }
    }

    fn validate(&self) -> Result<()> {
        if !(self.t_end.is_finite() && (self.t_end == 0.0 || self.t_end >= Self::MIN_TIME)) {
            return Err(Error::InvalidParameter {
                name: "t_end",
                value: self.t_end,
                allowed: "t_end must be finite and 0 or at least 1e-300 (a shorter run is one \
                          step of t_end, whose mass terms h/t_end overflow)",
            });
        }
        if self.save_every == 0 {
            return Err(Error::InvalidParameter {
                name: "save_every",
                value: 0.0,
                allowed: "save_every must be at least 1",
            });
        }
        self.validate_save_at()?;
        if let Some(rule) = &self.stationary {
            rule.validate()?;
        }
        let dt = match self.step_size {
            StepSize::Fixed(dt) => dt,
            StepSize::Adaptive(adaptive) => {
                adaptive.validate()?;
                return self.validate_resume_adaptive();
            }
        };
        if !(dt.is_finite() && dt >= Self::MIN_TIME) {
            return Err(Error::InvalidParameter {
                name: "dt",
                value: dt,
                allowed: "dt must be finite and at least 1e-300 (below, the mass terms h/dt \
                          of the linear systems overflow)",
            });
        }
        if self.t_end / dt > Self::MAX_STEPS as f64 {
            return Err(Error::InvalidParameter {
                name: "t_end / dt",
                value: self.t_end / dt,
                allowed: "a run takes at most 1e9 steps: raise dt or lower t_end",
            });
        }
        if self.first_step > 0 && self.first_step >= steps(dt, self.t_end) {
            return Err(Error::InvalidParameter {
                name: "t_end",
                value: self.t_end,
                allowed: "a continued run must end after the state it continues from: raise t_end",
            });
        }
        if self.resume_adaptive.is_some() {
            return Err(Error::Unsupported(
                "a fixed-step run cannot continue an adaptive run's state: continue it without dt"
                    .to_owned(),
            ));
        }
        if self.first_step > 0 && !self.save_at.is_empty() {
            return Err(Error::Unsupported(
                "a continued run (first_step > 0) keeps the time grid k · dt of the run it \
                 continues, which save_at would leave: save with save_every"
                    .to_owned(),
            ));
        }
        Ok(())
    }

    fn validate_resume_adaptive(&self) -> Result<()> {
        let Some(state) = self.resume_adaptive else {
            if self.first_step > 0 {
                return Err(Error::Unsupported(
                    "an adaptive run continued from a saved state (first_step > 0) needs that \
                     run's time and controller state: pass resume_adaptive (AdaptiveState::read \
                     of its checkpoint)"
                        .to_owned(),
                ));
            }
            return Ok(());
        };
        // An error history that is not > 0 made the next step NaN (found by the fuzz driver).
        for (name, value) in [
            ("resume_adaptive.proposed", Some(state.proposed)),
            ("resume_adaptive.initial_length", Some(state.initial_length)),
            ("resume_adaptive.previous_error", state.previous_error),
        ] {
            if let Some(value) = value.filter(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(Error::InvalidParameter {
                    name,
                    value,
                    allowed: "a saved adaptive state's step, length and error history are \
                              finite and > 0",
                });
            }
        }
        if !(state.time.is_finite() && state.time >= 0.0 && state.time < self.t_end) {
            return Err(Error::InvalidParameter {
                name: "t_end",
                value: self.t_end,
                allowed: "a continued run must end after the state it continues from: raise t_end",
            });
        }
        Ok(())
    }

    fn validate_save_at(&self) -> Result<()> {
        let mut previous = 0.0;
        for &t in &self.save_at {
            if !(t.is_finite() && t > 0.0 && t <= self.t_end) {
                return Err(Error::InvalidParameter {
                    name: "save_at",
                    value: t,
                    allowed: "save_at times must lie in (0, t_end] (the initial state is always \
                              saved)",
                });
            }
            if t <= previous {
                return Err(Error::InvalidParameter {
                    name: "save_at",
                    value: t,
                    allowed: "save_at times must be strictly increasing",
                });
            }
            previous = t;
        }
        Ok(())
    }
}

/// Number of fixed steps: `t_end/dt` rounded up, ignoring a round-off excess.
fn steps(dt: f64, t_end: f64) -> usize {
    let exact = t_end / dt;
    let rounded = exact.round();
    // Rounding to no step at all would drop a t_end far below dt (1e-12 of it ran no
    // step and still reported reaching t_end): any t_end > 0 takes a step.
    if rounded >= 1.0 && (exact - rounded).abs() <= 1e-9 * rounded {
        rounded as usize
    } else {
        exact.ceil() as usize
    }
}

/// Where the next step must end, or may end at the latest in an adaptive run.
#[derive(Debug, Clone, Copy)]
struct Stop {
    time: f64,
    /// Whether the state there is saved whatever `save_every` says.
    saves: bool,
    /// A fixed run's grid point `k · dt` (or `t_end`), not a save time between two.
    on_grid: bool,
}

/// The times a run must land on: a fixed run's grid `k · dt` and `t_end`, and the
/// [`RunOptions::save_at`] times.
struct Schedule<'a> {
    fixed: Option<(f64, usize)>,
    /// An adaptive run's start: 0, or the time of the state it continues.
    start: f64,
    grid: usize,
    t_end: f64,
    save_at: &'a [f64],
    next_save: usize,
}

impl<'a> Schedule<'a> {
    fn new(options: &'a RunOptions) -> Self {
        let fixed = match options.step_size {
            StepSize::Fixed(dt) => Some((dt, steps(dt, options.t_end))),
            StepSize::Adaptive(_) => None,
        };
        let start = options.resume_adaptive.map_or(0.0, |state| state.time);
        Self {
            fixed,
            start,
            grid: options.first_step + 1,
            t_end: options.t_end,
            save_at: &options.save_at,
            // The save times a continued run has passed are behind it.
            next_save: options.save_at.partition_point(|&t| t <= start),
        }
    }

    fn start_time(&self) -> f64 {
        self.fixed
            .map_or(self.start, |(dt, _)| (self.grid - 1) as f64 * dt)
    }

    /// The next stop after `time`, `None` once the run has reached its end.
    fn next(&self, time: f64) -> Option<Stop> {
        let save = self.save_at.get(self.next_save).copied();
        let Some((dt, steps)) = self.fixed else {
            return (time < self.t_end).then(|| Stop {
                time: save.unwrap_or(self.t_end),
                saves: true,
                on_grid: false,
            });
        };
        if self.grid > steps {
            return None;
        }
        let grid_time = if self.grid == steps {
            self.t_end
        } else {
            self.grid as f64 * dt
        };
        // A save time within round-off of the grid point is that grid point.
        match save {
            Some(t) if t < grid_time - 1e-9 * dt => Some(Stop {
                time: t,
                saves: true,
                on_grid: false,
            }),
            _ => Some(Stop {
                time: grid_time,
                saves: self.grid == steps || save.is_some_and(|t| t <= grid_time + 1e-9 * dt),
                on_grid: true,
            }),
        }
    }

    /// Records that the run reached `stop`.
    fn reached(&mut self, stop: &Stop) {
        if stop.on_grid {
            self.grid += 1;
        }
        let tolerance = self.fixed.map_or(0.0, |(dt, _)| 1e-9 * dt);
        while self
            .save_at
            .get(self.next_save)
            .is_some_and(|&t| t <= stop.time + tolerance)
        {
            self.next_save += 1;
        }
    }
}

/// Runs `stepper` from its current state to `options.t_end`.
///
/// Expected endings (final time, collapse to a point, an observer's stop) return the
/// [`Solution`]; a numerical breakdown returns [`Error::Breakdown`] carrying the solution
/// up to the last good state.
pub fn evolve(
    stepper: &mut dyn Stepper,
    options: &RunOptions,
    observer: &mut dyn Observer,
) -> Result<Solution> {
    options.validate()?;
    let control = StepControl {
        policy: options.condition,
        adaptive: None,
    };
    let mut schedule = Schedule::new(options);
    let mut sol = Solution::default();
    let mut adaptive = match options.step_size {
        StepSize::Adaptive(tolerances) => Some(AdaptiveRun::new(tolerances, stepper, options)?),
        StepSize::Fixed(_) => None,
    };
    if let (Some(run), Some(state)) = (adaptive.as_mut(), &options.resume_adaptive) {
        run.restore(state);
    }
    let mut saver = Saver {
        observer,
        keep: options.keep_states,
        last_solves: 0,
        saved_step: options.first_step,
        sizes_saved: 0,
        adaptive: None,
    };
    let mut time = schedule.start_time();
    saver.adaptive = adaptive.as_ref().map(|run| run.state(time));
    if saver.record(&mut sol, stepper, options.first_step, time, 0) == Control::Stop {
        sol.stop = Some(StopReason::Callback);
        sol.checkpoint = with_adaptive(stepper.checkpoint(), saver.adaptive);
        return Ok(sol);
    }
    let mut stationary = options.stationary.map(StationaryMeasure::new);
    let mut step = options.first_step;
    while let Some(stop) = schedule.next(time) {
        step += 1;
        let outcome = match adaptive.as_mut() {
            Some(run) => run.step(stepper, time, stop.time, &mut sol.stats),
            None => fixed_step(stepper, stop.time - time, &control, options, &mut sol)
                .map(|report| (stop.time, report)),
        };
        // The controller as it is now: after the accepted step, or after the rejections
        // that ended the run.
        let time_reached = outcome.as_ref().map_or(time, |(next_time, _)| *next_time);
        saver.adaptive = adaptive.as_ref().map(|run| run.state(time_reached));
        let (next_time, report) = match outcome {
            Ok(taken) => taken,
            Err(Failure::Breakdown(cause)) => {
                let solution = saver.finish(sol, stepper, time, step - 1, None);
                return Err(Error::Breakdown(Box::new(Breakdown {
                    cause,
                    time,
                    step,
                    solution,
                })));
            }
            Err(Failure::Collapsed) => {
                let reason = Some(StopReason::Collapsed);
                return Ok(saver.finish(sol, stepper, time, step - 1, reason));
            }
        };
        let landed = next_time == stop.time;
        if landed {
            schedule.reached(&stop);
        }
        if adaptive.is_some() {
            sol.stats.step_sizes.push(next_time - time);
        }
        time = next_time;
        sol.stats.steps += 1;
        sol.stats.solves += report.solves as usize;
        sol.stats.condition_violations += report.condition_violations as usize;
        sol.stats.sweeps += report.sweeps as usize;
        if saver.keep {
            sol.stats.step_solves.push(report.solves);
        }
        saver.last_solves = report.solves;
        let mut stop_run = false;
        if step % options.save_every == 0 || (landed && stop.saves) {
            stop_run = saver.record(&mut sol, stepper, step, time, report.solves) == Control::Stop;
            saver.saved_step = step;
        }
        let view = StepView {
            step,
            time,
            x: stepper.x(),
            y: stepper.y(),
            system_lengths: stepper.system_lengths(),
            solves: report.solves,
            curves: stepper.curves(),
        };
        let still = stationary
            .as_mut()
            .is_some_and(|rule| rule.observe(time, view.x, view.y, view.curves));
        let observed = saver.observer.observe(&view) == Control::Stop;
        if still || observed || stop_run {
            let reason = Some(if still {
                StopReason::Stationary
            } else {
                StopReason::Callback
            });
            return Ok(saver.finish(sol, stepper, time, step, reason));
        }
    }
    sol.stop = Some(StopReason::TEnd);
    sol.checkpoint = with_adaptive(stepper.checkpoint(), saver.adaptive);
    Ok(sol)
}

/// Why a step could not be taken.
pub(crate) enum Failure {
    /// The curve vanishes within it.
    Collapsed,
    /// The run broke down.
    Breakdown(Cause),
}

/// A fixed step of `dt`, or the collapse or breakdown that ends the run there.
fn fixed_step(
    stepper: &mut dyn Stepper,
    dt: f64,
    control: &StepControl,
    options: &RunOptions,
    sol: &mut Solution,
) -> std::result::Result<StepReport, Failure> {
    if stepper.is_collapsing(dt) {
        return Err(Failure::Collapsed);
    }
    advance(stepper, dt, control, options, 0, sol).map_err(|cause| {
        // A breakdown within two steps of extinction is the extinction itself.
        if stepper.is_collapsing(2.0 * dt) {
            Failure::Collapsed
        } else {
            Failure::Breakdown(cause)
        }
    })
}

/// One step of `dt`, split in halves while the condition fails and the policy says so.
fn advance(
    stepper: &mut dyn Stepper,
    dt: f64,
    control: &StepControl,
    options: &RunOptions,
    depth: u32,
    sol: &mut Solution,
) -> std::result::Result<StepReport, Cause> {
    match stepper.step(dt, control) {
        Err(Cause::ConditionViolated { .. })
            if options.condition == ConditionPolicy::Halve && depth < options.max_halvings =>
        {
            sol.stats.halvings += 1;
            let mut report = advance(stepper, 0.5 * dt, control, options, depth + 1, sol)?;
            report.absorb(advance(
                stepper,
                0.5 * dt,
                control,
                options,
                depth + 1,
                sol,
            )?);
            Ok(report)
        }
        other => other,
    }
}

/// Where saved states go: into the [`Solution`] unless [`RunOptions::keep_states`] is
/// off, and to the observer's [`Observer::saved`] always.
struct Saver<'a> {
    observer: &'a mut dyn Observer,
    keep: bool,
    /// Solves of the latest step, for a state saved by [`Saver::finish`].
    last_solves: u32,
    saved_step: usize,
    /// Step sizes up to the last saved state (with `keep` off they are dropped once saved).
    sizes_saved: usize,
    /// The adaptive run's state now, saved with the stepper's.
    adaptive: Option<AdaptiveState>,
}

impl Saver<'_> {
    /// Saves the current state unless it is already the last saved one, and sets the
    /// reason (`None` for the partial solution of a breakdown).
    fn finish(
        &mut self,
        mut sol: Solution,
        stepper: &dyn Stepper,
        time: f64,
        step: usize,
        reason: Option<StopReason>,
    ) -> Solution {
        if step != self.saved_step {
            // The run ends here whatever the observer answers.
            let _ = self.record(&mut sol, stepper, step, time, self.last_solves);
        }
        sol.stop = reason;
        sol.checkpoint = with_adaptive(stepper.checkpoint(), self.adaptive);
        sol
    }

    fn record(
        &mut self,
        sol: &mut Solution,
        stepper: &dyn Stepper,
        step: usize,
        time: f64,
        solves: u32,
    ) -> Control {
        let (x, y) = (stepper.x(), stepper.y());
        let curves = stepper.curves();
        let (area, polygon_area, length) = match curves {
            Some(parts) if parts.len() != 1 => region_measures(x, y, parts),
            _ => (
                geometry::fourth_order_area(x, y),
                geometry::polygon_area(x, y),
                geometry::length(x, y),
            ),
        };
        let spacing_ratio = stepper.spacing_ratio();
        if self.keep {
            sol.times.push(time);
            sol.area.push(area);
            sol.polygon_area.push(polygon_area);
            sol.length.push(length);
            sol.spacing_ratio.push(spacing_ratio);
            sol.solves.push(solves);
            sol.x.push(x.to_vec());
            sol.y.push(y.to_vec());
            if let Some(parts) = curves {
                sol.curves.push(parts.to_vec());
            }
        }
        let control = self.observer.saved(&SavedState {
            stepper,
            step,
            stats: &sol.stats,
            time,
            x,
            y,
            area,
            polygon_area,
            length,
            spacing_ratio,
            solves,
            curves,
            step_sizes: &sol.stats.step_sizes[self.sizes_saved..],
            adaptive: self.adaptive,
        });
        if self.keep {
            self.sizes_saved = sol.stats.step_sizes.len();
        } else {
            // Handed on: memory stays flat however long the run.
            sol.stats.step_sizes.clear();
        }
        control
    }
}

/// Fourth-order area, polygon area and length of a region: sums over its curves, whose
/// signed areas subtract the holes.
fn region_measures(x: &[f64], y: &[f64], parts: &[CurvePart]) -> (f64, f64, f64) {
    let mut sums = (0.0, 0.0, 0.0);
    for r in node_ranges(parts) {
        let (cx, cy) = (&x[r.clone()], &y[r]);
        sums.0 += geometry::fourth_order_area(cx, cy);
        sums.1 += geometry::polygon_area(cx, cy);
        sums.2 += geometry::length(cx, cy);
    }
    sums
}
