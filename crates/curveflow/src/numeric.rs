//! Reductions over a curve's nodes written for instruction-level parallelism.
//!
//! A plain `for` loop that accumulates into one `f64` waits for each addition to finish
//! before starting the next (about four cycles), and the compiler may not reorder
//! floating-point sums. With four independent partial sums, the additions overlap. The
//! results differ from the sequential ones only in rounding.

/// `Σ_i term(i)` for `i` in `0..n`, in four interleaved partial sums.
#[inline]
pub fn sum(n: usize, term: impl Fn(usize) -> f64) -> f64 {
    let mut lanes = [0.0; 4];
    let full = n - n % 4;
    for i in (0..full).step_by(4) {
        for (l, lane) in lanes.iter_mut().enumerate() {
            *lane += term(i + l);
        }
    }
    let tail: f64 = (full..n).map(term).sum();
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) + tail
}

/// Two sums `(Σ_i first(i), Σ_i second(i))` in one pass, four partial sums each.
#[inline]
pub fn sum2(n: usize, term: impl Fn(usize) -> (f64, f64)) -> (f64, f64) {
    let mut lanes = [[0.0; 2]; 4];
    let full = n - n % 4;
    for i in (0..full).step_by(4) {
        for (l, lane) in lanes.iter_mut().enumerate() {
            let (a, b) = term(i + l);
            lane[0] += a;
            lane[1] += b;
        }
    }
    let mut tail = [0.0; 2];
    for i in full..n {
        let (a, b) = term(i);
        tail[0] += a;
        tail[1] += b;
    }
    let total = |k: usize| (lanes[0][k] + lanes[1][k]) + (lanes[2][k] + lanes[3][k]) + tail[k];
    (total(0), total(1))
}

/// Replaces `v` by its inclusive prefix sums, `v[i] ← v[0] + … + v[i]`.
///
/// The slice is cut into four blocks whose running sums advance together, then each
/// block is shifted by the totals of the blocks before it.
pub fn prefix_sum(v: &mut [f64]) {
    let n = v.len();
    let m = n / 4;
    if m == 0 {
        for i in 1..n {
            v[i] += v[i - 1];
        }
        return;
    }
    let mut acc = [0.0; 4];
    for j in 0..m {
        for (b, a) in acc.iter_mut().enumerate() {
            *a += v[b * m + j];
            v[b * m + j] = *a;
        }
    }
    for i in 4 * m..n {
        acc[3] += v[i];
        v[i] = acc[3];
    }
    let mut offset = 0.0;
    for b in 1..4 {
        offset += acc[b - 1];
        let end = if b == 3 { n } else { (b + 1) * m };
        for x in &mut v[b * m..end] {
            *x += offset;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lane_sums_and_prefix_sums_match_the_sequential_ones() {
        for n in [0, 1, 3, 4, 5, 7, 8, 13, 100, 1001] {
            let v: Vec<f64> = (0..n).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
            let sequential: f64 = v.iter().sum();
            assert_eq!(sum(n, |i| v[i]), sequential, "n = {n}");
            assert_eq!(
                sum2(n, |i| (v[i], 2.0 * v[i])),
                (sequential, 2.0 * sequential)
            );
            let mut p = v.clone();
            prefix_sum(&mut p);
            let mut acc = 0.0;
            for i in 0..n {
                acc += v[i];
                assert_eq!(p[i], acc, "n = {n}, i = {i}");
            }
        }
    }
}
