//! The papers' test curves, shared by tests, benchmarks, examples and the Python API.
//!
//! Node `j` (0-based) sits at parameter `z = 2πj/n`; the papers number nodes `1..n` with
//! node `n` equal to node `0`, so the sets coincide and node 0 is the papers' node `n`,
//! where the tangential velocity is pinned to zero.
//!
//! The shape functions panic where [`by_name`] would return an error, with one
//! difference: their size parameters are checked only by what [`Curve::new`] rejects (a
//! zero or non-finite size, coordinates beyond ±1e150, nodes closer than 1e-150). So a
//! negative radius or half-axis is accepted (one negative half-axis of [`ellipse`]
//! reverses the orientation), where `by_name` rejects every size that is not positive.

use std::f64::consts::PI;

use crate::curve::Curve;

fn try_sample(n: usize, point: impl Fn(f64) -> (f64, f64)) -> crate::Result<Curve> {
    Curve::check_size(n)?;
    let (x, y) = (0..n)
        .map(|j| point(2.0 * PI * j as f64 / n as f64))
        .unzip();
    Curve::new(x, y)
}

/// [`try_sample`] for the shape functions, which panic on its errors.
fn sample(n: usize, point: impl Fn(f64) -> (f64, f64)) -> Curve {
    try_sample(n, point).expect("a built-in shape of at least 4 nodes and a moderate size")
}

fn circle_at(radius: f64) -> impl Fn(f64) -> (f64, f64) {
    move |z| (radius * z.cos(), radius * z.sin())
}

/// Uniformly discretised circle (4.1) of the given radius.
///
/// # Panics
///
/// For n < 4, n > [`Curve::MAX_NODES`], or sizes that put the curve outside what
/// [`Curve::new`] accepts (see the module notes).
pub fn circle(n: usize, radius: f64) -> Curve {
    sample(n, circle_at(radius))
}

/// Circle with nodes at angles `z + amplitude · sin 2z` (4.2). The paper prints 0.125; its
/// radius, angle and coordinate tables use 0.2 (NOTES item 9).
///
/// # Panics
///
/// For n < 4, n > [`Curve::MAX_NODES`], sizes that put the curve outside what
/// [`Curve::new`] accepts (see the module notes), or `|amplitude| ≥ 1/2`, where the node
/// angles stop increasing and the polygon folds back on itself.
pub fn nonuniform_circle(n: usize, radius: f64, amplitude: f64) -> Curve {
    assert!(
        amplitude.abs() < AMPLITUDE_BOUND,
        "the amplitude must lie in (-0.5, 0.5), got {amplitude}"
    );
    sample(n, nonuniform_circle_at(radius, amplitude))
}

/// The nonuniform circle's node angles `φ = z + a sin 2z` increase with z only while
/// `|a|` stays below this (`φ' = 1 + 2a cos 2z`); past it the polygon folds back on itself.
const AMPLITUDE_BOUND: f64 = 0.5;

fn nonuniform_circle_at(radius: f64, amplitude: f64) -> impl Fn(f64) -> (f64, f64) {
    move |z| {
        let phi = z + amplitude * (2.0 * z).sin();
        (radius * phi.cos(), radius * phi.sin())
    }
}

/// Ellipse `(a cos z, b sin z)` (4.14).
///
/// # Panics
///
/// For n < 4, n > [`Curve::MAX_NODES`], or sizes that put the curve outside what
/// [`Curve::new`] accepts (see the module notes).
pub fn ellipse(n: usize, a: f64, b: f64) -> Curve {
    sample(n, ellipse_at(a, b))
}

fn ellipse_at(a: f64, b: f64) -> impl Fn(f64) -> (f64, f64) {
    move |z| (a * z.cos(), b * z.sin())
}

/// The nonconvex curve (4.15) of Balažovjech & Mikula:
/// `x = cos z, y = 0.5 sin z + sin x + sin z (0.2 + sin z sin² 3z)`.
///
/// # Panics
///
/// For n < 4 or n > [`Curve::MAX_NODES`].
pub fn nonconvex(n: usize) -> Curve {
    sample(n, nonconvex_at)
}

fn nonconvex_at(z: f64) -> (f64, f64) {
    let x = z.cos();
    let s3 = (3.0 * z).sin();
    (
        x,
        0.5 * z.sin() + x.sin() + z.sin() * (0.2 + z.sin() * s3 * s3),
    )
}

/// A built-in shape as the Python API and run files name it.
#[derive(Debug, Clone, Copy)]
pub struct ShapeSpec {
    /// Name.
    pub name: &'static str,
    /// Parameters with their defaults, in call order.
    pub params: &'static [(&'static str, f64)],
    /// One line on what it is and where it comes from.
    pub about: &'static str,
}

/// Every built-in shape; [`by_name`] builds them.
pub const CATALOG: &[ShapeSpec] = &[
    ShapeSpec {
        name: "circle",
        params: &[("radius", 1.0)],
        about: "uniformly discretised circle, Balažovjech & Mikula (4.1)",
    },
    ShapeSpec {
        name: "nonuniform_circle",
        params: &[("radius", 1.0), ("amplitude", 0.125)],
        about: "circle with nodes at z + amplitude·sin 2z, Balažovjech & Mikula (4.2)",
    },
    ShapeSpec {
        name: "ellipse",
        params: &[("a", 2.0), ("b", 1.0)],
        about: "ellipse (a cos z, b sin z), Balažovjech & Mikula (4.14)",
    },
    ShapeSpec {
        name: "nonconvex",
        params: &[],
        about: "the nonconvex curve of Balažovjech & Mikula (4.15)",
    },
    ShapeSpec {
        name: "quatrefoil",
        params: &[],
        about: "quatrefoil (e^{3iz} + e^{-iz})/2, rotation index 3, Mikula & Ševčovič Fig. 5.3",
    },
    ShapeSpec {
        name: "figure_eight",
        params: &[("scale", 1.35)],
        about: "Lissajous figure-eight scale·(cos z, sin 2z), Mikula & Ševčovič Fig. 5.4",
    },
];

/// Builds a shape of the [`CATALOG`]; `params` fills the parameters in order, defaults
/// complete the rest.
pub fn by_name(name: &str, n: usize, params: &[f64]) -> crate::Result<Curve> {
    let spec = CATALOG.iter().find(|s| s.name == name).ok_or_else(|| {
        let names: Vec<_> = CATALOG.iter().map(|s| s.name).collect();
        crate::Error::Unsupported(format!(
            "unknown shape \"{name}\": choose one of {}",
            names.join(", ")
        ))
    })?;
    if params.len() > spec.params.len() {
        return Err(crate::Error::Unsupported(format!(
            "shape \"{name}\" takes {} parameters, got {}",
            spec.params.len(),
            params.len()
        )));
    }
    if n < Curve::MIN_NODES {
        return Err(crate::Error::TooFewNodes {
            n,
            min: Curve::MIN_NODES,
        });
    }
    let p = |i: usize| params.get(i).copied().unwrap_or(spec.params[i].1);
    for (i, (pname, _)) in spec.params.iter().enumerate() {
        // Sizes must be positive: a zero radius or half-axis would put all nodes on a point
        // or a segment. The angle amplitude of the nonuniform circle may take either sign,
        // within [`AMPLITUDE_BOUND`].
        let size = *pname != "amplitude";
        let allowed = if size {
            p(i).is_finite() && p(i) > 0.0
        } else {
            p(i).abs() < AMPLITUDE_BOUND
        };
        if !allowed {
            return Err(crate::Error::InvalidParameter {
                name: pname,
                value: p(i),
                allowed: if size {
                    "shape sizes must be finite and > 0"
                } else {
                    "the amplitude must lie in (-0.5, 0.5), where the node angles z + amplitude·sin 2z increase"
                },
            });
        }
    }
    match name {
        "circle" => try_sample(n, circle_at(p(0))),
        "nonuniform_circle" => try_sample(n, nonuniform_circle_at(p(0), p(1))),
        "ellipse" => try_sample(n, ellipse_at(p(0), p(1))),
        "quatrefoil" => try_sample(n, quatrefoil_at),
        "figure_eight" => try_sample(n, figure_eight_at(p(0))),
        _ => try_sample(n, nonconvex_at),
    }
}

/// The quatrefoil of Mikula & Ševčovič's Figure 5.3, `x + iy = (e^{3iz} + e^{−iz}) / 2`:
/// the four-leaf rose `ρ = cos 2φ` traced with signed radius (NOTES item 11). Its tangent
/// turns three times (rotation index 3), so surface diffusion takes it to a circle
/// covered three times. All four leaves meet at the origin (a node lands there when 8
/// divides n), but consecutive nodes never coincide.
///
/// # Panics
///
/// For n < 4 or n > [`Curve::MAX_NODES`].
pub fn quatrefoil(n: usize) -> Curve {
    sample(n, quatrefoil_at)
}

fn quatrefoil_at(z: f64) -> (f64, f64) {
    (
        0.5 * ((3.0 * z).cos() + z.cos()),
        0.5 * ((3.0 * z).sin() - z.sin()),
    )
}

/// The Lissajous figure-eight of Mikula & Ševčovič's Figure 5.4, `scale · (cos z, sin 2z)`:
/// rotation index 0 and zero signed area (exactly, up to round-off, for even n), so
/// surface diffusion shrinks it to a point; with `scale = 1.35` that happens near
/// t ≈ 0.70, matching the paper's time axis (NOTES item 11).
///
/// # Panics
///
/// For n < 4, n > [`Curve::MAX_NODES`], or sizes that put the curve outside what
/// [`Curve::new`] accepts (see the module notes).
pub fn figure_eight(n: usize, scale: f64) -> Curve {
    sample(n, figure_eight_at(scale))
}

fn figure_eight_at(scale: f64) -> impl Fn(f64) -> (f64, f64) {
    move |z| (scale * z.cos(), scale * (2.0 * z).sin())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::polygon_area;

    #[test]
    fn shape_sizes_must_be_positive() {
        for (name, params) in [
            ("circle", vec![0.0]),
            ("ellipse", vec![2.0, -1.0]),
            ("figure_eight", vec![0.0]),
        ] {
            assert!(
                matches!(
                    by_name(name, 16, &params),
                    Err(crate::Error::InvalidParameter { .. })
                ),
                "{name}"
            );
        }
        assert!(by_name("nonuniform_circle", 16, &[1.0, -0.2]).is_ok());
    }

    #[test]
    fn the_nonuniform_circle_refuses_amplitudes_that_fold_it() {
        // φ' = 1 + 2a cos 2z vanishes somewhere once |a| ≥ 1/2: at a = 0.6 the nodes run
        // back and forth (at 64 nodes the polygon is 5 % longer than the circle).
        for a in [0.5, -0.5, 0.6, 2.0, f64::NAN, f64::INFINITY] {
            assert!(
                matches!(
                    by_name("nonuniform_circle", 64, &[1.0, a]),
                    Err(crate::Error::InvalidParameter {
                        name: "amplitude",
                        ..
                    })
                ),
                "{a}"
            );
        }
        let c = by_name("nonuniform_circle", 64, &[1.0, 0.49]).unwrap();
        let length = crate::geometry::length(c.x(), c.y());
        assert!((length - 2.0 * PI).abs() < 0.05, "{length}");
    }

    #[test]
    fn sizes_out_of_range_are_errors_before_anything_is_allocated() {
        // 10¹² nodes would need 16 TB; the check comes first, so this returns at once.
        assert!(matches!(
            by_name("circle", 1_000_000_000_000, &[]),
            Err(crate::Error::TooManyNodes {
                max: Curve::MAX_NODES,
                ..
            })
        ));
        assert!(matches!(
            by_name("circle", 8, &[1e200]),
            Err(crate::Error::CoordinateTooLarge { node: 0, .. })
        ));
        assert!(matches!(
            by_name("ellipse", 8, &[1e-300, 1e-300]),
            Err(crate::Error::NodesTooClose {
                node: 0,
                next: 1,
                ..
            })
        ));
    }

    #[test]
    fn every_shape_is_counter_clockwise() {
        for c in [
            circle(50, 1.0),
            nonuniform_circle(50, 1.0, 0.2),
            ellipse(50, 2.0, 1.0),
            nonconvex(50),
        ] {
            assert!(polygon_area(c.x(), c.y()) > 0.0);
        }
    }

    #[test]
    fn nonconvex_area_is_close_to_0_7_pi() {
        // Table 4.14's run starts from area 0.7π (the y-perturbation integrates to zero).
        let c = nonconvex(3200);
        assert!((polygon_area(c.x(), c.y()) - 0.7 * PI).abs() < 1e-5);
    }
}
