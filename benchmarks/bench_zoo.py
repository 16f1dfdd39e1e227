"""Benchmark of the zoo (tests/zoo.py): what synverify decides, and the engine against a naive one
(numbers printed, nothing asserted).

1. ``verify``: for every design, :func:`synverify.verify_quadruple` at ``--budget`` (standard by
   default, seed 0) and, per condition, the verdict, the interval engine's boxes (the
   ``interval_boxes`` of its effort, else the ``boxes_evaluated`` of every ``interval_engine*``
   entry of its details, and of its ``separable`` parts), its seconds, and for every condition not proved the first words of
   its message (which argument failed, on which region).
2. ``psi``: Ψ's zero search over the search box — our engine (``checks.critical._zeros_in_box``,
   stopped by boxes only) against a naive branch and bound written here on ``mpmath.iv``:
   splitting the widest side (a little off centre, :data:`SPLIT`), the natural interval extension of F (zero exclusion) and a
   Krawczyk test on the natural extension of F′ (a unique zero when K ⊂ int X; K ∩ X = ∅
   excludes; else X ← K ∩ X and bisect). Both get the same box cap; the naive one also a CPU cap.
   Printed: boxes, zeros enclosed (of the zoo's ``critical`` in the box), undecided boxes, CPU
   seconds, boxes per second and boxes per decided zero.

On a manifold {e = 0} both solve the Lagrange-augmented system (f + gκ + ∇eᵀλ, ϖ, e) with
λ ∈ [−1, 1] (λ = 0 at every critical point). A periodic coordinate's window is [−π, π] shifted by
0.1 for the naive search, so that no zero sits on its faces. CPU seconds by ``time.process_time``.

Run: ``python benchmarks/bench_zoo.py [--budget standard] [--part verify|psi|both]
[--boxes 20000] [--naive-seconds 120] [design ...]``.
"""

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np
import sympy as sp
from mpmath import iv

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import zoo  # noqa: E402
from synverify.checks import critical  # noqa: E402
from synverify.proof.paving import PavingBudget  # noqa: E402
from synverify.search.budget import budget as named_budget  # noqa: E402
from synverify.verify import verify_quadruple  # noqa: E402


# ---------------------------------------------------------------- 1. the verdicts

def engine_boxes(result):
    """The interval engine's boxes for one condition (0 when it did not run; a V in parts:
    the parts' boxes for every condition the argument rests on)."""
    if "interval_boxes" in result.effort:
        return int(result.effort["interval_boxes"])
    return sum(_evaluated(v) for k, v in result.details.items()
               if k.startswith("interval_engine") or k == "separable")


def _evaluated(entry):
    """Every ``boxes_evaluated`` inside a details entry (the pavings nest theirs)."""
    if isinstance(entry, list):
        return sum(_evaluated(e) for e in entry)
    if not isinstance(entry, dict):
        return 0
    return sum(int(v or 0) if k == "boxes_evaluated" else _evaluated(v) for k, v in entry.items())


def verify_rows(name, effort):
    q = zoo.ZOO[name]().quadruple
    start = time.process_time()
    results = verify_quadruple(q, effort, 0)
    cpu = time.process_time() - start
    rows = [(c, r.status.value, engine_boxes(r), r.seconds, r.message) for c, r in results.items()]
    return len(q.coordinates), rows, cpu


def print_verify(names, effort):
    print(f"## verdicts at {effort.name} (seed 0)\n")
    print("| design | n+r | " + " | ".join(ORDER) + " | CPU s |")
    print("|---|---|" + "---|" * len(ORDER) + "---|")
    why = []
    for name in names:
        try:
            dim, rows, cpu = verify_rows(name, effort)
        except Exception as error:  # noqa: BLE001 — a crash is a finding, the others still run
            print(f"| {name} | | crashed: {type(error).__name__}: {error} |", flush=True)
            continue
        cells = {c: f"{v} ({b} boxes, {s:.1f} s)" for c, v, b, s, _ in rows}
        print(f"| {name} | {dim} | " + " | ".join(cells.get(c, "—") for c in ORDER) + f" | {cpu:.1f} |",
              flush=True)
        lines = [f"- {name} {c} {v}: {m}" for c, v, _, _, m in rows if v != "proved"]
        print("\n".join(lines), file=sys.stderr, flush=True)
        why += lines
    print("\n## why not proved\n")
    print("\n".join(why), flush=True)


ORDER = ("C1", "C2", "C3", "Ψ", "C4", "T")


# ---------------------------------------------------------------- 2. the naive branch and bound

def iv_function(expr, symbols):
    """The natural interval extension of a sympy expression, as a closure over a list of
    mpmath.iv intervals (Piecewise: the branch its condition decides, else the hull of both)."""
    index = {s: i for i, s in enumerate(symbols)}

    def build(e):
        if e in index:
            i = index[e]
            return lambda X: X[i]
        if e.is_Number or e is sp.pi or e is sp.E:
            if e.is_Rational:
                value = iv.mpf(int(e.p)) / int(e.q)
            else:
                value = iv.mpf(sp.Float(e, 30).evalf(30).__str__())
                value = iv.pi if e is sp.pi else value
            return lambda X: value
        if e.is_Add or e.is_Mul:
            parts = [build(a) for a in e.args]

            def combine(X, add=e.is_Add):
                acc = parts[0](X)
                for p in parts[1:]:
                    acc = acc + p(X) if add else acc * p(X)
                return acc
            return combine
        if e.is_Pow:
            base, power = build(e.base), e.exp
            if power.is_Integer:
                k = int(power)
                return (lambda X: base(X) ** k) if k >= 0 else (lambda X: 1 / base(X) ** (-k))
            if power == sp.Rational(1, 2):
                return lambda X: iv.sqrt(base(X))
            if power == sp.Rational(-1, 2):
                return lambda X: 1 / iv.sqrt(base(X))
            exponent = build(power)
            return lambda X: iv.exp(exponent(X) * iv.log(base(X)))
        unary = {sp.exp: iv.exp, sp.log: iv.log, sp.sin: iv.sin, sp.cos: iv.cos}
        if e.func in unary:
            fn, arg = unary[e.func], build(e.args[0])
            return lambda X: fn(arg(X))
        if isinstance(e, sp.Piecewise):
            branches = [(build(v), c) for v, c in e.args]
            tests = [None if c is sp.true else (build(c.lhs - c.rhs), type(c)) for _, c in branches]

            def piecewise(X):
                hull = None
                for (value, _), test in zip(branches, tests):
                    if test is None:
                        decided = True
                    else:
                        d, kind = test
                        gap = d(X)
                        if kind in (sp.LessThan, sp.StrictLessThan):
                            decided = True if gap.b < 0 or (kind is sp.LessThan and gap.b <= 0) else \
                                (False if gap.a > 0 else None)
                        else:
                            decided = True if gap.a > 0 else (False if gap.b < 0 else None)
                    if decided is False:
                        continue
                    v = value(X)
                    hull = v if hull is None else iv.mpf([min(hull.a, v.a), max(hull.b, v.b)])
                    if decided:
                        return hull
                return hull
            return piecewise
        raise NotImplementedError(f"no interval extension for {e.func}")

    return build(sp.sympify(expr))


def critical_system(q):
    """F over (x, θ) — or the Lagrange-augmented system on a manifold — and its Jacobian."""
    z = list(q.coordinates)
    F = list(q.f + q.g * q.kappa) + list(q.varpi)
    if q.manifold:
        lam = sp.symbols(f"lambda0:{len(q.manifold)}", real=True)
        n = len(q.x)
        for e, l in zip(q.manifold, lam):
            for i in range(n):
                F[i] += sp.diff(e, q.x[i]) * l
        F += list(q.manifold)
        z += list(lam)
    F = sp.Matrix(F)
    return z, F, F.jacobian(sp.Matrix(z))


SPLIT = 0.5 + 1 / (20 * math.pi)
"""Where the naive search splits a side (≈ 0.516 of the way): at the midpoint, zeros at round
coordinates (0, 1, 3/2) sit on a face of every box holding them and Krawczyk never proves them."""


def naive_zeros(q, max_boxes, seconds):
    """Bisection + natural extension + Krawczyk on mpmath.iv over the search box."""
    z, F, J = critical_system(q)
    Ff = [iv_function(e, z) for e in F]
    Jf = [[iv_function(J[i, j], z) for j in range(J.cols)] for i in range(J.rows)]
    hs = [iv_function(h, z) for h in q.domain]
    lo, hi = (np.array(b, dtype=float) for b in q.search_box)
    mask = q.periodic_mask
    lo[mask], hi[mask] = -math.pi + 0.1, math.pi + 0.1
    extra = len(z) - len(lo)
    lo, hi = np.concatenate([lo, -np.ones(extra)]), np.concatenate([hi, np.ones(extra)])
    d = len(z)
    stack = [[iv.mpf([a, b]) for a, b in zip(lo, hi)]]
    zeros, undecided, boxes = [], 0, 0
    start = time.process_time()
    stopped = "complete"
    while stack:
        if boxes >= max_boxes or time.process_time() - start > seconds:
            stopped = "box cap" if boxes >= max_boxes else "CPU cap"
            undecided += len(stack)
            break
        X = stack.pop()
        boxes += 1
        try:
            if any(h(X).b < 0 for h in hs):        # outside 𝒳
                continue
            values = [f(X) for f in Ff]
            if any(v.a > 0 or v.b < 0 for v in values):   # zero excluded
                continue
            K = krawczyk(Ff, Jf, X, d)
        except (ValueError, ZeroDivisionError, np.linalg.LinAlgError):
            K = None                                  # log of a negative, a singular midpoint: split
        if K is not None:
            if all(k.a > x.a and k.b < x.b for k, x in zip(K, X)):
                zeros.append(X)
                continue
            if any(k.b < x.a or k.a > x.b for k, x in zip(K, X)):
                continue
            X = [iv.mpf([max(k.a, x.a), min(k.b, x.b)]) for k, x in zip(K, X)]
        widths = [float(x.delta) for x in X]
        i = int(np.argmax(widths))
        if widths[i] < 1e-9 * (1 + max(abs(float(X[i].a)), abs(float(X[i].b)))):
            undecided += 1
            continue
        m = X[i].a + SPLIT * X[i].delta
        stack += [X[:i] + [iv.mpf([X[i].a, m])] + X[i + 1:], X[:i] + [iv.mpf([m, X[i].b])] + X[i + 1:]]
    return {"boxes": boxes, "zeros": len(zeros), "undecided": undecided, "stopped": stopped,
            "seconds": time.process_time() - start}


def krawczyk(Ff, Jf, X, d):
    """K(X) = m − Y F(m) + (I − Y F′(X))(X − m), Y the inverse of F′ at m (floats)."""
    m = [x.mid for x in X]
    M = [iv.mpf(v) for v in m]
    Fm = [f(M) for f in Ff]
    JX = [[j(X) for j in row] for row in Jf]
    Y = np.linalg.inv(np.array([[float(v.mid) for v in row] for row in [[j(M) for j in r] for r in Jf]]))
    K = []
    for i in range(d):
        acc = M[i]
        for k in range(d):
            acc -= float(Y[i, k]) * Fm[k]
        for j in range(d):
            c = (1 if i == j else 0) - sum(float(Y[i, k]) * JX[k][j] for k in range(d))
            acc += c * (X[j] - M[j])
        K.append(acc)
    return K


def our_zeros(q, max_boxes):
    effort = named_budget("standard")
    original = critical.engine_budget
    critical.engine_budget = lambda b, fraction=1.0, boxes=None: PavingBudget(max_boxes=max_boxes, seconds=math.inf)
    try:
        start = time.process_time()
        zeros = critical._zeros_in_box(q, effort)
        s = zeros.summary()
        return {"boxes": s["boxes_evaluated"], "zeros": s["zeros_enclosed"], "undecided": s["boxes_undecided"],
                "stopped": s.get("stopped", "complete"), "seconds": time.process_time() - start}
    except Exception as error:  # noqa: BLE001 — "not applicable" (dimension, compilation) is reported
        return {"error": f"{type(error).__name__}: {str(error)[:80]}"}
    finally:
        critical.engine_budget = original


def rates(row):
    if "error" in row:
        return f"{'n/a: ' + row['error']:>80}"
    per_s = row["boxes"] / max(row["seconds"], 1e-9)
    per_zero = f"{row['boxes'] / row['zeros']:8.0f}" if row["zeros"] and not row["undecided"] else "       —"
    return (f"boxes {row['boxes']:7d}  zeros {row['zeros']:2d}  undecided {row['undecided']:5d}  "
            f"{row['stopped']:9}  CPU {row['seconds']:7.2f} s  {per_s:8.0f} boxes/s  {per_zero} boxes/decided zero")


def print_psi(names, max_boxes, seconds):
    print(f"\n## Ψ over the search box: our engine vs naive mpmath.iv B&B (box cap {max_boxes})\n")
    for name in names:
        design = zoo.ZOO[name]()
        q = design.quadruple
        print(f"{name} (n+r = {len(q.coordinates)}, {len(design.critical)} zeros)")
        print("  ours   " + rates(our_zeros(q, max_boxes)), flush=True)
        print("  naive  " + rates(naive_zeros(q, max_boxes, seconds)), flush=True)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--budget", default="standard")
    parser.add_argument("--part", choices=("verify", "psi", "both"), default="both")
    parser.add_argument("--boxes", type=int, default=20000)
    parser.add_argument("--naive-seconds", type=float, default=120.0)
    parser.add_argument("names", nargs="*")
    args = parser.parse_args()
    names = args.names or list(zoo.ZOO)
    if args.part in ("verify", "both"):
        print_verify(names, named_budget(args.budget))
    if args.part in ("psi", "both"):
        print_psi(names, args.boxes, args.naive_seconds)


if __name__ == "__main__":
    main()
