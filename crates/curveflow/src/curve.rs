//! A closed polygon, validated once at the boundary.

use crate::error::{Error, Result};
use crate::geometry;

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

    /// Builds a curve, rejecting what no scheme could evolve: too few nodes, non-finite
    /// coordinates, and consecutive nodes that coincide (including last and first).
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
        if let Some(node) = (0..n).find(|&i| !x[i].is_finite() || !y[i].is_finite()) {
            return Err(Error::NonFiniteNode {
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
        Ok(Self { x, y })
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
