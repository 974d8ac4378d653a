//! Adaptive time steps: the error estimates against the true errors on solutions known in
//! closed form or computed with steps far below the ones tested, the controller's runs
//! against the tolerance, the collapse time, the save times and the rejections.

use std::f64::consts::PI;

use curveflow::flow::surface_diffusion::{SurfaceDiffusionOptions, SurfaceDiffusionStepper};
use curveflow::{
    evolve, geometry, shapes, Adaptive, AdaptiveIteration, AdaptiveState, Checkpoint,
    ConditionPolicy, ConstantForce, Control, CurvatureFlow, CurvatureStepper, Curve, Error,
    Iteration, NoObserver, Observer, PentadiagonalSolver, Redistribution, RunOptions, SavedState,
    Scheme, StepControl, StepSize, StepView, Stepper, StopReason, StructurePreservingStepper,
    TangentialVelocity,
};

fn curvature(curve: &Curve, force: f64, scheme: Scheme) -> CurvatureStepper {
    let flow = CurvatureFlow {
        eps: 1.0,
        force: Box::new(ConstantForce(force)),
        term: Default::default(),
    };
    CurvatureStepper::new(
        curve,
        flow,
        TangentialVelocity::None,
        scheme,
        Iteration::default(),
    )
    .unwrap()
}

/// `r = 1 + δ cos(mθ)`, the curve whose mode `m` surface diffusion damps at the rate
/// `m²(m² − 1)` (linearised about the unit circle).
fn perturbed_circle(n: usize, m: f64, amplitude: f64) -> Curve {
    let (x, y) = (0..n)
        .map(|i| {
            let t = 2.0 * PI * i as f64 / n as f64;
            let r = 1.0 + amplitude * (m * t).cos();
            (r * t.cos(), r * t.sin())
        })
        .unzip();
    Curve::new(x, y).unwrap()
}

fn surface_diffusion(curve: &Curve) -> SurfaceDiffusionStepper {
    let options = SurfaceDiffusionOptions {
        redistribution: Redistribution::NONE,
        solver: PentadiagonalSolver::Direct,
    };
    SurfaceDiffusionStepper::new(curve, options).unwrap()
}

/// How far the stepper's curve lies from the polygon `(x, y)` (the measure the run's
/// estimate uses: the shape, not the parametrisation).
fn largest_distance(a: &dyn Stepper, x: &[f64], y: &[f64]) -> f64 {
    geometry::shape_distance(a.x(), a.y(), x, y)
}

/// One step of `dt` from the stepper's state, as an adaptive run estimates it: step
/// doubling's distance over `2^p − 1`. The stepper is left at the two half steps (the
/// estimate is their error; the run then propagates their local extrapolation where the
/// scheme is first order, see `the_extrapolated_step_is_one_order_higher`).
fn estimated_step(s: &mut dyn Stepper, dt: f64) -> f64 {
    let control = StepControl::adaptive(
        ConditionPolicy::Count,
        AdaptiveIteration {
            tol: 1e-14,
            max_solves: 100,
        },
    );
    let start = s.checkpoint();
    s.step(dt, &control).unwrap();
    let (fx, fy) = (s.x().to_vec(), s.y().to_vec());
    s.restore(&start).unwrap();
    s.step(0.5 * dt, &control).unwrap();
    s.step(0.5 * dt, &control).unwrap();
    largest_distance(s, &fx, &fy) / f64::from((1u32 << s.order()) - 1)
}

/// The state `dt` later by `substeps` steps of `dt/substeps` of `reference`, from `start`.
fn reference_step(reference: &mut dyn Stepper, start: &Checkpoint, dt: f64, substeps: usize) {
    reference.restore(start).unwrap();
    let control = StepControl::counting();
    for _ in 0..substeps {
        reference.step(dt / substeps as f64, &control).unwrap();
    }
}

/// Slope of log y against log x by least squares.
fn slope(x: &[f64], y: &[f64]) -> f64 {
    let (lx, ly): (Vec<f64>, Vec<f64>) = x.iter().zip(y).map(|(a, b)| (a.ln(), b.ln())).unzip();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let cov: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let var: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    cov / var
}

struct Tracked {
    dts: Vec<f64>,
    estimates: Vec<f64>,
    errors: Vec<f64>,
}

/// The estimate and the true error of one step of each `dt` from the state `start`, the
/// truth from `reference` with `substeps` steps per step (from its own copy of `start`).
fn track(
    s: &mut dyn Stepper,
    reference: &mut dyn Stepper,
    (start, reference_start): (&Checkpoint, &Checkpoint),
    dts: &[f64],
    substeps: usize,
) -> Tracked {
    let mut t = Tracked {
        dts: dts.to_vec(),
        estimates: vec![],
        errors: vec![],
    };
    for &dt in dts {
        s.restore(start).unwrap();
        t.estimates.push(estimated_step(s, dt));
        reference_step(reference, reference_start, dt, substeps);
        t.errors
            .push(largest_distance(s, reference.x(), reference.y()));
    }
    t
}

fn ratios(t: &Tracked) -> Vec<f64> {
    t.estimates
        .iter()
        .zip(&t.errors)
        .map(|(e, r)| e / r)
        .collect()
}

/// The estimate falls with a fitted order in `orders`, within 0.1 of the error's, and
/// stays within `ratio` of it at every Δt.
fn assert_tracks(
    t: &Tracked,
    orders: std::ops::RangeInclusive<f64>,
    ratio: std::ops::RangeInclusive<f64>,
) {
    let (p_est, p_err) = (slope(&t.dts, &t.estimates), slope(&t.dts, &t.errors));
    assert!(orders.contains(&p_est), "estimate order {p_est}");
    assert!((p_est - p_err).abs() < 0.1, "{p_est} {p_err}");
    let ratios = ratios(t);
    assert!(ratios.iter().all(|r| ratio.contains(r)), "{ratios:?}");
}

/// An adaptive run of `s` to `t_end` with `adaptive`'s tolerances, which must not break down.
fn run_adaptive(s: &mut dyn Stepper, adaptive: Adaptive, t_end: f64) -> curveflow::Solution {
    evolve(s, &RunOptions::adaptive(adaptive, t_end), &mut NoObserver).unwrap()
}

#[test]
fn the_estimates_track_the_true_error_of_a_step_with_their_order() {
    // The curvature flow with ε = 1 and the force f = 0.5 (on a circle dr/dt = −1/r + 0.5),
    // started from the ellipse a = 1.2, b = 1 so that the shape, not only the radius,
    // moves. The truth is the higher-order scheme with 2000 steps per step, whose own
    // error (O(Δt³/2000²)) is far below every error measured. Step doubling is
    // asymptotically exact (its ratio tends to 1) for every scheme. (The fully implicit
    // scheme's embedded pair, its first iterate against the converged step, measured 5.3–5.5
    // times the truth: the difference of two first-order errors, +3/2 Δt² and −1/2 Δt² on a
    // circle; it is no longer used, see docs/adaptive-steps.md.)
    let curve = shapes::ellipse(64, 1.2, 1.0);
    let dts = [4e-4, 8e-4, 1.6e-3, 3.2e-3];
    for scheme in Scheme::ALL {
        let mut s = curvature(&curve, 0.5, scheme);
        let mut reference = curvature(&curve, 0.5, Scheme::HigherOrder);
        let start = (s.checkpoint(), reference.checkpoint());
        let t = track(&mut s, &mut reference, (&start.0, &start.1), &dts, 2000);
        let (p_est, p_err) = (slope(&t.dts, &t.estimates), slope(&t.dts, &t.errors));
        let ratios = ratios(&t);
        let (order, ratio_range) = match scheme {
            Scheme::HigherOrder => (3.0, 0.95..=1.05),
            _ => (2.0, 0.95..=1.05),
        };
        assert!(
            (p_est - order).abs() < 0.05,
            "{scheme:?}: estimate order {p_est}"
        );
        assert!(
            (p_err - order).abs() < 0.05,
            "{scheme:?}: error order {p_err}"
        );
        assert!(
            ratios.iter().all(|r| ratio_range.contains(r)),
            "{scheme:?}: estimate / error {ratios:?}"
        );
    }
}

#[test]
fn the_extrapolated_step_is_one_order_higher_and_is_what_a_run_propagates() {
    // The extrapolation tableau of a first-order scheme's steps of Δt, Δt/2 and Δt/4:
    // T₂₂ = 2 r_{Δt/2} − r_{Δt} and T₃₂ = 2 r_{Δt/4} − r_{Δt/2} are second order (local
    // error O(Δt³)), and |T₃₂ − T₂₂|/3 estimates T₃₂'s error, which an adaptive run
    // propagates; on the ellipse under the force law, against the same truth as the
    // estimates' test: fitted orders 2.93–2.97, estimate over true error 0.94–1.07
    // (measured 2026-12-22; T₃₂'s error is 0.1–0.8 % of the half steps'). An adaptive run's one step (rtol = 0.1) ends exactly at T₃₂.
    let curve = shapes::ellipse(64, 1.2, 1.0);
    let dts = [4e-4, 8e-4, 1.6e-3, 3.2e-3];
    let control = StepControl::adaptive(
        ConditionPolicy::Count,
        AdaptiveIteration {
            tol: 1e-14,
            max_solves: 100,
        },
    );
    let steps = |s: &mut CurvatureStepper, start: &Checkpoint, dt: f64, n: usize| {
        s.restore(start).unwrap();
        for _ in 0..n {
            s.step(dt / n as f64, &control).unwrap();
        }
        (s.x().to_vec(), s.y().to_vec())
    };
    let extrapolate =
        |h: &[f64], f: &[f64]| -> Vec<f64> { h.iter().zip(f).map(|(h, f)| h + (h - f)).collect() };
    for scheme in [
        Scheme::Explicit,
        Scheme::SemiImplicit,
        Scheme::FullyImplicit,
    ] {
        let mut s = curvature(&curve, 0.5, scheme);
        let mut reference = curvature(&curve, 0.5, Scheme::HigherOrder);
        let (start, reference_start) = (s.checkpoint(), reference.checkpoint());
        let (mut estimates, mut errors) = (vec![], vec![]);
        for &dt in &dts {
            let (fx, fy) = steps(&mut s, &start, dt, 1);
            let (hx, hy) = steps(&mut s, &start, dt, 2);
            let (qx, qy) = steps(&mut s, &start, dt, 4);
            let (t22x, t22y) = (extrapolate(&hx, &fx), extrapolate(&hy, &fy));
            let (t32x, t32y) = (extrapolate(&qx, &hx), extrapolate(&qy, &hy));
            estimates.push(geometry::shape_distance(&t32x, &t32y, &t22x, &t22y) / 3.0);
            reference_step(&mut reference, &reference_start, dt, 2000);
            let (rx, ry) = (reference.x(), reference.y());
            errors.push(geometry::shape_distance(&t32x, &t32y, rx, ry));
        }
        let order = slope(&dts, &errors);
        let ratios: Vec<f64> = estimates.iter().zip(&errors).map(|(e, t)| e / t).collect();
        assert!((2.8..=3.2).contains(&order), "{scheme:?}: order {order}");
        assert!(
            ratios.iter().all(|r| (0.9..=1.1).contains(r)),
            "{scheme:?}: {ratios:?}"
        );
        // The run's one step of dt (the first proposal, accepted at rtol 0.1) is T₃₂ to
        // round-off.
        let dt = dts[1];
        let mut run = curvature(&curve, 0.5, scheme);
        let adaptive = Adaptive {
            rtol: 0.1,
            first_dt: Some(dt),
            ..Adaptive::default()
        };
        let sol = run_adaptive(&mut run, adaptive, dt);
        assert_eq!(sol.stats.steps, 1, "{scheme:?}");
        let mut by_hand = curvature(&curve, 0.5, scheme);
        let start = by_hand.checkpoint();
        let (hx, hy) = steps(&mut by_hand, &start, dt, 2);
        let (qx, qy) = steps(&mut by_hand, &start, dt, 4);
        let (tx, ty) = (extrapolate(&qx, &hx), extrapolate(&qy, &hy));
        let gap = run
            .x()
            .iter()
            .zip(run.y())
            .zip(tx.iter().zip(&ty))
            .map(|((x, y), (tx, ty))| (x - tx).abs().max((y - ty).abs()))
            .fold(0.0_f64, f64::max);
        // Bit for bit for the schemes without iterations; the fully implicit run iterates to
        // its own tolerance, not to 1e-14.
        let bound = if scheme == Scheme::FullyImplicit {
            1e-6
        } else {
            0.0
        };
        assert!(gap <= bound, "{scheme:?}: {gap:e}");
    }
}

#[test]
fn the_surface_diffusion_estimates_track_the_mode_decay() {
    // r = 1 + 0.05 cos 3θ: the mode decays at the rate m²(m² − 1) = 72. The paper's
    // scheme (step doubling of a first-order scheme): the estimate is 0.86–0.94 of the
    // truth (2000 steps per step), and both fall as Δt^1.65–1.69 at these Δt: the
    // 64-node polygon's fastest modes decay at ~(n/2)⁴ ≈ 10⁶, so Δt·10⁶ = 10–80 and the
    // step is not yet in its asymptotic Δt² range for them.
    let curve = perturbed_circle(64, 3.0, 0.05);
    let dts = [1e-5, 2e-5, 4e-5, 8e-5];
    let mut s = surface_diffusion(&curve);
    let mut reference = surface_diffusion(&curve);
    let start = s.checkpoint();
    let t = track(&mut s, &mut reference, (&start, &start), &dts, 2000);
    assert_tracks(&t, 1.6..=2.0, 0.8..=1.05);
}

#[test]
fn the_structure_preserving_estimate_tracks_its_first_order_error() {
    // The structure-preserving scheme spaces its nodes in its first step whatever Δt (the
    // run's estimate measures shapes, so that does not count), and each of its steps keeps
    // a Newton error of about 1e-8 relative that many tiny steps add up: 4000 steps of
    // 2e-6 from this state drift 2.5e-5 from 2000 of 4e-6. So the truth here is 8 steps
    // per step at Δt where the time error dominates (the reference's own error is then
    // about 1/8 of the step's, hence the wider ratio band).
    let curve = perturbed_circle(64, 3.0, 0.05);
    let new =
        || StructurePreservingStepper::new(&curve, None, PentadiagonalSolver::Direct).unwrap();
    let (mut s, mut reference) = (new(), new());
    s.step(1e-6, &StepControl::counting()).unwrap();
    let start = s.checkpoint();
    let dts = [1e-3, 2e-3, 4e-3, 8e-3];
    let t = track(&mut s, &mut reference, (&start, &start), &dts, 8);
    // Both fall as Δt^1.2 here (measured 1.17 and 1.19), the estimate 1.11–1.20 times the
    // truth: at these Δt the fast modes are damped within a step, not yet in the Δt² range.
    assert_tracks(&t, 1.1..=2.1, 0.9..=1.3);
}

#[test]
fn adaptive_runs_meet_the_tolerance_at_t_end() {
    // The controller bounds the error of each step (error per step, as SUNDIALS and
    // Hairer–Wanner's codes do). Every scheme's final curve is within rtol · R of a fine
    // fixed-step run (R ≈ 1 here), measured 2026-12-22: higher-order 0.007–0.24 rtol,
    // explicit 0.20–0.36, semi-implicit 0.25–0.54, fully implicit 0.04–0.15 at rtol
    // 1e-3…1e-5. The first-order schemes get there by local extrapolation: they propagate
    // 2 r_{Δt/2,Δt/2} − r_Δt, second order, whose local errors are O(Δt³) below the
    // estimate's O(Δt²), so that their sum over the N ∝ rtol^(−1/2) steps falls with rtol
    // (without it they added up to 0.03–0.12 √rtol, 30–120 rtol at rtol = 1e-5).
    let curve = shapes::ellipse(64, 1.2, 1.0);
    let t_end = 0.2;
    let mut reference = curvature(&curve, 0.5, Scheme::HigherOrder);
    evolve(
        &mut reference,
        &RunOptions::new(1e-5, t_end),
        &mut NoObserver,
    )
    .unwrap();
    for scheme in Scheme::ALL {
        let mut previous = f64::INFINITY;
        for rtol in [1e-3, 1e-4, 1e-5] {
            let mut s = curvature(&curve, 0.5, scheme);
            let adaptive = Adaptive {
                rtol,
                ..Adaptive::default()
            };
            let sol = run_adaptive(&mut s, adaptive, t_end);
            assert_eq!(sol.stop, Some(StopReason::TEnd));
            assert_eq!(*sol.times.last().unwrap(), t_end);
            assert_eq!(sol.stats.step_sizes.len(), sol.stats.steps);
            let covered: f64 = sol.stats.step_sizes.iter().sum();
            assert!((covered - t_end).abs() < 1e-12, "{covered}");
            let error = largest_distance(&s, reference.x(), reference.y());
            // Error per unit step: measured 0.009–0.34 rtol (2026-12-22; held to rtol with
            // error per step).
            assert!(
                error <= 0.5 * rtol,
                "{scheme:?} rtol {rtol:e}: error {error:e}"
            );
            assert!(error < previous, "{scheme:?}: {error:e} after {previous:e}");
            previous = error;
        }
    }
}

#[test]
fn a_shrinking_circle_collapses_at_its_extinction_time_to_the_tolerance() {
    // Grayson: the unit circle under ε = 1 vanishes at t = 1/2. The run ends once the curve
    // would vanish within rtol · t, so the higher-order scheme, exact on a circle, stops
    // within rtol/2 of it (measured 0.44 and 0.50 rtol at 1e-3 and 1e-5). The first-order
    // schemes add their global time error, which with local extrapolation falls with rtol
    // (measured 0.36–0.48 rtol with the tableau and error per unit step, 0.15–0.47 with
    // error per step; without extrapolation 0.13–0.33 √rtol).
    for scheme in Scheme::ALL {
        for rtol in [1e-3, 1e-5] {
            let mut s = curvature(&shapes::circle(64, 1.0), 0.0, scheme);
            let adaptive = Adaptive {
                rtol,
                ..Adaptive::default()
            };
            let sol = run_adaptive(&mut s, adaptive, 1.0);
            assert_eq!(sol.stop, Some(StopReason::Collapsed), "{scheme:?}");
            let t = *sol.times.last().unwrap();
            assert!((t - 0.5).abs() <= 0.5 * rtol, "{scheme:?} {rtol:e}: {t}");
        }
    }
}

#[test]
fn save_at_lands_exactly_in_both_modes() {
    let save_at = vec![0.013, 0.05, 0.0777, 0.1];
    for step_size in [
        StepSize::Fixed(0.01),
        StepSize::Adaptive(Adaptive::default()),
    ] {
        let mut s = curvature(&shapes::circle(32, 1.0), 0.0, Scheme::HigherOrder);
        let options = RunOptions {
            step_size,
            save_every: 1000,
            save_at: save_at.clone(),
            ..RunOptions::new(0.01, 0.1)
        };
        let sol = evolve(&mut s, &options, &mut NoObserver).unwrap();
        assert_eq!(sol.times, [0.0, 0.013, 0.05, 0.0777, 0.1], "{step_size:?}");
        // The higher-order scheme is exact on a circle: r² = 1 − 2t at every saved time.
        for (t, area) in sol.times.iter().zip(&sol.polygon_area) {
            let circle = shapes::circle(32, (1.0 - 2.0 * t).sqrt());
            let exact = geometry::polygon_area(circle.x(), circle.y());
            assert!(
                (area - exact).abs() < 1e-6,
                "{step_size:?} t = {t}: {area} vs {exact}"
            );
        }
    }
    // A fixed run goes on from a save time to the grid point it was heading for: steps end
    // at 0.01, 0.013, 0.02, …: 10 grid steps and the 2 save times off the grid.
    let mut s = curvature(&shapes::circle(32, 1.0), 0.0, Scheme::SemiImplicit);
    let options = RunOptions {
        save_at: save_at.clone(),
        ..RunOptions::new(0.01, 0.1)
    };
    let sol = evolve(&mut s, &options, &mut NoObserver).unwrap();
    assert_eq!(sol.stats.steps, 12);
    assert_eq!(&sol.times[..4], [0.0, 0.01, 0.013, 0.02]);
}

#[test]
fn bad_save_times_and_adaptive_continuations_are_refused() {
    for (save_at, reason) in [
        (vec![0.05, 0.02], "strictly increasing"),
        (vec![0.05, 0.05], "strictly increasing"),
        (vec![0.2], "(0, t_end]"),
        (vec![-0.01], "(0, t_end]"),
        (vec![f64::NAN], "(0, t_end]"),
    ] {
        for step_size in [
            StepSize::Fixed(0.01),
            StepSize::Adaptive(Adaptive::default()),
        ] {
            let mut s = curvature(&shapes::circle(32, 1.0), 0.0, Scheme::SemiImplicit);
            let options = RunOptions {
                step_size,
                save_at: save_at.clone(),
                ..RunOptions::new(0.01, 0.1)
            };
            match evolve(&mut s, &options, &mut NoObserver) {
                Err(Error::InvalidParameter { name, allowed, .. }) => {
                    assert_eq!(name, "save_at");
                    assert!(allowed.contains(reason), "{allowed}");
                }
                other => panic!("{save_at:?}: {other:?}"),
            }
        }
    }
    let mut s = curvature(&shapes::circle(32, 1.0), 0.0, Scheme::SemiImplicit);
    let options = RunOptions {
        first_step: 3,
        ..RunOptions::adaptive(Adaptive::default(), 0.1)
    };
    assert!(matches!(
        evolve(&mut s, &options, &mut NoObserver),
        Err(Error::Unsupported(msg)) if msg.contains("needs that run's time and controller state")
    ));
    let saved = AdaptiveState {
        time: 0.05,
        proposed: 1e-3,
        previous_error: Some(0.5),
        after_rejection: false,
        initial_length: 2.0 * PI,
        contact_limited: false,
    };
    for (state, name) in [
        (
            AdaptiveState {
                proposed: f64::NAN,
                ..saved
            },
            "resume_adaptive.proposed",
        ),
        (
            AdaptiveState {
                initial_length: 0.0,
                ..saved
            },
            "resume_adaptive.initial_length",
        ),
        (AdaptiveState { time: 0.1, ..saved }, "t_end"),
        // Found by the fuzz driver: a negative error history made the next step NaN, and
        // the rejection loop never ended.
        (
            AdaptiveState {
                previous_error: Some(-0.08),
                ..saved
            },
            "resume_adaptive.previous_error",
        ),
    ] {
        let options = RunOptions {
            first_step: 3,
            resume_adaptive: Some(state),
            ..RunOptions::adaptive(Adaptive::default(), 0.1)
        };
        match evolve(&mut s, &options, &mut NoObserver) {
            Err(Error::InvalidParameter { name: got, .. }) => assert_eq!(got, name),
            other => panic!("{name}: {other:?}"),
        }
    }
    let fixed = RunOptions {
        first_step: 3,
        resume_adaptive: Some(saved),
        ..RunOptions::new(0.01, 0.1)
    };
    assert!(matches!(
        evolve(&mut s, &fixed, &mut NoObserver),
        Err(Error::Unsupported(msg)) if msg.contains("continue it without dt")
    ));
    let bad = Adaptive {
        rtol: -1.0,
        ..Adaptive::default()
    };
    assert!(matches!(
        evolve(&mut s, &RunOptions::adaptive(bad, 0.1), &mut NoObserver),
        Err(Error::InvalidParameter { name: "rtol", .. })
    ));
}

#[test]
fn failed_steps_are_rejected_and_retried_smaller() {
    // A first step far too large: the explicit scheme's unstable step folds the polygon
    // or blows its error up, the fully implicit iterations do not converge in the
    // adaptive cap of 10 solves. Each is retried smaller and the run reaches t_end.
    let curve = shapes::nonconvex(200);
    for scheme in [Scheme::Explicit, Scheme::FullyImplicit, Scheme::HigherOrder] {
        let mut s = curvature(&curve, 0.0, scheme);
        let adaptive = Adaptive {
            first_dt: Some(0.01),
            ..Adaptive::default()
        };
        let sol = run_adaptive(&mut s, adaptive, 0.01);
        assert_eq!(sol.stop, Some(StopReason::TEnd), "{scheme:?}");
        let r = sol.stats.rejected;
        assert!(r.total() >= 1, "{scheme:?}: {r:?}");
        assert_eq!(
            r.total(),
            r.error + r.convergence + r.crossing + r.other + r.degenerate
        );
    }
}

#[test]
fn a_curve_in_other_units_takes_the_same_steps() {
    // x → 100 x, t → 10⁴ t: the same flow, and the tolerances are fractions of the size.
    let small = shapes::ellipse(64, 1.2, 1.0);
    let (x, y) = (
        small.x().iter().map(|v| 100.0 * v).collect(),
        small.y().iter().map(|v| 100.0 * v).collect(),
    );
    let large = Curve::new(x, y).unwrap();
    let run = |curve: &Curve, t_end: f64| {
        let mut s = curvature(curve, 0.0, Scheme::HigherOrder);
        let sol = evolve(
            &mut s,
            &RunOptions::adaptive(Adaptive::default(), t_end),
            &mut NoObserver,
        )
        .unwrap();
        (
            sol.stats.steps,
            sol.stats.rejected.total(),
            sol.length[sol.length.len() - 1],
        )
    };
    let (a, b) = (run(&small, 0.2), run(&large, 2000.0));
    assert_eq!((a.0, a.1), (b.0, b.1));
    assert!((b.2 / a.2 - 100.0).abs() < 1e-6, "{} {}", a.2, b.2);
}

/// Stops the run after `stop` steps and collects the step sizes every saved state hands on.
struct StopAndCollect {
    stop: usize,
    handed_on: Vec<f64>,
}

impl Observer for StopAndCollect {
    fn observe(&mut self, view: &StepView<'_>) -> Control {
        if view.step == self.stop {
            Control::Stop
        } else {
            Control::Continue
        }
    }

    fn saved(&mut self, state: &SavedState<'_>) -> Control {
        self.handed_on.extend_from_slice(state.step_sizes);
        Control::Continue
    }
}

#[test]
fn an_adaptive_run_continued_from_its_checkpoint_takes_the_same_steps_bit_for_bit() {
    // The explicit scheme on the nonconvex curve under a force takes steps up to its stability limit,
    // where the controller's history matters; the time, the proposed step and the error
    // history travel in the checkpoint. To t = 0.004: without a tangential velocity the grid
    // degenerates just before t = 0.005 (spacing ratio 1e-4 at 0.00499 in fine fixed runs).
    let curve = shapes::nonconvex(120);
    let options = RunOptions {
        save_every: 3,
        ..RunOptions::adaptive(Adaptive::default(), 0.004)
    };
    let mut whole_stepper = curvature(&curve, 10.0, Scheme::Explicit);
    let mut all = StopAndCollect {
        stop: usize::MAX,
        handed_on: Vec::new(),
    };
    let whole = evolve(&mut whole_stepper, &options, &mut all).unwrap();
    assert!(whole.stats.steps > 20, "{}", whole.stats.steps);
    // Every step size reaches the saved states' observer once, kept or not.
    assert_eq!(all.handed_on, whole.stats.step_sizes);
    let streamed = RunOptions {
        keep_states: false,
        ..options.clone()
    };
    let mut flat = StopAndCollect {
        stop: usize::MAX,
        handed_on: Vec::new(),
    };
    let unkept = evolve(
        &mut curvature(&curve, 10.0, Scheme::Explicit),
        &streamed,
        &mut flat,
    )
    .unwrap();
    assert_eq!(flat.handed_on, whole.stats.step_sizes);
    assert!(unkept.stats.step_sizes.is_empty());

    let mut first = curvature(&curve, 10.0, Scheme::Explicit);
    let mut stop = StopAndCollect {
        stop: 10,
        handed_on: Vec::new(),
    };
    let part = evolve(&mut first, &options, &mut stop).unwrap();
    assert_eq!(part.stop, Some(StopReason::Callback));
    let state = AdaptiveState::read(&part.checkpoint).unwrap().unwrap();
    assert_eq!(state.time, *part.times.last().unwrap());
    assert_eq!(state.initial_length, geometry::length(curve.x(), curve.y()));
    let mut second = curvature(&curve, 10.0, Scheme::Explicit);
    second.restore(&part.checkpoint).unwrap();
    let rest_options = RunOptions {
        first_step: 10,
        resume_adaptive: Some(state),
        ..options.clone()
    };
    let rest = evolve(&mut second, &rest_options, &mut NoObserver).unwrap();
    assert_eq!(rest.stats.steps, whole.stats.steps - 10);
    assert_eq!(
        [&part.stats.step_sizes[..], &rest.stats.step_sizes[..]].concat(),
        whole.stats.step_sizes
    );
    assert_eq!(rest.x.last(), whole.x.last());
    assert_eq!(rest.checkpoint, whole.checkpoint);
    // A fixed run's checkpoint has no adaptive state.
    let fixed = evolve(
        &mut curvature(&curve, 10.0, Scheme::Explicit),
        &RunOptions::new(1e-6, 1e-5),
        &mut NoObserver,
    )
    .unwrap();
    assert_eq!(AdaptiveState::read(&fixed.checkpoint).unwrap(), None);
}

#[test]
fn a_proposed_step_below_the_floor_is_taken_at_the_floor() {
    // Found by the fuzz driver (seed 1, case 1018): a continued state proposing 2.2e-308 at
    // t = 0.31 took steps of 0 (t + 2.2e-308 is t), every one accepted. The run's steps are
    // never shorter than its floor 1e-12 · t_end.
    let mut s = curvature(&shapes::circle(32, 1.0), 0.0, Scheme::SemiImplicit);
    let options = RunOptions {
        first_step: 5,
        resume_adaptive: Some(AdaptiveState {
            time: 0.3,
            proposed: f64::MIN_POSITIVE,
            previous_error: None,
            after_rejection: false,
            initial_length: 2.0 * PI,
            contact_limited: false,
        }),
        ..RunOptions::adaptive(Adaptive::default(), 0.4)
    };
    let sol = evolve(&mut s, &options, &mut NoObserver).unwrap();
    assert_eq!(sol.stop, Some(StopReason::TEnd));
    // A step size is the difference of two times near 0.3: exact to their ulp.
    let (floor, ulp) = (1e-12 * 0.4, 0.4 * f64::EPSILON);
    assert!((sol.stats.step_sizes[0] - floor).abs() <= ulp);
    assert!(sol.stats.step_sizes.iter().all(|&h| h >= floor - ulp));
    // The controller grows the step fivefold a step from there: 0.1 in about 20 steps.
    assert!(sol.stats.steps < 40, "{}", sol.stats.steps);
}

/// A circle of radius 100 on `n` nodes, each moved out or in by `fraction` of the spacing in
/// turn: a zigzag at the node scale, the stiff start a traced contour's staircase gives.
fn zigzag_circle(n: usize, fraction: f64) -> Curve {
    let h = 2.0 * PI * 100.0 / n as f64;
    let (x, y) = (0..n)
        .map(|i| {
            let t = 2.0 * PI * i as f64 / n as f64;
            let r = 100.0 + if i % 2 == 0 { fraction } else { -fraction } * h;
            (r * t.cos(), r * t.sin())
        })
        .unzip();
    Curve::new(x, y).unwrap()
}

#[test]
fn a_step_that_changes_a_segment_by_half_its_length_is_refused() {
    // 800 nodes at spacing h = 0.79 on a zigzag of ±0.35 h: the tolerance rtol · R is 1.2 h at
    // rtol = 1e-2 and 12 h at 1e-1, and the shape distance alone let the explicit scheme
    // crumple the polygon within it (measured before a segment's change was limited to half
    // its length, 2026-12-22: at 1e-2 the run lost 1.4 % of area more than the area law
    // allows and ended 1.03 rtol · R off the circle; at 1e-1 it ended in NodesCrossed at
    // t = 0.13, its accepted states converging on a fold). Now both runs reach t = 100 on the
    // circle of the area law, dA/dt = −2π (measured: 0.11 and 0.0064 rtol · R off it, the
    // area to 7e-6 and 9e-6).
    let curve = zigzag_circle(800, 0.35);
    let area = geometry::polygon_area(curve.x(), curve.y());
    let size = geometry::length(curve.x(), curve.y()) / (2.0 * PI);
    let t_end = 100.0;
    let expected_area = area - 2.0 * PI * t_end;
    let radius = (expected_area / PI).sqrt();
    for rtol in [1e-2, 1e-1] {
        let flow = CurvatureFlow {
            eps: 1.0,
            force: Box::new(ConstantForce(0.0)),
            term: Default::default(),
        };
        // An adaptive run's default redistribution: ω = 1/t_c + ⟨kβ⟩, t_c = R²/ε.
        let weights = Redistribution {
            eps1: 1.0,
            kappa1: 1.0 / (size * size),
            kappa2: 1.0,
            eps2: 0.0,
        };
        let mut s = CurvatureStepper::new(
            &curve,
            flow,
            TangentialVelocity::Redistribution(weights),
            Scheme::Explicit,
            Iteration::default(),
        )
        .unwrap();
        let adaptive = Adaptive {
            rtol,
            ..Adaptive::default()
        };
        let sol = run_adaptive(&mut s, adaptive, t_end);
        assert_eq!(sol.stop, Some(StopReason::TEnd), "rtol {rtol}");
        let off = (0..s.x().len())
            .map(|i| (s.x()[i].hypot(s.y()[i]) - radius).abs())
            .fold(0.0, f64::max);
        let final_size = geometry::length(s.x(), s.y()) / (2.0 * PI);
        assert!(off <= 0.2 * rtol * final_size, "rtol {rtol}: {off}");
        let area_error = (geometry::polygon_area(s.x(), s.y()) - expected_area) / area;
        assert!(area_error.abs() <= 1e-4, "rtol {rtol}: {area_error}");
    }
}
