"""The tuning run: search, trade-offs, recommendation, then verification of what is recommended.

1. the gap model (closed forms or the Ψ machinery, :mod:`synverify.tune.models`);
2. for each size |Θ|, the outer search over Θ with the inner LP (:mod:`synverify.tune.search`,
   :mod:`synverify.tune.lp`); for a design without closed forms, numbers the gap is not affine
   in (``rebuilt`` knobs) take a grid, each point rebuilt from plain data and its critical
   points warm-started from the previous point's;
3. the trade-off family — the optimum for each γ_θ on a grid (or each grid point of the
   rebuilt knobs), and Θ shrunk towards 0 — simulated on Dask for settling time and path
   length; the Pareto fronts gap vs settling time and gap vs c_κ;
4. the recommended design: the family's best objective that meets every constraint (refined
   by bisection along γ_θ, or along Θ's shrink factor at a fixed γ_θ), its sensitivities, a
   heat map of the gap over Θ = {θ₁, θ₂};
5. the recommended parameter file, verified by the same code as ``synverify verify`` with
   confirming arcs that fit its predicted settling time; the headline's words follow the
   verdicts.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from ..errors import OptionError
from .lp import VARIABLES, InnerLP
from .search import Scorer, measures, optimize_theta
from .tasks import closed_loop_task, design_data, gap_task, model_from_data

__all__ = ["TuneResult", "tune", "verification_horizon"]

CONFIRMATION_SHARE = 0.9
"""The confirming arcs must settle within this share of the span the tuner simulates, and are
verified with a horizon they settle within this share of (the verification's arcs end earlier
than the tuner's, so their step sequence near the end differs)."""

SIMULATED_SPAN = 1.5
"""The tuner's arcs run this many verification horizons: settling times a little beyond the
horizon are measured, not only "did not settle" (+∞)."""

SIMULATION_ONLY = ("k_theta",)
"""Knobs that change neither Ψ_V nor μ there (ϖ's gain scales F's θ-part, not its zeros)."""


@dataclasses.dataclass
class TuneResult:
    """What a tuning run found. ``status``: "optimal" or "infeasible" (then ``culprit`` names
    the constraint that makes it so); ``recommended``: the row of the chosen design."""

    status: str
    message: str
    objective: str
    path: str
    initial: dict
    recommended: dict | None
    family: list
    sizes: dict
    sensitivity: list
    heatmap: dict | None
    culprit: str | None = None
    parameters: dict | None = None
    notes: list = dataclasses.field(default_factory=list)
    timings: dict = dataclasses.field(default_factory=dict)
    verification: object = None
    horizon: float | None = None
    """The confirming arcs' horizon the recommended file is verified with (:func:`verification_horizon`)."""

    def __repr__(self):
        best = "" if self.recommended is None else f", recommended={self.recommended['values']!r}"
        return f"TuneResult(status={self.status!r}, message={self.message!r}{best})"

    @property
    def exit_code(self) -> int:
        """2 when no design meets the constraints; else the verification's exit code."""
        if self.status != "optimal":
            return 2
        return self.verification.exit_code if self.verification is not None else 0

    def record(self, certificate):
        """Keep the recommended file's verification; the headline's wording follows its verdicts."""
        self.verification = certificate
        self.message = _message(self.recommended, self.initial, certificate)

    def front(self, measure):
        """Indices of the family rows on the Pareto front of max gap vs min ``measure``."""
        rows = [(i, r["gap"], r.get(measure, math.nan)) for i, r in enumerate(self.family)]
        rows = [(i, g, m) for i, g, m in rows if math.isfinite(g) and math.isfinite(m)]
        return [i for i, g, m in rows
                if not any((g2 >= g and m2 <= m) and (g2 > g or m2 < m) for _, g2, m2 in rows)]


def _row(label, candidate, space, scalars, path=None):
    """One design as a table row: its varied values and its measures; ``path`` names the
    family it belongs to (gamma, grid, shrink)."""
    values = {**candidate.lp.values, **scalars, "theta_set": candidate.theta_set}
    row = {"label": label, "path": path, "feasible": candidate.feasible, "binding": list(candidate.lp.binding),
           "values": {k.key: values.get(k.key, space.value({}, k.key)) for k in space.knobs}}
    for key in ("gamma_theta", "delta"):
        if (value := values.get(key, space.value({}, key))) is not None:
            row["values"].setdefault(key, value)
    row.update(candidate.measures)
    return row


class _Problem:
    """The pieces of one run that depend only on the design and the options."""

    def __init__(self, design, space, objective, constraints, controllers, paper_bounds, budget):
        self.design, self.space, self.budget = design, space, budget
        self.objective, self.constraints = objective, tuple(constraints)
        keys = [k.key for k in space.knobs]
        covered = design.closed_form_keys()  # the closed forms' knobs; varying another: generic path
        self.closed = bool(covered) and all(k in covered for k in keys)
        linear = VARIABLES if self.closed else VARIABLES[1:]
        self.lp_bounds = {k.key: (k.lo, k.hi) for k in space.knobs if k.key in linear}
        self.rebuilt = [k for k in space.knobs if k.key not in linear and not k.is_set
                        and k.key not in SIMULATION_ONLY]
        self.simulated = [k for k in space.knobs if k.key in SIMULATION_ONLY]
        fixed = {k: space.value({}, k) for k in linear if space.value({}, k) is not None}
        self.smooth = "smooth" in controllers
        if self.smooth and not {"gamma_s", "delta_s"} <= set(fixed) | set(self.lp_bounds):
            raise OptionError("--controller", "tuning the smooth controller needs a [smooth] table "
                              "(gamma_s, delta_s) in the design", "smooth")
        paper = None
        if paper_bounds:
            paper = design.paper_gamma_bound()
            if paper is None:
                raise OptionError("--paper-bounds", "the paper's sufficient conditions (Lemma 3, "
                                  "Prop. 3/4) are the navigation instance's", design.name)
        self.lp = InnerLP(objective, self.lp_bounds, fixed, self.smooth, paper, constraints)
        self.theta = space.knob("theta_set")
        self.r = design.hybrid.r
        self.path = "closed form" if self.closed else "Ψ machinery"

    def data(self, values):
        """Plain design data with ``values`` ({key: value}) written in."""
        named = {k.name: values[k.key] for k in self.space.knobs if k.key in values}
        return design_data(self.design, self.space.apply(named))


def _grid(knob, count):
    if knob.lo > 0:
        return list(np.geomspace(knob.lo, knob.hi, count))
    return list(np.linspace(knob.lo, knob.hi, count))


def _initial_theta(design):
    return np.asarray(design.hybrid.Theta, float)


def _initial(problem, model):
    """The design's own values as a Candidate (its measures whether or not it meets the LP's
    conditions)."""
    from .lp import LPResult
    from .search import Candidate, _as_set

    T = _initial_theta(problem.design)
    values = {k: v for k in VARIABLES if (v := problem.space.value({}, k)) is not None}
    fixed = {k: (v, v) for k, v in values.items() if k in problem.lp_bounds}
    checked = Scorer(model, problem.lp, problem.constraints)(T, fixed)
    lp = checked.lp if checked.feasible else LPResult("infeasible", -math.inf, values, -1, (),
                                                       checked.lp.message)
    return Candidate(_as_set(T), lp, measures(model, T, values))


def _optimize(problem, model, seed, effort, bounds=None, sizes=None):
    """{size: best Candidate} for the model (one Θ if Θ is not varied)."""
    scorer = Scorer(model, problem.lp, problem.constraints)
    if problem.theta is None:
        T = _initial_theta(problem.design)
        return {len(T): scorer(T, bounds)}
    span = 1e-6 * (problem.theta.hi - problem.theta.lo)
    lo, hi = problem.theta.lo + span, problem.theta.hi - span
    own = _initial_theta(problem.design)
    own = own if np.all((own >= lo) & (own <= hi)) else None
    return {size: optimize_theta(scorer, size, problem.r, lo, hi, seed, bounds, effort,
                                 own if own is not None and len(own) == size else None)
            for size in (sizes or problem.theta.sizes)}


def tune(design, space, objective="gap", constraints=(), *, controllers=("hybrid",), paper_bounds=False,
         budget=None, seed=0, runner=None, front_points=6, sweep_points=24, progress=None) -> TuneResult:
    """Tune ``design`` over ``space`` (see the module docstring); returns a :class:`TuneResult`.

    ``runner`` (:class:`~synverify.cluster.Runner`) runs the simulations and sweeps;
    ``progress(done, total, what)`` is told how far each stage is.
    """
    from ..search.budget import budget as named_budget
    from ..cluster import INPROCESS, Runner

    budget = named_budget("quick") if budget is None else budget
    runner = Runner(INPROCESS) if runner is None else runner
    problem = _Problem(design, space, objective, constraints, controllers, paper_bounds, budget)
    timings, notes = {}, []
    start = time.perf_counter()
    model = model_from_data(design_data(design), budget.name)
    initial_row = _row("design", _initial(problem, model), space, {})
    # -- 2. the optimum: per size of Θ, over the grid of rebuilt knobs (if any)
    explored = _explore(problem, model, seed, front_points, progress)
    timings["search"] = time.perf_counter() - start
    sizes = {}  # per size the best feasible Θ, else the one closest to feasible (smallest shortfall)
    for scalars, here, by_size in explored:
        for size, c in by_size.items():
            if size not in sizes or _better(c, sizes[size][1]):
                sizes[size] = (scalars, c, here)
    ranked = [(s, m, c) for s, c, m in sizes.values() if c.feasible]
    top = max((c.lp.value for _, _, c in ranked), default=None)
    best_scalars, best_model, best = min(  # the smallest Θ among the equally good ones
        ((s, m, c) for s, m, c in ranked if c.lp.value >= top - 1e-9 * (1 + abs(top))),
        key=lambda t: len(t[2].theta_set), default=(None, model, None))
    if best is None:
        _, closest, here = min(sizes.values(), key=lambda t: t[1].lp.shortfall)
        probe = np.array([np.atleast_1d(t) for t in closest.theta_set], float)
        A, W = here.affine_gap(probe[None])
        culprit = problem.lp.culprit(A[0], W[0], float(here.c_kappa(probe[None])[0]),
                                     float(np.max(np.abs(probe))))
        message = (f"no design in the bounds meets {culprit}" if culprit else
                   f"no Θ the search tried meets the conditions: {_missing(closest)}")
        return _infeasible(problem, message, culprit, [initial_row], _sizes_table(sizes, space),
                           notes, timings, start)
    # -- 3. the trade-off family, simulated
    t0 = time.perf_counter()
    family = _family(problem, best_scalars, best_model, best, explored, seed, front_points, progress)
    rows = [initial_row] + [_row(label, c, space, s, path) for label, s, c, path in family]
    optimum = rows[1]
    if optimum["path"] is None:  # no γ_θ path to trade along: trade Θ's size before choosing
        rows += _shrunk(problem, optimum, best_model, front_points)
    _simulate(problem, rows, best_model, runner, progress)
    # -- 4. the recommendation: the best row that meets every limit, refined along γ_θ
    key = "gap" if objective == "gap" else "margin"
    limits = [c for c in problem.constraints if c.simulated]
    guard = _guard(budget)
    recommended = _refine(problem, rows, limits + [guard], key, best_model, seed, runner, progress)
    if recommended is not None:
        notes.append(f"{guard} added: the confirming arcs of the verification must settle within the "
                     f"{SIMULATED_SPAN * budget.horizon:g} s the tuner simulates")
    elif not limits or any(_meets(r, limits) for r in rows[1:]):  # the guard alone is missed
        recommended = _refine(problem, rows, limits, key, best_model, seed, runner, progress)
        settles = recommended["confirmation_settling"]
        settles = (f"settle in {settles:.4g} s, beyond" if math.isfinite(settles) else "do not settle within")
        notes.append(f"NO DESIGN FOUND MEETS {guard}: the recommendation's confirming arcs {settles} 90 % "
                     f"of the {SIMULATED_SPAN * budget.horizon:g} s the tuner simulates; its verification may be "
                     "inconclusive on convergence (a larger --budget simulates longer)")
    if recommended is None:
        worst = min(limits, key=lambda c: max(c.slack(r[c.measure]) for r in rows[1:]))
        closest = max(rows[1:], key=lambda r: worst.slack(r[worst.measure]))
        return _infeasible(problem, f"no design of the trade-off family meets {worst} (closest: "
                           f"{worst.measure} = {closest[worst.measure]:.4g} at {_describe(closest)})",
                           str(worst), rows, _sizes_table(sizes, space), notes, timings, start)
    recommended["recommended"] = True
    if recommended is not optimum:
        here = _model_at(recommended, explored, best_model)
        rows += _shrunk(problem, recommended, here, front_points)
        _simulate(problem, rows, here, runner, progress)
    timings["simulation"] = time.perf_counter() - t0
    # -- 5. sensitivities, the heat map, the file
    t0 = time.perf_counter()
    here = _model_at(recommended, explored, best_model)
    sensitivity = _sensitivity(problem, recommended, here)
    heatmap = _heatmap(problem, recommended, here, runner, sweep_points, progress)
    timings["sweep"] = time.perf_counter() - t0
    parameters = _recommended_parameters(problem, recommended, controllers, notes)
    timings["total"] = time.perf_counter() - start
    horizon = verification_horizon(budget, recommended)
    if horizon > budget.horizon:
        notes.append(f"verified with confirming arcs of {horizon:g} s instead of the {budget.name} budget's "
                     f"{budget.horizon:g} s: the recommendation's predicted settling time from the confirmation "
                     f"starts is {recommended['confirmation_settling']:.4g} s")
    return TuneResult("optimal", _message(recommended, initial_row), objective, problem.path, rows[0],
                      recommended, rows, _sizes_table(sizes, space), sensitivity, heatmap,
                      parameters=parameters, notes=notes, timings=timings, horizon=horizon)


def verification_horizon(budget, row):
    """The confirming arcs' horizon for the row's design: the budget's, or longer when the arcs
    are predicted to settle later than :data:`CONFIRMATION_SHARE` of it (then that prediction
    over the share, rounded up to 10 s); the budget's when no settling was predicted (+∞)."""
    predicted = row.get("confirmation_settling", math.inf)
    if not math.isfinite(predicted) or predicted <= CONFIRMATION_SHARE * budget.horizon:
        return budget.horizon
    return 10.0 * math.ceil(predicted / CONFIRMATION_SHARE / 10.0)


def _claim(certificate):
    """The gap's wording by the verification's C4 verdicts: "certified" only when C4 is proved
    for every verified quadruple; then what else is not proved or passed."""
    from ..checks.result import CONDITIONS, Verdict

    if certificate is None:
        return "gap (model) {gap}, not verified"
    c4 = {r["C4"].status for r in certificate.results.values() if "C4" in r}
    if c4 and all(status is Verdict.PROVED for status in c4):
        claim = "certified gap {gap} (C4 proved)"
    elif c4 and all(status is Verdict.PROVED or status is Verdict.PASSED for status in c4):
        claim = "gap {gap} (C4 passed by search, not proved)"
    elif Verdict.FALSIFIED in c4:
        claim = "gap (model) {gap}, C4 FALSIFIED by the verification"
    else:
        claim = "gap (model) {gap}, C4 inconclusive"
    open_ = [f"{name} {cond} {res[cond].status.value}" for name, res in certificate.results.items()
             for cond in CONDITIONS if cond in res and res[cond].status in (Verdict.FALSIFIED, Verdict.INCONCLUSIVE)]
    open_ += [f"{name} simulation {c.status.value}" for name, c in certificate.confirmations.items()
              if c.status in (Verdict.FALSIFIED, Verdict.INCONCLUSIVE)]
    if open_:
        outcome = "falsified" if certificate.exit_code == 1 else "inconclusive"
        claim += f"; verification {outcome} (exit {certificate.exit_code}: {', '.join(open_)})"
    return claim


def _message(recommended, initial, certificate=None):
    gain = recommended["gap"] / initial["gap"] if initial["gap"] > 0 else math.inf
    return (_claim(certificate).format(gap=f"{recommended['gap']:.6g}") +
            f" (×{gain:.3g} the design's {initial['gap']:.6g}) at settling time "
            f"{recommended['settling_time']:.3g} s (the design's {initial['settling_time']:.3g} s), "
            f"{_describe(recommended)}")


def _simulate(problem, rows, model, runner, progress):
    """Settling time, path length and jumps of every row not simulated yet, on the runner
    (each row at every k_θ of :func:`_gains`, the fastest kept)."""
    todo = [row for row in rows if "settling_time" not in row]
    gains = [[{}] if row["label"] == "design" else _gains(problem) for row in todo]  # the design: as is
    warm = np.asarray(getattr(model, "points", [])).tolist()
    horizon = SIMULATED_SPAN * problem.budget.horizon
    tasks = [{"design": problem.data({**row["values"], **gain}), "horizon": horizon,
              "arcs": problem.budget.arcs, "warm": warm} for row, own in zip(todo, gains) for gain in own]
    simulated = iter(runner.map(closed_loop_task, tasks, progress, "simulating the trade-offs"))
    for row, own in zip(todo, gains):
        options = [(gain, next(simulated)) for gain in own]
        gain, fastest = min(options, key=lambda o: o[1]["settling_time"])
        row.update({k: fastest[k] for k in ("settling_time", "path_length", "jumps", "confirmation_settling")})
        row["values"].update(gain)


def _guard(budget):
    """The confirming arcs settle within :data:`CONFIRMATION_SHARE` of the span the tuner
    simulates (:data:`SIMULATED_SPAN` verification horizons): the settling time is then measured,
    and the recommended file is verified with confirming arcs that fit it
    (:func:`verification_horizon`); a design that has not settled there could verify only
    inconclusive."""
    from .space import Constraint

    return Constraint("confirmation_settling", "<=", CONFIRMATION_SHARE * SIMULATED_SPAN * budget.horizon)


def _meets(row, limits):
    return row["feasible"] and all(c.slack(row[c.measure]) >= 0 for c in limits)


def _refine(problem, rows, limits, key, model, seed, runner, progress, steps=5):
    """The best row meeting the limits, after bisecting across the boundary of the limits
    along the family's path: γ_θ (geometrically, when the LP varies it: the objective falls and
    the settling speeds up with γ_θ), else Θ's shrink factor towards 0 at the optimum's values
    (the objective falls and the settling speeds up as Θ shrinks), between the best row that
    misses a limit and the next faster one that meets them (or the path's end). None when no
    row meets them."""
    def best_of(candidates):
        meeting = [r for r in candidates if _meets(r, limits)]
        return max(meeting, key=lambda r: r[key]) if meeting else None

    best = best_of(rows[1:])
    if "gamma_theta" in problem.lp_bounds:
        size = len(rows[1]["values"]["theta_set"])
        position, path_name = (lambda r: r["values"]["gamma_theta"]), "gamma"
        end, mean = problem.lp_bounds["gamma_theta"][1], (lambda a, b: math.sqrt(a * b))

        def probe(g):
            found = _optimize(problem, model, seed, 0.5, {"gamma_theta": (g, g)}, (size,))[size]
            return _row(f"γ_θ = {g:.4g} (refined)", found, problem.space, {}, "gamma") if found.feasible else None
    elif problem.theta is not None:
        base = rows[1]
        position, path_name = (lambda r: -r.get("shrink", 1.0)), "shrink"
        end, mean = 0.0, (lambda a, b: (a + b) / 2)

        def probe(x):
            return _shrunk_row(problem, base, model, -x, "(refined)")
    else:
        return best
    path = sorted((r for r in rows[1:] if (r.get("path") == path_name or r is rows[1]) and r["feasible"]),
                  key=position)
    missing = [r for r in path if not _meets(r, limits) and (best is None or r[key] > best[key])]
    if not missing:
        return best
    slow = position(missing[-1])
    fast = min((position(r) for r in path if position(r) > slow and _meets(r, limits)), default=end)
    if progress is not None:
        progress(0, steps, f"refining along {path_name}")
    for step in range(steps):  # towards fast: the limits met (or the LP infeasible); towards slow: missed
        x = mean(slow, fast)
        row = probe(x)
        if row is not None:
            rows.append(row)
            _simulate(problem, [row], model, runner, None)
        if row is None or _meets(row, limits):
            fast = x
        else:
            slow = x
        if progress is not None:
            progress(step + 1, steps, f"refining along {path_name}")
    return best_of(rows[1:])


def _shrunk_row(problem, row, model, factor, note=""):
    """The row's design with Θ × factor, the LP's values kept (None when it leaves the bounds
    or meets no condition)."""
    values = row["values"]
    theta = factor * np.array([np.atleast_1d(t) for t in values["theta_set"]], float)
    if np.any(theta < problem.theta.lo) or np.any(theta > problem.theta.hi):
        return None
    fixed = {k: (values[k], values[k]) for k in problem.lp_bounds}
    found = Scorer(model, problem.lp, problem.constraints)(theta, fixed)
    if not found.feasible:
        return None
    scalars = {k.key: values[k.key] for k in problem.rebuilt}
    shrunk = _row(f"Θ × {factor:.3g} {note}".strip(), found, problem.space, scalars, "shrink")
    shrunk["shrink"] = factor * row.get("shrink", 1.0)
    return shrunk


def _shrunk(problem, row, model, count):
    """The row's design with Θ shrunk towards 0 (the gap vs c_κ trade-off), the LP's values kept."""
    if problem.theta is None:
        return []
    rows = (_shrunk_row(problem, row, model, s) for s in np.linspace(1.0, 0.2, count)[1:])
    return [r for r in rows if r is not None]


def _explore(problem, model, seed, count, progress):
    """[(scalars, model, {size: best Candidate})]: the Θ search at each grid point of the
    rebuilt knobs (one point, the design's own model, when there are none), each model
    rebuilt from plain data with the previous point's critical points as its warm start."""
    grid_points = [{}]
    for knob in problem.rebuilt:
        grid_points = [{**p, knob.key: v} for p in grid_points for v in _grid(knob, max(3, count))]
    explored, warm = [], getattr(model, "points", None)
    if progress is not None:
        progress(0, len(grid_points), "searching Θ")
    for i, scalars in enumerate(grid_points):
        here = model if not scalars else model_from_data(problem.data(scalars), problem.budget.name, warm)
        warm = getattr(here, "points", warm)
        explored.append((scalars, here, _optimize(problem, here, seed, 1.0 if len(grid_points) == 1 else 0.5)))
        if progress is not None:
            progress(i + 1, len(grid_points), "searching Θ")
    return explored


def _infeasible(problem, message, culprit, rows, sizes, notes, timings, start):
    timings["total"] = time.perf_counter() - start
    return TuneResult("infeasible", message, problem.objective, problem.path, rows[0], None, rows, sizes,
                      [], None, culprit=culprit, notes=notes, timings=timings)


def _describe(row):
    parts = []
    for key, value in row["values"].items():
        if key == "theta_set":
            parts.append("Θ = " + _theta_text(value))
        elif value is not None:
            parts.append(f"{key} = {value:.6g}")
    return ", ".join(parts)


def _better(c, other):
    """c beats other: feasible with a larger objective, or both infeasible and c closer."""
    if c.feasible != other.feasible:
        return c.feasible
    return c.lp.value > other.lp.value if c.feasible else c.lp.shortfall < other.lp.shortfall


def _missing(candidate):
    """Why a size of Θ has no design: the closest Θ the search found and what it lacks."""
    return (f"the search found no Θ of {len(candidate.theta_set)} element(s) meeting the conditions "
            f"(closest: Θ = {_theta_text(candidate.theta_set)}, {candidate.lp.message})")


def _theta_text(theta_set):
    return "{" + ", ".join(f"{t:.6g}" if not isinstance(t, (tuple, list)) else
                           "(" + ", ".join(f"{u:.4g}" for u in t) + ")" for t in theta_set) + "}"


def _sizes_table(sizes, space):
    return {size: {**_row(f"|Θ| = {size}", c, space, s), **({} if c.feasible else {"missing": _missing(c)})}
            for size, (s, c, _) in sorted(sizes.items())}


def _gains(problem):
    """The k_θ values each family member is simulated with ([{}] when k_θ is not varied)."""
    if not problem.simulated:
        return [{}]
    knob = problem.simulated[0]
    return [{"k_theta": float(v)} for v in _grid(knob, 3)]


def _model_at(row, explored, default):
    """The gap model of the grid point (rebuilt knobs) the row belongs to."""
    return next((m for scalars, m, _ in explored if scalars and
                 all(row["values"].get(k) == v for k, v in scalars.items())), default)


def _family(problem, best_scalars, best_model, best, explored, seed, count, progress=None):
    """(label, scalars, Candidate, path) of the trade-off family: the optimum for each γ_θ of
    a geometric grid (closed form) and each grid point of the rebuilt knobs."""
    gamma = problem.lp_bounds.get("gamma_theta")
    family = [("optimum", best_scalars, best, None if gamma is None else "gamma")]
    size = len(best.theta_set)
    if gamma is not None:
        if progress is not None:
            progress(0, count - 1, "optimizing Θ along γ_θ")
        for i, g in enumerate(np.geomspace(*gamma, count)[1:]):
            found = _optimize(problem, best_model, seed, 0.5, {"gamma_theta": (g, g)}, (size,))[size]
            if found.feasible:
                family.append((f"γ_θ = {g:.4g}", best_scalars, found, "gamma"))
            if progress is not None:
                progress(i + 1, count - 1, "optimizing Θ along γ_θ")
    for scalars, _, by_size in explored:
        if scalars != best_scalars and by_size.get(size) is not None and by_size[size].feasible:
            family.append((", ".join(f"{k} = {v:.4g}" for k, v in scalars.items()), scalars,
                           by_size[size], "grid"))
    return family


def _sensitivity(problem, row, model):
    """∂gap, ∂margin, ∂c_κ by central differences at the recommended design, for each varied
    number the model sees and each element of Θ (rebuilt knobs: the model rebuilt at ± h)."""
    values = {k: v for k, v in row["values"].items() if k != "theta_set"}
    theta = np.array([np.atleast_1d(t) for t in row["values"]["theta_set"]], float)
    out = []

    def evaluate(vals, T, m):
        return measures(m, T, vals)

    entries = [(k.key, None) for k in problem.space.knobs if not k.is_set and k.key not in SIMULATION_ONLY]
    if problem.theta is not None:
        entries += [("theta_set", (i, j)) for i in range(theta.shape[0]) for j in range(theta.shape[1])]
    for key, index in entries:
        value = theta[index] if index is not None else values[key]
        h = 1e-6 * (1 + abs(value))
        results = []
        for sign in (1, -1):
            vals, T, m = dict(values), theta.copy(), model
            if index is not None:
                T[index] += sign * h
            else:
                vals[key] = value + sign * h
                if any(k.key == key for k in problem.rebuilt):
                    m = model_from_data(problem.data({**vals, "theta_set": row["values"]["theta_set"]}),
                                        problem.budget.name, getattr(model, "points", None))
            results.append(evaluate(vals, T, m))
        name = key if index is None else f"θ̄_{index[0] + 1}" + (f"[{index[1] + 1}]" if theta.shape[1] > 1 else "")
        out.append({"parameter": name, "value": float(value),
                    **{f"d_{m}": (results[0][m] - results[1][m]) / (2 * h) for m in ("gap", "margin", "c_kappa")}})
    return out


def _heatmap(problem, row, model, runner, points, progress):
    """The gap over Θ = {θ₁, θ₂} on a points × points grid of the element bounds (r = 1), one
    Dask task per grid row, at the recommended values of everything else."""
    if problem.theta is None or problem.r != 1 or points < 2:
        return None
    axis = np.linspace(problem.theta.lo, problem.theta.hi, points)
    data = problem.data({k: v for k, v in row["values"].items()})
    gamma = row["values"].get("gamma_theta") or 0.0
    warm = np.asarray(getattr(model, "points", [])).tolist()
    tasks = [{"design": data, "thetas": [[[a], [b]] for b in axis], "gamma": [gamma] * points,
              "warm": warm, "budget": problem.budget.name} for a in axis]
    results = runner.map(gap_task, tasks, progress, "sweeping Θ = {θ₁, θ₂}")
    return {"axis": axis.tolist(), "gap": [r["gap"] for r in results],
            "gamma_theta": row["values"].get("gamma_theta")}


def _recommended_parameters(problem, row, controllers, notes):
    """The parameter tables of the recommended design; construction tables that were not
    tuned are left out (their requirements were not part of the search)."""
    named = {k.name: row["values"][k.key] for k in problem.space.knobs if k.key in row["values"]}
    parameters = problem.space.apply(named)
    lp_values = {k: v for k, v in row["values"].items() if k in VARIABLES}
    for table in parameters.values():
        if isinstance(table, dict):
            for key in table:
                if key in lp_values and lp_values[key] is not None:
                    table[key] = float(lp_values[key])
    for table in ("smooth", "backstepping"):
        if table in parameters and table not in controllers:
            del parameters[table]
            notes.append(f"[{table}] left out of the recommended file: the {table} controller was not "
                         "tuned, so its requirements (Prop. 1/2) were not kept")
    return design_data(problem.design, parameters)
