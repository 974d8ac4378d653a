//! Python callables inside the core's loop: the force `f(x, y)` and the per-step
//! callback. An exception the force raises becomes the `__cause__` of the `ForceError`
//! the run ends with, so that the user sees their own traceback and keeps the states
//! computed before it; one the callback raises is the user's way of stopping, and is
//! re-raised unchanged once the core returns.

use std::cell::RefCell;
use std::rc::Rc;

use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

use curveflow::{Cause, Control, DrivingForce, Error, Observer, StepView};

use crate::errors::to_py;

/// Where a failing force callable leaves its Python exception.
#[derive(Clone, Default)]
pub struct PyForceSlot(Rc<RefCell<Option<PyErr>>>);

impl PyForceSlot {
    /// The mapped core error, caused by the callable's own exception if it raised one.
    pub fn take_or(&self, py: Python<'_>, e: Error) -> PyErr {
        let mapped = to_py(py, e);
        if let Some(raised) = self.0.borrow_mut().take() {
            mapped.set_cause(py, Some(raised));
        }
        mapped
    }
}

/// `f(x, y)` called once per evaluation with all nodes.
pub struct PyForce {
    callable: Py<PyAny>,
    slot: PyForceSlot,
}

impl PyForce {
    pub fn new(callable: Py<PyAny>, slot: PyForceSlot) -> Self {
        Self { callable, slot }
    }
}

impl DrivingForce for PyForce {
    fn evaluate(
        &mut self,
        x: &[f64],
        y: &[f64],
        _nx: &[f64],
        _ny: &[f64],
        out: &mut [f64],
    ) -> Result<(), Cause> {
        Python::attach(|py| {
            let mut call = || -> PyResult<Result<(), Cause>> {
                let result = self.callable.call1(
                    py,
                    (PyArray1::from_slice(py, x), PyArray1::from_slice(py, y)),
                )?;
                let numpy = py.import("numpy")?;
                let array = numpy.call_method1("asarray", (result, "float64"))?;
                let array = array.cast_into::<PyArray1<f64>>().map_err(|_| {
                    pyo3::exceptions::PyValueError::new_err("force returned a non-1-D array")
                });
                let array = match array {
                    Ok(a) => a,
                    Err(_) => {
                        return Ok(Err(Cause::Force(format!(
                            "the force callable must return an array of shape ({},), one value per node",
                            x.len()
                        ))))
                    }
                };
                if array.len() != x.len() {
                    return Ok(Err(Cause::Force(format!(
                        "the force callable returned {} values for {} nodes; it must return shape ({},)",
                        array.len(),
                        x.len(),
                        x.len()
                    ))));
                }
                let readonly = array.readonly();
                for (o, v) in out.iter_mut().zip(readonly.as_array().iter()) {
                    *o = *v;
                }
                Ok(Ok(()))
            };
            match call() {
                Ok(result) => result,
                Err(err) => {
                    let message = err.to_string();
                    *self.slot.0.borrow_mut() = Some(err);
                    Err(Cause::Force(format!("the force callable raised {message}")))
                }
            }
        })
    }
}

/// The per-step Python callback `callback(step, time, x, y, system_lengths, solves)`; a
/// truthy return value stops the run.
pub struct PyObserver {
    callback: Option<Py<PyAny>>,
    failure: Option<PyErr>,
}

impl PyObserver {
    pub fn new(callback: Option<Bound<'_, PyAny>>) -> Self {
        Self {
            callback: callback.map(Bound::unbind),
            failure: None,
        }
    }

    /// Re-raises an exception the callback raised (the run stopped there).
    pub fn raise_if_failed(&mut self) -> PyResult<()> {
        match self.failure.take() {
            Some(err) => Err(err),
            None => Ok(()),
        }
    }
}

impl Observer for PyObserver {
    fn observe(&mut self, view: &StepView<'_>) -> Control {
        let Some(callback) = &self.callback else {
            return Control::Continue;
        };
        Python::attach(|py| {
            let args = (
                view.step,
                view.time,
                PyArray1::from_slice(py, view.x),
                PyArray1::from_slice(py, view.y),
                PyArray1::from_slice(py, view.system_lengths),
                view.solves,
            );
            match callback.call1(py, args).and_then(|r| r.is_truthy(py)) {
                Ok(true) => Control::Stop,
                Ok(false) => Control::Continue,
                Err(err) => {
                    self.failure = Some(err);
                    Control::Stop
                }
            }
        })
    }
}
