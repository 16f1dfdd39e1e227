"""Derivatives in the paper's conventions: the gradient ∇ (a column) and the Jacobian 𝒟."""

from __future__ import annotations

import sympy as sp

__all__ = ["gradient", "jacobian"]


def gradient(expr, symbols) -> sp.Matrix:
    """Column vector ∇ expr with respect to ``symbols``."""
    return sp.Matrix([sp.diff(expr, s) for s in symbols])


def jacobian(vector: sp.Matrix, symbols) -> sp.Matrix:
    """𝒟 vector = ∂vector/∂symbolsᵀ (the paper's Jacobian convention)."""
    return vector.jacobian(sp.Matrix(list(symbols))) if symbols else sp.zeros(vector.rows, 0)
