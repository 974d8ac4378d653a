//! Cyclic block-tridiagonal systems with 3×3 blocks: the Newton systems of the
//! structure-preserving surface-diffusion scheme, whose unknowns per node are the two
//! coordinates and the curvature.
//!
//! The last block row and column form a border (they carry the cyclic corners). The
//! first `n − 1` block rows are eliminated in order, each diagonal block factored with
//! partial pivoting inside it, while the border row is eliminated alongside and ends as a
//! 3×3 Schur complement. Ordering the border last keeps every intermediate matrix a
//! leading principal block of the cyclic matrix itself: for the saddle-point systems of
//! the scheme those are regular whenever the whole matrix is (their symmetric part,
//! after scaling, is a principal part of a graph Laplacian, positive definite), which a
//! Sherman–Morrison reduction, whose modified tridiagonal part can be singular on its
//! own, does not guarantee. The border fills one block column and one block row; that is
//! all the fill, and the cost stays linear.

use super::SingularPivot;

/// A 3×3 block, row-major: `block[r][c]`.
pub type Block3 = [[f64; 3]; 3];

/// Block row `i` of a cyclic block-tridiagonal matrix: its part is
/// `lower u[i−1] + diag u[i] + upper u[i+1]`, indices mod n.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlockRow {
    /// Coefficients of `u[i−1]`.
    pub lower: Block3,
    /// Coefficients of `u[i]`.
    pub diag: Block3,
    /// Coefficients of `u[i+1]`.
    pub upper: Block3,
}

/// Solves `Σ_j A_ij u_j = rhs_i` for a cyclic block-tridiagonal `A` with 3×3 blocks.
///
/// The matrix is never stored: [`CyclicBlockTridiagonal::solve`] asks a closure for each
/// block row once, when the elimination reaches it, so that a scheme can assemble its
/// Jacobian in the same pass. The workspace (two blocks and one vector per node) is sized
/// once, so a solve allocates nothing.
#[derive(Debug, Clone)]
pub struct CyclicBlockTridiagonal {
    /// `S_i⁻¹ upper_i`: the eliminated coupling to the next unknown.
    next: Vec<Block3>,
    /// `S_i⁻¹ W_i`: the eliminated coupling to the border unknown.
    border: Vec<Block3>,
    /// The forward-eliminated right-hand side, then the solution.
    y: Vec<[f64; 3]>,
}

impl CyclicBlockTridiagonal {
    /// Workspace for systems of `n >= 3` block unknowns.
    ///
    /// # Panics
    ///
    /// If `n < 3` (with fewer blocks a neighbour below and above coincide).
    ///
    /// # Errors
    ///
    /// [`Error::OutOfMemory`](crate::Error::OutOfMemory) when the workspace cannot be had.
    pub fn new(n: usize) -> crate::Result<Self> {
        assert!(
            n >= 3,
            "a cyclic block-tridiagonal system needs at least 3 blocks"
        );
        Ok(Self {
            next: crate::workspace::filled(n, [[0.0; 3]; 3])?,
            border: crate::workspace::filled(n, [[0.0; 3]; 3])?,
            y: crate::workspace::filled(n, [0.0; 3])?,
        })
    }

    /// Number of block unknowns.
    pub fn len(&self) -> usize {
        self.y.len()
    }

    /// Always false (a system has at least three blocks).
    pub fn is_empty(&self) -> bool {
        self.y.is_empty()
    }

    /// Solves in place: `rhs` holds the right-hand side and returns the solution.
    /// `rows(i)` is called once for each block row, row `n − 1` (the border) first and then
    /// `0, 1, …, n − 2`.
    ///
    /// # Errors
    ///
    /// [`SingularPivot`] with the scalar row (`3 i + r`) where a pivot vanished or became
    /// non-finite: an exactly singular matrix, or a non-finite entry. A nearly singular one
    /// returns a solution of lost digits, as any direct solver.
    ///
    /// # Panics
    ///
    /// If `rhs` is not of the solver's order.
    pub fn solve(
        &mut self,
        mut rows: impl FnMut(usize) -> BlockRow,
        rhs: &mut [[f64; 3]],
    ) -> Result<(), SingularPivot> {
        let n = self.y.len();
        assert_eq!(rhs.len(), n, "sizes differ");
        let m = n - 1;
        let (next, border, y) = (&mut self.next[..n], &mut self.border[..n], &mut self.y[..n]);
        let last = rows(m);
        // The border row's coupling to the column about to be eliminated, its Schur
        // complement and its right-hand side.
        let mut coupling = last.upper;
        let mut schur = last.diag;
        let mut border_rhs = rhs[m];
        for i in 0..m {
            let row = rows(i);
            let (s, w, b) = if i == 0 {
                (row.diag, row.lower, rhs[0])
            } else {
                let l = row.lower;
                (
                    sub(row.diag, mul(l, next[i - 1])),
                    neg(mul(l, border[i - 1])),
                    sub_vec(rhs[i], mul_vec(l, y[i - 1])),
                )
            };
            let (w, u) = if i == m - 1 {
                (add(w, row.upper), [[0.0; 3]; 3])
            } else {
                (w, row.upper)
            };
            let lu = Lu3::factor(s).map_err(|r| SingularPivot { row: 3 * i + r })?;
            next[i] = lu.solve_block(u);
            border[i] = lu.solve_block(w);
            y[i] = lu.solve(b);
            schur = sub(schur, mul(coupling, border[i]));
            border_rhs = sub_vec(border_rhs, mul_vec(coupling, y[i]));
            coupling = neg(mul(coupling, next[i]));
            if i + 2 == m {
                coupling = add(coupling, last.lower);
            }
        }
        let lu = Lu3::factor(schur).map_err(|r| SingularPivot { row: 3 * m + r })?;
        let xb = lu.solve(border_rhs);
        rhs[m] = xb;
        let mut after = [0.0; 3];
        for i in (0..m).rev() {
            let x = sub_vec(
                sub_vec(y[i], mul_vec(border[i], xb)),
                mul_vec(next[i], after),
            );
            if !x.iter().all(|v| v.is_finite()) {
                return Err(SingularPivot { row: 3 * i });
            }
            rhs[i] = x;
            after = x;
        }
        Ok(())
    }
}

/// LU factors of a 3×3 block with partial pivoting: `P A = L U`, `L` unit lower.
struct Lu3 {
    /// `L` below the diagonal and `U` above it, in pivoted row order.
    f: Block3,
    /// Reciprocals of `U`'s diagonal: a solve then multiplies, and the block row's seven
    /// right-hand sides share the factorisation's three divisions.
    inv: [f64; 3],
    /// Original row of each pivoted row.
    perm: [usize; 3],
}

impl Lu3 {
    /// Factors `a`; `Err(r)` with the column whose pivot vanished or is not finite.
    #[inline(always)]
    fn factor(mut a: Block3) -> Result<Self, usize> {
        let mut perm = [0, 1, 2];
        let mut inv = [0.0; 3];
        for k in 0..3 {
            let mut p = k;
            for r in k + 1..3 {
                if a[r][k].abs() > a[p][k].abs() {
                    p = r;
                }
            }
            a.swap(k, p);
            perm.swap(k, p);
            let pivot = a[k][k];
            if pivot == 0.0 || !pivot.is_finite() {
                return Err(k);
            }
            inv[k] = 1.0 / pivot;
            for r in k + 1..3 {
                let f = a[r][k] * inv[k];
                a[r][k] = f;
                for c in k + 1..3 {
                    a[r][c] -= f * a[k][c];
                }
            }
        }
        Ok(Self { f: a, inv, perm })
    }

    #[inline(always)]
    fn solve(&self, b: [f64; 3]) -> [f64; 3] {
        let (f, inv) = (&self.f, &self.inv);
        let z0 = b[self.perm[0]];
        let z1 = b[self.perm[1]] - f[1][0] * z0;
        let z2 = b[self.perm[2]] - f[2][0] * z0 - f[2][1] * z1;
        let x2 = z2 * inv[2];
        let x1 = (z1 - f[1][2] * x2) * inv[1];
        let x0 = (z0 - f[0][1] * x1 - f[0][2] * x2) * inv[0];
        [x0, x1, x2]
    }

    /// `A⁻¹ b` for the three columns of `b`.
    #[inline(always)]
    fn solve_block(&self, b: Block3) -> Block3 {
        let mut out = [[0.0; 3]; 3];
        for c in 0..3 {
            let x = self.solve([b[0][c], b[1][c], b[2][c]]);
            for r in 0..3 {
                out[r][c] = x[r];
            }
        }
        out
    }
}

#[inline(always)]
fn mul(a: Block3, b: Block3) -> Block3 {
    let mut out = [[0.0; 3]; 3];
    for r in 0..3 {
        for c in 0..3 {
            out[r][c] = a[r][0] * b[0][c] + a[r][1] * b[1][c] + a[r][2] * b[2][c];
        }
    }
    out
}

#[inline(always)]
fn mul_vec(a: Block3, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|r| a[r][0] * v[0] + a[r][1] * v[1] + a[r][2] * v[2])
}

#[inline(always)]
fn add(a: Block3, b: Block3) -> Block3 {
    [0, 1, 2].map(|r| [0, 1, 2].map(|c| a[r][c] + b[r][c]))
}

#[inline(always)]
fn sub(a: Block3, b: Block3) -> Block3 {
    [0, 1, 2].map(|r| [0, 1, 2].map(|c| a[r][c] - b[r][c]))
}

#[inline(always)]
fn neg(a: Block3) -> Block3 {
    a.map(|row| row.map(|v| -v))
}

#[inline(always)]
fn sub_vec(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A block row with entries of both signs, whose diagonal block may need pivoting
    /// (its (0, 0) entry is zero on every third row).
    fn row(i: usize, scale: f64) -> BlockRow {
        let t = i as f64;
        let entry = |r: usize, c: usize, shift: f64| ((r * 3 + c) as f64 + t * 0.7 + shift).sin();
        let mut diag = [0, 1, 2].map(|r| [0, 1, 2].map(|c| scale * entry(r, c, 0.3)));
        for (r, d) in diag.iter_mut().enumerate() {
            d[r] += 4.0 * scale;
        }
        if i % 3 == 0 {
            diag[0][0] = 0.0;
        }
        BlockRow {
            lower: [0, 1, 2].map(|r| [0, 1, 2].map(|c| entry(r, c, 1.1))),
            diag,
            upper: [0, 1, 2].map(|r| [0, 1, 2].map(|c| entry(r, c, 2.9))),
        }
    }

    fn dense(n: usize, scale: f64) -> Vec<Vec<f64>> {
        let mut a = vec![vec![0.0; 3 * n]; 3 * n];
        for i in 0..n {
            let b = row(i, scale);
            for (j, block) in [
                ((i + n - 1) % n, b.lower),
                (i, b.diag),
                ((i + 1) % n, b.upper),
            ] {
                for r in 0..3 {
                    for c in 0..3 {
                        a[3 * i + r][3 * j + c] += block[r][c];
                    }
                }
            }
        }
        a
    }

    /// Gaussian elimination with partial pivoting on the dense matrix.
    fn dense_solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
        let n = b.len();
        for k in 0..n {
            let p = (k..n)
                .max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))
                .unwrap();
            a.swap(k, p);
            b.swap(k, p);
            for r in k + 1..n {
                let f = a[r][k] / a[k][k];
                for c in k..n {
                    a[r][c] -= f * a[k][c];
                }
                b[r] -= f * b[k];
            }
        }
        let mut x = vec![0.0; n];
        for k in (0..n).rev() {
            let s: f64 = (k + 1..n).map(|c| a[k][c] * x[c]).sum();
            x[k] = (b[k] - s) / a[k][k];
        }
        x
    }

    #[test]
    fn agrees_with_a_dense_solve() {
        for n in [3, 4, 5, 8, 33] {
            for scale in [1.0, 0.3] {
                let b: Vec<f64> = (0..3 * n).map(|i| (i as f64 * 0.37).cos() + 0.1).collect();
                let expected = dense_solve(dense(n, scale), b.clone());
                let mut rhs: Vec<[f64; 3]> = b.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
                let mut solver = CyclicBlockTridiagonal::new(n).unwrap();
                let mut asked = Vec::new();
                solver
                    .solve(
                        |i| {
                            asked.push(i);
                            row(i, scale)
                        },
                        &mut rhs,
                    )
                    .unwrap();
                let mut order: Vec<usize> = vec![n - 1];
                order.extend(0..n - 1);
                assert_eq!(asked, order);
                let x: Vec<f64> = rhs.iter().flatten().copied().collect();
                let size = expected.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                // The weaker diagonal makes the matrix ill-conditioned (the two solutions
                // then differ by its condition times round-off), so there the test is the
                // residual, which a stable elimination keeps at round-off.
                let a = dense(n, scale);
                let norm = a
                    .iter()
                    .map(|r| r.iter().map(|v| v.abs()).sum::<f64>())
                    .fold(0.0, f64::max);
                for (i, row) in a.iter().enumerate() {
                    let residual: f64 = row.iter().zip(&x).map(|(a, x)| a * x).sum::<f64>() - b[i];
                    assert!(
                        residual.abs() <= 1e-13 * norm * size,
                        "n={n} scale={scale} row {i}: {residual:e}"
                    );
                    if scale == 1.0 {
                        assert!((x[i] - expected[i]).abs() <= 1e-12 * size, "n={n} i={i}");
                    }
                }
            }
        }
    }

    #[test]
    fn reports_a_singular_system() {
        // Every block row sums to zero over the unknowns' first components: constants
        // (1, 0, 0) at every node are in the kernel.
        let n = 6;
        let l = [[-1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]];
        let d = [[2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let mut rhs = vec![[1.0, 1.0, 1.0]; n];
        let r = CyclicBlockTridiagonal::new(n).unwrap().solve(
            |_| BlockRow {
                lower: l,
                diag: d,
                upper: l,
            },
            &mut rhs,
        );
        match r {
            Err(SingularPivot { row }) => assert_eq!(row, 3 * (n - 1)),
            Ok(()) => assert!(rhs.iter().flatten().any(|v| v.abs() > 1e12), "{rhs:?}"),
        }
    }
}
