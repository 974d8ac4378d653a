//! The fourth-order operator of the surface-diffusion scheme, and its systems as rows
//! that the pentadiagonal elimination reads a block at a time.
//!
//! Every system of a step is `Δ diag(mass) Δ` ([`fourth_order_operator`]) plus terms of
//! its own ([`Terms`]). [`SystemRows`] computes those rows only when the elimination
//! reaches them, a block of [`BLOCK_ROWS`] rows at a time in a loop that vectorises: the five
//! bands then stay in the first-level cache instead of being written to memory and read
//! back. From n ≈ 10⁵ on, where a step is bound by memory traffic, that was the largest
//! share of it; the bands are stored only for Gauss–Seidel, which sweeps them many times.

use std::ops::Range;

use crate::banded::{Bands, PentadiagonalMatrix, Rows, BLOCK_ROWS};

/// Writes the five diagonals of `Δ diag(mass) Δ`, where
/// `(Δu)_i = weight_i (u_{i+1} − u_i) − weight_{i−1} (u_i − u_{i−1})` (cyclic): the
/// fourth-order part of every system of the scheme, multiplied by its control length.
///
/// With `weight_i = 1/q_i` and `mass_i = 1/r_i` it is `r_i ∂s⁴` on the finite volumes
/// (the k- and ν-systems); with `weight_i = 1/r_{i+1}` and `mass_i = 1/q_i` it is
/// `q_i ∂s⁴` on the dual volumes (the x-system). The operator is symmetric — bit for bit,
/// by the order of the products — and its rows sum to zero up to round-off. The diagonal
/// is assembled from its positive terms rather than as minus the off-diagonal sum, which
/// would cancel.
///
/// # Panics
///
/// If n = `weight.len()` < 4, or `mass` or the matrix has not n rows ("sizes differ"),
/// or a band of `m` is shorter than its diagonal `c`.
pub fn fourth_order_operator(weight: &[f64], mass: &[f64], m: &mut PentadiagonalMatrix) {
    SystemRows::new(weight, 0, mass, NoTerms, &mut Block::new()).write(m);
}

/// Row `i` of [`fourth_order_operator`] from `weight[i−2..=i+1]` and `mass[i−1..=i+1]`.
#[inline(always)]
fn fourth_order_row([wmm, wm, w, wp]: [f64; 4], [mm, mi, mp]: [f64; 3]) -> [f64; 5] {
    [
        (wm * wmm) * mm,
        -wm * (mm * (wm + wmm) + mi * (wm + w)),
        w * w * mp + mi * (w + wm) * (w + wm) + wm * wm * mm,
        -w * (mp * (w + wp) + mi * (w + wm)),
        (w * wp) * mp,
    ]
}

/// What a system adds to the fourth-order operator.
pub trait Terms {
    /// Panics unless every per-node input has length `n`; called once before a loop over
    /// rows, it also lets the compiler drop the bounds checks inside, so the loop vectorises.
    fn assert_len(&self, n: usize);

    /// Row `i` of the system from row `i` of the operator; `neighbours` are `i − 1` and
    /// `i + 1`, cyclic.
    fn row(&self, i: usize, neighbours: [usize; 2], operator: [f64; 5]) -> [f64; 5];
}

/// The bare operator.
pub struct NoTerms;

impl Terms for NoTerms {
    fn assert_len(&self, _: usize) {}

    #[inline(always)]
    fn row(&self, _: usize, _: [usize; 2], operator: [f64; 5]) -> [f64; 5] {
        operator
    }
}

/// Storage of one block of [`BLOCK_ROWS`] rows, reused from solve to solve: small enough
/// that its five bands stay in the first-level cache (5 × 256 × 8 bytes = 10 KiB).
#[derive(Debug, Clone)]
pub struct Block(PentadiagonalMatrix);

impl Block {
    /// An empty block: a few kilobytes, allocated as any small value is.
    pub fn new() -> Self {
        Self(PentadiagonalMatrix::zeros(BLOCK_ROWS).expect("a block of rows is a few kilobytes"))
    }
}

impl Default for Block {
    fn default() -> Self {
        Self::new()
    }
}

/// The system `Δ diag(mass) Δ + terms` with the weights `weight[j + shift]` (cyclic; the
/// x-system's `1/r_{i+1}` is `1/r` shifted by one), as [`Rows`] for the elimination, or
/// written out with [`SystemRows::write`].
pub struct SystemRows<'a, T> {
    system: System<'a, T>,
    block: &'a mut Block,
}

/// The inputs of [`SystemRows`], borrowed apart from its block.
struct System<'a, T> {
    weight: &'a [f64],
    shift: usize,
    mass: &'a [f64],
    terms: T,
}

impl<'a, T: Terms> SystemRows<'a, T> {
    /// The system of `terms` on `weight` (read shifted by `shift` ∈ {0, 1}) and `mass`,
    /// computing its rows in `block`.
    ///
    /// # Panics
    ///
    /// If n = `weight.len()` < 4 or `mass` has not n values ("sizes differ"), or `shift`
    /// is not 0 or 1. The `terms` are checked ([`Terms::assert_len`]) when rows are
    /// made, not here.
    pub fn new(
        weight: &'a [f64],
        shift: usize,
        mass: &'a [f64],
        terms: T,
        block: &'a mut Block,
    ) -> Self {
        let n = weight.len();
        assert!(n >= 4 && mass.len() == n, "sizes differ");
        assert!(shift <= 1, "the weights are shifted by 0 or 1");
        Self {
            system: System {
                weight,
                shift,
                mass,
                terms,
            },
            block,
        }
    }

    /// Writes every row into `m` (for the solvers that need the stored matrix).
    ///
    /// # Panics
    ///
    /// If `m` has not the system's order ("sizes differ") or a band of `m` is shorter
    /// than `c`, or as [`Terms::assert_len`].
    pub fn write(&self, m: &mut PentadiagonalMatrix) {
        let n = self.system.weight.len();
        assert_eq!(m.len(), n, "sizes differ");
        let interior = self.system.interior();
        let edges = [0, 1].into_iter().chain(interior.end..n);
        let [a, b, c, d, e] = m.bands_mut();
        self.system.interior_rows(interior, 0, a, b, c, d, e);
        for i in edges {
            [m.a[i], m.b[i], m.c[i], m.d[i], m.e[i]] = self.system.row(i);
        }
    }
}

impl<T: Terms> System<'_, T> {
    /// The rows that need no cyclic index.
    fn interior(&self) -> Range<usize> {
        2..self.weight.len() - 1 - self.shift
    }

    /// Rows `rows` (within [`Self::interior`]) into the bands `a`…`e`, row `i` at
    /// `i − offset`, in one branch-free loop that vectorises.
    ///
    /// Not inlined, and each band a parameter of its own: that is what tells the compiler
    /// that the bands overlap nothing the loop reads. Inlined into the elimination, with
    /// the bands as one array of slices, it checked for overlap at run time before every
    /// block (3 % of a step at n = 100).
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn interior_rows(
        &self,
        rows: Range<usize>,
        offset: usize,
        a: &mut [f64],
        b: &mut [f64],
        c: &mut [f64],
        d: &mut [f64],
        e: &mut [f64],
    ) {
        let out = [a, b, c, d, e];
        let n = self.weight.len();
        let (weight, mass, shift) = (&self.weight[..n], &self.mass[..n], self.shift);
        assert!(
            rows.start >= 2 && rows.end + shift < n,
            "rows outside the interior"
        );
        self.terms.assert_len(n);
        let len = rows.len();
        let [a, b, c, d, e] = out.map(|band| &mut band[rows.start - offset..][..len]);
        for (k, i) in rows.enumerate() {
            let w = i + shift;
            let operator = fourth_order_row(
                [weight[w - 2], weight[w - 1], weight[w], weight[w + 1]],
                [mass[i - 1], mass[i], mass[i + 1]],
            );
            [a[k], b[k], c[k], d[k], e[k]] = self.terms.row(i, [i - 1, i + 1], operator);
        }
    }

    /// Any row, with cyclic indices (wrapped by comparison: the rows at the corners are
    /// few, but a division per index showed at n = 100).
    fn row(&self, i: usize) -> [f64; 5] {
        let n = self.weight.len();
        // Index `i + offset − 2` mod n, for `offset ≤ 5` (`n ≥ 4`).
        let at = |offset: usize| match i + offset {
            j if j < 2 => j + n - 2,
            j if j - 2 >= n => j - 2 - n,
            j => j - 2,
        };
        let w = |offset: usize| self.weight[at(offset + self.shift)];
        let operator = fourth_order_row(
            [w(0), w(1), w(2), w(3)],
            [self.mass[at(1)], self.mass[i], self.mass[at(3)]],
        );
        self.terms.row(i, [at(1), at(3)], operator)
    }
}

impl<T: Terms> Rows for SystemRows<'_, T> {
    fn order(&self) -> usize {
        self.system.weight.len()
    }

    fn row(&self, i: usize) -> [f64; 5] {
        self.system.row(i)
    }

    fn block(&mut self, rows: Range<usize>) -> (Bands<'_>, usize) {
        assert!(
            rows.len() <= BLOCK_ROWS,
            "a block has at most BLOCK_ROWS rows"
        );
        let offset = rows.start;
        if !rows.is_empty() {
            let [a, b, c, d, e] = self.block.0.bands_mut();
            self.system.interior_rows(rows, offset, a, b, c, d, e);
        }
        (self.block.0.bands(), offset)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::banded::CyclicPentadiagonal;

    /// A mass on the diagonal and an advection skew, so that the system is regular and
    /// not symmetric.
    struct MassAndSkew<'a>(&'a [f64]);

    impl Terms for MassAndSkew<'_> {
        fn assert_len(&self, n: usize) {
            assert_eq!(self.0.len(), n);
        }

        fn row(&self, i: usize, _: [usize; 2], [a, b, c, d, e]: [f64; 5]) -> [f64; 5] {
            [a, b + 0.3, c + self.0[i], d - 0.3, e]
        }
    }

    #[test]
    fn rows_computed_in_blocks_solve_exactly_like_the_stored_matrix() {
        // Orders with one block, several blocks and a partial last block, both shifts.
        for n in [4, 5, 9, 100, 3 * BLOCK_ROWS + 17] {
            let weight: Vec<f64> = (0..n).map(|i| 1.0 + 0.5 * (i as f64 * 0.7).sin()).collect();
            let mass: Vec<f64> = (0..n).map(|i| 2.0 + (i as f64 * 0.3).cos()).collect();
            let diagonal: Vec<f64> = (0..n).map(|i| 1.0 + 0.1 * (i % 7) as f64).collect();
            let f: Vec<f64> = (0..n).map(|i| (i as f64 * 0.11).sin()).collect();
            for shift in [0, 1] {
                let mut block = Block::new();
                let mut stored = PentadiagonalMatrix::zeros(n).unwrap();
                let terms = || MassAndSkew(&diagonal);
                SystemRows::new(&weight, shift, &mass, terms(), &mut block).write(&mut stored);
                let (mut from_blocks, mut from_stored) = (f.clone(), f.clone());
                let mut solver = CyclicPentadiagonal::new(n).unwrap();
                solver.solve(stored.bands(), &mut from_stored).unwrap();
                let rows = SystemRows::new(&weight, shift, &mass, terms(), &mut block);
                solver.solve(rows, &mut from_blocks).unwrap();
                assert_eq!(from_blocks, from_stored, "n = {n}, shift = {shift}");
                // And the solution solves the system.
                let mut residual = vec![0.0; n];
                stored.bands().mul_vec(&from_stored, &mut residual);
                for i in 0..n {
                    assert!((residual[i] - f[i]).abs() < 1e-12, "n = {n}, row {i}");
                }
            }
        }
    }
}
