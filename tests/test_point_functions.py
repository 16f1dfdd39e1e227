"""The one-point evaluators (F_point, V_point, mu_point) run the generated code on Python floats:
they must give bit for bit what the same code gives on numpy scalars, and fall back on numpy
scalars wherever Python floats raise (1/0, overflow) or would turn complex."""

import numpy as np
import pytest
import sympy as sp

from synverify.model.compiled import lambdify, point_functions, scalarize
from synverify.navigation.design import build_design
from synverify.navigation.params import preset
from designs import circle

x, y = sp.symbols("x y", real=True)


def on_numpy_scalars(exprs, symbols, parameters):
    """The reference: the generated code on numpy scalars, NaN on a domain error (the old scalarize)."""
    raw = lambdify(list(symbols) + list(parameters), list(exprs), "math")
    values = [float(v) for v in parameters.values()]

    def fn(z):
        try:
            return np.array(raw(*np.asarray(z, dtype=float), *values), dtype=float)
        except (ValueError, ZeroDivisionError, OverflowError):
            return np.full(len(exprs), np.nan)

    return fn


@pytest.fixture(scope="module")
def paper():
    return build_design(preset("paper"))


def points(q, count=3000, seed=0):
    """Points around the obstacle and inside it (where V and F are undefined: NaN)."""
    rng = np.random.default_rng(seed)
    Z = rng.normal(size=(count, q.n + q.r)) * np.r_[6.0 * np.ones(q.n), 0.5]
    Z[:, 1] += 5.0
    return Z


@pytest.mark.parametrize("name", ["hybrid", "smooth", "backstepping"])
def test_the_paper_flows_are_bit_for_bit_those_on_numpy_scalars(paper, name):
    q = paper.quadruple(name)
    cq = q.compiled()
    reference_F, undefined = on_numpy_scalars(list(q.closed_loop), q.coordinates, q.parameters), 0
    for z in points(q):
        ours, reference = cq.F_point(z), reference_F(z)
        assert ours.dtype == float and np.array_equal(ours, reference, equal_nan=True), z
        undefined += np.isnan(ours).any()
    assert undefined  # the obstacle's inside was sampled too


@pytest.mark.parametrize("q", [build_design(preset("paper")).smooth, circle()], ids=["paper smooth", "circle, |Θ| = 2"])
def test_mu_point_is_bit_for_bit_V_point_over_theta(q):
    cq = q.compiled()
    for z in points(q, 2000, seed=1):
        values = [cq.V_point(z)[0]]
        for theta in cq.theta_values:
            values.append(cq.V_point(np.r_[z[: q.n], theta])[0])
        reference = values[0] - min(values[1:])
        ours = cq.mu_point(z)
        assert ours == reference or (np.isnan(ours) and np.isnan(reference)), z


def test_where_python_floats_raise_the_values_are_those_of_numpy_scalars():
    exprs = [1 / x, x * y, sp.exp(y)]
    fn = scalarize(exprs, [x, y], {})
    with np.errstate(divide="ignore"):
        assert np.array_equal(fn(np.array([0.0, 2.0])), [np.inf, 0.0, np.exp(2.0)])
        assert np.array_equal(fn(np.array([-0.0, 1.0])), [-np.inf, -0.0, np.e])
    assert np.isnan(fn(np.array([1.0, 1000.0]))).all()  # math.exp overflows: a domain error, NaN
    assert np.array_equal(fn([2.0, 0.0]), [0.5, 0.0, 1.0])  # a list works too


def test_a_fractional_power_of_a_negative_base_is_nan_not_complex():
    fast, safe = point_functions([x ** sp.Rational(3, 2), abs((x - 1) ** sp.Rational(1, 3))], [x], {})
    assert fast(np.array([4.0])) == [8.0, pytest.approx(3.0 ** (1 / 3))]
    with pytest.raises(ValueError):
        fast(np.array([-4.0]))
    with np.errstate(invalid="ignore"):
        assert np.isnan(scalarize([abs((x - 1) ** sp.Rational(1, 3))], [x], {})(np.array([-4.0]))).all()


def test_constant_values_come_back_as_floats():
    out = scalarize([sp.Integer(0), sp.Integer(3)], [x], {})(np.array([1.0]))
    assert out.dtype == float and out.tolist() == [0.0, 3.0]


def test_vectorized_values_broadcast_constants_and_keep_their_shape():
    """fn(Z) is (N, k) float with a constant entry repeated over the points, one point or many,
    and an integer-valued entry as a float (the evaluator writes each value into its column)."""
    from synverify.model.compiled import vectorize

    x, y = sp.symbols("x y")
    fn = vectorize([x * y, sp.Integer(3), x - x, sp.sin(y)], (x, y), {})
    Z = np.array([[1.0, 2.0], [3.0, -1.0], [0.5, 0.25]])
    values = fn(Z)
    assert values.shape == (3, 4) and values.dtype == np.float64
    np.testing.assert_array_equal(values[:, 0], Z[:, 0] * Z[:, 1])
    np.testing.assert_array_equal(values[:, 1], [3.0, 3.0, 3.0])
    np.testing.assert_array_equal(values[:, 2], [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(values[:, 3], np.sin(Z[:, 1]))
    assert fn(Z[0]).shape == (1, 4)
    assert fn(Z[:0]).shape == (0, 4)


def test_the_generated_codes_select_is_numpys():
    """_select, bound for numpy.select in the generated code: numpy's values, dtype and shape
    for every kind of argument lambdify prints (arrays, Python and numpy scalars, a True
    otherwise-branch, NaN default), and numpy's errors where numpy raises."""
    from synverify.model.generated import _select

    rng = np.random.default_rng(5)
    x = rng.normal(size=7)
    cases = [
        ([x < -1, x < 0.5, True], [x ** 2, np.sin(x), 3.0], np.nan),
        ([x < 0, True], [0, x], np.nan),                         # a scalar first choice
        ([True, False], [2.5, x], 0),                            # scalar conditions, array choice
        ([np.bool_(False), True], [1, 2], 0),                    # all scalars: a 0-d result
        ([x[:1] > 0], [x[:1]], np.nan),                          # one point
        ([x > 0, x > 1], [x.astype(np.float32), 1], -1),         # dtypes promoted as numpy does
        ([x > 0], [x + 1j], np.nan),
        ([x[:, None] > 0, x[None, :] > 0], [1.0, x[None, :]], 0.0),  # broadcast to (7, 7)
    ]
    for conds, choices, default in cases:
        ours, numpys = _select(conds, choices, default), np.select(conds, choices, default)
        assert ours.dtype == numpys.dtype and ours.shape == numpys.shape
        np.testing.assert_array_equal(ours, numpys)
    for conds, choices in [([x], [x]), ([x > 0], [x, x]), ([], [])]:  # not bool; lengths; empty
        with pytest.raises((TypeError, ValueError)) as numpys:
            np.select(conds, choices)
        with pytest.raises(type(numpys.value)):
            _select(conds, choices)


@pytest.mark.parametrize("evaluator", ["numpy", "math", "arb", "crival", "mpmath"])
def test_a_coordinate_named_like_a_constant_or_function_does_not_shadow_it(evaluator):
    """The generated code writes E as ``e``, π as ``pi`` and calls ``exp`` by name: coordinates so
    named are renamed, or E + e at e = 0 would be computed as e + e = 0."""
    from synverify.proof.batch import CRIVAL
    from synverify.proof.forms import ARB, MPMATH_IV, IntervalForm

    e, pi, exp = sp.symbols("e pi exp", real=True)
    exprs, at = [sp.E + e, sp.pi * pi + sp.pi, sp.exp(exp) + exp], [0.0, 1.0, 0.0]
    want = [np.e, 2 * np.pi, 1.0]
    if evaluator in ("numpy", "math"):
        raw = lambdify([e, pi, exp], exprs, evaluator)
        got = [float(np.ravel(v)[0]) for v in raw(*(np.array([a]) if evaluator == "numpy" else a for a in at))]
        np.testing.assert_allclose(got, want, rtol=1e-15)
    else:
        ev = {"arb": ARB, "crival": CRIVAL, "mpmath": MPMATH_IV}[evaluator]
        low, high = IntervalForm(exprs, [e, pi, exp], {}, ev).bounds(ev.box(at, at))
        low, high = np.ravel(low), np.ravel(high)
        assert np.all(low <= want) and np.all(want <= high) and np.all(high - low < 1e-12), (low, high)
