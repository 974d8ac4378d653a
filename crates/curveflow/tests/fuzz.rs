//! A seeded fuzz driver for every public entry point of the core: random (often
//! degenerate) polygons, options and fields go in, and each call must return `Ok` or a
//! typed `Err`: never panic, never hand back a NaN or an infinity in a solution, and end
//! in bounded time.
//!
//! Only a stable toolchain is available here, so this is a self-contained driver rather
//! than cargo-fuzz: case `i` of seed `s` draws everything from its own generator, seeded
//! by `(s, i)`, so any finding replays alone (`CURVEFLOW_FUZZ_CASE=i`). The fast test runs
//! a few thousand cases in `cargo test`; the campaign (`make fuzz`, docs/testing.md) runs
//! `CURVEFLOW_FUZZ_CASES` of them and prints executions, rate and the slowest case.

use std::panic::{self, AssertUnwindSafe};
use std::time::{Duration, Instant};

use curveflow::banded::{Bands, CyclicPentadiagonal, CyclicTridiagonal, GaussSeidel, Tridiagonal};
use curveflow::{
    evolve, geometry, shapes, Adaptive, AdaptiveState, ConditionPolicy, ConstantForce, Control,
    CurvatureFlow, CurvatureStepper, Curve, DrivingForce, Error, GridField, InitialGuess,
    Iteration, NoObserver, Observer, PentadiagonalSolver, Redistribution, RunOptions,
    ScalarFieldForce, Scheme, Solution, Stationary, StepSize, StepView, Stepper,
    StructurePreservingStepper, SurfaceDiffusionOptions, SurfaceDiffusionStepper,
    TangentialVelocity, VectorFieldForce,
};

/// SplitMix64: tiny, fast, and every seed gives a full-period stream, so one `u64` per
/// case is all a replay needs.
struct Rng(u64);

impl Rng {
    fn for_case(seed: u64, case: u64) -> Self {
        let mut r = Rng(seed ^ case.wrapping_mul(0xD1B5_4A32_D192_ED03));
        r.next();
        r
    }

    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// `10^e` with `e` uniform in `[lo, hi]`: sizes spread over many decades.
    fn decade(&mut self, lo: f64, hi: f64) -> f64 {
        10f64.powf(self.range(lo, hi))
    }

    /// A number that is usually ordinary and sometimes every kind of awkward: zero, a
    /// negative, a NaN, an infinity, the extremes of `f64`.
    fn awkward(&mut self, typical: f64) -> f64 {
        match self.below(16) {
            0 => 0.0,
            1 => -typical * self.unit(),
            2 => f64::NAN,
            3 => f64::INFINITY,
            4 => f64::MIN_POSITIVE,
            5 => f64::MAX,
            6 => typical * self.decade(-12.0, 12.0),
            _ => typical * self.range(0.01, 2.0),
        }
    }
}

/// The node counts the drivers use: small, so that a case costs microseconds, with the
/// minimum of 4 and the vector widths of the kernels (multiples of 8 ± 1) among them,
/// and rarely a few hundred, past the 256-row blocks of the solvers and the segment loop.
fn node_count(rng: &mut Rng) -> usize {
    match rng.below(64) {
        0 => 250 + rng.below(300),
        1..=16 => 4 + rng.below(3),
        17..=32 => 7 + 8 * rng.below(5) + rng.below(3),
        _ => 4 + rng.below(44),
    }
}

/// Random polygon coordinates: star-shaped, wild (self-intersecting), near-degenerate,
/// collinear, at huge or tiny scales, far from the origin, or spiked with NaN and
/// coincident nodes. `Curve::new` sees them all; about half are valid curves.
fn polygon(rng: &mut Rng) -> (Vec<f64>, Vec<f64>) {
    let n = node_count(rng);
    let scale = match rng.below(6) {
        0 => rng.decade(-149.0, 149.0),
        1 => rng.decade(-6.0, 6.0),
        _ => 1.0,
    };
    let (cx, cy) = if rng.chance(0.2) {
        let far = scale * rng.decade(0.0, 16.0);
        (far * rng.range(-1.0, 1.0), far * rng.range(-1.0, 1.0))
    } else {
        (0.0, 0.0)
    };
    let (mut x, mut y) = (vec![0.0; n], vec![0.0; n]);
    match rng.below(5) {
        0 | 1 => {
            // Star-shaped: increasing angles, radii within a factor `spread`.
            let spread = rng.range(0.0, 0.9);
            let jitter = rng.range(0.0, 0.99);
            for i in 0..n {
                let z =
                    std::f64::consts::TAU * (i as f64 + jitter * rng.range(-0.5, 0.5)) / n as f64;
                let r = scale * (1.0 + spread * rng.range(-1.0, 1.0));
                (x[i], y[i]) = (cx + r * z.cos(), cy + r * z.sin());
            }
        }
        2 => {
            for i in 0..n {
                (x[i], y[i]) = (
                    cx + scale * rng.range(-1.0, 1.0),
                    cy + scale * rng.range(-1.0, 1.0),
                );
            }
        }
        3 => {
            // Collinear or nearly so: a polygon of (almost) zero area.
            let (dx, dy) = (rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
            let off = scale * rng.decade(-16.0, -1.0);
            for i in 0..n {
                let t = scale * rng.range(-1.0, 1.0);
                (x[i], y[i]) = (cx + t * dx - off * rng.unit() * dy, cy + t * dy);
            }
        }
        _ => {
            // A circle whose nodes come in near-coincident pairs.
            let gap = rng.decade(-17.0, -3.0);
            for i in 0..n {
                let z = std::f64::consts::TAU * ((i / 2) as f64 + gap * (i % 2) as f64)
                    / n.div_ceil(2) as f64;
                (x[i], y[i]) = (cx + scale * z.cos(), cy + scale * z.sin());
            }
        }
    }
    if rng.chance(0.1) {
        let i = rng.below(n);
        let j = (i + 1) % n;
        match rng.below(4) {
            0 => (x[i], y[i]) = (x[j], y[j]),
            1 => x[i] = f64::NAN,
            2 => y[i] = f64::INFINITY,
            _ => x[i] = 1e151,
        }
    }
    if rng.chance(0.02) {
        y.pop();
    }
    (x, y)
}

/// A sampled field around the curve's bounding box: usually covering it, sometimes not,
/// sometimes with an irregular or non-finite grid or values.
fn grid_field(rng: &mut Rng, x: &[f64], y: &[f64]) -> Result<GridField, Error> {
    let bounds = |v: &[f64]| {
        v.iter()
            .fold((f64::MAX, f64::MIN), |(lo, hi), &a| (lo.min(a), hi.max(a)))
    };
    let ((x0, x1), (y0, y1)) = (bounds(x), bounds(y));
    let margin = if rng.chance(0.9) {
        0.5 + rng.unit()
    } else {
        -0.3
    };
    let axis = |rng: &mut Rng, lo: f64, hi: f64| {
        let pad = margin * (hi - lo).max(f64::MIN_POSITIVE);
        let m = 2 + rng.below(8);
        let mut lines: Vec<f64> = (0..m)
            .map(|i| lo - pad + (hi - lo + 2.0 * pad) * i as f64 / (m - 1) as f64)
            .collect();
        if rng.chance(0.05) {
            lines[rng.below(m)] += rng.awkward(hi - lo);
        }
        lines
    };
    let (xs, ys) = (axis(rng, x0, x1), axis(rng, y0, y1));
    let typical = rng.awkward(10.0);
    let mut values: Vec<f64> = (0..xs.len() * ys.len())
        .map(|_| typical * rng.range(-1.0, 1.0))
        .collect();
    if rng.chance(0.03) {
        values.pop();
    }
    GridField::new(&xs, &ys, values)
}

fn force(rng: &mut Rng, x: &[f64], y: &[f64]) -> Result<Box<dyn DrivingForce>, Error> {
    Ok(match rng.below(4) {
        0 | 1 => Box::new(ConstantForce(rng.awkward(5.0))),
        2 => Box::new(ScalarFieldForce(grid_field(rng, x, y)?)),
        _ => Box::new(VectorFieldForce::new(
            grid_field(rng, x, y)?,
            grid_field(rng, x, y)?,
        )?),
    })
}

fn weights(rng: &mut Rng) -> Redistribution {
    let w = |rng: &mut Rng, typical: f64| {
        if rng.chance(0.4) {
            0.0
        } else {
            rng.awkward(typical)
        }
    };
    Redistribution {
        eps1: w(rng, 1.0),
        kappa1: w(rng, 2.0),
        kappa2: w(rng, 1.0),
        eps2: w(rng, 1.0),
    }
}

/// Steps of a run are bounded by `t_end / dt ≤ 3.5`, in one run of 32 by 30 (and by the
/// halvings): a case ends in bounded time unless an entry point loops on its own.
fn run_options(rng: &mut Rng) -> RunOptions {
    let dt = if rng.chance(0.05) {
        rng.awkward(1e-3)
    } else {
        rng.decade(-9.0, 1.0)
    };
    // Awkward final times are invalid or under a step: a valid run of up to
    // `RunOptions::MAX_STEPS` steps keeps every state, more memory than a case may take.
    let t_end = if rng.chance(0.05) {
        [f64::NAN, f64::INFINITY, -dt, f64::MAX, dt * 1e-300][rng.below(5)]
    } else {
        let steps = if rng.chance(1.0 / 32.0) {
            30.0
        } else {
            [0.0, 0.3, 1.0, 2.0, 3.0, 3.5][rng.below(6)]
        };
        dt * steps
    };
    let condition = [
        ConditionPolicy::Count,
        ConditionPolicy::Raise,
        ConditionPolicy::Halve,
    ][rng.below(3)];
    RunOptions {
        step_size: StepSize::Fixed(dt),
        t_end,
        save_at: Vec::new(),
        save_every: if rng.chance(0.03) {
            0
        } else {
            1 + rng.below(3)
        },
        condition,
        max_halvings: rng.below(9) as u32,
        // A continued run's grid offset (past t_end too, which is refused) and the streaming
        // mode that keeps no states.
        first_step: if rng.chance(0.05) { rng.below(6) } else { 0 },
        resume_adaptive: None,
        keep_states: !rng.chance(0.1),
        // The stationary rule, with a window and tolerance of any kind (refused where not > 0).
        stationary: rng.chance(0.1).then(|| Stationary {
            window: rng.awkward(t_end),
            tol: rng.awkward(1.0),
        }),
    }
}

/// [`run_options`], and three times in ten an adaptive run instead: tolerances over eight
/// decades (sometimes awkward), sometimes a first step, save times (sometimes unsorted,
/// repeated or outside the run), and sometimes a continued state, valid or not.
fn any_run_options(rng: &mut Rng) -> RunOptions {
    let fixed = run_options(rng);
    if !rng.chance(0.3) {
        return fixed;
    }
    let mut tolerance = || {
        if rng.chance(0.05) {
            rng.awkward(1e-3)
        } else {
            rng.decade(-9.0, -1.0)
        }
    };
    let (rtol, atol) = (tolerance(), tolerance());
    let first_dt = rng.chance(0.2).then(|| rng.awkward(1e-3));
    let t_end = if rng.chance(0.05) {
        rng.awkward(1.0)
    } else {
        rng.decade(-8.0, 1.0)
    };
    let mut save_at: Vec<f64> = (0..rng.below(4)).map(|_| t_end * rng.unit()).collect();
    if !rng.chance(0.1) {
        save_at.sort_by(f64::total_cmp);
        save_at.dedup();
    }
    let resume_adaptive = rng.chance(0.05).then(|| AdaptiveState {
        time: t_end * rng.range(-0.1, 1.1),
        proposed: rng.awkward(t_end),
        previous_error: rng.chance(0.5).then(|| rng.awkward(1.0)),
        after_rejection: rng.chance(0.5),
        initial_length: rng.awkward(1.0),
        // Drawn from no random number, so that the cases of a seed stay those it had.
        contact_limited: false,
    });
    RunOptions {
        step_size: StepSize::Adaptive(Adaptive {
            rtol,
            atol,
            first_dt,
        }),
        t_end,
        save_at,
        first_step: if resume_adaptive.is_some() {
            rng.below(6)
        } else {
            0
        },
        resume_adaptive,
        ..fixed
    }
}

/// Runs `stepper` with `options`; an adaptive run is stopped after at most 30 steps (its
/// step count is not bounded by the options), a fixed one sometimes after 1 to 3.
fn run(rng: &mut Rng, stepper: &mut dyn Stepper, options: &RunOptions) -> Result<Reached, String> {
    if std::env::var_os("CURVEFLOW_FUZZ_CASE").is_some() {
        // A replayed case says what it ran.
        println!("{} nodes, {options:?}", stepper.x().len());
    }
    let result = if matches!(options.step_size, StepSize::Adaptive(_)) {
        evolve(stepper, options, &mut StopAfter(1 + rng.below(30)))
    } else if rng.chance(0.2) {
        evolve(stepper, options, &mut StopAfter(1 + rng.below(3)))
    } else {
        evolve(stepper, options, &mut NoObserver)
    };
    let reached = check_run(&result)?;
    if let Ok(sol) = &result {
        check_adaptive(sol, options)?;
    }
    if let Err(Error::Breakdown(b)) = &result {
        check_adaptive(&b.solution, options)?;
    }
    Ok(reached)
}

/// What an adaptive run's solution must hold: step sizes finite and > 0 that add up to the
/// time reached, every save time passed among the saved times exactly, the last time within
/// `t_end` (on it when the run reached it), and the time and controller in the checkpoint.
fn check_adaptive(sol: &Solution, options: &RunOptions) -> Result<(), String> {
    if !matches!(options.step_size, StepSize::Adaptive(_)) {
        return Ok(());
    }
    let sizes = &sol.stats.step_sizes;
    if let Some(bad) = sizes.iter().find(|h| !(h.is_finite() && **h > 0.0)) {
        return Err(format!("an adaptive step of {bad}"));
    }
    let state = AdaptiveState::read(&sol.checkpoint);
    // Without kept states the sizes went to the observer and the solution has none.
    let (Some(&first), Some(&last)) = (sol.times.first(), sol.times.last()) else {
        return match state {
            Ok(Some(_)) if sizes.is_empty() && !options.keep_states => Ok(()),
            other => Err(format!(
                "no states kept, {} sizes, checkpoint {other:?}",
                sizes.len()
            )),
        };
    };
    if sizes.len() != sol.stats.steps {
        return Err(format!(
            "{} step sizes for {} steps",
            sizes.len(),
            sol.stats.steps
        ));
    }
    let total: f64 = sizes.iter().sum();
    if (first + total - last).abs() > 1e-9 * last.abs().max(f64::MIN_POSITIVE) {
        return Err(format!(
            "step sizes add up to {total} from {first}, the run reached {last}"
        ));
    }
    if let Some(missed) = options
        .save_at
        .iter()
        .find(|&&t| t > first && t <= last && !sol.times.contains(&t))
    {
        return Err(format!(
            "save time {missed} passed but not saved: {:?}",
            sol.times
        ));
    }
    if last > options.t_end
        || (sol.stop == Some(curveflow::StopReason::TEnd) && last != options.t_end)
    {
        return Err(format!(
            "an adaptive run ended at {last} for t_end = {}",
            options.t_end
        ));
    }
    match state {
        Ok(Some(state)) if state.time == last => Ok(()),
        other => Err(format!("the checkpoint at {last} holds {other:?}")),
    }
}

/// Stops a run after a random number of steps, to reach the observer's early ending.
struct StopAfter(usize);

impl Observer for StopAfter {
    fn observe(&mut self, view: &StepView<'_>) -> Control {
        assert!(
            view.x.iter().chain(view.y).all(|v| v.is_finite()),
            "observer saw a non-finite node"
        );
        if view.step >= self.0 {
            Control::Stop
        } else {
            Control::Continue
        }
    }
}

/// How far a case got: refused as invalid input, an entry point that returned, or a run
/// that finished or broke down (a typed `Err` carrying the states before).
#[derive(Debug, Clone, Copy)]
enum Reached {
    Refused,
    Returned,
    Solved,
    BrokeDown,
}

fn check_solution(sol: &Solution, complete: bool) -> Result<(), String> {
    let finite = |name: &str, v: &[f64]| match v.iter().position(|a| !a.is_finite()) {
        Some(i) => Err(format!("{name}[{i}] = {}", v[i])),
        None => Ok(()),
    };
    finite("times", &sol.times)?;
    finite("area", &sol.area)?;
    finite("polygon_area", &sol.polygon_area)?;
    finite("length", &sol.length)?;
    finite("spacing_ratio", &sol.spacing_ratio)?;
    for (x, y) in sol.x.iter().zip(&sol.y) {
        finite("x", x)?;
        finite("y", y)?;
    }
    if sol.times.windows(2).any(|w| w[1] < w[0]) {
        return Err(format!("times go backwards: {:?}", sol.times));
    }
    if complete != sol.stop.is_some() {
        return Err(format!(
            "stop reason {:?} for a {} run",
            sol.stop,
            if complete { "finished" } else { "broken" }
        ));
    }
    Ok(())
}

/// What an `evolve` outcome must be: a finished solution or a typed breakdown whose
/// partial solution is just as clean. Anything else returned is a bug of the validation.
fn check_run(result: &Result<Solution, Error>) -> Result<Reached, String> {
    match result {
        Ok(sol) => check_solution(sol, true).map(|()| Reached::Solved),
        Err(Error::Breakdown(b)) => check_solution(&b.solution, false).map(|()| Reached::BrokeDown),
        Err(Error::InvalidParameter { .. }) => Ok(Reached::Refused),
        Err(e) => Err(format!("evolve returned a non-run error: {e}")),
    }
}

fn fuzz_curvature(rng: &mut Rng, curve: &Curve) -> Result<Reached, String> {
    let (x, y) = (curve.x(), curve.y());
    let Ok(force) = force(rng, x, y) else {
        return Ok(Reached::Refused);
    };
    let flow = CurvatureFlow {
        eps: if rng.chance(0.1) {
            rng.awkward(1.0)
        } else {
            rng.range(0.0, 2.0)
        },
        force,
        term: Default::default(),
    };
    let n = curve.len();
    let tangential = match rng.below(4) {
        0 => TangentialVelocity::None,
        1 => {
            let m = if rng.chance(0.05) { n + 1 } else { n };
            let a = rng.awkward(1.0);
            TangentialVelocity::Prescribed((0..m).map(|i| a * (i as f64).sin()).collect())
        }
        _ => TangentialVelocity::Redistribution(weights(rng)),
    };
    let scheme = Scheme::ALL[rng.below(4)];
    let iteration = Iteration {
        tol: if rng.chance(0.1) {
            rng.awkward(1e-8)
        } else {
            rng.decade(-14.0, -2.0)
        },
        max_iter: rng.below(60),
        initial_guess: [InitialGuess::Previous, InitialGuess::Extrapolate][rng.below(2)],
    };
    let Ok(mut stepper) = CurvatureStepper::new(curve, flow, tangential, scheme, iteration) else {
        return Ok(Reached::Refused);
    };
    let options = any_run_options(rng);
    let reached = run(rng, &mut stepper, &options)?;
    check_restore(&mut stepper)?;
    Ok(reached)
}

/// A stepper's checkpoint restores into it and reads back the same (what a continued run
/// starts from), whatever state the run left.
fn check_restore(stepper: &mut dyn Stepper) -> Result<(), String> {
    let checkpoint = stepper.checkpoint();
    stepper
        .restore(&checkpoint)
        .map_err(|err| format!("restoring its own checkpoint failed: {err}"))?;
    let again = stepper.checkpoint();
    // Bit for bit: a NaN the run produced must come back as that NaN.
    let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits());
    let arrays = checkpoint
        .arrays
        .iter()
        .zip(&again.arrays)
        .all(|((n, a), (m, b))| n == m && same(a, b));
    let numbers = checkpoint
        .numbers
        .iter()
        .zip(&again.numbers)
        .all(|((n, a), (m, b))| n == m && a.to_bits() == b.to_bits());
    if arrays && numbers && checkpoint.kind == again.kind {
        Ok(())
    } else {
        let differ: Vec<&str> = checkpoint
            .arrays
            .iter()
            .zip(&again.arrays)
            .filter(|((_, a), (_, b))| !same(a, b))
            .map(|((n, _), _)| n.as_str())
            .chain(
                checkpoint
                    .numbers
                    .iter()
                    .zip(&again.numbers)
                    .filter(|((_, a), (_, b))| a.to_bits() != b.to_bits())
                    .map(|((n, _), _)| n.as_str()),
            )
            .collect();
        Err(format!(
            "a restored {} checkpoint reads back different: {differ:?}",
            checkpoint.kind
        ))
    }
}

fn fuzz_surface_diffusion(rng: &mut Rng, curve: &Curve) -> Result<Reached, String> {
    let solver = if rng.chance(0.3) {
        PentadiagonalSolver::GaussSeidel {
            tol: rng.awkward(1e-10),
            max_sweeps: rng.below(2000) as u32,
        }
    } else {
        PentadiagonalSolver::Direct
    };
    if rng.chance(0.3) {
        // The structure-preserving scheme refuses a redistribution and Gauss–Seidel.
        let redistribution = if rng.chance(0.2) {
            Some(weights(rng))
        } else {
            None
        };
        let Ok(mut stepper) = StructurePreservingStepper::new(curve, redistribution, solver) else {
            return Ok(Reached::Refused);
        };
        let options = any_run_options(rng);
        let reached = run(rng, &mut stepper, &options)?;
        check_restore(&mut stepper)?;
        return Ok(reached);
    }
    let options = SurfaceDiffusionOptions {
        redistribution: weights(rng),
        solver,
    };
    let Ok(mut stepper) = SurfaceDiffusionStepper::new(curve, options) else {
        return Ok(Reached::Refused);
    };
    let options = any_run_options(rng);
    let reached = run(rng, &mut stepper, &options)?;
    check_restore(&mut stepper)?;
    let finite = |v: &[f64]| v.iter().all(|a| a.is_finite());
    if !(finite(stepper.lengths())
        && finite(stepper.curvature())
        && finite(stepper.tangent_angle()))
    {
        return Err("surface-diffusion state non-finite after a run".into());
    }
    Ok(reached)
}

/// The measures of a valid curve: finite wherever the curve is (coordinates ≤ 1e150 and
/// separations ≥ 1e-150 are what `Curve::new` guarantees for that).
fn fuzz_geometry(curve: &Curve) -> Result<Reached, String> {
    let (x, y) = (curve.x(), curve.y());
    let n = curve.len();
    for (name, v) in [
        ("length", geometry::length(x, y)),
        ("polygon_area", geometry::polygon_area(x, y)),
        ("fourth_order_area", geometry::fourth_order_area(x, y)),
    ] {
        if !v.is_finite() {
            return Err(format!("{name} = {v}"));
        }
    }
    let (mut h, mut k) = (vec![0.0; n], vec![0.0; n]);
    if !geometry::segment_curvatures(x, y, &mut h, &mut k) {
        return Err("segment_curvatures refused a valid curve".into());
    }
    if !geometry::spacing_ratio(&h).is_finite() {
        return Err("spacing ratio not finite".into());
    }
    geometry::rotation_index(x, y);
    let (ccw, reversed) = curve.clone().into_counter_clockwise();
    if reversed == curve.is_counter_clockwise() || ccw.reversed().reversed() != ccw {
        return Err("orientation helpers disagree".into());
    }
    Ok(Reached::Returned)
}

/// Random cyclic banded systems. A strictly diagonally dominant one must be solved to a
/// small residual; any other must still come back as `Ok` or a typed failure.
fn fuzz_banded(rng: &mut Rng) -> Result<Reached, String> {
    let n = node_count(rng);
    let dominant = rng.chance(0.5);
    let band = |rng: &mut Rng| -> Vec<f64> { (0..n).map(|_| rng.range(-1.0, 1.0)).collect() };
    let diag = |rng: &mut Rng, off: usize| -> Vec<f64> {
        (0..n)
            .map(|_| {
                if dominant {
                    off as f64 + 0.5 + rng.unit()
                } else {
                    rng.awkward(1.0)
                }
            })
            .collect()
    };
    let rhs: Vec<f64> = band(rng);
    let residual_ok = |r: f64| !dominant || r <= 1e-12;
    if rng.chance(0.5) {
        let (lower, upper, diag) = (band(rng), band(rng), diag(rng, 2));
        let (mut u, mut v) = (rhs.clone(), rhs.clone());
        let m = Tridiagonal {
            lower: &lower,
            diag: &diag,
            upper: &upper,
        };
        let solved = CyclicTridiagonal::new(n)
            .map_err(|e| e.to_string())?
            .solve2(m, &mut u, &mut v);
        if dominant {
            solved.map_err(|e| format!("dominant tridiagonal refused: {e:?}"))?;
            let r = (0..n)
                .map(|i| {
                    (lower[i] * u[(i + n - 1) % n] + diag[i] * u[i] + upper[i] * u[(i + 1) % n]
                        - rhs[i])
                        .abs()
                })
                .fold(0.0, f64::max);
            if !residual_ok(r) || u != v {
                return Err(format!("tridiagonal residual {r}"));
            }
        }
    } else {
        let (a, b, d, e, c) = (band(rng), band(rng), band(rng), band(rng), diag(rng, 4));
        let m = Bands {
            a: &a,
            b: &b,
            c: &c,
            d: &d,
            e: &e,
        };
        let mut u = rhs.clone();
        let mut au = vec![0.0; n];
        if rng.chance(0.5) {
            let solved = CyclicPentadiagonal::new(n)
                .map_err(|e| e.to_string())?
                .solve(m, &mut u);
            if dominant {
                solved.map_err(|e| format!("dominant pentadiagonal refused: {e:?}"))?;
                m.mul_vec(&u, &mut au);
                let r = (0..n).map(|i| (au[i] - rhs[i]).abs()).fold(0.0, f64::max);
                if !residual_ok(r) {
                    return Err(format!("pentadiagonal residual {r}"));
                }
            }
        } else {
            let gs = GaussSeidel {
                tol: rng.decade(-14.0, -2.0),
                max_sweeps: 1 + rng.below(500) as u32,
            };
            u.fill(0.0);
            // Nothing to assert beyond the typed result: Gauss–Seidel converges for these
            // dominant systems, but the sweep cap may stop it first.
            let _ = gs.solve(m, &rhs, &mut u);
        }
    }
    Ok(Reached::Returned)
}

/// Grid fields built from random axes and read anywhere, the point outside included.
/// A sample inside the grid must be finite: the values are finite and bounded.
fn fuzz_field(rng: &mut Rng, x: &[f64], y: &[f64]) -> Result<Reached, String> {
    let Ok(g) = grid_field(rng, x, y) else {
        return Ok(Reached::Refused);
    };
    for _ in 0..4 {
        let i = rng.below(x.len().min(y.len()));
        let (px, py) = (x[i] + rng.awkward(1.0) * rng.range(-1.0, 1.0), y[i]);
        if let Some(v) = g.sample(px, py) {
            if !v.is_finite() {
                return Err(format!("field sampled {v} at ({px}, {py})"));
            }
        }
    }
    Ok(Reached::Returned)
}

fn fuzz_shape(rng: &mut Rng) -> Result<Reached, String> {
    let names = [
        "circle",
        "nonuniform_circle",
        "ellipse",
        "nonconvex",
        "quatrefoil",
        "figure_eight",
        "square",
    ];
    let name = names[rng.below(names.len())];
    let params: Vec<f64> = (0..rng.below(4)).map(|_| rng.awkward(1.0)).collect();
    match shapes::by_name(name, rng.below(60), &params) {
        Ok(c) if c.x().iter().chain(c.y()).any(|v| !v.is_finite()) => {
            Err(format!("shape {name} non-finite"))
        }
        Ok(_) => Ok(Reached::Returned),
        Err(_) => Ok(Reached::Refused),
    }
}

/// One fuzz case: a polygon into `Curve::new`, then one public entry point chosen at
/// random. `Err` is a finding (a non-finite value, a wrong kind of error).
fn case(seed: u64, index: u64) -> Result<Reached, String> {
    let mut rng = Rng::for_case(seed, index);
    let (x, y) = polygon(&mut rng);
    let pick = rng.below(16);
    if pick == 0 {
        return fuzz_banded(&mut rng);
    }
    if pick == 1 {
        return fuzz_shape(&mut rng);
    }
    if pick == 2 {
        return fuzz_field(&mut rng, &x, &y);
    }
    let curve = match Curve::new(x, y) {
        Ok(c) => c,
        Err(_) => return Ok(Reached::Refused),
    };
    match pick {
        3 | 4 => fuzz_geometry(&curve),
        5..=10 => fuzz_curvature(&mut rng, &curve),
        _ => fuzz_surface_diffusion(&mut rng, &curve),
    }
}

/// A finding: the case and what went wrong.
struct Finding {
    index: u64,
    what: String,
}

struct Campaign {
    cases: u64,
    /// Cases by [`Reached`]: refused, returned, solved, broke down.
    reached: [u64; 4],
    elapsed: Duration,
    slowest: (Duration, u64),
    findings: Vec<Finding>,
}

/// Runs cases `first..first + cases`, catching panics; a case slower than `hang` is a
/// finding too.
fn campaign(seed: u64, first: u64, cases: u64, hang: Duration) -> Campaign {
    let previous = panic::take_hook();
    panic::set_hook(Box::new(|_| {}));
    let start = Instant::now();
    let (mut slowest, mut findings, mut reached) = ((Duration::ZERO, first), Vec::new(), [0; 4]);
    for index in first..first + cases {
        let t = Instant::now();
        let outcome = panic::catch_unwind(AssertUnwindSafe(|| case(seed, index)));
        let took = t.elapsed();
        if took > slowest.0 {
            slowest = (took, index);
        }
        let what = match outcome {
            Ok(Ok(r)) if took <= hang => {
                reached[r as usize] += 1;
                continue;
            }
            Ok(Ok(_)) => format!("took {took:?}"),
            Ok(Err(what)) => what,
            Err(payload) => {
                let msg = payload
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| payload.downcast_ref::<String>().cloned());
                format!("panicked: {}", msg.unwrap_or_default())
            }
        };
        findings.push(Finding { index, what });
    }
    panic::set_hook(previous);
    Campaign {
        cases,
        reached,
        elapsed: start.elapsed(),
        slowest,
        findings,
    }
}

fn env(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn report(seed: u64, c: &Campaign) -> String {
    let mut out = format!(
        "seed {seed}: {} cases in {:.1} s ({:.0}/s; refused {}, returned {}, runs solved {}, \
         broke down {}), slowest case {} at {:?}, {} findings",
        c.cases,
        c.elapsed.as_secs_f64(),
        c.cases as f64 / c.elapsed.as_secs_f64(),
        c.reached[0],
        c.reached[1],
        c.reached[2],
        c.reached[3],
        c.slowest.1,
        c.slowest.0,
        c.findings.len()
    );
    for f in c.findings.iter().take(20) {
        out += &format!("\n  case {}: {}", f.index, f.what);
    }
    out
}

/// Part of every `cargo test`: a few thousand cases of a fixed seed, about a second.
#[test]
fn fuzz_cases_of_the_fixed_seed_pass() {
    let c = campaign(1, 0, 4000, Duration::from_secs(2));
    assert!(c.findings.is_empty(), "{}", report(1, &c));
}

/// The campaign: `CURVEFLOW_FUZZ_SEED` (default 1), `CURVEFLOW_FUZZ_FIRST` (first case,
/// default 0) and `CURVEFLOW_FUZZ_CASES` (default 10⁶), or one case alone with
/// `CURVEFLOW_FUZZ_CASE`. Prints a progress line every 10⁶ cases.
#[test]
#[ignore = "the long fuzz campaign: make fuzz"]
fn fuzz_campaign() {
    let seed = env("CURVEFLOW_FUZZ_SEED", 1);
    if let Ok(one) = std::env::var("CURVEFLOW_FUZZ_CASE") {
        let index: u64 = one.parse().expect("CURVEFLOW_FUZZ_CASE is a case number");
        println!("case {index}: {:?}", case(seed, index));
        return;
    }
    let (first, cases) = (
        env("CURVEFLOW_FUZZ_FIRST", 0),
        env("CURVEFLOW_FUZZ_CASES", 1_000_000),
    );
    let chunk = 1_000_000;
    let mut total = 0;
    let mut all = Vec::new();
    let start = Instant::now();
    while total < cases {
        let c = campaign(
            seed,
            first + total,
            chunk.min(cases - total),
            Duration::from_secs(2),
        );
        total += c.cases;
        println!("{}", report(seed, &c));
        all.extend(c.findings);
    }
    println!(
        "total: {total} cases of seed {seed} from case {first} in {:.0} s, {} findings",
        start.elapsed().as_secs_f64(),
        all.len()
    );
    assert!(all.is_empty(), "{} findings", all.len());
}
