//! The semi-implicit iterations shared by the fully implicit and the higher-order scheme.

use super::{CurvatureStepper, InitialGuess, Solved, System};
use crate::error::Cause;
use crate::evolve::{StepControl, StepReport};
use crate::flow::curvature_force::Frame;

/// Iterates `solve` with coefficients from the latest iterate until the length test of
/// (3.9) holds, then solves once more and leaves that solution as the iterate (NOTES
/// item 7: this lagged acceptance, what a do-while loop computing L with the coefficients
/// does, is what reproduces the tables). `solve` gets the old frame, the iterate's frame
/// with the nodes it was made of, r^m, and where to write the solution.
pub(super) fn iterate(
    s: &mut CurvatureStepper,
    dt: f64,
    control: &StepControl,
    solve: impl Fn(
        &mut System,
        &Frame,
        (&Frame, (&[f64], &[f64])),
        (&[f64], &[f64]),
        (&mut [f64], &mut [f64]),
    ) -> Solved,
) -> Result<StepReport, Cause> {
    // An adaptive run stops the iterations at its own scale-aware tolerance (its error
    // estimate is step doubling, see `crate::step_size`).
    let adaptive = control.adaptive_iteration();
    let (tol, max_iter) = match adaptive {
        Some(a) => (a.tol, a.max_solves.min(s.iteration.max_iter)),
        None => (s.iteration.tol, s.iteration.max_iter),
    };
    // With the paper's first iterate r^m the frame of r^m already is that of the iterate.
    let mut iterate_is_old = true;
    if adaptive.is_none()
        && s.iteration.initial_guess == InitialGuess::Extrapolate
        && s.continues_with(dt)
    {
        if s.same_dt_steps >= 2 {
            for i in 0..s.x.len() {
                s.ix[i] = 3.0 * (s.x[i] - s.px[i]) + s.ppx[i];
                s.iy[i] = 3.0 * (s.y[i] - s.py[i]) + s.ppy[i];
            }
        } else {
            for i in 0..s.x.len() {
                s.ix[i] = 2.0 * s.x[i] - s.px[i];
                s.iy[i] = 2.0 * s.y[i] - s.py[i];
            }
        }
        s.iterate
            .evaluate(&mut s.flow, &s.tangential, &s.ix, &s.iy)?;
        iterate_is_old = false;
    }
    let mut report = StepReport::default();
    let mut previous_length = if iterate_is_old {
        s.old.length
    } else {
        s.iterate.length
    };
    let mut converged = false;
    loop {
        let state = (&s.x[..], &s.y[..]);
        let it = if iterate_is_old {
            (&s.old, state)
        } else {
            (&s.iterate, (&s.ix[..], &s.iy[..]))
        };
        let out = (&mut s.jx[..], &mut s.jy[..]);
        let solved = solve(&mut s.system, &s.old, it, state, out);
        std::mem::swap(&mut s.ix, &mut s.jx);
        std::mem::swap(&mut s.iy, &mut s.jy);
        solved.check(control, dt, &mut report)?;
        if converged {
            let frame = if iterate_is_old { &s.old } else { &s.iterate };
            s.system_h.copy_from_slice(&frame.h);
            return Ok(report);
        }
        s.iterate
            .evaluate(&mut s.flow, &s.tangential, &s.ix, &s.iy)?;
        iterate_is_old = false;
        let change = (s.iterate.length - previous_length).abs();
        previous_length = s.iterate.length;
        converged = change <= tol;
        if !converged && report.solves as usize >= max_iter {
            return Err(Cause::NotConverged {
                iterations: report.solves as usize,
                change,
            });
        }
    }
}
