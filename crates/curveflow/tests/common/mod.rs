//! What several test binaries build alike. Each binary uses part of it.
#![allow(dead_code)]

use curveflow::{
    ChanVeseForce, CurvatureFlow, CurvatureStepper, Curve, DrivingForce, HoleSide, Iteration,
    MakeStepper, Redistribution, Scheme, TangentialVelocity,
};

/// `c` moved by `(dx, dy)`.
pub fn shifted(c: &Curve, dx: f64, dy: f64) -> Curve {
    Curve::new(
        c.x().iter().map(|v| v + dx).collect(),
        c.y().iter().map(|v| v + dy).collect(),
    )
    .unwrap()
}

/// Semi-implicit steppers of `β = −εk + f` with the Chan–Vese force `force` (a clone per
/// curve, a hole's through [`HoleSide`]) and redistribution relaxed within a unit of time.
pub fn chan_vese_maker(force: &ChanVeseForce, eps: f64) -> MakeStepper<CurvatureStepper> {
    let shared = force.clone();
    Box::new(move |curve, hole| {
        let own: Box<dyn DrivingForce> = Box::new(shared.clone());
        let flow = CurvatureFlow {
            eps,
            force: if hole {
                Box::new(HoleSide::force(own))
            } else {
                own
            },
            term: Default::default(),
        };
        let alpha = TangentialVelocity::Redistribution(Redistribution::with_relaxation(1.0));
        CurvatureStepper::new(
            curve,
            flow,
            alpha,
            Scheme::SemiImplicit,
            Iteration::default(),
        )
    })
}
