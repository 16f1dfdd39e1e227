"""numpy backend: every expression of a quadruple compiled once, vectorized over points.

Arrays of points have shape (N, n + r) in the order of :attr:`Quadruple.coordinates`.
Outside the region where an expression is defined (e.g. inside the obstacle) values are NaN
or ±inf; callers treat those as "no evidence", never as a pass.

Every compilation goes through :func:`lambdify_by_key`, which keeps the source code sympy
generates in the persistent cache (:mod:`synverify.cache`): a second run of the same design
executes that source instead of printing the expressions again.
"""

from __future__ import annotations

import ast
import copy
import hashlib
import importlib
import inspect
import json
import linecache
import math
from functools import cached_property

import numpy as np
import sympy as sp

from .. import cache
from .quadruple import Quadruple, gradient

__all__ = ["CompiledQuadruple", "compile_quadruple", "vectorize", "scalarize", "point_functions", "lambdify",
           "lambdify_by_key", "expression_key", "structure_digest"]


def _sha256(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def _source(fn) -> str:
    """The source of a generated function (kept in linecache by lambdify and by this module)."""
    return "".join(linecache.getlines(fn.__code__.co_filename))


def structure_digest(exprs) -> str:
    """sha256 of the expressions' whole structure: each node's class and, at the leaves,
    ``srepr`` (symbol names with their assumptions, exact numbers, float precisions).

    Equal digests mean identical trees, so identical generated code. A subtree shared by
    several nodes is hashed once; ``srepr`` prints it at every occurrence, 100–300× slower on
    the expressions of the paper's backstepping quadruple.
    """
    seen = {}  # id(node) → (node, digest); holding the node keeps its id from being reused

    def digest(node):
        if id(node) not in seen:
            if isinstance(node, sp.Basic) and node.args:
                head = f"{type(node).__module__}.{type(node).__qualname__}"
                if isinstance(node, sp.core.function.AppliedUndef):
                    head += sp.srepr(node.func)
                text = head + "(" + ",".join(digest(a) for a in node.args) + ")"
            else:
                text = sp.srepr(node)
            seen[id(node)] = node, _sha256(text)
        return seen[id(node)][1]

    return _sha256(",".join(digest(sp.sympify(e)) for e in exprs))


def expression_key(*parts, sources=()) -> str:
    """A :func:`synverify.cache.key` that also covers sympy's and numpy's versions and this
    module's code (and that of the ``sources`` files: the caller's module)."""
    return cache.key(sp.__version__, np.__version__, *parts, sources=(__file__, *sources))


def cached_answer(name, exprs, compute, choices, sources=()) -> str:
    """``compute()`` — a deterministic symbolic answer among ``choices`` (strings) — cached by
    the expressions' structure (:func:`structure_digest`) and the code of ``sources``; a stored
    value outside ``choices`` is ignored and computed again."""
    key = expression_key(name, structure_digest(list(exprs)), sources=sources)
    stored = cache.get(key)
    if stored is not None and stored.decode() in choices:
        return stored.decode()
    answer = compute()
    cache.put(key, answer.encode())
    return answer


def _binding(name: str, value):
    """How to bind ``value`` as ``name`` again without lambdify: ["module", m], ["float", repr]
    or ["attr", m, a] (checked to import the very object); None if it cannot be."""
    if inspect.ismodule(value):
        return ["module", value.__name__]
    if type(value) is float:
        return ["float", repr(value)]
    module = getattr(value, "__module__", None)
    for attr in dict.fromkeys([name, getattr(value, "__name__", None)]):
        try:
            if module and attr and getattr(importlib.import_module(module), attr, None) is value:
                return ["attr", module, attr]
        except ImportError:
            return None
    return None


def _namespace(modules) -> dict:
    """The names ``sp.lambdify`` binds for ``modules`` (their functions, builtins, range)."""
    return sp.lambdify((), (), modules=modules).__globals__


def _bindings(fn, modules):
    """``(bindings, rest)``: {name: binding} for the global names ``fn``'s code loads from the
    namespace lambdify gave it (numpy's or math's functions and constants, a function the
    printer imported such as functools' reduce for Max), and whether some of them can only be
    had from lambdify's namespace for ``modules`` again (e.g. the functions of a dict);
    None if a name is in neither (then nothing is cached).

    Binding just these names spares a later process lambdify's namespace: for numpy, a
    ``from numpy import *`` that imports numpy.testing, numpy.f2py, numpy.ma …"""
    codes, names = [fn.__code__], set()
    while codes:  # the function's code and any nested in it
        code = codes.pop()
        names.update(n for n in code.co_names if n in fn.__globals__ and not n.startswith("__"))
        codes += [c for c in code.co_consts if inspect.iscode(c)]
    bindings = {name: _binding(name, fn.__globals__[name]) for name in sorted(names)}
    rest = {name for name, binding in bindings.items() if binding is None}
    if rest and not rest <= _namespace(modules).keys():
        return None
    return {name: binding for name, binding in bindings.items() if binding is not None}, bool(rest)


def _bound(binding):
    kind, *where = binding
    if kind == "float":
        return float(where[0])
    module = importlib.import_module(where[0])
    return module if kind == "module" else getattr(module, where[1])


def _from_source(entry: dict, modules, key: str):
    """The function a cache entry ({"source", "bindings", "namespace"}) describes, its global
    names bound to the objects lambdify bound them to (in lambdify's namespace for ``modules``
    where the entry needs it)."""
    source, filename, found = entry["source"], f"<synverify-cache-{key[:16]}>", {}
    namespace = _namespace(modules) if entry["namespace"] else {}
    namespace.update({name: _bound(binding) for name, binding in entry["bindings"].items()})
    exec(compile(source, filename, "exec"), namespace, found)
    linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
    return found["_lambdifygenerated"]


def lambdify_by_key(key, args, build, modules, cse=True):
    """``sp.lambdify(args, build(), modules=modules, cse=cse)``, its generated source kept in
    the persistent cache under ``key``, which must cover everything ``build()`` depends on.

    On a hit the cached source is executed with its global names bound as lambdify bound them
    (:func:`_bindings`) and ``build`` is never called (so the expressions need not even be formed).
    For the floating-point modules (``modules`` a name) DiracDelta, in the derivatives of sign,
    Heaviside and Abs, is evaluated as 0: its value at every float but an exact zero of its
    argument (evidence, as every float evaluation is; the interval forms have no enclosure of it).
    """
    stored = cache.get(key)
    if stored is not None:
        return _from_source(json.loads(stored), modules, key)
    exprs = build()
    if isinstance(modules, str):
        exprs = [_without_delta(sp.sympify(e)) for e in exprs]
    fn = sp.lambdify(args, exprs, modules=modules, cse=cse)
    source, bound = _source(fn), _bindings(fn, modules)
    if source and bound is not None:
        cache.put(key, json.dumps({"source": source, "bindings": bound[0], "namespace": bound[1]}).encode())
    return fn


def lambdify(args, exprs, modules, cse=True):
    """``sp.lambdify`` of a list of expressions, through the persistent cache (``modules`` a
    module name: the key names it)."""
    key = expression_key("lambdify", modules, str(cse), structure_digest(args), structure_digest(exprs))
    return lambdify_by_key(key, args, lambda: exprs, modules, cse)


def _without_delta(expr):
    return expr.replace(sp.DiracDelta, lambda *args: sp.Integer(0)) if expr.has(sp.DiracDelta) else expr


def _numpy_function(raw, values):
    """``fn(Z) -> (N, k)`` around a lambdified ``raw(*coordinates, *parameters)``."""
    def fn(Z):
        Z = np.atleast_2d(np.asarray(Z, dtype=float))
        with np.errstate(all="ignore"):
            out = raw(*Z.T, *values)
        return np.stack([np.broadcast_to(np.asarray(o, dtype=float), Z.shape[:1]) for o in out],
                        axis=-1)

    return fn


def vectorize(exprs, symbols, parameters):
    """Compile a list of sympy expressions into ``fn(Z) -> (N, len(exprs))`` float arrays.

    ``Z`` has one column per symbol; parameter values are bound at compile time.
    """
    exprs = [sp.sympify(e) for e in exprs]
    if not exprs:  # e.g. no domain constraints: an (N, 0) array
        return lambda Z: np.zeros((len(np.atleast_2d(Z)), 0))
    params = list(parameters)
    raw = lambdify(list(symbols) + params, exprs, "numpy")
    return _numpy_function(raw, [float(parameters[p]) for p in params])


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


def _generated(exprs, symbols, parameters):
    """The ``math`` module's generated ``raw(*symbols, *parameters)`` and the parameters' values."""
    params = list(parameters)
    raw = lambdify(list(symbols) + params, [sp.sympify(e) for e in exprs], "math")
    return raw, tuple(float(parameters[p]) for p in params)


def _point_pair(raw, values, size):
    """``(fast, safe)`` of :func:`point_functions` for ``raw`` with ``values`` bound last."""
    real, safe = _on_floats(raw), _on_numpy_scalars(raw, values, size)

    def fast(z):
        return real(*z.tolist(), *values)

    return fast, safe


def _on_numpy_scalars(raw, values, size):
    """``safe`` of :func:`point_functions`: ``raw`` on numpy scalars, NaN on a domain error."""
    failed = [np.nan] * size

    def safe(z):
        try:
            return raw(*np.asarray(z, dtype=float), *values)
        except (ValueError, ZeroDivisionError, OverflowError):
            return list(failed)

    return safe


def point_functions(exprs, symbols, parameters):
    """``(fast, safe)``: the expressions' values at one point z (1-D float array) as a list, by
    the ``math`` module's generated code (no array overhead: ODE right-hand sides, event functions).

    ``safe(z)`` runs it on numpy scalars: ±inf where they give it (1/0, an overflow), NaN for
    every value on a domain error. ``fast(z)`` gives the same values or raises (a caller falls
    back on ``safe`` then): it runs the code on Python floats, 2–3× faster — the same IEEE
    operations and libm calls, but 1/0, overflows, a negative base to a fractional power
    (:class:`_RealPowers`) and a list z raise.
    """
    raw, values = _generated(exprs, symbols, parameters)
    return _point_pair(raw, values, len(exprs))


def scalarize(exprs, symbols, parameters):
    """Compile expressions into ``fn(z) -> ndarray`` for one point (the values of
    :func:`point_functions`: Python floats, numpy scalars where those raise). Domain errors give NaN."""
    raw, values = _generated(exprs, symbols, parameters)
    safe = _on_numpy_scalars(raw, values, len(exprs))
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


def compile_quadruple(q: Quadruple) -> "CompiledQuadruple":
    """The :class:`CompiledQuadruple` of ``q``, kept in ``q.cache`` (it lives as long as q does:
    a module-level cache would keep every checked quadruple alive)."""
    if "compiled" not in q.cache:
        q.cache["compiled"] = CompiledQuadruple(q)
    return q.cache["compiled"]


class CompiledQuadruple:
    """Vectorized evaluators of V, ∇V, F, V̇, μ_{V,Θ}, κ, σ and the domain constraints."""

    def __init__(self, q: Quadruple):
        self.q = q
        self.theta_values = np.asarray(q.Theta, dtype=float)          # (L, r)
        self.desired = np.asarray(q.desired, dtype=float).reshape(-1, q.n + q.r)

    def _fn(self, exprs):
        return vectorize(exprs, self.q.coordinates, self.q.parameters)

    @cached_property
    def _V(self):
        return self._fn([self.q.V])

    @cached_property
    def _grad_V(self):
        return self._fn(list(self.q.grad_V))

    @cached_property
    def _F(self):
        return self._fn(list(self.q.closed_loop))

    @cached_property
    def _V_dot(self):
        return self._fn([self.q.V_dot])

    @cached_property
    def _jac_F(self):
        """Keyed by F itself: on a hit the Jacobian is never formed."""
        q, F = self.q, self.q.closed_loop
        args = list(q.coordinates) + list(q.parameters)
        key = expression_key("jacobian", structure_digest(q.coordinates), structure_digest(args),
                             structure_digest(list(F)))
        raw = lambdify_by_key(key, args, lambda: list(F.jacobian(sp.Matrix(q.coordinates))), "numpy")
        return _numpy_function(raw, [float(v) for v in q.parameters.values()])

    @cached_property
    def _kappa(self):
        return self._fn(list(self.q.kappa))

    @cached_property
    def _sigma(self):
        return self._fn(list(self.q.decomposition.sigma))

    @cached_property
    def _h(self):
        return self._fn(list(self.q.domain))

    @cached_property
    def _grad_h(self):
        return self._fn([d for h in self.q.domain for d in gradient(h, self.q.x)])

    @cached_property
    def _e(self):
        return self._fn(list(self.q.manifold))

    @cached_property
    def _grad_e(self):
        return self._fn([d for e in self.q.manifold for d in gradient(e, self.q.x)])

    @cached_property
    def _w(self):
        return self._fn(list(self.q.dissipation.w))

    @cached_property
    def F_point(self):
        """F at one point z (1-D), for ODE solvers."""
        return scalarize(list(self.q.closed_loop), self.q.coordinates, self.q.parameters)

    @cached_property
    def V_point(self):
        """V at one point z (1-D), returned as a 1-element array."""
        return scalarize([self.q.V], self.q.coordinates, self.q.parameters)

    @cached_property
    def _V_over_Theta_point(self):
        """``fast`` of :func:`point_functions` for [V(x, θ), V(x, θ̄₁), …, V(x, θ̄_L)] at one point
        z = (x, θ): V_point's generated code repeated over Θ (:func:`_repeated`), each value bit
        for bit V_point's, x's common parts computed once (else V_point per θ̄)."""
        q = self.q
        raw, values = _generated([q.V], q.coordinates, q.parameters)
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

    def grad_V(self, Z):
        return self._grad_V(Z)

    def F(self, Z):
        """Closed-loop flow (f + g κ, ϖ), shape (N, n + r)."""
        return self._F(Z)

    def jac_F(self, Z):
        """𝒟F, shape (N, n + r, n + r)."""
        d = self.q.n + self.q.r
        return self._jac_F(Z).reshape(-1, d, d)

    def V_dot(self, Z):
        """⟨∇V, F⟩ at each point (`eqn:prop_kappa`), shape (N,); one fused expression."""
        return self._V_dot(Z)[:, 0]

    def kappa(self, Z):
        return self._kappa(Z)

    def sigma(self, Z):
        return self._sigma(Z)

    def w(self, Z):
        return self._w(Z)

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

    def h(self, Z):
        """Domain constraint values h_i(x), shape (N, k); 𝒳 = {h ≥ 0}."""
        return self._h(Z)

    def grad_h(self, Z):
        """∇ₓ h_i, shape (N, k, n)."""
        return self._grad_h(Z).reshape(len(np.atleast_2d(Z)), len(self.q.domain), self.q.n)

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
