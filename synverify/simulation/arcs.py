"""Hybrid arcs on a hybrid time domain (paper, `eqn:hybrid_system`), as `solve_hybrid` records them.

A hybrid time domain is a union of intervals ``[t_j, t_{j+1}] × {j}``; an arc samples its state
on one, in order, with both states at a jump (the pre-jump sample at ``(t_j, j)``, the post-jump
sample at ``(t_j, j + 1)``). `HybridArc` holds the samples and a dense interpolant per segment of
constant ``j`` (`FlowSegment`); `HybridSolution` adds why the solution ended
(`TerminationCause`) and the work it took.
"""

from __future__ import annotations

import enum
import operator
from dataclasses import dataclass
from functools import cached_property
from typing import Callable

import numpy as np

from .dop853 import dense_values

__all__ = ["FlowSegment", "HybridArc", "HybridSolution", "TerminationCause"]


class TerminationCause(enum.Enum):
    """Why a hybrid solution ended; the value is a short human description."""

    TIME_REACHED = "the flow time reached T"
    JUMPS_REACHED = "the jump count reached J"
    ZENO = "Zeno behaviour: many jumps in almost no flow time"
    LEFT_FLOW_AND_JUMP_SETS = "the state left C and D: the solution cannot be continued"
    NON_FINITE_STATE = "the flow map or the jump map produced a non-finite value"
    FINITE_ESCAPE = "the state blew up in finite flow time"
    WORK_LIMIT_REACHED = "the limit on flow-map evaluations was reached (a stiff flow?)"
    SOLVER_FAILED = "the ODE solver failed"

    @property
    def success(self) -> bool:
        """True when the solution ended at a requested limit (T or J)."""
        return self in (TerminationCause.TIME_REACHED, TerminationCause.JUMPS_REACHED)


def _read_only(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class FlowSegment:
    """The part of a hybrid arc with one jump counter ``j``.

    Attributes
    ----------
    j : int
        Jump counter of the segment.
    t, x : ndarray
        Samples, shapes ``(m,)`` and ``(m, n)``; ``m == 1`` for a segment without flow.
    interpolant : callable or None
        The solver's dense output (an ``OdeSolution``, as ``solve_ivp``'s) on ``[t[0], t[-1]]``, or None (then `state_at` interpolates
        the samples linearly).
    """

    j: int
    t: np.ndarray
    x: np.ndarray
    interpolant: Callable | None = None

    @property
    def length(self) -> float:
        """Flow time spent in the segment, ``t[-1] - t[0]``."""
        return float(self.t[-1] - self.t[0])

    def state_at(self, t) -> np.ndarray:
        """State at time(s) ``t`` in ``[t[0], t[-1]]``, shape ``np.shape(t) + (n,)`` (not range-checked)."""
        tq = np.asarray(t, dtype=float)
        if self.interpolant is not None:
            values = dense_values(self.interpolant, tq)
            return self.interpolant(tq).T if values is None else values
        if self.t.size == 1:
            return np.broadcast_to(self.x[0], tq.shape + self.x.shape[1:]).copy()
        k = np.clip(np.searchsorted(self.t, tq, side="right") - 1, 0, self.t.size - 2)
        w = (tq - self.t[k]) / (self.t[k + 1] - self.t[k])
        return self.x[k] + w[..., None] * (self.x[k + 1] - self.x[k])


@dataclass(frozen=True, repr=False, eq=False)
class HybridArc:
    """Samples of a hybrid arc on a hybrid time domain, in order.

    At a jump both states are recorded: the pre-jump sample ``(t_k, j)`` and the post-jump sample
    ``(t_k, j + 1)``, at the same time. Construction checks shapes only; use
    `check_hybrid_time_domain` to validate the domain.

    Parameters
    ----------
    t : array_like, shape (N,)
        Flow times.
    j : array_like of int, shape (N,)
        Jump counters.
    x : array_like, shape (N, n)
        States.
    interpolants : tuple, optional
        One dense interpolant (or None) per segment of constant ``j``; empty for none at all.

    Examples
    --------
    >>> arc = HybridArc(t=[0.0, 1.0, 1.0, 2.0], j=[0, 0, 1, 1], x=[[0.0], [1.0], [0.0], [1.0]])
    >>> arc.jump_count, arc.jump_times.tolist(), arc.flow_lengths.tolist()
    (1, [1.0], [1.0, 1.0])
    >>> arc.at(0.25, 0).tolist()
    [0.25]
    """

    t: np.ndarray
    j: np.ndarray
    x: np.ndarray
    interpolants: tuple = ()

    def __post_init__(self):
        t = np.array(self.t, dtype=float)
        j = np.array(self.j)
        x = np.array(self.x, dtype=float)
        if t.ndim != 1 or t.size == 0:
            raise ValueError(f"t must be a non-empty 1-D array, got shape {t.shape}.")
        if j.shape != t.shape or not np.issubdtype(j.dtype, np.integer):
            raise ValueError(
                f"j must be an integer array of the same shape as t {t.shape}, "
                f"got {j.dtype} of shape {j.shape}."
            )
        if x.ndim != 2 or x.shape[0] != t.size:
            raise ValueError(f"x must have shape (N, n) with N = len(t) = {t.size}, got {x.shape}.")
        interpolants = tuple(self.interpolants)
        n_segments = int(np.count_nonzero(np.diff(j))) + 1
        if interpolants and len(interpolants) != n_segments:
            raise ValueError(
                f"interpolants must hold one entry per segment of constant j ({n_segments}), "
                f"got {len(interpolants)}; pass () for none."
            )
        object.__setattr__(self, "t", _read_only(t))
        object.__setattr__(self, "j", _read_only(j.astype(np.int64)))
        object.__setattr__(self, "x", _read_only(x))
        object.__setattr__(self, "interpolants", interpolants)

    @cached_property
    def jumps(self) -> np.ndarray:
        """Indices ``k`` of the pre-jump samples; the post-jump sample of each is ``k + 1``."""
        return _read_only(np.flatnonzero(np.diff(self.j)))

    @property
    def jump_count(self) -> int:
        """Number of jumps."""
        return int(self.jumps.size)

    @property
    def jump_times(self) -> np.ndarray:
        """Flow times of the jumps, shape ``(jump_count,)``."""
        return self.t[self.jumps]

    @cached_property
    def _segment_starts(self) -> np.ndarray:
        return np.r_[0, self.jumps + 1]

    @cached_property
    def segments(self) -> tuple[FlowSegment, ...]:
        """The segments of constant ``j``, in order (views of the arc's arrays)."""
        starts = self._segment_starts
        ends = np.r_[starts[1:], self.t.size]
        interpolants = self.interpolants or (None,) * starts.size
        return tuple(
            FlowSegment(int(self.j[a]), self.t[a:b], self.x[a:b], interp)
            for a, b, interp in zip(starts, ends, interpolants)
        )

    @property
    def flow_lengths(self) -> np.ndarray:
        """Flow time of each segment, shape ``(jump_count + 1,)``."""
        return np.array([segment.length for segment in self.segments])

    def at(self, t, j) -> np.ndarray:
        """State at hybrid time ``(t, j)``.

        Parameters
        ----------
        t : float or array_like of float, shape (m,)
            Flow time(s) within the interval of segment ``j``.
        j : int
            Jump counter.

        Returns
        -------
        ndarray, shape (n,) or (m, n)
            From the segment's dense interpolant when there is one, else linear interpolation.

        Raises
        ------
        ValueError
            If ``j`` is not in the domain or ``t`` is outside the flow interval of segment ``j``.
        """
        j = operator.index(j)
        matches = np.flatnonzero(self.j[self._segment_starts] == j)
        if not matches.size:
            raise ValueError(
                f"j={j} is not in the arc's domain: j takes the values {self.j[0]}..{self.j[-1]}."
            )
        segment = self.segments[matches[0]]
        tq = np.asarray(t, dtype=float)
        if tq.ndim > 1:
            raise ValueError(f"t must be a scalar or a 1-D array, got shape {tq.shape}.")
        lo, hi = float(segment.t[0]), float(segment.t[-1])
        outside = ~((tq >= lo) & (tq <= hi))
        if np.any(outside):
            bad = float(np.atleast_1d(tq)[np.atleast_1d(outside)][0])
            raise ValueError(
                f"t={bad!r} is outside [{lo!r}, {hi!r}], the flow interval of j={j}; "
                "(t, j) must lie in the arc's hybrid time domain."
            )
        return segment.state_at(tq)

    def __repr__(self) -> str:
        return (
            f"HybridArc: {self.t.size} samples of dimension {self.x.shape[1]}, "
            f"t in [{self.t[0]:.6g}, {self.t[-1]:.6g}], j in {self.j[0]}..{self.j[-1]} "
            f"({self.jump_count} jumps)"
        )


@dataclass(frozen=True, repr=False, eq=False)
class HybridSolution:
    """A hybrid arc computed by `solve_hybrid`, with why it ended.

    Attributes
    ----------
    arc : HybridArc
        The computed samples.
    termination_cause : TerminationCause
        Why the solution ended.
    message : str
        Human-readable account of the termination, with time, jump counter and values.
    nfev : int
        Flow-map evaluations summed over all flows (each counted as `solve_ivp` counts them).
    """

    arc: HybridArc
    termination_cause: TerminationCause
    message: str
    nfev: int = 0

    @property
    def success(self) -> bool:
        """True when the solution ended at T or J."""
        return self.termination_cause.success

    @property
    def final_state(self) -> np.ndarray:
        """Last recorded state."""
        return self.arc.x[-1]

    def __repr__(self) -> str:
        return "\n".join(
            [
                f"HybridSolution: {self.termination_cause.name}: {self.message}",
                f"     success: {self.success}",
                f"         arc: {self.arc!r}",
                f"        nfev: {self.nfev}",
                f" final_state: {np.array2string(self.final_state, precision=6)}",
            ]
        )
