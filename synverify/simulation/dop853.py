"""DOP853 (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.5 and §II.6) with scipy's algorithm.

The formulas of one step — its stages, error norm, next step size, dense output and its
evaluation — are written once, for one state (shape (n,), ``h`` a float) or for rows of states
(shape (M, n), ``h`` one step per row, shape (M,)) of an autonomous right-hand side F:
`batch.py` advances many arcs with them, `Dop853` one flow of `solve_hybrid`. They are those of
scipy's `DOP853` (its public tableau ``A, B, E3, E5, D, A_EXTRA``; its initial step, error norm
and step-size factors), and on one state they form scipy's sums in scipy's order: a flow takes
`solve_ivp`'s steps to the last bit. Rows are summed in another order (the same steps, the
states equal to rounding, which the error estimate's cancellation can magnify).
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy.integrate import DOP853, OdeSolution

__all__ = ["Dop853", "Dop853Step", "dense_values"]

# scipy's explicit Runge–Kutta step-size control (its SAFETY, MIN_FACTOR, MAX_FACTOR)
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_EXPONENT = -1.0 / (DOP853.error_estimator_order + 1)
STAGES = DOP853.n_stages  # 12; stage 12 is f at the step's end, stages 13–15 the dense output's
_B, _E3, _E5, _D = DOP853.B, DOP853.E3, DOP853.E5, DOP853.D
# the rows of the tableau that form stages 1–11 and 13–15: stage s from the s stages before it
_A = [a[:s] for s, a in enumerate(DOP853.A[1:], start=1)]
_A_EXTRA = [a[:s] for s, a in enumerate(DOP853.A_EXTRA, start=STAGES + 1)]
_TINY = np.finfo(float).tiny  # an error norm of 0 gives the largest factor, without dividing by 0
_TOO_SMALL_STEP = "Required step size is less than spacing between numbers."  # solve_ivp's message


def _column(h, y):
    """``h`` shaped to scale ``y``'s rows: itself for one state, (M, 1) for rows."""
    return h if y.ndim == 1 else h[:, None]


def _combine(a, K):
    """``Σᵢ aᵢ K[i]`` over the first len(a) stages, of a state's or rows' shape (scipy's
    ``np.dot(K.T, a)``: on one state, the same sum in the same order)."""
    s = len(a)
    if K.ndim == 2:
        return np.dot(K[:s].T, a)
    return np.dot(K[:s].reshape(s, -1).T, a).reshape(K.shape[1:])


def _square_norm(values):
    """Squared 2-norm of a state (as scipy forms it, ``np.linalg.norm(x) ** 2``) or of each row."""
    return np.linalg.norm(values) ** 2 if values.ndim == 1 else np.sum(values * values, axis=-1)


def _rms(values):
    """RMS norm of a state (scipy's ``norm``) or of each row."""
    if values.ndim == 1:
        return np.linalg.norm(values) / values.size ** 0.5
    return np.sqrt(np.mean(values * values, axis=-1))


def initial_step(F, y, f, span, rtol, atol):
    """scipy's ``select_initial_step`` (Hairer, Nørsett & Wanner, §II.4): one F call."""
    scale = atol + np.abs(y) * rtol
    d0, d1 = _rms(y / scale), _rms(f / scale)
    h0 = np.where((d0 < 1e-5) | (d1 < 1e-5), 1e-6, 0.01 * d0 / np.where(d1 > 0, d1, 1.0))
    h0 = np.minimum(h0, span)
    d2 = _rms((F(y + _column(h0, y) * f) - f) / scale) / h0
    small = (d1 <= 1e-15) & (d2 <= 1e-15)
    with np.errstate(divide="ignore"):
        h1 = np.where(small, np.maximum(1e-6, h0 * 1e-3), (0.01 / np.maximum(d1, d2)) ** (-_EXPONENT))
    return np.minimum.reduce([100.0 * h0, h1, span])


def _stages(F, y, K, h, rows, first):
    """Fill stages ``first, first + 1, …`` of K, one per row of the tableau (``_A``,
    ``_A_EXTRA``), from ``y`` and ``h`` (autonomous: the stages' times are not needed)."""
    hk = _column(h, y)
    for s, a in enumerate(rows, start=first):
        K[s] = F(y + hk * _combine(a, K))


def rk_step(F, y, f, h):
    """One DOP853 step: the new state and the stages K, shape (16,) + y.shape (K[12] is f at
    the step's end; 13–15 are left for `dense`)."""
    K = np.empty((STAGES + 4, *y.shape))
    K[0] = f
    _stages(F, y, K, h, _A, 1)
    y_new = y + _column(h, y) * _combine(_B, K)
    K[STAGES] = F(y_new)
    return y_new, K


def error_norm(K, h, y, y_new, rtol, atol):
    """scipy's DOP853 error norm (its 5th- and 3rd-order estimates combined), per row."""
    scale = atol + np.maximum(np.abs(y), np.abs(y_new)) * rtol
    err5 = _combine(_E5, K) / scale
    err3 = _combine(_E3, K) / scale
    e5, e3 = _square_norm(err5), _square_norm(err3)
    if y.ndim == 1:
        return 0.0 if e5 == 0 and e3 == 0 else np.abs(h) * e5 / np.sqrt((e5 + 0.01 * e3) * y.size)
    with np.errstate(invalid="ignore", divide="ignore"):
        norm = np.abs(h) * e5 / np.sqrt((e5 + 0.01 * e3) * y.shape[1])
    return np.where((e5 == 0) & (e3 == 0), 0.0, norm)


def step_factor(error, retried):
    """scipy's factor of the next step size after an attempt with this error norm: grow
    (≤ 10, ≤ 1 after a rejection in the same step) when accepted (< 1), shrink (≥ 0.2) when
    not (also for a NaN norm)."""
    if np.ndim(error) == 0:  # one state: scalar arithmetic (this runs at every step)
        factor = _SAFETY * error ** _EXPONENT if error != 0 else np.inf
        return min(1.0 if retried else _MAX_FACTOR, factor) if error < 1 else max(_MIN_FACTOR, factor)
    factor = _SAFETY * np.maximum(error, _TINY) ** _EXPONENT
    grow = np.minimum(np.where(retried, 1.0, _MAX_FACTOR), factor)
    return np.where(error < 1, grow, np.fmax(_MIN_FACTOR, factor))


def dense(F, y, y_new, K, h):
    """Coefficients (7,) + y.shape of DOP853's dense output on the step (3 more stages)."""
    _stages(F, y, K, h, _A_EXTRA, STAGES + 1)
    delta = y_new - y
    hk = _column(h, y)
    Q = np.empty((7, *y.shape))
    Q[0] = delta
    Q[1] = hk * K[0] - delta
    Q[2] = 2.0 * delta - hk * (K[STAGES] + K[0])
    Q[3:] = hk * np.dot(_D, K.reshape(len(K), -1)).reshape((len(_D), *y.shape))
    return Q


def interpolate(Q, y, s):
    """The dense output at step fractions ``s``: y + s(Q₀ + (1 − s)(Q₁ + s(Q₂ + …))).
    Q (7,) + shape, y broadcastable to shape; ``s`` broadcastable to shape[:-1]."""
    s = np.asarray(s)[..., None]
    out = np.zeros(np.broadcast_shapes(Q.shape[1:], s.shape))
    for i, coefficient in enumerate(Q[::-1]):
        out += coefficient
        out *= s if i % 2 == 0 else 1.0 - s
    return out + y


class Dop853Step:
    """A step's interpolant, as ``DOP853.dense_output()`` gives it: called with a time or a 1-D
    array of times, the state there, shape (n,) or (n, m)."""

    def __init__(self, t_old, t, y_old, Q):
        self.t_old, self.t, self.h, self.y_old, self.Q = t_old, t, t - t_old, y_old, Q

    def __call__(self, t):
        t = np.asarray(t)
        if t.ndim > 1:
            raise ValueError("`t` must be a float or a 1-D array.")
        return interpolate(self.Q, self.y_old, (t - self.t_old) / self.h).T


class Dop853:
    """One flow of an autonomous ``F(y)`` by DOP853, stepped as scipy's `DOP853` is: the same
    interface (``step()``, ``status``, ``t``, ``y``, ``t_old``, ``dense_output()``), the same
    initial step, step-size control, end at ``t_bound`` and failure (a step size below 10 ulps
    of t), forward in time. Each evaluation is one call of F, nothing wrapped around it."""

    def __init__(self, F, t0, y0, t_bound, *, rtol=1e-3, atol=1e-6, max_step=np.inf):
        if max_step <= 0:
            raise ValueError("`max_step` must be positive.")
        if np.any(rtol < 100 * np.finfo(float).eps):
            warnings.warn(f"At least one element of `rtol` is too small. Setting `rtol = "
                          f"np.maximum(rtol, {100 * np.finfo(float).eps})`.", stacklevel=3)
            rtol = np.maximum(rtol, 100 * np.finfo(float).eps)
        atol = np.asarray(atol)
        if atol.ndim > 0 and atol.shape != np.shape(y0):
            raise ValueError("`atol` has wrong shape.")
        if np.any(atol < 0):
            raise ValueError("`atol` must be positive.")
        self.F, self.rtol, self.atol, self.max_step = F, rtol, atol, max_step
        self.t, self.y, self.t_bound, self.t_old = t0, np.asarray(y0, dtype=float), t_bound, None
        self.status = "running"
        self.f = F(self.y)
        span = t_bound - t0
        self.h_abs = 0.0 if span == 0 else min(float(initial_step(F, self.y, self.f, span, rtol, atol)), max_step)
        self._last = None  # (y_old, K, h) of the step just taken, for dense_output

    def step(self):
        """Take one step (as ``OdeSolver.step``); the solver's message when it fails."""
        t, y = self.t, self.y
        if t == self.t_bound:
            self.t_old, self.status = t, "finished"
            return None
        min_step = 10 * abs(np.nextafter(t, np.inf) - t)
        h_abs = min(max(self.h_abs, min_step), self.max_step)
        retried = False
        while True:
            if h_abs < min_step:
                self.status = "failed"
                return _TOO_SMALL_STEP
            t_new = min(t + h_abs, self.t_bound)
            h = t_new - t
            y_new, K = rk_step(self.F, y, self.f, h)
            error = error_norm(K, h, y, y_new, self.rtol, self.atol)
            h_abs = abs(h) * step_factor(error, retried)
            if error < 1:
                break
            retried = True
        self.t_old, self.t, self.y, self.f, self.h_abs = t, t_new, y_new, K[STAGES], h_abs
        self._last = (y, K, h)
        if t_new >= self.t_bound:
            self.status = "finished"
        return None

    def dense_output(self) -> Dop853Step:
        """The last step's interpolant (three more evaluations of F)."""
        y_old, K, h = self._last
        return Dop853Step(self.t_old, self.t, y_old, dense(self.F, y_old, self.y, K, h))


_CHUNK = 4096  # points per gather of step coefficients in dense_values


def dense_values(solution, t: np.ndarray) -> np.ndarray | None:
    """``solution(t).T`` for an ascending `OdeSolution` of `Dop853Step` steps, the points
    evaluated together instead of one Python call per step: OdeSolution's choice of step (its
    breakpoints ``ts``, a point on one in the lower segment) and the steps' sum, the same
    operations on every point, so the same values. None for any other solution (then it is
    called itself)."""
    steps = getattr(solution, "interpolants", None)
    if not (isinstance(solution, OdeSolution) and steps and all(type(step) is Dop853Step for step in steps)):
        return None
    ts = np.asarray(solution.ts)
    if not ts[-1] >= ts[0]:
        return None
    flat = t.reshape(-1)
    k = np.clip(np.searchsorted(ts, flat, side="left") - 1, 0, len(steps) - 1)
    t_old, h = np.array([[step.t_old, step.h] for step in steps]).T
    Q, y_old = np.stack([step.Q for step in steps], axis=1), np.stack([step.y_old for step in steps])
    out = np.empty((flat.size, y_old.shape[1]))
    for start in range(0, flat.size, _CHUNK):
        rows = k[start:start + _CHUNK]
        s = (flat[start:start + _CHUNK] - t_old[rows]) / h[rows]
        out[start:start + _CHUNK] = interpolate(Q[:, rows], y_old[rows], s)
    return out.reshape(t.shape + y_old.shape[1:])
