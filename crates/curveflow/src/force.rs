//! Driving force F(x, ν, t): the part of the normal velocity that does not come from
//! curvature, and the sums and multiples of forces.

use crate::error::{Cause, Error, Result, Shown};

/// A scalar driving force evaluated at all nodes at once.
///
/// Implementations outside the crate (the Python binding's callable force) only need
/// [`DrivingForce::evaluate`]; the normals are passed because a vector field acts
/// through its normal component and a direction law through the normal's direction. A
/// force is `Send` so that a run can go to another thread: the binding runs it without
/// the interpreter lock. The position weight of the curvature term is a scalar function
/// of position too and is evaluated through the same trait.
pub trait DrivingForce: Send {
    /// Writes `f` at every node of the state at time `t`. `nx, ny` are the outer unit
    /// normals at the nodes.
    ///
    /// Every slice has the curve's length; implementations may panic otherwise (the
    /// field forces do where a slice they use is shorter than `x`).
    fn evaluate(
        &mut self,
        t: f64,
        x: &[f64],
        y: &[f64],
        nx: &[f64],
        ny: &[f64],
        out: &mut [f64],
    ) -> std::result::Result<(), Cause>;

    /// `Some(c)` when the force is the constant `c` everywhere, which lets the schemes skip
    /// the evaluation (and the normalisation of the normals) entirely.
    fn constant(&self) -> Option<f64> {
        None
    }

    /// Checks that the force can be evaluated on the initial curve.
    fn check_domain(&self, _x: &[f64], _y: &[f64]) -> Result<()> {
        Ok(())
    }
}

/// The same force everywhere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantForce(pub f64);

impl DrivingForce for ConstantForce {
    fn evaluate(
        &mut self,
        _t: f64,
        _x: &[f64],
        _y: &[f64],
        _nx: &[f64],
        _ny: &[f64],
        out: &mut [f64],
    ) -> std::result::Result<(), Cause> {
        out.fill(self.0);
        Ok(())
    }

    fn constant(&self) -> Option<f64> {
        Some(self.0)
    }
}

/// Values on a regular grid, `values[j * nx + i]` at `(x0 + i dx, y0 + j dy)`, read by
/// bilinear interpolation.
#[derive(Debug, Clone, PartialEq)]
pub struct GridField {
    x0: f64,
    dx: f64,
    y0: f64,
    dy: f64,
    nx: usize,
    ny: usize,
    values: Vec<f64>,
}

impl GridField {
    /// Largest value magnitude. Bilinear interpolation takes differences of neighbouring
    /// values and of the two interpolated rows, which overflow for finite values near
    /// `f64::MAX` (values of ±1.5e308 sampled NaN); below this bound they cannot.
    pub const MAX_VALUE: f64 = 1e300;

    /// Builds a field from its grid lines (strictly increasing, equally spaced to 1e-9
    /// relative) and row-major values of shape `(ys.len(), xs.len())`, each finite and
    /// within ±[`GridField::MAX_VALUE`].
    pub fn new(xs: &[f64], ys: &[f64], values: Vec<f64>) -> Result<Self> {
        let (x0, dx) = regular_axis("x", xs)?;
        let (y0, dy) = regular_axis("y", ys)?;
        if values.len() != xs.len() * ys.len() {
            return Err(Error::FieldGrid(format!(
                "values have {} entries but the grid has {} x {} points: give an array of shape (len(y), len(x))",
                values.len(),
                ys.len(),
                xs.len()
            )));
        }
        if let Some(i) = values
            .iter()
            .position(|v| !v.is_finite() || v.abs() > Self::MAX_VALUE)
        {
            return Err(Error::FieldGrid(format!(
                "value {i} (row {}, column {}) is {}: values must be finite and within ±1e300",
                i / xs.len(),
                i % xs.len(),
                Shown(values[i])
            )));
        }
        Ok(Self {
            x0,
            dx,
            y0,
            dy,
            nx: xs.len(),
            ny: ys.len(),
            values,
        })
    }

    fn extent(&self) -> (f64, f64, f64, f64) {
        (
            self.x0,
            self.x0 + self.dx * (self.nx - 1) as f64,
            self.y0,
            self.y0 + self.dy * (self.ny - 1) as f64,
        )
    }

    /// The values, row after row.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The point of the grid nearest to `(x, y)`: itself inside, moved onto the border
    /// outside (NaN stays NaN).
    #[inline(always)]
    pub fn clamp(&self, x: f64, y: f64) -> (f64, f64) {
        let (x_min, x_max, y_min, y_max) = self.extent();
        (x.clamp(x_min, x_max), y.clamp(y_min, y_max))
    }

    /// Bilinear value at `(x, y)`, or `None` outside the grid.
    #[inline(always)]
    pub fn sample(&self, x: f64, y: f64) -> Option<f64> {
        let fx = (x - self.x0) / self.dx;
        let fy = (y - self.y0) / self.dy;
        let (mx, my) = ((self.nx - 1) as f64, (self.ny - 1) as f64);
        if !(fx >= 0.0 && fx <= mx && fy >= 0.0 && fy <= my) {
            return None;
        }
        // Truncation is the floor of these non-negative numbers, without floor's library
        // call (the baseline x86-64 target has no rounding instruction).
        let i = (fx as usize).min(self.nx - 2);
        let j = (fy as usize).min(self.ny - 2);
        let (tx, ty) = (fx - i as f64, fy - j as f64);
        // The cell's four corners from one slice, so that one bounds check covers them.
        let nx = self.nx;
        let cell = &self.values[j * nx + i..j * nx + i + nx + 2];
        let bottom = cell[0] + tx * (cell[1] - cell[0]);
        let top = cell[nx] + tx * (cell[nx + 1] - cell[nx]);
        Some(bottom + ty * (top - bottom))
    }

    /// Error for the first node outside the grid.
    fn check_covers(&self, x: &[f64], y: &[f64]) -> Result<()> {
        match (0..x.len()).find(|&i| self.sample(x[i], y[i]).is_none()) {
            None => Ok(()),
            Some(node) => {
                let (x_min, x_max, y_min, y_max) = self.extent();
                Err(Error::OutsideField {
                    node,
                    x: x[node],
                    y: y[node],
                    x_min,
                    x_max,
                    y_min,
                    y_max,
                })
            }
        }
    }

    fn fill(&self, x: &[f64], y: &[f64], out: &mut [f64]) -> std::result::Result<(), Cause> {
        for i in 0..x.len() {
            out[i] = self.sample(x[i], y[i]).ok_or(Cause::OutsideField {
                node: i,
                x: x[i],
                y: y[i],
            })?;
        }
        Ok(())
    }
}

fn regular_axis(name: &str, v: &[f64]) -> Result<(f64, f64)> {
    if v.len() < 2 {
        return Err(Error::FieldGrid(format!(
            "the {name} axis has {} grid lines; at least 2 are needed",
            v.len()
        )));
    }
    let step = (v[v.len() - 1] - v[0]) / (v.len() - 1) as f64;
    // Every line finite: a NaN one would pass the spacing test below, which compares.
    if !(step.is_finite() && step > 0.0 && v.iter().all(|l| l.is_finite())) {
        return Err(Error::FieldGrid(format!(
            "the {name} grid lines must be finite and strictly increasing"
        )));
    }
    // A line within 1e-4 of a cell of its place moves the sampled values by at most that
    // share of their change across a cell. That admits grid lines stored in single
    // precision (np.linspace(-2, 2, 41, dtype=float32) is off by 1.2e-6 of a cell), which
    // a tolerance at double-precision round-off refused; the second term keeps round-off
    // of large coordinates admitted too.
    let size = v[0].abs().max(v[v.len() - 1].abs());
    let tol = (1e-4 * step).max(1e-9 * size);
    if let Some(i) = (0..v.len()).find(|&i| (v[i] - (v[0] + step * i as f64)).abs() > tol) {
        return Err(Error::FieldGrid(format!(
            "the {name} grid is not regular: line {i} is at {} but equal spacing puts it at {} \
             (lines must lie within 1e-4 of a cell of equal spacing)",
            Shown(v[i]),
            Shown(v[0] + step * i as f64)
        )));
    }
    Ok((v[0], step))
}

/// A scalar field sampled on a grid: `f(r)` read at each node.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarFieldForce(pub GridField);

impl DrivingForce for ScalarFieldForce {
    fn evaluate(
        &mut self,
        _t: f64,
        x: &[f64],
        y: &[f64],
        _nx: &[f64],
        _ny: &[f64],
        out: &mut [f64],
    ) -> std::result::Result<(), Cause> {
        self.0.fill(x, y, out)
    }

    fn check_domain(&self, x: &[f64], y: &[f64]) -> Result<()> {
        self.0.check_covers(x, y)
    }
}

/// A vector field `(u, v)` sampled on one grid, acting through its outer normal component
/// `f = (u, v) · n`.
#[derive(Debug, Clone, PartialEq)]
pub struct VectorFieldForce {
    u: GridField,
    v: GridField,
}

impl VectorFieldForce {
    /// Both components must live on the same grid.
    pub fn new(u: GridField, v: GridField) -> Result<Self> {
        if u.extent() != v.extent() || (u.nx, u.ny) != (v.nx, v.ny) {
            return Err(Error::FieldGrid(
                "the two components of a vector field must share one grid".into(),
            ));
        }
        Ok(Self { u, v })
    }
}

impl DrivingForce for VectorFieldForce {
    fn evaluate(
        &mut self,
        _t: f64,
        x: &[f64],
        y: &[f64],
        nx: &[f64],
        ny: &[f64],
        out: &mut [f64],
    ) -> std::result::Result<(), Cause> {
        for i in 0..x.len() {
            let outside = Cause::OutsideField {
                node: i,
                x: x[i],
                y: y[i],
            };
            let u = self.u.sample(x[i], y[i]).ok_or(outside.clone())?;
            let v = self.v.sample(x[i], y[i]).ok_or(outside)?;
            out[i] = u * nx[i] + v * ny[i];
        }
        Ok(())
    }

    fn check_domain(&self, x: &[f64], y: &[f64]) -> Result<()> {
        self.u.check_covers(x, y)
    }
}

/// A linear combination `Σ c_k F_k` of forces: what `force_a + force_b` and `c * force`
/// build, such as the geodesic active contour's `b·g + c ∇g·N`.
pub struct LinearForce {
    terms: Vec<(f64, Box<dyn DrivingForce>)>,
    /// One term's values while they are added in; sized on the first evaluation, which
    /// the stepper makes when it is built, so that no step allocates.
    scratch: Vec<f64>,
}

impl LinearForce {
    /// The combination of `terms`, each a coefficient and a force; the coefficients must
    /// be finite.
    pub fn new(terms: Vec<(f64, Box<dyn DrivingForce>)>) -> Result<Self> {
        if let Some(&(c, _)) = terms.iter().find(|(c, _)| !c.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "force coefficient",
                value: c,
                allowed: "the coefficients of a sum of forces must be finite",
            });
        }
        Ok(Self {
            terms,
            scratch: Vec::new(),
        })
    }
}

impl DrivingForce for LinearForce {
    fn evaluate(
        &mut self,
        t: f64,
        x: &[f64],
        y: &[f64],
        nx: &[f64],
        ny: &[f64],
        out: &mut [f64],
    ) -> std::result::Result<(), Cause> {
        let n = x.len();
        self.scratch.resize(n, 0.0);
        out[..n].fill(0.0);
        for (c, force) in &mut self.terms {
            force.evaluate(t, x, y, nx, ny, &mut self.scratch)?;
            for (o, v) in out[..n].iter_mut().zip(&self.scratch) {
                *o += *c * v;
            }
        }
        Ok(())
    }

    fn constant(&self) -> Option<f64> {
        self.terms
            .iter()
            .try_fold(0.0, |sum, (c, force)| Some(sum + c * force.constant()?))
    }

    fn check_domain(&self, x: &[f64], y: &[f64]) -> Result<()> {
        self.terms
            .iter()
            .try_for_each(|(_, force)| force.check_domain(x, y))
    }
}

/// A region's function of the nodes and the outer normal as the stepper of one of its holes
/// sees it. The hole's stepper moves the hole's curve counter-clockwise, so its outer normal
/// `n` is the region's `−n`: it evaluates the function at `−n`, and a force, a speed along
/// the region's normal, also changes sign (`F_s(x, n) = −F(x, −n)`). Written once here, it
/// covers every force alike: a number or `f(x)` changes sign, a vector field's normal
/// component stays what it is, a law of the normal sees the region's normal.
pub struct HoleSide {
    inner: Box<dyn DrivingForce>,
    /// A force changes sign; a coefficient of the curvature term (an anisotropy of the
    /// normal) does not.
    negate: bool,
    /// The region's normals, `−n`; sized on the first evaluation, which the stepper makes
    /// when it is built, and again only when a topological change adds nodes.
    nx: Vec<f64>,
    ny: Vec<f64>,
}

impl HoleSide {
    /// A force of the region, as a hole's stepper moves by it.
    pub fn force(inner: Box<dyn DrivingForce>) -> Self {
        Self {
            inner,
            negate: true,
            nx: Vec::new(),
            ny: Vec::new(),
        }
    }

    /// A coefficient of the region's curvature term that depends on the normal.
    pub fn coefficient(inner: Box<dyn DrivingForce>) -> Self {
        Self {
            negate: false,
            ..Self::force(inner)
        }
    }
}

impl DrivingForce for HoleSide {
    fn evaluate(
        &mut self,
        t: f64,
        x: &[f64],
        y: &[f64],
        nx: &[f64],
        ny: &[f64],
        out: &mut [f64],
    ) -> std::result::Result<(), Cause> {
        self.nx.clear();
        self.nx.extend(nx.iter().map(|v| -v));
        self.ny.clear();
        self.ny.extend(ny.iter().map(|v| -v));
        self.inner.evaluate(t, x, y, &self.nx, &self.ny, out)?;
        if self.negate {
            out.iter_mut().for_each(|v| *v = -*v);
        }
        Ok(())
    }

    fn constant(&self) -> Option<f64> {
        let c = self.inner.constant()?;
        Some(if self.negate { -c } else { c })
    }

    fn check_domain(&self, x: &[f64], y: &[f64]) -> Result<()> {
        self.inner.check_domain(x, y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_interpolation_is_exact_for_bilinear_data() {
        let xs: Vec<f64> = (0..5).map(|i| i as f64 * 0.5).collect();
        let ys: Vec<f64> = (0..4).map(|j| -1.0 + j as f64).collect();
        let f = |x: f64, y: f64| 1.0 + 2.0 * x - 3.0 * y + 0.5 * x * y;
        let values = ys
            .iter()
            .flat_map(|&y| xs.iter().map(move |&x| f(x, y)))
            .collect();
        let g = GridField::new(&xs, &ys, values).unwrap();
        for (x, y) in [(0.3, -0.2), (2.0, 2.0), (0.0, -1.0), (1.7, 0.9)] {
            assert!((g.sample(x, y).unwrap() - f(x, y)).abs() < 1e-13);
        }
        assert_eq!(g.sample(2.1, 0.0), None);
    }

    #[test]
    fn grid_lines_rounded_to_single_precision_are_regular() {
        // np.linspace(-2, 2, 41, dtype=float32), widened: line 1 is -1.899999976158142.
        let lines: Vec<f64> = (0..41)
            .map(|i| f64::from((-2.0 + 0.1 * f64::from(i)) as f32))
            .collect();
        let g = GridField::new(&lines, &lines, vec![1.0; 41 * 41]).unwrap();
        assert_eq!(g.sample(0.05, -1.95), Some(1.0));
    }

    #[test]
    fn rejects_values_whose_differences_overflow() {
        // Found by the fuzz driver (tests/fuzz.rs): finite values of opposite sign near
        // f64::MAX made the interpolated difference infinite and the sample NaN.
        let err = GridField::new(&[0.0, 1.0], &[0.0, 1.0], vec![1.5e308, -1.5e308, 0.0, 0.0])
            .unwrap_err();
        assert!(err.to_string().contains("within ±1e300"), "{err}");
        let extreme = GridField::MAX_VALUE;
        let g = GridField::new(
            &[0.0, 1.0],
            &[0.0, 1.0],
            vec![extreme, -extreme, -extreme, extreme],
        )
        .unwrap();
        assert!(g.sample(0.3, 0.7).unwrap().is_finite());
    }

    #[test]
    fn rejects_irregular_grids() {
        let err = GridField::new(&[0.0, 1.0, 3.0], &[0.0, 1.0], vec![0.0; 6]).unwrap_err();
        assert!(err.to_string().contains("not regular"), "{err}");
        let err = GridField::new(&[0.0, 1.0002, 2.0], &[0.0, 1.0], vec![0.0; 6]).unwrap_err();
        assert!(err.to_string().contains("line 1 is at"), "{err}");
        // A NaN grid line between finite ends compares false with everything, so it must be
        // caught by name.
        let err = GridField::new(&[0.0, f64::NAN, 2.0], &[0.0, 1.0], vec![0.0; 6]).unwrap_err();
        assert!(err.to_string().contains("must be finite"), "{err}");
    }
}
