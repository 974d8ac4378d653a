//! Cyclic tridiagonal systems: Sherman–Morrison reduction to a tridiagonal system, solved
//! by a twisted (two-sided) elimination.

use super::SingularPivot;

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
    /// Workspace for systems of `n >= 3` unknowns.
    pub fn new(n: usize) -> Self {
        assert!(
            n >= 3,
            "a cyclic tridiagonal system needs at least 3 unknowns"
        );
        Self {
            w: vec![0.0; n],
            z: vec![0.0; n],
        }
    }

    /// Number of unknowns.
    pub fn len(&self) -> usize {
        self.w.len()
    }

    /// Always false (a system has at least three unknowns).
    pub fn is_empty(&self) -> bool {
        self.w.is_empty()
    }

    /// Solves in place: `u` and `v` hold the right-hand sides on entry and the solutions
    /// on return. The coefficient slices are read only. A vanishing pivot shows as a
    /// non-finite solution and is reported with the first row where it appears.
    pub fn solve2(
        &mut self,
        lower: &[f64],
        diag: &[f64],
        upper: &[f64],
        u: &mut [f64],
        v: &mut [f64],
    ) -> Result<(), SingularPivot> {
        let n = self.w.len();
        let (w, z) = (&mut self.w[..n], &mut self.z[..n]);
        let (lower, diag, upper) = (&lower[..n], &diag[..n], &upper[..n]);
        let (u, v) = (&mut u[..n], &mut v[..n]);
        let (alpha, beta) = (upper[n - 1], lower[0]);
        let gamma = -diag[0];
        // T = A without its corners, with diag[0] − γ and diag[n−1] − αβ/γ, so that
        // A = T + (γ, 0, …, 0, α)ᵀ (1, 0, …, 0, β/γ).
        let d_first = diag[0] - gamma;
        let d_last = diag[n - 1] - alpha * beta / gamma;
        let mid = n / 2;

        // Forward from the top (rows 0..mid) and backward from the bottom (rows n−1..mid+1).
        let inv = 1.0 / d_first;
        w[0] = upper[0] * inv;
        u[0] *= inv;
        v[0] *= inv;
        z[0] = gamma * inv;
        let inv = 1.0 / d_last;
        w[n - 1] = lower[n - 1] * inv;
        u[n - 1] *= inv;
        v[n - 1] *= inv;
        z[n - 1] = alpha * inv;
        let bottom_rows = n - 1 - mid;
        for k in 1..mid {
            let i = k;
            let inv = 1.0 / (diag[i] - lower[i] * w[i - 1]);
            w[i] = upper[i] * inv;
            u[i] = (u[i] - lower[i] * u[i - 1]) * inv;
            v[i] = (v[i] - lower[i] * v[i - 1]) * inv;
            z[i] = flush(-lower[i] * z[i - 1] * inv);
            if k < bottom_rows {
                let j = n - 1 - k;
                let inv = 1.0 / (diag[j] - upper[j] * w[j + 1]);
                w[j] = lower[j] * inv;
                u[j] = (u[j] - upper[j] * u[j + 1]) * inv;
                v[j] = (v[j] - upper[j] * v[j + 1]) * inv;
                z[j] = flush(-upper[j] * z[j + 1] * inv);
            }
        }
        // The middle row meets both eliminations.
        let (a, c) = (lower[mid], upper[mid]);
        let pivot = diag[mid] - a * w[mid - 1] - c * w[mid + 1];
        u[mid] = (u[mid] - a * u[mid - 1] - c * u[mid + 1]) / pivot;
        v[mid] = (v[mid] - a * v[mid - 1] - c * v[mid + 1]) / pivot;
        z[mid] = (-a * z[mid - 1] - c * z[mid + 1]) / pivot;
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
        for n in [3, 4, 5, 6, 7, 100, 101] {
            let lower: Vec<f64> = (0..n).map(|i| -1.0 - 0.1 * (i as f64).sin()).collect();
            let upper: Vec<f64> = (0..n).map(|i| -0.7 + 0.2 * (i as f64).cos()).collect();
            let diag: Vec<f64> = (0..n).map(|i| 3.0 + (i % 3) as f64).collect();
            let xs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
            let ys: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
            let mut u = apply(&lower, &diag, &upper, &xs);
            let mut v = apply(&lower, &diag, &upper, &ys);
            let mut solver = CyclicTridiagonal::new(n);
            solver
                .solve2(&lower, &diag, &upper, &mut u, &mut v)
                .unwrap();
            for i in 0..n {
                assert!((u[i] - xs[i]).abs() < 1e-13, "n={n} i={i}");
                assert!((v[i] - ys[i]).abs() < 1e-12 * n as f64, "n={n} i={i}");
            }
        }
    }

    #[test]
    fn reports_a_singular_system() {
        // Zero row sums with zero diagonal excess: constants are in the kernel.
        let n = 5;
        let mut solver = CyclicTridiagonal::new(n);
        let (mut u, mut v) = (vec![1.0; n], vec![1.0; n]);
        let r = solver.solve2(&[-1.0; 5], &[2.0; 5], &[-1.0; 5], &mut u, &mut v);
        assert!(r.is_err() || u.iter().any(|x| x.abs() > 1e12), "{u:?}");
    }
}
