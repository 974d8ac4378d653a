//! The structure-preserving surface-diffusion scheme through the public time loop: the
//! area kept to round-off and the length falling at every step, at any τ and on coarse
//! polygons, the limit circle, the figure-eight, and the refused options.

use std::f64::consts::PI;

use curveflow::{
    evolve, geometry, shapes, Curve, Error, NoObserver, PentadiagonalSolver, Redistribution,
    RunOptions, Solution, StopReason, StructurePreservingStepper,
};

fn run(curve: &Curve, dt: f64, t_end: f64) -> Solution {
    let mut stepper = StructurePreservingStepper::new(curve, None, PentadiagonalSolver::Direct)
        .expect("a valid curve");
    evolve(&mut stepper, &RunOptions::new(dt, t_end), &mut NoObserver).expect("no breakdown")
}

/// Largest relative change of the polygon area over the run, and the largest relative
/// growth of the length from one step to the next (negative: it only fell).
fn drift_and_growth(sol: &Solution) -> (f64, f64) {
    let a0 = sol.polygon_area[0];
    let drift = sol
        .polygon_area
        .iter()
        .map(|a| ((a - a0) / a0).abs())
        .fold(0.0, f64::max);
    let growth = sol
        .length
        .windows(2)
        .map(|w| (w[1] - w[0]) / w[0])
        .fold(f64::NEG_INFINITY, f64::max);
    (drift, growth)
}

#[test]
fn keeps_the_area_to_round_off_and_shortens_every_step() {
    for (name, curve, dt) in [
        ("ellipse", shapes::ellipse(64, 2.0, 1.0), 1e-2),
        ("ellipse", shapes::ellipse(64, 2.0, 1.0), 0.5),
        ("nonconvex", shapes::nonconvex(100), 1e-3),
        ("square", shapes::circle(4, 1.0), 0.1),
        ("octagon", shapes::circle(8, 1.0), 1.0),
    ] {
        let sol = run(&curve, dt, 2.0);
        assert_eq!(sol.stop, Some(StopReason::TEnd), "{name} dt={dt}");
        let (drift, growth) = drift_and_growth(&sol);
        assert!(drift <= 1e-12, "{name} dt={dt}: area drift {drift:e}");
        assert!(growth <= 1e-14, "{name} dt={dt}: length grew by {growth:e}");
    }
}

#[test]
fn the_ellipse_becomes_the_circle_of_its_area() {
    let sol = run(&shapes::ellipse(100, 2.0, 1.0), 0.01, 10.0);
    let (x, y) = (sol.x.last().unwrap(), sol.y.last().unwrap());
    let radius = (sol.polygon_area[0] / PI).sqrt();
    let (cx, cy) = (
        x.iter().sum::<f64>() / x.len() as f64,
        y.iter().sum::<f64>() / y.len() as f64,
    );
    let spread = x
        .iter()
        .zip(y)
        .map(|(a, b)| ((a - cx).hypot(b - cy) - radius).abs())
        .fold(0.0, f64::max);
    // The polygon of 100 nodes inscribed in a circle of the same area has its nodes
    // 3.3e-4 outside the radius √(A/π).
    assert!(spread < 5e-4, "nodes {spread:e} from the radius");
    // BGN's equidistribution is asymptotic: at t = 10 min h / max h is 0.832 (0.66 at t = 0).
    let ratio = geometry::spacing_ratio(&segment_lengths(x, y));
    let start = geometry::spacing_ratio(&segment_lengths(&sol.x[0], &sol.y[0]));
    assert!(
        ratio > 0.8 && ratio > start,
        "min/max h = {start} -> {ratio}"
    );
}

fn segment_lengths(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    (0..n)
        .map(|i| (x[i] - x[(i + n - 1) % n]).hypot(y[i] - y[(i + n - 1) % n]))
        .collect()
}

#[test]
fn runs_a_figure_eight_with_its_length_falling() {
    let sol = run(&shapes::figure_eight(80, 1.35), 1e-3, 0.2);
    let (_, growth) = drift_and_growth(&sol);
    assert!(growth <= 1e-14, "length grew by {growth:e}");
    let l = sol.length[0];
    let area_change = (sol.polygon_area.last().unwrap() - sol.polygon_area[0]).abs();
    assert!(
        area_change <= 1e-13 * l * l,
        "signed area moved {area_change:e}"
    );
    assert!(sol.length.last().unwrap() < &(0.9 * l));
}

#[test]
fn refuses_redistribution_and_gauss_seidel() {
    let curve = shapes::circle(16, 1.0);
    let r = StructurePreservingStepper::new(
        &curve,
        Some(Redistribution::with_relaxation(1.0)),
        PentadiagonalSolver::Direct,
    );
    assert!(matches!(r, Err(Error::Unsupported(m)) if m.contains("redistribution")));
    let r =
        StructurePreservingStepper::new(&curve, None, PentadiagonalSolver::paper_gauss_seidel());
    assert!(matches!(r, Err(Error::Unsupported(m)) if m.contains("Gauss-Seidel")));
}

#[test]
fn a_curve_of_any_size_takes_the_same_steps() {
    // Surface diffusion has no length scale: the curve scaled by s with τ scaled by s⁴ is
    // the same run, and Newton, working on the curve scaled to unit length, takes the same
    // iterations.
    let small = shapes::nonconvex(60);
    for s in [1e-3, 1e4] {
        let (x, y): (Vec<f64>, Vec<f64>) = small
            .x()
            .iter()
            .zip(small.y())
            .map(|(a, b)| (s * a, s * b))
            .unzip();
        let big = Curve::new(x, y).unwrap();
        let (a, b) = (
            run(&small, 1e-3, 0.05),
            run(&big, 1e-3 * s.powi(4), 0.05 * s.powi(4)),
        );
        assert_eq!(a.stats.step_solves, b.stats.step_solves, "s = {s}");
        for (u, v) in a.x.last().unwrap().iter().zip(b.x.last().unwrap()) {
            assert!((s * u - v).abs() <= 1e-12 * s, "s = {s}: {u} vs {v}");
        }
    }
}

#[test]
fn a_step_whose_rounded_nodes_coincide_is_a_breakdown() {
    // Found by the fuzz driver (seed 5, case 405537): a flat four-node rectangle, two pairs of
    // nodes 8e-15 apart. Its segments taken from the Newton increments were long enough, but the
    // rounded new nodes of a pair coincided; the step was accepted with a NaN spacing ratio (and
    // a state no curve may have). The new polygon is now measured as the commit rounds it.
    let x = vec![
        1.8821096975431972,
        1.8821096975431972,
        -1.8821096975431972,
        -1.8821096975431972,
    ];
    let y = vec![
        0.0,
        8.520601352264572e-15,
        2.3049196167404697e-16,
        -7.291929514223843e-15,
    ];
    let curve = Curve::new(x, y).unwrap();
    let mut stepper =
        StructurePreservingStepper::new(&curve, None, PentadiagonalSolver::Direct).unwrap();
    let options = RunOptions::new(0.03829108005991158, 0.13401878020969055);
    match evolve(&mut stepper, &options, &mut NoObserver) {
        Ok(sol) => assert!(sol.spacing_ratio.iter().all(|r| r.is_finite()), "{sol:?}"),
        Err(Error::Breakdown(b)) => {
            assert!(b
                .solution
                .spacing_ratio
                .iter()
                .all(|r| r.is_finite() && *r > 0.0));
        }
        Err(other) => panic!("{other}"),
    }
}
