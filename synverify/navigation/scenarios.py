"""Initial states for the navigation instance: confirmation starts and the paper's §IV-C runs."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["reference_starts", "confirmation_starts"]


def reference_starts(params):
    """The paper's stated §IV-C start (12, 0), and the start its Fig. 4a evidently shows: behind
    the obstacle on the ray from p_d through p_o, at ‖p_o − p_d‖ + 7 from p_d ((0, 12) here)."""
    po, pd = np.asarray(params.obstacle_center), np.asarray(params.destination)
    u = (po - pd) / np.linalg.norm(po - pd)
    return {"paper_stated_start": (12.0, 0.0), "behind_obstacle_on_ray": tuple(po + 7.0 * u)}


def confirmation_starts(q, params, count, critical_points=None, seed=0):
    """Up to ``count`` full initial states of ``q``, interleaving the kinds docs/checks.md names:
    ordinary starts, next to the undesired critical point, on ∂𝒳, and in the jump set D; for a
    count beyond the hand-picked ones, `sampled_starts` of the same kinds, next to ``critical_points`` (full
    states; default: p* of the critical-point ray, lifted)."""
    from ..simulation.closed_loop import initial_state
    from ..simulation.starts import sampled_starts
    from .analysis import critical_point_on_ray

    po, pd = np.asarray(params.obstacle_center), np.asarray(params.destination)
    u = (po - pd) / np.linalg.norm(po - pd)
    normal = np.array([-u[1], u[0]])
    r_bar = params.obstacle_radius + params.epsilon
    _, p_star, inside = critical_point_on_ray(params)
    refs = reference_starts(params)
    candidates = [("behind_obstacle_on_ray", refs["behind_obstacle_on_ray"], 0.0)]
    if inside:  # μ = gap there, so the state is in D when the gap exceeds δ
        candidates.append(("in_jump_set_at_critical_point", tuple(p_star), 0.0))
    candidates += [
        ("paper_stated_start", refs["paper_stated_start"], 0.0),
        ("boundary_far_side", tuple(po + r_bar * u), 0.0),
    ]
    if inside:
        candidates.append(("next_to_critical_point", tuple(p_star + 1e-3 * normal), 0.0))
    candidates += [
        ("boundary_side", tuple(po + r_bar * normal), 0.0),
        ("in_jump_set_theta_3", tuple(po + 5.0 * normal), 3.0),
        ("far_away", tuple(pd + 40.0 * np.array([math.cos(2.0), math.sin(2.0)])), 0.0),
        ("boundary_near_side", tuple(po - r_bar * u), 0.0),
        ("next_to_critical_point_other_side", tuple(p_star - 1e-3 * normal), 0.0),
        ("ordinary_1", tuple(pd + np.array([6.0, 8.0])), 0.0),
        ("ordinary_2", tuple(pd + np.array([-9.0, 3.0])), 0.0),
        ("in_jump_set_theta_minus_3", tuple(po + 6.0 * u), -3.0),
        ("ordinary_3", tuple(pd + np.array([2.0, -7.0])), 0.0),
    ]
    starts = {}
    cq = q.compiled()
    for label, p0, theta0 in candidates:
        z0 = initial_state(q, np.asarray(p0), theta0)
        in_jump_set = cq.mu(z0[None])[0] >= q.delta
        if cq.in_domain(z0[None])[0] and (in_jump_set or not label.startswith("in_jump_set")):
            starts[label] = z0
        if len(starts) == count:
            break
    if count > len(candidates) and len(starts) < count:
        if critical_points is None:
            critical_points = [initial_state(q, p_star)] if inside else np.zeros((0, q.n + q.r))
        starts.update(sampled_starts(q, count - len(starts), critical_points, seed))
    return starts
