"""Scrambled Sobol' points without importing scipy.stats (it costs ~0.4 s a run).

:func:`scrambled_sobol` gives, bit for bit, scipy 1.17's
``qmc.Sobol(d, scramble=True, seed=seed).random_base2(m)`` (default 30 bits, integer seed):

* direction numbers of Joe & Kuo (ACM TOMS 29, 2003; file new-joe-kuo-6.21201), read from
  scipy's own copy, expanded by the recurrence of Bratley & Fox (ACM TOMS 14, 1988, §2);
* Owen's linear matrix scramble (a random lower-triangular binary matrix per dimension, unit
  diagonal, on the bits most significant first) and a random digital shift, both drawn from
  ``np.random.default_rng(seed)`` as scipy draws them: the shift bits, then the matrices;
* points in Gray-code order (Antonov & Saleev), scaled by 2⁻³⁰.

When scipy's data file is not where it is expected, scipy.stats computes the points.
"""

from __future__ import annotations

import functools
import importlib.util
import os

import numpy as np

__all__ = ["BITS", "scrambled_sobol"]

BITS = 30
"""scipy's default precision: every coordinate is an integer times 2⁻³⁰."""


def _direction_file():
    """Path of scipy's ``stats/_sobol_direction_numbers.npz``, or None (found without
    importing scipy.stats)."""
    spec = importlib.util.find_spec("scipy")
    for folder in (spec.submodule_search_locations or []) if spec else []:
        path = os.path.join(folder, "stats", "_sobol_direction_numbers.npz")
        if os.path.isfile(path):
            return path
    return None


@functools.lru_cache(maxsize=1)
def _joe_kuo():
    """scipy's table of primitive polynomials and initial direction numbers (poly, vinit),
    read once; None when the file is not found. (vinit is stored column-major: its first rows
    cannot be read without decompressing the whole file.)"""
    path = _direction_file()
    if path is None:
        return None
    with np.load(path) as table:
        return table["poly"], table["vinit"]


@functools.lru_cache(maxsize=64)
def _direction_numbers(d):
    """The (d, BITS) matrix of direction numbers v[k, j] (integers of BITS bits), read-only."""
    table = _joe_kuo()
    if d > len(table[0]):
        raise ValueError(f"d = {d}: direction numbers are tabulated up to d = {len(table[0])}")
    poly, vinit = (np.asarray(a[:d], np.int64) for a in table)
    degree = np.frexp(poly.astype(float))[1] - 1          # bit length of the polynomial − 1
    v = np.zeros((d, BITS), np.int64)
    v[0] = 1                                              # dimension 1: the van der Corput sequence
    for s in np.unique(degree[1:]):
        rows = np.flatnonzero(degree == s)
        p = poly[rows]
        v[rows, :s] = vinit[rows, :s]
        for j in range(s, BITS):                          # Bratley & Fox's recurrence
            new = v[rows, j - s]
            for k in range(s):
                new ^= ((p >> (s - 1 - k)) & 1) * (v[rows, j - k - 1] << (k + 1))
            v[rows, j] = new
    v <<= BITS - 1 - np.arange(BITS)
    v.setflags(write=False)
    return v


def _scramble(v, rng):
    """scipy's LMS + digital shift of the direction numbers ``v``: (shift, scrambled v)."""
    d = len(v)
    shift = rng.integers(2, size=(d, BITS), dtype=np.uint32) @ (1 << np.arange(BITS))
    ltm = np.tril(rng.integers(2, size=(d, BITS, BITS), dtype=np.uint32)).astype(np.int64)
    ltm[:, np.arange(BITS), np.arange(BITS)] = 1
    weight = BITS - 1 - np.arange(BITS)                   # bit i of a vector weighs 2^weight[i]
    bits = (v[:, :, None] >> weight) & 1                  # (d, j, i), most significant first
    scrambled = (bits @ ltm.transpose(0, 2, 1)) & 1       # row j ↦ L · (bits of v[:, j]) mod 2
    return shift, (scrambled << weight).sum(axis=2)


def scrambled_sobol(d, m, seed):
    """The 2^m scrambled Sobol' points of [0, 1)^d for an integer ``seed``: scipy's
    ``qmc.Sobol(d, scramble=True, seed=seed).random_base2(m)``, bit for bit."""
    if not 0 <= m <= BITS:
        raise ValueError(f"2^{m} points: at most 2^{BITS} are distinct")
    if _joe_kuo() is None:
        from scipy.stats import qmc

        return qmc.Sobol(d, scramble=True, seed=seed).random_base2(m)
    shift, v = _scramble(_direction_numbers(d), np.random.default_rng(seed))
    X = np.empty((2 ** m, d), np.int64)
    X[0] = shift
    for b in range(m):  # reflected Gray code: gray(2^b + k) = 2^b + gray(2^b - 1 - k)
        X[2 ** b: 2 ** (b + 1)] = X[2 ** b - 1:: -1] ^ v[:, b]
    return X * 2.0 ** -BITS
