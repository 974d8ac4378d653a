//! Cyclic tridiagonal systems: Sherman–Morrison reduction to a tridiagonal system, solved
//! by a twisted (two-sided) elimination that reads its rows a block at a time.

use std::ops::Range;

use super::{SingularPivot, BLOCK_ROWS};
use crate::error::Result;
use crate::workspace;

/// The diagonals of a cyclic tridiagonal matrix, or of a block of its rows: row `i` is
/// `lower[i] u[i−1] + diag[i] u[i] + upper[i] u[i+1]`, indices mod n.
#[derive(Debug, Clone, Copy)]
pub struct Tridiagonal<'a> {
    /// Coefficients of `u[i−1]`.
    pub lower: &'a [f64],
    /// Diagonal.
    pub diag: &'a [f64],
    /// Coefficients of `u[i+1]`.
    pub upper: &'a [f64],
}

/// Where [`CyclicTridiagonal::solve2`] gets the rows of its matrix and right-hand sides.
///
/// Stored [`Tridiagonal`] diagonals are one source, with the right-hand sides already in
/// place. A scheme can be another and assemble each block of rows when the elimination
/// reaches it, so that neither the matrix nor the right-hand sides go through memory (the
/// curvature–force schemes do this).
pub trait TridiagonalRows {
    /// Order of the matrix.
    fn order(&self) -> usize;

    /// Rows `top` and rows `bottom` as diagonals holding row `i` at index
    /// `i − range.start`, with their right-hand sides written into `u[i]` and `v[i]`. The
    /// elimination asks for blocks of at most [`BLOCK_ROWS`] rows, from both ends at once:
    /// `top` climbs from row 0 to row `n / 2`, `bottom` descends from row `n − 1`, each
    /// call continuing where the last stopped (`bottom` may be empty).
    fn blocks(
        &mut self,
        top: Range<usize>,
        bottom: Range<usize>,
        u: &mut [f64],
        v: &mut [f64],
    ) -> RowBlocks<'_>;
}

/// What [`TridiagonalRows::blocks`] hands the elimination.
#[derive(Debug, Clone, Copy)]
pub struct RowBlocks<'a> {
    /// The top block.
    pub top: Tridiagonal<'a>,
    /// The bottom block.
    pub bottom: Tridiagonal<'a>,
    /// The arrays, indexed like the rows, that the source reads to make its blocks (none
    /// for stored diagonals, which the elimination reads itself). The elimination loads
    /// the next blocks' part of them while it works through these, so that they are in
    /// cache when asked for.
    pub inputs: &'a [&'a [f64]],
}

impl TridiagonalRows for Tridiagonal<'_> {
    /// The order, after checking that the three diagonals have it.
    ///
    /// # Panics
    ///
    /// If `lower` or `upper` differs in length from `diag`.
    fn order(&self) -> usize {
        let n = self.diag.len();
        assert!(
            self.lower.len() == n && self.upper.len() == n,
            "the three diagonals differ in length"
        );
        n
    }

    fn blocks(
        &mut self,
        top: Range<usize>,
        bottom: Range<usize>,
        _: &mut [f64],
        _: &mut [f64],
    ) -> RowBlocks<'_> {
        let rows = |r: Range<usize>| Tridiagonal {
            lower: &self.lower[r.clone()],
            diag: &self.diag[r.clone()],
            upper: &self.upper[r],
        };
        RowBlocks {
            top: rows(top),
            bottom: rows(bottom),
            inputs: &[],
        }
    }
}

/// Solves `lower[i] u[i-1] + diag[i] u[i] + upper[i] u[i+1] = rhs[i]` with cyclic indices,
/// for two right-hand sides at once (the x and y coordinates share one matrix).
///
/// The corner entries are moved into a rank-one update (Numerical Recipes §2.7), which
/// needs the tridiagonal part solved for a third right-hand side. The tridiagonal part is
/// eliminated from both ends towards the middle row at once: a one-sided Thomas sweep is
/// one long chain of dependent divisions, and two independent chains of half the length
/// run in about half the time on a pipelined core. The matrix is eliminated once for all
/// three right-hand sides.
#[derive(Debug, Clone)]
pub struct CyclicTridiagonal {
    /// Eliminated off-diagonal: upper ratios above the middle row, lower ratios below.
    w: Vec<f64>,
    /// The rank-one update vector, solved alongside the right-hand sides.
    z: Vec<f64>,
}

impl CyclicTridiagonal {
    /// Workspace for systems of `n >= 3` unknowns; [`crate::Error::OutOfMemory`] if it cannot be
    /// allocated.
    ///
    /// # Panics
    ///
    /// If `n < 3`.
    pub fn new(n: usize) -> Result<Self> {
        assert!(
            n >= 3,
            "a cyclic tridiagonal system needs at least 3 unknowns"
        );
        Ok(Self {
            w: workspace::zeros(n)?,
            z: workspace::zeros(n)?,
        })
    }

    /// Number of unknowns.
    pub fn len(&self) -> usize {
        self.w.len()
    }

    /// Always false (a system has at least three unknowns).
    pub fn is_empty(&self) -> bool {
        self.w.is_empty()
    }

    /// Solves in place: `u` and `v` receive the right-hand sides from `rows` (stored
    /// diagonals leave what they hold) and return the solutions.
    ///
    /// # Errors
    ///
    /// There is no pivot test: a vanishing pivot shows as a non-finite solution, reported
    /// with the first row where it appears, and a non-finite right-hand side looks the
    /// same. The elimination does not pivot, so it is meant for the diagonally dominant
    /// systems of the schemes: a regular matrix whose elimination meets a zero pivot past
    /// row 0 is reported as singular, and one that meets a tiny pivot can return `Ok` with
    /// a solution that lost its digits. An exactly singular matrix may still return `Ok`
    /// with huge values, its pivots rounded rather than zero (`[−1, 2, −1]` with n = 4
    /// gives about 1e16).
    ///
    /// # Panics
    ///
    /// If the order of `rows`, `u` or `v` differs from the solver's n ("sizes differ"),
    /// or, for stored diagonals, if the three differ in length.
    pub fn solve2(
        &mut self,
        mut rows: impl TridiagonalRows,
        u: &mut [f64],
        v: &mut [f64],
    ) -> Result<(), SingularPivot> {
        let n = self.w.len();
        assert!(
            rows.order() == n && u.len() == n && v.len() == n,
            "sizes differ"
        );
        let (w, z) = (&mut self.w[..n], &mut self.z[..n]);
        let mid = n / 2;
        // Rows mid+1..n are eliminated from the bottom, row n−1−k alongside row k.
        let bottom_rows = n - 1 - mid;
        // The corners (A = T + (γ, 0, …, 0, α)ᵀ (1, 0, …, 0, β/γ)), known from the first block.
        let (mut beta, mut gamma) = (0.0, 1.0);
        let mut start = 0;
        while start <= mid {
            let end = (start + BLOCK_ROWS).min(mid + 1);
            let first_bottom = n - end.min(bottom_rows);
            let bottom = first_bottom..n - start.min(bottom_rows);
            let RowBlocks {
                top,
                bottom: bot,
                inputs,
            } = rows.blocks(start..end, bottom, u, v);
            let mut touched = 0.0;
            let mut first = start;
            if start == 0 {
                // T is A without its corners, with diag[0] − γ and diag[n−1] − αβ/γ.
                let last = n - 1 - first_bottom;
                let alpha = bot.upper[last];
                beta = top.lower[0];
                gamma = corner_shift(top.diag[0], top.upper[0], beta);
                let inv = 1.0 / (top.diag[0] - gamma);
                w[0] = top.upper[0] * inv;
                u[0] *= inv;
                v[0] *= inv;
                z[0] = gamma * inv;
                let inv = 1.0 / (bot.diag[last] - alpha * beta / gamma);
                w[n - 1] = bot.lower[last] * inv;
                u[n - 1] *= inv;
                v[n - 1] *= inv;
                z[n - 1] = alpha * inv;
                first = 1;
            }
            for k in first..end.min(mid) {
                let (i, t) = (k, k - start);
                if t % LINE == 0 {
                    // The next top block starts at `end`, the next bottom block ends
                    // below `first_bottom` (an index past the start is skipped).
                    let below = first_bottom.wrapping_sub(1 + t);
                    touched += touch(inputs, end + t) + touch(inputs, below);
                }
                let inv = 1.0 / (top.diag[t] - top.lower[t] * w[i - 1]);
                w[i] = top.upper[t] * inv;
                u[i] = (u[i] - top.lower[t] * u[i - 1]) * inv;
                v[i] = (v[i] - top.lower[t] * v[i - 1]) * inv;
                z[i] = flush(-top.lower[t] * z[i - 1] * inv);
                if k < bottom_rows {
                    let (j, b) = (n - 1 - k, n - 1 - k - first_bottom);
                    let inv = 1.0 / (bot.diag[b] - bot.upper[b] * w[j + 1]);
                    w[j] = bot.lower[b] * inv;
                    u[j] = (u[j] - bot.upper[b] * u[j + 1]) * inv;
                    v[j] = (v[j] - bot.upper[b] * v[j + 1]) * inv;
                    z[j] = flush(-bot.upper[b] * z[j + 1] * inv);
                }
            }
            std::hint::black_box(touched);
            if end == mid + 1 {
                // The middle row meets both eliminations.
                let t = mid - start;
                let (a, c) = (top.lower[t], top.upper[t]);
                let pivot = top.diag[t] - a * w[mid - 1] - c * w[mid + 1];
                u[mid] = (u[mid] - a * u[mid - 1] - c * u[mid + 1]) / pivot;
                v[mid] = (v[mid] - a * v[mid - 1] - c * v[mid + 1]) / pivot;
                z[mid] = (-a * z[mid - 1] - c * z[mid + 1]) / pivot;
            }
            start = end;
        }
        // Back substitution outwards from the middle, both halves at once.
        for k in 1..=mid {
            let i = mid - k;
            u[i] -= w[i] * u[i + 1];
            v[i] -= w[i] * v[i + 1];
            z[i] -= w[i] * z[i + 1];
            if k <= bottom_rows {
                let j = mid + k;
                u[j] -= w[j] * u[j - 1];
                v[j] -= w[j] * v[j - 1];
                z[j] -= w[j] * z[j - 1];
            }
        }

        // u − (wᵀu / (1 + wᵀz)) z with w = (1, 0, …, 0, β/γ).
        let ratio = beta / gamma;
        let denom = 1.0 + z[0] + ratio * z[n - 1];
        let fu = (u[0] + ratio * u[n - 1]) / denom;
        let fv = (v[0] + ratio * v[n - 1]) / denom;
        let mut finite = true;
        for i in 0..n {
            u[i] -= fu * z[i];
            v[i] -= fv * z[i];
            finite &= u[i].is_finite() & v[i].is_finite();
        }
        if finite {
            Ok(())
        } else {
            let row = (0..n)
                .find(|&i| !(u[i].is_finite() && v[i].is_finite()))
                .unwrap_or(0);
            Err(SingularPivot { row })
        }
    }
}

/// The γ of the corner correction, which any nonzero value makes exact. T's first pivot
/// is `diag[0] − γ`: γ takes the size of row 0 (its diagonal, or its other entries where
/// those are larger) with the sign opposite to the diagonal's, so that the pivot is at
/// least that size, never a cancellation. Where `|diag[0]|` dominates row 0 this is
/// `−diag[0]`, the usual choice. A zero row 0 (singular) gets 1 and is reported.
fn corner_shift(diag: f64, upper: f64, corner: f64) -> f64 {
    let size = diag.abs().max(upper.abs() + corner.abs());
    if size == 0.0 {
        1.0
    } else if diag < 0.0 {
        size
    } else {
        -size
    }
}

/// `f64` values in a 64-byte cache line.
const LINE: usize = 8;

/// Loads `inputs[j][i]` from each array long enough, and returns their sum.
///
/// The elimination calls it once per cache line for the arrays a row source reads to make
/// its next blocks ([`RowBlocks::inputs`]), while it works through the current ones: a
/// prefetch without `unsafe`. The elimination is a chain of dependent divisions that
/// leaves the load units idle, so these loads ride along almost free. Without them,
/// making the next block was a burst of cache misses that nothing overlapped: at
/// n = 10⁶ the curvature–force assembly took a quarter of an iteration, three times its
/// share at 10⁴. The caller hands the sums to [`std::hint::black_box`] so that the loads
/// stay.
#[inline(always)]
fn touch(inputs: &[&[f64]], i: usize) -> f64 {
    let mut sum = 0.0;
    for input in inputs {
        if let Some(&value) = input.get(i) {
            sum += value;
        }
    }
    sum
}

/// Zero for magnitudes below 1e-200. The rank-one vector decays geometrically away from
/// the corners; on fine grids it sinks through the subnormal range over hundreds of rows,
/// and subnormal arithmetic costs about a hundred times more. Below 1e-200 it no longer
/// changes the solution (it is multiplied by O(1) factors), so it is flushed.
#[inline(always)]
fn flush(v: f64) -> f64 {
    if v.abs() < 1e-200 {
        0.0
    } else {
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn apply(lower: &[f64], diag: &[f64], upper: &[f64], x: &[f64]) -> Vec<f64> {
        let n = x.len();
        (0..n)
            .map(|i| lower[i] * x[(i + n - 1) % n] + diag[i] * x[i] + upper[i] * x[(i + 1) % n])
            .collect()
    }

    #[test]
    fn solves_nonsymmetric_cyclic_systems_to_round_off() {
        // Above 2 BLOCK_ROWS + 1 the elimination reads several blocks from each end.
        for n in [
            3,
            4,
            5,
            6,
            7,
            100,
            101,
            2 * BLOCK_ROWS + 1,
            2 * BLOCK_ROWS + 2,
            1500,
            1501,
        ] {
            let lower: Vec<f64> = (0..n).map(|i| -1.0 - 0.1 * (i as f64).sin()).collect();
            let upper: Vec<f64> = (0..n).map(|i| -0.7 + 0.2 * (i as f64).cos()).collect();
            let diag: Vec<f64> = (0..n).map(|i| 3.0 + (i % 3) as f64).collect();
            let xs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
            let ys: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
            let mut u = apply(&lower, &diag, &upper, &xs);
            let mut v = apply(&lower, &diag, &upper, &ys);
            let mut solver = CyclicTridiagonal::new(n).unwrap();
            let m = Tridiagonal {
                lower: &lower,
                diag: &diag,
                upper: &upper,
            };
            solver.solve2(m, &mut u, &mut v).unwrap();
            for i in 0..n {
                assert!((u[i] - xs[i]).abs() < 1e-13, "n={n} i={i}");
                assert!((v[i] - ys[i]).abs() < 1e-12 * n as f64, "n={n} i={i}");
            }
        }
    }

    #[test]
    fn solves_a_regular_system_whose_first_diagonal_entry_is_zero_or_tiny() {
        // T's first pivot is diag[0] − γ: γ = −diag[0] makes it zero or tiny, and the
        // solve fails or loses every digit (errors of 1.3–1.5 at diag[0] = 1e-16, 7e-6 at
        // 1e-12). Row 0 is (d, 3, 0, 0, 0, 1), or (d, 3, 0, …) without corners; at d = 0
        // cond∞ = 16.0 and 16.3 (NumPy), well conditioned, so 1e-13 as in the test above.
        for (corners, d) in [(1.0, 0.0), (0.0, 0.0), (1.0, 1e-16), (1.0, -1e-12)] {
            let n = 6;
            let mut lower = vec![1.0; n];
            let mut upper = vec![-1.0; n];
            let mut diag = vec![4.0; n];
            (diag[0], upper[0]) = (d, 3.0);
            (lower[0], upper[n - 1]) = (corners, corners * 0.5);
            let xs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin() + 0.5).collect();
            let ys: Vec<f64> = (0..n).map(|i| i as f64 - 2.0).collect();
            let (mut u, mut v) = (
                apply(&lower, &diag, &upper, &xs),
                apply(&lower, &diag, &upper, &ys),
            );
            let m = Tridiagonal {
                lower: &lower,
                diag: &diag,
                upper: &upper,
            };
            CyclicTridiagonal::new(n)
                .unwrap()
                .solve2(m, &mut u, &mut v)
                .unwrap();
            for i in 0..n {
                assert!(
                    (u[i] - xs[i]).abs() < 1e-13,
                    "corners {corners} d {d} i={i}"
                );
                assert!(
                    (v[i] - ys[i]).abs() < 1e-13,
                    "corners {corners} d {d} i={i}"
                );
            }
        }
    }

    #[test]
    fn reports_a_singular_system() {
        // Zero row sums with zero diagonal excess: constants are in the kernel.
        let n = 5;
        let mut solver = CyclicTridiagonal::new(n).unwrap();
        let (mut u, mut v) = (vec![1.0; n], vec![1.0; n]);
        let m = Tridiagonal {
            lower: &[-1.0; 5],
            diag: &[2.0; 5],
            upper: &[-1.0; 5],
        };
        let r = solver.solve2(m, &mut u, &mut v);
        assert!(r.is_err() || u.iter().any(|x| x.abs() > 1e12), "{u:?}");
    }
}
