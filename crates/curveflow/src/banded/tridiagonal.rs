//! Cyclic tridiagonal systems by the Sherman–Morrison reduction to one Thomas sweep.

use super::SingularPivot;

/// Solves `lower[i] u[i-1] + diag[i] u[i] + upper[i] u[i+1] = rhs[i]` with cyclic indices,
/// for two right-hand sides at once (the x and y coordinates share one matrix).
///
/// The corner entries are moved into a rank-one update (Numerical Recipes §2.7); the
/// tridiagonal part, the two right-hand sides and the update vector go through a single
/// forward and a single backward sweep, so the matrix is eliminated once.
#[derive(Debug, Clone)]
pub struct CyclicTridiagonal {
    /// Modified upper coefficients of the forward sweep.
    c: Vec<f64>,
    /// The rank-one update vector, solved alongside the right-hand sides.
    z: Vec<f64>,
}

impl CyclicTridiagonal {
    /// Workspace for systems of `n >= 3` unknowns.
    pub fn new(n: usize) -> Self {
        assert!(n >= 3, "a cyclic tridiagonal system needs at least 3 unknowns");
        Self {
            c: vec![0.0; n],
            z: vec![0.0; n],
        }
    }

    /// Number of unknowns.
    pub fn len(&self) -> usize {
        self.c.len()
    }

    /// Always false (a system has at least three unknowns).
    pub fn is_empty(&self) -> bool {
        self.c.is_empty()
    }

    /// Solves in place: `u` and `v` hold the right-hand sides on entry and the solutions
    /// on return. The coefficient slices are read only.
    pub fn solve2(
        &mut self,
        lower: &[f64],
        diag: &[f64],
        upper: &[f64],
        u: &mut [f64],
        v: &mut [f64],
    ) -> Result<(), SingularPivot> {
        let n = self.c.len();
        debug_assert!(lower.len() == n && diag.len() == n && upper.len() == n);
        debug_assert!(u.len() == n && v.len() == n);
        let (alpha, beta) = (upper[n - 1], lower[0]);
        let gamma = -diag[0];
        let (c, z) = (&mut self.c, &mut self.z);

        // Forward sweep over T = A - w wᵀ-type correction: diag[0] - γ and diag[n-1] - αβ/γ.
        let mut pivot = diag[0] - gamma;
        if pivot == 0.0 || !pivot.is_finite() {
            return Err(SingularPivot { row: 0 });
        }
        let mut inv = 1.0 / pivot;
        c[0] = upper[0] * inv;
        u[0] *= inv;
        v[0] *= inv;
        z[0] = gamma * inv;
        for i in 1..n {
            let d = if i == n - 1 {
                diag[i] - alpha * beta / gamma
            } else {
                diag[i]
            };
            pivot = d - lower[i] * c[i - 1];
            if pivot == 0.0 || !pivot.is_finite() {
                return Err(SingularPivot { row: i });
            }
            inv = 1.0 / pivot;
            c[i] = upper[i] * inv;
            u[i] = (u[i] - lower[i] * u[i - 1]) * inv;
            v[i] = (v[i] - lower[i] * v[i - 1]) * inv;
            let zi = if i == n - 1 { alpha } else { 0.0 };
            z[i] = (zi - lower[i] * z[i - 1]) * inv;
        }
        for i in (0..n - 1).rev() {
            u[i] -= c[i] * u[i + 1];
            v[i] -= c[i] * v[i + 1];
            z[i] -= c[i] * z[i + 1];
        }

        // u - (wᵀu / (1 + wᵀz)) z with w = (1, 0, …, 0, β/γ).
        let ratio = beta / gamma;
        let denom = 1.0 + z[0] + ratio * z[n - 1];
        if denom == 0.0 || !denom.is_finite() {
            return Err(SingularPivot { row: n - 1 });
        }
        let fu = (u[0] + ratio * u[n - 1]) / denom;
        let fv = (v[0] + ratio * v[n - 1]) / denom;
        for i in 0..n {
            u[i] -= fu * z[i];
            v[i] -= fv * z[i];
        }
        Ok(())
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
        for n in [3, 4, 7, 100] {
            let lower: Vec<f64> = (0..n).map(|i| -1.0 - 0.1 * (i as f64).sin()).collect();
            let upper: Vec<f64> = (0..n).map(|i| -0.7 + 0.2 * (i as f64).cos()).collect();
            let diag: Vec<f64> = (0..n).map(|i| 3.0 + (i % 3) as f64).collect();
            let xs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
            let ys: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
            let mut u = apply(&lower, &diag, &upper, &xs);
            let mut v = apply(&lower, &diag, &upper, &ys);
            let mut solver = CyclicTridiagonal::new(n);
            solver.solve2(&lower, &diag, &upper, &mut u, &mut v).unwrap();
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
        assert!(r.is_err() || u.iter().any(|x| !x.is_finite() || x.abs() > 1e12));
    }
}
