//! Paper 1 benchmarks, all ns per node so that linear cost shows as a flat line:
//! (a) the bare cyclic tridiagonal solve with two right-hand sides, the floor of every
//! implicit step; (b) one higher-order iteration (geometry, α, assembly, solve), measured
//! as a whole higher-order step divided by its linear solves, which also charges the
//! per-step work (explicit half, commit) to the iterations.
use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use curveflow::{
    banded::CyclicTridiagonal, shapes, ConstantForce, CurvatureFlow, CurvatureStepper,
    InitialGuess, Iteration, Redistribution, Scheme, StepControl, Stepper, TangentialVelocity,
};

const SIZES: [usize; 5] = [100, 1_000, 10_000, 100_000, 1_000_000];

fn tridiagonal(c: &mut Criterion) {
    let mut group = c.benchmark_group("tridiagonal_solve2");
    group
        .measurement_time(Duration::from_secs(2))
        .sample_size(20);
    for n in SIZES {
        let lower = vec![-1.0; n];
        let upper = vec![-1.2; n];
        let diag = vec![4.0; n];
        let (mut u, mut v) = (vec![1.0; n], vec![2.0; n]);
        let mut solver = CyclicTridiagonal::new(n);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                u.fill(1.0);
                v.fill(2.0);
                solver
                    .solve2(&lower, &diag, &upper, &mut u, &mut v)
                    .unwrap();
                black_box((&u, &v));
            })
        });
    }
    group.finish();
}

fn higher_order_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("higher_order_step_per_solve");
    group
        .measurement_time(Duration::from_secs(2))
        .sample_size(10);
    for n in SIZES {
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
                &shapes::nonconvex(n),
                flow,
                alpha,
                Scheme::HigherOrder,
                iteration,
            )
            .unwrap();
            let control = StepControl::counting();
            group.throughput(Throughput::Elements(n as u64));
            group.bench_function(BenchmarkId::new(guess.name(), n), |b| {
                b.iter_custom(|iters| {
                    let mut solves = 0;
                    let start = std::time::Instant::now();
                    for _ in 0..iters {
                        solves += stepper.step(1e-6, &control).unwrap().solves;
                    }
                    // Report time per linear solve: the per-iteration cost.
                    start.elapsed().mul_f64(iters as f64 / solves as f64)
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, tridiagonal, higher_order_step);
criterion_main!(benches);
