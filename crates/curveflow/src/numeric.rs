//! Reductions over a curve's nodes written for instruction-level parallelism.
//!
//! A plain `for` loop that accumulates into one `f64` waits for each addition to finish
//! before starting the next (about four cycles), and the compiler may not reorder
//! floating-point sums. With four independent partial sums, the additions overlap. The
//! results differ from the sequential ones only in rounding.

/// `Σ_i term(i)` for `i` in `0..n`, in four interleaved partial sums ([`sums`] with one
/// sum). `term` may store what it computes on the way (it is called once per `i`, in
/// increasing order).
#[inline]
pub fn sum(n: usize, mut term: impl FnMut(usize) -> f64) -> f64 {
    let [total] = sums(n, |i| [term(i)]);
    total
}

/// `N` sums `[Σ_i term(i)[0], …]` in one pass, four partial sums each. `term` may store
/// what it computes on the way (it is called once per `i`, in increasing order).
#[inline]
pub fn sums<const N: usize>(n: usize, mut term: impl FnMut(usize) -> [f64; N]) -> [f64; N] {
    let mut lanes = [[0.0; N]; 4];
    let full = n - n % 4;
    for i in (0..full).step_by(4) {
        for (l, lane) in lanes.iter_mut().enumerate() {
            let t = term(i + l);
            for k in 0..N {
                lane[k] += t[k];
            }
        }
    }
    let mut tail = [0.0; N];
    for i in full..n {
        let t = term(i);
        for k in 0..N {
            tail[k] += t[k];
        }
    }
    std::array::from_fn(|k| (lanes[0][k] + lanes[1][k]) + (lanes[2][k] + lanes[3][k]) + tail[k])
}

/// `(min v, max v)` of a non-empty slice, in four lanes so that the loop vectorises; NaN
/// entries are ignored, as by `f64::min`.
pub fn min_max(v: &[f64]) -> (f64, f64) {
    let (mut lo, mut hi) = ([f64::INFINITY; 4], [f64::NEG_INFINITY; 4]);
    let mut blocks = v.chunks_exact(4);
    for block in &mut blocks {
        for l in 0..4 {
            lo[l] = lo[l].min(block[l]);
            hi[l] = hi[l].max(block[l]);
        }
    }
    for &x in blocks.remainder() {
        lo[0] = lo[0].min(x);
        hi[0] = hi[0].max(x);
    }
    (
        lo[0].min(lo[1]).min(lo[2].min(lo[3])),
        hi[0].max(hi[1]).max(hi[2].max(hi[3])),
    )
}

/// Elements per block of a running sum taken block by block with [`prefix_sum`]: 8 KiB,
/// so that its second pass reads the block from the first-level cache.
pub const PREFIX_BLOCK: usize = 1024;

/// Replaces `v` by its inclusive prefix sums continued from `carry`,
/// `v[i] ← carry + v[0] + … + v[i]`, and returns the last (`carry` for an empty slice):
/// the carry of the block that follows, for a long array taken [`PREFIX_BLOCK`] values
/// at a time.
///
/// The slice is cut into four parts whose running sums advance together (one chain of
/// dependent additions would take four times as long), then each part is shifted by the
/// totals of the parts before it.
pub fn prefix_sum(carry: f64, v: &mut [f64]) -> f64 {
    let n = v.len();
    let m = n / 4;
    if m == 0 {
        let mut acc = carry;
        for x in v.iter_mut() {
            acc += *x;
            *x = acc;
        }
        return acc;
    }
    let mut acc = [carry, 0.0, 0.0, 0.0];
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
    v[n - 1]
}

/// `eˣ` within 1 ulp of libm's (tested), branch-free, so that a loop calling it vectorises
/// (libm's `exp` is a call that keeps a loop scalar; in a surface-diffusion step
/// `r = exp η` was the largest cost outside the solves).
///
/// `x = k ln 2 + t` with `k` the nearest integer to `x / ln 2`, so `|t| ≤ ln 2 / 2`; `eᵗ`
/// is its Taylor polynomial of degree 13 (remainder below 4e-18 relative), and `2ᵏ` is
/// built from its exponent bits. The rounding and the bits of `k` come from the usual
/// addition of 1.5·2⁵², since baseline x86-64 has no vector rounding instruction. Results
/// that would be subnormal (`x < −708.39`) are 0, and `x > 709.43` gives ∞ (the true value
/// overflows from 709.78 on); NaN gives NaN.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    // 1.5·2⁵²; and ln 2 in two parts, the first with trailing zero bits so that k · LN2_HI
    // is exact.
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
    let shifted = x * std::f64::consts::LOG2_E + SHIFTER;
    let k = shifted - SHIFTER;
    let t = (x - k * LN2_HI) - k * LN2_LO;
    let mut p = 1.0 / 6_227_020_800.0; // 1/13!
    for j in (1..13).rev() {
        p = p * t + INVERSE_FACTORIALS[j];
    }
    let p = p * t + 1.0;
    // The low bits of `shifted` hold k in two's complement.
    let bits = shifted
        .to_bits()
        .wrapping_sub(SHIFTER.to_bits())
        .wrapping_add(1023)
        << 52;
    let y = p * f64::from_bits(bits);
    if x > 709.43 {
        f64::INFINITY
    } else if x < -708.39 {
        0.0
    } else if x.is_nan() {
        x
    } else {
        y
    }
}

/// `1/j!` for `j` in `0..13`.
const INVERSE_FACTORIALS: [f64; 13] = [
    1.0,
    1.0,
    1.0 / 2.0,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5_040.0,
    1.0 / 40_320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
    1.0 / 39_916_800.0,
    1.0 / 479_001_600.0,
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lane_sums_min_max_and_prefix_sums_match_the_sequential_ones() {
        for n in [0, 1, 3, 4, 5, 7, 8, 13, 100, 1001] {
            let v: Vec<f64> = (0..n).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
            let sequential: f64 = v.iter().sum();
            assert_eq!(sum(n, |i| v[i]), sequential, "n = {n}");
            assert_eq!(
                sums(n, |i| [v[i], 2.0 * v[i], -v[i]]),
                [sequential, 2.0 * sequential, -sequential]
            );
            if n > 0 {
                let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                assert_eq!(min_max(&v), (lo, hi), "n = {n}");
            }
            // Integers: every order of summation gives the same sums, exactly.
            let mut p = v.clone();
            assert_eq!(prefix_sum(0.0, &mut p), sequential);
            let mut acc = 0.0;
            for i in 0..n {
                acc += v[i];
                assert_eq!(p[i], acc, "n = {n}, i = {i}");
            }
            // In blocks, each continuing from the last.
            let mut q = v.clone();
            let mut carry = 5.0;
            for block in q.chunks_mut(3) {
                carry = prefix_sum(carry, block);
            }
            assert_eq!(carry, 5.0 + sequential);
            assert!(q.iter().zip(&p).all(|(q, p)| *q == 5.0 + p), "n = {n}");
        }
    }

    #[test]
    fn exp_is_within_one_ulp_of_libm_and_keeps_the_special_values() {
        let ulp = |v: f64| f64::from_bits(v.to_bits() + 1) - v;
        let mut x = -708.0;
        let mut worst = 0.0_f64;
        while x < 709.0 {
            for dx in [0.0, 1e-3, 0.346, 0.3466, 0.5] {
                let v = x + dx;
                let (ours, exact) = (exp(v), v.exp());
                worst = worst.max((ours - exact).abs() / ulp(exact));
            }
            x += 0.7310;
        }
        // And at pseudo-random points over the whole range (xorshift).
        let mut state: u64 = 12345;
        for _ in 0..200_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let v = (state >> 11) as f64 / (1u64 << 53) as f64 * 1417.0 - 708.0;
            worst = worst.max((exp(v) - v.exp()).abs() / ulp(v.exp()));
        }
        for v in [
            0.0, 1e-300, -1e-300, 1e-17, -1e-17, 1e-9, 0.5, -0.5, 1.0, 20.0, -20.0,
        ] {
            let (ours, exact) = (exp(v), v.exp());
            worst = worst.max((ours - exact).abs() / ulp(exact));
        }
        assert!(worst <= 1.0, "worst error {worst} ulp");
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(710.0), f64::INFINITY);
        assert_eq!(exp(f64::INFINITY), f64::INFINITY);
        assert_eq!(exp(-800.0), 0.0);
        assert_eq!(exp(f64::NEG_INFINITY), 0.0);
        assert!(exp(f64::NAN).is_nan());
    }
}
