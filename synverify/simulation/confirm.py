"""Simulate to confirm: along every hybrid arc, check what the certificate claims.

Per arc (`eqn:dot_V`, `eqn:V^+`, Theorem 1's proof): V does not increase during flows (within
a tolerance tied to the solver's), V drops by at least δ at every jump, μ ≤ δ right after each
jump, at most V(z₀)/δ jumps, the state stays in 𝒳 (minimum of the domain constraint on the
dense output), and the arc ends near 𝒜. A broken design shows up here too.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..checks.result import Verdict, jsonable
from .closed_loop import simulate
from .hybrid import check_against_data, check_hybrid_time_domain

__all__ = ["ArcReport", "Confirmation", "confirm_arc", "confirm"]

FLOW_TOLERANCE = 1e-6  # relative to max(1, V(z₀)); the solver runs at rtol 1e-8 (100× margin)
STALL_SPEED = 1e-6     # ‖F‖ ≤ this × (1 + ‖z‖) at the end of an arc that missed 𝒜: it stalled


@dataclasses.dataclass(frozen=True)
class ArcReport:
    """What one simulated arc shows."""

    label: str
    z0: np.ndarray
    cause: str
    final_state: np.ndarray
    jumps: int
    jump_times: np.ndarray
    V0: float
    max_flow_increase: float       # largest rise of V between consecutive flow samples
    min_jump_drop_margin: float    # min over jumps of (V⁻ − V⁺) − δ (inf without jumps)
    max_mu_after_jump: float
    jump_bound: float              # V(z₀)/δ
    min_constraint: float          # min of h over the dense arc (≥ 0: stayed in 𝒳)
    final_distance: float          # to 𝒜
    converged: bool                # final_distance ≤ 10⁻²(1 + distance at the start)
    domain_ok: bool                # hybrid time domain and jump data checks
    failures: tuple                # what the arc contradicts
    trouble: tuple = ()            # numerical trouble: the arc can neither confirm nor contradict

    @property
    def ok(self) -> bool:
        return not self.failures and not self.trouble

    def to_json(self):
        return jsonable(dataclasses.asdict(self) | {"ok": self.ok})


@dataclasses.dataclass(frozen=True)
class Confirmation:
    """Every arc of one quadruple's closed loop, with the verdict of the simulations."""

    quadruple: str
    status: Verdict
    message: str
    arcs: tuple
    notes: dict = dataclasses.field(default_factory=dict)  # instance-specific readings per arc label

    def to_json(self):
        arcs = [a.to_json() | ({"notes": self.notes[a.label]} if a.label in self.notes else {})
                for a in self.arcs]
        return jsonable({
            "status": self.status, "message": self.message, "arcs_run": len(arcs),
            "arcs_converged": sum(a.converged for a in self.arcs),
            "jumps": sum(a["jumps"] for a in arcs),
            "worst_flow_increase": max(a.max_flow_increase for a in self.arcs),
            "worst_jump_drop_margin": min(a.min_jump_drop_margin for a in self.arcs),
            "worst_mu_after_jump": max(a.max_mu_after_jump for a in self.arcs),
            "min_constraint": min(a.min_constraint for a in self.arcs),
            "arcs": arcs})


def _dense_constraint_min(cq, solution, per_step=8):
    """min h over the dense output (between the solver's samples too)."""
    lows = [np.min(cq.h(solution.arc.x))]
    for segment in solution.arc.segments:
        if segment.interpolant is not None and len(segment.t) > 1:
            t = np.linspace(segment.t[0], segment.t[-1], per_step * len(segment.t))
            lows.append(np.min(cq.h(segment.state_at(t).reshape(len(t), -1))))
    return float(np.nanmin(lows))


def confirm_arc(q, solution, label, z0) -> ArcReport:
    """Check one arc against the data of ``q`` (see the module docstring)."""
    cq = q.compiled()
    arc = solution.arc
    V = cq.V(arc.x)
    V0 = float(cq.V(np.asarray(z0)[None])[0])
    same_j = arc.j[1:] == arc.j[:-1]
    rises = np.diff(V)[same_j]
    max_rise = float(rises.max()) if rises.size else 0.0
    pre = arc.jumps
    drops = V[pre] - V[pre + 1] - q.delta if len(pre) else np.array([np.inf])
    mu_after = cq.mu(arc.x[pre + 1]) if len(pre) else np.array([-np.inf])
    min_h = _dense_constraint_min(cq, solution) if q.domain else np.inf
    d0 = float(cq.distance_to_desired(np.asarray(z0)[None])[0])
    final = float(cq.distance_to_desired(solution.final_state[None])[0])
    domain = check_hybrid_time_domain(arc)
    data = check_against_data(_system_for(q), arc, tol=1e-8)
    failures, trouble = [], []
    if not np.all(np.isfinite(V)):
        trouble.append("V is not finite along the arc")
    if max_rise > FLOW_TOLERANCE * max(1.0, V0):
        failures.append(f"V rises by {max_rise:.3g} during a flow (C3 contradicted)")
    if drops.min() < -1e-9 * max(1.0, V0):
        failures.append(f"a jump lowers V by less than δ (margin {drops.min():.3g}, eqn:V^+)")
    if mu_after.max() > q.delta + 1e-9:
        failures.append(f"μ = {mu_after.max():.3g} > δ right after a jump")
    if arc.jump_count > V0 / q.delta + 1e-9:
        failures.append(f"{arc.jump_count} jumps > V(z₀)/δ = {V0 / q.delta:.3g}")
    if min_h < -1e-9:
        failures.append(f"the arc leaves 𝒳 (min constraint {min_h:.3g})")
    converged = final <= 1e-2 * (1.0 + d0)
    if not solution.success:
        trouble.append(f"the solver stopped: {solution.message}")
    if not (domain.ok and data.ok):
        trouble.append(f"hybrid-arc check failed: {domain.message if not domain.ok else data.message}")
    if not converged and not trouble:  # a run cut short proves nothing about convergence
        end = solution.final_state
        speed = float(np.linalg.norm(cq.F(end[None])[0]))
        if speed <= STALL_SPEED * (1.0 + float(np.linalg.norm(end))):
            failures.append(f"did not converge: stalls at distance {final:.3g} from 𝒜 (‖F‖ = {speed:.2g}: "
                            "an equilibrium outside 𝒜 that no jump leaves)")
        else:
            trouble.append(f"did not converge within the horizon: ends at distance {final:.3g} from 𝒜, "
                           f"still moving (‖F‖ = {speed:.3g}); a longer horizon would tell")
    return ArcReport(label, np.asarray(z0), solution.termination_cause.name, solution.final_state,
                     arc.jump_count, arc.jump_times, V0, max_rise, float(drops.min()),
                     float(mu_after.max()), V0 / q.delta, min_h, final, converged, domain.ok and data.ok,
                     tuple(failures), tuple(trouble))


def _system_for(q):
    from .closed_loop import hybrid_closed_loop

    return hybrid_closed_loop(q)


def confirm(q, starts: dict, T: float, J: int = 10_000, progress=None) -> Confirmation:
    """Simulate ``q``'s hybrid closed loop from every start ({label: full state}) and check each arc."""
    reports = []
    for label, z0 in starts.items():
        if progress is not None:
            progress(f"{q.name} simulation from {label}")
        reports.append(confirm_arc(q, simulate(q, z0, T, J), label, z0))
    bad = [r for r in reports if r.failures]
    stuck = [r for r in reports if r.trouble and not r.failures]
    if bad:
        status = Verdict.FALSIFIED
        message = f"{len(bad)} of {len(reports)} arcs contradict the certificate: {bad[0].label}: {bad[0].failures[0]}"
    elif stuck:
        status = Verdict.INCONCLUSIVE
        message = (f"{len(stuck)} of {len(reports)} arcs could not be checked to the end: "
                   f"{stuck[0].label}: {stuck[0].trouble[0]}")
    else:
        status = Verdict.PASSED
        message = (f"{len(reports)} arcs: V non-increasing in flows, drops ≥ δ at jumps, stay in 𝒳, "
                   "converge to 𝒜")
    return Confirmation(q.name, status, message, tuple(reports))
