//! Discrete geometry of a closed polygon: the quantities every scheme and diagnostic is
//! built from. Index convention: segment `i` joins node `i - 1` to node `i` (cyclically),
//! so `h[i] = |r_i - r_{i-1}|` as in the papers.

use crate::numeric;
use std::f64::consts::{FRAC_PI_4, PI};

/// Writes the segment vectors `(dx[i], dy[i]) = r_i - r_{i-1}`, their lengths `h[i]` and
/// the reciprocals `inv_h[i] = 1/h[i]`, in one pass; returns whether every length is
/// positive and finite (NaN in the nodes makes it false too).
pub fn segments_and_reciprocals(x: &[f64], y: &[f64], [dx, dy, h, inv_h]: [&mut [f64]; 4]) -> bool {
    let n = x.len();
    let (x, y) = (&x[..n], &y[..n]);
    let (dx, dy, h, inv_h) = (&mut dx[..n], &mut dy[..n], &mut h[..n], &mut inv_h[..n]);
    let valid = |len: f64| len > 0.0 && len < f64::INFINITY;
    let (sx, sy) = (x[0] - x[n - 1], y[0] - y[n - 1]);
    (dx[0], dy[0], h[0]) = (sx, sy, (sx * sx + sy * sy).sqrt());
    inv_h[0] = 1.0 / h[0];
    let mut all_valid = valid(h[0]);
    // The same formulas as for segment 0, without the cyclic index, so that it vectorises.
    for i in 1..n {
        let (sx, sy) = (x[i] - x[i - 1], y[i] - y[i - 1]);
        (dx[i], dy[i], h[i]) = (sx, sy, (sx * sx + sy * sy).sqrt());
        inv_h[i] = 1.0 / h[i];
        all_valid &= valid(h[i]);
    }
    all_valid
}

/// Length of the polygon.
pub fn length(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len();
    let (x, y) = (&x[..n], &y[..n]);
    let close = ((x[0] - x[n - 1]).powi(2) + (y[0] - y[n - 1]).powi(2)).sqrt();
    close
        + numeric::sum(n - 1, |i| {
            ((x[i + 1] - x[i]).powi(2) + (y[i + 1] - y[i]).powi(2)).sqrt()
        })
}

/// Signed area of the polygon (4.8): positive for counter-clockwise nodes.
pub fn polygon_area(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len();
    let mut twice = 0.0;
    for i in 0..n {
        let j = (i + 1) % n;
        twice += x[i] * y[j] - x[j] * y[i];
    }
    0.5 * twice
}

/// `W[j][k] = ∫_{-2}^{2} (l_j l_k' - l_k l_j') ds` for the quartic Lagrange basis `l_j` on the
/// nodes -2..2, exact rationals; used by [`fourth_order_area`].
const QUARTIC_AREA_WEIGHTS: [[f64; 5]; 5] = [
    [
        0.0,
        1472.0 / 945.0,
        -268.0 / 315.0,
        128.0 / 315.0,
        -107.0 / 945.0,
    ],
    [
        -1472.0 / 945.0,
        0.0,
        704.0 / 315.0,
        -1024.0 / 945.0,
        128.0 / 315.0,
    ],
    [
        268.0 / 315.0,
        -704.0 / 315.0,
        0.0,
        704.0 / 315.0,
        -268.0 / 315.0,
    ],
    [
        -128.0 / 315.0,
        1024.0 / 945.0,
        -704.0 / 315.0,
        0.0,
        1472.0 / 945.0,
    ],
    [
        107.0 / 945.0,
        -128.0 / 315.0,
        268.0 / 315.0,
        -1472.0 / 945.0,
        0.0,
    ],
];

/// Area (4.7) by fourth-order Lagrange interpolation, as the paper reports it.
///
/// For each node the quartic through its four neighbours (parametrised by node index) is
/// integrated exactly over its whole span; every segment lies in four such windows, so the
/// sum is divided by four. This is the construction that reproduces Tables 4.2/4.4/4.6/4.7
/// (NOTES item 10); the polygon area (4.8) hides the fourth order of the higher-order scheme.
pub fn fourth_order_area(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len();
    let mut total = 0.0;
    for i in 0..n {
        let idx = |o: usize| (i + n + o - 2) % n;
        for (j, row) in QUARTIC_AREA_WEIGHTS.iter().enumerate() {
            let xj = x[idx(j)];
            let mut acc = 0.0;
            for (k, w) in row.iter().enumerate() {
                acc += w * y[idx(k)];
            }
            total += xj * acc;
        }
    }
    total / 8.0
}

/// Curvature (2.3) of every segment, `k[i] = angle(h_{i-1}, h_{i+1}) / (2 h_i)`: the turn
/// between the two neighbouring segments spread over the segment and its two half
/// neighbours, positive where a counter-clockwise curve turns left. Takes the output of
/// [`segments_and_reciprocals`].
pub fn segment_curvatures(dx: &[f64], dy: &[f64], h: &[f64], k: &mut [f64]) {
    segment_turning_angles(dx, dy, h, k);
    for (k, h) in k.iter_mut().zip(h) {
        *k /= 2.0 * h;
    }
}

/// The signed turn `angle(h_{i-1}, h_{i+1})` of (2.3) at every segment `i`.
///
/// The pass over all segments takes the cheaper angle of a smooth turn; the sharp turns
/// it leaves are redone one by one. (A second branch-free pass over all segments with
/// [`turning_angle`] instead, where many turns are sharp, measured slower: on SSE2 its
/// selects cost about as much as the rest.)
pub fn segment_turning_angles(dx: &[f64], dy: &[f64], h: &[f64], turn: &mut [f64]) {
    let n = dx.len();
    let (dx, dy, h, turn) = (&dx[..n], &dy[..n], &h[..n], &mut turn[..n]);
    let at = |prev: usize, next: usize| {
        smooth_turning_angle_or_nan(dx[prev], dy[prev], dx[next], dy[next], h[prev] * h[next])
    };
    turn[0] = at(n - 1, 1);
    turn[n - 1] = at(n - 2, 0);
    // The interior loop has no branch and no cyclic index, so that it vectorises.
    let mut sharp = turn[0].is_nan() | turn[n - 1].is_nan();
    for i in 1..n - 1 {
        let v = smooth_turning_angle_or_nan(
            dx[i - 1],
            dy[i - 1],
            dx[i + 1],
            dy[i + 1],
            h[i - 1] * h[i + 1],
        );
        turn[i] = v;
        sharp |= v.is_nan();
    }
    if sharp {
        for i in 0..n {
            if turn[i].is_nan() {
                let prev = if i == 0 { n - 1 } else { i - 1 };
                let next = if i + 1 == n { 0 } else { i + 1 };
                turn[i] = turning_angle(dx[prev], dy[prev], dx[next], dy[next], h[prev] * h[next]);
            }
        }
    }
}

/// `atan(√s)/√s` on `s ∈ [0, tan²(π/8)]`: a Chebyshev interpolant of degree 11 in `s`,
/// computed in 50-digit arithmetic and rounded; max relative error 1.6e-16 (the
/// `turning_angle_matches_atan2` test checks it against `atan2`).
const ATAN_OVER_T: [f64; 12] = [
    1.0,
    -0.3333333333333312,
    0.19999999999940893,
    -0.14285714279250245,
    0.11111110744919658,
    -0.09090896809064027,
    0.07692045330902225,
    -0.06662951813629191,
    0.05846878297330872,
    -0.05035102456601552,
    0.03796525745386593,
    -0.017805397205419446,
];

/// Signed angle from vector `a` to vector `b`, `atan2(a × b, a · b)`, given `|a||b|`.
///
/// This is the hot spot of every redistributed step: libm's `atan2` costs more than the
/// rest of an iteration. The unsigned angle between `a` and `±b` (whichever makes the
/// dot product non-negative) is `θ' = 2 atan(p/q) ∈ [0, π/2]` with `p = |a × b|` and
/// `q = |a||b| + |a · b|`, a half-angle formula without cancellation; above `tan(π/8)`
/// the reduction `atan(u) = π/4 + atan((u − 1)/(u + 1))` brings it to the polynomial's
/// range. The angle is `θ'` or `π − θ'`, with the sign of the cross product. The
/// reductions are selects on the operands of the one division, so there is no branch.
/// Antiparallel vectors give `±π` with the sign of the
/// cross product's zero, as `atan2` does; NaN in, NaN out.
#[inline(always)]
pub fn turning_angle(ax: f64, ay: f64, bx: f64, by: f64, norms: f64) -> f64 {
    let cross = ax * by - ay * bx;
    let dot = ax * bx + ay * by;
    let (p, q) = (cross.abs(), norms + dot.abs());
    let big = p > TAN_PI_8 * q;
    let (num, den) = if big { (p - q, p + q) } else { (p, q) };
    let v = num / den;
    let half = v * atan_over_t(v * v) + if big { FRAC_PI_4 } else { 0.0 };
    let angle = if dot < 0.0 {
        PI - 2.0 * half
    } else {
        2.0 * half
    };
    angle.copysign(cross)
}

/// [`turning_angle`] for the turns of a smooth curve, `|θ| ≤ π/4`, and NaN for the
/// others: there `2 atan t` with `t = tan(θ/2) = (a × b) / (|a||b| + a · b)` needs no
/// reduction, and on SSE2 the selects of the reductions cost as much as the rest.
#[inline(always)]
fn smooth_turning_angle_or_nan(ax: f64, ay: f64, bx: f64, by: f64, norms: f64) -> f64 {
    let cross = ax * by - ay * bx;
    let dot = ax * bx + ay * by;
    let t = cross / (norms + dot);
    let s = t * t;
    // `s <= bound` is false for NaN too (a 180° turn gives 0/0).
    if s <= TAN_PI_8 * TAN_PI_8 {
        2.0 * t * atan_over_t(s)
    } else {
        f64::NAN
    }
}

/// `tan(π/8) = √2 − 1`, where the reduction `π/4 + atan((u − 1)/(u + 1))` takes over.
const TAN_PI_8: f64 = 0.414_213_562_373_095_05;

/// `atan(√s)/√s` by [`ATAN_OVER_T`], in Estrin's form: the dependency chain is four
/// multiply-adds deep instead of eleven.
#[inline(always)]
fn atan_over_t(s: f64) -> f64 {
    let c = &ATAN_OVER_T;
    let s2 = s * s;
    let s4 = s2 * s2;
    let s8 = s4 * s4;
    let p01 = c[0] + c[1] * s;
    let p23 = c[2] + c[3] * s;
    let p45 = c[4] + c[5] * s;
    let p67 = c[6] + c[7] * s;
    let p89 = c[8] + c[9] * s;
    let p1011 = c[10] + c[11] * s;
    (p01 + p23 * s2) + (p45 + p67 * s2) * s4 + (p89 + p1011 * s2) * s8
}

/// Outer node normals of length about the dual-segment length,
/// `n_i = ((y_{i+1} - y_{i-1}) / 2, (x_{i-1} - x_{i+1}) / 2)` for counter-clockwise nodes
/// (NOTES item 1: the printed formula has the opposite sign and points inward).
pub fn node_normals(x: &[f64], y: &[f64], nx: &mut [f64], ny: &mut [f64]) {
    scaled_node_normals(x, y, 1.0, nx, ny);
}

/// `scale` times [`node_normals`], in one pass (a constant force times the normals is the
/// whole force term of (2.1)).
pub fn scaled_node_normals(x: &[f64], y: &[f64], scale: f64, nx: &mut [f64], ny: &mut [f64]) {
    let n = x.len();
    let s = 0.5 * scale;
    nx[0] = s * (y[1] - y[n - 1]);
    ny[0] = s * (x[n - 1] - x[1]);
    for i in 1..n - 1 {
        nx[i] = s * (y[i + 1] - y[i - 1]);
        ny[i] = s * (x[i - 1] - x[i + 1]);
    }
    nx[n - 1] = s * (y[0] - y[n - 2]);
    ny[n - 1] = s * (x[n - 2] - x[0]);
}

/// Ratio of the shortest to the longest segment: 1 for uniform spacing.
pub fn spacing_ratio(h: &[f64]) -> f64 {
    let (lo, hi) = numeric::min_max(h);
    lo / hi
}

/// Isoperimetric ratio `L² / (4π A)`: 1 for a circle, larger for every other simple curve.
pub fn isoperimetric_ratio(length: f64, area: f64) -> f64 {
    length * length / (4.0 * PI * area)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes;

    #[test]
    fn quartic_weights_are_antisymmetric_with_the_boundary_row_sums() {
        // Σ_k W_jk = −∫ l_j' = l_j(−2) − l_j(2): +1 for the first node, −1 for the last.
        for j in 0..5 {
            let row_sum: f64 = QUARTIC_AREA_WEIGHTS[j].iter().sum();
            let expected = f64::from(u8::from(j == 0)) - f64::from(u8::from(j == 4));
            assert!((row_sum - expected).abs() < 1e-14, "row {j}: {row_sum}");
            for k in 0..5 {
                assert_eq!(QUARTIC_AREA_WEIGHTS[j][k], -QUARTIC_AREA_WEIGHTS[k][j]);
            }
        }
    }

    #[test]
    fn fourth_order_area_of_regular_polygons_matches_notes_item_10() {
        // NOTES item 10: c_10 - 1 = 1.0687e-3, c_20 - 1 = 1.9377e-5 (ratio to the circle area).
        for (n, excess) in [(10, 1.0687e-3), (20, 1.9377e-5)] {
            let c = shapes::circle(n, 1.0);
            let ratio = fourth_order_area(c.x(), c.y()) / PI;
            assert!(
                ((ratio - 1.0) / excess - 1.0).abs() < 1e-3,
                "n = {n}: {ratio}"
            );
        }
    }

    #[test]
    fn fourth_order_area_converges_at_fourth_order_on_an_ellipse() {
        let err = |n| {
            let c = shapes::ellipse(n, 2.0, 1.0);
            (fourth_order_area(c.x(), c.y()) - 2.0 * PI).abs()
        };
        let order = (err(40) / err(80)).log2();
        assert!(order > 3.8, "order {order}");
    }

    #[test]
    fn curvature_of_a_counter_clockwise_circle_is_the_inverse_radius() {
        let c = shapes::circle(64, 2.0);
        let (mut dx, mut dy, mut h, mut inv_h, mut k) = (
            vec![0.0; 64],
            vec![0.0; 64],
            vec![0.0; 64],
            vec![0.0; 64],
            vec![0.0; 64],
        );
        assert!(segments_and_reciprocals(
            c.x(),
            c.y(),
            [&mut dx, &mut dy, &mut h, &mut inv_h]
        ));
        segment_curvatures(&dx, &dy, &h, &mut k);
        // The turn over two segments is 2φ and the segment is 2R sin(φ/2), φ = 2π/n.
        let phi = 2.0 * PI / 64.0;
        let exact = phi / (2.0 * 2.0 * (phi / 2.0).sin());
        assert!(k.iter().all(|&v| (v - exact).abs() < 1e-13));
        assert!((exact - 0.5).abs() < 1e-3);
    }

    #[test]
    fn turning_angle_matches_atan2() {
        let mut worst = 0.0_f64;
        for k in 1..20000 {
            let theta = -3.1 + 6.2 * k as f64 / 20000.0;
            let (la, lb) = (0.3, 1.7);
            let (ax, ay) = (la * 0.4_f64.cos(), la * 0.4_f64.sin());
            let (bx, by) = (lb * (0.4 + theta).cos(), lb * (0.4 + theta).sin());
            let exact = (ax * by - ay * bx).atan2(ax * bx + ay * by);
            let full = turning_angle(ax, ay, bx, by, la * lb);
            worst = worst.max((full - exact).abs() / exact.abs());
            let smooth = smooth_turning_angle_or_nan(ax, ay, bx, by, la * lb);
            assert_eq!(
                smooth.is_nan(),
                exact.abs() > PI / 4.0 + 1e-12,
                "θ = {exact}"
            );
            if !smooth.is_nan() {
                worst = worst.max((smooth - exact).abs() / exact.abs());
            }
        }
        assert!(worst < 1e-15, "worst relative error {worst:e}");
        // Antiparallel, with either sign of zero in the cross product, and NaN.
        for (ax, ay, bx, by) in [
            (1.0, 0.0, -2.0, 0.0),
            (1.0, -0.0, -2.0, 0.0),
            (0.0, 1.0, 0.0, -1.0),
        ] {
            let exact = f64::atan2(ax * by - ay * bx, ax * bx + ay * by);
            let norms = f64::hypot(ax, ay) * f64::hypot(bx, by);
            assert_eq!(turning_angle(ax, ay, bx, by, norms), exact);
        }
        assert!(turning_angle(f64::NAN, 0.0, 1.0, 0.0, 1.0).is_nan());
    }

    #[test]
    fn normals_point_outward_for_counter_clockwise_nodes() {
        let c = shapes::circle(16, 1.0);
        let (mut nx, mut ny) = (vec![0.0; 16], vec![0.0; 16]);
        node_normals(c.x(), c.y(), &mut nx, &mut ny);
        for i in 0..16 {
            assert!(nx[i] * c.x()[i] + ny[i] * c.y()[i] > 0.0);
        }
    }
}
