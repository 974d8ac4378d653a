//! The papers' error norms and the experimental order of convergence.
//!
//! The norms sum over the time levels `m = 1..M` of a run; the accumulators take one
//! level at a time so that a run need not keep every state.

/// Discrete `L2(0, T; L2)` norm of a nodal error, (4.5), (4.12), (4.13):
/// `sqrt(Σ_m Δt Σ_i e_i² (h_i + h_{i+1})/2)`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NodalErrorNorm {
    sum: f64,
}

impl NodalErrorNorm {
    /// Adds one time level: nodal errors `e` and segment lengths `h` (segment `i` joins
    /// node `i−1` to node `i`) of the last linear system of that step (NOTES item 8).
    /// Lengths beyond `e.len()` are ignored.
    ///
    /// # Panics
    ///
    /// If `h` is shorter than `e`.
    pub fn add(&mut self, dt: f64, e: &[f64], h: &[f64]) {
        let n = e.len();
        let level: f64 = (0..n)
            .map(|i| e[i] * e[i] * 0.5 * (h[i] + h[(i + 1) % n]))
            .sum();
        self.sum += dt * level;
    }

    /// The norm so far.
    pub fn value(&self) -> f64 {
        self.sum.sqrt()
    }
}

/// Discrete `L2(0, T)` norm of a scalar error, (4.6): `sqrt(Σ_m e_m² Δt)`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ScalarErrorNorm {
    sum: f64,
}

impl ScalarErrorNorm {
    /// Adds one time level.
    pub fn add(&mut self, dt: f64, e: f64) {
        self.sum += e * e * dt;
    }

    /// The norm so far.
    pub fn value(&self) -> f64 {
        self.sum.sqrt()
    }
}

/// Experimental order of convergence (4.9) between a run and one with half the step.
pub fn eoc(coarse: f64, fine: f64) -> f64 {
    (coarse / fine).log2()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nodal_norm_of_a_unit_error_is_sqrt_of_length_times_time() {
        let mut norm = NodalErrorNorm::default();
        for _ in 0..4 {
            norm.add(0.25, &[1.0; 5], &[2.0; 5]);
        }
        assert!((norm.value() - 10f64.sqrt()).abs() < 1e-15);
        assert_eq!(eoc(4.0, 1.0), 2.0);
    }
}
