"""Hypothesis strategies for the state space of any design, and for the navigation instance of §IV.

Use them to write your own properties of a design (the property suites ``synverify.properties``
and the repository's ``properties/`` are built on them). States are numpy arrays in the order of
:attr:`Quadruple.coordinates`.

Any design (from the quadruple alone: its search box, 𝒳 = {h ≥ 0, e = 0}, 𝒜):

- :func:`domain_states` — states (x, θ) of a quadruple in 𝒳 × ℝʳ: in the search box
  (projected onto the manifold {e = 0} when 𝒳 has one), on and next to ∂𝒳, at and next to
  given critical points (and the points of 𝒜), and far away along the coordinates in which
  𝒳 × ℝʳ is unbounded (see :data:`REGIONS`);
- :func:`quadruple_states` — full states of any quadruple: for a construction of Prop. 1/2 the
  base state is drawn by :func:`domain_states` of its base and lifted to η = σ(x, θ),
  u = κ̄(x, η) (`eqn:def_A_s`, `eqn:def_A_b`), or moved off that manifold (see :data:`OFFSETS`);
- :func:`into_domain` — a point moved into 𝒳 (onto the manifold, across violated constraints);
- :func:`describe_state` — a state in the design's own coordinate names.

The navigation instance (§IV): :func:`positions`, :func:`switching_values`, :func:`base_states`
and :func:`states` draw ``(p1, p2, θ)`` for the nominal quadruple, ``(p1, p2, η1, η2, θ)`` for
the smooth one and ``(p1, p2, η1, η2, u1, u2, θ)`` for the backstepping one, with the scene's
geometry (obstacle, barrier band, the critical point p* rotated by θ); every drawn position lies
in the free space 𝒳_p = {‖p − p_o‖ ≥ r_o + ε} in floating point, including the points drawn
exactly on ∂𝒳. :func:`parameter_sets` draws valid navigation parameter sets.

Examples
--------
>>> import numpy as np
>>> from hypothesis import given, settings
>>> from synverify.registry import preset_design
>>> from synverify.strategies import quadruple_states
>>> q = preset_design("circle").hybrid
>>> @settings(max_examples=20, database=None)
... @given(quadruple_states(q))
... def test_states_lie_on_the_circle(z):
...     assert abs(z[0] ** 2 + z[1] ** 2 - 1) <= 1e-12
>>> test_states_lie_on_the_circle()

>>> from synverify.navigation.params import preset
>>> from synverify.strategies import base_states
>>> params = preset("paper")
>>> @settings(max_examples=20, database=None)
... @given(base_states(params))
... def test_positions_are_free(z):
...     assert np.hypot(z[0] - 0.0, z[1] - 5.0) >= 2.0 + 0.1
>>> test_positions_are_free()
"""

from __future__ import annotations

import functools
import math
import re

import numpy as np
from hypothesis import strategies as st

from .navigation.params import NavigationParameters, parse_parameters

__all__ = ["REGIONS", "OFFSETS", "domain_states", "quadruple_states", "into_domain", "free_coordinates",
           "switching_values", "positions", "base_states", "states", "parameter_sets", "describe_state"]

REGIONS = ("bulk", "boundary", "critical", "far")
"""Where states are drawn: the search box; on and next to ∂𝒳; at and next to the critical
points (and 𝒜); far away. For the navigation strategies, the boundary layer is the barrier
band and the critical points are those of V_nav rotated by θ (see :func:`positions`)."""

OFFSETS = ("on", "near", "box", "far")
"""How the extra coordinates (η, u) of a constructed quadruple are drawn: on the lifted
manifold η = σ(x, θ), u = κ̄(x, η) (`eqn:def_A_s`, `eqn:def_A_b`); next to it; anywhere in the
quadruple's search box; far away."""


def _log_uniform(lo, hi):
    """Floats spread evenly in log scale over [lo, hi] (0 < lo < hi)."""
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: 10.0 ** e)


def _signed(strategy):
    return st.tuples(st.sampled_from((1.0, -1.0)), strategy).map(lambda t: t[0] * t[1])


def _angles():
    return st.floats(-math.pi, math.pi)


def _check_choice(name, values, allowed):
    values = tuple(values)
    bad = [v for v in values if v not in allowed]
    if not values or bad:
        raise ValueError(f"{name}: expected a non-empty subset of {allowed}, got {values!r}")
    return values


def _rotation(theta):
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


@functools.lru_cache(maxsize=64)
def _critical_points(params: NavigationParameters):
    """p_d and, when it lies in 𝒳, the undesired critical point p* of V_nav (`eqn:critical_V_nav`)."""
    from .navigation.analysis import critical_point_on_ray

    _, p_star, inside = critical_point_on_ray(params)
    points = [np.asarray(params.destination, float)]
    if inside:
        points.append(np.asarray(p_star, float))
    return tuple(points)


def _into_free_space(params, p):
    """``p`` itself if d_o(p) ≥ ε in floating point (evaluated as the model does), else p moved
    radially onto ∂𝒳 (a few ulps further out when rounding asks for it)."""
    po = np.asarray(params.obstacle_center, float)
    r_o, eps = params.obstacle_radius, params.epsilon
    clearance = lambda q: math.sqrt((q[0] - po[0]) ** 2 + (q[1] - po[1]) ** 2) - r_o - eps
    if clearance(p) >= 0:
        return p
    radius = math.hypot(*(p - po))
    direction = (p - po) / radius if radius > 0 else np.array([1.0, 0.0])
    scale = 1.0
    while clearance(p := po + ((r_o + eps) * scale) * direction) < 0:
        scale *= 1 + 2e-16
    return p


def switching_values(params: NavigationParameters, far=False):
    """Values of the switching variable θ ∈ ℝ.

    Parameters
    ----------
    params : NavigationParameters
        The parameter set; Θ and 0 are always among the values drawn.
    far : bool, optional
        Also draw |θ| up to 10⁴ (V grows like γ_θθ²/2 there).

    Returns
    -------
    SearchStrategy[float]
        0 and the points of Θ, uniform values in [−π, π], values next to 0 (down to 10⁻¹⁰),
        and with ``far`` large ones.
    """
    parts = [st.sampled_from(sorted({0.0, *params.theta_set})), _angles(),
             _signed(_log_uniform(1e-10, 1e-2))]
    if far:
        parts.append(_signed(_log_uniform(1.0, 1e4)))
    return st.one_of(*parts)


@st.composite
def _position(draw, params, region, theta):
    po = np.asarray(params.obstacle_center, float)
    r_bar = params.obstacle_radius + params.epsilon
    if region == "bulk":
        from .navigation.model import search_box

        lo, hi = search_box(params)
        # a point drawn inside the obstacle (a few per cent of the box) is moved onto ∂𝒳 below
        p = np.array([draw(st.floats(lo[0], hi[0])), draw(st.floats(lo[1], hi[1]))])
    elif region == "boundary":
        band = params.r_s - params.epsilon
        gap = draw(st.one_of(st.just(0.0), _log_uniform(1e-12, 2.0 * band)))
        angle = draw(_angles())
        p = po + (r_bar + gap) * np.array([math.cos(angle), math.sin(angle)])
    elif region == "critical":
        centre = draw(st.sampled_from(_critical_points(params)))
        radius = draw(st.one_of(st.just(0.0), _log_uniform(1e-9, 1e-1)))
        angle = draw(_angles())
        # 𝒯(·, θ)⁻¹ of a critical point of V_nav: there ∇_p𝒱(p, θ) = 0 (eqn:def_grad_p_V)
        p = po + _rotation(-theta) @ (centre - po) + radius * np.array([math.cos(angle), math.sin(angle)])
    else:  # far
        scale = math.dist(params.obstacle_center, params.destination) + params.obstacle_radius + params.r_s
        radius = scale * draw(_log_uniform(10.0, 1e6))
        angle = draw(_angles())
        p = po + radius * np.array([math.cos(angle), math.sin(angle)])
    return _into_free_space(params, p)


def positions(params: NavigationParameters, regions=REGIONS, theta=0.0):
    """Positions p ∈ 𝒳_p, as arrays of shape (2,).

    Parameters
    ----------
    params : NavigationParameters
        The parameter set (obstacle, margin, barrier band, destination).
    regions : sequence of str, optional
        A subset of :data:`REGIONS`: ``bulk`` (the search box of the model), ``boundary`` (on ∂𝒳
        and at log-spread distances up to twice the barrier band), ``critical`` (at and within
        10⁻¹ of 𝒯(·, θ)⁻¹(c) for c = p_d and the undesired critical point p*, where
        ∇_p𝒱(p, θ) = 0), ``far`` (10 to 10⁶ times the scene's size away).
    theta : float, optional
        The θ that rotates the ``critical`` points (0: the critical points of V_nav themselves).

    Returns
    -------
    SearchStrategy[numpy.ndarray]
    """
    regions = _check_choice("regions", regions, REGIONS)
    return st.one_of(*[_position(params, region, float(theta)) for region in regions])


@st.composite
def _base_state(draw, params, region):
    if region == "critical":
        # the critical points themselves have θ = 0 (eqn:def_V'_critical_set); for θ ≠ 0 the
        # points drawn are those where ∇_p𝒱(·, θ) = 0, where only ϖ moves the state
        theta = draw(st.one_of(st.just(0.0), _signed(_log_uniform(1e-12, 1e-6)), switching_values(params)))
    else:
        theta = draw(switching_values(params, far=region == "far"))
    p = draw(_position(params, region, theta))
    return np.array([p[0], p[1], theta])


def base_states(params: NavigationParameters, regions=REGIONS):
    """States (p1, p2, θ) ∈ 𝒳 × ℝ of the nominal quadruple (Prop. 3), as arrays of shape (3,).

    Parameters
    ----------
    params : NavigationParameters
    regions : sequence of str, optional
        Where p is drawn (see :func:`positions`); θ comes from :func:`switching_values`, with
        large values in the ``far`` region and values at and next to 0 near the critical points.

    Returns
    -------
    SearchStrategy[numpy.ndarray]
    """
    regions = _check_choice("regions", regions, REGIONS)
    return st.one_of(*[_base_state(params, region) for region in regions])


def _unit(draw, k):
    """A direction in ℝᵏ from a single drawn integer: one choice whatever k is. (Branches whose
    draws differ a lot in length make hypothesis's capped early test cases overrun, and
    hypothesis 6.170 then replays the same prefix thousands of times.)"""
    v = np.random.default_rng(draw(st.integers(0, 2 ** 32 - 1))).normal(size=k)
    return v / np.linalg.norm(v)


def _offset(draw, q, z, offsets):
    """The lifted state ``z`` of construction ``q`` with its extra coordinates (η, u) left on the
    lifted manifold or moved as one drawn offset says (see :data:`OFFSETS`)."""
    extra = slice(q.base.n, q.n)
    k = q.n - q.base.n
    lo, hi = (np.asarray(b, float)[extra] for b in q.search_box)
    how = draw(st.sampled_from(offsets))
    if how == "near":
        z[extra] += draw(_log_uniform(1e-9, 1e-1)) * (1.0 + np.abs(z[extra]).max()) * _unit(draw, k)
    elif how == "box":
        z[extra] = [draw(st.floats(float(a), float(b))) for a, b in zip(lo, hi, strict=True)]
    elif how == "far":
        z[extra] += draw(_log_uniform(10.0, 1e4)) * float(np.max(hi - lo)) * _unit(draw, k)
    return z


def _near_the_lift(region, offsets):
    """Next to the critical points only the states on or near the lifted manifold are drawn."""
    if region != "critical":
        return offsets
    return tuple(o for o in offsets if o in ("on", "near")) or offsets


@st.composite
def _full_state(draw, q, params, regions, offsets):
    region = draw(st.sampled_from(regions))
    base = draw(_base_state(params, region))
    if q.base is None:
        return base
    return _offset(draw, q, q.lift_points(base[None])[0], _near_the_lift(region, offsets))


def states(q, params: NavigationParameters, regions=REGIONS, offsets=OFFSETS):
    """Full states of quadruple ``q`` (nominal, smooth or backstepping), shape (n + r,).

    Parameters
    ----------
    q : Quadruple
        A quadruple of :func:`synverify.navigation.design.build_design` (or a variant of one made
        with :meth:`Quadruple.with_changes`).
    params : NavigationParameters
        The parameter set ``q`` was built from.
    regions : sequence of str, optional
        Where (p, θ) is drawn (see :func:`base_states`).
    offsets : sequence of str, optional
        How η (and u) are drawn, a subset of :data:`OFFSETS` (only ``on`` and ``near`` of them
        next to the critical points); ignored for the nominal quadruple.

    Returns
    -------
    SearchStrategy[numpy.ndarray]

    Examples
    --------
    >>> import numpy as np
    >>> from hypothesis import given, settings
    >>> from synverify.navigation.design import build_design
    >>> from synverify.navigation.params import preset
    >>> params = preset("paper")
    >>> design = build_design(params)
    >>> @settings(max_examples=5, database=None)
    ... @given(states(design.smooth, params, offsets=("on",)))
    ... def test_eta_on_the_manifold(z):  # η = σ(θ) (eqn:kappa_decomp2)
    ...     assert np.allclose(z[2:4], design.hybrid.compiled().sigma(z[[0, 1, 4]][None])[0])
    >>> test_eta_on_the_manifold()
    """
    offsets = _check_choice("offsets", offsets, OFFSETS)
    return _full_state(q, params, _check_choice("regions", regions, REGIONS), offsets)


# ------------------------------------------------------------------------------ any design

_POOLS = "synverify.strategies"
"""Key of the per-quadruple sample pools in :attr:`Quadruple.cache` (they live as long as q)."""

_POOL_SIZE = 256


def free_coordinates(q):
    """The coordinates of ``q`` along which far states go, a boolean mask of shape (n + r,):
    those in which 𝒳 × ℝʳ is unbounded (:func:`~synverify.model.domain.unbounded_mask`) and
    that no manifold constraint involves (moving along those would only be projected back)."""
    key = _POOLS + ".free"
    if key not in q.cache:
        import sympy as sp

        from .model.domain import unbounded_mask

        mask = np.array(unbounded_mask(q), bool)
        on_manifold = set().union(*(sp.sympify(e).free_symbols for e in q.manifold))
        for i, symbol in enumerate(q.coordinates):
            if symbol in on_manifold:
                mask[i] = False
        q.cache[key] = mask
    return q.cache[key].copy()


def _nudge_inside(cq, z, index):
    """``z`` (on {h_index = 0} up to rounding) moved along ∇h_index by the fewest ulps that put
    it in 𝒳 in floating point; None if that does not happen within a few hundred ulps·2⁶⁰."""
    q = cq.q
    z = np.array(z, float)
    grad = cq.grad_h(z[None])[0, index]
    norm = float(np.linalg.norm(grad))
    if not (np.isfinite(norm) and norm > 0):
        return None
    unit = grad / norm
    step = 1e-16 * (1.0 + float(np.abs(z[: q.n]).max()))
    for _ in range(64):
        if cq.in_domain(z[None])[0]:
            return z
        z[: q.n] += step * unit
        if q.manifold:
            z = cq.project(z[None])[0]
        step *= 2.0
    return None


def _pools(q):
    """Per quadruple, once: the box scale, Sobol points of 𝒳 in the search box, points of 𝒳 on
    each piece {h_i = 0} of ∂𝒳 with the unit inward normals there, and the free coordinates."""
    if _POOLS not in q.cache:
        from .search.sampling import boundary_points, domain_points
        from .search.worst import box_scale

        cq = q.compiled()
        inside = domain_points(cq, _POOL_SIZE, 0)
        boundary, normals = [], []
        for index in range(len(q.domain)):
            for z in boundary_points(cq, _POOL_SIZE // 4, index + 1, index):
                z = _nudge_inside(cq, z, index)
                if z is None:
                    continue
                grad = cq.grad_h(z[None])[0, index]
                boundary.append(z)
                normals.append(np.concatenate([grad / np.linalg.norm(grad), np.zeros(q.r)]))
        q.cache[_POOLS] = {
            "scale": box_scale(q), "inside": inside, "free": free_coordinates(q),
            "boundary": np.array(boundary).reshape(-1, q.n + q.r),
            "normals": np.array(normals).reshape(-1, q.n + q.r),
        }
    return q.cache[_POOLS]


def into_domain(q, z):
    """``z`` moved into 𝒳 of quadruple ``q``, or None.

    The x-part is projected onto the manifold {e = 0} (when 𝒳 has one) and moved across every
    violated constraint h_i < 0 by Newton steps along ∇h_i to just inside (h_i ≈ 10⁻¹³·(1 + ‖x‖∞));
    θ is left alone. None when the result is not in 𝒳 in floating point (e.g. a projection from
    a point where the constraint gradients vanish, or a NaN).

    Parameters
    ----------
    q : Quadruple
    z : array_like, shape (n + r,)

    Returns
    -------
    numpy.ndarray or None
    """
    cq = q.compiled()
    Z = np.array(np.asarray(z, float).reshape(1, q.n + q.r))
    if q.manifold:
        Z = cq.project(Z)
    if cq.in_domain(Z)[0]:
        return Z[0]
    if not q.domain or not np.all(np.isfinite(Z)):
        return None
    n = q.n
    for _ in range(40):
        h = cq.h(Z)[0]
        if not np.all(np.isfinite(h)):
            return None
        violated = np.flatnonzero(h < 0)
        if not violated.size:
            break
        grad = cq.grad_h(Z)[0]
        target = 1e-13 * (1.0 + float(np.abs(Z[0, :n]).max()))
        for i in violated:
            norm2 = float(grad[i] @ grad[i])
            if not (np.isfinite(norm2) and norm2 > 0):
                return None
            Z[0, :n] += ((target - h[i]) / norm2) * grad[i]
        if q.manifold:
            Z = cq.project(Z)
    return Z[0] if cq.in_domain(Z)[0] else None


def _from_pool(draw, points):
    return np.array(points[draw(st.integers(0, len(points) - 1))], float)


@st.composite
def _bulk(draw, q):
    lo, hi = (np.asarray(b, float) for b in q.search_box)
    z = np.array([draw(st.floats(float(a), float(b))) for a, b in zip(lo, hi, strict=True)])
    inside = into_domain(q, z)
    if inside is not None:
        return inside
    pool = _pools(q)["inside"]
    if not len(pool):
        raise ValueError(f"{q.name}: no point of 𝒳 was found in the search box, so no state can "
                         "be drawn (is 𝒳 empty, or a curve written as two inequalities?)")
    return _from_pool(draw, pool)


@st.composite
def _boundary(draw, q):
    pools = _pools(q)
    if not len(pools["boundary"]):  # 𝒳 has no boundary constraint (or none was reached)
        return draw(_bulk(q))
    k = draw(st.integers(0, len(pools["boundary"]) - 1))
    z = np.array(pools["boundary"][k])
    gap = draw(st.one_of(st.just(0.0), _log_uniform(1e-12, 0.1 * pools["scale"])))
    if gap:
        moved = into_domain(q, z + gap * pools["normals"][k])
        z = moved if moved is not None else z
    return z


@st.composite
def _critical(draw, q, centres):
    centre = _from_pool(draw, centres)
    radius = draw(st.one_of(st.just(0.0), _log_uniform(1e-9, 1e-1)))
    if not radius:
        return centre
    z = centre + radius * (1.0 + float(np.abs(centre).max())) * _unit(draw, q.n + q.r)
    moved = into_domain(q, z)
    return moved if moved is not None else centre


@st.composite
def _far(draw, q):
    pools = _pools(q)
    z = draw(_bulk(q))
    free = pools["free"]
    if not free.any():  # 𝒳 × ℝʳ is bounded: nothing is far
        return z
    z[free] += pools["scale"] * draw(_log_uniform(10.0, 1e6)) * _unit(draw, int(free.sum()))
    moved = into_domain(q, z)
    return moved if moved is not None else draw(_bulk(q))


def _centres(q, critical):
    """𝒜 and the given critical points that lie in 𝒳, shape (K, n + r)."""
    points = [np.asarray(q.desired, float).reshape(-1, q.n + q.r)]
    if critical is not None and len(critical):
        points.append(np.asarray(critical, float).reshape(-1, q.n + q.r))
    Z = np.vstack(points)
    return Z[q.compiled().in_domain(Z)] if len(Z) else Z


def _region(q, region, centres):
    if region == "bulk":
        return _bulk(q)
    if region == "boundary":
        return _boundary(q)
    if region == "critical":
        return _critical(q, centres) if len(centres) else _bulk(q)
    return _far(q)


def domain_states(q, regions=REGIONS, critical=None):
    """States z = (x, θ) of quadruple ``q`` with x ∈ 𝒳, shape (n + r,), from ``q`` alone.

    Parameters
    ----------
    q : Quadruple
        Any quadruple: its search box, its 𝒳 = {h ≥ 0} (and manifold {e = 0}) and its 𝒜 are
        all that is used.
    regions : sequence of str, optional
        A subset of :data:`REGIONS`: ``bulk`` (uniform floats in the search box, projected onto
        the manifold and moved into 𝒳 by :func:`into_domain`; a Sobol point of 𝒳 when that
        fails), ``boundary`` (points of ∂𝒳 — in 𝒳 in floating point — and points moved inward
        from them by log-spread distances 10⁻¹² … 0.1 × the box scale), ``critical`` (the
        points of 𝒜 and of ``critical``, and points within 10⁻⁹ … 10⁻¹ (relative) of them in
        any direction), ``far`` (a bulk state moved 10 … 10⁶ box scales along the free
        coordinates: those in which 𝒳 × ℝʳ is unbounded and no manifold constraint involves).
        Without a domain constraint, ``boundary`` draws bulk states.
    critical : array_like, shape (K, n + r), optional
        Critical points of ``q`` to draw at and next to (e.g. equilibria found by
        :func:`synverify.search.optimize.find_equilibria`); points outside 𝒳 are ignored.

    Returns
    -------
    SearchStrategy[numpy.ndarray]

    Examples
    --------
    >>> import numpy as np
    >>> from hypothesis import given, settings
    >>> from synverify.registry import preset_design
    >>> q = preset_design("two-obstacles").hybrid
    >>> @settings(max_examples=30, database=None)
    ... @given(domain_states(q, regions=("boundary", "far")))
    ... def test_in_the_free_space(z):
    ...     assert q.compiled().in_domain(z[None])[0]
    >>> test_in_the_free_space()
    """
    regions = _check_choice("regions", regions, REGIONS)
    centres = _centres(q, critical)
    return st.one_of(*[_region(q, region, centres) for region in regions])


@st.composite
def _quadruple_state(draw, q, regions, offsets, centres):
    region = draw(st.sampled_from(regions))
    base_q = q.base if q.base is not None else q
    z = draw(_region(base_q, region, centres))
    if q.base is None:
        return z
    return _offset(draw, q, q.lift_points(z[None])[0], _near_the_lift(region, offsets))


def quadruple_states(q, regions=REGIONS, offsets=OFFSETS, critical=None):
    """Full states of any quadruple ``q``, shape (n + r,), from the quadruple alone.

    For a nominal quadruple these are :func:`domain_states`. For a construction of Prop. 1 or
    Prop. 2 (``q.base`` set) the base state (x, θ) is drawn by :func:`domain_states` of the base
    and lifted to η = σ(x, θ) (and u = κ̄(x, η)), the lifted manifold of `eqn:def_A_s`
    (`eqn:def_A_b`); ``offsets`` then says how η, u are drawn.

    Parameters
    ----------
    q : Quadruple
    regions : sequence of str, optional
        Where the (base) state is drawn, a subset of :data:`REGIONS` (see :func:`domain_states`).
    offsets : sequence of str, optional
        A subset of :data:`OFFSETS` (only ``on`` and ``near`` of them next to the critical
        points); ignored for a nominal quadruple.
    critical : array_like, shape (K, n₀ + r), optional
        Critical points of the nominal quadruple (``q.base`` for a construction, else ``q``), in
        its coordinates; the ``critical`` region draws at and next to them and 𝒜.

    Returns
    -------
    SearchStrategy[numpy.ndarray]

    Examples
    --------
    >>> import numpy as np
    >>> from hypothesis import given, settings
    >>> from synverify.registry import preset_design
    >>> design = preset_design("paper")
    >>> q = design.quadruple("smooth")
    >>> @settings(max_examples=10, database=None)
    ... @given(quadruple_states(q, offsets=("on",)))
    ... def test_eta_is_sigma(z):  # η = σ(x, θ) on the lifted manifold (eqn:def_A_s)
    ...     assert np.allclose(z[2:4], design.hybrid.compiled().sigma(z[[0, 1, 4]][None])[0])
    >>> test_eta_is_sigma()
    """
    regions = _check_choice("regions", regions, REGIONS)
    offsets = _check_choice("offsets", offsets, OFFSETS)
    base_q = q.base if q.base is not None else q
    return _quadruple_state(q, regions, offsets, _centres(base_q, critical))


@st.composite
def _parameter_set(draw, lemma3, backstepping):
    u = lambda lo, hi: draw(st.floats(lo, hi))
    logu = lambda lo, hi: draw(_log_uniform(lo, hi))
    po = [u(-10.0, 10.0), u(-10.0, 10.0)]
    r_o, eps = logu(0.1, 5.0), logu(1e-3, 0.5)
    r_d = eps * (2.0 + logu(1e-2, 1e2))                       # the destination's clearance
    r_s = eps + u(0.05, 0.95) * (r_d - eps)                   # r_s ∈ (ε, r_d)
    angle = draw(_angles())
    pd = [po[0] + (r_o + r_d) * math.cos(angle), po[1] + (r_o + r_d) * math.sin(angle)]
    d = math.dist(po, pd)
    if lemma3:
        # Lemma 3: |θ̄| ∈ (0, π), 0 < γ_θ < 4 r_o‖p_d − p_o‖/π², δ ∈ (0, δ_V*] (Prop. 3)
        magnitudes = draw(st.lists(st.floats(0.05, 3.0), min_size=1, max_size=3, unique=True))
        theta_set = [m * draw(st.sampled_from((1.0, -1.0))) for m in magnitudes]
        gamma_max = 4 * r_o * d / math.pi ** 2
        gamma_theta = u(0.05, 0.95) * gamma_max
        theta_m = max(abs(t) for t in theta_set)
        delta = u(0.05, 1.0) * (gamma_max / 2 - gamma_theta / 2) * theta_m ** 2
        # Prop. 4 with Lemma 4's c_k: 0 < γ_s < δ/c_k, δ_s ∈ (0, δ − γ_s c_k]
        c_k = (1 - math.cos(theta_m)) * d ** 2
        gamma_s = u(0.05, 0.95) * delta / c_k
        delta_s = u(0.05, 1.0) * (delta - gamma_s * c_k)
    else:
        theta_set = draw(st.lists(st.floats(-2 * math.pi, 2 * math.pi), min_size=1, max_size=3,
                                  unique=True))
        gamma_theta, delta = logu(1e-3, 1e2), logu(1e-4, 1.0)
        gamma_s, delta_s = logu(1e-4, 1e1), logu(1e-5, 1.0)
    data = {
        "obstacle": {"center": po, "radius": r_o},
        "barrier": {"epsilon": eps, "r_s": r_s, "rho": logu(0.1, 100.0)},
        "target": {"destination": pd},
        "hybrid": {"theta_set": theta_set, "gamma_theta": gamma_theta, "k_p": logu(0.1, 50.0),
                   "k_theta": logu(1e-3, 1.0), "delta": delta},
        "smooth": {"gamma_s": gamma_s, "k_eta": logu(0.1, 200.0), "delta_s": delta_s},
    }
    with_backstepping = draw(st.booleans()) if backstepping is None else backstepping
    if with_backstepping:
        data["backstepping"] = {"gamma_b": logu(1e-2, 10.0), "k_b": logu(0.1, 100.0),
                                "delta_b": delta_s if lemma3 else logu(1e-5, 1.0)}
    return parse_parameters(data)


def parameter_sets(lemma3=False, backstepping=None):
    """Valid parameter sets: every standing assumption of §IV holds.

    Parameters
    ----------
    lemma3 : bool, optional
        Also satisfy the hypotheses of Lemma 3 (|θ̄| ∈ (0, π) for θ̄ ∈ Θ, γ_θ below
        4r_o‖p_d − p_o‖/π²) with δ ∈ (0, δ_V*] as Prop. 3 asks, and choose γ_s < δ/c_k,
        δ_s ≤ δ − γ_s c_k with Lemma 4's c_k as Prop. 4 asks.
    backstepping : bool or None, optional
        Whether the ``[backstepping]`` section is present; ``None`` draws both.

    Returns
    -------
    SearchStrategy[NavigationParameters]
        Validated by :func:`~synverify.navigation.params.parse_parameters`.

    Examples
    --------
    >>> from hypothesis import given, settings
    >>> from synverify.navigation.analysis import lemma3
    >>> @settings(max_examples=20, database=None)
    ... @given(parameter_sets(lemma3=True))
    ... def test_delta_is_below_lemma3s_bound(p):
    ...     assert 0 < p.delta <= lemma3(p)[1]
    >>> test_delta_is_below_lemma3s_bound()
    """
    return _parameter_set(bool(lemma3), backstepping)


_GLYPHS = {"theta": "θ", "eta": "η"}


def describe_state(q, z) -> str:
    """A state of ``q`` in the paper's terms, e.g. ``p = (0, 7.269), η = (0, 0), θ = 0``.

    Parameters
    ----------
    q : Quadruple
    z : array_like, shape (n + r,)

    Returns
    -------
    str
    """
    z = np.asarray(z, float).ravel()
    groups: dict[str, list[float]] = {}
    for symbol, value in zip(q.coordinates, z, strict=True):
        stem = re.sub(r"\d+$", "", str(symbol))
        groups.setdefault(_GLYPHS.get(stem, stem), []).append(float(value))
    order = sorted(groups, key=lambda g: (g == "θ", list(groups).index(g)))
    shown = lambda v: f"{v:.10g}"
    return ", ".join(f"{g} = {shown(groups[g][0])}" if len(groups[g]) == 1
                     else f"{g} = ({', '.join(map(shown, groups[g]))})" for g in order)
