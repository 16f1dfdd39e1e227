"""Simulate to confirm: along every hybrid arc, check what the certificate claims.

Per arc (`eqn:dot_V`, `eqn:V^+`, Theorem 1's proof): V does not increase during flows (within
a tolerance tied to the solver's), V drops by at least δ at every jump, μ ≤ δ right after each
jump, at most V(z₀)/δ jumps, the state stays in 𝒳 (minimum of the domain constraint on the
dense output), and the arc ends near 𝒜. A broken design shows up here too.

From `BATCH_FROM` starts on, the arcs are simulated together by `simulate_batch` and read over
all their samples at once; the same rules judge them (`_judge`), and the hybrid-arc rules of
`check_hybrid_time_domain` and `check_against_data` are re-evaluated from the samples and the
data of the quadruple, independently of the integrator.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..checks.result import Verdict, jsonable
from .batch import simulate_batch
from .closed_loop import simulate
from .arc_checks import ArcRule, check_against_data, check_hybrid_time_domain
from .pool import WorkPool

__all__ = ["ArcReport", "Confirmation", "confirm_arc", "confirm", "PendingConfirmation", "arc_report",
           "batch_reports"]

FLOW_TOLERANCE = 1e-6  # relative to max(1, V(z₀)); the solver runs at rtol 1e-8 (100× margin)
STALL_SPEED = 1e-6     # ‖F‖ ≤ this × (1 + ‖z‖) at the end of an arc that missed 𝒜: it stalled
BATCH_FROM = 32        # from this many starts on, all arcs are simulated at once (simulate_batch)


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


@dataclasses.dataclass(frozen=True)
class _Readings:
    """What one arc's samples show, before they are judged (fields as in `ArcReport`)."""

    V0: float
    V_finite: bool               # V is finite at every sample
    max_flow_increase: float
    min_jump_drop_margin: float
    max_mu_after_jump: float
    jumps: int
    min_constraint: float
    start_distance: float
    final_distance: float
    solver_trouble: str | None   # the solver's message when it ended neither at T nor at J
    arc_trouble: str | None      # what the hybrid-arc checks found, when they failed


def _judge(q, label, z0, cause, final_state, jump_times, r: _Readings) -> ArcReport:
    """The failures and the trouble of one arc (see the module docstring)."""
    failures, trouble = [], []
    if not r.V_finite:
        trouble.append("V is not finite along the arc")
    if r.max_flow_increase > FLOW_TOLERANCE * max(1.0, r.V0):
        failures.append(f"V rises by {r.max_flow_increase:.3g} during a flow (C3 contradicted)")
    if r.min_jump_drop_margin < -1e-9 * max(1.0, r.V0):
        failures.append(f"a jump lowers V by less than δ (margin {r.min_jump_drop_margin:.3g}, eqn:V^+)")
    if r.max_mu_after_jump > q.delta + 1e-9:
        failures.append(f"μ = {r.max_mu_after_jump:.3g} > δ right after a jump")
    if r.jumps > r.V0 / q.delta + 1e-9:
        failures.append(f"{r.jumps} jumps > V(z₀)/δ = {r.V0 / q.delta:.3g}")
    if r.min_constraint < -1e-9:
        failures.append(f"the arc leaves 𝒳 (min constraint {r.min_constraint:.3g})")
    converged = r.final_distance <= 1e-2 * (1.0 + r.start_distance)
    if r.solver_trouble is not None:
        trouble.append(f"the solver stopped: {r.solver_trouble}")
    if r.arc_trouble is not None:
        trouble.append(f"hybrid-arc check failed: {r.arc_trouble}")
    if not converged and not trouble:  # a run cut short proves nothing about convergence
        speed = float(np.linalg.norm(q.compiled().F(final_state[None])[0]))
        if speed <= STALL_SPEED * (1.0 + float(np.linalg.norm(final_state))):
            failures.append(f"did not converge: stalls at distance {r.final_distance:.3g} from 𝒜 "
                            f"(‖F‖ = {speed:.2g}: an equilibrium outside 𝒜 that no jump leaves)")
        else:
            trouble.append(f"did not converge within the horizon: ends at distance {r.final_distance:.3g} "
                           f"from 𝒜, still moving (‖F‖ = {speed:.3g}); a longer horizon would tell")
    return ArcReport(label, np.asarray(z0), cause.name, final_state, r.jumps, jump_times, r.V0,
                     r.max_flow_increase, r.min_jump_drop_margin, r.max_mu_after_jump, r.V0 / q.delta,
                     r.min_constraint, r.final_distance, converged, r.arc_trouble is None,
                     tuple(failures), tuple(trouble))


def confirm_arc(q, solution, label, z0) -> ArcReport:
    """Check one arc of `solve_hybrid` against the data of ``q`` (see the module docstring)."""
    cq = q.compiled()
    arc = solution.arc
    V = cq.V(arc.x)
    same_j = arc.j[1:] == arc.j[:-1]
    rises = np.diff(V)[same_j]
    pre = arc.jumps
    drops = V[pre] - V[pre + 1] - q.delta if len(pre) else np.array([np.inf])
    mu_after = cq.mu(arc.x[pre + 1]) if len(pre) else np.array([-np.inf])
    domain = check_hybrid_time_domain(arc)
    data = check_against_data(_system_for(q), arc, tol=1e-8)
    readings = _Readings(
        V0=float(cq.V(np.asarray(z0)[None])[0]), V_finite=bool(np.all(np.isfinite(V))),
        max_flow_increase=float(rises.max()) if rises.size else 0.0,
        min_jump_drop_margin=float(drops.min()), max_mu_after_jump=float(mu_after.max()),
        jumps=arc.jump_count, min_constraint=_dense_constraint_min(cq, solution) if q.domain else np.inf,
        start_distance=float(cq.distance_to_desired(np.asarray(z0)[None])[0]),
        final_distance=float(cq.distance_to_desired(solution.final_state[None])[0]),
        solver_trouble=None if solution.success else solution.message,
        arc_trouble=None if domain.ok and data.ok else (domain.message if not domain.ok else data.message))
    return _judge(q, label, z0, solution.termination_cause, solution.final_state, arc.jump_times, readings)


def _system_for(q):
    from .closed_loop import hybrid_closed_loop

    return hybrid_closed_loop(q)


def _per_arc(ufunc, values, arcs, count, empty):
    """``ufunc``-reduction of ``values`` grouped by arc, ``empty`` for an arc without any."""
    out = np.full(count, empty, dtype=float)
    ufunc.at(out, arcs, values)
    return out


def _batch_arc_checks(q, batch, tol=1e-8):
    """The rules of `check_hybrid_time_domain` and `check_against_data` (tolerance ``tol``) over
    every arc of a `BatchResult` at once, re-evaluated from the samples and the data of ``q``:
    {arc: names of the failed rules}."""
    cq = q.compiled()
    arcs, t, j, x = batch.arc_index, batch.t, batch.j, batch.x
    pair = np.flatnonzero(arcs[1:] == arcs[:-1])
    dt, dj = t[pair + 1] - t[pair], j[pair + 1] - j[pair]
    pre = batch.pre_jump
    image = x[pre].copy()
    image[:, q.n:] = cq.theta_values[np.argmin(cq.V_over_Theta(x[pre]), axis=1)]
    first = np.r_[True, (arcs[1:] != arcs[:-1]) | (j[1:] != j[:-1])]
    segment = np.cumsum(first) - 1
    flowed = np.bincount(segment)[segment] > 1
    bad = {
        ArcRule.JUMP_STEP: pair[(dj != 0) & (dj != 1)],
        ArcRule.FLOW_TIME: pair[(dj == 0) & ~(dt > 0)],
        ArcRule.JUMP_TIME: pair[(dj != 0) & (dt != 0)],
        ArcRule.FINITE: np.flatnonzero(~np.isfinite(x).all(axis=1)),
        ArcRule.JUMP_MAP: pre[~(np.abs(x[pre + 1] - image).max(axis=1, initial=0.0) <= tol)],
        ArcRule.JUMP_SET: pre[~(cq.mu(x[pre]) - q.delta >= -tol)],
        ArcRule.FLOW_SET: np.flatnonzero(flowed)[~(q.delta - cq.mu(x[flowed]) >= -tol)],
    }
    failed = {}
    for rule, samples in bad.items():
        for k in np.unique(arcs[samples]):
            failed.setdefault(int(k), []).append(rule.name)
    return failed


def _batch_readings(q, Z0, batch) -> list:
    """The `_Readings` of every arc of a `BatchResult`, computed over all samples at once."""
    cq = q.compiled()
    N, arcs = len(batch), batch.arc_index
    V = cq.V(batch.x)
    pair = np.flatnonzero((arcs[1:] == arcs[:-1]) & (batch.j[1:] == batch.j[:-1]))
    pre = batch.pre_jump
    rises = _per_arc(np.maximum, V[pair + 1] - V[pair], arcs[pair], N, -np.inf)
    rises[np.bincount(arcs[pair], minlength=N) == 0] = 0.0  # no flow: as confirm_arc
    drops = _per_arc(np.minimum, V[pre] - V[pre + 1] - q.delta, arcs[pre], N, np.inf)
    mu_after = _per_arc(np.maximum, cq.mu(batch.x[pre + 1]), arcs[pre], N, -np.inf)
    low = np.inf * np.ones(N)
    if q.domain:
        low = np.fmin(_per_arc(np.fmin, cq.h(batch.x).min(axis=1), arcs, N, np.inf), batch.min_dense_constraint)
    V_finite = _per_arc(np.minimum, np.isfinite(V), arcs, N, 1.0) > 0
    V0, d0 = cq.V(Z0), cq.distance_to_desired(Z0)
    final = cq.distance_to_desired(batch.final_states)
    failed = _batch_arc_checks(q, batch)
    return [_Readings(float(V0[k]), bool(V_finite[k]), float(rises[k]), float(drops[k]), float(mu_after[k]),
                      int(batch.jump_counts[k]), float(low[k]), float(d0[k]), float(final[k]),
                      None if batch.causes[k].success else batch.messages[k],
                      f"fails {', '.join(failed[k])}" if k in failed else None)
            for k in range(N)]


def arc_report(q, label, z0, T, J) -> list:
    """[the `ArcReport`] of one start's arc by `solve_hybrid` (a `WorkPool` task)."""
    return [confirm_arc(q, simulate(q, z0, T, J), label, z0)]


def batch_reports(q, labels, Z0, T, J) -> list:
    """The `ArcReport` of every start, by one `simulate_batch` checked over all samples at once
    (a `WorkPool` task)."""
    batch = simulate_batch(q, Z0, T, J)
    return [_judge(q, label, Z0[k], batch.causes[k], batch.final_states[k], batch.jump_times(k), r)
            for k, (label, r) in enumerate(zip(labels, _batch_readings(q, Z0, batch)))]


class PendingConfirmation:
    """`confirm` under way in a `WorkPool` (``pool.shared[key]`` is ``q``): `add` submits arcs,
    `result` waits for them and judges them."""

    def __init__(self, q, pool, key, T: float, J: int = 10_000):
        self.q, self.pool, self.key, self.T, self.J = q, pool, key, T, J
        self.tasks, self.arcs = [], 0  # tasks: (after, task), in submission order

    def add(self, starts: dict, after: bool = False):
        """Submit the arcs from ``starts`` ({label: full state}): one `solve_hybrid` arc per
        task, or one `simulate_batch` of them all from `BATCH_FROM` starts on. ``after``: they
        come after the others in the confirmation, whenever they were submitted."""
        q, labels = self.q, list(starts)
        Z0 = np.array([np.asarray(starts[label], dtype=float) for label in labels]).reshape(len(labels), q.n + q.r)
        if len(labels) >= BATCH_FROM:
            tasks = [self.pool.submit(batch_reports, self.key, labels, Z0, self.T, self.J)]
        else:
            tasks = [self.pool.submit(arc_report, self.key, label, z0, self.T, self.J)
                     for label, z0 in zip(labels, Z0)]
        self.tasks += [(after, task) for task in tasks]
        self.arcs += len(labels)
        return self

    def result(self, progress=None) -> Confirmation:
        if progress is not None:
            progress(f"{self.q.name}: {self.arcs} simulations")
        done = zip((after for after, _ in self.tasks), WorkPool.results([task for _, task in self.tasks]))
        ordered = sorted(done, key=lambda pair: pair[0])  # stable: in submission order otherwise
        return _verdict(self.q, [report for _, reports in ordered for report in reports])


def confirm(q, starts: dict, T: float, J: int = 10_000, progress=None) -> Confirmation:
    """Simulate ``q``'s hybrid closed loop from every start ({label: full state}) and check each
    arc, in this process."""
    with WorkPool({q.name: q}, workers=0) as pool:
        return PendingConfirmation(q, pool, q.name, T, J).add(starts).result(progress)


def _verdict(q, reports) -> Confirmation:
    """The confirmation of ``q`` by its checked arcs: falsified if one contradicts, inconclusive
    if one could not be checked to the end."""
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
