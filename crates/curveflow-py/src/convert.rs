//! NumPy ↔ core conversions.

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use curveflow::{
    Anisotropy, Checkpoint, ConstantForce, Curve, DrivingForce, GridField, HoleSide, LinearForce,
    Mobility, ScalarFieldForce, Solution, VectorFieldForce, WindSpread,
};

use crate::callbacks::{region_watcher, PyForce, PyForceSlot, Role, OBSERVE_REGION};
use crate::chan_vese::PyChanVeseForce;
use crate::errors::to_py;

/// A validated core curve from two coordinate arrays.
pub fn curve_from(
    py: Python<'_>,
    x: &PyReadonlyArray1<'_, f64>,
    y: &PyReadonlyArray1<'_, f64>,
) -> PyResult<Curve> {
    Curve::from_slices(x.as_slice()?, y.as_slice()?).map_err(|e| to_py(py, e))
}

fn grid(
    py: Python<'_>,
    xs: &Bound<'_, PyAny>,
    ys: &Bound<'_, PyAny>,
    values: &Bound<'_, PyAny>,
) -> PyResult<GridField> {
    let xs: PyReadonlyArray1<'_, f64> = xs.extract()?;
    let ys: PyReadonlyArray1<'_, f64> = ys.extract()?;
    let values: numpy::PyReadonlyArray2<'_, f64> = values.extract()?;
    GridField::new(
        xs.as_slice()?,
        ys.as_slice()?,
        values.as_array().iter().copied().collect(),
    )
    .map_err(|e| to_py(py, e))
}

/// The anisotropy `(m, strength, angle, mobility)` of the Python layer; a mobility of
/// `None` is μ = γ.
pub fn anisotropy_from(
    py: Python<'_>,
    (m, strength, angle, mobility): (u32, f64, f64, Option<f64>),
) -> PyResult<Anisotropy> {
    let mobility = mobility.map_or(Mobility::Energy, Mobility::Constant);
    Anisotropy::new(m, strength, angle, mobility).map_err(|e| to_py(py, e))
}

/// A function of the nodes (a force, a weight): a number, a callable `f(x, y)`, or a tuple built by the Python
/// layer — `("scalar", xs, ys, values)`, `("vector", xs, ys, u, v)`, `("law", f)` for
/// `f(x, y, nx, ny, t)`, `("sum", [(c, force), …])`, `("wind", rate, ux, uy, lb)`,
/// `("anisotropy", m, strength, angle, mobility)` (F = γ(ν)) or `("chan-vese", force)` (a
/// `_core.ChanVeseForce`, whose clones share its means). `role` is what a plain
/// callable is, and names it in its messages.
pub fn node_function(
    py: Python<'_>,
    force: &Bound<'_, PyAny>,
    slot: &PyForceSlot,
    role: Role,
) -> PyResult<Box<dyn DrivingForce>> {
    if let Ok(tuple) = force.cast::<PyTuple>() {
        let kind: String = tuple.get_item(0)?.extract()?;
        let item = |i| tuple.get_item(i);
        return Ok(match kind.as_str() {
            "law" => Box::new(PyForce::new(item(1)?.unbind(), slot.clone(), Role::Law)),
            "sum" => {
                let mut terms = Vec::new();
                for term in item(1)?.try_iter()? {
                    let (c, f): (f64, Bound<'_, PyAny>) = term?.extract()?;
                    terms.push((c, node_function(py, &f, slot, role)?));
                }
                Box::new(LinearForce::new(terms).map_err(|e| to_py(py, e))?)
            }
            "wind" => {
                let rate = node_function(py, &item(1)?, slot, role)?;
                let direction = (item(2)?.extract()?, item(3)?.extract()?);
                Box::new(
                    WindSpread::new(rate, direction, item(4)?.extract()?)
                        .map_err(|e| to_py(py, e))?,
                )
            }
            "anisotropy" => Box::new(anisotropy_from(
                py,
                (
                    item(1)?.extract()?,
                    item(2)?.extract()?,
                    item(3)?.extract()?,
                    item(4)?.extract()?,
                ),
            )?),
            "chan-vese" => Box::new(item(1)?.cast::<PyChanVeseForce>()?.get().force()),
            "scalar" => Box::new(ScalarFieldForce(grid(py, &item(1)?, &item(2)?, &item(3)?)?)),
            "vector" => Box::new(
                VectorFieldForce::new(
                    grid(py, &item(1)?, &item(2)?, &item(3)?)?,
                    grid(py, &item(1)?, &item(2)?, &item(4)?)?,
                )
                .map_err(|e| to_py(py, e))?,
            ),
            other => {
                return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                    "unknown field kind {other:?}"
                )))
            }
        });
    }
    if force.is_callable() {
        return Ok(Box::new(PyForce::new(
            force.clone().unbind(),
            slot.clone(),
            role,
        )));
    }
    Ok(Box::new(ConstantForce(force.extract::<f64>()?)))
}

/// A function of the nodes of a run (its force, the curvature term's weight or its
/// anisotropy function), read once and made for each curve of a region by
/// [`NodeFunctionMaker::make`]: a hole's stepper sees its curve from the other side, so a
/// force or an anisotropy reaches it through [`HoleSide`] (a weight of the position alone
/// needs nothing).
pub struct NodeFunctionMaker {
    spec: Py<PyAny>,
    slot: PyForceSlot,
    role: Role,
    calls_python: bool,
}

impl NodeFunctionMaker {
    /// Reads `spec` as [`node_function`] does (so a bad one is refused before the run); a
    /// [`Role::Anisotropy`] is a Python callable of the segments' normals.
    pub fn new(
        py: Python<'_>,
        spec: &Bound<'_, PyAny>,
        slot: &PyForceSlot,
        role: Role,
    ) -> PyResult<Self> {
        let maker = Self {
            spec: spec.clone().unbind(),
            slot: slot.clone(),
            role,
            calls_python: role == Role::Anisotropy || calls_python(spec)?,
        };
        maker.build(py)?;
        Ok(maker)
    }

    fn build(&self, py: Python<'_>) -> PyResult<Box<dyn DrivingForce>> {
        if self.role == Role::Anisotropy {
            let callable = self.spec.clone_ref(py);
            return Ok(Box::new(PyForce::new(
                callable,
                self.slot.clone(),
                self.role,
            )));
        }
        node_function(py, self.spec.bind(py), &self.slot, self.role)
    }

    /// The hook that shows the whole region before every step to each force of the whole
    /// region in the force, a term of a sum included: a Chan–Vese force
    /// ([`curveflow::ChanVeseForce::before_step`]) or a Python force object with an
    /// `observe_region` method ([`region_watcher`]); `None` where it has none.
    pub fn region_watcher(&self, py: Python<'_>) -> PyResult<Option<curveflow::BeforeStep>> {
        if self.role != Role::Force {
            return Ok(None);
        }
        let mut hooks = Vec::new();
        watchers(self.spec.bind(py), &self.slot, &mut hooks)?;
        Ok(match hooks.len() {
            0 => None,
            1 => hooks.pop(),
            _ => Some(Box::new(move |time, x, y, curves| {
                hooks
                    .iter_mut()
                    .try_for_each(|hook| hook(time, x, y, curves))
            })),
        })
    }

    /// Whether it calls Python, whose lock serialises the curves of a region.
    pub fn calls_python(&self) -> bool {
        self.calls_python
    }

    /// The function for one curve, as its stepper sees it.
    pub fn make(&self, hole: bool) -> Box<dyn DrivingForce> {
        let function = Python::attach(|py| self.build(py))
            .expect("the function was read once when the run began");
        match (hole, self.role) {
            (false, _) | (true, Role::Weight) => function,
            (true, Role::Anisotropy) => Box::new(HoleSide::coefficient(function)),
            (true, _) => Box::new(HoleSide::force(function)),
        }
    }
}

/// Adds the [`curveflow::BeforeStep`] hooks of the forces of the whole region in `spec`
/// (a force as [`node_function`] reads it) to `hooks`.
fn watchers(
    spec: &Bound<'_, PyAny>,
    slot: &PyForceSlot,
    hooks: &mut Vec<curveflow::BeforeStep>,
) -> PyResult<()> {
    if let Ok(tuple) = spec.cast::<PyTuple>() {
        let kind: String = tuple.get_item(0)?.extract()?;
        match kind.as_str() {
            "chan-vese" => {
                let force = tuple.get_item(1)?;
                hooks.push(force.cast::<PyChanVeseForce>()?.get().force().before_step());
            }
            "sum" => {
                for term in tuple.get_item(1)?.try_iter()? {
                    let (_, f): (f64, Bound<'_, PyAny>) = term?.extract()?;
                    watchers(&f, slot, hooks)?;
                }
            }
            "wind" => watchers(&tuple.get_item(1)?, slot, hooks)?,
            _ => {}
        }
    } else if spec.is_callable() && spec.hasattr(OBSERVE_REGION)? {
        let method = spec.getattr(OBSERVE_REGION)?.unbind();
        hooks.push(region_watcher(method, slot.clone()));
    }
    Ok(())
}

/// Whether a force or weight as [`node_function`] reads it calls a Python function.
pub fn calls_python(spec: &Bound<'_, PyAny>) -> PyResult<bool> {
    if let Ok(tuple) = spec.cast::<PyTuple>() {
        let kind: String = tuple.get_item(0)?.extract()?;
        return Ok(match kind.as_str() {
            "law" => true,
            "sum" => {
                let mut any = false;
                for term in tuple.get_item(1)?.try_iter()? {
                    let (_, f): (f64, Bound<'_, PyAny>) = term?.extract()?;
                    any |= calls_python(&f)?;
                }
                any
            }
            "wind" => calls_python(&tuple.get_item(1)?)?,
            _ => false,
        });
    }
    Ok(spec.is_callable())
}

fn stack<'py>(py: Python<'py>, rows: &[Vec<f64>]) -> PyResult<Bound<'py, PyAny>> {
    let n = rows.first().map_or(0, Vec::len);
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    Ok(PyArray1::from_vec(py, flat)
        .reshape([rows.len(), n])?
        .into_any())
}

/// The solution as a dict of NumPy arrays and counters.
pub fn solution_dict<'py>(py: Python<'py>, sol: &Solution) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("times", PyArray1::from_slice(py, &sol.times))?;
    if sol.curves.is_empty() {
        d.set_item("x", stack(py, &sol.x)?)?;
        d.set_item("y", stack(py, &sol.y)?)?;
    } else {
        region_items(py, sol, &d)?;
    }
    d.set_item("area", PyArray1::from_slice(py, &sol.area))?;
    d.set_item("polygon_area", PyArray1::from_slice(py, &sol.polygon_area))?;
    d.set_item("length", PyArray1::from_slice(py, &sol.length))?;
    d.set_item(
        "spacing_ratio",
        PyArray1::from_slice(py, &sol.spacing_ratio),
    )?;
    d.set_item("solves", PyArray1::from_slice(py, &sol.solves))?;
    d.set_item(
        "step_solves",
        PyArray1::from_slice(py, &sol.stats.step_solves),
    )?;
    d.set_item("steps", sol.stats.steps)?;
    d.set_item("total_solves", sol.stats.solves)?;
    d.set_item("condition_violations", sol.stats.condition_violations)?;
    d.set_item("halvings", sol.stats.halvings)?;
    d.set_item("sweeps", sol.stats.sweeps)?;
    let r = &sol.stats.rejected;
    let rejected = PyDict::new(py);
    for (reason, count) in [
        ("error", r.error),
        ("convergence", r.convergence),
        ("condition", r.condition),
        ("crossing", r.crossing),
        ("degenerate", r.degenerate),
        ("collapse", r.collapse),
        ("other", r.other),
    ] {
        rejected.set_item(reason, count)?;
    }
    d.set_item("rejected", rejected)?;
    d.set_item(
        "step_sizes",
        PyArray1::from_slice(py, &sol.stats.step_sizes),
    )?;
    d.set_item("reoriented", sol.reoriented)?;
    d.set_item("stop", sol.stop.map(|s| s.name()))?;
    d.set_item("checkpoint", checkpoint_dict(py, &sol.checkpoint)?)?;
    Ok(d)
}

/// A region run's states (nodes of each state as one array, curve after curve, with
/// `curves`: per state the ids, node counts and hole flags), events and lineage.
fn region_items(py: Python<'_>, sol: &Solution, d: &Bound<'_, PyDict>) -> PyResult<()> {
    let rows = |v: &[Vec<f64>]| -> Vec<Bound<'_, PyArray1<f64>>> {
        v.iter().map(|r| PyArray1::from_slice(py, r)).collect()
    };
    d.set_item("x", rows(&sol.x))?;
    d.set_item("y", rows(&sol.y))?;
    let curves: Vec<(Vec<u64>, Vec<usize>, Vec<bool>)> = sol
        .curves
        .iter()
        .map(|parts| {
            (
                parts.iter().map(|p| p.id).collect(),
                parts.iter().map(|p| p.nodes).collect(),
                parts.iter().map(|p| p.hole).collect(),
            )
        })
        .collect();
    d.set_item("curves", curves)?;
    let events: Vec<(f64, &str, Vec<u64>, Vec<u64>)> = sol
        .events
        .iter()
        .map(|e| (e.time, e.kind.name(), e.parents.clone(), e.children.clone()))
        .collect();
    d.set_item("events", events)?;
    let lineage: Vec<(u64, Vec<u64>, f64)> = sol
        .lineage
        .iter()
        .map(|l| (l.id, l.parents.clone(), l.born))
        .collect();
    d.set_item("lineage", lineage)?;
    Ok(())
}

/// `{"kind": str, "arrays": {name: array}, "numbers": {name: float}}`.
pub fn checkpoint_dict<'py>(
    py: Python<'py>,
    checkpoint: &Checkpoint,
) -> PyResult<Bound<'py, PyDict>> {
    let (arrays, numbers) = (PyDict::new(py), PyDict::new(py));
    for (name, values) in &checkpoint.arrays {
        arrays.set_item(name, PyArray1::from_slice(py, values))?;
    }
    for (name, value) in &checkpoint.numbers {
        numbers.set_item(name, value)?;
    }
    let d = PyDict::new(py);
    d.set_item("kind", &checkpoint.kind)?;
    d.set_item("arrays", arrays)?;
    d.set_item("numbers", numbers)?;
    Ok(d)
}

/// The checkpoint of a dict [`checkpoint_dict`] made (or one read back from a store).
pub fn checkpoint_from(dict: &Bound<'_, PyDict>) -> PyResult<Checkpoint> {
    let item = |key: &str| -> PyResult<Bound<'_, PyAny>> {
        dict.get_item(key)?.ok_or_else(|| {
            pyo3::exceptions::PyValueError::new_err(format!("a checkpoint needs {key:?}"))
        })
    };
    let mut checkpoint = Checkpoint::new(&item("kind")?.extract::<String>()?);
    for (name, values) in item("arrays")?.cast::<PyDict>()?.iter() {
        let values: PyReadonlyArray1<'_, f64> = values.extract()?;
        checkpoint = checkpoint.array(&name.extract::<String>()?, values.as_slice()?);
    }
    for (name, value) in item("numbers")?.cast::<PyDict>()?.iter() {
        checkpoint = checkpoint.number(&name.extract::<String>()?, value.extract()?);
    }
    Ok(checkpoint)
}
