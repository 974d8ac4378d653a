//! Tangential velocity α: how nodes slide along the curve without changing its shape.

use crate::error::{Error, Result};
use crate::numeric;

/// Weights of the Mikula–Ševčovič tangential velocity, paper 2 (4.1):
/// `∂s α = ε1 (kβ − ⟨kβ⟩) + ω (L/g − 1) + ε2 ∂s² ln g`, `ω = κ1 + κ2 ⟨kβ⟩`,
/// with β the *inner* normal velocity of that paper.
///
/// Paper 1's α (1.3) with relaxation ω is `ε1 = 1, κ1 = ω, κ2 = 0, ε2 = 0`, and with
/// its outer-normal β the sign of the kβ terms flips (NOTES item 2); [`tangential_velocity`]
/// takes the inner-normal velocity so that one formula serves both flows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Redistribution {
    /// Weight of the relative-local-length term (1 keeps g/L constant when ω = 0).
    pub eps1: f64,
    /// Constant part of the asymptotically uniform relaxation ω.
    pub kappa1: f64,
    /// Part of ω proportional to ⟨kβ⟩.
    pub kappa2: f64,
    /// Weight of the locally diffusive term.
    pub eps2: f64,
}

impl Redistribution {
    /// No tangential velocity: every weight zero.
    pub const NONE: Self = Self {
        eps1: 0.0,
        kappa1: 0.0,
        kappa2: 0.0,
        eps2: 0.0,
    };

    /// Paper 1's tangential velocity (1.3) with relaxation `omega` (0 preserves relative local length).
    pub fn with_relaxation(omega: f64) -> Self {
        Self {
            eps1: 1.0,
            kappa1: omega,
            kappa2: 0.0,
            eps2: 0.0,
        }
    }

    /// Rejects negative or non-finite weights.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in [
            ("eps1", self.eps1),
            ("kappa1", self.kappa1),
            ("kappa2", self.kappa2),
            ("eps2", self.eps2),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(Error::InvalidParameter {
                    name,
                    value,
                    allowed: "redistribution weights must be finite and >= 0",
                });
            }
        }
        Ok(())
    }
}

/// The tangential velocity of a run.
#[derive(Debug, Clone, PartialEq)]
pub enum TangentialVelocity {
    /// α = 0: nodes move along the normal only.
    None,
    /// Fixed per-node values (a constant is a vector of equal values).
    Prescribed(Vec<f64>),
    /// Computed every evaluation from the curve (Mikula–Ševčovič).
    Redistribution(Redistribution),
    /// The Mikula–Ševčovič velocity with its largest speed bounded (the constant that makes
    /// the largest `|α|` least taken off, the rest clamped): `(weights, limit)`, `limit > 0`
    /// in lengths per unit time.
    Bounded(Redistribution, f64),
}

impl TangentialVelocity {
    /// Rejects prescribed values that are not one finite number per node and invalid weights.
    pub fn validate(&self, n: usize) -> Result<()> {
        match self {
            Self::None => Ok(()),
            Self::Prescribed(alpha) => {
                if alpha.len() != n {
                    return Err(Error::WrongNodeCount {
                        name: "prescribed tangential velocity",
                        got: alpha.len(),
                        n,
                    });
                }
                match alpha.iter().find(|a| !a.is_finite()) {
                    Some(&value) => Err(Error::InvalidParameter {
                        name: "alpha",
                        value,
                        allowed: "prescribed tangential velocities must be finite",
                    }),
                    None => Ok(()),
                }
            }
            Self::Redistribution(w) => w.validate(),
            Self::Bounded(w, limit) => {
                w.validate()?;
                if limit.is_nan() || *limit <= 0.0 {
                    return Err(Error::InvalidParameter {
                        name: "max_speed",
                        value: *limit,
                        allowed: "the bound of a tangential velocity must be > 0",
                    });
                }
                Ok(())
            }
        }
    }
}

impl TangentialVelocity {
    /// The same tangential velocity for the curve traversed backwards (see
    /// `Curve::reversed`): per-node values follow their nodes and change sign, because the
    /// unit tangent reverses.
    pub fn reversed(self) -> Self {
        match self {
            Self::Prescribed(alpha) => {
                let n = alpha.len();
                Self::Prescribed((0..n).map(|i| -alpha[(n - i) % n]).collect())
            }
            other => other,
        }
    }
}

/// Per-segment inputs of [`tangential_velocity`]; segment `i` joins node `i-1` to node `i`.
///
/// The curvature and the normal velocity enter only as the product `r_i k_i β_i`, so the
/// flows store that one array rather than `k` and `β` apart (less to write and read back).
pub struct SegmentData<'a> {
    /// Segment (finite-volume) lengths `r_i`.
    pub len: &'a [f64],
    /// `r_i k_i β_i`: length, curvature and inner-normal velocity of the segment.
    pub rkb: &'a [f64],
    /// `η_i = ln r_i` for the locally diffusive term; only read when `eps2 > 0`.
    pub eta: &'a [f64],
}

/// The averages over the curve that the tangential velocity (4.1) and paper 2's length
/// equation (4.4) share: `L = Σ r_i`, `⟨kβ⟩ = Σ r_i k_i β_i / L`, `ω = κ1 + κ2 ⟨kβ⟩` and
/// the uniform length `L/n`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Averages {
    /// Total length `L`.
    pub length: f64,
    /// `⟨kβ⟩`.
    pub mean_kb: f64,
    /// Relaxation `ω = κ1 + κ2 ⟨kβ⟩`.
    pub omega: f64,
    /// `L / n`.
    pub mean_len: f64,
}

impl Averages {
    /// The averages of `s` for the weights `w`, in one pass; NaN for no segments.
    ///
    /// # Panics
    ///
    /// If `s.rkb` is shorter than `s.len`.
    pub fn of(w: &Redistribution, s: &SegmentData<'_>) -> Self {
        let n = s.len.len();
        let (r, rkb) = (&s.len[..n], &s.rkb[..n]);
        let [length, rkb] = numeric::sums(n, |i| [r[i], rkb[i]]);
        Self::from_sums(w, n, length, rkb)
    }

    /// The averages from `L = Σ r_i` and `Σ r_i k_i β_i` over `n` segments, for a caller
    /// that has the sums from a pass of its own (paper 2 takes them while computing β).
    pub fn from_sums(w: &Redistribution, n: usize, length: f64, rkb: f64) -> Self {
        let mean_kb = rkb / length;
        Self {
            length,
            mean_kb,
            omega: w.kappa1 + w.kappa2 * mean_kb,
            mean_len: length / n as f64,
        }
    }

    /// `α_i − α_{i−1}` of (4.1) without the locally diffusive term, from `r_i` and
    /// `r_i k_i β_i`: `ε1 (r_i k_i β_i − r_i ⟨kβ⟩) + ω (L/n − r_i)`.
    #[inline(always)]
    pub fn increment(&self, w: &Redistribution, r: f64, rkb: f64) -> f64 {
        w.eps1 * (rkb - r * self.mean_kb) + self.omega * (self.mean_len - r)
    }
}

/// Discrete (4.1) of paper 2 (and (2.2) of paper 1 with the sign of NOTES item 2):
/// `α_0 = 0`, `α_i = α_{i-1} + ε1 (r_i k_i β_i − r_i ⟨kβ⟩) + ω (L/n − r_i)
/// + ε2 ((η_{i+1} − η_i)/q_i − (η_i − η_{i-1})/q_{i-1})`, `q_i = (r_i + r_{i+1})/2`,
/// with the averages `a` of [`Averages::of`].
///
/// The increments sum to zero over the curve, so the cumulative sum closes up at node n.
///
/// # Panics
///
/// If there are no segments, or `s.rkb` or `alpha` (and `s.eta` when `eps2 ≠ 0`) is
/// shorter than `s.len`.
pub fn tangential_velocity(
    w: &Redistribution,
    s: &SegmentData<'_>,
    a: &Averages,
    alpha: &mut [f64],
) {
    let n = s.len.len();
    let (r, rkb, alpha) = (&s.len[..n], &s.rkb[..n], &mut alpha[..n]);
    // A block at a time, the increments first (independent, so the loop vectorises), then
    // their running sum while the block is in the first-level cache.
    let eta = s.eta;
    alpha[0] = 0.0;
    let mut carry = 0.0;
    for start in (0..n).step_by(numeric::PREFIX_BLOCK) {
        let end = (start + numeric::PREFIX_BLOCK).min(n);
        let first = start.max(1);
        for i in first..end {
            alpha[i] = a.increment(w, r[i], rkb[i]);
        }
        if w.eps2 != 0.0 {
            for i in first..end {
                let ip1 = if i + 1 == n { 0 } else { i + 1 };
                let q_right = 0.5 * (r[i] + r[ip1]);
                let q_left = 0.5 * (r[i - 1] + r[i]);
                alpha[i] +=
                    w.eps2 * ((eta[ip1] - eta[i]) / q_right - (eta[i] - eta[i - 1]) / q_left);
            }
        }
        carry = numeric::prefix_sum(carry, &mut alpha[start..end]);
    }
}

/// Bounds `|α|` by `limit`: first the constant that makes the largest `|α|` least is taken
/// off (a constant α slides every node alike, which leaves the polygon as it is), then what
/// still exceeds `limit` is clamped.
///
/// Why: the schemes take `α ∂s r` implicitly, and backward Euler on an advection whose nodes
/// travel many segments per step damps the curve like a curvature term of weight about
/// `α² Δt / 2`. The running sum of (4.1) grows with the curve's total turning and length (a
/// region force of either sign along a long winding contour gives 15–30 lengths per unit
/// time where the normal speed is 2), and that damping then shrinks lobes the force is
/// pushing out. Bounded by about one node spacing per step, the damping stays of the order
/// of the curvature term, and the nodes still slide the way (4.1) asks, only slower there.
pub fn bound_speed(alpha: &mut [f64], limit: f64) {
    let (lo, hi) = alpha
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &a| {
            (lo.min(a), hi.max(a))
        });
    let mid = 0.5 * (lo + hi);
    for a in alpha.iter_mut() {
        *a = (*a - mid).clamp(-limit, limit);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_spacing_with_constant_curvature_gives_no_tangential_motion() {
        let n = 8;
        let (len, rkb) = (vec![0.5; n], vec![0.5 * 2.0 * -3.0; n]);
        let eta: Vec<f64> = len.iter().map(|r: &f64| r.ln()).collect();
        let mut alpha = vec![1.0; n];
        let w = Redistribution {
            eps1: 1.0,
            kappa1: 3.0,
            kappa2: 1.0,
            eps2: 1.0,
        };
        let s = SegmentData {
            len: &len,
            rkb: &rkb,
            eta: &eta,
        };
        tangential_velocity(&w, &s, &Averages::of(&w, &s), &mut alpha);
        assert!(alpha.iter().all(|a| a.abs() < 1e-15));
    }

    #[test]
    fn blocked_running_sum_matches_the_definition_across_blocks() {
        // Three blocks, the last one short, all four weights; the reference adds one
        // increment after the other.
        let n = 2 * numeric::PREFIX_BLOCK + 37;
        let len: Vec<f64> = (0..n)
            .map(|i| 1.0 + 0.5 * (i as f64 * 0.01).sin())
            .collect();
        let rkb: Vec<f64> = (0..n).map(|i| (i as f64 * 0.003).cos()).collect();
        let eta: Vec<f64> = len.iter().map(|r| r.ln()).collect();
        let w = Redistribution {
            eps1: 1.0,
            kappa1: 2.0,
            kappa2: 0.5,
            eps2: 0.3,
        };
        let s = SegmentData {
            len: &len,
            rkb: &rkb,
            eta: &eta,
        };
        let a = Averages::of(&w, &s);
        let mut alpha = vec![f64::NAN; n];
        tangential_velocity(&w, &s, &a, &mut alpha);
        let q = |i: usize| 0.5 * (len[i] + len[(i + 1) % n]);
        let mut expected = vec![0.0; n];
        for i in 1..n {
            let next = (i + 1) % n;
            let diffusion = (eta[next] - eta[i]) / q(i) - (eta[i] - eta[i - 1]) / q(i - 1);
            expected[i] = expected[i - 1] + a.increment(&w, len[i], rkb[i]) + w.eps2 * diffusion;
        }
        let scale = expected.iter().fold(0.0_f64, |m, e| m.max(e.abs()));
        assert!(scale > 1.0, "{scale}");
        for i in 0..n {
            let error = (alpha[i] - expected[i]).abs();
            assert!(error <= 1e-13 * scale, "i = {i}: {error:e} of {scale}");
        }
    }

    #[test]
    fn relaxation_pulls_nodes_towards_long_segments() {
        // Segment 1 is long: node 1 must move backwards (α_1 < 0) to shorten it.
        let len = [1.0, 3.0, 1.0, 1.0];
        let zeros = [0.0; 4];
        let mut alpha = [0.0; 4];
        let s = SegmentData {
            len: &len,
            rkb: &zeros,
            eta: &zeros,
        };
        let w = Redistribution::with_relaxation(1.0);
        tangential_velocity(&w, &s, &Averages::of(&w, &s), &mut alpha);
        assert_eq!(alpha, [0.0, -1.5, -1.0, -0.5]);
    }

    #[test]
    fn a_bound_takes_off_the_midrange_then_clamps() {
        // α from 0 to 30: the midrange 15 is a rigid slide, taken off; of what is left,
        // ±15 exceed the bound 12 and are clamped, ±5 are kept.
        let mut alpha = [0.0, 10.0, 30.0, 20.0];
        bound_speed(&mut alpha, 12.0);
        assert_eq!(alpha, [-12.0, -5.0, 12.0, 5.0]);
        let mut within = [1.0, 3.0];
        bound_speed(&mut within, 12.0);
        assert_eq!(within, [-1.0, 1.0]);
        let weights = Redistribution::with_relaxation(1.0);
        for limit in [0.0, -1.0, f64::NAN] {
            assert!(TangentialVelocity::Bounded(weights, limit)
                .validate(4)
                .is_err());
        }
        assert!(TangentialVelocity::Bounded(weights, 2.0)
            .validate(4)
            .is_ok());
    }

    #[test]
    fn rejects_negative_weights() {
        let w = Redistribution {
            eps1: 1.0,
            kappa1: -1.0,
            kappa2: 0.0,
            eps2: 0.0,
        };
        assert!(matches!(
            w.validate(),
            Err(Error::InvalidParameter { name: "kappa1", .. })
        ));
    }
}
