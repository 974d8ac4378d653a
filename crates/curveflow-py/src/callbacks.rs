//! Python inside the core's loop: the force `f(x, y)` or `f(x, y, nx, ny, t)`, the
//! curvature term's weight `g(x, y)`, the per-step callback, and the
//! interpreter's signals. The loop runs without the interpreter lock, so that other
//! Python threads (another run among them) go on meanwhile; these take it back for
//! each call.
//!
//! An `Exception` the force raises becomes the `__cause__` of the `ForceError` the run
//! ends with, so that the user sees their own traceback and keeps the states computed
//! before it. One the callback raises is the user's way of stopping, and is re-raised
//! unchanged once the core returns. A `KeyboardInterrupt` (Ctrl-C, noticed after every
//! step with a callback, and within [`SIGNAL_CHECK`] without one) or `SystemExit`
//! passes through unchanged from either; an interrupt carries the states computed so
//! far as `raw_solution`, which `curveflow.evolve` turns into its `solution`.

use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use numpy::{PyArray1, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;

use curveflow::{
    BeforeStep, Cause, Control, DrivingForce, Error, Observer, SavedState, Solution, StepView,
};
use pyo3::exceptions::{PyException, PyKeyboardInterrupt};

use crate::convert::{checkpoint_dict, solution_dict};
use crate::errors::to_py;

/// Where a failing force callable leaves its Python exception.
#[derive(Clone, Default)]
pub struct PyForceSlot(Arc<Mutex<Option<PyErr>>>);

impl PyForceSlot {
    /// The mapped core error, caused by the callable's own exception if it raised one; an
    /// interrupt or exit the callable raised, unchanged.
    pub fn take_or(&self, py: Python<'_>, e: Error) -> PyErr {
        let Some(raised) = self.0.lock().unwrap_or_else(PoisonError::into_inner).take() else {
            return to_py(py, e);
        };
        if !raised.is_instance_of::<PyException>(py) {
            if let Error::Breakdown(b) = &e {
                keep_states(py, &raised, &b.solution);
            }
            return raised;
        }
        let mapped = to_py(py, e);
        mapped.set_cause(py, Some(raised));
        mapped
    }
}

/// Hands an interrupted run's states to the Python layer on the interrupt itself.
fn keep_states(py: Python<'_>, err: &PyErr, solution: &Solution) {
    if err.is_instance_of::<PyKeyboardInterrupt>(py) {
        // The run did not end, it was cut short: no stop reason, as after a breakdown. An
        // exception instance takes attributes; if this one did not, the interrupt still
        // goes through, only without the states.
        if let Ok(raw) = solution_dict(py, solution) {
            if raw.set_item("stop", py.None()).is_ok() {
                let _ = err.value(py).setattr("raw_solution", raw);
            }
        }
    }
}

/// What a Python callable of the nodes gives, and so what it is called with.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// A force `f(x, y)`.
    Force,
    /// A force law `f(x, y, nx, ny, t)` of the position, the outer unit normal and time.
    Law,
    /// The curvature term's position weight `g(x, y)`.
    Weight,
    /// An anisotropy `μ(γ + γ'')` of the segments, `f(x, y, nx, ny, t)`.
    Anisotropy,
}

impl Role {
    fn name(self) -> &'static str {
        match self {
            Self::Force => "force",
            Self::Law => "force law",
            Self::Weight => "weight",
            Self::Anisotropy => "anisotropy",
        }
    }
}

/// A callable called once per evaluation with all nodes.
pub struct PyForce {
    callable: Py<PyAny>,
    slot: PyForceSlot,
    role: Role,
}

impl PyForce {
    pub fn new(callable: Py<PyAny>, slot: PyForceSlot, role: Role) -> Self {
        Self {
            callable,
            slot,
            role,
        }
    }
}

/// A force's values into the step's buffer of as many.
fn copy_values(array: &Bound<'_, PyArray1<f64>>, out: &mut [f64]) {
    let readonly = array.readonly();
    for (o, v) in out.iter_mut().zip(readonly.as_array().iter()) {
        *o = *v;
    }
}

impl DrivingForce for PyForce {
    fn evaluate(
        &mut self,
        t: f64,
        x: &[f64],
        y: &[f64],
        nx: &[f64],
        ny: &[f64],
        out: &mut [f64],
    ) -> Result<(), Cause> {
        let name = self.role.name();
        Python::attach(|py| {
            let mut call = || -> PyResult<Result<(), Cause>> {
                let (x, y) = (PyArray1::from_slice(py, x), PyArray1::from_slice(py, y));
                let result = if matches!(self.role, Role::Law | Role::Anisotropy) {
                    let (nx, ny) = (PyArray1::from_slice(py, nx), PyArray1::from_slice(py, ny));
                    self.callable.call1(py, (x, y, nx, ny, t))?
                } else {
                    self.callable.call1(py, (x, y))?
                };
                let result = result.into_bound(py);
                // A plain 1-D float64 array, what a NumPy force returns, needs none of the
                // checks below (it has no mask and is of the dtype they convert to): they cost
                // more than the copy at a thousand nodes.
                if result.is_exact_instance_of::<PyUntypedArray>() {
                    if let Ok(array) = result.cast::<PyArray1<f64>>() {
                        if array.len() == out.len() {
                            copy_values(array, out);
                            return Ok(Ok(()));
                        }
                    }
                }
                let numpy = py.import("numpy")?;
                // Checked before the conversion to float64, which would take text, drop an
                // imaginary part with only a warning, and read through a mask.
                if numpy
                    .getattr("ma")?
                    .call_method1("is_masked", (&result,))?
                    .is_truthy()?
                {
                    return Ok(Err(Cause::Force(format!(
                        "the {name} callable returned a masked array with masked values; \
                         it must give a finite value at every node"
                    ))));
                }
                let given = numpy.call_method1("asarray", (&result,))?;
                let dtype = given.getattr("dtype")?;
                let kind: String = dtype.getattr("kind")?.extract()?;
                if !matches!(kind.as_str(), "i" | "u" | "f") {
                    return Ok(Err(Cause::Force(format!(
                        "the {name} callable returned values of dtype {}; it must return real numbers",
                        dtype.str()?
                    ))));
                }
                let array = numpy.call_method1("asarray", (given, "float64"))?;
                let array = array.cast_into::<PyArray1<f64>>().map_err(|_| {
                    pyo3::exceptions::PyValueError::new_err("force returned a non-1-D array")
                });
                let array = match array {
                    Ok(a) => a,
                    Err(_) => {
                        return Ok(Err(Cause::Force(format!(
                            "the {name} callable must return an array of shape ({},), one value per node",
                            out.len()
                        ))))
                    }
                };
                if array.len() != out.len() {
                    return Ok(Err(Cause::Force(format!(
                        "the {name} callable returned {} values for {} nodes; it must return shape ({},)",
                        array.len(),
                        out.len(),
                        out.len()
                    ))));
                }
                copy_values(&array, out);
                Ok(Ok(()))
            };
            match call() {
                Ok(result) => result,
                Err(err) => {
                    let message = err.to_string();
                    *self.slot.0.lock().unwrap_or_else(PoisonError::into_inner) = Some(err);
                    Err(Cause::Force(format!(
                        "the {name} callable raised {message}"
                    )))
                }
            }
        })
    }
}

/// The name of the method by which a Python force object is shown the whole region before
/// every step (see [`region_watcher`]).
pub const OBSERVE_REGION: &str = "observe_region";

/// The [`BeforeStep`] hook of a force object with an [`OBSERVE_REGION`] method:
/// `force.observe_region(time, x, y, nodes)`, the region's nodes curve after curve (holes
/// clockwise) and each curve's node count, so that a force of the whole region (the
/// Chan–Vese means) is computed once a step from every curve, where each curve's call of
/// the force sees only its own nodes. An exception it raises ends the run as the force's
/// does (a `ForceError` with the exception as its cause).
pub fn region_watcher(method: Py<PyAny>, slot: PyForceSlot) -> BeforeStep {
    Box::new(move |time, x, y, parts| {
        Python::attach(|py| {
            // Signed, as NumPy's default integers: unsigned counts mixed with Python ints
            // (np.cumsum([0, *nodes])) turn into floats.
            let nodes: Vec<i64> = parts.iter().map(|p| p.nodes as i64).collect();
            let args = (
                time,
                PyArray1::from_slice(py, x),
                PyArray1::from_slice(py, y),
                PyArray1::from_vec(py, nodes),
            );
            method.call1(py, args).map(drop).map_err(|err| {
                let message = err.to_string();
                *slot.0.lock().unwrap_or_else(PoisonError::into_inner) = Some(err);
                Cause::Force(format!("the force's {OBSERVE_REGION} raised {message}"))
            })
        })
    })
}

/// The per-step Python callback `callback(step, time, x, y, system_lengths, solves,
/// curve_nodes)` (`curve_nodes` each curve's node count, in the order of `x`); a
/// truthy return value stops the run. And the optional `saved((step, time, x, y, area,
/// polygon_area, length, spacing_ratio, solves, step_sizes), (steps, solves,
/// condition_violations, halvings, sweeps, and the rejections by reason: error,
/// convergence, condition, crossing, degenerate, collapse, other), checkpoint)` that gets
/// every saved state (with an adaptive run's step sizes since the previous one), the
/// counters so far and the run's checkpoint there (a store streaming them); an exception it
/// raises stops the run and is re-raised.
pub struct PyObserver {
    callback: Option<Py<PyAny>>,
    saved: Option<Py<PyAny>>,
    failure: Option<PyErr>,
    next_signal_check: Instant,
}

/// How often a run without a callback takes the interpreter lock to look for Ctrl-C:
/// taking it after every step would cost a small step several per cent, and a person
/// does not notice 20 ms.
pub const SIGNAL_CHECK: Duration = Duration::from_millis(20);

impl PyObserver {
    pub fn new(callback: Option<Bound<'_, PyAny>>, saved: Option<Bound<'_, PyAny>>) -> Self {
        Self {
            callback: callback.map(Bound::unbind),
            saved: saved.map(Bound::unbind),
            failure: None,
            next_signal_check: Instant::now() + SIGNAL_CHECK,
        }
    }

    /// Re-raises an exception the callback raised or an interrupt (the run stopped
    /// there), an interrupt with the states of `result`.
    pub fn raise_if_failed(
        &mut self,
        py: Python<'_>,
        result: &curveflow::Result<Solution>,
    ) -> PyResult<()> {
        let Some(err) = self.failure.take() else {
            return Ok(());
        };
        match result {
            Ok(solution) => keep_states(py, &err, solution),
            Err(Error::Breakdown(b)) => keep_states(py, &err, &b.solution),
            Err(_) => {}
        }
        Err(err)
    }

    fn call(&self, py: Python<'_>, callback: &Py<PyAny>, view: &StepView<'_>) -> PyResult<bool> {
        let args = (
            view.step,
            view.time,
            PyArray1::from_slice(py, view.x),
            PyArray1::from_slice(py, view.y),
            PyArray1::from_slice(py, view.system_lengths),
            view.solves,
            view.curves.map_or_else(
                || vec![view.x.len()],
                |parts| parts.iter().map(|p| p.nodes).collect(),
            ),
        );
        let returned = callback.call1(py, args)?;
        returned.is_truthy(py).map_err(|err| {
            let typed = to_py(
                py,
                Error::Unsupported(format!(
                    "the callback returned {}, which is neither true nor false: return True to \
                     stop the run, False or None to go on",
                    returned
                        .bind(py)
                        .get_type()
                        .name()
                        .map_or_else(|_| "a value".to_owned(), |n| format!("a {n}"))
                )),
            );
            typed.set_cause(py, Some(err));
            typed
        })
    }
}

impl Observer for PyObserver {
    fn saved(&mut self, state: &SavedState<'_>) -> Control {
        let Some(saved) = &self.saved else {
            return Control::Continue;
        };
        if self.failure.is_some() {
            return Control::Stop; // a save failed: the run stops and writes no more
        }
        Python::attach(|py| {
            let args = (
                state.step,
                state.time,
                PyArray1::from_slice(py, state.x),
                PyArray1::from_slice(py, state.y),
                state.area,
                state.polygon_area,
                state.length,
                state.spacing_ratio,
                state.solves,
                PyArray1::from_slice(py, state.step_sizes),
            );
            let stats = state.stats;
            let r = &stats.rejected;
            let counters = [
                stats.steps,
                stats.solves,
                stats.condition_violations,
                stats.halvings,
                stats.sweeps,
                r.error,
                r.convergence,
                r.condition,
                r.crossing,
                r.degenerate,
                r.collapse,
                r.other,
            ];
            let call = checkpoint_dict(py, &state.checkpoint())
                .and_then(|checkpoint| saved.call1(py, (args, counters, checkpoint)));
            match call {
                Ok(_) => Control::Continue,
                Err(err) => {
                    self.failure = Some(err);
                    Control::Stop
                }
            }
        })
    }

    fn observe(&mut self, view: &StepView<'_>) -> Control {
        if self.callback.is_none() {
            let now = Instant::now();
            if now < self.next_signal_check {
                return Control::Continue;
            }
            self.next_signal_check = now + SIGNAL_CHECK;
        }
        Python::attach(|py| {
            let outcome = match &self.callback {
                Some(callback) => self.call(py, callback, view),
                None => Ok(false),
            };
            match outcome.and_then(|stop| py.check_signals().map(|()| stop)) {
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
