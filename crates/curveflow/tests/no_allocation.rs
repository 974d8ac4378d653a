//! A time step allocates nothing: every buffer is sized when the stepper is built. This
//! test binary counts heap allocations with a wrapping global allocator and drives the
//! steppers by hand (the loop itself allocates only when it saves a state). The count is
//! per thread: the test harness's own threads allocate at times of their choosing.
#![allow(unsafe_code)] // a global allocator can only be written with `unsafe impl`

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

mod common;

use common::{chan_vese_maker, shifted};
use curveflow::flow::surface_diffusion::{
    PentadiagonalSolver, SurfaceDiffusionOptions, SurfaceDiffusionStepper,
};
use curveflow::{
    evolve, shapes, Adaptive, Anisotropy, ChanVeseForce, ChanVeseParameters, ConstantForce,
    CurvatureFlow, CurvatureStepper, CurvatureTerm, Curve, DrivingForce, GridField, InitialGuess,
    Iteration, LinearForce, MakeStepper, Mobility, NoObserver, Redistribution, RegionStatistics,
    RegionStepper, RunOptions, ScalarFieldForce, Scheme, Stationary, StepControl, Stepper,
    StructurePreservingStepper, TangentialVelocity, TopologyMode, TopologyOptions, WindSpread,
};

struct Counting;

thread_local! {
    // Const-initialised and without a destructor, so reading it never allocates.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

fn count() {
    ALLOCATIONS.with(|c| c.set(c.get() + 1));
}

// SAFETY: every call is forwarded unchanged to the system allocator.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// ε = 1 and the force 10, which expands the papers' nonconvex curve.
fn expanding_flow() -> CurvatureFlow {
    CurvatureFlow {
        eps: 1.0,
        force: Box::new(ConstantForce(10.0)),
        term: Default::default(),
    }
}

/// Redistribution with ω = 1 and `weight` for both the κ2 and the ε2 term.
fn redistribution(weight: f64) -> TangentialVelocity {
    TangentialVelocity::Redistribution(Redistribution {
        eps1: 1.0,
        kappa1: 1.0,
        kappa2: weight,
        eps2: weight,
    })
}

#[test]
fn no_scheme_allocates_inside_a_step() {
    let control = StepControl::counting();
    for scheme in Scheme::ALL {
        for guess in [InitialGuess::Previous, InitialGuess::Extrapolate] {
            let (flow, alpha) = (expanding_flow(), redistribution(0.5));
            let iteration = Iteration {
                initial_guess: guess,
                ..Iteration::default()
            };
            let mut stepper =
                CurvatureStepper::new(&shapes::nonconvex(400), flow, alpha, scheme, iteration)
                    .unwrap();
            let before = allocations();
            let mut solves = 0;
            for _ in 0..50 {
                solves += stepper.step(1e-6, &control).unwrap().solves;
            }
            let during = allocations() - before;
            assert_eq!(
                during, 0,
                "{scheme:?} {guess:?} allocated {during} times in 50 steps"
            );
            assert!(scheme == Scheme::Explicit || solves >= 50);
        }
    }
}

/// The general velocity: a weight field, the built-in anisotropy, a power law and a sum of
/// a field force and the wind law; its buffers too are sized when the stepper is built.
#[test]
fn no_step_of_the_general_velocity_allocates() {
    let control = StepControl::counting();
    let lines: Vec<f64> = (0..11).map(|i| -5.0 + f64::from(i)).collect();
    let field = || {
        let values = lines
            .iter()
            .flat_map(|&y| lines.iter().map(move |&x| 1.0 + 0.01 * (x + y)));
        ScalarFieldForce(GridField::new(&lines, &lines, values.collect()).unwrap())
    };
    for scheme in Scheme::ALL {
        let wind = WindSpread::new(Box::new(ConstantForce(1.0)), (1.0, 0.5), 2.0).unwrap();
        let terms: Vec<(f64, Box<dyn DrivingForce>)> =
            vec![(0.5, Box::new(field())), (0.2, Box::new(wind))];
        let flow = CurvatureFlow {
            eps: 1.0,
            force: Box::new(LinearForce::new(terms).unwrap()),
            term: CurvatureTerm {
                weight: Some(Box::new(field())),
                anisotropy: Some(Anisotropy::new(4, 0.05, 0.3, Mobility::Energy).unwrap()),
                power: 0.5,
                ..CurvatureTerm::default()
            },
        };
        let alpha = TangentialVelocity::Redistribution(Redistribution::with_relaxation(1.0));
        let curve = shapes::ellipse(400, 2.0, 1.0);
        let mut stepper =
            CurvatureStepper::new(&curve, flow, alpha, scheme, Iteration::default()).unwrap();
        let before = allocations();
        for _ in 0..20 {
            stepper.step(1e-5, &control).unwrap();
        }
        let during = allocations() - before;
        assert_eq!(during, 0, "{scheme:?} allocated {during} times in 20 steps");
    }
}

#[test]
fn no_surface_diffusion_step_allocates() {
    let control = StepControl::counting();
    let redistribution = Redistribution {
        eps1: 1.0,
        kappa1: 1.0,
        kappa2: 0.5,
        eps2: 0.5,
    };
    for solver in [
        PentadiagonalSolver::Direct,
        PentadiagonalSolver::paper_gauss_seidel(),
    ] {
        let options = SurfaceDiffusionOptions {
            redistribution,
            solver,
        };
        let mut stepper =
            SurfaceDiffusionStepper::new(&shapes::ellipse(100, 2.0, 1.0), options).unwrap();
        let before = allocations();
        for _ in 0..20 {
            stepper.step(1e-3, &control).unwrap();
        }
        let during = allocations() - before;
        assert_eq!(during, 0, "{solver:?} allocated {during} times in 20 steps");
    }
}

#[test]
fn no_structure_preserving_step_allocates() {
    let control = StepControl::counting();
    // The nonconvex curve at τ = 1e-3 takes up to six Newton iterations a step, and the
    // first step starts from the old curve, later ones from the extrapolated increment.
    let mut stepper =
        StructurePreservingStepper::new(&shapes::nonconvex(100), None, PentadiagonalSolver::Direct)
            .unwrap();
    let before = allocations();
    let mut iterations = 0;
    for _ in 0..20 {
        iterations += stepper.step(1e-3, &control).unwrap().solves;
    }
    let during = allocations() - before;
    assert_eq!(during, 0, "allocated {during} times in 20 steps");
    assert!(iterations > 20);
}

/// Allocations of an adaptive run to `t_end` that keeps no states, and its steps. The
/// stationary rule looks at blocks of a sixteenth of the run, so that several complete,
/// and never stops it.
fn adaptive_run(stepper: &mut dyn Stepper, t_end: f64) -> (usize, usize) {
    let options = RunOptions {
        keep_states: false,
        stationary: Some(Stationary {
            window: t_end / 8.0,
            tol: f64::MIN_POSITIVE,
        }),
        ..RunOptions::adaptive(Adaptive::default(), t_end)
    };
    let before = allocations();
    let sol = evolve(stepper, &options, &mut NoObserver).unwrap();
    (allocations() - before, sol.stats.steps)
}

#[test]
fn an_adaptive_step_allocates_nothing() {
    // A run allocates when it starts (the kept state, step doubling's companion, the
    // solution), at its first step (the stationary rule's block buffers) and when it ends
    // (the checkpoint); every step and every rejected attempt in between reuses them, so a
    // run sixteen times as long allocates as often.
    let new_steppers = || -> Vec<Box<dyn Stepper>> {
        let curve = shapes::nonconvex(200);
        let mut steppers: Vec<Box<dyn Stepper>> = Scheme::ALL
            .into_iter()
            .map(|scheme| {
                let (flow, alpha) = (expanding_flow(), redistribution(0.0));
                Box::new(
                    CurvatureStepper::new(&curve, flow, alpha, scheme, Iteration::default())
                        .unwrap(),
                ) as Box<dyn Stepper>
            })
            .collect();
        let options = SurfaceDiffusionOptions {
            redistribution: Redistribution::NONE,
            solver: PentadiagonalSolver::Direct,
        };
        steppers.push(Box::new(
            SurfaceDiffusionStepper::new(&shapes::ellipse(64, 2.0, 1.0), options).unwrap(),
        ));
        steppers.push(Box::new(
            StructurePreservingStepper::new(
                &shapes::ellipse(64, 2.0, 1.0),
                None,
                PentadiagonalSolver::Direct,
            )
            .unwrap(),
        ));
        steppers
    };
    let t_ends = [2e-4, 2e-4, 2e-3, 2e-3, 0.05, 0.05];
    for (i, (mut short, mut long)) in new_steppers().into_iter().zip(new_steppers()).enumerate() {
        let (a, steps_a) = adaptive_run(short.as_mut(), t_ends[i]);
        let (b, steps_b) = adaptive_run(long.as_mut(), 16.0 * t_ends[i]);
        assert!(
            steps_b >= steps_a + 4,
            "stepper {i}: {steps_a} and {steps_b} steps"
        );
        assert_eq!(
            a, b,
            "stepper {i}: {a} allocations in {steps_a} steps, {b} in {steps_b}"
        );
    }
}

/// A region of several curves (two outer ones and an annulus, whose hole its stepper sees
/// reversed), on one thread: with topology off, and on while no curves come near (the
/// contact search runs every few steps here, its buffers sized by the first). More threads
/// allocate to start them, a few times a step whatever the number of curves.
#[test]
fn no_step_of_a_region_allocates() {
    let control = StepControl::counting();
    let at = |curve: Curve, dx: f64| {
        let x = curve.x().iter().map(|v| v + dx).collect();
        Curve::new(x, curve.y().to_vec()).unwrap()
    };
    let curves = [
        shapes::circle(100, 1.0),
        at(shapes::circle(120, 1.0), 4.0),
        at(shapes::circle(150, 1.5), 10.0),
        at(shapes::circle(80, 0.5).reversed(), 10.0),
    ];
    for mode in [TopologyMode::Off, TopologyMode::On] {
        let make: MakeStepper<CurvatureStepper> = Box::new(|curve, hole| {
            let flow = CurvatureFlow {
                eps: 1.0,
                force: Box::new(ConstantForce(if hole { -2.0 } else { 2.0 })),
                term: Default::default(),
            };
            let alpha = TangentialVelocity::Redistribution(Redistribution::with_relaxation(10.0));
            CurvatureStepper::new(
                curve,
                flow,
                alpha,
                Scheme::HigherOrder,
                Iteration::default(),
            )
        });
        let mut region = RegionStepper::new(&curves, make, TopologyOptions::new(mode), 1).unwrap();
        // The first steps size the checkpoints and the contact search's buffers.
        for _ in 0..5 {
            region.step(1e-3, &control).unwrap();
        }
        let before = allocations();
        for _ in 0..50 {
            region.step(1e-3, &control).unwrap();
        }
        let during = allocations() - before;
        assert_eq!(during, 0, "{mode:?}: allocated {during} times in 50 steps");
        assert_eq!(region.curves().unwrap().len(), 4);
        assert!(region.events().is_empty());
    }
}

/// The Chan–Vese force of segmentation on a region of two outer curves and an annulus: the
/// means taken once before every step from all of them (the region's hook) and read by every
/// curve's force allocate nothing either.
#[test]
fn no_step_of_a_chan_vese_region_allocates() {
    let control = StepControl::counting();
    // 64 x 80 pixels: bright inside the disk of radius 12 round (40, 32), noise-free.
    let values: Vec<f64> = (0..64)
        .flat_map(|j| {
            (0..80).map(move |i| {
                let (dx, dy) = (f64::from(i) - 40.0, f64::from(j) - 32.0);
                f64::from(u8::from(dx * dx + dy * dy < 144.0))
            })
        })
        .collect();
    let statistics = RegionStatistics::new(64, 80, values).unwrap();
    let force = ChanVeseForce::new(statistics, ChanVeseParameters::new(2.0)).unwrap();
    let curves = [
        shifted(&shapes::circle(100, 5.0), 40.0, 32.0),
        shifted(&shapes::circle(120, 6.0), 15.0, 15.0),
        shifted(&shapes::circle(150, 10.0), 60.0, 50.0),
        shifted(&shapes::circle(80, 4.0).reversed(), 60.0, 50.0),
    ];
    let make = chan_vese_maker(&force, 1.0);
    let mut region = RegionStepper::new(&curves, make, TopologyOptions::new(TopologyMode::On), 1)
        .unwrap()
        .with_before_step(force.before_step());
    for _ in 0..5 {
        region.step(0.02, &control).unwrap();
    }
    let before = allocations();
    for _ in 0..50 {
        region.step(0.02, &control).unwrap();
    }
    let during = allocations() - before;
    assert_eq!(during, 0, "allocated {during} times in 50 steps");
    assert_eq!(region.curves().unwrap().len(), 4);
    // The region encloses the bright disk's middle and background: c_in between 0 and 1.
    let (c_in, c_out) = force.means().unwrap();
    assert!(
        c_in > 0.1 && c_in < 0.9 && c_out > 0.0 && c_out < 0.2,
        "{c_in} {c_out}"
    );
}
