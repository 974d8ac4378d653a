//! The core's Chan–Vese force and region statistics as Python objects: what
//! `curveflow.segmentation` builds once per image and hands to a run, whose curves then
//! evaluate clones of the same core force (see [`curveflow::ChanVeseForce`]).

use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use curveflow::{
    ChanVeseForce, ChanVeseParameters, DrivingForce, Error, Polarity, RegionStatistics,
};

use crate::errors::to_py;

/// The node ranges of polygons of `nodes[k]` nodes each that follow one another in arrays
/// of `n` values (one polygon of all of them without `nodes`).
pub(crate) fn ranges(
    py: Python<'_>,
    nodes: Option<Vec<usize>>,
    n: usize,
) -> PyResult<Vec<std::ops::Range<usize>>> {
    let counts = nodes.unwrap_or_else(|| vec![n]);
    let total: usize = counts.iter().sum();
    if total != n {
        return Err(to_py(
            py,
            Error::Unsupported(format!(
                "the node counts {counts:?} add up to {total} but there are {n} nodes"
            )),
        ));
    }
    let mut start = 0;
    Ok(counts
        .iter()
        .map(|&c| {
            start += c;
            start - c..start
        })
        .collect())
}

/// The nodes as two slices of one length.
pub(crate) fn nodes<'a>(
    py: Python<'_>,
    x: &'a PyReadonlyArray1<'_, f64>,
    y: &'a PyReadonlyArray1<'_, f64>,
) -> PyResult<(&'a [f64], &'a [f64])> {
    let (x, y) = (x.as_slice()?, y.as_slice()?);
    if x.len() != y.len() {
        return Err(to_py(
            py,
            Error::LengthMismatch {
                nx: x.len(),
                ny: y.len(),
            },
        ));
    }
    Ok((x, y))
}

fn statistics_of(
    py: Python<'_>,
    upright: &PyReadonlyArray2<'_, f64>,
) -> PyResult<RegionStatistics> {
    let (rows, cols) = upright.as_array().dim();
    // The Python layer hands over C-contiguous images, copied at once.
    let values = match upright.as_slice() {
        Ok(values) => values.to_vec(),
        Err(_) => upright.as_array().iter().copied().collect(),
    };
    RegionStatistics::new(rows, cols, values).map_err(|e| to_py(py, e))
}

/// An upright image's statistics: `RegionStatistics(upright)`.
#[pyclass(name = "RegionStatistics", module = "curveflow._core", frozen)]
pub struct PyRegionStatistics(RegionStatistics);

#[pymethods]
impl PyRegionStatistics {
    #[new]
    fn new(py: Python<'_>, upright: PyReadonlyArray2<'_, f64>) -> PyResult<Self> {
        statistics_of(py, &upright).map(Self)
    }

    /// `(area, integral)` inside the polygons `(x, y)` of `nodes[k]` nodes each.
    #[pyo3(signature = (x, y, nodes=None))]
    fn inside(
        &self,
        py: Python<'_>,
        x: PyReadonlyArray1<'_, f64>,
        y: PyReadonlyArray1<'_, f64>,
        nodes: Option<Vec<usize>>,
    ) -> PyResult<(f64, f64)> {
        let (x, y) = self::nodes(py, &x, &y)?;
        Ok(self.0.inside(x, y, ranges(py, nodes, x.len())?))
    }

    /// `(inside mean, outside mean)` of the polygons `(x, y)` of `nodes[k]` nodes each.
    #[pyo3(signature = (x, y, nodes=None))]
    fn means(
        &self,
        py: Python<'_>,
        x: PyReadonlyArray1<'_, f64>,
        y: PyReadonlyArray1<'_, f64>,
        nodes: Option<Vec<usize>>,
    ) -> PyResult<(f64, f64)> {
        let (x, y) = self::nodes(py, &x, &y)?;
        Ok(self.0.means(x, y, ranges(py, nodes, x.len())?))
    }
}

/// The Chan–Vese force on an upright image:
/// `ChanVeseForce(upright, *, speed, lambda1, lambda2, polarity, border)`.
#[pyclass(name = "ChanVeseForce", module = "curveflow._core", frozen)]
pub struct PyChanVeseForce(ChanVeseForce);

impl PyChanVeseForce {
    /// The core force a curve of a run evaluates: a clone sharing the image and the means.
    pub fn force(&self) -> ChanVeseForce {
        self.0.clone()
    }
}

#[pymethods]
impl PyChanVeseForce {
    #[new]
    #[pyo3(signature = (upright, *, speed, lambda1, lambda2, polarity, border))]
    fn new(
        py: Python<'_>,
        upright: PyReadonlyArray2<'_, f64>,
        speed: f64,
        lambda1: f64,
        lambda2: f64,
        polarity: &str,
        border: f64,
    ) -> PyResult<Self> {
        let parameters = ChanVeseParameters {
            speed,
            lambda1,
            lambda2,
            polarity: Polarity::from_name(polarity).map_err(|e| to_py(py, e))?,
            border,
        };
        let statistics = statistics_of(py, &upright)?;
        ChanVeseForce::new(statistics, parameters)
            .map(Self)
            .map_err(|e| to_py(py, e))
    }

    /// Takes the means of the region of polygons of `nodes[k]` nodes each; returns them.
    fn observe_region(
        &self,
        py: Python<'_>,
        x: PyReadonlyArray1<'_, f64>,
        y: PyReadonlyArray1<'_, f64>,
        nodes: Vec<usize>,
    ) -> PyResult<(f64, f64)> {
        let (x, y) = self::nodes(py, &x, &y)?;
        Ok(self.0.observe(x, y, ranges(py, Some(nodes), x.len())?))
    }

    /// `(c_in, c_out)` last observed, or `None`.
    #[getter]
    fn means(&self) -> Option<(f64, f64)> {
        self.0.means()
    }

    /// The force at the nodes `(x, y)` of one curve.
    fn __call__<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray1<'py, f64>,
        y: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (x, y) = self::nodes(py, &x, &y)?;
        let mut out = vec![0.0; x.len()];
        // The force does not read the normals.
        let normals = vec![0.0; x.len()];
        self.force()
            .evaluate(0.0, x, y, &normals, &normals, &mut out)
            .map_err(|cause| to_py(py, Error::Force(cause.to_string())))?;
        Ok(PyArray1::from_vec(py, out))
    }
}
