"""Hybrid-equation solver with HyEQ Toolbox semantics, built on scipy's ODE solvers (`solve_ivp`'s loop).

A hybrid system (paper, ``eqn:hybrid_closed_loop1``) is the data ``(f, C, g, D)``::

    x' = f(x)   for x in C = {x : flow_set(x) >= 0}
    x+ = g(x)   for x in D = {x : jump_set(x) >= 0}

`solve_hybrid` computes one solution on a hybrid time domain ``(t, j)`` (an `arcs.HybridArc`).
Flows are integrated by scipy's ODE solvers, stepped by `solve_ivp`'s own loop (`_integrate`: the
same steps, samples and event times); under DOP853 the steps are `dop853.Dop853`'s, scipy's
algorithm written out (the same steps and states). Jumps are located by solve_ivp's event
machinery on the *signed* guards ``jump_set`` (upward crossing of 0) and ``flow_set`` (downward
crossing of 0), so jump times are accurate to solver tolerance without restricting the step size.

Examples
--------
A bouncing ball with restitution 0.5 dropped from height 1:

>>> import numpy as np
>>> ball = HybridSystem(
...     flow_map=lambda x: np.array([x[1], -9.81]),
...     jump_map=lambda x: np.array([x[0], -0.5 * x[1]]),
...     flow_set=lambda x: x[0],
...     jump_set=lambda x: min(-x[0], -x[1]),
... )
>>> sol = solve_hybrid(ball, [1.0, 0.0], T=1.0, J=10)
>>> sol.termination_cause, sol.arc.jump_count
(<TerminationCause.TIME_REACHED: 'the flow time reached T'>, 2)
>>> round(float(sol.arc.jump_times[0]), 6)  # sqrt(2 / 9.81)
0.451524
"""

from __future__ import annotations

import enum
import inspect
import math
import operator
from dataclasses import dataclass
from functools import partial
from typing import Any, Callable, NamedTuple

import numpy as np
from scipy.integrate import BDF, DOP853, LSODA, RK23, RK45, OdeSolution, OdeSolver, Radau
from scipy.optimize import brentq

from .arcs import HybridArc, HybridSolution, TerminationCause
from .dop853 import Dop853

__all__ = ["HybridSystem", "Priority", "solve_hybrid"]


class Priority(enum.Enum):
    """Which of flowing and jumping wins where C and D overlap."""

    JUMP = "jump"
    """Jump whenever x is in D (the HyEQ Toolbox default)."""
    FLOW = "flow"
    """Flow while x is in C; jump only from D \\ C or when the flow leaves C inside D."""


@dataclass(frozen=True)
class HybridSystem:
    """Data ``(f, C, g, D)`` of an autonomous hybrid system with signed set functions.

    Parameters
    ----------
    flow_map : callable
        ``flow_map(x) -> dx/dt``, 1-D array of the same shape as ``x``.
    jump_map : callable
        ``jump_map(x) -> x+``, 1-D array of the same shape as ``x``.
    flow_set : callable or None
        ``flow_set(x) -> float``; the flow set is C = {x : flow_set(x) >= 0}. Must be continuous
        along flows: its downward zero crossing is located as "leaving C". ``None``: C is the
        closure of D's complement, {x : jump_set(x) <= 0} (``flow_set`` becomes ``−jump_set``);
        leaving C is then entering D, and one event per step is located instead of two.
    jump_set : callable
        ``jump_set(x) -> float``; the jump set is D = {x : jump_set(x) >= 0}. Must be continuous
        along flows: its upward zero crossing is located as a jump.
    priority : Priority, optional
        Rule on C ∩ D, `Priority.JUMP` by default (as in the HyEQ Toolbox).
    """

    flow_map: Callable[[np.ndarray], Any]
    jump_map: Callable[[np.ndarray], Any]
    flow_set: Callable[[np.ndarray], Any]
    jump_set: Callable[[np.ndarray], Any]
    priority: Priority = Priority.JUMP

    def __post_init__(self):
        if self.flow_set is None and callable(self.jump_set):
            object.__setattr__(self, "flow_set", _Complement(self.jump_set))
        for name in ("flow_map", "jump_map", "flow_set", "jump_set"):
            if not callable(getattr(self, name)):
                raise TypeError(f"{name} must be callable x -> value, got {getattr(self, name)!r}.")
        if not isinstance(self.priority, Priority):
            raise TypeError(
                f"priority must be a Priority, got {self.priority!r}; use Priority.JUMP or Priority.FLOW."
            )


class _Complement:
    """``−jump_set``: the flow set function of C = {jump_set ≤ 0}."""

    def __init__(self, jump_set):
        self.jump_set = jump_set

    def __call__(self, x):
        return -self.jump_set(x)


def _guard_value(fun, x, name: str) -> float:
    """Evaluate a set function and return its value as a float."""
    value = fun(x)
    if type(value) is not float and np.ndim(value) != 0:
        raise ValueError(f"system.{name} must return a scalar, got an array of shape {np.shape(value)}.")
    return float(value)


# ----------------------------------------------------------------------------------------------
# Solver
# ----------------------------------------------------------------------------------------------


class _Action(enum.Enum):
    FLOW = "flow"
    JUMP = "jump"


class _Stop(NamedTuple):
    cause: TerminationCause
    message: str


# solve_ivp locates an event by brentq with xtol = rtol = 4 eps: the ends of its last bracket lie
# within 4 eps (1 + |t|) of each other. Evaluations farther than twice that from the located time
# are not part of the crossing's bracket.
_ROOT_TOLERANCE = 4.0 * np.finfo(float).eps
_BRACKET = 2.0 * _ROOT_TOLERANCE

# Finite escape (see solve_hybrid): solve_ivp gave up at a state _ESCAPE_GROWTH times larger than
# at the start of the flow, whose own time scale |x| / |f(x)| is at most _ESCAPE_TIME * max(1, |t|).
_ESCAPE_GROWTH = 1e6
_ESCAPE_TIME = 1e-6

_FLOAT = np.dtype(float)
# Solvers whose evaluations of the right-hand side are their nfev: a `_FlowField`'s calls are
# theirs (the implicit ones also call it for their Jacobians)
_RUNGE_KUTTA = (RK23, RK45, DOP853)
_METHODS = {"RK23": RK23, "RK45": RK45, "DOP853": DOP853, "Radau": Radau, "BDF": BDF, "LSODA": LSODA}
# solve_ivp gives OdeSolution alt_segment=True for BDF and LSODA where scipy has the option (>= 1.12)
_ALT_SEGMENT = "alt_segment" in inspect.signature(OdeSolution).parameters


class _Guard:
    """A set function as a terminal `solve_ivp` event crossing 0 in ``direction``.

    The flow starts on one side of the set's boundary: inside C for the flow-set guard
    (``direction = -1``), outside D for the jump-set guard (``direction = +1``). The guard keeps the
    latest evaluation on each side, by exact membership: ``before`` on the starting side, ``after``
    on the other. Every step end before the event is on the starting side (a step end on the other
    side fires the event), and the root finder keeps its iterates inside its shrinking bracket, so
    when the event fires these are the two ends of its last bracket (one of them the located
    point). The states are kept by reference: solve_ivp passes a new array at every step and every
    dense-output evaluation, and keeps references to them itself.
    """

    terminal = True

    def __init__(self, fun, direction: float):
        self.fun = fun
        self.direction = direction
        self.starts_inside = direction < 0
        self.before: tuple[float, np.ndarray] | None = None
        self.after: tuple[float, np.ndarray] | None = None

    def __call__(self, t, x):
        value = self.fun(x)
        if value >= 0:  # (no comparison of numpy booleans here: this runs at every step)
            if self.starts_inside:
                self.before = (t, x)
            else:
                self.after = (t, x)
        elif self.starts_inside:
            self.after = (t, x)
        else:
            self.before = (t, x)
        return value

    def crosses(self, g, g_new) -> bool:
        """Whether the value went from ``g`` to ``g_new`` across 0 in the guard's direction
        (solve_ivp's ``find_active_events`` for one event)."""
        if self.direction > 0:
            return g <= 0 and g_new >= 0
        return g >= 0 and g_new <= 0

    def bracket(self, t: float) -> list[tuple[float, np.ndarray]]:
        """The recorded ends within the root finder's resolution of ``t``: ``after`` first."""
        width = _BRACKET * (1.0 + abs(t))
        return [end for end in (self.after, self.before) if end is not None and abs(end[0] - t) <= width]


class _WorkLimit(Exception):
    """Raised by the right-hand side when the run's evaluation budget is spent."""


class _FlowField:
    """``flow_map`` as an ODE right-hand side, as scipy's wrapper of ``fun`` sees it: the value is
    ``np.asarray(value, dtype=float)`` (called only for a value that is not a float array, which
    it returns unchanged), its shape is checked at every call (a (1,) value would broadcast
    silently), ``calls`` counts the evaluations and :class:`_WorkLimit` stops the integration after
    ``budget`` of them. Non-finite values are not looked for here (this runs at every stage of
    every step): a flow that fails is integrated again with `_CheckedFlowField` to tell why.
    The time ``t`` is not used (the flow is autonomous)."""

    def __init__(self, flow_map, shape: tuple[int, ...], budget=math.inf):
        self.flow_map = flow_map
        self.shape = shape
        self.budget, self.calls = budget, 0

    def __call__(self, t, x):
        self.calls += 1
        if self.calls > self.budget:
            raise _WorkLimit
        dx = self.flow_map(x)
        if dx.__class__ is not np.ndarray or dx.dtype is not _FLOAT:
            dx = np.asarray(dx, dtype=float)
        if dx.shape != self.shape:
            raise ValueError(f"system.flow_map must return an array of shape {self.shape}, got {dx.shape}.")
        return dx


class _CheckedFlowField(_FlowField):
    """`_FlowField` that also records the last non-finite value of ``flow_map``."""

    non_finite = None

    def __call__(self, t, x):
        dx = super().__call__(t, x)
        if not np.isfinite(dx).all():
            self.non_finite = dx
        return dx


class _Flow(NamedTuple):
    """One flow as `_integrate` computed it (the fields of solve_ivp's result that are used)."""

    t: np.ndarray            # (m,) sample times: the start, every step's end, the located event
    x: np.ndarray            # (m, n) states there
    sol: OdeSolution | None  # the steps' dense output, with dense_output
    status: int              # 0: t_bound reached, 1: an event fired, -1: the solver failed
    message: str | None      # the solver's, when it failed
    nfev: int
    event: int | None        # index of the event that fired


def _solver_class(method):
    if isinstance(method, str) and method in _METHODS:
        return _METHODS[method]
    if inspect.isclass(method) and issubclass(method, OdeSolver):
        return method
    raise ValueError(f"method must be one of {', '.join(_METHODS)} or an OdeSolver class, got {method!r}.")


def _integrate(fun, t0: float, t_bound: float, y0, events, method, dense_output: bool, **options) -> _Flow:
    """`solve_ivp`'s loop for terminal events (`_Guard`) without t_eval, and without its bookkeeping
    in arrays: the same solver, steps, samples and interpolants; the events are evaluated at
    every step's end and, where one crossed 0, located by the same brentq on the step's dense
    output (xtol = rtol = 4 eps), the earliest ending the flow. A `_FlowField` under DOP853 is
    stepped by `Dop853` (scipy's DOP853 without the wrappers its constructor puts around ``fun``;
    its interpolants, `Dop853Step`, are evaluated for many points at once by `arcs.FlowSegment`)."""
    if isinstance(fun, _FlowField) and method is DOP853:
        solver = Dop853(partial(fun, None), t0, y0, t_bound, **options)
    else:
        solver = method(fun, t0, y0, t_bound, vectorized=False, **options)
    ts, ys, interpolants = [t0], [y0], []
    g = [event(t0, y0) for event in events]
    status = message = fired = None
    while status is None:
        message = solver.step()
        if solver.status == "finished":
            status = 0
        elif solver.status == "failed":
            status = -1
            break
        t_old, t, y = solver.t_old, solver.t, solver.y
        sol = None
        if dense_output:
            sol = solver.dense_output()
            interpolants.append(sol)
        g_new = [event(t, y) for event in events]
        active = [k for k, event in enumerate(events) if event.crosses(g[k], g_new[k])]
        if active:
            if sol is None:
                sol = solver.dense_output()
            roots = [brentq(lambda s, event=events[k]: event(s, sol(s)), t_old, t,
                            xtol=_ROOT_TOLERANCE, rtol=_ROOT_TOLERANCE) for k in active]
            first = min(range(len(roots)), key=roots.__getitem__)
            fired, t, status = active[first], roots[first], 1
            y = sol(t)
        g = g_new
        if len(ts) > 1 and ts[-1] == t and dense_output:
            interpolants.pop()
        else:
            ts.append(t)
            ys.append(y)
    dense = None
    if dense_output:
        alt = {"alt_segment": True} if _ALT_SEGMENT and method in (BDF, LSODA) else {}
        dense = OdeSolution(ts, interpolants, **alt)
    counted = isinstance(fun, _FlowField) and method in _RUNGE_KUTTA
    return _Flow(np.array(ts), np.array(ys), dense, status, message, fun.calls if counted else solver.nfev, fired)


def _checked_state(x0) -> np.ndarray:
    try:
        x = np.array(x0, dtype=float)
    except (TypeError, ValueError) as error:
        raise ValueError(f"x0 must be a 1-D array of real numbers, got {x0!r}.") from error
    if x.ndim != 1 or x.size == 0:
        raise ValueError(
            f"x0 must be a non-empty 1-D array (one entry per state), got shape {x.shape}; "
            "flatten it with np.ravel if it holds a single state."
        )
    if not np.isfinite(x).all():
        raise ValueError(f"x0 must be finite, got {x}.")
    return x


def _checked_number(value, name: str, *, minimum: float) -> float:
    message = f"{name} must be a finite number >= {minimum:g}, got {value!r}."
    try:
        number = float(value)
    except (TypeError, ValueError) as error:
        raise ValueError(message) from error
    if not math.isfinite(number) or number < minimum:
        raise ValueError(message)
    return number


def _checked_count(value, name: str, *, minimum: int, allow_inf: bool = False) -> int | float:
    if allow_inf and value == math.inf:
        return math.inf
    try:
        count = operator.index(value)
    except TypeError as error:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}.") from error
    if count < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}.")
    return count


class _Run:
    """State of one `solve_hybrid` computation: the current point, the segments so far, counts."""

    def __init__(self, system, x0, T, J, solver_options, zeno_jumps, zeno_time, max_nfev=math.inf):
        self.max_nfev = max_nfev
        self.system = system
        self.T, self.J = T, J
        self.solver_options = solver_options
        self.zeno_jumps, self.zeno_time = zeno_jumps, zeno_time
        self.t, self.j, self.x = 0.0, 0, x0
        self.segments = [(np.array([0.0]), x0[None, :], None)]
        self.jump_times = []
        self.nfev = 0
        self.image = None  # (jump_map(x), flow_set, jump_set there) when end_of_flow computed them

    def run(self) -> _Stop:
        # HyEQ's order: reaching T or J ends the arc before any other cause is looked at.
        action = self.limit() or self.classify("initial state")
        while not isinstance(action, _Stop):
            action = self.limit() or (self.jump() if action is _Action.JUMP else self.flow())
        return action

    def limit(self) -> _Stop | None:
        if self.t >= self.T:
            return _Stop(TerminationCause.TIME_REACHED, f"The flow time reached T = {self.T:g} at j = {self.j}.")
        if self.j >= self.J:
            return _Stop(TerminationCause.JUMPS_REACHED, f"The jump count reached J = {self.J} at {self.where()}.")
        return None

    def where(self) -> str:
        return f"t = {self.t:.10g}, j = {self.j}"

    def values(self, x) -> tuple[float, float]:
        """``(flow_set(x), jump_set(x))``."""
        return (_guard_value(self.system.flow_set, x, "flow_set"),
                _guard_value(self.system.jump_set, x, "jump_set"))

    def classify(self, what: str, values=None) -> _Action | _Stop:
        """What to do from the current state: exact membership and the priority rule."""
        gc, gd = self.values(self.x) if values is None else values
        if self.system.priority is Priority.JUMP:
            options = ((gd >= 0.0, _Action.JUMP), (gc >= 0.0, _Action.FLOW))
        else:
            options = ((gc >= 0.0, _Action.FLOW), (gd >= 0.0, _Action.JUMP))
        for holds, action in options:
            if holds:
                return action
        return _Stop(
            TerminationCause.LEFT_FLOW_AND_JUMP_SETS,
            f"The {what} at {self.where()} is in neither C nor D: flow_set = {gc:.6g}, jump_set = {gd:.6g}.",
        )

    def jump_image(self, x) -> np.ndarray:
        x_new = np.asarray(self.system.jump_map(x), dtype=float)
        if x_new.shape != x.shape:
            raise ValueError(f"system.jump_map must return an array of shape {x.shape}, got {x_new.shape}.")
        return x_new

    def jump(self) -> _Action | _Stop:
        x_new, values = self.image if self.image is not None else (self.jump_image(self.x), None)
        self.image = None
        if values is None and not np.isfinite(x_new).all():  # (end_of_flow gives values of finite images only)
            return _Stop(
                TerminationCause.NON_FINITE_STATE,
                f"The jump map returned the non-finite state {x_new} at {self.where()} "
                "(the arc ends at the pre-jump state).",
            )
        self.jump_times.append(self.t)
        self.j += 1
        self.x = x_new
        self.segments.append((np.array([self.t]), x_new[None, :], None))
        stop = self.limit()  # reaching J ends the arc, even if this jump also completes a Zeno run
        if stop is not None:
            return stop
        if len(self.jump_times) >= self.zeno_jumps:
            span = self.jump_times[-1] - self.jump_times[-self.zeno_jumps]
            if span <= self.zeno_time:
                return _Stop(
                    TerminationCause.ZENO,
                    f"Zeno behaviour: the last {self.zeno_jumps} jumps took {span:.3g} flow time "
                    f"(zeno_time = {self.zeno_time:g}); stopped at {self.where()}.",
                )
        return self.classify(f"state after jump {self.j}", values)

    def guards(self) -> list[_Guard]:
        """The events of a flow: leaving C, and (jump priority, C not D's complement) entering D."""
        system = self.system
        if isinstance(system.flow_set, _Complement):  # C = {jump_set ≤ 0}: leaving C is entering D
            return [_Guard(system.jump_set, direction=1.0)]
        events = [_Guard(system.flow_set, direction=-1.0)]
        if system.priority is Priority.JUMP:
            events.append(_Guard(system.jump_set, direction=1.0))
        return events

    def integrate(self, field, events, t0, x0) -> _Flow:
        return _integrate(field, t0, self.T, x0, events, **self.solver_options)

    def non_finite_value(self, t0, x0):
        """The last non-finite value of flow_map in the flow from ``(t0, x0)`` that just ended, or
        None: the flow integrated again (the same evaluations) by a `_CheckedFlowField`."""
        field = _CheckedFlowField(self.system.flow_map, x0.shape)
        self.integrate(field, self.guards(), t0, x0)
        return field.non_finite

    def flow(self) -> _Action | _Stop:
        events = self.guards()
        field = _FlowField(self.system.flow_map, self.x.shape, self.max_nfev - self.nfev)
        t_start, x_start = self.t, self.x
        try:
            run = self.integrate(field, events, t_start, x_start)
        except _WorkLimit:
            self.nfev += field.calls - 1
            return _Stop(TerminationCause.WORK_LIMIT_REACHED,
                         f"{self.nfev} flow-map evaluations (the limit) were spent; this flow, "
                         f"from {self.where()}, is not kept (a stiff flow: try method='Radau').")
        self.nfev += run.nfev

        t, x = run.t, run.x
        finite = np.isfinite(x).all(axis=1)
        increasing = t[1:] > t[:-1]
        all_finite = bool(finite.all())
        if not (all_finite and increasing.all()):  # up to the first non-finite sample, without repeated times
            keep = np.logical_and.accumulate(finite)
            keep[1:] &= increasing
            t, x = t[keep], x[keep]
        self.segments[-1] = (t, x, run.sol if t.size > 1 else None)
        self.t, self.x = float(t[-1]), x[-1]

        non_finite = self.non_finite_value(t_start, x_start) if run.status == -1 or not all_finite else None
        if not all_finite or non_finite is not None:
            detail = "" if non_finite is None else f": flow_map(x) = {non_finite}"
            return _Stop(
                TerminationCause.NON_FINITE_STATE,
                f"The flow map returned a non-finite value after {self.where()}{detail}.",
            )
        if run.status == -1:
            return self.escape(x_start, run.message) or _Stop(
                TerminationCause.SOLVER_FAILED, f"the solver failed at {self.where()}: {run.message}"
            )
        if run.status == 0:  # t == T: run() reports TIME_REACHED
            return _Action.FLOW
        entered_d = run.event == 1 or isinstance(self.system.flow_set, _Complement)
        return self.end_of_flow(events[run.event], entered_d)

    def end_segment_at(self, t_end: float, x_end: np.ndarray) -> None:
        """Make ``(t_end, x_end)`` the last sample of the current flow segment."""
        t, x, interpolant = self.segments[-1]
        if t_end != t[-1]:  # else x_end is the located state x[-1], evaluated at the same time
            k = int(np.searchsorted(t, t_end, side="left"))
            t, x = np.append(t[:k], t_end), np.concatenate([x[:k], x_end[None, :]])
            self.segments[-1] = (t, x, interpolant if t.size > 1 else None)
        self.t, self.x = float(t_end), x_end

    def end_of_flow(self, guard: _Guard, entered_d: bool) -> _Action | _Stop:
        """Jump or stop where the flow reached the boundary of D (``entered_d``) or left C.

        The crossing lies between the two ends of the root finder's bracket, both within its
        resolution of the located time. The jump starts from an end that is exactly in D and whose
        image is in C ∪ D; failing that, from the other end if its image is (the crossing point
        is in D up to the location error: one end is in D, or the flow crossed into D); failing
        that, from the first end, and the post-jump state ends the solution. If neither end is in
        D where the flow left C, the solution ends at the last state in C.
        """
        ends = guard.bracket(self.t) or [(self.t, self.x)]
        if entered_d:  # the end after the crossing is in D, the one before it is not
            in_d = [end is guard.after for end in ends]
        else:
            in_d = [_guard_value(self.system.jump_set, x, "jump_set") >= 0.0 for _, x in ends]
            if not any(in_d):
                t_last, x_last = ends[-1]  # the end still in C when there are two
                self.end_segment_at(t_last, x_last)
                gd = _guard_value(self.system.jump_set, x_last, "jump_set")
                return _Stop(
                    TerminationCause.LEFT_FLOW_AND_JUMP_SETS,
                    f"The flow left C at {self.where()} at a state not in D: jump_set = {gd:.6g}.",
                )
        candidates = [end for end, d in zip(ends, in_d) if d] + [end for end, d in zip(ends, in_d) if not d]
        chosen = None
        for end in candidates:
            image = self.jump_image(end[1])
            values = self.values(image) if np.isfinite(image).all() else None
            if chosen is None or (values is not None and max(values) >= 0.0):
                chosen = (end, (image, values))
            if values is not None and max(values) >= 0.0:  # the image is in C or in D
                break
        end, self.image = chosen
        self.end_segment_at(*end)
        return _Action.JUMP

    def escape(self, x_start: np.ndarray, message: str) -> _Stop | None:
        """A finite escape, if the failed flow blew up (criterion in `solve_hybrid`), else None."""
        start, size = float(np.max(np.abs(x_start))), float(np.max(np.abs(self.x)))
        if size < _ESCAPE_GROWTH * max(1.0, start):
            return None
        with np.errstate(all="ignore"):
            speed = float(np.max(np.abs(np.asarray(self.system.flow_map(self.x), dtype=float))))
            self.nfev += 1
            time_scale = size / speed if np.isfinite(speed) else 0.0
        if not time_scale <= _ESCAPE_TIME * max(1.0, abs(self.t)):
            return None
        return _Stop(
            TerminationCause.FINITE_ESCAPE,
            f"The state blew up in finite time: max|x| grew from {start:.3g} to {size:.3g} during the "
            f"flow ending at {self.where()}, where |x| / |flow_map(x)| = {time_scale:.3g} "
            f"(the solver: {message}).",
        )

    def arc(self) -> HybridArc:
        ts, xs, interpolants = zip(*self.segments)
        js = [np.full(t.size, j) for j, t in enumerate(ts)]
        return HybridArc(np.concatenate(ts), np.concatenate(js), np.vstack(xs), interpolants)


def solve_hybrid(
    system: HybridSystem,
    x0,
    T: float,
    J: int,
    *,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    method="RK45",
    max_step: float = np.inf,
    zeno_jumps: int = 10,
    zeno_time: float = 1e-10,
    dense_output: bool = True,
    max_nfev: float = math.inf,
) -> HybridSolution:
    """Compute a solution of a hybrid system from ``x0`` at ``(t, j) = (0, 0)``.

    Semantics (HyEQ Toolbox): under `Priority.JUMP` the state jumps whenever it is in D,
    including at ``t = 0``; while flowing, a jump happens where ``jump_set`` crosses 0 upward. Under
    `Priority.FLOW` the state flows while in C and jumps only from D \\ C or where the flow leaves C
    (``flow_set`` crosses 0 downward) inside D. Where the flow leaves C outside D, or a state is in
    neither set, the solution ends with `TerminationCause.LEFT_FLOW_AND_JUMP_SETS`.

    Membership is exact, with no tolerance: the initial state and every state the jump map
    returns are in C when ``flow_set(x) >= 0`` and in D when ``jump_set(x) >= 0``; from such a
    state a jump happens only if it is in D and a flow only if it is in C. Where a flow ends at
    an event, the crossing is known to the root finder's resolution only (a few ulps of t): it
    lies between two located states, the last on the side the flow came from and the first on the
    other side. It counts as in D when the flow crossed into D or one of the two states is exactly
    in D. The jump then starts from the state that is exactly in D, unless that state's image is
    in neither C nor D and the other state's image is (e.g. C = {h >= 0}, D = {h <= 0} and a jump
    map that keeps h: the pre-jump state is then the last one in C, in D up to the root finder's
    resolution). No tolerance on the values of the set functions is involved, whatever their scale.

    Reaching T or J takes precedence over every other cause (the arc ends as soon as ``t >= T`` or
    ``j >= J``, HyEQ's rule): no jump happens at ``t = T``, ``T = 0`` or ``J = 0`` returns the
    initial state alone, and the jump that reaches J ends the arc even if it also completes a Zeno
    run or lands outside C ∪ D. `TerminationCause.FINITE_ESCAPE` is reported instead of
    `TerminationCause.SOLVER_FAILED` when the ODE solver gives up (its step size collapses) at a
    state whose largest component has grown at least ``1e6``-fold during the flow (from
    ``max(1, max|x|)`` at its start) and whose own time scale ``max|x| / max|f(x)|`` is at most
    ``1e-6 * max(1, |t|)``: the solution heads for infinity within a time the integrator cannot
    resolve, as ``x' = x**2`` does at ``t = 1 / x(0)``.

    Parameters
    ----------
    system : HybridSystem
        The data ``(f, C, g, D)`` and priority.
    x0 : array_like, shape (n,)
        Finite initial state.
    T : float
        Largest flow time, finite and >= 0.
    J : int or math.inf
        Largest jump count, >= 0.
    rtol, atol : float, optional
        Tolerances of the ODE solver, as in `solve_ivp`.
    method : str or OdeSolver, optional
        Integration method: a name of `solve_ivp`'s ("RK45", "DOP853", "LSODA", …) or an
        `OdeSolver` class; each flow takes the steps `solve_ivp` would take.
    max_step : float, optional
        Passed to the solver; not needed for locating jumps.
    zeno_jumps : int, optional
        Zeno rule: stop with `TerminationCause.ZENO` once the last ``zeno_jumps`` jumps (>= 2)
        occurred within a flow-time window of length ``zeno_time``; this also catches jumps that
        repeat without any flow.
    zeno_time : float, optional
        Window of the Zeno rule, in flow time.
    dense_output : bool, optional
        Keep the solver's interpolant of each flow for `HybridArc.at`.
    max_nfev : int or math.inf, optional
        Largest number of flow-map evaluations of the whole run; when it is spent the arc ends
        with `TerminationCause.WORK_LIMIT_REACHED` at the start of the flow under way (a stiff
        flow under an explicit method would otherwise run for hours).

    Returns
    -------
    HybridSolution
        The arc, the termination cause and message, and ``nfev``.

    Raises
    ------
    ValueError
        If an argument is out of range, or a map returns an array of the wrong shape.

    Examples
    --------
    A timer that resets at 1:

    >>> import numpy as np
    >>> timer = HybridSystem(flow_map=lambda x: np.ones(1), jump_map=lambda x: np.zeros(1),
    ...                      flow_set=lambda x: 1.0 - x[0], jump_set=lambda x: x[0] - 1.0)
    >>> sol = solve_hybrid(timer, [0.0], T=10.0, J=3)
    >>> sol.termination_cause.name, np.round(sol.arc.jump_times, 12).tolist()
    ('JUMPS_REACHED', [1.0, 2.0, 3.0])
    """
    if not isinstance(system, HybridSystem):
        raise TypeError(f"system must be a HybridSystem, got {type(system).__name__}.")
    run = _Run(
        system,
        _checked_state(x0),
        _checked_number(T, "T", minimum=0.0),
        _checked_count(J, "J", minimum=0, allow_inf=True),
        dict(method=_solver_class(method), rtol=rtol, atol=atol, max_step=max_step, dense_output=dense_output),
        zeno_jumps=_checked_count(zeno_jumps, "zeno_jumps", minimum=2),
        zeno_time=_checked_number(zeno_time, "zeno_time", minimum=0.0),
        max_nfev=_checked_count(max_nfev, "max_nfev", minimum=1, allow_inf=True),
    )
    stop = run.run()
    return HybridSolution(run.arc(), stop.cause, stop.message, run.nfev)
