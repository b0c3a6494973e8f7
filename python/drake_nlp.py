"""Reference NLP solves through Drake's MathematicalProgram (SNOPT or IPOPT), to benchmark
legible's own optimizer on exactly the same problem:

    minimize    f(z)                      z in R^n
    subject to  g_lower <= g(z) <= g_upper  (m rows; equal bounds make an equality; +-inf allowed)
                z_lower <= z <= z_upper
    start       z0

The problem's functions live in Rust and arrive here as one callable,
evaluate(z (n,)) -> (f: float, grad_f (n,), g (m,), jac_g (m, n)). It is expensive, so it is
called once per distinct z: the cost and the constraint that Drake asks for separately at the
same point are both served from the last result.
"""

import contextlib
import logging
import time

import numpy as np
from pydrake.autodiffutils import AutoDiffXd, ExtractGradient, ExtractValue, InitializeAutoDiff
from pydrake.solvers import IpoptSolver, MathematicalProgram, SnoptSolver, SolverOptions

_SOLVERS = {"snopt": SnoptSolver, "ipopt": IpoptSolver}

# A point counts as feasible for the best-so-far of a capped solve within this violation (the
# oracle's endpoint and budget tolerances are of this order).
FEASIBLE_WITHIN = 1e-4


class _TimeLimit(Exception):
    """Raised from inside evaluate once the time limit has passed, to stop the solver."""


def available_solvers() -> list[str]:
    """The names in ["snopt", "ipopt"] whose Drake solver is available and enabled here."""
    return [name for name, cls in _SOLVERS.items() if cls().available() and cls().enabled()]


def _options(solver: str, tolerance: float, max_iterations: int) -> SolverOptions:
    """Optimality and feasibility tolerances and the (major) iteration limit for the solver.
    Drake's SNOPT and IPOPT wrappers reject unknown option names at Solve."""
    options = SolverOptions()
    if solver == "snopt":
        sid = SnoptSolver.id()
        options.SetOption(sid, "Major optimality tolerance", float(tolerance))
        options.SetOption(sid, "Major feasibility tolerance", float(tolerance))
        options.SetOption(sid, "Major iterations limit", int(max_iterations))
    else:
        sid = IpoptSolver.id()
        options.SetOption(sid, "tol", float(tolerance))
        options.SetOption(sid, "constr_viol_tol", float(tolerance))
        options.SetOption(sid, "max_iter", int(max_iterations))
    return options


@contextlib.contextmanager
def _quiet_drake_log():
    """Keeps Drake's solver warnings (e.g. IPOPT's iteration-limit hint) off the console; the
    returned status says the same."""
    logger = logging.getLogger("drake")
    level = logger.level
    logger.setLevel(logging.ERROR)
    try:
        yield
    finally:
        logger.setLevel(level)


def _vector(name: str, value, size: int) -> np.ndarray:
    """value as a float array (size,), or ValueError naming it."""
    array = np.array(value, dtype=float)
    if array.shape != (size,):
        raise ValueError(f"{name} has shape {array.shape}, expected ({size},)")
    return array


def _violation(x: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> float:
    """Largest amount by which x (k,) leaves [lower, upper] (k,); 0 when inside."""
    return float(np.max(np.concatenate([[0.0], lower - x, x - upper])))


class _CachedProblem:
    """Serves f, grad_f, g, jac_g at z from the last evaluate call when z repeats exactly.

    evaluations counts evaluate calls; requests counts what the cost and the constraint asked
    for. error keeps the first exception raised while evaluating, which Drake's SNOPT wrapper
    turns into a RuntimeError, so that solve can raise it as it was.
    """

    def __init__(self, evaluate, n: int, m: int, bounds=None, deadline=None):
        self._evaluate, self._n, self._m = evaluate, n, m
        self._z = None
        self._out = None
        self.evaluations = 0
        self.requests = 0
        self.error = None
        # (z_lower, z_upper, g_lower, g_upper), for the best feasible point seen; the
        # perf_counter() time after which evaluating raises _TimeLimit.
        self._bounds, self._deadline = bounds, deadline
        self.best = None  # (f, z) of the feasible point of least f evaluated so far

    def at(self, z: np.ndarray) -> tuple:
        """(f: float, grad_f (n,), g (m,), jac_g (m, n)) at z (n,)."""
        self.requests += 1
        if self._z is not None and np.array_equal(z, self._z):
            return self._out
        try:
            if self._deadline is not None and time.perf_counter() > self._deadline:
                raise _TimeLimit()
            self.evaluations += 1
            out = self._evaluate(z.copy())
            self._out = self._check(out)
        except Exception as error:
            if self.error is None:
                self.error = error
            raise
        self._z = z.copy()
        self._keep_if_best(self._z, self._out)
        return self._out

    def _keep_if_best(self, z: np.ndarray, out: tuple) -> None:
        if self._bounds is None:
            return
        z_lower, z_upper, g_lower, g_upper = self._bounds
        f, _, g, _ = out
        violation = max(_violation(g, g_lower, g_upper), _violation(z, z_lower, z_upper))
        if violation <= FEASIBLE_WITHIN and (self.best is None or f < self.best[0]):
            self.best = (f, z)

    def _check(self, out) -> tuple:
        """evaluate's result as float copies (a Rust binding may reuse its buffers), or
        ValueError naming the array whose shape is wrong."""
        if not isinstance(out, tuple | list) or len(out) != 4:
            raise ValueError("evaluate must return (f, grad_f, g, jac_g)")
        n, m = self._n, self._m
        f, grad_f, g, jac_g = (np.array(a, dtype=float) for a in out)
        for name, array, shape in (("f", f, ()), ("grad_f", grad_f, (n,)), ("g", g, (m,)),
                                   ("jac_g", jac_g, (m, n))):
            if array.shape != shape:
                raise ValueError(f"evaluate returned {name} of shape {array.shape}, "
                                 f"expected {shape}")
        return float(f), grad_f, g, jac_g

    @staticmethod
    def _split(z: np.ndarray) -> tuple:
        """Drake's input as (values (n,), dz (n, k)), dz None for float input."""
        if z.dtype == object:
            return ExtractValue(z).reshape(-1), ExtractGradient(z)
        return np.asarray(z, dtype=float), None

    def cost(self, z: np.ndarray):
        """f at z (n,) of floats or AutoDiffXd; an AutoDiffXd carries grad_f @ dz (k,)."""
        values, dz = self._split(z)
        f, grad_f, _, _ = self.at(values)
        return f if dz is None else AutoDiffXd(f, grad_f @ dz)

    def constraint(self, z: np.ndarray) -> np.ndarray:
        """g at z (n,) of floats or AutoDiffXd: (m,); an AutoDiffXd output carries jac_g @ dz
        (m, k)."""
        values, dz = self._split(z)
        _, _, g, jac_g = self.at(values)
        return g if dz is None else InitializeAutoDiff(g, jac_g @ dz).reshape(-1)


def solve(n, m, evaluate, z0, z_lower, z_upper, g_lower, g_upper,
          solver="snopt", tolerance=1e-6, max_iterations=3000, time_limit_s=None) -> dict:
    """Solves the NLP of the module docstring with Drake's SNOPT or IPOPT.

    n, m: numbers of variables and constraints. evaluate(z (n,)) -> (f, grad_f (n,), g (m,),
    jac_g (m, n)), all float64. z0, z_lower, z_upper: (n,); g_lower, g_upper: (m,).
    solver: a name from available_solvers(). tolerance: the optimality and feasibility
    tolerance. max_iterations: SNOPT's major or IPOPT's iteration limit. time_limit_s: a cap
    on the wall time (None: none), the same for both solvers: once it has passed, the next
    evaluation stops the solver, and the result is the feasible point (violation at most
    FEASIBLE_WITHIN) of least f evaluated so far, or the last point if none was, with status
    "time_limit".

    Returns {"z": (n,), "f", "max_violation" (>= 0, over the g and box bounds, from a final
    evaluate at z), "success", "status" (e.g. "kSolutionFound"), "solver", "evaluations"
    (evaluate calls, the final one included), "requests" (cost + constraint evaluations that
    Drake and the final check asked for), "seconds" (wall time of Solve only)}.
    Raises ValueError for an unknown or unavailable solver and for wrong shapes, of the inputs
    or of what evaluate returns.
    """
    available = available_solvers()
    if solver not in available:
        raise ValueError(f"solver {solver!r} is unknown or unavailable; available: {available}")
    z0 = _vector("z0", z0, n)
    z_lower, z_upper = _vector("z_lower", z_lower, n), _vector("z_upper", z_upper, n)
    g_lower, g_upper = _vector("g_lower", g_lower, m), _vector("g_upper", g_upper, m)

    start = time.perf_counter()
    deadline = None if time_limit_s is None else start + float(time_limit_s)
    problem = _CachedProblem(evaluate, n, m, (z_lower, z_upper, g_lower, g_upper), deadline)
    prog = MathematicalProgram()
    z = prog.NewContinuousVariables(n, "z")
    prog.AddCost(problem.cost, vars=z)
    if m > 0:
        prog.AddConstraint(problem.constraint, g_lower, g_upper, vars=z)
    prog.AddBoundingBoxConstraint(z_lower, z_upper, z)
    prog.SetInitialGuess(z, z0)

    options = _options(solver, tolerance, max_iterations)
    start = time.perf_counter()
    result = None
    try:
        with _quiet_drake_log():
            result = _SOLVERS[solver]().Solve(prog, None, options)
    except Exception as error:
        # SNOPT wraps a callback's exception in a RuntimeError: raise the original.
        if not isinstance(problem.error, _TimeLimit):
            if problem.error is not None and problem.error is not error:
                raise problem.error from error
            raise
    seconds = time.perf_counter() - start
    capped = isinstance(problem.error, _TimeLimit)
    if problem.error is not None and not capped:
        raise problem.error

    if capped:
        z_star = problem.best[1] if problem.best is not None else problem._z
        problem._deadline = None  # the final evaluation below
    else:
        z_star = np.asarray(result.GetSolution(z), dtype=float).reshape(n)
    f, _, g, _ = problem.at(z_star)
    max_violation = max(_violation(g, g_lower, g_upper), _violation(z_star, z_lower, z_upper))
    return {
        "z": z_star,
        "f": f,
        "max_violation": max_violation,
        "success": not capped and bool(result.is_success()),
        "status": "time_limit" if capped else result.get_solution_result().name,
        "solver": solver,
        "evaluations": problem.evaluations,
        "requests": problem.requests,
        "seconds": seconds,
    }
