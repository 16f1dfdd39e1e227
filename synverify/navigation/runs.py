"""Closed-loop runs of the navigation instance: the four controllers of §IV-C and beyond.

``Hybrid`` (`eqn:second_order_hybrid_feedback`), ``Smooth-Hybrid`` (`eqn:hybrid_feedback_2`),
``Non-Hybrid`` (u = κ_o(x)) and ``Backstepping`` (Prop. 2 on the navigation quadruple, the robot
a double integrator). θ(0) = 0 and η(0) = 0 as in the paper; u(0) = κ̄(p(0), η(0)).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..simulation.closed_loop import initial_state, simulate

__all__ = ["CONTROLLERS", "Run", "run_controller", "outcome", "ray_critical_point", "frozen_parts"]

CONTROLLERS = ("hybrid", "smooth", "nonhybrid", "backstepping")
LABELS = {"hybrid": "Hybrid", "smooth": "Smooth-Hybrid", "nonhybrid": "Non-Hybrid",
          "backstepping": "Backstepping"}


@dataclasses.dataclass(frozen=True)
class Run:
    """One controller from one start: the solution and what it shows."""

    controller: str
    p0: tuple
    solution: object
    coordinates: tuple
    final_distance: float      # ‖p − p_d‖ at the end
    final_theta: float
    min_clearance: float       # min d_o(p) = ‖p − p_o‖ − r_o over the samples
    outcome: str

    def summary(self) -> dict:
        arc = self.solution.arc
        return {"controller": self.controller, "p0": list(self.p0),
                "final_state": dict(zip(self.coordinates, map(float, self.solution.final_state))),
                "jumps": int(arc.jump_count), "jump_times": [float(t) for t in arc.jump_times],
                "min_clearance": self.min_clearance, "final_distance_to_destination": self.final_distance,
                "final_theta": self.final_theta, "termination_cause": self.solution.termination_cause.name,
                "message": self.solution.message, "outcome": self.outcome}


RUN_FUNCTIONS = {"hybrid": ("V", "V_point", "F_point", "h", "e", "grad_e", "lift"),
                 "nonhybrid": ("V", "h", "e", "grad_e", "lift", "nonhybrid_point")}
"""The generated functions (synverify.model.generated) a run of each closed loop evaluates: its
start's lift and domain test, the flow, μ and the jump map, V for the figures and certificates."""


def ray_critical_point(design):
    """critical_point_on_ray(design.params), (z*, p*, in 𝒳?): as a frozen design recorded it
    (:func:`frozen_parts`; computing it imports navigation.analysis, and with it sympy), else computed."""
    recorded = getattr(design, "facts", {}).get("critical_point_on_ray")
    if recorded is not None:
        z, p, inside = recorded
        return z, np.array(p), inside
    from .analysis import critical_point_on_ray

    return critical_point_on_ray(design.params)


def frozen_parts(design, controller):
    """What a frozen copy of ``design`` needs for ``synverify simulate --controller controller``
    (:func:`synverify.registry.simulation_design`): {quadruple: the functions of
    :data:`RUN_FUNCTIONS` its runs evaluate} for the quadruples the design has, and the facts
    :func:`run_controller` reads."""
    chosen = CONTROLLERS if controller == "all" else (controller,)
    functions = {}
    for name in chosen:
        loop, quadruple = ("nonhybrid", "hybrid") if name == "nonhybrid" else ("hybrid", name)
        if quadruple in design.controllers:
            functions.setdefault(quadruple, set()).update(RUN_FUNCTIONS[loop])
    z, p, inside = ray_critical_point(design)
    return ({name: sorted(names) for name, names in functions.items()},
            {"critical_point_on_ray": [z, p.tolist(), inside]})


def outcome(critical, p_final, final_distance, tol=1e-2):
    """"converged to p_d", "stalled at p*" or "did not converge" (tolerance in metres);
    ``critical`` is :func:`ray_critical_point`'s (z*, p*, in 𝒳?)."""
    _, p_star, inside = critical
    if final_distance <= tol:
        return "converged to p_d"
    if inside and np.linalg.norm(np.asarray(p_final) - p_star) <= tol:
        return "stalled at the undesired critical point p*"
    return "did not converge"


def run_controller(design, controller, p0, T, J=10_000) -> Run:
    """Simulate ``controller`` (one of :data:`CONTROLLERS`) from position ``p0``."""
    if controller not in CONTROLLERS:
        raise ValueError(f"controller: unknown {controller!r}; choose one of {', '.join(CONTROLLERS)}")
    q = design.hybrid if controller == "nonhybrid" else design.quadruple(controller)
    z0 = initial_state(q, np.asarray(p0, dtype=float))
    if not q.compiled().in_domain(z0[None])[0]:
        raise ValueError(f"x0: {tuple(p0)} is not in the free space 𝒳 (closer than r_o + ε to the obstacle)")
    solution = simulate(q, z0, T, J, controller="nonhybrid" if controller == "nonhybrid" else "hybrid")
    params = design.params
    p = solution.arc.x[:, :2]
    final_distance = float(np.linalg.norm(p[-1] - np.asarray(params.destination)))
    clearance = float(np.min(np.linalg.norm(p - np.asarray(params.obstacle_center), axis=1))
                      - params.obstacle_radius)
    return Run(controller, tuple(map(float, p0)), solution, tuple(map(str, q.coordinates)),
               final_distance, float(solution.final_state[-1]), clearance,
               outcome(ray_critical_point(design), p[-1], final_distance))
