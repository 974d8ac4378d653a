//! The Chan–Vese force driving a region: two seeds in a bright disk grow, merge and stop on
//! its edge, with the means of the whole region taken by the force's own hook.

mod common;

use common::{chan_vese_maker, shifted};
use curveflow::{
    evolve, geometry, shapes, ChanVeseForce, ChanVeseParameters, EventKind, NoObserver,
    RegionStatistics, RegionStepper, RunOptions, Stepper, TopologyMode, TopologyOptions,
};

#[test]
fn two_seeds_in_a_disk_merge_and_stop_on_its_edge() {
    // 48 x 48 pixels, 1 within 12 pixels of (24, 24) (437 pixels), 0 elsewhere.
    let inside =
        |i: u32, j: u32| (f64::from(i) - 24.0).powi(2) + (f64::from(j) - 24.0).powi(2) < 144.0;
    let values: Vec<f64> = (0..48u32)
        .flat_map(|j| (0..48u32).map(move |i| f64::from(u8::from(inside(i, j)))))
        .collect();
    let pixels = values.iter().sum::<f64>();
    let force = ChanVeseForce::new(
        RegionStatistics::new(48, 48, values).unwrap(),
        ChanVeseParameters::new(1.0),
    )
    .unwrap();
    let seeds = [
        shifted(&shapes::circle(48, 3.0), 18.0, 24.0),
        shifted(&shapes::circle(48, 3.0), 30.0, 24.0),
    ];
    let make = chan_vese_maker(&force, 1.0);
    let mut region = RegionStepper::new(&seeds, make, TopologyOptions::new(TopologyMode::On), 1)
        .unwrap()
        .with_before_step(force.before_step());
    evolve(&mut region, &RunOptions::new(0.25, 40.0), &mut NoObserver).unwrap();
    let merges = region
        .events()
        .iter()
        .filter(|e| e.kind == EventKind::Merge)
        .count();
    assert_eq!(merges, 1, "{:?}", region.events());
    assert_eq!(region.curves().unwrap().len(), 1);
    // It stops near where the interpolant crosses the mean of the two means, 1/2: the disk's
    // outline, whose area is the pixel count to the outline's corners, less what the
    // curvature term (ε/r = 1/12 of the speed) pulls in (measured 433.9, 0.7 % below).
    let area = geometry::polygon_area(region.x(), region.y());
    assert!(
        (area - pixels).abs() < 0.01 * pixels,
        "{area} against {pixels}"
    );
    // The means the hook took before the last step are those of that whole region: inside
    // nearly all 1, outside nearly all 0 (measured 0.971 and 0.0089).
    let (c_in, c_out) = force.means().unwrap();
    let (inside, outside) =
        force
            .statistics()
            .means(region.x(), region.y(), std::iter::once(0..region.x().len()));
    assert!((c_in - inside).abs() < 0.01 && (c_out - outside).abs() < 0.01);
    assert!(c_in > 0.95 && c_out < 0.02, "{c_in} {c_out}");
}
