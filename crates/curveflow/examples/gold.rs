//! The Table 4.14 gold run from Rust alone: the nonconvex curve (4.15), f = 10, ε = 1, ω = 1.
use curveflow::{
    evolve, shapes, ConstantForce, CurvatureFlow, CurvatureStepper, InitialGuess, Iteration,
    NoObserver, Redistribution, RunOptions, Scheme, TangentialVelocity,
};

fn main() -> Result<(), curveflow::Error> {
    for guess in [InitialGuess::Previous, InitialGuess::Extrapolate] {
        let flow = CurvatureFlow {
            eps: 1.0,
            force: Box::new(ConstantForce(10.0)),
        };
        let alpha = TangentialVelocity::Redistribution(Redistribution::with_relaxation(1.0));
        let iteration = Iteration {
            initial_guess: guess,
            ..Iteration::default()
        };
        let mut stepper = CurvatureStepper::new(
            &shapes::nonconvex(3200),
            flow,
            alpha,
            Scheme::HigherOrder,
            iteration,
        )?;
        let mut options = RunOptions::new(1.25e-5, 0.02);
        options.save_every = 100;
        let start = std::time::Instant::now();
        let sol = evolve(&mut stepper, &options, &mut NoObserver)?;
        println!(
            "{:?}: area {:.7} polygon {:.7} solves/step {:.3} in {:.3} s",
            guess,
            sol.area.last().unwrap(),
            sol.polygon_area.last().unwrap(),
            sol.stats.solves as f64 / sol.stats.steps as f64,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
