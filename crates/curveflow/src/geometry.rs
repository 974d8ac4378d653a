//! Discrete geometry of a closed polygon: the quantities every scheme and diagnostic is
//! built from. Index convention: segment `i` joins node `i - 1` to node `i` (cyclically),
//! so `h[i] = |r_i - r_{i-1}|` as in the papers.
//!
//! The functions on a polygon take `x` and `y` of one length n, and outputs of that
//! length; they panic where `y` or an output is shorter. They are the kernels behind
//! [`Curve`], which guarantees n ≥ 4 and distinct consecutive nodes; on fewer nodes most
//! return values of no meaning rather than panic.
//!
//! [`Curve`]: crate::Curve

use crate::numeric;
use std::f64::consts::{FRAC_PI_4, PI};

/// The arrays [`segment_frame`] fills, each of the curve's length.
pub struct SegmentFrame<'a> {
    /// Segment lengths `h[i] = |r_i − r_{i−1}|`.
    pub h: &'a mut [f64],
    /// Their reciprocals.
    pub inv_h: &'a mut [f64],
    /// The signed turn `angle(h_{i−1}, h_{i+1})` of (2.3) at every segment `i`, weighed
    /// (see [`segment_frame`]); skipped when `None`.
    pub turn: Option<&'a mut [f64]>,
    /// The outer node normals of [`node_normal`]; skipped when `None`.
    pub normals: Option<[&'a mut [f64]; 2]>,
    /// Workspace for the segment vectors of one block.
    pub buffers: &'a mut SegmentBuffers,
}

/// The segment vectors and lengths of one block of [`segment_frame`], kept by the caller
/// so that a call neither allocates nor clears 6 KiB of stack.
#[derive(Debug, Clone)]
pub struct SegmentBuffers {
    x: Vec<f64>,
    y: Vec<f64>,
    len: Vec<f64>,
    /// Places of the sharp turns in the block.
    sharp: Vec<usize>,
    /// Whether the last call found so many sharp turns that [`turning_angle`] over every
    /// segment is cheaper than the smooth angle and redoing the sharp ones (the curves of
    /// successive calls are successive states of one run, so the last call predicts this
    /// one). Both ways are within 1e-15 relative of `atan2`, so this history changes the
    /// cost and nothing above round-off.
    full_range: bool,
}

impl SegmentBuffers {
    /// Buffers for one block and a segment either side.
    pub fn new() -> Self {
        let z = || vec![0.0; SEGMENT_BLOCK + 2];
        Self {
            x: z(),
            y: z(),
            len: z(),
            sharp: vec![0; SEGMENT_BLOCK],
            full_range: false,
        }
    }
}

impl Default for SegmentBuffers {
    fn default() -> Self {
        Self::new()
    }
}

/// Nodes per block of [`segment_frame`]: its [`SegmentBuffers`], 3 × 258 values, stay in L1.
const SEGMENT_BLOCK: usize = 256;

/// Above this share of sharp turns [`segment_frame`] takes [`turning_angle`] everywhere.
/// On SSE2 the full-range angle costs about 1.5 ns per segment more than the smooth one
/// and a sharp turn redone costs about 9 ns, so they break even near one turn in six.
const FULL_RANGE_SHARE: f64 = 1.0 / 6.0;

/// Everything the curvature–force discretisation takes from the nodes, in one pass over
/// them: segment lengths and reciprocals, the turns of (2.3), and the outer node normals
/// of [`node_normal`]. Each turn is written as `weigh(turn_i, 1/h_i)`,
/// so that a caller who needs a function of the turns (paper 1's `h_i k_i β_i` for α)
/// has it while the block is in the first-level cache, not in another pass over memory.
/// `weigh` must keep a NaN turn NaN (arithmetic does): the sharp turns the smooth angle
/// leaves are marked NaN and found among the weighed values.
/// Returns the length `Σ h_i` and the sum of the weighed turns, or `None` if a segment
/// length is zero, infinite or NaN (NaN in the nodes shows there too); `h` then says
/// which.
///
/// The nodes are taken a block at a time, and the segment vectors of a block, which the
/// turns need, live only in small buffers: written out and read back, they were a large
/// part of an iteration's memory traffic at large n. The turns are the cheaper angle of a
/// smooth turn, and the sharp turns it leaves are redone one by one with
/// [`turning_angle`]; on a coarse curve with many sharp turns (more than a sixth of them
/// in the last call with the same buffers), `turning_angle` is taken for every turn
/// instead.
///
/// # Panics
///
/// If `y` or an output array is shorter than `x`, or normals are asked for on fewer
/// than two nodes.
pub fn segment_frame(
    x: &[f64],
    y: &[f64],
    out: SegmentFrame<'_>,
    weigh: impl Fn(f64, f64) -> f64,
) -> Option<SegmentSums> {
    let n = x.len();
    let (x, y) = (&x[..n], &y[..n]);
    let SegmentFrame {
        h,
        inv_h,
        mut turn,
        mut normals,
        buffers,
    } = out;
    let (h, inv_h) = (&mut h[..n], &mut inv_h[..n]);
    let segment = |j: usize| {
        let p = if j == 0 { n - 1 } else { j - 1 };
        (x[j] - x[p], y[j] - y[p])
    };
    let normal = |prev: usize, next: usize| node_normal((x[prev], y[prev]), (x[next], y[next]));
    // Entry k holds segment start − 1 + k: the block's own segments and one either side.
    let (sx, sy, sh) = (
        &mut buffers.x[..SEGMENT_BLOCK + 2],
        &mut buffers.y[..SEGMENT_BLOCK + 2],
        &mut buffers.len[..SEGMENT_BLOCK + 2],
    );
    let (mut length, mut turns, mut valid, mut sharp_turns) = (0.0, 0.0, true, 0);
    let full_range = buffers.full_range;
    for start in (0..n).step_by(SEGMENT_BLOCK) {
        let end = (start + SEGMENT_BLOCK).min(n);
        let m = end - start;
        (sx[0], sy[0]) = segment(if start == 0 { n - 1 } else { start - 1 });
        (sx[m + 1], sy[m + 1]) = segment(if end == n { 0 } else { end });
        let first = if start == 0 {
            (sx[1], sy[1]) = segment(0);
            2
        } else {
            1
        };
        // The loops run over slices of equal lengths, with no cyclic index and no branch,
        // so that they vectorise without bounds checks.
        let own = first..m + 1;
        let nodes = start + first - 1..end;
        let (xa, xb) = (&x[nodes.start - 1..end - 1], &x[nodes.clone()]);
        let (ya, yb) = (&y[nodes.start - 1..end - 1], &y[nodes]);
        let (dx, dy, dh) = (&mut sx[own.clone()], &mut sy[own.clone()], &mut sh[own]);
        for k in 0..dx.len() {
            (dx[k], dy[k]) = (xb[k] - xa[k], yb[k] - ya[k]);
            dh[k] = (dx[k] * dx[k] + dy[k] * dy[k]).sqrt();
        }
        // The segments the loop did not take: one either side, and segment 0 in the first
        // block.
        for k in [0, first - 1, m + 1] {
            sh[k] = (sx[k] * sx[k] + sy[k] * sy[k]).sqrt();
        }
        let (h, inv_h, own_h) = (&mut h[start..end], &mut inv_h[start..end], &sh[1..m + 1]);
        for k in 0..m {
            h[k] = own_h[k];
            inv_h[k] = 1.0 / own_h[k];
            valid &= (own_h[k] > 0.0) & (own_h[k] < f64::INFINITY);
        }
        length += numeric::sum(m, |k| own_h[k]);
        let (sx, sy, sh) = (&sx[..m + 2], &sy[..m + 2], &sh[..m + 2]);
        if let Some(turn) = turn.as_deref_mut() {
            let turn = &mut turn[start..end];
            let (ax, ay, ah) = (&sx[..m], &sy[..m], &sh[..m]);
            let (mx, my) = (&sx[1..m + 1], &sy[1..m + 1]);
            let (bx, by, bh) = (&sx[2..], &sy[2..], &sh[2..]);
            let inv_h = &inv_h[..m];
            let mut sharp = false;
            if full_range {
                let mut half_turns = false;
                for k in 0..m {
                    let v = turning_angle(ax[k], ay[k], bx[k], by[k], ah[k] * bh[k]);
                    turn[k] = weigh(v, inv_h[k]);
                    sharp_turns += usize::from(v.abs() > FRAC_PI_4);
                    half_turns |= v.abs() >= HALF_TURN;
                }
                // Redone apart: in the loop above, the middle segment's loads and products
                // cost 28 % of an iteration at n = 100, where they are hardly ever needed.
                if half_turns {
                    for k in 0..m {
                        let (a, b) = ((ax[k], ay[k]), (bx[k], by[k]));
                        let v = turn_across(a, (mx[k], my[k]), b, ah[k] * bh[k]);
                        if v.abs() >= HALF_TURN {
                            turn[k] = weigh(v, inv_h[k]);
                        }
                    }
                }
            } else {
                // A sharp turn's NaN goes through the weight and marks it there.
                for k in 0..m {
                    let v = smooth_turning_angle_or_nan(ax[k], ay[k], bx[k], by[k], ah[k] * bh[k]);
                    turn[k] = weigh(v, inv_h[k]);
                    sharp |= v.is_nan();
                }
            }
            if sharp {
                // The sharp turns' places first, without a branch (on a coarse curve they
                // are too many and too irregular for the branch predictor), then each.
                let (sharp, mut count) = (&mut buffers.sharp[..m], 0);
                for k in 0..m {
                    sharp[count] = k;
                    count += usize::from(turn[k].is_nan());
                }
                for &k in &sharp[..count] {
                    let (a, b) = ((ax[k], ay[k]), (bx[k], by[k]));
                    let v = turn_across(a, (mx[k], my[k]), b, ah[k] * bh[k]);
                    turn[k] = weigh(v, inv_h[k]);
                }
                sharp_turns += count;
            }
            turns += numeric::sum(m, |k| turn[k]);
        }
        if let Some([nx, ny]) = normals.as_mut() {
            let interior = start.max(1)..end.min(n - 1);
            let len = interior.len();
            let (prev, next) = (interior.start - 1, interior.start + 1);
            let (xp, xn) = (&x[prev..prev + len], &x[next..next + len]);
            let (yp, yn) = (&y[prev..prev + len], &y[next..next + len]);
            let (nx, ny) = (&mut nx[interior.clone()], &mut ny[interior]);
            for k in 0..len {
                (nx[k], ny[k]) = node_normal((xp[k], yp[k]), (xn[k], yn[k]));
            }
        }
    }
    if let Some([nx, ny]) = normals {
        (nx[0], ny[0]) = normal(n - 1, 1);
        (nx[n - 1], ny[n - 1]) = normal(n - 2, 0);
    }
    if turn.is_some() {
        buffers.full_range = sharp_turns as f64 > FULL_RANGE_SHARE * n as f64;
    }
    valid.then_some(SegmentSums { length, turns })
}

/// The outer normal at a node from its neighbours `prev` and `next`,
/// `((y_{i+1} − y_{i−1}) / 2, (x_{i−1} − x_{i+1}) / 2)`, of length about the dual-segment
/// length for counter-clockwise nodes (NOTES item 1: the printed formula has the opposite
/// sign and points inward).
#[inline(always)]
pub fn node_normal(prev: (f64, f64), next: (f64, f64)) -> (f64, f64) {
    (0.5 * (next.1 - prev.1), 0.5 * (prev.0 - next.0))
}

/// What [`segment_frame`] adds up on its way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentSums {
    /// The length `Σ h_i`.
    pub length: f64,
    /// The sum of the weighed turns (0 when they were skipped).
    pub turns: f64,
}

/// Length of the polygon.
///
/// # Panics
///
/// If `x` is empty or `y` is shorter than `x`.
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
///
/// The products are taken of coordinates relative to node 0 (the sum is the same for any
/// origin), so round-off scales with the curve's own size, not with its distance from the
/// origin: raw coordinates at 1e8 gave a unit-size curve an area of 8 instead of 2.2.
///
/// # Panics
///
/// If `x` is empty or `y` is shorter than `x`.
pub fn polygon_area(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len();
    let (x, y) = (&x[..n], &y[..n]);
    let (x0, y0) = (x[0], y[0]);
    // Relative to node 0 the two segments at node 0, the closing one included, add exact
    // zeros, so the sum runs over the others without a cyclic index.
    let twice = numeric::sum(n.saturating_sub(2), |j| {
        let i = j + 1;
        (x[i] - x0) * (y[i + 1] - y0) - (x[i + 1] - x0) * (y[i] - y0)
    });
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
///
/// Summed over all windows, the weights `W[j][k]` only see the lag `d = k − j` between
/// the two nodes of a product, and `W` is antisymmetric, so the area is
/// `Σ_{d=1..4} c_d T_d / 8`, with `c_d` the sum of W's d-th diagonal (7168/945,
/// −2632/945, 768/945, −107/945) and `T_d = Σ_m (x_m y_{m+d} − x_{m+d} y_m)` the
/// shoelace sum of the chords that skip d − 1 nodes: eight products a node, where the
/// windows took fifty.
///
/// Like [`polygon_area`], it works in coordinates relative to node 0: each `T_d` is the
/// same for any origin.
///
/// # Panics
///
/// If `x` is empty or `y` is shorter than `x`.
pub fn fourth_order_area(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len();
    let (x, y) = (&x[..n], &y[..n]);
    let (x0, y0) = (x[0], y[0]);
    let chords = |m: usize, lag: [usize; 4]| {
        let (xm, ym) = (x[m] - x0, y[m] - y0);
        let mut total = 0.0;
        for (c, p) in LAG_WEIGHTS.iter().zip(lag) {
            total += c * (xm * (y[p] - y0) - (x[p] - x0) * ym);
        }
        total
    };
    // The last four nodes' chords wrap round; the others index plain slices.
    let inner = n.saturating_sub(4);
    let interior = numeric::sum(inner, |m| chords(m, [m + 1, m + 2, m + 3, m + 4]));
    let wrapped: f64 = (inner..n)
        .map(|m| chords(m, [1, 2, 3, 4].map(|d| (m + d) % n)))
        .sum();
    (interior + wrapped) / 8.0
}

/// `c_d = Σ_j W[j][j + d]` for d = 1..4: the weights of [`fourth_order_area`]'s lagged
/// shoelace sums, 7168/945, −2632/945, 768/945 and −107/945.
const LAG_WEIGHTS: [f64; 4] = {
    let mut c = [0.0; 4];
    let mut d = 1;
    while d <= 4 {
        let mut j = 0;
        while j + d <= 4 {
            c[d - 1] += QUARTIC_AREA_WEIGHTS[j][j + d];
            j += 1;
        }
        d += 1;
    }
    c
};

/// Segment lengths `h[i]` and the curvature (2.3) of every segment,
/// `k[i] = angle(h_{i-1}, h_{i+1}) / (2 h_i)`: the turn between the two neighbouring
/// segments spread over the segment and its two half neighbours, positive where a
/// counter-clockwise curve turns left. Returns false if a segment length is zero or not
/// finite. Allocates its scratch: it is for diagnostics, not for the time step.
///
/// # Panics
///
/// If `y`, `h` or `k` is shorter than `x`.
pub fn segment_curvatures(x: &[f64], y: &[f64], h: &mut [f64], k: &mut [f64]) -> bool {
    let n = x.len();
    let mut inv_h = vec![0.0; n];
    let frame = SegmentFrame {
        h,
        inv_h: &mut inv_h,
        turn: Some(&mut *k),
        normals: None,
        buffers: &mut SegmentBuffers::new(),
    };
    let valid = segment_frame(x, y, frame, |turn, _| turn).is_some();
    for (k, h) in k.iter_mut().zip(h.iter()) {
        *k /= 2.0 * h;
    }
    valid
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
/// Antiparallel vectors give `±π` with the sign of the cross product's zero, as `atan2`
/// does; NaN in, NaN out.
#[inline(always)]
pub fn turning_angle(ax: f64, ay: f64, bx: f64, by: f64, norms: f64) -> f64 {
    let cross = ax * by - ay * bx;
    let dot = ax * bx + ay * by;
    let (p, q) = (cross.abs(), norms + dot.abs());
    let big = p > TAN_PI_8 * q;
    // (p − q)/(p + q) or p/q, each select on one operand (an `and`, where selecting
    // whole pairs takes three instructions each on SSE2).
    let (num, den) = (p - if big { q } else { 0.0 }, q + if big { p } else { 0.0 });
    let v = num / den;
    let two_half = 2.0 * (v * atan_over_t(v * v) + if big { FRAC_PI_4 } else { 0.0 });
    // π − 2·half for vectors pointing apart, as π + (−2·half): a sign flip and an added
    // constant instead of a select. The angle is ≥ 0, so its sign is the cross product's.
    let apart = dot < 0.0;
    let flipped = f64::from_bits(two_half.to_bits() ^ (u64::from(apart) << 63));
    let angle = flipped + if apart { PI } else { 0.0 };
    f64::from_bits(angle.to_bits() | (cross.to_bits() & SIGN_BIT))
}

/// The sign bit of an `f64`.
const SIGN_BIT: u64 = 1 << 63;

/// Turns at least this close to ±π may be antiparallel to round-off, where [`turn_across`]
/// differs from [`turning_angle`]: its test, a cross product within 4ε of the norms, means
/// a turn within about 4ε of π.
const HALF_TURN: f64 = PI - 16.0 * f64::EPSILON;

/// The turn (2.3) from segment `a` to segment `b` across the segment `m` between them.
///
/// It is [`turning_angle`] from `a` to `b`, except where the two are antiparallel to
/// round-off: there the turn is ±π, and the cross product's round-off would pick the
/// sign (a square's four turns came out as −π, π, π, −π). The way the curve goes round
/// the middle segment decides it instead: near ±π both turns, `a` to `m` and `m` to `b`,
/// have the sign of the whole, so the sum of their cross products has it too.
#[inline(always)]
fn turn_across(a: (f64, f64), m: (f64, f64), b: (f64, f64), norms: f64) -> f64 {
    let angle = turning_angle(a.0, a.1, b.0, b.1, norms);
    let cross = a.0 * b.1 - a.1 * b.0;
    let round = (a.0 * m.1 - a.1 * m.0) + (m.0 * b.1 - m.1 * b.0);
    if cross.abs() <= 4.0 * f64::EPSILON * norms {
        angle.abs().copysign(round)
    } else {
        angle
    }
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

/// Rotation index: how many times the tangent turns round along the curve, the sum of
/// the turning angles over 2π (3 for the quatrefoil, 0 for a figure-eight, −1 for a
/// clockwise simple curve). Consecutive nodes must be distinct (as [`Curve`] ensures).
///
/// # Panics
///
/// If `y` is shorter than `x`.
///
/// [`Curve`]: crate::Curve
pub fn rotation_index(x: &[f64], y: &[f64]) -> i64 {
    let n = x.len();
    let segment = |i: usize| {
        let p = (i + n - 1) % n;
        let (dx, dy) = (x[i] - x[p], y[i] - y[p]);
        (dx, dy, dx.hypot(dy))
    };
    let turns = numeric::sum(n, |i| {
        let ((ax, ay, la), (bx, by, lb)) = (segment((i + n - 1) % n), segment(i));
        turning_angle(ax, ay, bx, by, la * lb)
    });
    (turns / (2.0 * PI)).round() as i64
}

/// The largest `|k|` over the nodes, `k_i` the turning angle at node `i` over its dual
/// length `(h_i + h_{i+1})/2`, and the shortest segment: the two numbers an adaptive run's
/// first step is sized from. Consecutive nodes must be distinct (as [`Curve`] ensures).
///
/// # Panics
///
/// If `y` is shorter than `x`.
///
/// [`Curve`]: crate::Curve
pub fn max_curvature_and_shortest_segment(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len();
    let segment = |i: usize| {
        let p = (i + n - 1) % n;
        let (dx, dy) = (x[i] - x[p], y[i] - y[p]);
        (dx, dy, dx.hypot(dy))
    };
    let (mut k_max, mut h_min) = (0.0_f64, f64::INFINITY);
    for i in 0..n {
        let ((ax, ay, la), (bx, by, lb)) = (segment(i), segment((i + 1) % n));
        let k = turning_angle(ax, ay, bx, by, la * lb).abs() / (0.5 * (la + lb));
        k_max = k_max.max(k);
        h_min = h_min.min(la);
    }
    (k_max, h_min)
}

/// How far the polygon `(x, y)` lies from the polygon `(cx, cy)` of as many nodes: the
/// largest distance of a node from the nearest of the four segments of the other polygon
/// around the node of the same index. It measures the shape, not the parametrisation:
/// two solutions whose nodes slid along the curve by different amounts (a tangential
/// velocity, or the structure-preserving scheme, which spaces its nodes evenly in its
/// first step whatever the step size) are as far apart as their curves. A node that slid
/// by more than two segments is measured to the nearest of the four, an overestimate.
/// A NaN anywhere gives NaN.
///
/// # Panics
///
/// If the four slices differ in length or have fewer than 4 nodes.
pub fn shape_distance(x: &[f64], y: &[f64], cx: &[f64], cy: &[f64]) -> f64 {
    let n = x.len();
    assert!(n >= 4 && y.len() == n && cx.len() == n && cy.len() == n);
    let mut largest = 0.0_f64;
    for i in 0..n {
        let mut nearest = f64::INFINITY;
        for k in [n - 2, n - 1, 0, 1] {
            let (a, b) = ((i + k) % n, (i + k + 1) % n);
            let (sx, sy) = (cx[b] - cx[a], cy[b] - cy[a]);
            let (px, py) = (x[i] - cx[a], y[i] - cy[a]);
            let along = ((px * sx + py * sy) / (sx * sx + sy * sy)).clamp(0.0, 1.0);
            let d = (px - along * sx).hypot(py - along * sy);
            // `min` and `max` would drop a NaN.
            if d < nearest || d.is_nan() {
                nearest = d;
            }
        }
        if nearest > largest || nearest.is_nan() {
            largest = nearest;
        }
    }
    largest
}

/// How much the segments of the polygon `(x, y)` differ from those of `(cx, cy)`, of as
/// many nodes, each against its own `limit`: the largest `|(r_i − r_{i−1}) − (c_i − c_{i−1})|
/// / limit_i` over the segments `i` (from node `i − 1` to node `i`, taken cyclically). The
/// difference of two segments is the difference of their end nodes' displacements, so a
/// displacement that is the same at both ends (the curve moved as a whole) does not count,
/// and one that differs by the segment's own length turns it round or shrinks it to
/// nothing. A NaN anywhere gives NaN.
///
/// # Panics
///
/// If the five slices differ in length or are empty.
pub fn largest_segment_change(x: &[f64], y: &[f64], cx: &[f64], cy: &[f64], limit: &[f64]) -> f64 {
    let n = x.len();
    assert!(n >= 1 && y.len() == n && cx.len() == n && cy.len() == n && limit.len() == n);
    let (mut px, mut py) = (x[n - 1] - cx[n - 1], y[n - 1] - cy[n - 1]);
    let mut largest = 0.0_f64;
    for i in 0..n {
        let (ex, ey) = (x[i] - cx[i], y[i] - cy[i]);
        let change = (ex - px).hypot(ey - py) / limit[i];
        // `max` would drop a NaN.
        if change > largest || change.is_nan() {
            largest = change;
        }
        (px, py) = (ex, ey);
    }
    largest
}

/// Ratio of the shortest to the longest segment: 1 for uniform spacing, NaN for no
/// segments.
pub fn spacing_ratio(h: &[f64]) -> f64 {
    let (lo, hi) = numeric::min_max(h);
    lo / hi
}

/// Whether a signed area is zero to round-off for a curve of this length, `|A| ≤ 1e-12 L²`:
/// a symmetric figure-eight's polygon area is a sum of terms of size L² that cancel.
pub fn area_vanishes(length: f64, area: f64) -> bool {
    area.abs() <= 1e-12 * length * length
}

/// Whether the nodes run counter-clockwise (positive signed area). A curve whose signed
/// area vanishes to round-off has no orientation and counts as counter-clockwise, so that
/// it is never reversed.
///
/// # Panics
///
/// If `x` is empty or `y` is shorter than `x`.
pub fn is_counter_clockwise(x: &[f64], y: &[f64]) -> bool {
    let (length, area) = (length(x, y), polygon_area(x, y));
    area > 0.0 || area_vanishes(length, area)
}

/// Isoperimetric ratio `L² / (4π A)` with the signed area: 1 for a circle, larger for every
/// other simple curve, the rotation index for a multiply covered circle. Infinite where the
/// area vanishes to round-off (a figure-eight), since the quotient would be round-off noise
/// of either sign there.
pub fn isoperimetric_ratio(length: f64, area: f64) -> f64 {
    if area_vanishes(length, area) {
        f64::INFINITY
    } else {
        length * length / (4.0 * PI * area)
    }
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
    fn the_lagged_shoelace_sums_are_the_windows_of_the_quartics() {
        // The definition: every node's window of five, integrated with the weights.
        let windows = |x: &[f64], y: &[f64]| {
            let n = x.len();
            let mut total = 0.0;
            for i in 0..n {
                let idx = |o: usize| (i + n + o - 2) % n;
                for (j, row) in QUARTIC_AREA_WEIGHTS.iter().enumerate() {
                    for (k, w) in row.iter().enumerate() {
                        total += w * x[idx(j)] * y[idx(k)];
                    }
                }
            }
            total / 8.0
        };
        let expected = [7168.0, -2632.0, 768.0, -107.0].map(|c| c / 945.0);
        for (c, e) in LAG_WEIGHTS.iter().zip(expected) {
            assert!((c - e).abs() < 1e-15, "{c} against {e}");
        }
        for n in [4, 5, 6, 7, 9, 64, 257] {
            let c = shapes::nonconvex(n);
            let (direct, lagged) = (windows(c.x(), c.y()), fourth_order_area(c.x(), c.y()));
            assert!(
                (direct - lagged).abs() < 1e-13,
                "n = {n}: {direct} against {lagged}"
            );
        }
    }

    #[test]
    fn areas_do_not_depend_on_where_the_curve_lies() {
        // At 1e8 the coordinates themselves are rounded to about 1.5e-8, so the areas of
        // this curve of size 3 can be right to a few times 1e-8 · L; raw products of
        // coordinates lose everything (the polygon area came out as 8 instead of 2.2).
        let c = shapes::nonconvex(400);
        let (x, y) = (c.x(), c.y());
        for offset in [1e4, 1e6, 1e8] {
            let sx: Vec<f64> = x.iter().map(|v| v + offset).collect();
            let sy: Vec<f64> = y.iter().map(|v| v - 0.3 * offset).collect();
            let bound = 64.0 * offset * f64::EPSILON * length(x, y);
            let polygon = (polygon_area(&sx, &sy) - polygon_area(x, y)).abs();
            let fourth = (fourth_order_area(&sx, &sy) - fourth_order_area(x, y)).abs();
            assert!(
                polygon <= bound,
                "offset {offset}: polygon area off by {polygon:e}"
            );
            assert!(
                fourth <= bound,
                "offset {offset}: fourth-order area off by {fourth:e}"
            );
        }
    }

    #[test]
    fn the_half_turns_of_a_square_all_turn_left() {
        // A segment's neighbours on a square are antiparallel: the turn is π, and its sign
        // must not come from round-off, at any rotation (the signs used to be −π, π, π, −π).
        for rotation in [0.0, 0.3, 1.0, PI / 4.0, 2.0] {
            let (c, s) = (f64::cos(rotation), f64::sin(rotation));
            let corners = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
            let x: Vec<f64> = corners.iter().map(|(u, v)| c * u - s * v).collect();
            let y: Vec<f64> = corners.iter().map(|(u, v)| s * u + c * v).collect();
            let (mut h, mut k) = (vec![0.0; 4], vec![0.0; 4]);
            assert!(segment_curvatures(&x, &y, &mut h, &mut k));
            for &ki in &k {
                assert!((ki - PI / 2.0).abs() < 1e-12, "rotation {rotation}: {ki}");
            }
            // The same through the full-range path, which a second call with the same
            // buffers takes on a curve of sharp turns.
            let mut buffers = SegmentBuffers::new();
            for call in 0..2 {
                let (mut h, mut inv_h, mut turn) = (vec![0.0; 4], vec![0.0; 4], vec![0.0; 4]);
                let frame = SegmentFrame {
                    h: &mut h,
                    inv_h: &mut inv_h,
                    turn: Some(&mut turn),
                    normals: None,
                    buffers: &mut buffers,
                };
                assert!(segment_frame(&x, &y, frame, |v, _| v).is_some());
                assert!(turn.iter().all(|&v| v == PI), "call {call}: {turn:?}");
            }
            assert!(buffers.full_range);
            // Clockwise, every turn is a right turn.
            let (xr, yr): (Vec<f64>, Vec<f64>) = (
                x.iter().rev().copied().collect(),
                y.iter().rev().copied().collect(),
            );
            assert!(segment_curvatures(&xr, &yr, &mut h, &mut k));
            assert!(k.iter().all(|&ki| (ki + PI / 2.0).abs() < 1e-12), "{k:?}");
        }
    }

    #[test]
    fn curvature_of_a_counter_clockwise_circle_is_the_inverse_radius() {
        let c = shapes::circle(64, 2.0);
        let (mut h, mut k) = (vec![0.0; 64], vec![0.0; 64]);
        assert!(segment_curvatures(c.x(), c.y(), &mut h, &mut k));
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

    /// [`segment_frame`] into fresh arrays, the turns unweighed: the length, then h, 1/h,
    /// turns, nx, ny.
    fn frame_of(x: &[f64], y: &[f64]) -> (Option<f64>, [Vec<f64>; 5]) {
        let (sums, out) = frame_with(x, y, &mut SegmentBuffers::new(), |turn, _| turn);
        (sums.map(|s| s.length), out)
    }

    /// [`frame_of`] with the caller's buffers, which remember the last call, and a weight.
    fn frame_with(
        x: &[f64],
        y: &[f64],
        buffers: &mut SegmentBuffers,
        weigh: impl Fn(f64, f64) -> f64,
    ) -> (Option<SegmentSums>, [Vec<f64>; 5]) {
        let z = || vec![0.0; x.len()];
        let mut out = [z(), z(), z(), z(), z()];
        let [h, inv_h, turn, nx, ny] = &mut out;
        let frame = SegmentFrame {
            h,
            inv_h,
            turn: Some(turn),
            normals: Some([nx, ny]),
            buffers,
        };
        (segment_frame(x, y, frame, weigh), out)
    }

    #[test]
    fn normals_point_outward_for_counter_clockwise_nodes() {
        let c = shapes::circle(16, 1.0);
        let (length, [h, inv_h, _, nx, ny]) = frame_of(c.x(), c.y());
        assert!((length.unwrap() - super::length(c.x(), c.y())).abs() < 1e-15);
        // A normal is half as long as the chord r_{i+1} − r_{i−1}.
        let chord = (2.0 * PI / 16.0).sin();
        for i in 0..16 {
            let (x, y) = (c.x()[i], c.y()[i]);
            assert!((nx[i] - chord * x).abs() < 1e-15 && (ny[i] - chord * y).abs() < 1e-15);
            assert!((h[i] * inv_h[i] - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn segment_frame_matches_its_definitions_across_blocks_and_sharp_turns() {
        // The smallest curve, a last block of one node, and several blocks with a node
        // pushed out every `period` nodes, and one at a block boundary: each push makes
        // up to four sharp turns around it: a share below FULL_RANGE_SHARE for period 30,
        // above it for period 3.
        let mut paths = [false; 2];
        for n in [4, 5, SEGMENT_BLOCK + 1, 2 * SEGMENT_BLOCK + 37] {
            for period in [30, 3] {
                paths[usize::from(check_segment_frame(n, period))] = true;
            }
        }
        assert_eq!(
            paths, [true; 2],
            "both ways of taking the turns were checked"
        );
    }

    /// Checks two calls with the same buffers: the second takes the full-range angle
    /// everywhere if the first found more than [`FULL_RANGE_SHARE`] of the turns sharp;
    /// returns whether it did.
    fn check_segment_frame(n: usize, period: usize) -> bool {
        let (mut x, mut y) = (vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            let t = 2.0 * PI * i as f64 / n as f64;
            let wobble = if i % period == 0 || i == SEGMENT_BLOCK {
                0.3
            } else {
                0.0
            };
            (x[i], y[i]) = ((1.0 + wobble) * t.cos(), (1.0 + wobble) * t.sin());
        }
        // Weighed turns: the turn over the segment length.
        let weigh = |turn: f64, inv_h: f64| turn * inv_h;
        let mut buffers = SegmentBuffers::new();
        frame_with(&x, &y, &mut buffers, weigh);
        let full_range = buffers.full_range;
        let (sums, [h, inv_h, turn, nx, ny]) = frame_with(&x, &y, &mut buffers, weigh);
        assert_eq!(buffers.full_range, full_range, "the share did not change");
        let seg = |j: usize| {
            let p = (j + n - 1) % n;
            (x[j] - x[p], y[j] - y[p])
        };
        let mut sharp = 0;
        for i in 0..n {
            let (dx, dy) = seg(i);
            assert_eq!(h[i], (dx * dx + dy * dy).sqrt(), "h at {i}");
            assert_eq!(inv_h[i], 1.0 / h[i]);
            let ((ax, ay), (bx, by)) = (seg((i + n - 1) % n), seg((i + 1) % n));
            let exact = (ax * by - ay * bx).atan2(ax * bx + ay * by);
            // 1e-15 from the angle, half an ulp more from the weight.
            let weighed = exact * inv_h[i];
            assert!(
                (turn[i] - weighed).abs() <= 1.2e-15 * weighed.abs().max(1e-300),
                "turn at {i}"
            );
            sharp += usize::from(exact.abs() > PI / 4.0);
            let (prev, next) = ((i + n - 1) % n, (i + 1) % n);
            assert_eq!(nx[i], 0.5 * (y[next] - y[prev]));
            assert_eq!(ny[i], 0.5 * (x[prev] - x[next]));
        }
        assert!(sharp > n / 20, "{sharp} sharp turns");
        let share = sharp as f64 / n as f64;
        assert_eq!(full_range, share > FULL_RANGE_SHARE, "share {share}");
        let sums = sums.unwrap();
        assert!((sums.length - h.iter().sum::<f64>()).abs() < 1e-13 * sums.length);
        let (total, size) = (
            turn.iter().sum::<f64>(),
            turn.iter().map(|t| t.abs()).sum::<f64>(),
        );
        assert!((sums.turns - total).abs() < 1e-13 * size);
        // A repeated node is reported, and so is NaN.
        (x[n - 1], y[n - 1]) = (x[n - 2], y[n - 2]);
        let (length, [h, ..]) = frame_of(&x, &y);
        assert_eq!((length, h[n - 1]), (None, 0.0));
        x[n - 1] = f64::NAN;
        assert_eq!(frame_of(&x, &y).0, None);
        full_range
    }

    #[test]
    fn isoperimetric_ratio_of_regular_polygons_multiple_circles_and_a_figure_eight() {
        // A regular n-gon: L = 2n sin(π/n), A = (n/2) sin(2π/n), so L²/(4πA) = n tan(π/n)/π.
        for n in [4, 16, 256] {
            let c = shapes::circle(n, 3.0);
            let ratio = isoperimetric_ratio(length(c.x(), c.y()), polygon_area(c.x(), c.y()));
            let exact = n as f64 * (PI / n as f64).tan() / PI;
            assert!(
                (ratio - exact).abs() < 1e-13 * exact,
                "n = {n}: {ratio} vs {exact}"
            );
        }
        // The same circle traversed three times: L = 3L₁, A = 3A₁, so the ratio triples.
        let once = shapes::circle(64, 1.0);
        let x: Vec<f64> = once.x().repeat(3);
        let y: Vec<f64> = once.y().repeat(3);
        let single =
            isoperimetric_ratio(length(once.x(), once.y()), polygon_area(once.x(), once.y()));
        let triple = isoperimetric_ratio(length(&x, &y), polygon_area(&x, &y));
        assert!((triple - 3.0 * single).abs() < 1e-12);
        // A symmetric figure-eight: its area cancels to round-off, of either sign.
        let eight = shapes::figure_eight(101, 1.0);
        let (l, a) = (
            length(eight.x(), eight.y()),
            polygon_area(eight.x(), eight.y()),
        );
        assert!(area_vanishes(l, a), "{a}");
        assert_eq!(isoperimetric_ratio(l, a), f64::INFINITY);
        assert!(is_counter_clockwise(eight.x(), eight.y()));
        let reversed = eight.reversed();
        assert!(is_counter_clockwise(reversed.x(), reversed.y()));
        let cw = once.reversed();
        assert!(!is_counter_clockwise(cw.x(), cw.y()));
    }

    #[test]
    fn a_segment_change_counts_what_neighbours_do_not_share() {
        // The unit square; its copy moved as a whole by 10 changes no segment.
        let (x, y) = ([0.0, 1.0, 1.0, 0.0], [0.0, 0.0, 1.0, 1.0]);
        let limit = [0.5; 4];
        let moved = |dx: f64| x.map(|v| v + dx);
        assert_eq!(
            largest_segment_change(&moved(10.0), &y, &x, &y, &limit),
            0.0
        );
        // Node 2 moved by 0.25 changes segments 2 and 3 by 0.25: half their limit.
        let mut bent = x;
        bent[2] += 0.25;
        let change = largest_segment_change(&bent, &y, &x, &y, &limit);
        assert!((change - 0.5).abs() < 1e-15, "{change}");
        // Segment 0 (from node 3 to node 0) wraps round.
        let mut first = x;
        first[0] -= 1.0;
        assert_eq!(largest_segment_change(&first, &y, &x, &y, &limit), 2.0);
        let mut nan = x;
        nan[1] = f64::NAN;
        assert!(largest_segment_change(&nan, &y, &x, &y, &limit).is_nan());
    }
}
