"""Running the code sympy generated, without sympy: the evaluators a simulation needs.

:mod:`synverify.model.compiled` prints a quadruple's expressions into Python source (lambdify)
and keeps the source in the persistent cache; this module executes such source and wraps it,
vectorized over points (numpy) or at one point for ODE solvers (math). It imports numpy and the
standard library only, so a simulation restored from the cache (:mod:`synverify.model.frozen`)
never imports sympy.
"""

from __future__ import annotations

import ast
import copy
import hashlib
import importlib
import linecache
import math
from functools import cached_property

import numpy as np

__all__ = ["Evaluators", "SIMULATION_FUNCTIONS", "from_source"]


def _sha256(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def _source(fn) -> str:
    """The source of a generated function (kept in linecache by lambdify and by this module)."""
    return "".join(linecache.getlines(fn.__code__.co_filename))


def _select(condlist, choicelist, default=0):
    """``numpy.select`` with the same values, dtype and shape, and numpy's own errors, without
    broadcasting every argument to an array first: lambdify prints each Piecewise as a select,
    and at a few points those broadcasts cost more than the arithmetic (about 33 → 12 µs)."""
    conds = [np.asarray(c) for c in condlist]
    if len(conds) != len(choicelist) or not conds or any(c.dtype.type is not np.bool_ for c in conds):
        return np.select(condlist, choicelist, default)
    weak = (int, float, complex)  # kept as numpy.select keeps them, for result_type (NEP 50)
    choices = [c if type(c) in weak else np.asarray(c) for c in choicelist]
    fill = default if type(default) in weak else np.asarray(default)
    shape = np.broadcast_shapes(*(c.shape for c in conds), *(np.shape(c) for c in choices), np.shape(fill))
    result = np.full(shape, fill, np.result_type(*choices, fill))
    for choice, cond in zip(choices[::-1], conds[::-1]):
        np.copyto(result, choice, where=cond)
    return result


_FASTER = {("numpy", "select"): _select}
"""Objects the generated code is bound to instead of numpy's own: the same results, faster."""


def _bound(binding):
    kind, *where = binding
    if kind == "float":
        return float(where[0])
    module = importlib.import_module(where[0])
    return module if kind == "module" else _FASTER.get(tuple(where), getattr(module, where[1]))


def from_source(entry: dict, filename: str, namespace: dict):
    """The function ``_lambdifygenerated`` that ``entry["source"]`` defines, run in ``namespace``
    with the global names of ``entry["bindings"]`` bound (["module", m], ["float", repr] or
    ["attr", m, a]); its source registered under ``filename`` for tracebacks."""
    source, found = entry["source"], {}
    namespace.update({name: _bound(binding) for name, binding in entry["bindings"].items()})
    exec(compile(source, filename, "exec"), namespace, found)
    linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
    return found["_lambdifygenerated"]


def _numpy_function(raw, values):
    """``fn(Z) -> (N, k)`` around a lambdified ``raw(*coordinates, *parameters)``."""
    def fn(Z):
        Z = np.atleast_2d(np.asarray(Z, dtype=float))
        with np.errstate(all="ignore"):
            out = raw(*Z.T, *values)
        values_at = np.empty((len(Z), len(out)))
        for k, o in enumerate(out):  # a constant's scalar broadcasts over the points
            values_at[:, k] = np.asarray(o, dtype=float)
        return values_at

    return fn


def _vectorized(made):
    """:func:`_numpy_function` of ``made`` = (raw, values); an (N, 0) array for no expressions."""
    if made is None:
        return lambda Z: np.zeros((len(np.atleast_2d(Z)), 0))
    return _numpy_function(*made)


_FLOAT = np.dtype(float)


def _integral(node) -> bool:
    """An integer literal (possibly signed), as lambdify prints x**2 or x**(-2)."""
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        node = node.operand
    return isinstance(node, ast.Constant) and type(node.value) in (int, float) and float(node.value).is_integer()


class _RealPowers(ast.NodeTransformer):
    """``a ** b`` → ``_real_pow(a, b)`` (math.pow) where b is not an integer literal: on Python
    floats a negative base would give a complex number silently; math.pow raises instead, and
    is C's pow where it is defined, as ``**`` is on Python floats and on numpy scalars."""

    changed = False

    def visit_BinOp(self, node):
        self.generic_visit(node)
        if isinstance(node.op, ast.Pow) and not _integral(node.right):
            self.changed = True
            return ast.copy_location(ast.Call(ast.Name("_real_pow", ast.Load()), [node.left, node.right], []), node)
        return node


def _from_tree(tree, namespace: dict, name: str):
    """The function ``name`` that ``tree`` defines, executed in a copy of ``namespace``, its source
    registered for tracebacks."""
    source = ast.unparse(ast.fix_missing_locations(tree)) + "\n"
    filename, found = f"<synverify-point-{_sha256(source)[:16]}>", {}
    exec(compile(source, filename, "exec"), dict(namespace), found)
    linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
    return found[name]


def _on_floats(raw):
    """``raw`` made fit for Python floats (:class:`_RealPowers`); ``raw`` itself when it has no
    power to change (the usual case: lambdify prints √ as sqrt)."""
    powers = _RealPowers()
    tree = powers.visit(ast.parse(_source(raw)))
    if not powers.changed:
        return raw
    return _from_tree(tree, {**raw.__globals__, "_real_pow": math.pow}, raw.__name__)


def _point_pair(raw, values, size):
    """``(fast, safe)`` of :func:`~synverify.model.compiled.point_functions` for ``raw`` with
    ``values`` bound last."""
    real, safe = _on_floats(raw), _on_numpy_scalars(raw, values, size)

    def fast(z):
        return real(*z.tolist(), *values)

    return fast, safe


def _on_numpy_scalars(raw, values, size):
    """``safe`` of :func:`~synverify.model.compiled.point_functions`: ``raw`` on numpy scalars,
    NaN on a domain error."""
    failed = [np.nan] * size

    def safe(z):
        try:
            return raw(*np.asarray(z, dtype=float), *values)
        except (ValueError, ZeroDivisionError, OverflowError):
            return list(failed)

    return safe


def _scalar_function(raw, values, size):
    """``fn(z) -> ndarray`` of :func:`~synverify.model.compiled.scalarize` for ``raw``."""
    safe = _on_numpy_scalars(raw, values, size)
    real, array = _on_floats(raw), np.array  # fast's work inline: this runs at every stage of every step

    def fn(z):
        try:
            out = array(real(*z.tolist(), *values))
        except Exception:  # 1/0, an overflow, a list z: as numpy scalars compute it
            out = array(safe(z))
        return out if out.dtype is _FLOAT else out.astype(float)  # e.g. all entries the integer 0

    return fn


class _Renamed(ast.NodeTransformer):
    def __init__(self, names: dict):
        self.names = names

    def visit_Name(self, node):
        return ast.copy_location(ast.Name(self.names.get(node.id, node.id), node.ctx), node)


def _repeated(raw, replaced: range, groups: int):
    """``raw`` (one value, generated by lambdify) repeated on other arguments, as Python source:
    ``f(*args, *bars) -> [e, e₁, …, e_groups]``, eᵢ raw's value with its arguments at the
    positions ``replaced`` taken from the i-th group of ``bars`` (appended, ``len(replaced)`` each).

    Statements free of ``replaced`` are computed once; the others are repeated with renamed
    targets, the very operations of raw, so eᵢ is bit for bit raw's value at those arguments.
    None when raw is not of lambdify's form (assignments, then ``return [value]``).
    """
    tree = ast.parse(_source(raw))
    function = tree.body[0] if len(tree.body) == 1 else None
    if not (isinstance(function, ast.FunctionDef) and function.body
            and all(isinstance(st, ast.Assign) and len(st.targets) == 1 and isinstance(st.targets[0], ast.Name)
                    for st in function.body[:-1])
            and isinstance(function.body[-1], ast.Return) and isinstance(function.body[-1].value, ast.List)
            and len(function.body[-1].value.elts) == 1):
        return None
    statements, value = function.body[:-1], function.body[-1].value.elts[0]
    taken = {node.id for node in ast.walk(tree) if isinstance(node, ast.Name)} | {a.arg for a in function.args.args}
    replaced = [function.args.args[k].arg for k in replaced]
    dependent = set(replaced)
    for statement in statements:
        if any(isinstance(node, ast.Name) and node.id in dependent for node in ast.walk(statement.value)):
            dependent.add(statement.targets[0].id)
    body, values, bars = list(statements), [value], []
    for i in range(groups):
        names = {name: _fresh(f"{name}_{i}", taken) for name in dependent}
        bars += [names[name] for name in replaced]
        rename = _Renamed(names)
        body += [rename.visit(copy.deepcopy(st)) for st in statements if st.targets[0].id in dependent]
        values.append(rename.visit(copy.deepcopy(value)))
    function.args.args += [ast.arg(name) for name in bars]
    function.body = body + [ast.Return(ast.List(values, ast.Load()))]
    return _from_tree(tree, raw.__globals__, function.name)


def _fresh(name: str, taken: set) -> str:
    while name in taken:
        name += "_"
    taken.add(name)
    return name


SIMULATION_FUNCTIONS = {"V": "numpy", "V_point": "math", "F_point": "math", "h": "numpy", "e": "numpy",
                        "grad_e": "numpy", "lift": "numpy", "nonhybrid_point": "math"}
"""What :meth:`Evaluators.generated` is asked for, and the module of its generated code: V over
points; V and the flow F at one point; the domain's h, the manifold's e and ∇ₓe; the lift of base
points to this quadruple's coordinates (over the base's); f + g ς at one point (u = κ_o(x))."""


class Evaluators:
    """The numeric evaluators of a quadruple ``q`` that a simulation reads — V, F, μ_{V,Θ}, the
    domain and manifold constraints, the lift — over generated code: :meth:`generated` gives it,
    from sympy (:class:`~synverify.model.compiled.CompiledQuadruple`) or from the cache
    (:class:`~synverify.model.frozen.FrozenEvaluators`). ``q`` provides n, r, Θ, 𝒜, ``domain``,
    ``manifold`` (their counts), ``periodic``, ``periodic_mask`` and ``base``."""

    def __init__(self, q):
        self.q = q
        self.theta_values = np.asarray(q.Theta, dtype=float)          # (L, r)
        self.desired = np.asarray(q.desired, dtype=float).reshape(-1, q.n + q.r)
        self._made = {}

    def _generate(self, name):
        """``(raw, values)``: the generated function ``raw(*arguments, *parameters)`` of ``name``
        (one of :data:`SIMULATION_FUNCTIONS`) and the parameters' values; None for no expressions."""
        raise NotImplementedError

    def generated(self, name):
        """:meth:`_generate`, once per name."""
        if name not in self._made:
            self._made[name] = self._generate(name)
        return self._made[name]

    @cached_property
    def _V(self):
        return _vectorized(self.generated("V"))

    @cached_property
    def _h(self):
        return _vectorized(self.generated("h"))

    @cached_property
    def _e(self):
        return _vectorized(self.generated("e"))

    @cached_property
    def _grad_e(self):
        return _vectorized(self.generated("grad_e"))

    @cached_property
    def _lift(self):
        return _vectorized(self.generated("lift"))

    @cached_property
    def F_point(self):
        """F at one point z (1-D), for ODE solvers."""
        return _scalar_function(*self.generated("F_point"), self.q.n + self.q.r)

    @cached_property
    def V_point(self):
        """V at one point z (1-D), returned as a 1-element array."""
        return _scalar_function(*self.generated("V_point"), 1)

    @cached_property
    def nonhybrid_point(self):
        """f + g ς at one point z (1-D): ẋ under u = κ_o(x) (`eqn:kappa_decomp2`); None without
        a decomposition κ = ς + Υσ."""
        made = self.generated("nonhybrid_point")
        return None if made is None else _scalar_function(*made, self.q.n)

    @cached_property
    def _V_over_Theta_point(self):
        """``fast`` of :func:`~synverify.model.compiled.point_functions` for [V(x, θ), V(x, θ̄₁), …,
        V(x, θ̄_L)] at one point z = (x, θ): V_point's generated code repeated over Θ
        (:func:`_repeated`), each value bit for bit V_point's, x's common parts computed once (else
        V_point per θ̄)."""
        q = self.q
        raw, values = self.generated("V_point")
        over = _repeated(raw, range(q.n, q.n + q.r), len(self.theta_values))
        if over is None:
            return self._V_over_Theta_by_loop
        return _point_pair(over, values + tuple(self.theta_values.ravel().tolist()), 1 + len(self.theta_values))[0]

    def mu_point(self, z):
        """μ_{V,Θ} at one point (event functions of the simulation), a float."""
        try:
            here, *others = self._V_over_Theta_point(z)
        except Exception:  # Python floats raise where numpy scalars give ±inf (1/0, an overflow)
            here, *others = self._V_over_Theta_by_loop(z)
        return here - min(others)

    def _V_over_Theta_by_loop(self, z) -> list:
        """[V(x, θ), V(x, θ̄₁), …, V(x, θ̄_L)] by V_point, one θ̄ at a time."""
        z = np.array(z, dtype=float)
        values = [self.V_point(z)[0]]
        for theta in self.theta_values:
            z[self.q.n:] = theta
            values.append(self.V_point(z)[0])
        return values

    def V(self, Z):
        """V at each point, shape (N,)."""
        return self._V(Z)[:, 0]

    def with_theta(self, Z, theta):
        """Copies of the points with θ replaced by ``theta`` (r,)."""
        Z = np.array(Z, dtype=float, copy=True)
        Z[:, self.q.n:] = theta
        return Z

    def V_over_Theta(self, Z):
        """V(x, θ̄) for every θ̄ ∈ Θ, shape (N, L)."""
        Z = np.atleast_2d(Z)
        N, L = len(Z), len(self.theta_values)
        stacked = np.repeat(Z[None], L, axis=0)
        stacked[:, :, self.q.n:] = self.theta_values[:, None, :]
        return self.V(stacked.reshape(L * N, -1)).reshape(L, N).T

    def mu(self, Z):
        """μ_{V,Θ}(x, θ) = V(x, θ) − min_{θ̄∈Θ} V(x, θ̄) (`eqn:mu_V`), shape (N,)."""
        return self.V(Z) - self.V_over_Theta(Z).min(axis=1)

    def lift_points(self, Z):
        """Base points (N, n₀ + r) in this quadruple's coordinates (identity without a base)."""
        if self.q.base is None:
            return np.atleast_2d(np.asarray(Z, float))
        return self._lift(Z)

    def h(self, Z):
        """Domain constraint values h_i(x), shape (N, k); 𝒳 = {h ≥ 0}."""
        return self._h(Z)

    def e(self, Z):
        """Equality constraint values e_j(x), shape (N, k); on the manifold e = 0."""
        return self._e(Z)

    def grad_e(self, Z):
        """∇ₓ e_j, shape (N, k, n)."""
        return self._grad_e(Z).reshape(len(np.atleast_2d(Z)), len(self.q.manifold), self.q.n)

    MANIFOLD_TOL = 1e-10
    """|e_j(x)| ≤ MANIFOLD_TOL·(1 + ‖x‖_∞) counts as on the manifold (projection reaches ~1e-15)."""

    def project(self, Z, iterations=30):
        """Points moved onto {e = 0} by Gauss–Newton steps x ← x − ∇eᵀ(∇e∇eᵀ)⁻¹e (θ untouched);
        the identity without equality constraints."""
        Z = np.array(np.atleast_2d(Z), dtype=float, copy=True)
        if not self.q.manifold:
            return Z
        n = self.q.n
        for _ in range(iterations):
            e = self.e(Z)
            G = self.grad_e(Z)
            with np.errstate(all="ignore"):
                step = np.einsum("nkj,nk->nj", G, np.linalg.solve(
                    G @ np.transpose(G, (0, 2, 1)) + 1e-300 * np.eye(len(self.q.manifold)), e[:, :, None])[:, :, 0])
            Z[:, :n] -= step
        return Z

    def in_domain(self, Z):
        """True where x ∈ 𝒳 (h ≥ 0, and e = 0 to MANIFOLD_TOL) and every coordinate is finite."""
        Z = np.atleast_2d(Z)
        ok = np.all(np.isfinite(Z), axis=1)
        if self.q.domain:
            h = self.h(Z)
            ok &= np.all(np.isfinite(h) & (h >= 0), axis=1)
        if self.q.manifold:
            e = self.e(Z)
            size = 1 + np.abs(Z[:, : self.q.n]).max(axis=1, initial=0)
            ok &= np.all(np.isfinite(e) & (np.abs(e) <= self.MANIFOLD_TOL * size[:, None]), axis=1)
        return ok

    def distance_to_desired(self, Z):
        """Euclidean distance from each point to the finite set 𝒜, shape (N,); along periodic
        coordinates the difference is taken modulo 2π (into [−π, π))."""
        Z = np.atleast_2d(Z)
        difference = Z[:, None, :] - self.desired[None]
        if self.q.periodic:
            mask = self.q.periodic_mask
            difference[..., mask] = (difference[..., mask] + np.pi) % (2 * np.pi) - np.pi
        return np.min(np.linalg.norm(difference, axis=2), axis=1)
