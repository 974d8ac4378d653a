//! Surface-diffusion benchmarks (Mikula & Ševčovič 2005), ns per node so that linear
//! cost shows as a flat line: (a) the bare cyclic pentadiagonal solve with one and with
//! two right-hand sides, the floor of every step; (b) one whole step (α, η, the k-, ν-
//! and x-systems) on a uniform circle; (c) one step of the Table 5.2 run with the direct
//! solver against the paper's Gauss–Seidel, whose cost is dominated by its sweeps; (d) one
//! step of the structure-preserving scheme in the setting of (b), and in (b)'s and (d)'s
//! setting on an ellipse, which moves (a circle is a steady state of both schemes).
use std::hint::black_box;
use std::time::Duration;

use criterion::measurement::WallTime;
use criterion::{
    criterion_group, criterion_main, BenchmarkGroup, BenchmarkId, Criterion, Throughput,
};
use curveflow::banded::{CyclicPentadiagonal, PentadiagonalMatrix};
use curveflow::flow::surface_diffusion::{
    PentadiagonalSolver, SurfaceDiffusionOptions, SurfaceDiffusionStepper,
};
use curveflow::{shapes, Redistribution, StepControl, Stepper, StructurePreservingStepper};

const SIZES: [usize; 5] = [100, 1_000, 10_000, 100_000, 1_000_000];

/// A system shaped like the scheme's k-system: a biharmonic stencil with a mass term and
/// an advection skew, not diagonally dominant.
fn biharmonic(n: usize) -> PentadiagonalMatrix {
    let mut m = PentadiagonalMatrix::zeros(n).unwrap();
    for i in 0..n {
        let skew = 0.1 * (i as f64 * 0.01).sin();
        m.a[i] = 1.0;
        m.b[i] = -4.0 + skew;
        m.c[i] = 6.0 + 0.5;
        m.d[i] = -4.0 - skew;
        m.e[i] = 1.0;
    }
    m
}

/// A group of 10 samples after half a second's warm-up, measured for `seconds`.
fn short_group<'a>(c: &'a mut Criterion, name: &str, seconds: u64) -> BenchmarkGroup<'a, WallTime> {
    let mut group = c.benchmark_group(name);
    group
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(seconds))
        .sample_size(10);
    group
}

fn pentadiagonal(c: &mut Criterion) {
    let mut group = short_group(c, "pentadiagonal_solve", 1);
    for n in SIZES {
        let m = biharmonic(n);
        let (mut u, mut v) = (vec![1.0; n], vec![2.0; n]);
        let mut solver = CyclicPentadiagonal::new(n).unwrap();
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::new("one_rhs", n), &n, |b, _| {
            b.iter(|| {
                u.fill(1.0);
                solver.solve(m.bands(), &mut u).unwrap();
                black_box(&u);
            })
        });
        group.bench_with_input(BenchmarkId::new("two_rhs", n), &n, |b, _| {
            b.iter(|| {
                u.fill(1.0);
                v.fill(2.0);
                solver.solve2(m.bands(), &mut u, &mut v).unwrap();
                black_box((&u, &v));
            })
        });
    }
    group.finish();
}

fn step(c: &mut Criterion) {
    let mut group = short_group(c, "surface_diffusion_step", 1);
    let control = StepControl::counting();
    for n in SIZES {
        let mut stepper = SurfaceDiffusionStepper::new(
            &shapes::circle(n, 1.0),
            SurfaceDiffusionOptions::default(),
        )
        .unwrap();
        // τ ≈ h² as in the paper's refinements (Table 5.4: τ = 6.4 / n²).
        let dt = 6.4 / (n * n) as f64;
        stepper.step(dt, &control).expect("a circle steps");
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| black_box(stepper.step(dt, &control).unwrap()))
        });
    }
    group.finish();
}

fn gauss_seidel_vs_direct(c: &mut Criterion) {
    let mut group = short_group(c, "table_5_2_step", 2);
    let control = StepControl::counting();
    let redistribution = Redistribution {
        eps1: 1.0,
        kappa1: 2.0,
        kappa2: 0.0,
        eps2: 0.0,
    };
    for (name, solver) in [
        ("direct", PentadiagonalSolver::Direct),
        ("gauss_seidel", PentadiagonalSolver::paper_gauss_seidel()),
    ] {
        let options = SurfaceDiffusionOptions {
            redistribution,
            solver,
        };
        let ellipse = shapes::ellipse(100, 2.0, 1.0);
        // Each measured step restarts from the initial ellipse, where Gauss–Seidel needs
        // the most sweeps: the comparison is for the first step of Table 5.2.
        group.bench_function(name, |b| {
            b.iter_batched_ref(
                || SurfaceDiffusionStepper::new(&ellipse, options).unwrap(),
                |stepper| black_box(stepper.step(1e-3, &control).unwrap()),
                criterion::BatchSize::SmallInput,
            )
        });
    }
    group.finish();
}

/// Steps of both schemes at τ = 6.4/n² (as in [`step`]) on the circle and on the ellipse
/// x = 2 cos z, y = sin z, each measured after three warm-up steps (the structure-preserving
/// scheme's first iterate is the extrapolated increment from its second step on).
fn structure_preserving(c: &mut Criterion) {
    let mut group = short_group(c, "structure_preserving_step", 1);
    let control = StepControl::counting();
    for n in SIZES {
        let dt = 6.4 / (n * n) as f64;
        group.throughput(Throughput::Elements(n as u64));
        for (shape, curve) in [
            ("circle", shapes::circle(n, 1.0)),
            ("ellipse", shapes::ellipse(n, 2.0, 1.0)),
        ] {
            let mut ours =
                StructurePreservingStepper::new(&curve, None, PentadiagonalSolver::Direct).unwrap();
            let mut paper =
                SurfaceDiffusionStepper::new(&curve, SurfaceDiffusionOptions::default()).unwrap();
            for _ in 0..3 {
                ours.step(dt, &control).expect("a step");
                paper.step(dt, &control).expect("a step");
            }
            group.bench_with_input(BenchmarkId::new(shape, n), &n, |b, _| {
                b.iter(|| black_box(ours.step(dt, &control).unwrap()))
            });
            group.bench_with_input(BenchmarkId::new(format!("{shape}_paper"), n), &n, |b, _| {
                b.iter(|| black_box(paper.step(dt, &control).unwrap()))
            });
        }
    }
    group.finish();
}

criterion_group!(
    benches,
    pentadiagonal,
    step,
    gauss_seidel_vs_direct,
    structure_preserving
);
criterion_main!(benches);
