//! Regions of several curves: merging, splitting, vanishing, keep-apart, and the one-curve
//! region that is the curve's own stepper bit for bit.

mod common;

use common::shifted;
use curveflow::{
    evolve, shapes, ConstantForce, CurvatureFlow, CurvatureStepper, Curve, EventKind, Iteration,
    NoObserver, Redistribution, RegionStepper, RunOptions, Scheme, Stepper, TangentialVelocity,
    TopologyMode, TopologyOptions,
};

fn maker(eps: f64, f: f64, scheme: Scheme) -> curveflow::MakeStepper<CurvatureStepper> {
    Box::new(move |curve: &Curve, hole: bool| {
        let flow = CurvatureFlow {
            eps,
            force: Box::new(ConstantForce(if hole { -f } else { f })),
            term: Default::default(),
        };
        let alpha = TangentialVelocity::Redistribution(Redistribution::with_relaxation(10.0));
        CurvatureStepper::new(curve, flow, alpha, scheme, Iteration::default())
    })
}

#[test]
fn two_circles_under_a_pure_force_merge_at_the_time_they_touch() {
    let (r, d, f) = (1.0, 2.4, 1.0);
    let n = 400;
    let circles = [
        shifted(&shapes::circle(n, r), -d / 2.0, 0.0),
        shifted(&shapes::circle(n, r), d / 2.0, 0.0),
    ];
    let mut region = RegionStepper::new(
        &circles,
        maker(0.0, f, Scheme::SemiImplicit),
        TopologyOptions::new(TopologyMode::On),
        1,
    )
    .unwrap();
    let dt = 1e-3;
    let sol = evolve(&mut region, &RunOptions::new(dt, 0.5), &mut NoObserver).unwrap();
    let merge: Vec<_> = region
        .events()
        .iter()
        .filter(|e| e.kind == EventKind::Merge)
        .collect();
    assert_eq!(merge.len(), 1, "{:?}", region.events());
    let expected = (d - 2.0 * r) / (2.0 * f);
    let h = 2.0 * std::f64::consts::PI * r / n as f64;
    eprintln!(
        "merge at {} expected {expected} events {:?}",
        merge[0].time,
        region.events()
    );
    assert!((merge[0].time - expected).abs() < 0.5 * h / f + 2.0 * dt);
    let last = sol.curves.last().unwrap();
    assert_eq!(last.len(), 1);
    eprintln!("last {:?} area {}", last, sol.polygon_area.last().unwrap());
}

#[test]
fn a_region_of_one_curve_is_its_stepper_bit_for_bit() {
    let curve = shapes::nonconvex(200);
    let options = RunOptions::new(1e-3, 0.05);
    let mut alone = maker(1.0, 2.0, Scheme::HigherOrder)(&curve, false).unwrap();
    let a = evolve(&mut alone, &options, &mut NoObserver).unwrap();
    for mode in [TopologyMode::Off, TopologyMode::On] {
        let mut region = RegionStepper::new(
            std::slice::from_ref(&curve),
            maker(1.0, 2.0, Scheme::HigherOrder),
            TopologyOptions::new(mode),
            2,
        )
        .unwrap();
        let b = evolve(&mut region, &options, &mut NoObserver).unwrap();
        assert_eq!(a.x, b.x);
        assert_eq!(a.y, b.y);
        assert_eq!(a.area, b.area);
        assert_eq!(a.checkpoint, b.checkpoint);
        assert!(region.events().is_empty());
        assert_eq!(region.x(), alone.x());
    }
}

/// A force of the whole region: `f = A / A0`, `A` the region's area when the step began, which
/// no curve's stepper sees (each sees its own nodes) and the [`curveflow::BeforeStep`] hook
/// is shown.
struct RegionArea {
    seen: std::sync::Arc<std::sync::Mutex<f64>>,
    initial: f64,
}

impl curveflow::DrivingForce for RegionArea {
    fn evaluate(
        &mut self,
        _t: f64,
        _x: &[f64],
        _y: &[f64],
        _nx: &[f64],
        _ny: &[f64],
        out: &mut [f64],
    ) -> Result<(), curveflow::Cause> {
        out.fill(*self.seen.lock().unwrap() / self.initial);
        Ok(())
    }
}

#[test]
fn a_force_of_the_whole_region_reads_what_the_before_step_hook_is_shown() {
    // Two unit circles far apart, eps = 0, f = A/A0 with A the area of both together: each
    // radius grows as r' = r², r(t) = 1/(1 − t). The force reads 0 until the hook has run, so
    // a stepper that kept the evaluation it made when it was built would not move in its
    // first step; renewed after the hook, it moves by f·dt = dt.
    use std::sync::{Arc, Mutex};
    let n = 400;
    let circles = [
        shifted(&shapes::circle(n, 1.0), -3.0, 0.0),
        shifted(&shapes::circle(n, 1.0), 3.0, 0.0),
    ];
    let initial: f64 = circles
        .iter()
        .map(|c| curveflow::geometry::polygon_area(c.x(), c.y()))
        .sum();
    let seen = Arc::new(Mutex::new(0.0));
    let for_force = seen.clone();
    let make: curveflow::MakeStepper<CurvatureStepper> = Box::new(move |curve: &Curve, _hole| {
        let force = RegionArea {
            seen: for_force.clone(),
            initial,
        };
        let flow = CurvatureFlow {
            eps: 0.0,
            force: Box::new(force),
            term: Default::default(),
        };
        let alpha = TangentialVelocity::Redistribution(Redistribution::with_relaxation(10.0));
        CurvatureStepper::new(
            curve,
            flow,
            alpha,
            Scheme::SemiImplicit,
            Iteration::default(),
        )
    });
    let shown = Arc::new(Mutex::new(Vec::new()));
    let log = shown.clone();
    let hook: curveflow::BeforeStep = Box::new(move |time, x, y, parts| {
        let mut area = 0.0;
        let mut start = 0;
        for part in parts {
            let r = start..start + part.nodes;
            area += curveflow::geometry::polygon_area(&x[r.clone()], &y[r]);
            start += part.nodes;
        }
        *seen.lock().unwrap() = area;
        log.lock().unwrap().push((time, parts.len(), x.len()));
        Ok(())
    });
    let mut region = RegionStepper::new(&circles, make, TopologyOptions::new(TopologyMode::On), 1)
        .unwrap()
        .with_before_step(hook);
    let dt = 1e-4;
    region
        .step(dt, &curveflow::StepControl::counting())
        .unwrap();
    let first = region.x()[..n].iter().zip(&region.y()[..n]);
    let r1: f64 = first.map(|(x, y)| (x + 3.0).hypot(*y)).sum::<f64>() / n as f64;
    // Moved by dt to the share of the polygon's node normal (3e-5 of dt at n = 400); 0 if the
    // force had not been evaluated again after the hook.
    assert!(
        (r1 - (1.0 + dt)).abs() < 1e-3 * dt,
        "first step moved to r = {r1}"
    );
    let options = RunOptions::new(dt, 0.3);
    let sol = evolve(&mut region, &options, &mut NoObserver).unwrap();
    let last = sol.curves.last().unwrap();
    assert_eq!(last.len(), 2);
    // One circle's area is half the region's: r = sqrt(A / 2π) against 1/(1 − t) (t = 0.3 plus
    // the first step), to the first order of the force's lag of a step and the polygon's area.
    let t = 0.3 + dt;
    let r = (sol.polygon_area.last().unwrap() / (2.0 * std::f64::consts::PI)).sqrt();
    assert!((r - 1.0 / (1.0 - t)).abs() < 1e-3 * r, "r = {r}");
    let log = shown.lock().unwrap();
    assert_eq!(log.len(), 1 + 3000);
    assert!(log
        .iter()
        .all(|&(_, curves, nodes)| curves == 2 && nodes == 2 * n));
    assert_eq!(log[0].0, 0.0);
}

#[test]
fn kept_apart_two_growing_circles_are_the_merging_run_bit_for_bit_until_they_meet_and_stop_there() {
    // Under keep apart the hold and the reconnection share one search of the nodes where the
    // hold puts none back: until the fronts come within the contact distance that search
    // finds what the merging run's own finds, so the two runs agree to the last bit; then
    // one merges and the other holds its two fronts where they met.
    let (r, d, f, n) = (1.0, 2.4, 1.0, 400);
    let circles = [
        shifted(&shapes::circle(n, r), -d / 2.0, 0.0),
        shifted(&shapes::circle(n, r), d / 2.0, 0.0),
    ];
    let mut options = RunOptions::new(1e-3, 0.4);
    options.save_every = 1;
    let run = |mode| {
        let mut region = RegionStepper::new(
            &circles,
            maker(0.0, f, Scheme::SemiImplicit),
            TopologyOptions::new(mode),
            1,
        )
        .unwrap();
        let sol = evolve(&mut region, &options, &mut NoObserver).unwrap();
        (sol, region.events().to_vec())
    };
    let (merged, merges) = run(TopologyMode::On);
    let (apart, held) = run(TopologyMode::KeepApart);
    assert!(held.is_empty(), "{held:?}");
    let met = merges
        .iter()
        .find(|e| e.kind == EventKind::Merge)
        .expect("the merging run merges")
        .time;
    let before = merged.times.iter().take_while(|&&t| t < met).count();
    assert!(before > 100 && before < merged.times.len());
    assert_eq!(merged.times[..before], apart.times[..before]);
    assert_eq!(merged.x[..before], apart.x[..before]);
    assert_eq!(merged.y[..before], apart.y[..before]);
    // Kept apart: still two curves at the end, which come no closer than the contact
    // distance at the node spacing where they meet at x = 0, and grew elsewhere.
    let last = apart.curves.last().unwrap();
    assert_eq!(last.len(), 2);
    let (x, y) = (apart.x.last().unwrap(), apart.y.last().unwrap());
    let left = &x[..last[0].nodes];
    let right = &x[last[0].nodes..];
    let gap = right.iter().copied().fold(f64::INFINITY, f64::min)
        - left.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let h = 2.0 * std::f64::consts::PI * r / n as f64;
    assert!(gap > 0.0 && gap < 2.0 * h, "gap {gap}, spacing {h}");
    let top = y.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!((top - (r + f * 0.4)).abs() < 0.01, "top {top}");
}
