"""Vectorized quasi-random sampling of 𝒳 × ℝʳ: the box, its boundary, and far beyond it."""

from __future__ import annotations

import numpy as np
from scipy.stats import qmc

__all__ = ["sobol_box", "domain_points", "boundary_points", "near_boundary_points", "radial_points"]


def sobol_box(lower, upper, n, seed):
    """``n`` scrambled Sobol points in the box [lower, upper] (n rounded up to a power of 2)."""
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    m = max(1, int(np.ceil(np.log2(max(n, 2)))))
    unit = qmc.Sobol(len(lower), scramble=True, seed=seed).random_base2(m)
    return lower + (upper - lower) * unit


def domain_points(cq, n, seed, box=None):
    """Sobol points of the search box that lie in 𝒳 (finite, all h ≥ 0)."""
    lo, hi = box if box is not None else cq.q.search_box
    Z = sobol_box(lo, hi, n, seed)
    return Z[cq.in_domain(Z)]


def boundary_points(cq, n, seed, index=0, iterations=30):
    """Points of the box projected onto {h_index = 0} by Newton steps along ∇h (vectorized).

    Returns only points that converged (|h| ≤ 1e-12 scale) and satisfy the other constraints.
    """
    lo, hi = cq.q.search_box
    Z = sobol_box(lo, hi, n, seed)
    nx = cq.q.n
    for _ in range(iterations):
        h = cq.h(Z)[:, index]
        grad = cq.grad_h(Z)[:, index, :]
        norm2 = np.einsum("ij,ij->i", grad, grad)
        with np.errstate(all="ignore"):
            Z[:, :nx] -= (h / norm2)[:, None] * grad
    h = cq.h(Z)
    scale = 1.0 + np.abs(Z[:, :nx]).max(axis=1)
    ok = np.all(np.isfinite(Z), axis=1) & (np.abs(h[:, index]) <= 1e-12 * scale)
    others = np.delete(h, index, axis=1)
    ok &= np.all(others >= 0, axis=1) if others.size else True
    return Z[ok]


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
        layers.append(B)
    Z = np.vstack(layers) if layers else np.zeros((0, cq.q.n + cq.q.r))
    return Z[cq.in_domain(Z)]


def radial_points(cq, n, seed, r_min, r_max):
    """Points far from the box centre: random directions, log-uniform radii in [r_min, r_max]."""
    lo, hi = (np.asarray(b, float) for b in cq.q.search_box)
    rng = np.random.default_rng(seed)
    directions = rng.normal(size=(n, len(lo)))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    radii = np.exp(rng.uniform(np.log(r_min), np.log(r_max), size=n))
    Z = (lo + hi) / 2 + directions * radii[:, None]
    return Z[cq.in_domain(Z)]
