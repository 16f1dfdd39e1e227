"""Work items of a tuning run: plain data in, plain data out, so they run in any worker process.

A task names its design by the design table and the parameter tables (``{"design": spec,
**parameters}``, what a design file holds) and rebuilds it there: no compiled object, no
sympy expression crosses a process boundary. Each task is deterministic, so a sweep gives the
same numbers whatever the number of workers.
"""

from __future__ import annotations

import numpy as np

__all__ = ["design_data", "model_from_data", "gap_task", "closed_loop_task", "settling"]


def design_data(design, parameters=None) -> dict:
    """The design file's content of ``design`` (with ``parameters`` instead of its own)."""
    return {"design": dict(design.spec), **(design.parameters if parameters is None else parameters)}


def _design(data):
    from ..registry import design_from_data

    return design_from_data(data)


def model_from_data(data, budget_name="quick", warm=None):
    """The gap model of a design given as plain data: a registered design's closed forms
    (:meth:`~synverify.design.Design.closed_form_gap`) need only the parameters (no sympy
    model is built); any other design is rebuilt and its critical points found from ``warm``
    (a neighbour's) or by the Ψ search."""
    from ..design import Design
    from ..registry import design_class
    from ..search.budget import budget
    from .models import CriticalPointGap

    name = data.get("design", {}).get("name")
    kind = None if name is None else design_class(name)
    if isinstance(kind, type) and issubclass(kind, Design):
        closed = kind.closed_form_gap({k: v for k, v in data.items() if k != "design"})
        if closed is not None:
            return closed
    return CriticalPointGap(_design(data), budget(budget_name), 0,
                            None if warm is None else np.asarray(warm, float))


def gap_task(task: dict) -> dict:
    """gap and c_κ of one design at many Θ: ``task`` has ``design`` (plain data), ``thetas``
    (N, L, r) as lists, ``gamma`` (N,) for the closed form's γ_θ, ``warm`` points, ``budget``."""
    model = model_from_data(task["design"], task.get("budget", "quick"), task.get("warm"))
    thetas = np.asarray(task["thetas"], float)
    gamma = np.asarray(task.get("gamma", np.zeros(len(thetas))), float)
    return {"gap": model.gap(thetas, gamma).tolist(), "c_kappa": model.c_kappa(thetas).tolist(),
            "points": np.asarray(getattr(model, "points", np.zeros((0, 0)))).tolist()}


def settling(q, solution, z0):
    """Settling time and path length of one arc: the first t after which the distance to 𝒜
    stays within 1 % of (1 + its initial value) — the tolerance the confirmations use to call
    an arc converged — and the length of the x-path (+∞ when the arc ends outside it)."""
    cq = q.compiled()
    arc = solution.arc
    distance = cq.distance_to_desired(arc.x)
    tolerance = 1e-2 * (1.0 + float(cq.distance_to_desired(np.asarray(z0)[None])[0]))
    outside = np.flatnonzero(distance > tolerance)
    if len(outside) and outside[-1] == len(distance) - 1:
        time = np.inf
    else:
        time = float(arc.t[outside[-1] + 1]) if len(outside) else float(arc.t[0])
    steps = np.linalg.norm(np.diff(arc.x[:, : q.n], axis=0), axis=1)
    same_j = arc.j[1:] == arc.j[:-1]
    return time, float(steps[same_j].sum())


def _worst(q, starts, horizon):
    """(settling time, path length, jumps), each the worst over the starts."""
    from ..simulation.closed_loop import simulate

    out = []
    for z0 in starts:
        solution = simulate(q, z0, horizon)
        out.append((*settling(q, solution, z0), int(solution.arc.jump_count)))
    return tuple(max(column) for column in zip(*out)) if out else (0.0, 0.0, 0)


def closed_loop_task(task: dict) -> dict:
    """The hybrid closed loop of ``task["design"]`` (plain data), simulated for
    ``task["horizon"]`` seconds: settling time, path length and jumps, the worst over the
    reference starts (:meth:`~synverify.design.Design.reference_starts`; navigation: the paper's
    (12, 0) and behind the obstacle; a design without them: its confirmation starts), and ``confirmation_settling``, the worst settling time over the
    ``task["arcs"]`` starts that ``synverify verify`` confirms with."""
    from ..simulation.closed_loop import initial_state

    design = _design(task["design"])
    q = design.hybrid
    warm = np.asarray(task.get("warm") or np.zeros((0, q.n + q.r)), float).reshape(-1, q.n + q.r)
    confirming = list(design.confirmation_starts(q, task.get("arcs", 3), warm, 0).values())
    confirmed = _worst(q, confirming, task["horizon"])
    references = design.reference_starts()
    if references:
        starts = [initial_state(q, np.asarray(p0, float)) for p0 in references.values()]
        reference = _worst(q, starts, task["horizon"])
    else:
        reference = confirmed
    return {"settling_time": reference[0], "path_length": reference[1], "jumps": reference[2],
            "confirmation_settling": confirmed[0]}
