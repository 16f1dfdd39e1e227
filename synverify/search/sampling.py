"""Vectorized quasi-random sampling of 𝒳 × ℝʳ: the box, its boundary, and far beyond it."""

from __future__ import annotations

import numpy as np

from .sobol import scrambled_sobol

__all__ = ["FAR", "sobol_box", "domain_points", "boundary_points", "near_boundary_points",
           "radial_points"]

FAR = 1e12
"""How far the searches go, as a multiple of the box scale: twelve decades beyond the box,
log-uniformly (a compactified sample of the unbounded directions)."""


def sobol_box(lower, upper, n, seed):
    """``n`` scrambled Sobol points in the box [lower, upper] (n rounded up to a power of 2):
    scipy's ``qmc.Sobol(d, scramble=True, seed=seed).random_base2(m)``, bit for bit, without
    importing scipy.stats (:func:`~synverify.search.sobol.scrambled_sobol`)."""
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    m = max(1, int(np.ceil(np.log2(max(n, 2)))))
    unit = scrambled_sobol(len(lower), m, seed)
    return lower + (upper - lower) * unit


def domain_points(cq, n, seed, box=None):
    """Sobol points of the search box that lie in 𝒳 (finite, all h ≥ 0)."""
    lo, hi = box if box is not None else cq.q.search_box
    Z = cq.project(sobol_box(lo, hi, n, seed))
    return Z[cq.in_domain(Z)]


def boundary_points(cq, n, seed, index=0, iterations=60, far=0):
    """Points projected onto {h_index = 0} by Newton steps along ∇h (vectorized).

    Starts: ``n`` Sobol points of the search box (widened to contain 𝒳's x-part when that is
    bounded) and ``far`` points at log-uniform distances out to ``FAR`` × the box scale, so
    that a boundary reaching far out is sampled there too. Returns only points that
    converged (|h| ≤ 1e-12 scale) and satisfy the other constraints.
    """
    from ..model.domain import bounded_x_box

    q = cq.q
    nx = q.n
    lo, hi = (np.array(b, float) for b in q.search_box)
    bounded = bounded_x_box(q)
    if bounded is not None:
        lo[:nx], hi[:nx] = np.minimum(lo[:nx], bounded[0]), np.maximum(hi[:nx], bounded[1])
    Z = sobol_box(lo, hi, n, seed)
    if far:
        rng = np.random.default_rng(seed + 1)
        scale = float(np.linalg.norm(hi - lo) / 2)
        direction = rng.normal(size=(far, nx))
        direction /= np.linalg.norm(direction, axis=1, keepdims=True)
        start = sobol_box(lo, hi, far, seed + 2)[:far]
        start[:, :nx] = (lo[:nx] + hi[:nx]) / 2 + direction * scale * np.exp(
            rng.uniform(0, np.log(FAR), far))[:, None]
        Z = np.vstack([Z, start])
    for _ in range(iterations):
        h = cq.h(Z)[:, index]
        grad = cq.grad_h(Z)[:, index, :]
        norm2 = np.einsum("ij,ij->i", grad, grad)
        with np.errstate(all="ignore"):
            Z[:, :nx] -= (h / norm2)[:, None] * grad
        Z = cq.project(Z, iterations=3)
    Z = inside_boundary(cq, Z, index)
    h = cq.h(Z)
    scale = 1.0 + np.abs(Z[:, :nx]).max(axis=1)
    ok = np.all(np.isfinite(Z), axis=1) & (np.abs(h[:, index]) <= 1e-12 * scale)
    others = np.delete(h, index, axis=1)
    ok &= np.all(others >= 0, axis=1) if others.size else True
    return Z[ok]


def inside_boundary(cq, Z, index, steps=8):
    """Points on {h_index = 0} that rounding left just outside (h < 0 by ~1e-16) moved along
    ∇h until h ≥ 0: a witness on ∂𝒳 must be a point of 𝒳."""
    Z = np.array(Z, dtype=float, copy=True)
    nx = cq.q.n
    for k in range(steps):
        with np.errstate(all="ignore"):
            h = cq.h(Z)[:, index]
            outside = np.isfinite(h) & (h < 0)
            if not outside.any():
                break
            grad = cq.grad_h(Z[outside])[:, index, :]
            norm2 = np.einsum("ij,ij->i", grad, grad)
            # twice the deficit plus a few ulps of h's own scale: enough to cross 0, never a
            # step of the size of the coordinates (η may be 10¹², p only 5)
            push = -2 * h[outside] + 4.0 ** k * 1e-16
            Z[outside, :nx] += (push / norm2)[:, None] * grad
    return Z


def near_boundary_points(cq, n, seed, depth):
    """Boundary points moved into 𝒳 along ∇h by log-uniform distances in [10⁻⁴, 1] × depth.

    Barrier terms act in a thin layer next to ∂𝒳; plain box sampling sees it rarely.
    """
    rng = np.random.default_rng(seed)
    layers = []
    for index in range(len(cq.q.domain)):
        B = boundary_points(cq, n, seed + index, index)
        grad = cq.grad_h(B)[:, index, :]
        unit = grad / np.linalg.norm(grad, axis=1, keepdims=True)
        B[:, : cq.q.n] += unit * (depth * np.exp(rng.uniform(np.log(1e-4), 0, len(B))))[:, None]
        layers.append(cq.project(B))
    Z = np.vstack(layers) if layers else np.zeros((0, cq.q.n + cq.q.r))
    return Z[cq.in_domain(Z)]


def radial_points(cq, n, seed, r_min, r_max):
    """Points far out: log-uniform radii in [r_min, r_max] along random directions of the
    coordinates in which 𝒳 × ℝʳ is unbounded, from random points of 𝒳 in the box (so the
    bounded part stays inside 𝒳). Only points of 𝒳 are returned."""
    from ..model.domain import unbounded_mask

    q = cq.q
    mask = unbounded_mask(q)
    rng = np.random.default_rng(seed)
    lo, hi = (np.asarray(b, float) for b in q.search_box)
    if mask.all():
        base = np.repeat(((lo + hi) / 2)[None], n, axis=0)
    else:
        inside = domain_points(cq, n, seed)
        if not len(inside) or not mask.any():
            return np.zeros((0, len(lo)))
        base = inside[rng.integers(len(inside), size=n)]
    directions = rng.normal(size=(n, int(mask.sum())))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    radii = np.exp(rng.uniform(np.log(r_min), np.log(r_max), size=n))
    Z = base.copy()
    Z[:, mask] += directions * radii[:, None]
    Z = cq.project(Z)
    return Z[cq.in_domain(Z)]
