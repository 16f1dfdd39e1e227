"""Hypothesis strategies for the navigation instance of §IV.

:func:`positions`, :func:`switching_values`, :func:`base_states` and :func:`states` draw
``(p1, p2, θ)`` for the nominal quadruple, ``(p1, p2, η1, η2, θ)`` for the smooth one and
``(p1, p2, η1, η2, u1, u2, θ)`` for the backstepping one, with the scene's geometry (obstacle,
barrier band, the critical point p* rotated by θ); every drawn position lies in the free space
𝒳_p = {‖p − p_o‖ ≥ r_o + ε} in floating point, including the points drawn exactly on ∂𝒳.
:func:`parameter_sets` draws valid navigation parameter sets. The strategies of any design are
in :mod:`synverify.strategies` (whose :data:`~synverify.strategies.REGIONS` and
:data:`~synverify.strategies.OFFSETS` these take too).

Examples
--------
>>> import numpy as np
>>> from hypothesis import given, settings
>>> from synverify.navigation.params import preset
>>> from synverify.navigation.strategies import base_states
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

import numpy as np
from hypothesis import strategies as st

from ..strategies import OFFSETS, REGIONS, _check_choice, _log_uniform, _near_the_lift, _offset
from .params import NavigationParameters, parse_parameters

__all__ = ["switching_values", "positions", "base_states", "states", "parameter_sets"]


def _signed(strategy):
    return st.tuples(st.sampled_from((1.0, -1.0)), strategy).map(lambda t: t[0] * t[1])


def _angles():
    return st.floats(-math.pi, math.pi)


def _rotation(theta):
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


@functools.lru_cache(maxsize=64)
def _critical_points(params: NavigationParameters):
    """p_d and, when it lies in 𝒳, the undesired critical point p* of V_nav (`eqn:critical_V_nav`)."""
    from .analysis import critical_point_on_ray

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
        from .model import search_box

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
