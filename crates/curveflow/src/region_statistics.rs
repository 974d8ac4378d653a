//! The area and the integral of an image inside a region of polygons, in time linear in
//! their nodes.
//!
//! By Green's theorem `∬_Ω I dA = ∮_∂Ω P dy` with `P(x, y) = ∫_0^x I(s, y) ds`. `P` is
//! tabulated once per image (the cumulative trapezoid of each row of the bilinear
//! interpolant, exact at the pixels) and read by bilinear interpolation at the midpoint of
//! every edge; with `I ≡ 1` the sum is the shoelace area exactly. So the means inside and
//! outside a region cost one pass over its nodes, however many pixels it encloses or sweeps
//! in a step, instead of a rasterisation of the image each step. The error against the exact
//! integral of the interpolant is that of the midpoint rule along each edge: a small fraction
//! of one pixel's value per edge, far below what moves the means of a region of many pixels.

use std::ops::Range;

use crate::error::{Error, Result};
use crate::force::GridField;

/// An image and its row primitive, for the inside and outside means of regions in its frame.
///
/// The image is given upright: `values[j * cols + i]` is the pixel at the point `(i, j)`,
/// and its interpolant lives on `[0, cols − 1] × [0, rows − 1]`.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionStatistics {
    image: GridField,
    primitive: GridField,
    /// `∮ P dy` round the whole domain: `P(cols − 1, y)` integrated over `y`, linear
    /// between rows.
    total: f64,
    /// The domain's area, `(rows − 1)(cols − 1)` square pixels.
    area: f64,
}

impl RegionStatistics {
    /// The statistics of an upright image of `rows × cols` pixels (at least 2 × 2, every
    /// value finite and within ±[`GridField::MAX_VALUE`]).
    pub fn new(rows: usize, cols: usize, values: Vec<f64>) -> Result<Self> {
        let image = pixel_grid(rows, cols, values)?;
        let values = image.values();
        let mut row_integrals = vec![0.0; values.len()];
        for (row, integral) in values
            .chunks_exact(cols)
            .zip(row_integrals.chunks_exact_mut(cols))
        {
            let mut sum = 0.0;
            for i in 1..cols {
                sum += 0.5 * (row[i] + row[i - 1]);
                integral[i] = sum;
            }
        }
        let last = |j: usize| row_integrals[j * cols + cols - 1];
        let total = (1..rows).map(|j| 0.5 * (last(j) + last(j - 1))).sum();
        Ok(Self {
            image,
            primitive: pixel_grid(rows, cols, row_integrals)?,
            total,
            area: ((rows - 1) * (cols - 1)) as f64,
        })
    }

    /// The area and the image's integral inside the region bounded by the polygons `(x, y)`,
    /// each node moved onto the image's domain first; `curves` are the node ranges of the
    /// polygons, which follow one another in the arrays. Outer polygons run
    /// counter-clockwise and holes clockwise, so the signed sums subtract the holes.
    pub fn inside(
        &self,
        x: &[f64],
        y: &[f64],
        curves: impl IntoIterator<Item = Range<usize>>,
    ) -> (f64, f64) {
        let (mut area, mut integral) = (0.0, 0.0);
        for range in curves {
            let Some(last) = range.end.checked_sub(1).filter(|&l| l >= range.start) else {
                continue;
            };
            let mut previous = self.primitive.clamp(x[last], y[last]);
            for i in range {
                let (xa, ya) = previous;
                let (xb, yb) = self.primitive.clamp(x[i], y[i]);
                let (mx, my, dy) = (0.5 * (xa + xb), 0.5 * (ya + yb), yb - ya);
                area += mx * dy;
                // A midpoint of two points of the domain lies in it.
                integral += self.primitive.sample(mx, my).unwrap_or(f64::NAN) * dy;
                previous = (xb, yb);
            }
        }
        (area, integral)
    }

    /// The mean of the image inside and outside the region ([`Self::inside`]); an empty side
    /// takes the other's mean (no contrast, so no region force), and both are 0 for a
    /// degenerate domain.
    pub fn means(
        &self,
        x: &[f64],
        y: &[f64],
        curves: impl IntoIterator<Item = Range<usize>>,
    ) -> (f64, f64) {
        let (area, integral) = self.inside(x, y, curves);
        let outside_area = self.area - area;
        let inside = (area > 0.0).then(|| integral / area);
        let outside = (outside_area > 0.0).then(|| (self.total - integral) / outside_area);
        match (inside, outside) {
            (Some(i), Some(o)) => (i, o),
            (Some(i), None) => (i, i),
            (None, Some(o)) => (o, o),
            (None, None) => (0.0, 0.0),
        }
    }

    /// The image, read by bilinear interpolation.
    pub fn image(&self) -> &GridField {
        &self.image
    }

    /// The area of the image's domain, in square pixels.
    pub fn domain_area(&self) -> f64 {
        self.area
    }
}

/// An upright image as a field on the unit grid of its pixels.
pub(crate) fn pixel_grid(rows: usize, cols: usize, values: Vec<f64>) -> Result<GridField> {
    if rows < 2 || cols < 2 || values.len() != rows * cols {
        return Err(Error::FieldGrid(format!(
            "an image of {rows} x {cols} pixels with {} values: it needs at least 2 x 2 pixels, \
             one value each",
            values.len()
        )));
    }
    let lines = |n: usize| (0..n).map(|i| i as f64).collect::<Vec<_>>();
    GridField::new(&lines(cols), &lines(rows), values)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::iter::once;

    fn ellipse(cx: f64, cy: f64, a: f64, b: f64, n: usize, turn: f64) -> (Vec<f64>, Vec<f64>) {
        (0..n)
            .map(|k| {
                let t = turn * std::f64::consts::TAU * k as f64 / n as f64;
                (cx + a * t.cos(), cy + b * t.sin())
            })
            .unzip()
    }

    fn shoelace(x: &[f64], y: &[f64]) -> f64 {
        let n = x.len();
        (0..n)
            .map(|i| 0.5 * (x[i] * y[(i + 1) % n] - x[(i + 1) % n] * y[i]))
            .sum()
    }

    /// The ramp `I = x` on 60 × 80 pixels.
    fn ramp() -> RegionStatistics {
        let values: Vec<f64> = (0..60).flat_map(|_| (0..80).map(f64::from)).collect();
        RegionStatistics::new(60, 80, values).unwrap()
    }

    #[test]
    fn the_area_is_the_shoelace_area_and_a_ramp_has_its_centre_as_mean() {
        // The midpoint rule on the tabulated primitive (quadratic in x, read linearly) is off
        // by at most 1/8 of a pixel's slope per edge, which averages out over the ellipse.
        let stats = ramp();
        let (x, y) = ellipse(37.3, 31.9, 15.0, 12.0, 200, 1.0);
        let (area, integral) = stats.inside(&x, &y, once(0..200));
        assert!((area - shoelace(&x, &y)).abs() < 1e-12 * area, "{area}");
        assert!(
            (integral / area - 37.3).abs() < 37.3 * 1e-5,
            "{}",
            integral / area
        );
        // Inside and outside together are the ramp's mean over the domain, 79 / 2.
        let (inside, outside) = stats.means(&x, &y, once(0..200));
        let whole = (inside * area + outside * (stats.domain_area() - area)) / stats.domain_area();
        assert!((whole - 39.5).abs() < 39.5 * 1e-12, "{whole}");
    }

    #[test]
    fn holes_subtract_and_nodes_outside_the_image_are_moved_onto_it() {
        // An annulus (its hole clockwise) and a disk: the signed sums over the three polygons.
        let stats = ramp();
        let parts = [
            ellipse(25.0, 30.0, 15.0, 15.0, 240, 1.0),
            ellipse(25.0, 30.0, 6.0, 6.0, 240, -1.0),
            ellipse(62.0, 30.0, 8.0, 8.0, 240, 1.0),
        ];
        let x: Vec<f64> = parts.iter().flat_map(|p| p.0.clone()).collect();
        let y: Vec<f64> = parts.iter().flat_map(|p| p.1.clone()).collect();
        let areas: Vec<f64> = parts.iter().map(|p| shoelace(&p.0, &p.1)).collect();
        let (area, integral) = stats.inside(&x, &y, [0..240, 240..480, 480..720]);
        assert!(areas[1] < 0.0 && (area - areas.iter().sum::<f64>()).abs() < 1e-12 * area);
        let expected = (25.0 * (areas[0] + areas[1]) + 62.0 * areas[2]) / area;
        assert!((integral / area - expected).abs() < 1e-5 * expected);
        // A square round the whole image encloses all of it: outside nothing, so both means
        // are the ramp's mean.
        let (sx, sy) = (vec![-5.0, 90.0, 90.0, -5.0], vec![-5.0, -5.0, 70.0, 70.0]);
        let (area, _) = stats.inside(&sx, &sy, once(0..4));
        assert_eq!(area, stats.domain_area());
        let (inside, outside) = stats.means(&sx, &sy, once(0..4));
        assert!((inside - 39.5).abs() < 1e-12 && inside == outside);
    }

    #[test]
    fn refuses_an_image_of_one_row() {
        let err = RegionStatistics::new(1, 3, vec![0.0; 3]).unwrap_err();
        assert!(err.to_string().contains("at least 2 x 2 pixels"), "{err}");
        let err = RegionStatistics::new(2, 2, vec![0.0, 1.0, f64::NAN, 0.0]).unwrap_err();
        assert!(err.to_string().contains("row 1, column 0"), "{err}");
    }
}
