//! The stopping rule "the curves have stopped moving" ([`RunOptions::stationary`]): its
//! measure on motions whose answer is known, and its runs, fixed and adaptive, of one curve
//! and of a region whose curves merge.

use std::f64::consts::PI;

use curveflow::{
    evolve, geometry, shapes, Adaptive, ConstantForce, Control, CurvatureFlow, CurvatureStepper,
    Curve, Error, EventKind, Iteration, MakeStepper, NoObserver, Observer, PentadiagonalSolver,
    Redistribution, RegionStepper, RunOptions, Scheme, Stationary, StationaryMeasure, StepView,
    StopReason, StructurePreservingStepper, TangentialVelocity, TopologyMode, TopologyOptions,
};

/// 64 nodes at radius `radius(i, step)` and angle `2πi/64 + turn · step`.
fn ring(radius: impl Fn(usize) -> f64, turn: f64, step: usize) -> (Vec<f64>, Vec<f64>) {
    (0..64)
        .map(|i| {
            let angle = 2.0 * PI * i as f64 / 64.0 + turn * step as f64;
            let r = radius(i);
            (r * angle.cos(), r * angle.sin())
        })
        .unzip()
}

/// Feeds steps `1..=steps` of `dt = 0.5` to a rule of window 4; the first step at which it stops.
fn feed(
    measure: &mut StationaryMeasure,
    steps: usize,
    state: impl Fn(usize) -> (Vec<f64>, Vec<f64>),
) -> Option<usize> {
    (1..=steps).find(|&step| {
        let (x, y) = state(step);
        measure.observe(0.5 * step as f64, &x, &y, None)
    })
}

#[test]
fn a_circle_growing_at_constant_speed_measures_its_speed() {
    // Block means of a linear motion differ by the speed times the difference of their mean
    // times, and the polygon's normals are radial: the measure is 0.3 to round-off.
    let mut measure = StationaryMeasure::new(Stationary {
        window: 4.0,
        tol: 0.29,
    });
    let growing = |step: usize| ring(|_| 10.0 + 0.3 * 0.5 * step as f64, 0.0, step);
    assert_eq!(feed(&mut measure, 19, growing), None);
    let rate = measure.rate().unwrap();
    assert!((rate - 0.3).abs() < 1e-12 * 0.3, "{rate}");
    // Just above its speed, it counts as still, once two blocks (4 time units) are complete:
    // the first block holds steps 1-6 (to t = 3 ≥ 1 + 2), the second 7-10.
    let mut above = StationaryMeasure::new(Stationary {
        window: 4.0,
        tol: 0.31,
    });
    assert_eq!(feed(&mut above, 19, growing), Some(10));
}

#[test]
fn a_flicker_every_other_step_cancels() {
    // ±0.4 about a still circle of radius 10: every block has an even number of steps, so
    // their means are the circle's.
    let mut measure = StationaryMeasure::new(Stationary {
        window: 4.0,
        tol: 0.1,
    });
    let flicker = |step: usize| {
        ring(
            |_| 10.0 + 0.4 * if step % 2 == 0 { 1.0 } else { -1.0 },
            0.0,
            step,
        )
    };
    let stopped = feed(&mut measure, 39, flicker).unwrap();
    assert_eq!(stopped, 10);
    assert!(measure.rate().unwrap() < 1e-12, "{:?}", measure.rate());
    assert!(0.5 * stopped as f64 >= 4.0);
}

#[test]
fn nodes_sliding_along_a_still_circle_do_not_count() {
    // The redistribution slides nodes along the curve (1e-4 rad a step here): no pixel moves.
    let mut measure = StationaryMeasure::new(Stationary {
        window: 4.0,
        tol: 1e-3,
    });
    let sliding = |step: usize| ring(|_| 10.0, 1e-4, step);
    assert!(feed(&mut measure, 19, sliding).is_some());
    assert!(measure.rate().unwrap() < 1e-6, "{:?}", measure.rate());
    // The same nodes moved outward by a ten-thousandth of the radius a step do count.
    let mut outward = StationaryMeasure::new(Stationary {
        window: 4.0,
        tol: 1e-3,
    });
    assert_eq!(
        feed(&mut outward, 19, |step| ring(
            |_| 10.0 * (1.0 + 1e-4 * step as f64),
            0.0,
            step
        )),
        None
    );
    assert!((outward.rate().unwrap() - 2e-3).abs() < 1e-12);
}

/// The semi-implicit stepper of `curve` under `β = −εk + force` with the tangential velocity `alpha`.
fn stepper(
    curve: &Curve,
    eps: f64,
    force: f64,
    alpha: TangentialVelocity,
) -> curveflow::Result<CurvatureStepper> {
    let (flow, scheme) = (
        CurvatureFlow::new(eps, Box::new(ConstantForce(force))),
        Scheme::SemiImplicit,
    );
    CurvatureStepper::new(curve, flow, alpha, scheme, Iteration::default())
}

/// A circle of radius 10 growing at `speed`.
fn growing_circle(speed: f64) -> CurvatureStepper {
    stepper(
        &shapes::circle(64, 10.0),
        0.0,
        speed,
        TangentialVelocity::None,
    )
    .unwrap()
}

#[test]
fn a_fixed_step_run_stops_by_the_rule() {
    // The circle grows at 0.3 (its polygon's nodes at 0.3 / cos(π/64), 0.1 % more): a rule
    // of 0.31 stops it once two blocks are complete, at step 10 as above; one of 0.29 never
    // does. (An adaptive run of this exact motion takes a few steps to t_end: the next test
    // has one.)
    let options = |tol: f64| RunOptions {
        stationary: Some(Stationary { window: 4.0, tol }),
        save_every: 3,
        ..RunOptions::new(0.5, 40.0)
    };
    let mut still = growing_circle(0.3);
    let sol = evolve(&mut still, &options(0.31), &mut NoObserver).unwrap();
    assert_eq!(sol.stop, Some(StopReason::Stationary));
    assert_eq!((sol.stats.steps, *sol.times.last().unwrap()), (10, 5.0));
    // The state it stopped at is saved (off the save grid) and is the last.
    let radius = geometry::length(sol.x.last().unwrap(), sol.y.last().unwrap()) / (2.0 * PI);
    assert!((radius - 11.5).abs() < 0.01, "r = {radius}");
    let mut moving = growing_circle(0.3);
    let sol = evolve(&mut moving, &options(0.29), &mut NoObserver).unwrap();
    assert_eq!(sol.stop, Some(StopReason::TEnd));
}

#[test]
fn an_adaptive_run_stops_once_the_curve_has_relaxed() {
    // Surface diffusion takes an ellipse to the circle of its area, its slowest mode decaying
    // as e^{-t/0.4} or so, while the adaptive steps grow: the run stops long before t_end,
    // round to 1e-3 (L² / 4πA).
    let mut stepper = StructurePreservingStepper::new(
        &shapes::ellipse(64, 2.0, 1.0),
        None,
        PentadiagonalSolver::Direct,
    )
    .unwrap();
    let run = RunOptions {
        stationary: Some(Stationary {
            window: 1.0,
            tol: 1e-4,
        }),
        ..RunOptions::adaptive(Adaptive::default(), 1000.0)
    };
    let sol = evolve(&mut stepper, &run, &mut NoObserver).unwrap();
    let last = *sol.times.last().unwrap();
    assert_eq!(sol.stop, Some(StopReason::Stationary));
    assert!((2.0..100.0).contains(&last), "stopped at {last}");
    let ratio = geometry::isoperimetric_ratio(
        *sol.length.last().unwrap(),
        *sol.polygon_area.last().unwrap(),
    );
    assert!(ratio - 1.0 < 1e-3 && ratio > 1.0, "{ratio}");
}

/// Two circles of radius 1 whose centres are `gap + 2` apart, growing at 1 by a small
/// curvature term; with `mode` on they merge.
fn two_circles(gap: f64, mode: TopologyMode) -> RegionStepper<CurvatureStepper> {
    let shifted = |curve: Curve, dx: f64| {
        let x = curve.x().iter().map(|v| v + dx).collect();
        Curve::new(x, curve.y().to_vec()).unwrap()
    };
    let curves = [
        shapes::circle(64, 1.0),
        shifted(shapes::circle(64, 1.0), 2.0 + gap),
    ];
    let make: MakeStepper<CurvatureStepper> = Box::new(|curve, _| {
        let alpha = TangentialVelocity::Redistribution(Redistribution::with_relaxation(10.0));
        stepper(curve, 0.05, 1.0, alpha)
    });
    RegionStepper::new(&curves, make, TopologyOptions::new(mode), 1).unwrap()
}

#[test]
fn a_merge_starts_the_blocks_afresh() {
    // A tolerance no motion reaches stops a run as soon as two blocks are complete: at the
    // window for curves that keep their layout, a window after the merge for curves that merge.
    let run = RunOptions {
        stationary: Some(Stationary {
            window: 1.0,
            tol: 1e300,
        }),
        save_every: 1000,
        ..RunOptions::new(0.01, 10.0)
    };
    let mut apart = two_circles(0.3, TopologyMode::Off);
    let sol = evolve(&mut apart, &run, &mut NoObserver).unwrap();
    assert_eq!(sol.stop, Some(StopReason::Stationary));
    let unmerged = *sol.times.last().unwrap();
    assert!((1.0..1.045).contains(&unmerged), "{unmerged}");

    // Merging, the two become one curve of 125 nodes, which sheds nodes as the overlap's
    // remains smooth out: each change of the node counts starts the blocks afresh.
    let mut merging = two_circles(0.3, TopologyMode::On);
    let mut layouts = Layouts::default();
    let mut sol = evolve(&mut merging, &run, &mut layouts).unwrap();
    merging.finish(&mut sol);
    assert_eq!(sol.stop, Some(StopReason::Stationary));
    let merge = sol
        .events
        .iter()
        .find(|e| e.kind == EventKind::Merge)
        .expect("the circles merge");
    let (last, changed) = (*sol.times.last().unwrap(), layouts.changed);
    assert!(
        merge.time > 0.1 && merge.time <= changed,
        "merged at {}",
        merge.time
    );
    assert!(
        // Each block ends within two steps of its half window (one for round-off in the
        // times, one for the even count).
        last >= changed + 1.0 - 1e-9 && last < changed + 1.0 + 4.5 * 0.01,
        "layout last changed at {changed}, stopped at {last}"
    );
    assert_eq!(sol.curves.last().unwrap().len(), 1);
}

/// The last time the node counts of the region's curves changed.
#[derive(Default)]
struct Layouts {
    counts: Vec<usize>,
    changed: f64,
}

impl Observer for Layouts {
    fn observe(&mut self, view: &StepView<'_>) -> Control {
        let counts: Vec<usize> = view.curves.unwrap().iter().map(|p| p.nodes).collect();
        if counts != self.counts {
            (self.counts, self.changed) = (counts, view.time);
        }
        Control::Continue
    }
}

#[test]
fn a_window_or_tolerance_that_is_not_positive_is_refused() {
    for (window, tol, name) in [
        (0.0, 0.1, "stationary.window"),
        (-1.0, 0.1, "stationary.window"),
        (f64::NAN, 0.1, "stationary.window"),
        (f64::INFINITY, 0.1, "stationary.window"),
        (4.0, 0.0, "stationary.tol"),
        (4.0, f64::NAN, "stationary.tol"),
        (4.0, f64::INFINITY, "stationary.tol"),
    ] {
        let run = RunOptions {
            stationary: Some(Stationary { window, tol }),
            ..RunOptions::new(0.5, 10.0)
        };
        let mut stepper = growing_circle(0.3);
        match evolve(&mut stepper, &run, &mut NoObserver) {
            Err(Error::InvalidParameter { name: named, .. }) => assert_eq!(named, name),
            other => panic!("({window}, {tol}): {other:?}"),
        }
    }
}
