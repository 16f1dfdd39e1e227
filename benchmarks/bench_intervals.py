"""Benchmarks of the interval proof engine (numbers printed, nothing asserted).

On the paper preset's hybrid quadruple:

1. Enclosure cost per box of V̇: the compiled-once form with the arb evaluator (the engine) vs
   the mpmath.iv evaluator (the re-check), on 2,000 random boxes of each of a few widths inside
   the search box, with the median enclosure width relative to mpmath's; and the old approach
   of re-lambdifying per call (emulated on 20 boxes) to show the "compiled once" gain.
2. Boxes per second of a branch-and-bound paving of −V̇ ≥ 0 (``pave``, ``strict=False``) over
   fixed sub-boxes away from 𝒜 and from the critical point, driven by arb vs by mpmath.iv
   (target: ≥ 10×); also −V̇ > 0 (``strict=True``: −V̇ is a sum of squares, so endpoint
   arithmetic proves ≥ 0 in one box and only the strict test compares like with like), once
   with the float check at each box's midpoint done by math-module lambdifies instead of the
   numpy compiled model; and the CPU cost of each step of one box of the arb paving.
3. ``enclose_zeros`` of F over the whole search box (it should end complete with 2 enclosures):
   boxes, CPU seconds, boxes/s; with ``--profile``, a cProfile of it (and of the arb paving), top 15
   by cumulative time, so we see where the per-box time goes.
4. Optional: codac's (2.x) natural interval evaluation of the same V̇ on the same boxes. Run
   in this interpreter if ``import codac`` works, else in ``--codac-python PATH`` (or
   ``$CODAC_PYTHON``), an interpreter with codac and numpy only, e.g. a scratch venv:
   ``python3 -m venv /tmp/codac-venv && /tmp/codac-venv/bin/pip install codac numpy``;
   skipped with a message otherwise. codac is not a dependency of synverify.

Times are CPU seconds of this process (steadier than wall time on a shared machine), best of a
few runs where a run is short.

Run: ``python benchmarks/bench_intervals.py [--profile] [--codac-python PATH]``.
"""

import cProfile
import json
import math
import os
import pstats
import subprocess
import sys
import time

import numpy as np
import sympy as sp

from synverify.proof import forms
from synverify.proof.engine import interval_forms
from synverify.proof.forms import ARB, MPMATH_IV, IntervalForm
from synverify.proof.krawczyk import enclose_zeros
from synverify.proof.paving import PavingBudget, pave
from synverify.registry import preset_design

N_BOXES = 2000
WIDTHS = (1e-3, 1e-2, 1e-1)  # box edge as a fraction of the search box's edge
N_RELAMBDIFY = 20
# Sub-boxes (p1, p2, θ) where −V̇ > 0 strictly (away from 𝒜 and from p* = (0, 7.27), θ = 0):
# a small one (a proof in a few boxes) and a larger one (thousands of boxes).
SUB_BOXES = {"p∈[3,6]×[-8,-4], θ∈[0.5,1]": ([3.0, -8.0, 0.5], [6.0, -4.0, 1.0]),
             "p∈[-10,-5]², θ∈[-3,3]": ([-10.0, -10.0, -3.0], [-5.0, -5.0, 3.0])}
LARGE = "p∈[-10,-5]², θ∈[-3,3]"
MIN_SECONDS = 0.5  # a paving is repeated until this much CPU time has passed


def quadruple():
    return preset_design("paper").quadruple("hybrid")


def random_boxes(q, width, n=N_BOXES, seed=0):
    """n boxes of edge ``width`` × the search box's edge, uniformly placed inside it."""
    lo, hi = (np.asarray(v, float) for v in q.search_box)
    edge = width * (hi - lo)
    rng = np.random.default_rng(seed)
    low = lo + rng.uniform(size=(n, len(lo))) * (hi - lo - edge)
    return low, low + edge


def _timed(fn):
    """fn() and the CPU seconds it took (of this process: the steadier figure on a shared
    machine, where tests may run on the other core)."""
    start = time.process_time()
    result = fn()
    return result, time.process_time() - start


def _per_box(form, evaluator, lows, highs, repeats=3):
    """Best seconds per box of box construction + enclosure + bounds, and the bounds."""
    lower, upper = evaluator.lower, evaluator.upper

    def run():
        out = []
        for a, b in zip(lows, highs):
            v = form(evaluator.box(a, b))[0]
            out.append((lower(v), upper(v)))
        return out

    best, bounds = math.inf, None
    for _ in range(repeats):
        bounds, seconds = _timed(run)
        best = min(best, seconds)
    return best / len(lows), np.array(bounds)


def enclosure_costs(q):
    """Section 1: {width: {evaluator: (s/box, bounds)}}, and the re-lambdify emulations."""
    arb_form = interval_forms(q).V_dot
    mp_form = IntervalForm([q.V_dot], q.coordinates, q.parameters, MPMATH_IV)
    out = {}
    for width in WIDTHS:
        lows, highs = random_boxes(q, width)
        out[width] = {"arb": _per_box(arb_form, ARB, lows, highs),
                      "mpmath.iv": _per_box(mp_form, MPMATH_IV, lows, highs, repeats=1)}
    lows, highs = random_boxes(q, 1e-2, N_RELAMBDIFY, seed=1)
    symbols = list(q.coordinates) + list(q.parameters)
    values = [ARB.number(v) for v in q.parameters.values()]
    relambdify = {}
    try:  # the translation, done once; only sympy.lambdify inside the loop
        translated = [forms._translate(e) for e in forms._with_signs([q.V_dot], q.coordinates, q.parameters)]
    except AttributeError:  # private helpers renamed: the row is skipped
        translated = None
    if translated is not None:
        def lambdify_each():
            for a, b in zip(lows, highs):
                fn = sp.lambdify(symbols, translated, modules=[ARB.functions], cse=True)
                ARB.lower(fn(*ARB.box(a, b), *values)[0])
        relambdify["sympy.lambdify per call (translated once)"] = _timed(lambdify_each)[1] / N_RELAMBDIFY

    def form_each():
        for a, b in zip(lows, highs):
            ARB.lower(IntervalForm([q.V_dot], q.coordinates, q.parameters, ARB)(ARB.box(a, b))[0])
    relambdify["IntervalForm(...) per call (translate + lambdify)"] = _timed(form_each)[1] / N_RELAMBDIFY
    return out, relambdify


def _median_width_ratio(bounds, reference):
    w, r = bounds[:, 1] - bounds[:, 0], reference[:, 1] - reference[:, 0]
    ok = np.isfinite(w) & np.isfinite(r) & (r > 0)
    return float(np.median(w[ok] / r[ok])) if ok.any() else math.nan


def _finite(bounds):
    return float(np.mean(np.all(np.isfinite(bounds), axis=1)))


def print_enclosure_costs(costs, relambdify, codac=None):
    print(f"1. Enclosure of V̇ per box ({N_BOXES:,} random boxes per width, inside the search box; "
          "box construction + enclosure + bounds; CPU time)")
    print(f"   {'width':>6}  {'evaluator':<22} {'µs/box':>9} {'boxes/s':>9} {'finite':>7} {'width/mpmath':>13}")
    for width, rows in costs.items():
        reference = rows["mpmath.iv"][1]
        table = dict(rows)
        if codac is not None:
            table["codac (natural)"] = (codac[width]["seconds"], codac[width]["bounds"])
        for name, (seconds, bounds) in table.items():
            print(f"   {width:>6g}  {name:<22} {seconds * 1e6:>9.1f} {1 / seconds:>9,.0f} "
                  f"{_finite(bounds):>7.1%} {_median_width_ratio(bounds, reference):>13.3f}")
        print(f"   {'':>6}  mpmath.iv / arb time: {rows['mpmath.iv'][0] / rows['arb'][0]:.1f}×")
    arb_cost = costs[1e-2]["arb"][0]
    for name, seconds in relambdify.items():
        print(f"   old approach, {name}: {seconds * 1e3:,.1f} ms/box "
              f"({seconds / arb_cost:,.0f}× the compiled-once arb form; {N_RELAMBDIFY} boxes of width 1e-2)")


def scalar_checks(q):
    """``margin`` (−V̇) and ``in_region`` for ``pave`` from ``math``-module lambdifies, one
    point at a time: the float check at a box's midpoint without numpy's per-call overhead."""
    args, values = list(q.coordinates) + list(q.parameters), [float(v) for v in q.parameters.values()]
    g = sp.lambdify(args, -q.V_dot, modules="math")
    h = sp.lambdify(args, list(q.domain), modules="math")
    in_domain = q.compiled().in_domain

    def margin(Z):
        out = np.empty(len(Z))
        for i, z in enumerate(Z):
            try:
                out[i] = g(*z, *values)
            except (ValueError, ZeroDivisionError):  # log or sqrt of a negative number, 1/0
                out[i] = math.nan
        return out

    def in_region(Z):
        if q.manifold:
            return in_domain(Z)
        out = np.empty(len(Z), bool)
        for i, z in enumerate(Z):
            try:
                out[i] = all(math.isfinite(c) for c in z) and all(v >= 0 for v in h(*z, *values))
            except (ValueError, ZeroDivisionError):
                out[i] = False
        return out

    return margin, in_region


def _scalar_checks(q):
    if "bench_scalar_checks" not in q.cache:
        q.cache["bench_scalar_checks"] = scalar_checks(q)
    return q.cache["bench_scalar_checks"]


def _pave(q, evaluator, lo, hi, strict, check="numpy"):
    iq, cq = interval_forms(q, evaluator), q.compiled()
    if check == "numpy":
        margin, in_region = (lambda Z: -cq.V_dot(Z)), cq.in_domain
    else:
        margin, in_region = _scalar_checks(q)
    return pave(iq.minus_V_dot, lo, hi, where=iq.where, margin=margin, in_region=in_region,
                strict=strict, evaluator=evaluator, budget=PavingBudget(max_boxes=200_000, seconds=60))


# (sub-box, strict, midpoint check): the brief's ≥ 0 on each sub-box, > 0 (no lucky exact 0),
# and > 0 with the midpoint check done by math-module lambdifies instead of numpy
PAVINGS = [(label, strict, "numpy") for label in SUB_BOXES for strict in (False, True)] + [(LARGE, True, "math")]


def paving_rates(q):
    """Section 2: rows (sub-box, strict, check, evaluator, status, boxes, s/proof, boxes/s)."""
    rows = []
    first = SUB_BOXES[next(iter(SUB_BOXES))]
    for evaluator in (ARB, MPMATH_IV):  # compile, warm up
        for check in ("numpy", "math"):
            _pave(q, evaluator, *first, strict=False, check=check)
    for label, strict, check in PAVINGS:
        lo, hi = SUB_BOXES[label]
        for evaluator in (ARB, MPMATH_IV):
            runs, boxes, start = 0, 0, time.process_time()
            while True:
                result = _pave(q, evaluator, lo, hi, strict, check)
                runs, boxes = runs + 1, boxes + result.boxes
                if time.process_time() - start >= MIN_SECONDS:
                    break
            seconds = time.process_time() - start
            rows.append((label, strict, check, evaluator.name.split()[0], result.status, result.boxes,
                         seconds / runs, boxes / seconds))
    return rows


def pave_parts(q, n=N_BOXES):
    """Section 2: CPU µs per box of each step of the arb paving, on n boxes of 1/16 of the
    large sub-box's edge inside it: the interval of the halved coordinate (a half shares the
    others with its parent), ``where`` (run once per branch where the region is certain), the −V̇
    enclosure, and the float check at the midpoint (``margin`` + ``in_region`` on one point,
    numpy or math; the paving does it for 64 boxes at once)."""
    iq, cq = interval_forms(q), q.compiled()
    margin, in_region = _scalar_checks(q)
    lo, hi = (np.asarray(v, float) for v in SUB_BOXES[LARGE])
    edge = (hi - lo) / 16
    lows = lo + np.random.default_rng(2).uniform(size=(n, 3)) * (hi - lo - edge)
    pairs = list(zip(lows, lows + edge))
    boxes = [ARB.box(a, b) for a, b in pairs]
    mids = [((a + b) / 2)[None] for a, b in pairs]
    parts = {"halved interval": lambda: [ARB.interval(a[0], b[0]) for a, b in pairs],
             "where": lambda: [iq.where(box) for box in boxes],
             "−V̇ enclosure": lambda: [ARB.lower(iq.minus_V_dot(box)[0]) for box in boxes],
             "midpoint check numpy": lambda: [(float(-cq.V_dot(m)[0]), bool(cq.in_domain(m)[0]))
                                              for m in mids],
             "math": lambda: [(float(margin(m)[0]), bool(in_region(m)[0])) for m in mids]}
    return {name: min(_timed(fn)[1] for _ in range(3)) / n for name, fn in parts.items()}


def print_paving_rates(rows, parts):
    print("2. Paving of −V̇ ≥ 0 (pave; each repeated for ≥ "
          f"{MIN_SECONDS} CPU s; a box = where + enclosure + a float check at its midpoint + split)")
    print(f"   {'sub-box':<28} {'test':<5} {'check':<6} {'evaluator':<10} {'status':<8} {'boxes':>6} "
          f"{'s/proof':>9} {'boxes/s':>9}")
    previous = None
    for i, (label, strict, check, name, status, boxes, seconds, rate) in enumerate(rows):
        print(f"   {label if label != previous else '':<28} {'> 0' if strict else '≥ 0':<5} {check:<6} "
              f"{name:<10} {status:<8} {boxes:>6,} {seconds:>9.4f} {rate:>9,.0f}")
        previous = label
        if i % 2 == 1:
            arb_row = rows[i - 1]
            print(f"   {'':<28} {'':<5} {'':<6} boxes/s arb ÷ mpmath {arb_row[7] / rate:.1f}×; "
                  f"time to proof mpmath ÷ arb {seconds / arb_row[6]:.2g}×")
    print("   arb paving, CPU µs per box by step: "
          + ", ".join(f"{name} {seconds * 1e6:.1f}" for name, seconds in parts.items()))


def zero_search(q, profile=False):
    """Section 3: the ZeroSearch of F over the search box, its CPU and wall seconds (or, with
    ``profile``, the ZeroSearch and a cProfile.Profile of it)."""
    iq = interval_forms(q)
    iq.F, iq.jac_F  # compiled outside the timing
    lo, hi = q.search_box

    def run():
        return enclose_zeros(iq.F, iq.jac_F, lo, hi, where=iq.where,
                             budget=PavingBudget(max_boxes=300_000, seconds=300))

    if not profile:
        wall = time.perf_counter()
        found, cpu = _timed(run)
        return found, cpu, time.perf_counter() - wall
    profiler = cProfile.Profile()
    result = profiler.runcall(run)
    return result, profiler


def print_zero_search(found, seconds, wall):
    s = found.summary()
    print("3. enclose_zeros(F, 𝒟F) over the whole search box (arb)")
    print(f"   complete: {found.complete}, zeros enclosed: {len(found.enclosures)}, boxes: {found.boxes:,} "
          f"(excluded {found.excluded:,}, outside {found.outside:,}, undecided {s['boxes_undecided']})")
    print(f"   {seconds:.1f} CPU s ({wall:.1f} s wall), {found.boxes / seconds:,.0f} boxes/s, "
          f"{seconds / found.boxes * 1e6:,.0f} µs/box")


def print_profile(profiler, title, top=15):
    print(f"--- profile: {title} (top {top} by cumulative time; cProfile inflates the times) ---")
    pstats.Stats(profiler, stream=sys.stdout).strip_dirs().sort_stats("cumulative").print_stats(top)


# ---- codac (optional, never a dependency) ----------------------------------------------------

def codac_code(q):
    """V̇ as Python source building a codac 2.x ``AnalyticFunction`` ``f`` of ScalarVars
    x0, x1, x2 (the coordinates): parameters substituted as the exact decimals, common
    subexpressions shared, Piecewise as ``chi(d, a, b)`` (a where d ≤ 0, the hull if undecided).

    codac 2.0.5–2.1.2 crash (unbounded recursion in ``LogOp::fwd_natural``) on a natural
    evaluation of log of anything but a variable, so each log(u) becomes an extra variable
    l_k: ``log_args[k]`` (an AnalyticFunction of the coordinates) encloses u, the Interval
    ``log`` of that enclosure is passed as l_k. Sound, a few operations and two calls more."""
    values = {p: sp.Rational(repr(float(v))) for p, v in q.parameters.items()}
    chi = sp.Function("chi")

    def as_chi(e):  # before CSE, so no relational becomes a shared subexpression
        if not isinstance(e, sp.Piecewise):  # Piecewise((b, True)) evaluates to b
            return e
        (branch, cond), rest = e.args[0], e.args[1:]
        if cond == sp.true or not rest:
            return branch
        if isinstance(cond, (sp.LessThan, sp.StrictLessThan)):
            return chi(cond.lhs - cond.rhs, branch, as_chi(sp.Piecewise(*rest)))
        if isinstance(cond, (sp.GreaterThan, sp.StrictGreaterThan)):
            return chi(cond.rhs - cond.lhs, branch, as_chi(sp.Piecewise(*rest)))
        raise TypeError(f"condition {cond} not translated for codac")

    expr = q.V_dot.xreplace(values).replace(lambda e: isinstance(e, sp.Piecewise), as_chi)
    names = {s: f"x{i}" for i, s in enumerate(q.coordinates)}
    replacements, (reduced,) = sp.cse([expr], symbols=sp.numbered_symbols("t"))
    names.update({s: str(s) for s, _ in replacements})

    def const(value):
        value = sp.Rational(value)
        return f"Interval({value.p})" if value.q == 1 else f"(Interval({value.p}) / Interval({value.q}))"

    def emit(e):
        if e in names:
            return names[e]
        if e.is_Rational:
            return const(e)
        if e.is_Add:
            return "(" + " + ".join(emit(a) for a in e.args) + ")"
        if e.is_Mul:
            return "(" + " * ".join(emit(a) for a in e.args) + ")"
        if e.is_Pow:
            base, n = emit(e.base), e.exp
            if n == 2:
                return f"sqr({base})"
            if n.is_Integer and n > 0:
                return f"pow({base}, {int(n)})"
            if n.is_Integer:
                return f"(Interval(1) / {emit(e.base ** -n)})"
            if n == sp.Rational(1, 2):
                return f"sqrt({base})"
            if n == sp.Rational(-1, 2):
                return f"(Interval(1) / sqrt({base}))"
            return f"exp({emit(n)} * log({base}))"
        if e.func == chi:
            return f"chi({', '.join(emit(a) for a in e.args)})"
        if e.func == sp.log:  # a variable l_k: see the docstring
            logs.append(emit(e.args[0]))
            if any(f"l{k}" in logs[-1] for k in range(len(logs) - 1)):
                raise TypeError("nested log not translated for codac")
            return f"l{len(logs) - 1}"
        functions = {sp.exp: "exp", sp.sin: "sin", sp.cos: "cos", sp.tan: "tan",
                     sp.atan: "atan", sp.tanh: "tanh", sp.Abs: "abs"}
        if e.func in functions:
            return f"{functions[e.func]}({emit(e.args[0])})"
        raise TypeError(f"{e.func} not translated for codac")

    logs = []
    xs = ", ".join(f"x{i}" for i in range(len(q.coordinates)))
    body = [f"{s} = {emit(value)}" for s, value in replacements]
    out = emit(reduced)
    lines = [f"x{i} = ScalarVar()" for i in range(len(q.coordinates))]
    lines += [f"l{k} = ScalarVar()" for k in range(len(logs))] + body
    lines.append(f"log_args = [{', '.join(f'AnalyticFunction([{xs}], {arg})' for arg in logs)}]")
    lines.append(f"f = AnalyticFunction([{xs}{''.join(f', l{k}' for k in range(len(logs)))}], {out})")
    return "\n".join(lines)


# Runs in an interpreter with codac and numpy only (this one, or --codac-python): the payload
# is {"code": codac_code(q), "boxes": {width: [lows, highs]}, "repeats": int}.
_CODAC_WORKER = r'''
import json, math, sys, time

def run(payload):
    import codac
    ns = {}
    exec("from codac import *", ns)
    exec(payload["code"], ns)
    f, logs, Interval, mode = ns["f"], ns["log_args"], codac.Interval, codac.EvalMode.NATURAL
    log = ns["log"]
    out = {"version": getattr(codac, "__version__", "?")}
    for width, (lows, highs) in payload["boxes"].items():
        def once():
            bounds = []
            for a, b in zip(lows, highs):
                X = (Interval(a[0], b[0]), Interval(a[1], b[1]), Interval(a[2], b[2]))
                v = f.eval(mode, *X, *[log(g.eval(mode, *X)) for g in logs])
                bounds.append((math.nan, math.nan) if v.is_empty() else (v.lb(), v.ub()))
            return bounds
        best = math.inf
        for _ in range(payload["repeats"]):
            start = time.process_time()
            bounds = once()
            best = min(best, time.process_time() - start)
        out[width] = {"seconds": best / len(lows), "bounds": bounds}
    return out

if __name__ == "__main__":
    json.dump(run(json.load(sys.stdin)), sys.stdout)
'''


def codac_rates(q, python=None):
    """Section 4: ({width: {"seconds": s/box, "bounds": array}} from codac, or None when
    neither this interpreter nor ``python`` can import codac; a line saying which)."""
    payload = {"code": codac_code(q), "repeats": 3,
               "boxes": {str(w): [a.tolist() for a in random_boxes(q, w)] for w in WIDTHS}}
    try:
        import codac  # noqa: F401
        namespace = {"__name__": "codac_worker"}
        exec(_CODAC_WORKER, namespace)
        result = namespace["run"](payload)
    except ImportError:
        if not python:
            return None, "4. codac: not importable here and no --codac-python / $CODAC_PYTHON given; skipped"
        done = subprocess.run([python, "-c", _CODAC_WORKER], input=json.dumps(payload),
                              capture_output=True, text=True, check=False)
        if done.returncode != 0:
            return None, (f"4. codac: {python} failed (exit {done.returncode}): "
                          f"{done.stderr.strip().splitlines()[-1:] or ''}; skipped")
        result = json.loads(done.stdout)
    version = result.pop("version")
    rates = {float(w): {"seconds": r["seconds"], "bounds": np.array(r["bounds"], float)}
             for w, r in result.items()}
    return rates, (f"4. codac {version}: the 'codac (natural)' rows of table 1 (EvalMode.NATURAL of an "
                   "AnalyticFunction of V̇, parameters substituted, log(u) evaluated apart; "
                   "Interval construction + eval + bounds)")


def _option(name):
    if name in sys.argv:
        index = sys.argv.index(name)
        return sys.argv[index + 1] if index + 1 < len(sys.argv) else None
    return None


if __name__ == "__main__":
    profile = "--profile" in sys.argv
    q = quadruple()
    print(f"paper preset, hybrid quadruple; search box {q.search_box[0].round(3).tolist()} – "
          f"{q.search_box[1].round(3).tolist()}")
    costs, relambdify = enclosure_costs(q)
    codac, codac_line = codac_rates(q, _option("--codac-python") or os.environ.get("CODAC_PYTHON"))
    print_enclosure_costs(costs, relambdify, codac)
    print(codac_line)
    print_paving_rates(paving_rates(q), pave_parts(q))
    print_zero_search(*zero_search(q))
    if profile:
        _, profiler = zero_search(q, profile=True)
        print_profile(profiler, "enclose_zeros over the search box")
        profiler = cProfile.Profile()
        profiler.runcall(_pave, q, ARB, *SUB_BOXES[LARGE], True)
        print_profile(profiler, f"pave −V̇ > 0 on {LARGE} (arb, numpy midpoint check)")
