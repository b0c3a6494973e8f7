"""Tests of drake_nlp: Drake's SNOPT/IPOPT reach known optima of small NLPs, evaluate is called
once per distinct z, and bad solver names or shapes raise ValueError."""

import numpy as np
import pytest
from scipy.optimize import minimize

import drake_nlp
from drake_nlp import available_solvers, solve

SOLVERS = available_solvers()
INF = np.inf

# minimize (z0 - 1)^2 + (z1 - 2.5)^2 s.t. A z + b >= 0, z >= 0: optimum (1.4, 1.7), f = 0.8.
A = np.array([[1.0, -2.0], [-1.0, -2.0], [-1.0, 2.0]])
B = np.array([2.0, 6.0, 2.0])


def quadratic(z: np.ndarray) -> tuple:
    """(f, grad_f (2,), g (3,), jac_g (3, 2)) of the quadratic problem."""
    d = z - np.array([1.0, 2.5])
    return d @ d, 2 * d, A @ z + B, A.copy()


def rosenbrock_circle(z: np.ndarray) -> tuple:
    """Rosenbrock's function with the constraint z0^2 + z1^2 = 1: (f, grad_f (2,), g (1,),
    jac_g (1, 2))."""
    x, y = z
    f = (1 - x) ** 2 + 100 * (y - x * x) ** 2
    grad = np.array([-2 * (1 - x) - 400 * x * (y - x * x), 200 * (y - x * x)])
    return f, grad, np.array([x * x + y * y]), np.array([[2 * x, 2 * y]])


def solve_quadratic(evaluate=quadratic, **kwargs) -> dict:
    return solve(2, 3, evaluate, [2.0, 0.0], [0.0, 0.0], [INF, INF], np.zeros(3), [INF] * 3,
                 **kwargs)


class Counted:
    """evaluate wrapper that records every z it is called with."""

    def __init__(self, evaluate):
        self.evaluate, self.zs = evaluate, []

    def __call__(self, z):
        self.zs.append(np.array(z))
        return self.evaluate(z)


def test_available_solvers():
    assert set(SOLVERS) <= {"snopt", "ipopt"}
    assert SOLVERS, "neither SNOPT nor IPOPT is available in this pydrake"


@pytest.mark.parametrize("solver", SOLVERS)
def test_quadratic_with_linear_inequalities(solver):
    result = solve_quadratic(solver=solver)
    assert result["success"] and result["status"] == "kSolutionFound"
    assert result["solver"] == solver
    np.testing.assert_allclose(result["z"], [1.4, 1.7], atol=1e-6)
    assert abs(result["f"] - 0.8) <= 1e-6
    assert 0.0 <= result["max_violation"] <= 1e-8
    assert result["seconds"] > 0


@pytest.fixture(scope="module")
def circle_reference() -> np.ndarray:
    """Rosenbrock on the unit circle from (0.5, 0.5), solved independently by SLSQP: (2,)."""
    ref = minimize(lambda z: rosenbrock_circle(z)[0], [0.5, 0.5],
                   jac=lambda z: rosenbrock_circle(z)[1], method="SLSQP",
                   constraints={"type": "eq", "fun": lambda z: z @ z - 1, "jac": lambda z: 2 * z},
                   options={"ftol": 1e-14, "maxiter": 500})
    assert ref.success
    return ref.x


@pytest.mark.parametrize("solver", SOLVERS)
def test_rosenbrock_on_circle(solver, circle_reference):
    result = solve(2, 1, rosenbrock_circle, [0.5, 0.5], [-INF, -INF], [INF, INF], [1.0], [1.0],
                   solver=solver)
    assert result["success"]
    np.testing.assert_allclose(result["z"], circle_reference, atol=1e-5)
    assert result["max_violation"] <= 1e-6


@pytest.mark.parametrize("solver", SOLVERS)
def test_one_evaluate_per_distinct_z(solver):
    counted = Counted(quadratic)
    result = solve_quadratic(counted, solver=solver)
    assert result["evaluations"] == len(counted.zs)
    assert all(not np.array_equal(a, b) for a, b in zip(counted.zs, counted.zs[1:]))
    # Without the cache each cost and each constraint request would be an evaluate call.
    assert result["evaluations"] < result["requests"]


@pytest.mark.parametrize("solver", SOLVERS)
def test_prints_and_writes_nothing(solver, capfd, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    solve_quadratic(solver=solver)
    out, err = capfd.readouterr()
    assert out == "" and err == ""
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("solver", SOLVERS)
def test_iteration_limit_is_reported_quietly(solver, capfd):
    result = solve(2, 1, rosenbrock_circle, [0.5, 0.5], [-INF, -INF], [INF, INF], [1.0], [1.0],
                   solver=solver, max_iterations=3)
    assert not result["success"] and result["status"] == "kIterationLimit"
    assert capfd.readouterr() == ("", "")


class Slow:
    """evaluate that takes `seconds` a call and records the (z, f, feasible) it saw, feasible
    as drake_nlp counts it for the circle constraint."""

    def __init__(self, evaluate, seconds):
        self.evaluate, self.seconds, self.seen = evaluate, seconds, []

    def __call__(self, z):
        import time
        time.sleep(self.seconds)
        out = self.evaluate(z)
        self.seen.append((np.array(z), out[0], abs(z @ z - 1.0) <= drake_nlp.FEASIBLE_WITHIN))
        return out


@pytest.mark.parametrize("solver", SOLVERS)
def test_a_time_limit_stops_the_solver_with_the_best_feasible_point(solver):
    # From a feasible start, 50 ms an evaluation and a 0.12 s cap: the solver is stopped within
    # an evaluation of the cap, far from its optimum, and returns the feasible point of least f
    # it evaluated (found independently in the record of every call).
    slow = Slow(rosenbrock_circle, 0.05)
    start = [np.sqrt(0.5), -np.sqrt(0.5)]
    result = solve(2, 1, slow, start, [-INF, -INF], [INF, INF], [1.0], [1.0], solver=solver,
                   time_limit_s=0.12)
    assert result["status"] == "time_limit" and not result["success"]
    assert 0.12 <= result["seconds"] <= 0.12 + 0.5
    feasible = [(f, z) for z, f, ok in slow.seen[:-1] if ok]  # the last call is the final check
    best_f, best_z = min(feasible, key=lambda fz: fz[0])
    np.testing.assert_array_equal(result["z"], best_z)
    assert result["f"] == best_f and result["max_violation"] <= drake_nlp.FEASIBLE_WITHIN
    uncapped = solve(2, 1, rosenbrock_circle, start, [-INF, -INF], [INF, INF], [1.0], [1.0],
                     solver=solver)
    assert uncapped["success"] and uncapped["f"] < result["f"]


def test_unknown_solver_raises():
    with pytest.raises(ValueError, match="'bogus'.*available"):
        solve_quadratic(solver="bogus")


def test_unavailable_solver_raises(monkeypatch):
    monkeypatch.setattr(drake_nlp, "available_solvers", lambda: ["ipopt"])
    with pytest.raises(ValueError, match=r"'snopt'.*\['ipopt'\]"):
        solve_quadratic(solver="snopt")


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("index, name, bad, shape", [
    (1, "grad_f", np.zeros(3), r"\(3,\).*\(2,\)"),
    (2, "g", np.zeros((3, 1)), r"\(3, 1\).*\(3,\)"),
    (3, "jac_g", np.zeros((2, 3)), r"\(2, 3\).*\(3, 2\)"),
])
def test_wrong_shape_from_evaluate_raises(solver, index, name, bad, shape):
    def evaluate(z):
        out = list(quadratic(z))
        out[index] = bad
        return tuple(out)

    with pytest.raises(ValueError, match=rf"\b{name} of shape {shape}"):
        solve_quadratic(evaluate, solver=solver)


def test_wrong_input_shape_raises():
    with pytest.raises(ValueError, match=r"g_lower has shape \(2,\), expected \(3,\)"):
        solve(2, 3, quadratic, [2.0, 0.0], [0.0, 0.0], [INF, INF], np.zeros(2), [INF] * 3)
