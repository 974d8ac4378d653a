use curveflow::flow::surface_diffusion::*;
use curveflow::*;

fn none() -> Redistribution {
    Redistribution {
        eps1: 0.0,
        kappa1: 0.0,
        kappa2: 0.0,
        eps2: 0.0,
    }
}
fn au(k1: f64) -> Redistribution {
    Redistribution {
        eps1: 1.0,
        kappa1: k1,
        kappa2: 0.0,
        eps2: 0.0,
    }
}
fn ld() -> Redistribution {
    Redistribution {
        eps1: 0.0,
        kappa1: 0.0,
        kappa2: 0.0,
        eps2: 1.0,
    }
}

fn run(curve: &Curve, w: Redistribution, dt: f64, t: f64, every: usize) -> Solution {
    let mut s = SurfaceDiffusionStepper::new(
        curve,
        SurfaceDiffusionOptions {
            redistribution: w,
            solver: PentadiagonalSolver::Direct,
        },
    )
    .unwrap();
    let mut o = RunOptions::new(dt, t);
    o.save_every = every;
    evolve(&mut s, &o, &mut NoObserver).unwrap()
}

#[test]
fn explore_tables() {
    for (name, w) in [("none", none()), ("AU", au(2.0)), ("LD", ld())] {
        let t0 = std::time::Instant::now();
        let sol = run(&shapes::ellipse(100, 2.0, 1.0), w, 1e-3, 2.0, 200);
        println!("{name} {:?}", t0.elapsed());
        for i in 0..sol.times.len() {
            let (l, a) = (sol.length[i], sol.polygon_area[i]);
            println!(
                "{:.1} {:.6} {:.6} {:.4} {:.3}",
                sol.times[i],
                l,
                a,
                l * l / (4.0 * std::f64::consts::PI * a),
                sol.spacing_ratio[i]
            );
        }
    }
}

#[test]
fn explore_gs() {
    for (name, w) in [("none", none()), ("LD", ld())] {
        let t0 = std::time::Instant::now();
        let mut s = SurfaceDiffusionStepper::new(
            &shapes::ellipse(100, 2.0, 1.0),
            SurfaceDiffusionOptions {
                redistribution: w,
                solver: PentadiagonalSolver::paper_gauss_seidel(),
            },
        )
        .unwrap();
        let mut o = RunOptions::new(1e-3, 2.0);
        o.save_every = 200;
        let sol = evolve(&mut s, &o, &mut NoObserver).unwrap();
        println!("GS {name} {:?} sweeps {}", t0.elapsed(), sol.stats.sweeps);
        for i in 0..sol.times.len() {
            let (l, a) = (sol.length[i], sol.polygon_area[i]);
            println!(
                "{:.1} {:.6} {:.6} {:.4} {:.3}",
                sol.times[i],
                l,
                a,
                l * l / (4.0 * std::f64::consts::PI * a),
                sol.spacing_ratio[i]
            );
        }
    }
}

fn lsq_amp(x: &[f64], y: &[f64], m: usize) -> f64 {
    // fit rho = c0 + A cos m phi + B sin m phi
    let mut g = [[0.0f64; 3]; 3];
    let mut b = [0.0f64; 3];
    for j in 0..x.len() {
        let ph = y[j].atan2(x[j]);
        let rho = x[j].hypot(y[j]);
        let f = [1.0, (m as f64 * ph).cos(), (m as f64 * ph).sin()];
        for p in 0..3 { b[p] += f[p] * rho; for q in 0..3 { g[p][q] += f[p] * f[q]; } }
    }
    // solve 3x3 by Cramer
    let det = |a: [[f64; 3]; 3]| a[0][0]*(a[1][1]*a[2][2]-a[1][2]*a[2][1]) - a[0][1]*(a[1][0]*a[2][2]-a[1][2]*a[2][0]) + a[0][2]*(a[1][0]*a[2][1]-a[1][1]*a[2][0]);
    let d = det(g);
    let mut g1 = g; for p in 0..3 { g1[p][1] = b[p]; }
    det(g1) / d
}

#[test]
fn explore_modes() {
    for m in [2usize, 3] {
        for n in [50, 100, 200] {
            for (wn, w) in [("none", none()), ("au", au(1.0))] {
                let delta = 1e-5;
                let (x, y): (Vec<f64>, Vec<f64>) = (0..n).map(|j| {
                    let th = 2.0 * std::f64::consts::PI * j as f64 / n as f64;
                    let rr = 1.0 + delta * (m as f64 * th).cos();
                    (rr * th.cos(), rr * th.sin())
                }).unzip();
                let c = Curve::new(x, y).unwrap();
                let lam = (m * m * (m * m - 1)) as f64;
                let t = 6.0 / lam;
                let dt = 1e-6;
                let steps = (t / dt).round() as usize;
                let sol = run(&c, w, dt, t, steps / 60);
                let amps: Vec<f64> = (0..sol.times.len()).map(|k| lsq_amp(&sol.x[k], &sol.y[k], m)).collect();
                let rates: Vec<String> = (1..=6).map(|q| { let k = 10 * q; format!("{:.3}", (amps[0]/amps[k]).ln() / sol.times[k]) }).collect();
                // rate over [0, 1/lam]
                let k1 = sol.times.iter().position(|&t| t >= 1.0/lam - 1e-12).unwrap();
                println!("m={m} n={n} {wn} a0 {:.3e} rates {:?} over[0,1/lam] {:.4} (t={:.4})", amps[0], rates, (amps[0]/amps[k1]).ln()/sol.times[k1], sol.times[k1]);
            }
        }
    }
}

#[test]
fn explore_table54() {
    let paper = [(10, 0.064, [0.352329, 0.095360, 0.088189]), (20, 0.016, [0.141946, 0.012779, 0.042644]), (40, 0.004, [0.045651, 0.002907, 0.016452]), (80, 0.001, [0.012214, 0.000916, 0.004930]), (160, 0.00025, [0.002296, 0.000197, 0.001067])];
    for (n, dt, p) in paper {
        let mut out = vec![];
        for w in [none(), au(1.0), ld()] {
            let c = shapes::ellipse(n, 2.0, 1.0);
            let mut s = SurfaceDiffusionStepper::new(&c, SurfaceDiffusionOptions { redistribution: w, solver: PentadiagonalSolver::Direct }).unwrap();
            let o = RunOptions::new(dt, 0.96);
            let sol = evolve(&mut s, &o, &mut NoObserver);
            match sol {
                Ok(sol) => { let a0 = sol.polygon_area[0]; out.push(sol.polygon_area.iter().map(|a| (a - a0).abs()).fold(0.0, f64::max)); }
                Err(e) => { println!("n={n} err {e}"); out.push(f64::NAN); }
            }
        }
        println!("n={n} ours {:.6} {:.6} {:.6} paper {:?} ratio {:.3} {:.3} {:.3}", out[0], out[1], out[2], p, out[0]/p[0], out[1]/p[1], out[2]/p[2]);
    }
}

#[test]
fn explore_shapes() {
    let opts = SurfaceDiffusionOptions { redistribution: Redistribution { eps1: 1.0, kappa1: 1.0, kappa2: 1.0, eps2: 0.0 }, solver: PentadiagonalSolver::Direct };
    let c = shapes::figure_eight(100, 1.35);
    println!("fig8 area0 {:e} L0 {}", geometry::polygon_area(c.x(), c.y()), geometry::length(c.x(), c.y()));
    let mut s = SurfaceDiffusionStepper::new(&c, opts).unwrap();
    println!("I = {}", s.rotation_index());
    let mut o = RunOptions::new(1e-5, 1.0);
    o.save_every = 1000;
    let t0 = std::time::Instant::now();
    match evolve(&mut s, &o, &mut NoObserver) {
        Ok(sol) => {
            println!("fig8 stop {:?} at t={} ({:?})", sol.stop, sol.times.last().unwrap(), t0.elapsed());
            for i in (0..sol.times.len()).rev().take(12) { println!("  t={:.5} L={:.5e} L4={:.4e} A={:.3e} ratio {:.3}", sol.times[i], sol.length[i], sol.length[i].powi(4), sol.polygon_area[i], sol.spacing_ratio[i]); }
        }
        Err(Error::Breakdown(b)) => {
            let sol = &b.solution;
            println!("fig8 breakdown {} at t={}", b.cause, b.time);
            for i in (0..sol.times.len()).rev().take(12) { println!("  t={:.5} L={:.5e} L4={:.4e} A={:.3e} ratio {:.3}", sol.times[i], sol.length[i], sol.length[i].powi(4), sol.polygon_area[i], sol.spacing_ratio[i]); }
        }
        Err(e) => println!("{e}"),
    }
    let c = shapes::quatrefoil(100);
    let mut s = SurfaceDiffusionStepper::new(&c, opts).unwrap();
    println!("quatrefoil I = {} A0 {}", s.rotation_index(), geometry::polygon_area(c.x(), c.y()));
    let mut o = RunOptions::new(1e-5, 0.34);
    o.save_every = 3400;
    let sol = evolve(&mut s, &o, &mut NoObserver).unwrap();
    for i in 0..sol.times.len() { let (l, a) = (sol.length[i], sol.polygon_area[i]); println!("  t={:.3} L={:.5} A={:.5} L2/4piA={:.5} ratio {:.3}", sol.times[i], l, a, l*l/(4.0*std::f64::consts::PI*a), sol.spacing_ratio[i]); }
    println!("I after {}", s.rotation_index());
}

#[test]
fn explore_fig8_robust() {
    for (wn, w) in [("none", none()), ("au111", Redistribution { eps1: 1.0, kappa1: 1.0, kappa2: 1.0, eps2: 0.0 }), ("ld", ld())] {
        for dt in [1e-5, 1e-4, 1e-3] {
            for n in [40, 100] {
                let c = shapes::figure_eight(n, 1.35);
                let mut s = SurfaceDiffusionStepper::new(&c, SurfaceDiffusionOptions { redistribution: w, solver: PentadiagonalSolver::Direct }).unwrap();
                let o = RunOptions { save_every: 1000000, ..RunOptions::new(dt, 1.0) };
                match evolve(&mut s, &o, &mut NoObserver) {
                    Ok(sol) => println!("{wn} dt={dt} n={n}: {:?} t={:.5} L={:.3e}", sol.stop, sol.times.last().unwrap(), sol.length.last().unwrap()),
                    Err(Error::Breakdown(b)) => println!("{wn} dt={dt} n={n}: breakdown {} at t={:.5} L={:.3e}", b.cause, b.time, b.solution.length.last().unwrap()),
                    Err(e) => println!("{e}"),
                }
            }
        }
    }
}
