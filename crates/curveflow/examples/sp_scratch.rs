use curveflow::*;
use std::time::Instant;
fn main() {
    let control = StepControl::counting();
    for n in [1000usize, 10_000, 100_000] {
        let dt = 6.4 / (n * n) as f64;
        for (name, c) in [
            ("circle", shapes::circle(n, 1.0)),
            ("ellipse", shapes::ellipse(n, 2.0, 1.0)),
        ] {
            let mut sp =
                StructurePreservingStepper::new(&c, None, PentadiagonalSolver::Direct).unwrap();
            let mut paper =
                SurfaceDiffusionStepper::new(&c, SurfaceDiffusionOptions::default()).unwrap();
            for _ in 0..3 {
                sp.step(dt, &control).unwrap();
                paper.step(dt, &control).unwrap();
            }
            let reps = (3_000_000 / n).max(5);
            let mut best = (f64::MAX, f64::MAX);
            let mut it = 0;
            for _ in 0..3 {
                let t = Instant::now();
                for _ in 0..reps {
                    it += sp.step(dt, &control).unwrap().solves;
                }
                let tsp = t.elapsed().as_secs_f64() / reps as f64;
                let t = Instant::now();
                for _ in 0..reps {
                    paper.step(dt, &control).unwrap();
                }
                let tp = t.elapsed().as_secs_f64() / reps as f64;
                best = (best.0.min(tsp), best.1.min(tp));
            }
            let (tsp, tp) = best;
            println!(
                "{name} n={n} sp {:.1} ns/node ({:.2} it/step) paper {:.1} ns/node ratio {:.2}",
                tsp * 1e9 / n as f64,
                it as f64 / (3 * reps) as f64,
                tp * 1e9 / n as f64,
                tsp / tp
            );
        }
    }
}
