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
