//! Cyclic pentadiagonal systems: a direct O(n) elimination, and the Gauss–Seidel
//! iteration Mikula & Ševčovič use for them.
//!
//! The fourth-order operators of surface diffusion are neither diagonally dominant nor
//! symmetric once the advection terms enter, so the direct solver pivots. Its ordering
//! keeps the cost linear: the last two unknowns form a border (they carry the cyclic
//! corners), the first `n − 2` rows are eliminated with partial pivoting among the three
//! rows that reach each column, and the two border rows, eliminated alongside, end as a
//! 2×2 Schur complement. Row interchanges widen the upper band from two to four entries,
//! which is all the fill there is.

use super::SingularPivot;

/// A cyclic pentadiagonal matrix: row `i` is
/// `a[i] u[i−2] + b[i] u[i−1] + c[i] u[i] + d[i] u[i+1] + e[i] u[i+2]`, indices mod n.
///
/// For n = 4 the entries `a[i]` and `e[i]` fall on the same column and add up.
#[derive(Debug, Clone, PartialEq)]
pub struct PentadiagonalMatrix {
    /// Coefficients of `u[i−2]`.
    pub a: Vec<f64>,
    /// Coefficients of `u[i−1]`.
    pub b: Vec<f64>,
    /// Diagonal.
    pub c: Vec<f64>,
    /// Coefficients of `u[i+1]`.
    pub d: Vec<f64>,
    /// Coefficients of `u[i+2]`.
    pub e: Vec<f64>,
}

impl PentadiagonalMatrix {
    /// The zero matrix of order `n`.
    pub fn zeros(n: usize) -> Self {
        let z = || vec![0.0; n];
        Self {
            a: z(),
            b: z(),
            c: z(),
            d: z(),
            e: z(),
        }
    }

    /// Order of the matrix.
    pub fn len(&self) -> usize {
        self.c.len()
    }

    /// Whether the matrix has no rows.
    pub fn is_empty(&self) -> bool {
        self.c.is_empty()
    }

    /// `out = A u` (cyclic), for residuals and tests.
    pub fn mul_vec(&self, u: &[f64], out: &mut [f64]) {
        let n = self.len();
        for (i, o) in out.iter_mut().enumerate() {
            let at = |offset: usize| u[(i + n + offset - 2) % n];
            *o = self.a[i] * at(0)
                + self.b[i] * at(1)
                + self.c[i] * u[i]
                + self.d[i] * at(3)
                + self.e[i] * at(4);
        }
    }
}

/// One row during the elimination: `band[c]` is the coefficient of column `j + c` where
/// `j` is the column being eliminated, `border` those of columns `n − 2` and `n − 1`.
#[derive(Debug, Clone, Copy)]
struct Row {
    band: [f64; 5],
    border: [f64; 2],
}

impl Row {
    const ZERO: Self = Self {
        band: [0.0; 5],
        border: [0.0; 2],
    };

    /// The same row seen from the next column (its entry in the eliminated column is gone).
    #[inline(always)]
    fn shifted(self) -> Self {
        let [_, b1, b2, b3, b4] = self.band;
        Self {
            band: [b1, b2, b3, b4, 0.0],
            ..self
        }
    }

    /// Subtracts the multiple of the pivot row that clears column `j`; returns the multiplier.
    #[inline(always)]
    fn eliminate(&mut self, inv_pivot: f64, pivot: &Self) -> f64 {
        let factor = self.band[0] * inv_pivot;
        for c in 1..5 {
            self.band[c] -= factor * pivot.band[c];
        }
        for c in 0..2 {
            self.border[c] -= factor * pivot.border[c];
        }
        factor
    }
}

/// Row interchanges of one elimination step: bit 0 swapped the first two window rows,
/// bit 1 then the first and the third.
type Swaps = u8;

/// Direct solver for cyclic pentadiagonal systems of a fixed order `n ≥ 4`, for one or
/// two right-hand sides (the x and y coordinates share one matrix, so they share one
/// elimination). The workspace is sized in [`CyclicPentadiagonal::new`]; a solve
/// allocates nothing.
///
/// Gaussian elimination with partial pivoting restricted to the band (see the module
/// notes), so it is exact to round-off for every system whose leading `n − 2` block is
/// regular and not much worse conditioned than the whole matrix — every diagonally
/// dominant system and every system of the surface-diffusion scheme. The matrix is
/// factored first and each right-hand side then replays the recorded steps, so one and
/// two right-hand sides give bit-identical solutions.
#[derive(Debug, Clone)]
pub struct CyclicPentadiagonal {
    /// Row `j` of U: `1 / pivot` in slot 0, then the coefficients of columns `j+1..=j+4`.
    upper: Vec<[f64; 5]>,
    /// Row `j` of U in the border columns `n − 2`, `n − 1`.
    border: Vec<[f64; 2]>,
    /// Multipliers of step `j` for the two other window rows and the two border rows.
    lower: Vec<[f64; 4]>,
    swaps: Vec<Swaps>,
    /// The border's 2×2 Schur complement: whether its rows were swapped, the pivot, the
    /// multiplier, the pivot row's second entry and the last pivot.
    schur: (bool, [f64; 4]),
}

impl CyclicPentadiagonal {
    /// Workspace for systems of `n ≥ 4` unknowns.
    pub fn new(n: usize) -> Self {
        assert!(
            n >= 4,
            "a cyclic pentadiagonal system needs at least 4 unknowns"
        );
        Self {
            upper: vec![[0.0; 5]; n - 2],
            border: vec![[0.0; 2]; n - 2],
            lower: vec![[0.0; 4]; n - 2],
            swaps: vec![0; n - 2],
            schur: (false, [0.0; 4]),
        }
    }

    /// Number of unknowns.
    pub fn len(&self) -> usize {
        self.upper.len() + 2
    }

    /// Always false (a system has at least four unknowns).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Solves `A u = f` in place: `u` holds `f` on entry and the solution on return.
    pub fn solve(&mut self, m: &PentadiagonalMatrix, u: &mut [f64]) -> Result<(), SingularPivot> {
        self.factor(m)?;
        self.substitute(u);
        Ok(())
    }

    /// Solves `A u = f` and `A v = g` with one elimination, in place like [`Self::solve`].
    pub fn solve2(
        &mut self,
        m: &PentadiagonalMatrix,
        u: &mut [f64],
        v: &mut [f64],
    ) -> Result<(), SingularPivot> {
        self.factor(m)?;
        self.substitute(u);
        self.substitute(v);
        Ok(())
    }

    /// Eliminates the matrix, recording U, the multipliers and the interchanges.
    fn factor(&mut self, m: &PentadiagonalMatrix) -> Result<(), SingularPivot> {
        let n = self.len();
        assert_eq!(m.len(), n, "matrix order differs from the solver's");
        let interior = n - 2;
        // The rows that reach column j: original rows j, j+1, j+2, less those already
        // chosen as pivots. Named variables rather than an array indexed by the pivot
        // choice keep them in registers. Past the last interior row a slot holds a zero
        // row, which is never chosen (the comparison is strict) and never changes.
        let edge = |i: usize| {
            if i < interior {
                edge_row(m, i)
            } else {
                Row::ZERO
            }
        };
        let (mut w0, mut w1, mut w2) = (edge(0), edge(1), edge(2));
        let mut top = border_row(m, n - 2);
        let mut bottom = border_row(m, n - 1);
        for j in 0..interior {
            let mut swaps = 0;
            if w1.band[0].abs() > w0.band[0].abs() {
                std::mem::swap(&mut w0, &mut w1);
                swaps |= 1;
            }
            if w2.band[0].abs() > w0.band[0].abs() {
                std::mem::swap(&mut w0, &mut w2);
                swaps |= 2;
            }
            let pivot = w0.band[0];
            if pivot == 0.0 || !pivot.is_finite() {
                return Err(SingularPivot { row: j });
            }
            let inv = 1.0 / pivot;
            let l1 = w1.eliminate(inv, &w0);
            let l2 = w2.eliminate(inv, &w0);
            let lt = top.eliminate(inv, &w0);
            let lb = bottom.eliminate(inv, &w0);
            let floor = NEGLIGIBLE * pivot.abs();
            drop_below(&mut w1.border, floor);
            drop_below(&mut w2.border, floor);
            drop_below(&mut top.band, floor);
            drop_below(&mut bottom.band, floor);
            let mut stored = w0.band;
            stored[0] = inv;
            self.upper[j] = stored;
            self.border[j] = w0.border;
            self.lower[j] = [l1, l2, lt, lb];
            self.swaps[j] = swaps;
            w0 = w1.shifted();
            w1 = w2.shifted();
            let i = j + 3;
            w2 = if i + 2 < interior {
                // Every row but the first two and the last two: the whole band is interior.
                Row {
                    band: [m.a[i], m.b[i], m.c[i], m.d[i], m.e[i]],
                    border: [0.0; 2],
                }
            } else {
                edge(i)
            };
            top = top.shifted();
            bottom = bottom.shifted();
            // Border rows reach interior columns only at 0, 1, n−4 and n−3; the first two
            // start in the window, the last two enter here.
            let entering = j + 5;
            if entering < interior && entering + 4 >= n {
                top.band[4] = border_coefficient(m, n - 2, entering);
                bottom.band[4] = border_coefficient(m, n - 1, entering);
            }
        }

        // The 2×2 Schur complement of the border, with partial pivoting.
        let swapped = bottom.border[0].abs() > top.border[0].abs();
        if swapped {
            std::mem::swap(&mut top, &mut bottom);
        }
        let pivot = top.border[0];
        if pivot == 0.0 || !pivot.is_finite() {
            return Err(SingularPivot { row: n - 2 });
        }
        let factor = bottom.border[0] / pivot;
        let last = bottom.border[1] - factor * top.border[1];
        if last == 0.0 || !last.is_finite() {
            return Err(SingularPivot { row: n - 1 });
        }
        self.schur = (swapped, [pivot, factor, top.border[1], last]);
        Ok(())
    }

    /// Replays the elimination on the right-hand side `r`, then substitutes backwards.
    fn substitute(&self, r: &mut [f64]) {
        let n = self.len();
        assert_eq!(
            r.len(),
            n,
            "right-hand side length differs from the solver's"
        );
        let interior = n - 2;
        let at = |i: usize, r: &[f64]| if i < interior { r[i] } else { 0.0 };
        let (mut f0, mut f1, mut f2) = (at(0, r), at(1, r), at(2, r));
        let (mut ft, mut fb) = (r[n - 2], r[n - 1]);
        for j in 0..interior {
            let swaps = self.swaps[j];
            if swaps & 1 != 0 {
                std::mem::swap(&mut f0, &mut f1);
            }
            if swaps & 2 != 0 {
                std::mem::swap(&mut f0, &mut f2);
            }
            let [l1, l2, lt, lb] = self.lower[j];
            f1 -= l1 * f0;
            f2 -= l2 * f0;
            ft -= lt * f0;
            fb -= lb * f0;
            r[j] = f0;
            (f0, f1, f2) = (f1, f2, at(j + 3, r));
        }
        let (swapped, [pivot, factor, top_last, last]) = self.schur;
        if swapped {
            std::mem::swap(&mut ft, &mut fb);
        }
        let un = (fb - factor * ft) / last;
        let um = (ft - top_last * un) / pivot;
        r[n - 2] = um;
        r[n - 1] = un;
        // Back substitution, the next four unknowns carried along (zero past the
        // interior, where U has no entries).
        let (mut u1, mut u2, mut u3, mut u4) = (0.0, 0.0, 0.0, 0.0);
        for (j, (row, &[g, h])) in self.upper.iter().zip(&self.border).enumerate().rev() {
            let s = r[j] - g * um - h * un - row[1] * u1 - row[2] * u2 - row[3] * u3 - row[4] * u4;
            (u4, u3, u2) = (u3, u2, u1);
            u1 = s * row[0];
            r[j] = u1;
        }
    }
}

/// Relative size below which the couplings to the far corners are dropped.
///
/// Those couplings (the border rows' band entries, the other rows' border entries) decay
/// geometrically along the elimination. Left alone they sink into subnormal numbers, and
/// a long solve then spends most of its time in the slow subnormal arithmetic (5–20×
/// slower per node at n ≥ 1e4). Dropping them once they are 1e-64 of the current pivot
/// changes the solution far below round-off, unless rows of the matrix differ in scale
/// by more than ~1e48.
const NEGLIGIBLE: f64 = 1e-64;

#[inline(always)]
fn drop_below<const W: usize>(values: &mut [f64; W], floor: f64) {
    for v in values.iter_mut() {
        if v.abs() < floor {
            *v = 0.0;
        }
    }
}

/// Interior row `i` among the first two or the last two (`i < n − 2`), seen from
/// column `max(i, 2) − 2` where it enters the elimination: entries in interior columns
/// land in `band`, the wrapped ones and those in the border columns in `border`.
#[cold]
fn edge_row(m: &PentadiagonalMatrix, i: usize) -> Row {
    let n = m.len();
    let interior = n - 2;
    let base = i.saturating_sub(2);
    let mut row = Row::ZERO;
    for (offset, coef) in [m.a[i], m.b[i], m.c[i], m.d[i], m.e[i]]
        .into_iter()
        .enumerate()
    {
        // Interior rows never wrap past n − 1; only rows 0 and 1 wrap below zero.
        let col = (i + n + offset - 2) % n;
        if col < interior {
            row.band[col - base] += coef;
        } else {
            row.border[col - interior] += coef;
        }
    }
    row
}

/// Border row `i ∈ {n − 2, n − 1}` seen from column 0: its entries in columns 0..5.
fn border_row(m: &PentadiagonalMatrix, i: usize) -> Row {
    let interior = m.len() - 2;
    let mut row = Row::ZERO;
    for col in 0..interior.min(5) {
        row.band[col] = border_coefficient(m, i, col);
    }
    for c in 0..2 {
        row.border[c] = border_coefficient(m, i, interior + c);
    }
    row
}

/// Entry `(i, col)` of the matrix, summing the diagonals that land on `col`.
fn border_coefficient(m: &PentadiagonalMatrix, i: usize, col: usize) -> f64 {
    let n = m.len();
    [m.a[i], m.b[i], m.c[i], m.d[i], m.e[i]]
        .into_iter()
        .enumerate()
        .filter(|&(offset, _)| (i + n + offset - 2) % n == col)
        .map(|(_, coef)| coef)
        .sum()
}

/// Why a Gauss–Seidel solve failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GaussSeidelFailure {
    /// A diagonal entry is zero or non-finite, so the iteration is undefined.
    ZeroDiagonal(SingularPivot),
    /// The increment was still above the tolerance after the sweep cap (or not finite).
    NotConverged {
        /// Sweeps made.
        sweeps: u32,
        /// Max-norm increment of the last sweep.
        change: f64,
    },
}

/// Gauss–Seidel for cyclic pentadiagonal systems with the paper's stopping rule: stop
/// once a sweep changes no unknown by more than `tol` (max norm, absolute).
///
/// This is the solver of the paper; the direct [`CyclicPentadiagonal`] is faster and
/// exact, while this one stops where the increment is small, which at the paper's
/// tolerance can still be ~1e-8 from the solution (NOTES item 9).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussSeidel {
    /// Largest max-norm increment of a final sweep (the paper's TOL).
    pub tol: f64,
    /// Most sweeps before giving up.
    pub max_sweeps: u32,
}

impl Default for GaussSeidel {
    /// The paper's TOL = 1e-10; the cap is far above the ~9000 sweeps the paper's
    /// unredistributed runs need at τ = 1e-3.
    fn default() -> Self {
        Self {
            tol: 1e-10,
            max_sweeps: 100_000,
        }
    }
}

impl GaussSeidel {
    /// Iterates on `u`, which holds the initial guess on entry and the last iterate on
    /// return; returns the number of sweeps made.
    pub fn solve(
        &self,
        m: &PentadiagonalMatrix,
        f: &[f64],
        u: &mut [f64],
    ) -> Result<u32, GaussSeidelFailure> {
        let n = m.len();
        assert!(n >= 4 && f.len() == n && u.len() == n, "sizes differ");
        if let Some(row) = m.c.iter().position(|&c| c == 0.0 || !c.is_finite()) {
            return Err(GaussSeidelFailure::ZeroDiagonal(SingularPivot { row }));
        }
        let mut change = f64::INFINITY;
        for sweep in 1..=self.max_sweeps {
            change = 0.0;
            let mut update =
                |i: usize, im2: usize, im1: usize, ip1: usize, ip2: usize, u: &mut [f64]| {
                    let s = f[i]
                        - m.a[i] * u[im2]
                        - m.b[i] * u[im1]
                        - m.d[i] * u[ip1]
                        - m.e[i] * u[ip2];
                    let new = s * (1.0 / m.c[i]);
                    change = f64::max(change, (new - u[i]).abs());
                    u[i] = new;
                };
            update(0, n - 2, n - 1, 1, 2, u);
            update(1, n - 1, 0, 2, 3, u);
            for i in 2..n - 2 {
                update(i, i - 2, i - 1, i + 1, i + 2, u);
            }
            update(n - 2, n - 4, n - 3, n - 1, 0, u);
            update(n - 1, n - 3, n - 2, 0, 1, u);
            // `max` ignores NaN, so a diverged iterate is caught on the values themselves.
            if !change.is_finite() || u.iter().any(|v| !v.is_finite()) {
                return Err(GaussSeidelFailure::NotConverged {
                    sweeps: sweep,
                    change: f64::INFINITY,
                });
            }
            if change <= self.tol {
                return Ok(sweep);
            }
        }
        Err(GaussSeidelFailure::NotConverged {
            sweeps: self.max_sweeps,
            change,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Small deterministic generator (xorshift), so the tests need no dependency.
    struct Rng(u64);

    impl Rng {
        fn uniform(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
    }

    fn dense(m: &PentadiagonalMatrix) -> Vec<Vec<f64>> {
        let n = m.len();
        let mut a = vec![vec![0.0; n]; n];
        for i in 0..n {
            let diagonals = [m.a[i], m.b[i], m.c[i], m.d[i], m.e[i]];
            for (offset, coef) in diagonals.into_iter().enumerate() {
                a[i][(i + n + offset - 2) % n] += coef;
            }
        }
        a
    }

    /// Gaussian elimination with full-matrix partial pivoting, for two right-hand sides:
    /// the reference.
    fn dense_solve(mut a: Vec<Vec<f64>>, mut f: [Vec<f64>; 2]) -> [Vec<f64>; 2] {
        let n = a.len();
        for j in 0..n {
            let p = (j..n)
                .max_by(|&r, &s| a[r][j].abs().total_cmp(&a[s][j].abs()))
                .unwrap();
            a.swap(j, p);
            for g in f.iter_mut() {
                g.swap(j, p);
            }
            let (top, rest) = a.split_at_mut(j + 1);
            let pivot_row = &top[j];
            for (r, row) in rest.iter_mut().enumerate() {
                let l = row[j] / pivot_row[j];
                if l != 0.0 {
                    for c in j..n {
                        row[c] -= l * pivot_row[c];
                    }
                    for g in f.iter_mut() {
                        g[j + 1 + r] -= l * g[j];
                    }
                }
            }
        }
        for g in f.iter_mut() {
            for j in (0..n).rev() {
                let s: f64 = (j + 1..n).map(|c| a[j][c] * g[c]).sum();
                g[j] = (g[j] - s) / a[j][j];
            }
        }
        f
    }

    fn random_matrix(rng: &mut Rng, n: usize, dominant: bool) -> PentadiagonalMatrix {
        let mut m = PentadiagonalMatrix::zeros(n);
        for i in 0..n {
            m.a[i] = rng.uniform();
            m.b[i] = rng.uniform();
            m.d[i] = rng.uniform();
            m.e[i] = rng.uniform();
            let off = m.a[i].abs() + m.b[i].abs() + m.d[i].abs() + m.e[i].abs();
            m.c[i] = if dominant {
                (1.0 + 0.5 * rng.uniform().abs()) * off + 1e-3
            } else {
                rng.uniform()
            };
        }
        m
    }

    /// A discrete biharmonic with random positive weights plus a small shift, advection
    /// and an indefinite diagonal perturbation: far from diagonally dominant (like the
    /// scheme's k- and x-systems), regular, with a pivot order that needs interchanges.
    fn biharmonic_like(rng: &mut Rng, n: usize) -> PentadiagonalMatrix {
        let w: Vec<f64> = (0..n).map(|_| 1.0 + 0.5 * rng.uniform()).collect();
        let mass: Vec<f64> = (0..n).map(|_| 1.0 + 0.5 * rng.uniform()).collect();
        let mut m = PentadiagonalMatrix::zeros(n);
        for i in 0..n {
            let (im2, im1, ip1) = ((i + n - 2) % n, (i + n - 1) % n, (i + 1) % n);
            m.e[i] = w[i] * mass[ip1] * w[ip1];
            m.a[i] = w[im1] * mass[im1] * w[im2];
            m.d[i] = -(w[i] * mass[ip1] * (w[i] + w[ip1]) + mass[i] * w[i] * (w[i] + w[im1]));
            m.b[i] = -(w[im1] * mass[im1] * (w[im1] + w[im2]) + mass[i] * w[im1] * (w[im1] + w[i]));
            m.c[i] = w[i] * w[i] * mass[ip1]
                + mass[i] * (w[i] + w[im1]).powi(2)
                + w[im1] * w[im1] * mass[im1];
            let adv = 0.3 * rng.uniform();
            m.b[i] += adv;
            m.d[i] -= adv;
            m.c[i] += 0.05 + 0.5 * rng.uniform();
        }
        m
    }

    fn check_against_dense(m: &PentadiagonalMatrix, tol: f64) {
        let n = m.len();
        let xs: Vec<f64> = (0..n).map(|i| (0.37 * i as f64).sin() + 0.5).collect();
        let ys: Vec<f64> = (0..n).map(|i| (i % 7) as f64 - 3.0).collect();
        let (mut fx, mut fy) = (vec![0.0; n], vec![0.0; n]);
        m.mul_vec(&xs, &mut fx);
        m.mul_vec(&ys, &mut fy);
        let [rx, ry] = dense_solve(dense(m), [fx.clone(), fy.clone()]);
        let mut solver = CyclicPentadiagonal::new(n);
        let (mut u, mut v) = (fx.clone(), fy.clone());
        solver.solve2(m, &mut u, &mut v).unwrap();
        let mut single = fx;
        solver.solve(m, &mut single).unwrap();
        let scale = |r: &[f64]| r.iter().fold(1.0_f64, |s, v| s.max(v.abs()));
        let (sx, sy) = (scale(&rx), scale(&ry));
        for i in 0..n {
            assert!(
                (u[i] - rx[i]).abs() <= tol * sx,
                "n={n} i={i}: {} vs {}",
                u[i],
                rx[i]
            );
            assert!(
                (v[i] - ry[i]).abs() <= tol * sy,
                "n={n} i={i}: {} vs {}",
                v[i],
                ry[i]
            );
            assert_eq!(
                single[i], u[i],
                "one and two right-hand sides must agree bit for bit"
            );
        }
    }

    #[test]
    fn matches_a_dense_solve_on_diagonally_dominant_systems() {
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        for n in [4, 5, 6, 7, 8, 9, 10, 13, 50, 200, 1000] {
            // Dominance keeps the condition number O(1): agreement to round-off.
            check_against_dense(&random_matrix(&mut rng, n, true), 1e-13);
        }
    }

    #[test]
    fn matches_a_dense_solve_on_non_dominant_regular_systems() {
        let mut rng = Rng(0x2545_F491_4F6C_DD1D);
        for n in [4, 5, 6, 7, 8, 9, 12, 31, 100, 500, 1000] {
            // Condition numbers up to 4e4 here (numpy on the same matrices): 1e-10 is
            // ~25 × cond · ε, room for the round-off of either solver.
            check_against_dense(&biharmonic_like(&mut rng, n), 1e-10);
        }
        for n in [5, 6, 7, 10, 20] {
            // Fully random coefficients with a random-sign diagonal: small sizes only,
            // since random banded matrices become exponentially ill-conditioned with n.
            let m = random_matrix(&mut rng, n, false);
            check_against_dense(&m, 1e-9);
        }
    }

    #[test]
    fn interchanges_rows_where_the_diagonal_vanishes() {
        // Zero diagonal everywhere: without pivoting the first step divides by zero.
        let n = 9;
        let mut m = PentadiagonalMatrix::zeros(n);
        for i in 0..n {
            m.a[i] = 1.0;
            m.b[i] = 3.0 + i as f64 * 0.1;
            m.d[i] = -2.0;
            m.e[i] = 0.5;
        }
        check_against_dense(&m, 1e-12);
    }

    #[test]
    fn reports_a_singular_system() {
        // Zero row sums: constants are in the kernel.
        let n = 12;
        let mut m = PentadiagonalMatrix::zeros(n);
        m.a.fill(1.0);
        m.b.fill(-4.0);
        m.c.fill(6.0);
        m.d.fill(-4.0);
        m.e.fill(1.0);
        let mut u = vec![1.0; n];
        let solved = CyclicPentadiagonal::new(n).solve(&m, &mut u);
        assert!(solved.is_err() || u.iter().any(|x| !x.is_finite() || x.abs() > 1e12));
        let mut zero = PentadiagonalMatrix::zeros(n);
        zero.c.fill(1.0);
        zero.c[0] = 0.0;
        let mut u = vec![1.0; n];
        assert_eq!(
            CyclicPentadiagonal::new(n).solve(&zero, &mut u),
            Err(SingularPivot { row: 0 })
        );
    }

    #[test]
    fn gauss_seidel_converges_to_the_direct_solution() {
        let mut rng = Rng(7);
        let n = 60;
        let m = random_matrix(&mut rng, n, true);
        let f: Vec<f64> = (0..n).map(|i| (i as f64).cos()).collect();
        let mut direct = f.clone();
        CyclicPentadiagonal::new(n).solve(&m, &mut direct).unwrap();
        let mut u = vec![0.0; n];
        let gs = GaussSeidel {
            tol: 1e-14,
            max_sweeps: 10_000,
        };
        let sweeps = gs.solve(&m, &f, &mut u).unwrap();
        assert!(sweeps > 1);
        // Dominance ratio ≥ 1.0: the error contracts at least as fast as the increments.
        for i in 0..n {
            assert!((u[i] - direct[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn gauss_seidel_reports_non_convergence_and_zero_diagonals() {
        let n = 10;
        let mut m = PentadiagonalMatrix::zeros(n);
        m.c.fill(1.0);
        m.b.fill(-2.0);
        let f = vec![1.0; n];
        let mut u = vec![0.0; n];
        let gs = GaussSeidel {
            tol: 1e-10,
            max_sweeps: 50,
        };
        assert!(matches!(
            gs.solve(&m, &f, &mut u),
            Err(GaussSeidelFailure::NotConverged { .. })
        ));
        m.c[3] = 0.0;
        assert_eq!(
            gs.solve(&m, &f, &mut u),
            Err(GaussSeidelFailure::ZeroDiagonal(SingularPivot { row: 3 }))
        );
    }
}
