//! A time step allocates nothing: every buffer is sized when the stepper is built. This
//! test binary counts heap allocations with a wrapping global allocator and drives the
//! steppers by hand (the loop itself allocates only when it saves a state).
#![allow(unsafe_code)] // a global allocator can only be written with `unsafe impl`

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use curveflow::{
    shapes, ConstantForce, CurvatureFlow, CurvatureStepper, InitialGuess, Iteration,
    Redistribution, Scheme, StepControl, Stepper, TangentialVelocity,
};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is forwarded unchanged to the system allocator.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn no_scheme_allocates_inside_a_step() {
    let control = StepControl::counting();
    for scheme in Scheme::ALL {
        for guess in [InitialGuess::Previous, InitialGuess::Extrapolate] {
            let flow = CurvatureFlow {
                eps: 1.0,
                force: Box::new(ConstantForce(10.0)),
            };
            let alpha = TangentialVelocity::Redistribution(Redistribution {
                eps1: 1.0,
                kappa1: 1.0,
                kappa2: 0.5,
                eps2: 0.5,
            });
            let iteration = Iteration {
                initial_guess: guess,
                ..Iteration::default()
            };
            let mut stepper =
                CurvatureStepper::new(&shapes::nonconvex(400), flow, alpha, scheme, iteration)
                    .unwrap();
            let before = ALLOCATIONS.load(Ordering::SeqCst);
            let mut solves = 0;
            for _ in 0..50 {
                solves += stepper.step(1e-6, &control).unwrap().solves;
            }
            let during = ALLOCATIONS.load(Ordering::SeqCst) - before;
            assert_eq!(
                during, 0,
                "{scheme:?} {guess:?} allocated {during} times in 50 steps"
            );
            assert!(scheme == Scheme::Explicit || solves >= 50);
        }
    }
}
