"""The batched local searches of synverify.search.optimize take the very steps of the sequential
methods they replace (issue 12): same points, same values, same evaluation counts, bit for bit,
under the scipy and numpy releases recorded in tests/data (another release may change scipy's
Nelder–Mead; then our steps are not compared with it)."""

import numpy as np
import pytest
from compare import under_recorded_releases
from scipy.optimize import minimize

from synverify.search.optimize import _safe, nelder_mead


def _rosenbrock(Y):
    return np.sum(100 * (Y[:, 1:] - Y[:, :-1] ** 2) ** 2 + (1 - Y[:, :-1]) ** 2, axis=1)


def _walled(Y):
    """A bowl that is +∞ outside a disc and flat (ties) on a plateau inside it."""
    r2 = np.sum((Y - 0.3) ** 2, axis=1)
    return np.where(r2 > 4.0, np.inf, np.maximum(np.floor(8 * r2) / 8, 0.25))


def _kink(Y):
    return np.abs(Y[:, 0] - 1e-3) + np.max(np.abs(Y[:, 1:]), axis=1) + 1e-9 * Y[:, 0] ** 2


SCIPYS = under_recorded_releases("scipy", "numpy")
CASES = [(_rosenbrock, np.array([-1.2, 1.0]), 200), (_rosenbrock, np.array([0.5, 0.0, -0.3, 2.0, 1.0]), 500),
         (_walled, np.array([0.1, -0.2, 0.0]), 300), (_walled, np.array([1.9, 0.0]), 7),
         (_kink, np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]), 700), (_kink, np.array([2.0, -1.0, 3.0]), 3),
         (_kink, np.array([2.0, -1.0, 3.0]), 13)]


@SCIPYS
@pytest.mark.parametrize("fun, x0, maxfev", CASES)
def test_nelder_mead_is_scipys_step_for_step(fun, x0, maxfev):
    calls = []

    def batch(Y):
        calls.append(len(Y))
        return fun(Y)

    x, value, nfev = nelder_mead(batch, x0, maxfev, xatol=1e-12, fatol=1e-15)
    res = minimize(lambda y: fun(y[None])[0], x0, method="Nelder-Mead",
                   options={"maxfev": maxfev, "xatol": 1e-12, "fatol": 1e-15})
    assert np.array_equal(x, res.x) and value == res.fun and nfev == res.nfev
    assert len(calls) < nfev or nfev <= len(x0) + 1  # fewer calls than scipy's one per point


@SCIPYS
@pytest.mark.parametrize("fun", [_walled, _kink])
def test_nelder_mead_stops_where_scipy_does_at_every_budget(fun):
    """Every budget from 1 to 60 evaluations: the budget runs out before the first iteration,
    in the middle of a shrink, after a contraction …"""
    x0 = np.array([1.5, -0.5, 0.25])
    for maxfev in range(1, 61):
        x, value, nfev = nelder_mead(fun, x0, maxfev, xatol=1e-12, fatol=1e-15)
        res = minimize(lambda y: fun(y[None])[0], x0, method="Nelder-Mead",
                       options={"maxfev": maxfev, "xatol": 1e-12, "fatol": 1e-15})
        assert np.array_equal(x, res.x) and value == res.fun and nfev == res.nfev, maxfev


def _sequential_refinement(objective, start, cq, free, maxfev):
    """refine_minimum's polish as it was: scipy's minimize, one point per call."""
    def f(y):
        z = start.copy()
        z[free] = y
        return _safe(objective, cq.project(z[None]), cq)[0]

    return minimize(f, start[free], method="Nelder-Mead",
                    options={"maxfev": maxfev, "xatol": 1e-12, "fatol": 1e-15})


@SCIPYS
@pytest.mark.parametrize("fixed", [None, np.array([False, False, True])])
def test_refinement_on_a_manifold_is_the_sequential_one(fixed):
    """On S¹ (every point projected onto the manifold) and with a fixed coordinate, the
    batched polish of refine_minimum returns scipy's point and value."""
    from synverify.circle import CircleDesign
    from synverify.search.optimize import _pattern_search, refine_minimum

    design = CircleDesign({"circle": {"gamma": 0.2, "k": 1.0, "k_theta": 1.0, "delta": 0.3,
                                      "theta_set": [-np.pi / 2, np.pi / 2]}})
    cq = design.quadruple(design.controllers[0]).compiled()
    starts = cq.project(np.array([[0.3, -0.9, 1.0], [-0.8, 0.1, -2.0], [0.6, 0.6, 0.2]]))
    free = np.ones(3, bool) if fixed is None else ~fixed
    step = 0.05 * (1.0 + np.abs(starts[:, free]).max())
    Z, values, _ = _pattern_search(cq.V, starts, cq, free, step, 40)
    res = _sequential_refinement(cq.V, Z[int(np.argmin(values))], cq, free, 100 * int(free.sum()))
    best, value, _ = refine_minimum(cq.V, starts, cq, fixed=fixed)
    assert value == min(res.fun, values.min())
    if res.fun <= values.min():
        expected = Z[int(np.argmin(values))].copy()
        expected[free] = res.x
        assert np.array_equal(best, cq.project(expected[None])[0])
