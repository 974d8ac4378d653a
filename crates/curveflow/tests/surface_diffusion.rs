//! Surface diffusion of curves (Mikula & Ševčovič 2005) through the public time loop:
//! the paper's Tables 5.1–5.4, the scheme's linear stability and its known area drift,
//! the figure-eight and quatrefoil of Figures 5.3–5.4, and the solver options.
//!
//! NOTES refers to the second part of `shared/papers/NOTES.md`.

use std::f64::consts::PI;

use curveflow::flow::surface_diffusion::{
    fourth_order_operator, PentadiagonalSolver, SurfaceDiffusionOptions, SurfaceDiffusionStepper,
};
use curveflow::{
    banded::PentadiagonalMatrix, evolve, geometry, shapes, Cause, Curve, Error, NoObserver,
    Redistribution, RunOptions, Solution, StepControl, Stepper, StopReason,
};

/// No tangential redistribution: ε1 = ω = ε2 = 0 (Table 5.1).
const NONE: Redistribution = Redistribution {
    eps1: 0.0,
    kappa1: 0.0,
    kappa2: 0.0,
    eps2: 0.0,
};

/// Asymptotically uniform redistribution ε1 = 1, κ1, κ2 = 0, ε2 = 0 (Tables 5.2, 5.4).
const fn au(kappa1: f64) -> Redistribution {
    Redistribution {
        eps1: 1.0,
        kappa1,
        kappa2: 0.0,
        eps2: 0.0,
    }
}

/// Locally diffusive redistribution ε1 = ω = 0, ε2 = 1 (Table 5.3).
const LD: Redistribution = Redistribution {
    eps1: 0.0,
    kappa1: 0.0,
    kappa2: 0.0,
    eps2: 1.0,
};

/// The setting of the paper's Figures 5.2–5.4: ε1 = 1, κ1 = κ2 = 1.
const FIGURES: Redistribution = Redistribution {
    eps1: 1.0,
    kappa1: 1.0,
    kappa2: 1.0,
    eps2: 0.0,
};

fn stepper(curve: &Curve, redistribution: Redistribution) -> SurfaceDiffusionStepper {
    let options = SurfaceDiffusionOptions {
        redistribution,
        solver: PentadiagonalSolver::Direct,
    };
    SurfaceDiffusionStepper::new(curve, options).unwrap()
}

fn run(
    curve: &Curve,
    redistribution: Redistribution,
    dt: f64,
    t_end: f64,
    save_every: usize,
) -> Solution {
    let options = RunOptions {
        save_every,
        ..RunOptions::new(dt, t_end)
    };
    evolve(
        &mut stepper(curve, redistribution),
        &options,
        &mut NoObserver,
    )
    .unwrap()
}

/// One printed row: time, length, area, min r / max r.
type Row = (f64, f64, f64, f64);

/// Checks a run of the 2:1 ellipse (n = 100, τ = 1e-3, NOTES item 8) against a table.
///
/// Tolerances: |ΔL| ≤ 1e-3 and |ΔA| ≤ 1.5e-3 are what an independent implementation of
/// the same scheme reaches (NOTES item 8); the paper solved every system by Gauss–Seidel
/// stopped at increments of 1e-10, which leaves a bias of its own that accumulates in
/// time (NOTES item 9). `length_at_2` relaxes the length at t = 2 where that bias shows
/// (see the callers). min r / max r is printed to two decimals: within 0.01.
fn check_table(redistribution: Redistribution, table: &[Row], length_at_2: f64) -> Solution {
    let sol = run(
        &shapes::ellipse(100, 2.0, 1.0),
        redistribution,
        1e-3,
        2.0,
        200,
    );
    assert_eq!(sol.stop, Some(StopReason::TEnd));
    for &(t, length, area, ratio) in table {
        let k = sol
            .times
            .iter()
            .position(|&s| (s - t).abs() < 1e-9)
            .expect("a saved time");
        let tol_length = if t == 2.0 { length_at_2 } else { 1e-3 };
        let (dl, da) = (sol.length[k] - length, sol.polygon_area[k] - area);
        assert!(
            dl.abs() <= tol_length,
            "t = {t}: length {} vs {length}",
            sol.length[k]
        );
        assert!(
            da.abs() <= 1.5e-3,
            "t = {t}: area {} vs {area}",
            sol.polygon_area[k]
        );
        if t != 0.2 || ratio != 0.36 {
            let dr = sol.spacing_ratio[k] - ratio;
            assert!(
                dr.abs() <= 0.01,
                "t = {t}: min r/max r {} vs {ratio}",
                sol.spacing_ratio[k]
            );
        }
    }
    sol
}

#[test]
fn table_5_1_without_redistribution() {
    let table = [
        (0.0, 9.686855, 6.279052, 0.50),
        (0.2, 9.163085, 6.275085, 0.36),
        (0.4, 8.972153, 6.272706, 0.27),
        (0.6, 8.907421, 6.270957, 0.24),
        (0.8, 8.886850, 6.269648, 0.23),
        (1.0, 8.880245, 6.268606, 0.22),
        (2.0, 8.875194, 6.264775, 0.21),
    ];
    // At t = 2 the direct solve gives L = 8.874183 (ΔL = 1.01e-3); the paper's own
    // Gauss–Seidel gives 8.874528 (ΔL = 6.7e-4, `table_5_1_and_5_3_with_gauss_seidel`):
    // the remainder is the paper's solver bias, so 1.1e-3 here.
    let sol = check_table(NONE, &table, 1.1e-3);
    // The paper prints 0.36 at t = 0.2, between 0.50 and its own 0.27 at t = 0.4; every
    // variant of the scheme gives 0.324 (NOTES item 8), which fits the paper's trend
    // (a misprint of 0.32 is the likely story). Assert our value to its third decimal.
    let k = sol
        .times
        .iter()
        .position(|&s| (s - 0.2).abs() < 1e-9)
        .unwrap();
    assert!(
        (sol.spacing_ratio[k] - 0.324).abs() < 5e-4,
        "{}",
        sol.spacing_ratio[k]
    );
}

#[test]
fn table_5_2_with_asymptotically_uniform_redistribution() {
    let table = [
        (0.0, 9.686855, 6.279052, 0.50),
        (0.2, 9.164443, 6.278972, 0.63),
        (0.4, 8.974767, 6.279188, 0.74),
        (0.6, 8.911797, 6.279617, 0.82),
        (0.8, 8.892818, 6.280140, 0.87),
        (1.0, 8.887552, 6.280698, 0.92),
        (2.0, 8.887520, 6.283582, 0.99),
    ];
    // Here the direct solve is within 3.1e-4 of every printed length.
    let sol = check_table(au(2.0), &table, 1e-3);
    // The paper's AU area at t = 2 exceeds 2π (the scheme's drift, NOTES item 12); so
    // does ours.
    assert!(*sol.polygon_area.last().unwrap() > *sol.polygon_area.first().unwrap());
}

#[test]
fn table_5_3_with_locally_diffusive_redistribution() {
    let table = [
        (0.0, 9.686855, 6.279052, 0.50),
        (0.2, 9.163794, 6.276898, 0.51),
        (0.4, 8.973502, 6.275995, 0.54),
        (0.6, 8.909531, 6.275432, 0.60),
        (0.8, 8.889626, 6.275057, 0.68),
        (1.0, 8.883579, 6.274777, 0.75),
        (2.0, 8.880521, 6.273700, 0.95),
    ];
    // Direct solve at t = 2: L = 8.879480 (ΔL = 1.04e-3); with Gauss–Seidel 8.879529
    // (ΔL = 9.9e-4). As for Table 5.1, 1.1e-3 at t = 2.
    check_table(LD, &table, 1.1e-3);
}

/// The Tables 5.1 and 5.3 runs with the paper's own solver reach the 1e-3 length
/// tolerance at t = 2 as well (the direct solve misses it by 1–4 %).
#[test]
#[ignore = "slow: ~35 s in release (Gauss-Seidel needs ~5000 sweeps per system at τ = 1e-3)"]
fn table_5_1_and_5_3_with_gauss_seidel() {
    for (redistribution, length, area) in [(NONE, 8.875194, 6.264775), (LD, 8.880521, 6.273700)] {
        let options = SurfaceDiffusionOptions {
            redistribution,
            solver: PentadiagonalSolver::paper_gauss_seidel(),
        };
        let mut s = SurfaceDiffusionStepper::new(&shapes::ellipse(100, 2.0, 1.0), options).unwrap();
        let sol = evolve(&mut s, &RunOptions::new(1e-3, 2.0), &mut NoObserver).unwrap();
        assert!((sol.length.last().unwrap() - length).abs() <= 1e-3);
        assert!((sol.polygon_area.last().unwrap() - area).abs() <= 1.5e-3);
    }
}

/// Max |A(t) − A(0)| over t ∈ [0, 0.96], A(0) the initial polygon's area (NOTES item 10).
fn max_area_error(n: usize, dt: f64, redistribution: Redistribution) -> f64 {
    let sol = run(&shapes::ellipse(n, 2.0, 1.0), redistribution, dt, 0.96, 1);
    let a0 = sol.polygon_area[0];
    sol.polygon_area
        .iter()
        .map(|a| (a - a0).abs())
        .fold(0.0, f64::max)
}

#[test]
fn table_5_4_area_errors() {
    // n, τ, then the paper's none / AU (ε1 = 1, κ1 = 1) / LD columns.
    let table = [
        (10, 0.064, [0.352329, 0.095360, 0.088189]),
        (20, 0.016, [0.141946, 0.012779, 0.042644]),
        (40, 0.004, [0.045651, 0.002907, 0.016452]),
        (80, 0.001, [0.012214, 0.000916, 0.004930]),
        (160, 0.00025, [0.002296, 0.000197, 0.001067]),
    ];
    let ours: Vec<[f64; 3]> = table
        .iter()
        .map(|&(n, dt, _)| [NONE, au(1.0), LD].map(|w| max_area_error(n, dt, w)))
        .collect();
    for (row, (&(n, _, paper), errors)) in table.iter().zip(&ours).enumerate() {
        // The paper's claim: AU is more than 10× better than none from n = 20 on
        // (ours: 20.6, 14.2, 12.5, 11.8).
        if n >= 20 {
            assert!(errors[0] > 10.0 * errors[1], "n = {n}: {errors:?}");
        }
        // Within a factor 1.25 of the paper where the grid resolves the ellipse (n = 40,
        // 80; ours 1.05–1.20 × the paper). The coarse rows hinge on the O(h²) choice of
        // the initial curvature (NOTES item 10), and n = 160 on the paper's solver: its
        // Gauss–Seidel bias lowers that row, giving the paper's last EOC of 2.41 where
        // the exact solve gives 2.0 (NOTES item 9; ours are 1.30–1.37 × the paper there).
        if n == 40 || n == 80 {
            for (ours, paper) in errors.iter().zip(paper) {
                let ratio = ours / paper;
                assert!((0.8..=1.25).contains(&ratio), "n = {n}: {ours} vs {paper}");
            }
        }
        // Errors fall like h² (τ ∝ h² too): observed orders 40 → 80 → 160 in 1.7–2.05.
        if row >= 3 {
            for (c, (fine, coarse)) in errors.iter().zip(&ours[row - 1]).enumerate() {
                let eoc = (coarse / fine).log2();
                assert!((1.6..=2.2).contains(&eoc), "n = {n}, column {c}: EOC {eoc}");
            }
        }
    }
    // The last refinement of the direct solve: EOC 2.0 in every column (2.01, 1.94, 2.02).
    for c in 0..3 {
        let eoc = (ours[3][c] / ours[4][c]).log2();
        assert!((eoc - 2.0).abs() < 0.1, "column {c}: EOC {eoc}");
    }
}

#[test]
fn fourth_order_operator_is_symmetric_with_zero_row_sums() {
    // Nonuniform local lengths from a run without redistribution (min r / max r ≈ 0.3).
    let mut s = stepper(&shapes::ellipse(64, 2.0, 1.0), NONE);
    let sol = evolve(&mut s, &RunOptions::new(1e-3, 0.2), &mut NoObserver).unwrap();
    assert!(*sol.spacing_ratio.last().unwrap() < 0.4);
    let r = s.lengths();
    let n = r.len();
    let q: Vec<f64> = (0..n).map(|i| 0.5 * (r[i] + r[(i + 1) % n])).collect();
    // The k- and ν-systems' operator (weights 1/q, masses 1/r) and the x-system's
    // (weights 1/r_{i+1}, masses 1/q).
    let k_weights: (Vec<f64>, Vec<f64>) = (
        q.iter().map(|v| 1.0 / v).collect(),
        r.iter().map(|v| 1.0 / v).collect(),
    );
    let x_weights = (
        (0..n).map(|i| 1.0 / r[(i + 1) % n]).collect(),
        q.iter().map(|v| 1.0 / v).collect(),
    );
    for (weight, mass) in [k_weights, x_weights] {
        let mut m = PentadiagonalMatrix::zeros(n).unwrap();
        fourth_order_operator(&weight, &mass, &mut m);
        let scale = m.c.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
        for i in 0..n {
            // Symmetric bit for bit: entry (i, i−2) is entry (i−2, i), (i, i−1) is (i−1, i).
            assert_eq!(m.a[i], m.e[(i + n - 2) % n]);
            assert_eq!(m.b[i], m.d[(i + n - 1) % n]);
            // Zero row sums up to the round-off of five terms of size `scale`.
            let sum = m.a[i] + m.b[i] + m.c[i] + m.d[i] + m.e[i];
            assert!(sum.abs() <= 1e-14 * scale, "row {i}: {sum:e} of {scale:e}");
            // Positive semidefinite structure: positive diagonal, negative neighbours.
            assert!(m.c[i] > 0.0 && m.b[i] < 0.0 && m.d[i] < 0.0 && m.a[i] > 0.0);
        }
    }
    // On a uniform grid it is the biharmonic stencil (1, −4, 6, −4, 1)/h³ times h.
    let mut m = PentadiagonalMatrix::zeros(8).unwrap();
    fourth_order_operator(&[2.0; 8], &[2.0; 8], &mut m);
    assert_eq!(
        (m.a[3], m.b[3], m.c[3], m.d[3], m.e[3]),
        (8.0, -32.0, 48.0, -32.0, 8.0)
    );
}

/// Amplitude `A` of the least-squares fit `ρ ≈ c₀ + A cos mφ + B sin mφ` of the nodes'
/// polar radius against their polar angle (exact for nonuniform angles too).
fn mode_amplitude(x: &[f64], y: &[f64], m: f64) -> f64 {
    let mut g = [[0.0; 3]; 3];
    let mut b = [0.0; 3];
    for (&x, &y) in x.iter().zip(y) {
        let phi = y.atan2(x);
        let f = [1.0, (m * phi).cos(), (m * phi).sin()];
        for p in 0..3 {
            b[p] += f[p] * x.hypot(y);
            for q in 0..3 {
                g[p][q] += f[p] * f[q];
            }
        }
    }
    let det = |a: [[f64; 3]; 3]| {
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    };
    let mut g1 = g;
    for p in 0..3 {
        g1[p][1] = b[p];
    }
    det(g1) / det(g)
}

/// Mean decay rate of the radius mode `r = 1 + δ cos mθ` over `λt ∈ [0, 3]`, λ = m²(m²−1).
///
/// The scheme's measured rate is not constant in time: because r, k and x are evolved
/// separately (NOTES item 12), the perturbation also excites an O(h²) component that
/// decays more slowly, so the rate read off a window drifts down as the window grows.
/// Over λt ∈ [0, 3] (the amplitude falls by e³) it reproduces both NOTES item 13 values,
/// 11.90 and 71.3, with one window — the protocol used here.
fn mode_decay_rate(n: usize, m: usize, dt: f64) -> f64 {
    let delta = 1e-5;
    let (x, y) = (0..n)
        .map(|j| {
            let theta = 2.0 * PI * j as f64 / n as f64;
            let radius = 1.0 + delta * (m as f64 * theta).cos();
            (radius * theta.cos(), radius * theta.sin())
        })
        .unzip();
    let lambda = (m * m * (m * m - 1)) as f64;
    let t_end = 3.0 / lambda;
    let sol = run(&Curve::new(x, y).unwrap(), NONE, dt, t_end, usize::MAX);
    let first = mode_amplitude(&sol.x[0], &sol.y[0], m as f64);
    let last = mode_amplitude(sol.x.last().unwrap(), sol.y.last().unwrap(), m as f64);
    (first / last).ln() / t_end
}

#[test]
fn linear_stability_of_the_circle() {
    // δ = 1e-5 keeps the nonlinear terms at 1e-5 relative. Backward Euler-type steps
    // lower a rate λ by λ²τ/2: 7e-4 for m = 2 at τ = 1e-5, 5e-3 for m = 3 at τ = 2e-6.
    for (m, dt, exact, notes, tol) in [(2, 1e-5, 12.0, 11.90, 0.01), (3, 2e-6, 72.0, 71.3, 0.05)] {
        let rates = [50, 100, 200].map(|n| mode_decay_rate(n, m, dt));
        // NOTES item 13 at n = 100, to the half unit of its last printed digit
        // (ours: 11.896 and 71.28).
        assert!((rates[1] - notes).abs() <= tol, "m = {m}: {rates:?}");
        // Second order in n towards m²(m²−1). Observed orders 1.98, 2.14 (m = 2) and
        // 1.96, 2.0 (m = 3): at n = 200 the time error, ~3e-3 of the 0.023 that remain for
        // m = 2, already tilts the ratio, hence ±0.2.
        for pair in rates.windows(2) {
            let order = ((exact - pair[0]) / (exact - pair[1])).log2();
            assert!((order - 2.0).abs() < 0.2, "m = {m}: {rates:?}");
        }
    }
}

/// The regular n-gon's predicted area: r and k stay those of the initial polygon
/// (β = 0, α = 0), and the x-system maps the mode e^{iθ} by `1/(1 − τ ε/R⁴)` with
/// `ε = k²R² − 1 = ((φ/2)/sin(φ/2))² − 1`, φ = 2π/n: the discrete k = φ/r of the polygon
/// is a little larger than 1/R, so the k²∂s²x term beats ∂s⁴x and the polygon grows.
fn predicted_polygon_area(n: usize, radius: f64, dt: f64, steps: usize) -> f64 {
    let phi = 2.0 * PI / n as f64;
    let eps = ((0.5 * phi) / (0.5 * phi).sin()).powi(2) - 1.0;
    let a0 = 0.5 * n as f64 * radius * radius * phi.sin();
    a0 * (1.0 - dt * eps / radius.powi(4)).powi(-2 * steps as i32)
}

/// Initial drift rate of the regular n-gon, from [`predicted_polygon_area`]:
/// `dA/dt = 2 A ε / R⁴ = n sin φ · ε / R²`, second order in h = 2π/n (ε ≈ φ²/12).
fn predicted_drift_rate(n: usize, radius: f64) -> f64 {
    let phi = 2.0 * PI / n as f64;
    let eps = ((0.5 * phi) / (0.5 * phi).sin()).powi(2) - 1.0;
    n as f64 * phi.sin() * eps / (radius * radius)
}

#[test]
fn regular_polygon_area_drift() {
    // NOTES item 12 reports "n = 100 circle: dA/dt = 1.03e-3"; that is the circle of the
    // ellipse's area 2π (radius √2, the limit of Tables 5.1–5.3): 1.0334e-3. The unit
    // circle drifts twice as fast (2.0661e-3), since the rate goes like R⁻².
    let notes = predicted_drift_rate(100, 2f64.sqrt());
    assert!((notes / 1.03e-3 - 1.0).abs() < 5e-3, "{notes:e}");
    for radius in [2f64.sqrt(), 1.0] {
        let sol = run(&shapes::circle(100, radius), au(1.0), 1e-3, 1.0, 100);
        for (k, &area) in sol.polygon_area.iter().enumerate() {
            // The closed form is exact for this scheme up to round-off in β ≈ 0: 1e-10
            // relative while the area itself changes by 1.6e-4–3.3e-4 relative.
            let predicted = predicted_polygon_area(100, radius, 1e-3, 100 * k);
            assert!(
                (area / predicted - 1.0).abs() < 1e-10,
                "R = {radius}, t = {}",
                sol.times[k]
            );
        }
        // Over the first 0.1 the rate itself grows by 2εt/R⁴ < 1e-4 relative: 1e-3.
        let measured = (sol.polygon_area[1] - sol.polygon_area[0]) / sol.times[1];
        let rate = predicted_drift_rate(100, radius);
        assert!(
            (measured / rate - 1.0).abs() < 1e-3,
            "R = {radius}: dA/dt = {measured:e}"
        );
        // Second order in h: the n = 200 polygon drifts 4× slower (3.998× by the formula).
        let fine = run(&shapes::circle(200, radius), au(1.0), 1e-3, 0.1, 100);
        let fine_rate = (fine.polygon_area[1] - fine.polygon_area[0]) / fine.times[1];
        assert!(
            (measured / fine_rate - 4.0).abs() < 0.01,
            "{}",
            measured / fine_rate
        );
    }
}

#[test]
fn figure_eight_keeps_zero_area_and_collapses() {
    let curve = shapes::figure_eight(100, 1.35);
    let mut s = stepper(&curve, FIGURES);
    assert_eq!(s.rotation_index(), 0);
    let options = RunOptions {
        save_every: 1000,
        ..RunOptions::new(1e-5, 1.0)
    };
    let sol = evolve(&mut s, &options, &mut NoObserver).unwrap();
    assert_eq!(sol.stop, Some(StopReason::Collapsed));
    // NOTES item 11: extinction near t ≈ 0.70 with scale 1.35 (ours: 0.7007).
    let t_end = *sol.times.last().unwrap();
    assert!((0.69..0.71).contains(&t_end), "collapsed at {t_end}");
    // Zero signed area by symmetry, kept to round-off (|A| ≤ 4e-11 of L₀² = 162).
    assert!(sol.polygon_area.iter().all(|a| a.abs() < 1e-9));
    // Near extinction L⁴ falls linearly (self-similar shrinking): the last three
    // 0.01-intervals before 0.70 lose the same L⁴ to 1 %.
    let l4 = |t: f64| {
        let k = sol
            .times
            .iter()
            .position(|&s| (s - t).abs() < 1e-9)
            .unwrap();
        sol.length[k].powi(4)
    };
    let drops = [
        l4(0.66) - l4(0.67),
        l4(0.67) - l4(0.68),
        l4(0.68) - l4(0.69),
    ];
    assert!(
        drops.iter().all(|d| (d / drops[0] - 1.0).abs() < 0.01),
        "{drops:?}"
    );
}

#[test]
fn quatrefoil_keeps_its_rotation_index_and_becomes_a_triple_circle() {
    let curve = shapes::quatrefoil(100);
    let mut s = stepper(&curve, FIGURES);
    assert_eq!(s.rotation_index(), 3);
    let options = RunOptions {
        save_every: 3400,
        ..RunOptions::new(1e-5, 0.34)
    };
    let sol = evolve(&mut s, &options, &mut NoObserver).unwrap();
    assert_eq!(sol.stop, Some(StopReason::TEnd));
    let last = Curve::new(sol.x.last().unwrap().clone(), sol.y.last().unwrap().clone()).unwrap();
    assert_eq!(stepper(&last, FIGURES).rotation_index(), 3);
    // The tangent angle closes up with the shift 2π·3.
    let nu = s.tangent_angle();
    // ν_{n} = ν_0 + 2π·3: the last turn is one small left turn, 2π·3/100 on the circle.
    let turn_back = nu[0] + 6.0 * PI - nu[99];
    assert!((turn_back - 0.06 * PI).abs() < 0.05, "{turn_back}");
    // L²/(4πA) → 3 for a circle covered three times; the 100-gon covering it three times
    // has (n/π) tan(3π/n) = 3.0089, and the spacing (min r/max r ≈ 0.7) adds ~1e-3.
    let iso = |k: usize| geometry::isoperimetric_ratio(sol.length[k], sol.polygon_area[k]);
    assert!((iso(0) - 4.78).abs() < 0.01);
    let final_iso = iso(sol.times.len() - 1);
    assert!((final_iso - 3.0).abs() < 0.015, "{final_iso}");
    // The area grows ~7 % once the curve is circular (NOTES item 12; ours 7.06 %).
    let growth = sol.polygon_area.last().unwrap() / sol.polygon_area[0] - 1.0;
    assert!((0.06..0.08).contains(&growth), "{growth}");
}

#[test]
fn gauss_seidel_agrees_with_the_direct_solver() {
    let curve = shapes::ellipse(100, 2.0, 1.0);
    let options = RunOptions::new(1e-3, 0.02);
    let direct = run(&curve, au(2.0), 1e-3, 0.02, 1);
    let gs_options = SurfaceDiffusionOptions {
        redistribution: au(2.0),
        solver: PentadiagonalSolver::paper_gauss_seidel(),
    };
    let mut gs = SurfaceDiffusionStepper::new(&curve, gs_options).unwrap();
    let iterated = evolve(&mut gs, &options, &mut NoObserver).unwrap();
    // Each stopped Gauss–Seidel solve is ~1e-8 from the exact one (NOTES item 9); over
    // 20 steps the nodes differ by a few 1e-7.
    let (xd, xg) = (direct.x.last().unwrap(), iterated.x.last().unwrap());
    let (yd, yg) = (direct.y.last().unwrap(), iterated.y.last().unwrap());
    let diff = (0..100)
        .map(|i| (xd[i] - xg[i]).abs().max((yd[i] - yg[i]).abs()))
        .fold(0.0, f64::max);
    assert!(diff < 1e-6 && diff > 0.0, "{diff:e}");
    assert_eq!(direct.stats.sweeps, 0);
    assert!(
        iterated.stats.sweeps > 20 * 4 * 10,
        "{}",
        iterated.stats.sweeps
    );
    assert!(gs.last_sweeps() > 0);
    assert_eq!(iterated.stats.solves, 20 * 3);
}

#[test]
fn failed_steps_leave_the_state_untouched() {
    let control = StepControl::counting();
    // Gauss–Seidel capped at 2 sweeps cannot converge.
    let options = SurfaceDiffusionOptions {
        redistribution: au(2.0),
        solver: PentadiagonalSolver::GaussSeidel {
            tol: 1e-10,
            max_sweeps: 2,
        },
    };
    let curve = shapes::ellipse(50, 2.0, 1.0);
    let mut s = SurfaceDiffusionStepper::new(&curve, options).unwrap();
    let before = (
        s.x().to_vec(),
        s.lengths().to_vec(),
        s.curvature().to_vec(),
        s.tangent_angle().to_vec(),
    );
    assert!(matches!(
        s.step(1e-3, &control),
        Err(Cause::SweepsNotConverged { sweeps: 2, .. })
    ));
    // A step far too large for the nonconvex curve shrinks it below what its conserved
    // area allows: a breakdown, not a collapse.
    let mut t = stepper(&shapes::nonconvex(100), au(1.0));
    let nonconvex = (t.x().to_vec(), t.y().to_vec(), t.log_lengths().to_vec());
    assert!(matches!(t.step(1e-3, &control), Err(Cause::Degenerate(_))));
    assert!(!t.is_collapsing(1e-3));
    assert_eq!(
        (t.x().to_vec(), t.y().to_vec(), t.log_lengths().to_vec()),
        nonconvex
    );
    let after = (
        s.x().to_vec(),
        s.lengths().to_vec(),
        s.curvature().to_vec(),
        s.tangent_angle().to_vec(),
    );
    assert_eq!(before, after);
}

#[test]
fn degenerate_spacing_is_a_breakdown() {
    // Without redistribution the figure-eight at τ = 1e-3 crowds its nodes: the run stops
    // when min r / max r falls below 1e-3, keeping the states computed until then.
    let options = RunOptions {
        save_every: 10,
        ..RunOptions::new(1e-3, 1.0)
    };
    let mut s = stepper(&shapes::figure_eight(100, 1.35), NONE);
    match evolve(&mut s, &options, &mut NoObserver) {
        Err(Error::Breakdown(b)) => {
            assert!(matches!(b.cause, Cause::Degenerate(_)), "{}", b.cause);
            assert!(b.solution.spacing_ratio.iter().all(|&r| r >= 1e-3));
            assert_eq!(b.solution.times.last(), Some(&b.time));
        }
        other => panic!("expected a breakdown, got {other:?}"),
    }
}

#[test]
fn a_step_far_too_large_blows_up_as_a_breakdown() {
    // τ = 759 on a circle of 50 nodes (τ/h⁴ ≈ 1.6e6) without redistribution: the run
    // used to reach t_end with an area of 2.8e117. Surface diffusion only shortens a
    // curve, so the step where the length doubles is refused, with the state before it.
    let options = RunOptions::new(759.3, 7593.0);
    let mut s = stepper(&shapes::circle(50, 1.0), NONE);
    match evolve(&mut s, &options, &mut NoObserver) {
        Err(Error::Breakdown(b)) => {
            let message = b.cause.to_string();
            assert!(message.contains("more than twice the initial"), "{message}");
            let l0 = b.solution.length[0];
            assert!(b.solution.length.iter().all(|&l| l <= 2.0 * l0));
        }
        other => panic!("expected a breakdown, got {other:?}"),
    }
}

#[test]
fn rejects_invalid_options() {
    let curve = shapes::circle(20, 1.0);
    for tol in [0.0, -1.0, f64::NAN] {
        let options = SurfaceDiffusionOptions {
            solver: PentadiagonalSolver::GaussSeidel {
                tol,
                max_sweeps: 10,
            },
            ..SurfaceDiffusionOptions::default()
        };
        assert!(matches!(
            SurfaceDiffusionStepper::new(&curve, options),
            Err(Error::InvalidParameter { name: "tol", .. })
        ));
    }
    let options = SurfaceDiffusionOptions {
        solver: PentadiagonalSolver::GaussSeidel {
            tol: 1e-10,
            max_sweeps: 0,
        },
        ..SurfaceDiffusionOptions::default()
    };
    assert!(matches!(
        SurfaceDiffusionStepper::new(&curve, options),
        Err(Error::InvalidParameter {
            name: "max_sweeps",
            ..
        })
    ));
    let options = SurfaceDiffusionOptions {
        redistribution: Redistribution { eps2: -1.0, ..NONE },
        ..SurfaceDiffusionOptions::default()
    };
    assert!(matches!(
        SurfaceDiffusionStepper::new(&curve, options),
        Err(Error::InvalidParameter { name: "eps2", .. })
    ));
    // A zero-length segment never reaches the stepper: the curve itself is refused.
    let square = Curve::new(vec![0.0, 1.0, 1.0, 1.0, 0.0], vec![0.0, 0.0, 1.0, 1.0, 1.0]);
    assert!(matches!(
        square,
        Err(Error::DuplicateNode {
            node: 2,
            next: 3,
            ..
        })
    ));
    // Nor does a curve whose segment lengths would overflow: no turning angle there.
    let huge = Curve::new(
        vec![1e308, -1e308, -1e308, 1e308],
        vec![-1e308, -1e308, 1e308, 1e308],
    );
    assert!(matches!(
        huge,
        Err(Error::CoordinateTooLarge { node: 0, .. })
    ));
}

#[test]
fn initial_quantities_follow_the_polygon() {
    let curve = shapes::ellipse(40, 2.0, 1.0);
    let s = stepper(&curve, NONE);
    let (x, y) = (curve.x(), curve.y());
    let r = s.lengths();
    // r is the polygon's segment lengths, η = ln r (r = exp η to the 1 ulp of the
    // scheme's exp, so ln r is η to 2 ulp), and Σ r k = 2π I exactly.
    for i in 0..40 {
        let p = (i + 39) % 40;
        assert!((r[i] - (x[i] - x[p]).hypot(y[i] - y[p])).abs() < 1e-15);
        let eta = s.log_lengths()[i];
        assert!((eta - r[i].ln()).abs() <= 2.0 * f64::EPSILON * eta.abs().max(1.0));
    }
    let total_turn: f64 = r.iter().zip(s.curvature()).map(|(r, k)| r * k).sum();
    assert!((total_turn - 2.0 * PI).abs() < 1e-13);
    assert_eq!(s.rotation_index(), 1);
    // Clockwise nodes: I = −1, the curvature changes sign, the flow is the same.
    let reversed = stepper(&curve.reversed(), NONE);
    assert_eq!(reversed.rotation_index(), -1);
    assert!(reversed.curvature().iter().all(|&k| k < 0.0));
    let sol = run(&curve.reversed(), NONE, 1e-3, 0.1, 100);
    let forward = run(&curve, NONE, 1e-3, 0.1, 100);
    assert!((sol.length[1] - forward.length[1]).abs() < 1e-12);
}

#[test]
fn built_in_surface_diffusion_shapes() {
    for n in [4, 7, 8, 16, 100, 1000] {
        // `sample` would panic on coincident consecutive nodes.
        let (quatrefoil, eight) = (shapes::quatrefoil(n), shapes::figure_eight(n, 1.35));
        assert_eq!(quatrefoil.len(), n);
        if n % 2 == 0 {
            assert!(geometry::polygon_area(eight.x(), eight.y()).abs() < 1e-12);
        }
    }
    let q = shapes::quatrefoil(1000);
    // The rose ρ = cos 2φ encloses ½∫cos² 2φ dφ = π/2; the inscribed polygon falls
    // short by O(n⁻²): 1.34e-2 at n = 100, 1.34e-4 at n = 1000.
    let deficit = 0.5 * PI - geometry::polygon_area(q.x(), q.y());
    assert!((deficit - 1.34e-4).abs() < 1e-6, "{deficit:e}");
    assert_eq!(stepper(&q, NONE).rotation_index(), 3);
    assert_eq!(
        stepper(&shapes::figure_eight(1000, 1.0), NONE).rotation_index(),
        0
    );
    assert_eq!(q.x()[0], 1.0);
}

/// α of a step is the running sum of (4.1)'s increments from the old level,
/// `α_0 = 0`, `α_i = α_{i−1} + ε1 (r_i k_i β_i − r_i ⟨kβ⟩) + ω (L/n − r_i)`, with the
/// scheme's `β_i = −(1/r_i)((k_{i+1} − k_i)/q_i − (k_i − k_{i−1})/q_{i−1})`: recomputed
/// here one node after the other, on curves of one block of the lengths pass and of
/// several, the last one short (the running sum is taken a block at a time).
#[test]
fn tangential_velocity_of_a_step_is_the_running_sum_of_its_increments() {
    let weights = Redistribution {
        eps1: 1.0,
        kappa1: 2.0,
        kappa2: 0.5,
        eps2: 0.0,
    };
    for n in [100, 600] {
        let mut s = stepper(&shapes::ellipse(n, 2.0, 1.0), weights);
        let (r, k) = (s.lengths().to_vec(), s.curvature().to_vec());
        let q = |i: usize| 0.5 * (r[i] + r[(i + 1) % n]);
        let rkb: Vec<f64> = (0..n)
            .map(|i| {
                let (im1, ip1) = ((i + n - 1) % n, (i + 1) % n);
                let beta = -((k[ip1] - k[i]) / q(i) - (k[i] - k[im1]) / q(im1)) / r[i];
                r[i] * k[i] * beta
            })
            .collect();
        let length: f64 = r.iter().sum();
        let mean_kb = rkb.iter().sum::<f64>() / length;
        let omega = weights.kappa1 + weights.kappa2 * mean_kb;
        let mut expected = vec![0.0; n];
        for i in 1..n {
            let increment =
                weights.eps1 * (rkb[i] - r[i] * mean_kb) + omega * (length / n as f64 - r[i]);
            expected[i] = expected[i - 1] + increment;
        }
        s.step(1e-5, &StepControl::counting()).unwrap();
        let alpha = s.tangential_velocity();
        let scale = expected.iter().fold(0.0_f64, |m, a| m.max(a.abs()));
        assert!(scale > 1e-3, "n = {n}: α is not trivially zero ({scale:e})");
        assert_eq!(alpha[0], 0.0);
        for i in 0..n {
            assert!(
                (alpha[i] - expected[i]).abs() <= 1e-12 * scale,
                "n = {n}, i = {i}: {} against {}",
                alpha[i],
                expected[i]
            );
        }
    }
}

/// The ellipse 2 cos z, sin z of 100 nodes scaled by `s`, run without redistribution (its
/// relaxation κ1 is a rate, which scaling would change too) with Δt = 1e-4·s⁴ to 1e-2·s⁴,
/// and its nodes divided by `s`; the refusal where `s` is out of range.
fn scaled_ellipse_run(s: f64) -> Result<(Vec<f64>, Vec<f64>), Error> {
    let curve = shapes::ellipse(100, 2.0 * s, s);
    let options = SurfaceDiffusionOptions {
        redistribution: NONE,
        ..SurfaceDiffusionOptions::default()
    };
    let mut st = SurfaceDiffusionStepper::new(&curve, options)?;
    let s4 = s * s * s * s;
    let sol = evolve(
        &mut st,
        &RunOptions::new(1e-4 * s4, 1e-2 * s4),
        &mut NoObserver,
    )?;
    let scaled = |v: &[f64]| v.iter().map(|c| c / s).collect();
    Ok((scaled(sol.x.last().unwrap()), scaled(sol.y.last().unwrap())))
}

#[test]
fn surface_diffusion_is_scale_invariant_within_its_range_and_refuses_curves_beyond() {
    // x → s·x, t → s⁴·t maps the flow to itself while s⁴ stays within f64's range. Beyond,
    // a segment below 1e-75 stopped as a singular system (or had no representable Δt), and
    // the collapse test's L⁴ overflowed above a length of 1e75: refused up front now.
    let (ux, uy) = scaled_ellipse_run(1.0).unwrap();
    for s in [1e-72, 1e-40, 1e40, 1e72] {
        let (x, y) = scaled_ellipse_run(s).unwrap_or_else(|e| panic!("scale {s:e}: {e}"));
        let worst = (0..x.len())
            .map(|i| (x[i] - ux[i]).hypot(y[i] - uy[i]))
            .fold(0.0, f64::max);
        assert!(worst < 1e-12, "scale {s:e}: nodes differ by {worst:e}");
    }
    match scaled_ellipse_run(1e-75) {
        Err(Error::SegmentTooShort { distance, .. }) => assert!(distance < 1e-75),
        other => panic!("expected SegmentTooShort, got {other:?}"),
    }
    match scaled_ellipse_run(1e75) {
        Err(Error::CurveTooLong { length }) => assert!((length / 9.688e75 - 1.0).abs() < 1e-3),
        other => panic!("expected CurveTooLong, got {other:?}"),
    }
}
