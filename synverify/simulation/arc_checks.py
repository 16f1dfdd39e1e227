"""Checks of a hybrid arc, independent of how it was computed: its hybrid time domain, and the
system's data ``(f, C, g, D)`` at its samples and jumps (paper, ``eqn:hybrid_closed_loop1``).

Each rule (`ArcRule`) gets a `Finding`, its worst case over the arc; `ArcCheck` holds them all.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np

from .arcs import HybridArc
from .hybrid import HybridSystem, _checked_number, _guard_value

__all__ = ["ArcCheck", "ArcRule", "Finding", "check_against_data", "check_hybrid_time_domain"]


class ArcRule(enum.Enum):
    """Rules a hybrid arc is checked against; the value states the rule."""

    JUMP_STEP = "j increases by 0 or 1 between consecutive samples"
    FLOW_TIME = "t increases between consecutive samples with the same j"
    JUMP_TIME = "t is repeated where j increases"
    FINITE = "every state is finite"
    JUMP_MAP = "x+ = jump_map(x) at every jump"
    JUMP_SET = "every pre-jump state is in D"
    FLOW_SET = "every flowed sample is in C"


@dataclass(frozen=True)
class Finding:
    """The worst case of one rule over an arc.

    Attributes
    ----------
    rule : ArcRule
        The rule.
    ok : bool
        Whether the rule holds everywhere.
    value : float or None
        The worst measured quantity (None when the rule applies to no sample): the deviation of
        the j step (JUMP_STEP), the smallest time step (FLOW_TIME), the largest |time step|
        across a jump (JUMP_TIME), the number of non-finite states (FINITE), the largest
        ``max|x+ - jump_map(x)|`` (JUMP_MAP), the smallest ``jump_set`` (JUMP_SET) or
        ``flow_set`` (FLOW_SET).
    index : int or None
        Sample index of the worst case (for a rule on consecutive pairs, the first of the pair).
    """

    rule: ArcRule
    ok: bool
    value: float | None = None
    index: int | None = None

    def __str__(self) -> str:
        if self.value is None:
            return f"{self.rule.name}: not applicable ({self.rule.value})"
        verdict = "holds" if self.ok else "FAILS"
        where = "" if self.index is None else f" at sample {self.index}"
        return f"{self.rule.name}: {verdict}, worst {self.value:.3g}{where} ({self.rule.value})"


@dataclass(frozen=True, repr=False)
class ArcCheck:
    """Verdict of checking an arc: ``ok`` and the worst case of every rule.

    Attributes
    ----------
    ok : bool
        Whether every rule holds.
    message : str
        Summary naming the failed rules.
    findings : tuple of Finding
        One per rule checked.
    """

    ok: bool
    message: str
    findings: tuple[Finding, ...] = field(default_factory=tuple)

    def __repr__(self) -> str:
        return "\n".join([f"ArcCheck(ok={self.ok}): {self.message}"] + [f"  {f}" for f in self.findings])


def _finding(rule: ArcRule, values, indices, bound: float, *, lower: bool, strict: bool = False) -> Finding:
    """Worst case of ``values`` (at sample ``indices``) against a lower or upper ``bound``; NaN fails."""
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return Finding(rule, True)
    signed = values if lower else -values
    limit = bound if lower else -bound
    holds = signed > limit if strict else signed >= limit
    nan = np.isnan(values)
    k = int(np.argmax(nan)) if nan.any() else int(np.argmin(signed))
    return Finding(rule, bool(holds.all()), float(values[k]), int(indices[k]))


def _verdict(findings: list[Finding]) -> ArcCheck:
    failed = [f.rule.name for f in findings if not f.ok]
    message = f"all {len(findings)} rules hold" if not failed else "fails " + ", ".join(failed)
    return ArcCheck(not failed, message, tuple(findings))


def check_hybrid_time_domain(arc: HybridArc) -> ArcCheck:
    """Check that an arc's samples lie on a hybrid time domain, in order.

    Between consecutive samples either j is unchanged and t increases (a flow), or j increases
    by exactly 1 and t is repeated (a jump).

    Parameters
    ----------
    arc : HybridArc
        The arc to check.

    Returns
    -------
    ArcCheck
        With findings for `ArcRule.JUMP_STEP`, `ArcRule.FLOW_TIME` and `ArcRule.JUMP_TIME`.

    Examples
    --------
    >>> from synverify.simulation.arcs import HybridArc
    >>> check_hybrid_time_domain(HybridArc([0.0, 1.0, 0.5], [0, 0, 1], [[0.0], [1.0], [0.0]])).message
    'fails JUMP_TIME'
    """
    dt, dj = np.diff(arc.t), np.diff(arc.j)
    pairs = np.arange(dt.size)
    flow, jump = dj == 0, dj != 0
    return _verdict(
        [
            _finding(ArcRule.JUMP_STEP, np.abs(dj - np.clip(dj, 0, 1)), pairs, 0.0, lower=False),
            _finding(ArcRule.FLOW_TIME, dt[flow], pairs[flow], 0.0, lower=True, strict=True),
            _finding(ArcRule.JUMP_TIME, np.abs(dt[jump]), pairs[jump], 0.0, lower=False),
        ]
    )


def check_against_data(system: HybridSystem, arc: HybridArc, tol: float = 1e-8) -> ArcCheck:
    """Re-check an arc against the system's data, independently of how it was computed.

    Every state is finite; every jump satisfies ``max|x+ - jump_map(x)| <= tol`` and
    ``jump_set(x) >= -tol`` at the pre-jump state; every sample of a segment that flowed (more
    than one sample) has ``flow_set(x) >= -tol``. The set functions take one state, so they are
    evaluated sample by sample.

    Parameters
    ----------
    system : HybridSystem
        The data the arc should satisfy.
    arc : HybridArc
        The arc to check.
    tol : float, optional
        Absolute tolerance of all three rules.

    Returns
    -------
    ArcCheck
        With findings for `ArcRule.FINITE`, `ArcRule.JUMP_MAP`, `ArcRule.JUMP_SET` and
        `ArcRule.FLOW_SET`.

    Examples
    --------
    >>> import numpy as np
    >>> from synverify.simulation.hybrid import HybridSystem, solve_hybrid
    >>> timer = HybridSystem(flow_map=lambda x: np.ones(1), jump_map=lambda x: np.zeros(1),
    ...                      flow_set=lambda x: 1.0 - x[0], jump_set=lambda x: x[0] - 1.0)
    >>> check_against_data(timer, solve_hybrid(timer, [0.0], T=5.0, J=10).arc).ok
    True
    >>> check_against_data(timer, HybridArc([0.0, 0.0], [0, 1], [[0.5], [0.0]])).message
    'fails JUMP_SET'
    """
    tol = _checked_number(tol, "tol", minimum=0.0)
    pre = arc.jumps
    finite = np.isfinite(arc.x).all(axis=1)
    first_bad = np.flatnonzero(~finite)[:1]
    jump_errors = [
        np.max(np.abs(arc.x[k + 1] - np.asarray(system.jump_map(arc.x[k]), dtype=float)), initial=0.0)
        for k in pre
    ]
    sizes = np.diff(np.r_[0, pre + 1, arc.t.size])
    flowed = np.flatnonzero(np.repeat(sizes > 1, sizes))
    return _verdict(
        [
            Finding(ArcRule.FINITE, bool(finite.all()), float(np.count_nonzero(~finite)),
                    int(first_bad[0]) if first_bad.size else None),
            _finding(ArcRule.JUMP_MAP, jump_errors, pre, tol, lower=False),
            _finding(ArcRule.JUMP_SET, [_guard_value(system.jump_set, arc.x[k], "jump_set") for k in pre],
                     pre, -tol, lower=True),
            _finding(ArcRule.FLOW_SET, [_guard_value(system.flow_set, arc.x[k], "flow_set") for k in flowed],
                     flowed, -tol, lower=True),
        ]
    )
