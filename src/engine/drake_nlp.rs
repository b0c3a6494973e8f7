//! Drake's `MathematicalProgram` with SNOPT or IPOPT (`python/drake_nlp.py`), posed on
//! functions that stay in Rust: Python calls back into a Rust closure for the cost, the
//! constraints and their derivatives, so the reference solvers see exactly the problem the
//! project's own optimizer solves.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyCFunction, PyDict, PyTuple};

use super::EngineError;
use super::arrays::{self, Array};
use super::interpreter::{import, with_python};

/// min f(z) s.t. g_lower ≤ g(z) ≤ g_upper, z_lower ≤ z ≤ z_upper, from z0; n = z0.len(),
/// m = g_lower.len().
#[derive(Debug, Clone, PartialEq)]
pub struct NlpProblem {
    pub z0: Vec<f64>,
    pub z_lower: Vec<f64>,
    pub z_upper: Vec<f64>,
    pub g_lower: Vec<f64>,
    pub g_upper: Vec<f64>,
}

/// f, ∇f `(n)`, g `(m)` and ∂g/∂z `(m·n)`, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct NlpEvaluation {
    pub f: f64,
    pub gradient: Vec<f64>,
    pub g: Vec<f64>,
    pub jacobian: Vec<f64>,
}

/// What the reference solver returned.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct NlpResult {
    pub z: Vec<f64>,
    pub f: f64,
    pub max_violation: f64,
    pub success: bool,
    /// Drake's `SolutionResult`, e.g. `kSolutionFound`, or `time_limit` for a capped solve.
    pub status: String,
    pub solver: String,
    /// Distinct points evaluated.
    pub evaluations: usize,
    /// Wall time of `Solve` alone (s).
    pub seconds: f64,
}

/// The solvers Drake offers here, of `snopt` and `ipopt`.
pub fn available_nlp_solvers() -> Result<Vec<String>, EngineError> {
    with_python("drake_nlp.available_solvers", |py| {
        import(py, "drake_nlp")?
            .call_method0("available_solvers")?
            .extract()
    })
}

/// Solves `problem` with `solver` (`snopt` or `ipopt`), calling `evaluate` for every point;
/// with `time_limit_s`, stopped once that much wall time has passed, returning the best
/// feasible point evaluated so far with status `time_limit` (`python/drake_nlp.py`).
pub fn solve_nlp(
    problem: &NlpProblem,
    solver: &str,
    tolerance: f64,
    max_iterations: usize,
    time_limit_s: Option<f64>,
    evaluate: impl Fn(&[f64]) -> Result<NlpEvaluation, String> + Send + Sync + 'static,
) -> Result<NlpResult, EngineError> {
    let (n, m) = (problem.z0.len(), problem.g_lower.len());
    let call = "drake_nlp.solve";
    let (result, z) = with_python(call, |py| {
        let callback = PyCFunction::new_closure(
            py,
            Some(c"legible_nlp_evaluate"),
            None,
            move |args: &Bound<'_, PyTuple>,
                  _: Option<&Bound<'_, PyDict>>|
                  -> PyResult<Py<PyAny>> {
                let py = args.py();
                let z = Array::extract(&args.get_item(0)?)?.values;
                let value = evaluate(&z).map_err(PyRuntimeError::new_err)?;
                let jacobian =
                    arrays::vector(py, &value.jacobian).call_method1("reshape", (m, n))?;
                Ok((
                    value.f,
                    arrays::vector(py, &value.gradient),
                    arrays::vector(py, &value.g),
                    jacobian,
                )
                    .into_pyobject(py)?
                    .into_any()
                    .unbind())
            },
        )?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("solver", solver)?;
        kwargs.set_item("tolerance", tolerance)?;
        kwargs.set_item("max_iterations", max_iterations)?;
        kwargs.set_item("time_limit_s", time_limit_s)?;
        let arguments = (
            n,
            m,
            callback,
            arrays::vector(py, &problem.z0),
            arrays::vector(py, &problem.z_lower),
            arrays::vector(py, &problem.z_upper),
            arrays::vector(py, &problem.g_lower),
            arrays::vector(py, &problem.g_upper),
        );
        let result = import(py, "drake_nlp")?.call_method("solve", arguments, Some(&kwargs))?;
        let field = |key: &str| result.get_item(key);
        Ok((
            NlpResult {
                z: Vec::new(),
                f: field("f")?.extract()?,
                max_violation: field("max_violation")?.extract()?,
                success: field("success")?.extract()?,
                status: field("status")?.extract()?,
                solver: field("solver")?.extract()?,
                evaluations: field("evaluations")?.extract()?,
                seconds: field("seconds")?.extract()?,
            },
            Array::extract(&field("z")?)?,
        ))
    })?;
    Ok(NlpResult {
        z: z.expect(call, &[n])?,
        ..result
    })
}
