//! `curveflow._core`: NumPy conversion and error mapping around the `curveflow` crate.
//! Every function hands off to the core; nothing numerical happens here.

mod callbacks;
mod chan_vese;
mod convert;
mod errors;

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use curveflow::diagnostics::{self, NodalErrorNorm, ScalarErrorNorm};
use curveflow::{
    evolve, geometry, label_polygons as label_polygons_in, shapes, topology, Adaptive,
    AdaptiveState, Anisotropy, ConditionPolicy, ConstantForce, CrossingPolicy, CurvatureFlow,
    CurvatureStepper, CurvatureTerm, Error, InitialGuess, Iteration, MakeStepper,
    PentadiagonalSolver, PolygonRings, Redistribution, RegionStepper, RunOptions, Scheme,
    Stationary, StepSize, Stepper, StructurePreservingStepper, SurfaceDiffusionOptions,
    SurfaceDiffusionScheme, SurfaceDiffusionStepper, TangentialVelocity, TopologyMode,
    TopologyOptions, WindSpread,
};

use callbacks::{PyForceSlot, PyObserver, Role};
use convert::{curve_from, solution_dict, NodeFunctionMaker};
use errors::to_py;

/// Two 1-D arrays returned together (coordinates, or lengths and curvatures).
type ArrayPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// Raises the typed error of the first problem that makes the nodes unusable as a curve.
#[pyfunction]
fn validate_curve(
    py: Python<'_>,
    x: PyReadonlyArray1<'_, f64>,
    y: PyReadonlyArray1<'_, f64>,
) -> PyResult<()> {
    curve_from(py, &x, &y).map(drop)
}

/// Raises the typed error of an anisotropy `(m, strength, angle, mobility)` whose energy
/// or stiffness is not positive in every direction.
#[pyfunction]
fn check_anisotropy(
    py: Python<'_>,
    m: u32,
    strength: f64,
    angle: f64,
    mobility: Option<f64>,
) -> PyResult<()> {
    convert::anisotropy_from(py, (m, strength, angle, mobility)).map(drop)
}

/// Raises the typed error of a wind law's direction `(ux, uy)` or length-to-breadth ratio.
#[pyfunction]
fn check_wind(py: Python<'_>, ux: f64, uy: f64, length_to_breadth: f64) -> PyResult<()> {
    let rate = Box::new(ConstantForce(1.0));
    WindSpread::new(rate, (ux, uy), length_to_breadth)
        .map(drop)
        .map_err(|e| to_py(py, e))
}

/// Nodes of a built-in shape.
#[pyfunction]
fn shape<'py>(py: Python<'py>, name: &str, n: usize, params: Vec<f64>) -> PyResult<ArrayPair<'py>> {
    let curve = shapes::by_name(name, n, &params).map_err(|e| to_py(py, e))?;
    let (x, y) = curve.into_xy();
    Ok((PyArray1::from_vec(py, x), PyArray1::from_vec(py, y)))
}

/// Every built-in shape: (name, ([(parameter, default)], description)).
#[pyfunction]
fn shape_catalog() -> ShapeCatalog {
    shapes::CATALOG
        .iter()
        .map(|s| (s.name, (s.params.to_vec(), s.about)))
        .collect()
}

type ShapeCatalog = Vec<(&'static str, (Vec<(&'static str, f64)>, &'static str))>;

/// (4.5)/(4.12)/(4.13): nodal errors and segment lengths of shape (levels, n).
#[pyfunction]
fn nodal_error_norm(
    errors: numpy::PyReadonlyArray2<'_, f64>,
    lengths: numpy::PyReadonlyArray2<'_, f64>,
    dt: f64,
) -> PyResult<f64> {
    let (e, h) = (errors.as_array(), lengths.as_array());
    if e.shape() != h.shape() {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "errors have shape {:?} but lengths {:?}; they must match",
            e.shape(),
            h.shape()
        )));
    }
    let mut norm = NodalErrorNorm::default();
    for (er, hr) in e.rows().into_iter().zip(h.rows()) {
        norm.add(dt, &er.to_vec(), &hr.to_vec());
    }
    Ok(norm.value())
}

/// (4.6): one scalar error per time level.
#[pyfunction]
fn scalar_error_norm(errors: PyReadonlyArray1<'_, f64>, dt: f64) -> PyResult<f64> {
    let mut norm = ScalarErrorNorm::default();
    for &e in errors.as_slice()? {
        norm.add(dt, e);
    }
    Ok(norm.value())
}

/// (4.9): experimental order of convergence.
#[pyfunction]
fn eoc(coarse: f64, fine: f64) -> f64 {
    diagnostics::eoc(coarse, fine)
}

/// Geometry of a polygon: (length, polygon area, fourth-order area).
#[pyfunction]
fn measures(
    x: PyReadonlyArray1<'_, f64>,
    y: PyReadonlyArray1<'_, f64>,
) -> PyResult<(f64, f64, f64)> {
    let (x, y) = (x.as_slice()?, y.as_slice()?);
    Ok((
        geometry::length(x, y),
        geometry::polygon_area(x, y),
        geometry::fourth_order_area(x, y),
    ))
}

/// Whether a polygon runs counter-clockwise, a figure-eight counting as such.
#[pyfunction]
fn is_counter_clockwise(
    x: PyReadonlyArray1<'_, f64>,
    y: PyReadonlyArray1<'_, f64>,
) -> PyResult<bool> {
    Ok(geometry::is_counter_clockwise(x.as_slice()?, y.as_slice()?))
}

/// `L² / (4π A)` of each (length, signed area) pair; infinite where the area vanishes.
#[pyfunction]
fn isoperimetric_ratio<'py>(
    py: Python<'py>,
    lengths: PyReadonlyArray1<'py, f64>,
    areas: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (lengths, areas) = (lengths.as_slice()?, areas.as_slice()?);
    if lengths.len() != areas.len() {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "{} lengths but {} areas",
            lengths.len(),
            areas.len()
        )));
    }
    let ratios = lengths
        .iter()
        .zip(areas)
        .map(|(&l, &a)| geometry::isoperimetric_ratio(l, a))
        .collect();
    Ok(PyArray1::from_vec(py, ratios))
}

/// Segment lengths and curvatures (2.3); segment `i` joins node `i-1` to node `i`.
#[pyfunction]
fn segment_curvatures<'py>(
    py: Python<'py>,
    x: PyReadonlyArray1<'py, f64>,
    y: PyReadonlyArray1<'py, f64>,
) -> PyResult<ArrayPair<'py>> {
    let curve = curve_from(py, &x, &y)?;
    let n = curve.len();
    let z = || vec![0.0; n];
    let (mut h, mut k) = (z(), z());
    // `curve_from` has rejected coincident nodes, so every length is positive.
    geometry::segment_curvatures(curve.x(), curve.y(), &mut h, &mut k);
    Ok((PyArray1::from_vec(py, h), PyArray1::from_vec(py, k)))
}

/// The curves of a run: one curve (`region` false), reversed to counter-clockwise if it is
/// clockwise (and the flag says so), or a region's curves as the Python layer oriented
/// them (outer counter-clockwise, holes clockwise).
fn run_curves(
    py: Python<'_>,
    curves: &[(PyReadonlyArray1<'_, f64>, PyReadonlyArray1<'_, f64>)],
    region: bool,
) -> PyResult<(Vec<curveflow::Curve>, bool)> {
    let mut out = Vec::with_capacity(curves.len());
    for (x, y) in curves {
        out.push(curve_from(py, x, y)?);
    }
    if region || out.len() != 1 {
        return Ok((out, false));
    }
    let (curve, reoriented) = out.remove(0).into_counter_clockwise();
    Ok((vec![curve], reoriented))
}

/// The topology options of `(mode, contact distance)`.
fn topology_from(py: Python<'_>, topology: (&str, f64)) -> PyResult<TopologyOptions> {
    let options = TopologyOptions {
        mode: TopologyMode::from_name(topology.0).map_err(|e| to_py(py, e))?,
        contact: topology.1,
    };
    options.validate().map_err(|e| to_py(py, e))?;
    Ok(options)
}

/// Runs the curvature–force flow on a curve or a region (`curves`, each `(x, y)`); returns
/// the solution as a dict of arrays. `threads` caps the threads a region's curves are
/// stepped on (a Python force runs them on one: the interpreter's lock would serialise them).
#[pyfunction]
#[pyo3(signature = (curves, *, region, topology, threads, eps, force, alpha, weights, scheme,
                    dt, rtol, atol, t_end, save_every, save_at, tol, max_iter, initial_guess,
                    condition, crossing, callback, saved, resume, weight=None, anisotropy=None,
                    anisotropy_function=None, power=1.0, stationary=None, max_speed=None))]
#[allow(clippy::too_many_arguments)]
fn evolve_curvature<'py>(
    py: Python<'py>,
    curves: Vec<(PyReadonlyArray1<'py, f64>, PyReadonlyArray1<'py, f64>)>,
    region: bool,
    topology: (&str, f64),
    threads: usize,
    eps: f64,
    force: Bound<'py, PyAny>,
    alpha: Option<PyReadonlyArray1<'py, f64>>,
    weights: Option<(f64, f64, f64, f64)>,
    scheme: &str,
    dt: Option<f64>,
    rtol: f64,
    atol: f64,
    t_end: f64,
    save_every: usize,
    save_at: Vec<f64>,
    tol: f64,
    max_iter: usize,
    initial_guess: &str,
    condition: &str,
    crossing: &str,
    callback: Option<Bound<'py, PyAny>>,
    saved: Option<Bound<'py, PyAny>>,
    resume: Option<(usize, Bound<'py, PyDict>)>,
    weight: Option<Bound<'py, PyAny>>,
    anisotropy: Option<(u32, f64, f64, Option<f64>)>,
    anisotropy_function: Option<Bound<'py, PyAny>>,
    power: f64,
    stationary: Option<(f64, f64)>,
    max_speed: Option<f64>,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    let scheme = Scheme::from_name(scheme).map_err(|e| to_py(py, e))?;
    let crossing = CrossingPolicy::from_name(crossing).map_err(|e| to_py(py, e))?;
    let initial_guess = InitialGuess::from_name(initial_guess).map_err(|e| to_py(py, e))?;
    let condition = ConditionPolicy::from_name(condition).map_err(|e| to_py(py, e))?;
    let topology = topology_from(py, topology)?;
    let (curves, reoriented) = run_curves(py, &curves, region)?;
    let tangential = match (alpha, weights) {
        (Some(values), _) => TangentialVelocity::Prescribed(values.as_slice()?.to_vec()),
        (None, Some((eps1, kappa1, kappa2, eps2))) => {
            let weights = Redistribution {
                eps1,
                kappa1,
                kappa2,
                eps2,
            };
            match max_speed {
                Some(limit) => TangentialVelocity::Bounded(weights, limit),
                None => TangentialVelocity::Redistribution(weights),
            }
        }
        (None, None) => TangentialVelocity::None,
    };
    let tangential = if reoriented {
        tangential.reversed()
    } else {
        tangential
    };
    let slot = PyForceSlot::default();
    let forces = NodeFunctionMaker::new(py, &force, &slot, Role::Force)?;
    let weight = weight
        .map(|w| NodeFunctionMaker::new(py, &w, &slot, Role::Weight))
        .transpose()?;
    let anisotropy_function = anisotropy_function
        .map(|f| NodeFunctionMaker::new(py, &f, &slot, Role::Anisotropy))
        .transpose()?;
    // A hole's stepper sees the normal turned by π: γ(θ + π) is the m-fold form of angle θ0 − π.
    let anisotropy: Option<(Anisotropy, Anisotropy)> = anisotropy
        .map(|(m, strength, angle, mobility)| -> PyResult<_> {
            Ok((
                convert::anisotropy_from(py, (m, strength, angle, mobility))?,
                convert::anisotropy_from(
                    py,
                    (m, strength, angle - std::f64::consts::PI, mobility),
                )?,
            ))
        })
        .transpose()?;
    let watcher = forces.region_watcher(py)?;
    let calls_python = forces.calls_python()
        || weight.as_ref().is_some_and(NodeFunctionMaker::calls_python)
        || anisotropy_function.is_some();
    let threads = if calls_python { 1 } else { threads };
    let iteration = Iteration {
        tol,
        max_iter,
        initial_guess,
    };
    let make: MakeStepper<CurvatureStepper> = Box::new(move |curve, hole| {
        let flow = CurvatureFlow {
            eps,
            force: forces.make(hole),
            term: CurvatureTerm {
                weight: weight.as_ref().map(|w| w.make(hole)),
                anisotropy: anisotropy.map(|(outer, inner)| if hole { inner } else { outer }),
                anisotropy_function: anisotropy_function.as_ref().map(|f| f.make(hole)),
                power,
            },
        };
        Ok(
            CurvatureStepper::new(curve, flow, tangential.clone(), scheme, iteration)?
                .with_crossing(crossing),
        )
    });
    let mut stepper =
        RegionStepper::new(&curves, make, topology, threads).map_err(|e| slot.take_or(py, e))?;
    if region {
        stepper = stepper.with_region_checkpoints();
    }
    if let Some(watcher) = watcher {
        stepper = stepper.with_before_step(watcher);
    }
    // Events are dated from the region's own clock: a fixed run's grid time, or the time an
    // adaptive run's checkpoint carries; a region's checkpoint puts back its own clock (the sum
    // of its steps, which for step doubling's half steps differs from the loop's in round-off).
    if let (Some(dt), Some((first_step, _))) = (dt, &resume) {
        stepper.set_time(*first_step as f64 * dt);
    }
    let (first_step, resume_adaptive) = restore(py, &mut stepper, resume)?;
    if let (Some(state), false) = (&resume_adaptive, region) {
        stepper.set_time(state.time);
    }
    let options = RunOptions {
        step_size: step_size(dt, rtol, atol),
        save_every,
        save_at,
        condition,
        first_step,
        resume_adaptive,
        keep_states: saved.is_none(),
        stationary: stationary.map(stationary_rule),
        ..RunOptions::new(0.0, t_end)
    };
    let mut observer = PyObserver::new(callback, saved);
    let result = py.detach(|| evolve(&mut stepper, &options, &mut observer));
    observer.raise_if_failed(py, &result)?;
    finish(py, result, reoriented, region, &stepper, &slot)
}

/// Runs the surface-diffusion flow by `scheme` on a curve or a region of independent
/// curves (no topological changes); `weights = None` is no redistribution, and
/// `gauss_seidel = (tol, max_sweeps)` selects the paper's iterative solver instead of the
/// direct one.
#[pyfunction]
#[pyo3(signature = (curves, *, region, threads, scheme, weights, gauss_seidel, dt, rtol, atol,
                    t_end, save_every, save_at, callback, saved, resume, stationary=None))]
#[allow(clippy::too_many_arguments)]
fn evolve_surface_diffusion<'py>(
    py: Python<'py>,
    curves: Vec<(PyReadonlyArray1<'py, f64>, PyReadonlyArray1<'py, f64>)>,
    region: bool,
    threads: usize,
    scheme: &str,
    weights: Option<(f64, f64, f64, f64)>,
    gauss_seidel: Option<(f64, u32)>,
    dt: Option<f64>,
    rtol: f64,
    atol: f64,
    t_end: f64,
    save_every: usize,
    save_at: Vec<f64>,
    callback: Option<Bound<'py, PyAny>>,
    saved: Option<Bound<'py, PyAny>>,
    resume: Option<(usize, Bound<'py, PyDict>)>,
    stationary: Option<(f64, f64)>,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    let scheme = SurfaceDiffusionScheme::from_name(scheme).map_err(|e| to_py(py, e))?;
    let (curves, reoriented) = run_curves(py, &curves, region)?;
    let redistribution = weights.map(|(eps1, kappa1, kappa2, eps2)| Redistribution {
        eps1,
        kappa1,
        kappa2,
        eps2,
    });
    let solver = match gauss_seidel {
        Some((tol, max_sweeps)) => PentadiagonalSolver::GaussSeidel { tol, max_sweeps },
        None => PentadiagonalSolver::Direct,
    };
    let keep_states = saved.is_none();
    let run_from = |(first_step, resume_adaptive)| RunOptions {
        step_size: step_size(dt, rtol, atol),
        save_every,
        save_at: save_at.clone(),
        first_step,
        resume_adaptive,
        keep_states,
        stationary: stationary.map(stationary_rule),
        ..RunOptions::new(0.0, t_end)
    };
    let mut observer = PyObserver::new(callback, saved);
    // Surface diffusion moves a curve the same whichever way it runs, so a hole's stepper,
    // which sees it counter-clockwise, needs nothing else.
    let off = TopologyOptions::new(TopologyMode::Off);
    let (result, rotation_index) = match scheme {
        SurfaceDiffusionScheme::SemiImplicit => {
            let options = SurfaceDiffusionOptions {
                redistribution: redistribution.unwrap_or(Redistribution::NONE),
                solver,
            };
            let make: MakeStepper<SurfaceDiffusionStepper> =
                Box::new(move |curve, _| SurfaceDiffusionStepper::new(curve, options));
            let mut stepper =
                RegionStepper::new(&curves, make, off, threads).map_err(|e| to_py(py, e))?;
            let run = run_from(restore(py, &mut stepper, resume)?);
            let mut result = py.detach(|| evolve(&mut stepper, &run, &mut observer));
            finish_region(&mut result, region, &stepper);
            (result, stepper.single().map(|s| s.rotation_index()))
        }
        SurfaceDiffusionScheme::StructurePreserving => {
            let make: MakeStepper<StructurePreservingStepper> = Box::new(move |curve, _| {
                StructurePreservingStepper::new(curve, redistribution, solver)
            });
            let mut stepper =
                RegionStepper::new(&curves, make, off, threads).map_err(|e| to_py(py, e))?;
            let run = run_from(restore(py, &mut stepper, resume)?);
            let mut result = py.detach(|| evolve(&mut stepper, &run, &mut observer));
            finish_region(&mut result, region, &stepper);
            (result, stepper.single().map(|s| s.rotation_index()))
        }
    };
    observer.raise_if_failed(py, &result)?;
    let dict = finish_dict(py, result, reoriented, &PyForceSlot::default())?;
    dict.set_item("rotation_index", rotation_index)?;
    Ok(dict)
}

/// Fixed steps of `dt`, or without it adaptive ones to `rtol` and `atol`.
fn step_size(dt: Option<f64>, rtol: f64, atol: f64) -> StepSize {
    match dt {
        Some(dt) => StepSize::Fixed(dt),
        None => StepSize::Adaptive(Adaptive {
            rtol,
            atol,
            first_dt: None,
        }),
    }
}

/// The stopping rule of `(window, tol)`, which the core validates with the run's options.
fn stationary_rule((window, tol): (f64, f64)) -> Stationary {
    Stationary { window, tol }
}

/// Puts a continued run's state back (`resume = (steps taken, checkpoint dict)`); returns
/// the steps already taken (0 for a new run) and an adaptive run's time and controller.
fn restore(
    py: Python<'_>,
    stepper: &mut dyn Stepper,
    resume: Option<(usize, Bound<'_, PyDict>)>,
) -> PyResult<(usize, Option<AdaptiveState>)> {
    let Some((first_step, checkpoint)) = resume else {
        return Ok((0, None));
    };
    let checkpoint = convert::checkpoint_from(&checkpoint)?;
    stepper.restore(&checkpoint).map_err(|e| to_py(py, e))?;
    let adaptive = AdaptiveState::read(&checkpoint).map_err(|e| to_py(py, e))?;
    Ok((first_step, adaptive))
}

/// A region run's solution (or a breakdown's) with its event log and lineage; a run of one
/// curve (`region` false) keeps the solution of one curve.
fn finish_region<S: Stepper + Send>(
    result: &mut curveflow::Result<curveflow::Solution>,
    region: bool,
    stepper: &RegionStepper<S>,
) {
    let sol = match result {
        Ok(sol) => sol,
        Err(Error::Breakdown(b)) => &mut b.solution,
        Err(_) => return,
    };
    if region {
        stepper.finish(sol);
    } else {
        sol.curves.clear();
    }
}

/// [`finish_region`], then [`finish_dict`].
fn finish<'py, S: Stepper + Send>(
    py: Python<'py>,
    mut result: curveflow::Result<curveflow::Solution>,
    reoriented: bool,
    region: bool,
    stepper: &RegionStepper<S>,
    slot: &PyForceSlot,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    finish_region(&mut result, region, stepper);
    finish_dict(py, result, reoriented, slot)
}

/// The solution dict of a finished run, or its error with the orientation recorded.
fn finish_dict<'py>(
    py: Python<'py>,
    result: curveflow::Result<curveflow::Solution>,
    reoriented: bool,
    slot: &PyForceSlot,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    match result {
        Ok(mut sol) => {
            sol.reoriented = reoriented;
            solution_dict(py, &sol)
        }
        Err(Error::Breakdown(mut b)) => {
            b.solution.reoriented = reoriented;
            Err(slot.take_or(py, Error::Breakdown(b)))
        }
        Err(e) => Err(slot.take_or(py, e)),
    }
}

/// The first place where a region's curves cross or touch each other or themselves:
/// `(curve, segment, other curve, other segment, x, y)`, or `None`.
#[pyfunction]
fn first_crossing(
    curves: Vec<(PyReadonlyArray1<'_, f64>, PyReadonlyArray1<'_, f64>)>,
) -> PyResult<Option<topology::Crossing>> {
    let mut slices = Vec::with_capacity(curves.len());
    for (x, y) in &curves {
        slices.push((x.as_slice()?, y.as_slice()?));
    }
    Ok(topology::first_crossing(&slices))
}

/// How many of the other curves wind around each curve's first node.
#[pyfunction]
fn nesting_depths(
    curves: Vec<(PyReadonlyArray1<'_, f64>, PyReadonlyArray1<'_, f64>)>,
) -> PyResult<Vec<usize>> {
    let mut slices = Vec::with_capacity(curves.len());
    for (x, y) in &curves {
        let (x, y) = (x.as_slice()?, y.as_slice()?);
        if x.is_empty() || x.len() != y.len() {
            return Err(pyo3::exceptions::PyValueError::new_err(
                "nesting_depths takes curves of at least one node, x and y of one length",
            ));
        }
        slices.push((x, y));
    }
    Ok(topology::nesting_depths(&slices))
}

/// Winding number of the closed polygon `(x, y)` around each point `(px, py)`.
#[pyfunction]
fn winding_numbers(
    x: PyReadonlyArray1<'_, f64>,
    y: PyReadonlyArray1<'_, f64>,
    px: PyReadonlyArray1<'_, f64>,
    py_: PyReadonlyArray1<'_, f64>,
) -> PyResult<Vec<i64>> {
    let (x, y) = (x.as_slice()?, y.as_slice()?);
    Ok(px
        .as_slice()?
        .iter()
        .zip(py_.as_slice()?)
        .map(|(&a, &b)| topology::reconnect::winding_number(x, y, (a, b)))
        .collect())
}

/// The label image of polygons with holes, `rows × cols` `int32`: polygon `k` is
/// `rings[k]` rings, its outer ring then its holes, of `nodes[i]` nodes each in order through
/// the `(row, col)` positions.
#[pyfunction]
fn label_polygons<'py>(
    py: Python<'py>,
    shape: (usize, usize),
    row: PyReadonlyArray1<'_, f64>,
    col: PyReadonlyArray1<'_, f64>,
    nodes: Vec<usize>,
    rings: Vec<usize>,
) -> PyResult<Bound<'py, PyArray2<i32>>> {
    let (row, col) = chan_vese::nodes(py, &row, &col)?;
    let ranges = chan_vese::ranges(py, Some(nodes), row.len())?;
    let total: usize = rings.iter().sum();
    if total != ranges.len() || rings.contains(&0) {
        return Err(to_py(
            py,
            Error::Unsupported(format!(
                "polygons of {rings:?} rings need {total} rings, each polygon one or more,                  but {} are given",
                ranges.len()
            )),
        ));
    }
    let mut given = ranges.into_iter();
    let polygons: Vec<PolygonRings> = rings
        .iter()
        .map(|&n| {
            let mut polygon = given.by_ref().take(n);
            let outer = polygon.next().unwrap_or(0..0);
            PolygonRings {
                outer,
                holes: polygon.collect(),
            }
        })
        .collect();
    let labels =
        label_polygons_in(shape.0, shape.1, row, col, &polygons).map_err(|e| to_py(py, e))?;
    PyArray1::from_vec(py, labels).reshape([shape.0, shape.1])
}

/// The names of the topology options, in the order the docs give them.
#[pyfunction]
fn topology_names() -> Vec<&'static str> {
    [TopologyMode::On, TopologyMode::Off, TopologyMode::KeepApart]
        .iter()
        .map(|m| m.name())
        .collect()
}

/// The scheme names, in the paper's order.
#[pyfunction]
fn scheme_names() -> Vec<&'static str> {
    Scheme::ALL.iter().map(|s| s.name()).collect()
}

/// The surface-diffusion scheme names, the default first.
#[pyfunction]
fn surface_diffusion_scheme_names() -> Vec<&'static str> {
    SurfaceDiffusionScheme::ALL
        .iter()
        .map(|s| s.name())
        .collect()
}

/// The extension module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("MAX_NODES", curveflow::Curve::MAX_NODES)?;
    m.add("MAX_STEPS", curveflow::RunOptions::MAX_STEPS)?;
    m.add_function(wrap_pyfunction!(validate_curve, m)?)?;
    m.add_function(wrap_pyfunction!(check_anisotropy, m)?)?;
    m.add_function(wrap_pyfunction!(check_wind, m)?)?;
    m.add_function(wrap_pyfunction!(shape, m)?)?;
    m.add_function(wrap_pyfunction!(shape_catalog, m)?)?;
    m.add_function(wrap_pyfunction!(nodal_error_norm, m)?)?;
    m.add_function(wrap_pyfunction!(scalar_error_norm, m)?)?;
    m.add_function(wrap_pyfunction!(eoc, m)?)?;
    m.add_function(wrap_pyfunction!(measures, m)?)?;
    m.add_function(wrap_pyfunction!(is_counter_clockwise, m)?)?;
    m.add_function(wrap_pyfunction!(isoperimetric_ratio, m)?)?;
    m.add_function(wrap_pyfunction!(segment_curvatures, m)?)?;
    m.add_function(wrap_pyfunction!(evolve_curvature, m)?)?;
    m.add_function(wrap_pyfunction!(evolve_surface_diffusion, m)?)?;
    m.add_function(wrap_pyfunction!(scheme_names, m)?)?;
    m.add_function(wrap_pyfunction!(first_crossing, m)?)?;
    m.add_function(wrap_pyfunction!(nesting_depths, m)?)?;
    m.add_function(wrap_pyfunction!(winding_numbers, m)?)?;
    m.add_function(wrap_pyfunction!(label_polygons, m)?)?;
    m.add_function(wrap_pyfunction!(topology_names, m)?)?;
    m.add("DEFAULT_CONTACT", TopologyOptions::DEFAULT_CONTACT)?;
    m.add_function(wrap_pyfunction!(surface_diffusion_scheme_names, m)?)?;
    m.add_class::<chan_vese::PyRegionStatistics>()?;
    m.add_class::<chan_vese::PyChanVeseForce>()?;
    Ok(())
}
