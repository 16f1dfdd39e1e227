"""Hypothesis strategies for the state space of any design.

Use them to write your own properties of a design (the property suites ``synverify.properties``
and the repository's ``properties/`` are built on them). States are numpy arrays in the order of
:attr:`Quadruple.coordinates`. From the quadruple alone (its search box, 𝒳 = {h ≥ 0, e = 0}, 𝒜):

- :func:`domain_states` — states (x, θ) of a quadruple in 𝒳 × ℝʳ: in the search box
  (projected onto the manifold {e = 0} when 𝒳 has one), on and next to ∂𝒳, at and next to
  given critical points (and the points of 𝒜), and far away along the coordinates in which
  𝒳 × ℝʳ is unbounded (see :data:`REGIONS`);
- :func:`quadruple_states` — full states of any quadruple: for a construction of Prop. 1/2 the
  base state is drawn by :func:`domain_states` of its base and lifted to η = σ(x, θ),
  u = κ̄(x, η) (`eqn:def_A_s`, `eqn:def_A_b`), or moved off that manifold (see :data:`OFFSETS`);
- :func:`into_domain` — a point moved into 𝒳 (onto the manifold, across violated constraints);
- :func:`describe_state` — a state in the design's own coordinate names.

The navigation instance's own strategies (its scene's geometry, its parameter sets) are in
:mod:`synverify.navigation.strategies`.

Examples
--------
>>> from hypothesis import given, settings
>>> from synverify.registry import preset_design
>>> from synverify.strategies import quadruple_states
>>> q = preset_design("circle").hybrid
>>> @settings(max_examples=20, database=None)
... @given(quadruple_states(q))
... def test_states_lie_on_the_circle(z):
...     assert abs(z[0] ** 2 + z[1] ** 2 - 1) <= 1e-12
>>> test_states_lie_on_the_circle()
"""

from __future__ import annotations

import math
import re

import numpy as np
from hypothesis import strategies as st

__all__ = ["REGIONS", "OFFSETS", "domain_states", "quadruple_states", "into_domain", "free_coordinates",
           "describe_state"]

REGIONS = ("bulk", "boundary", "critical", "far")
"""Where states are drawn: the search box; on and next to ∂𝒳; at and next to the critical
points (and 𝒜); far away. For the navigation strategies, the boundary layer is the barrier
band and the critical points are those of V_nav rotated by θ
(:func:`synverify.navigation.strategies.positions`)."""

OFFSETS = ("on", "near", "box", "far")
"""How the extra coordinates (η, u) of a constructed quadruple are drawn: on the lifted
manifold η = σ(x, θ), u = κ̄(x, η) (`eqn:def_A_s`, `eqn:def_A_b`); next to it; anywhere in the
quadruple's search box; far away."""


def _log_uniform(lo, hi):
    """Floats spread evenly in log scale over [lo, hi] (0 < lo < hi)."""
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: 10.0 ** e)


def _check_choice(name, values, allowed):
    values = tuple(values)
    bad = [v for v in values if v not in allowed]
    if not values or bad:
        raise ValueError(f"{name}: expected a non-empty subset of {allowed}, got {values!r}")
    return values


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
