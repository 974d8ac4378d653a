//! A closed polygon, validated once at the boundary.

use crate::error::{Error, Result};
use crate::geometry;
use crate::workspace;

/// A closed plane curve given by its nodes; the last node connects back to the first.
///
/// x and y live in separate vectors because every kernel of the schemes sweeps one
/// coordinate at a time, and the cyclic solvers take them as two right-hand sides.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    x: Vec<f64>,
    y: Vec<f64>,
}

impl Curve {
    /// Fewest nodes any scheme accepts: the curvature stencil (2.3) reaches two segments
    /// to each side, and a pentadiagonal cyclic system needs at least four unknowns.
    pub const MIN_NODES: usize = 4;

    /// Most nodes a curve may have. Far more than any plane curve needs, and a bound that
    /// turns a mistyped size into an error instead of an allocation that aborts the process
    /// (a surface-diffusion run holds about 40 arrays of n values: 32 GB here).
    pub const MAX_NODES: usize = 100_000_000;

    /// Largest coordinate magnitude: the schemes square lengths and multiply coordinates
    /// (the area), which must not overflow.
    pub const MAX_COORDINATE: f64 = 1e150;

    /// Smallest distance between consecutive nodes (larger of |Δx| and |Δy|): squared
    /// segment lengths must not underflow to zero.
    pub const MIN_SEPARATION: f64 = 1e-150;

    /// [`Curve::new`] of copies of `x` and `y`, made fallibly: [`Error::OutOfMemory`] where
    /// there is no room for them (a binding's arrays of 10⁷–10⁸ nodes).
    pub fn from_slices(x: &[f64], y: &[f64]) -> Result<Self> {
        Self::new(workspace::copied(x)?, workspace::copied(y)?)
    }

    /// Builds a curve, rejecting what no scheme could evolve: too few or too many nodes,
    /// non-finite coordinates, consecutive nodes that coincide (including last and first),
    /// and a scale whose squared lengths would overflow or underflow.
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Result<Self> {
        if x.len() != y.len() {
            return Err(Error::LengthMismatch {
                nx: x.len(),
                ny: y.len(),
            });
        }
        let n = x.len();
        if n < Self::MIN_NODES {
            return Err(Error::TooFewNodes {
                n,
                min: Self::MIN_NODES,
            });
        }
        Self::check_size(n)?;
        if let Some(node) = (0..n).find(|&i| !x[i].is_finite() || !y[i].is_finite()) {
            return Err(Error::NonFiniteNode {
                node,
                x: x[node],
                y: y[node],
            });
        }
        if let Some(node) = (0..n).find(|&i| x[i].abs().max(y[i].abs()) > Self::MAX_COORDINATE) {
            return Err(Error::CoordinateTooLarge {
                node,
                x: x[node],
                y: y[node],
            });
        }
        if let Some(node) = (0..n).find(|&i| {
            let j = (i + 1) % n;
            x[i] == x[j] && y[i] == y[j]
        }) {
            return Err(Error::DuplicateNode {
                node,
                next: (node + 1) % n,
                x: x[node],
                y: y[node],
            });
        }
        if let Some(node) = (0..n).find(|&i| {
            let j = (i + 1) % n;
            (x[j] - x[i]).abs().max((y[j] - y[i]).abs()) < Self::MIN_SEPARATION
        }) {
            let next = (node + 1) % n;
            return Err(Error::NodesTooClose {
                node,
                next,
                distance: (x[next] - x[node]).hypot(y[next] - y[node]),
            });
        }
        Ok(Self { x, y })
    }

    /// Rejects a node count above [`Curve::MAX_NODES`] before anything of that size is
    /// allocated (the shapes call it first).
    pub fn check_size(n: usize) -> Result<()> {
        if n > Self::MAX_NODES {
            return Err(Error::TooManyNodes {
                n,
                max: Self::MAX_NODES,
            });
        }
        Ok(())
    }

    /// x coordinates of the nodes.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// y coordinates of the nodes.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Always false: a valid curve has at least [`Curve::MIN_NODES`] nodes.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Consumes the curve, returning its coordinate vectors.
    pub fn into_xy(self) -> (Vec<f64>, Vec<f64>) {
        (self.x, self.y)
    }

    /// Whether the nodes run counter-clockwise: [`geometry::is_counter_clockwise`], so a
    /// symmetric figure-eight counts as counter-clockwise and is never reversed.
    pub fn is_counter_clockwise(&self) -> bool {
        geometry::is_counter_clockwise(&self.x, &self.y)
    }

    /// The same polygon traversed the other way, keeping node 0 in place so that node
    /// `i` of the result is node `n - i` of `self`.
    pub fn reversed(&self) -> Self {
        let n = self.len();
        let pick = |v: &[f64]| (0..n).map(|i| v[(n - i) % n]).collect();
        Self {
            x: pick(&self.x),
            y: pick(&self.y),
        }
    }

    /// The curve in the library's counter-clockwise convention, and whether it had to be
    /// reversed to get there.
    pub fn into_counter_clockwise(self) -> (Self, bool) {
        if self.is_counter_clockwise() {
            (self, false)
        } else {
            (self.reversed(), true)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_degenerate_input_with_the_offending_node() {
        assert!(matches!(
            Curve::new(vec![0.0; 3], vec![0.0; 3]),
            Err(Error::TooFewNodes { n: 3, min: 4 })
        ));
        assert!(matches!(
            Curve::new(vec![0.0, 1.0, 1.0, f64::NAN], vec![0.0, 0.0, 1.0, 1.0]),
            Err(Error::NonFiniteNode { node: 3, .. })
        ));
        assert!(matches!(
            Curve::new(vec![0.0, 1.0, 1.0, 0.0, 0.0], vec![0.0, 0.0, 1.0, 1.0, 0.0]),
            Err(Error::DuplicateNode {
                node: 4,
                next: 0,
                ..
            })
        ));
        let square = |s: f64| Curve::new(vec![0.0, s, s, 0.0], vec![0.0, 0.0, s, s]);
        assert!(square(1e150).is_ok() && square(1e-150).is_ok());
        assert!(matches!(
            square(2e150),
            Err(Error::CoordinateTooLarge { node: 1, .. })
        ));
        assert!(matches!(
            square(0.5e-150),
            Err(Error::NodesTooClose { node: 0, next: 1, distance }) if distance == 0.5e-150
        ));
    }

    #[test]
    fn reversal_keeps_node_zero_and_flips_the_sign_of_the_area() {
        let c = Curve::new(vec![0.0, 1.0, 1.0, 0.0], vec![0.0, 0.0, 1.0, 1.0]).unwrap();
        let r = c.reversed();
        assert_eq!(r.x(), &[0.0, 0.0, 1.0, 1.0]);
        assert_eq!(r.y(), &[0.0, 1.0, 1.0, 0.0]);
        assert_eq!(geometry::polygon_area(r.x(), r.y()), -1.0);
        let (back, flipped) = r.into_counter_clockwise();
        assert!(flipped);
        assert_eq!(back, c);
    }

    #[test]
    fn a_figure_eight_has_no_orientation_to_fix() {
        // Its signed area is zero up to round-off, of either sign.
        let eight = crate::shapes::figure_eight(100, 1.35);
        assert!(eight.is_counter_clockwise() && eight.reversed().is_counter_clockwise());
    }
}
