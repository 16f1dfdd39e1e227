"""What every re-check shares: the kinds of evidence, a claim and its steps, the readers of a
certificate's stored values (a malformed one is a user error: ParameterError, exit 2), the
enclosures in mpmath.iv, exact rational arithmetic, and the steps several claims take — the
stored paving's leaves, the compactified exterior re-run, an identity re-derived exactly or
spot-checked, the design's own argument re-run."""

from __future__ import annotations

import dataclasses
import re

import numpy as np

from ..errors import ParameterError

PROOF, SPOT, RERUN, RERUN_OTHER, CONSISTENCY, INTEGRITY = (
    "proof", "spot check", "re-run, same evaluator", "re-run, other evaluator", "consistency", "integrity")
IV, EXACT, SAME, FLOAT, SHA, BOOK = ("mpmath.iv", "sympy, exact rationals",
                                     "the design's own argument (arb)", "floating point", "sha256",
                                     "the certificate's records")
BOX_RADIUS = 1e-7
"""The box around a stored critical point z is z ± BOX_RADIUS·(1 + |z|)."""
FOUND_AUTOMATICALLY = "found automatically"
"""How C3's ``certificate`` detail begins when the dissipation certificate was fitted (F = M∇V)."""
PAVE_SECONDS = 120.0
"""A paving the certificate does not store is paved again in mpmath.iv for at most this long."""
RERUN_SLOWDOWN = 20.0
"""mpmath.iv's time per box over arb's is 10–15×: an exterior re-run may take 20× the stored time."""
SPOT_BOXES, SPOT_FAR = 160, 40
"""Random small boxes of a spot check: in the search box, and far out along rays."""
SPOT_RADIUS = 1e-9
REL = 1e-9
"""A stored float and a recomputed enclosure agree when the float is within REL·(1 + |value|)
of it (the float was evaluated at a rounded point, the enclosure holds the exact value)."""


@dataclasses.dataclass
class Step:
    """One piece of evidence for a claim."""

    kind: str
    evaluator: str
    ok: bool
    text: str

    def to_json(self):
        return dataclasses.asdict(self)


@dataclasses.dataclass
class ClaimRecheck:
    """A proved claim (quadruple, condition) and the steps that re-checked it."""

    quadruple: str
    condition: str
    steps: list = dataclasses.field(default_factory=list)
    details: dict = dataclasses.field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return bool(self.steps) and all(s.ok for s in self.steps)

    @property
    def label(self) -> str:
        return f"{self.quadruple} {self.condition}" if self.quadruple else self.condition

    @property
    def kinds(self) -> list:
        return list(dict.fromkeys(s.kind for s in self.steps))

    def add(self, kind, evaluator, ok, text):
        self.steps.append(Step(kind, evaluator, bool(ok), text))
        return bool(ok)

    def failure(self) -> str:
        failed = [s.text for s in self.steps if not s.ok]
        return "; ".join(failed) if failed else "nothing re-checked it"

    def to_json(self):
        return {"quadruple": self.quadruple, "condition": self.condition, "ok": self.ok,
                "kinds": self.kinds, "steps": [s.to_json() for s in self.steps],
                "details": self.details}


class Session:
    """What the claims of one re-check share: the certificate read (a
    :class:`~synverify.certificate.Certificate`, None for a claim re-checked on its own), the
    claims re-checked so far (a construction's read its base's), the Krawczyk boxes proved
    around stored points, the verification's seed and budget."""

    def __init__(self, certificate=None):
        from ..search.budget import BUDGETS

        self.certificate = certificate
        self.done = {}     # (quadruple name, condition) → ClaimRecheck
        self.zeros = {}    # (quadruple name, point bytes) → critical.Zero
        seed = None if certificate is None else certificate.seed
        self.seed = seed if isinstance(seed, int) and not isinstance(seed, bool) and seed >= 0 else 0
        budget = None if certificate is None else certificate.budget
        self.budget = BUDGETS.get(budget, BUDGETS["standard"]) if isinstance(budget, str) else BUDGETS["standard"]

    def results(self, name):
        """The stored results of quadruple ``name`` ({condition: CheckResult}), None if absent."""
        return None if self.certificate is None else self.certificate.results.get(name)

    def definite(self, name) -> bool:
        """This quadruple's C3 certificate re-checked, with Q ≺ 0."""
        c3 = self.done.get((name, "C3"))
        return bool(c3 is not None and c3.ok and c3.details.get("definite"))

    def base_claim_ok(self, q, condition):
        """The re-check of the base quadruple's ``condition`` (None if it was not re-checked)."""
        if q.base is None:
            return None
        done = self.done.get((q.base.name, condition))
        return None if done is None else done.ok

    def depends(self, claim, name, condition, what):
        done = self.done.get((name, condition))
        if done is None:
            return claim.add(CONSISTENCY, BOOK, False, f"rests on {what}, which the certificate does "
                             "not record as proved")
        return claim.add(CONSISTENCY, BOOK, done.ok, f"rests on {what}: "
                         + ("re-checked above" if done.ok else "its re-check FAILED"))

    def exterior_budget(self, stored=None):
        """The exterior re-runs' budget: the verification's boxes, and time only as a safety
        cap — PAVE_SECONDS, or RERUN_SLOWDOWN × the seconds the ``stored`` summary says the
        verification took (mpmath.iv is the slower evaluator: a re-run must not fail on time)."""
        from ..certificate import ExteriorRecord
        from ..proof.paving import PavingBudget

        took = ExteriorRecord.from_json(stored, "the exterior").seconds if isinstance(stored, dict) else 0.0
        return PavingBudget(max_boxes=self.budget.proof_boxes,
                            seconds=max(PAVE_SECONDS, RERUN_SLOWDOWN * took))


# ---------------------------------------------------------------------------------------------
# Reading the certificate: a malformed one is a user error (ParameterError, exit 2)

def error(key, rule, value=None):
    return ParameterError(f"certificate.{key}", rule, value)


def table(value, key):
    if not isinstance(value, dict):
        raise error(key, "must be a table (JSON object)", value)
    return value


def number(value, key, *, optional=False):
    """A stored number as a float (None stays None when ``optional``)."""
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise error(key, "must be a number", value)
    return float(value)


def point(q, value, key):
    """A stored point {coordinate: value} as an array in q's coordinate order."""
    value = table(value, key)
    names = [str(c) for c in q.coordinates]
    missing = [n for n in names if n not in value]
    if missing:
        raise error(key, f"must give every coordinate of the {q.name} quadruple "
                    f"({', '.join(names)}); missing {', '.join(missing)}", value)
    return np.array([number(value[n], f"{key}.{n}") for n in names])


def pair(value, key):
    if not isinstance(value, list) or len(value) != 2:
        raise error(key, "must be an enclosure [lower, upper]", value)
    return number(value[0], f"{key}[0]"), number(value[1], f"{key}[1]")


def floats(value, size, key):
    if not isinstance(value, list) or len(value) != size:
        raise error(key, f"must list {size} numbers", value)
    return [number(v, f"{key}[{k}]") for k, v in enumerate(value)]


# ---------------------------------------------------------------------------------------------
# Interval helpers (mpmath.iv) and texts

def iv():
    from ..proof.forms import MPMATH_IV

    return MPMATH_IV


def exterior_evaluator():
    """The compactified exterior's re-run evaluator: crival (the verification's is arb), which
    hands the regions that must carry infinite endpoints to mpmath.iv (the verification's are
    crival's unbounded division there)."""
    from ..proof.batch import CRIVAL

    return CRIVAL


def bounds(value):
    ev = iv()
    return ev.lower(value), ev.upper(value)


def show(lo, hi, digits=15):
    return f"[{lo:.{digits}g}, {hi:.{digits}g}]"


def show_box(lo, hi):
    return "[" + ", ".join(f"{a:.6g}…{b:.6g}" for a, b in zip(lo, hi)) + "]"


def near(x, lo, hi):
    """The float x agrees with the enclosure [lo, hi]: inside it, up to REL·(1 + |x|)."""
    tol = REL * (1 + abs(x))
    return lo - tol <= x <= hi + tol


def overlap(stored, lo, hi):
    """A stored enclosure [a, b] (floats rounded from arb) overlaps [lo, hi]: both contain the
    exact value, so disjoint intervals mean one of them is wrong."""
    a, b = stored
    slack = 4 * np.finfo(float).eps * (1 + max(abs(a), abs(b)))
    return a - slack <= hi and lo <= b + slack


def agrees(stored, value):
    if hasattr(value, "lower") and hasattr(value, "upper"):
        lo, hi = float(value.lower()), float(value.upper())
        return near(float(stored), lo, hi)
    try:
        value = float(value)
    except (TypeError, ValueError):
        return True
    return abs(float(stored) - value) <= 1e-12 * (1 + abs(value))


def value_text(value):
    if hasattr(value, "str"):
        return value.str(12)
    return repr(value)


def stored_against(claim, checks, what, detail):
    """One proof step: every stored number of ``checks`` ((agrees, text) pairs) against the
    recomputed enclosure(s) — ``what`` when all agree, ``detail`` (the enclosures) when not."""
    if not checks:
        return
    bad = [text for good, text in checks if not good]
    if bad:
        claim.add(PROOF, IV, False, "stored " + ", ".join(bad) + agree(bad, "disagree") + f" with {detail}")
    else:
        claim.add(PROOF, IV, True, "stored " + ", ".join(t for _, t in checks) + agree(checks) + f" with {what}")


def agree(items, verb="agree"):
    return f" {verb}s" if len(items) == 1 else f" {verb}"


def quote(text, limit=160):
    text = str(text)
    return "“" + (text if len(text) <= limit else text[: limit - 1] + "…") + "”"


def named(q, z):
    return "(" + ", ".join(f"{c}={v:.10g}" for c, v in zip(q.coordinates, np.asarray(z, float))) + ")"


def nearest_copy(q, Z, centre):
    """The points Z moved by multiples of 2π along q's periodic coordinates to their copies
    nearest ``centre``: the same points of 𝒳 × ℝʳ, so a zero on the seam φ = ±π, enclosed at
    either end of the period, is one stored point (however the certificate wrote its φ)."""
    Z = np.array(Z, float)
    mask = q.periodic_mask
    Z[..., mask] -= 2 * np.pi * np.round((Z[..., mask] - centre[mask]) / (2 * np.pi))
    return Z


# ---------------------------------------------------------------------------------------------
# Exact rational arithmetic

def rational(matrix, parameters):
    """``matrix`` with every parameter and every float as the exact rational of its decimal."""
    import sympy as sp

    from ..model.identity import as_written

    values = {p: as_written(v) for p, v in parameters.items()}
    out = sp.Matrix(matrix).xreplace(values)
    return out.applyfunc(lambda e: sp.nsimplify(e.xreplace({f: as_written(f) for f in e.atoms(sp.Float)})))


def exactly_zero(expr) -> bool:
    """Is ``expr`` identically 0? Each Piecewise made an opaque symbol (an identity in it holds
    for every branch), then 0 after expanding, or after bringing the expansion over one
    denominator — first as it stands, then with sin, cos, tan, sinh, cosh, tanh, atan written
    through exp and log (sin² + cos² = 1 becomes exp(iθ)·exp(−iθ) = 1). Each step is an
    identity, so True is a proof; False proves nothing. Independent of the verification's
    reduction modulo sin² + cos² − 1 (:func:`~synverify.model.identity.reduces_to_zero`)."""
    import sympy as sp

    expr = sp.sympify(expr)
    expr = expr.xreplace({a: sp.Dummy("piece") for a in expr.atoms(sp.Piecewise)})
    for form in (expr, expr.rewrite(sp.exp)):
        expanded = sp.expand(form)
        if expanded == 0 or sp.cancel(sp.together(expanded)) == 0:
            return True
    return False


def identity_exact(q, claim, what, lhs, rhs):
    """``lhs ≡ rhs`` re-derived exactly (:func:`exactly_zero` of each residual, every
    parameter and float an exact rational): a proof, or a failed step — never sampled, since
    a residual that is not 0 only on a small set (a narrow bump) escapes any sample."""
    import sympy as sp

    residuals = rational(sp.Matrix([sp.sympify(a) - sp.sympify(b) for a, b in zip(lhs, rhs)]), q.parameters)
    undecided = [i for i, r in enumerate(residuals) if not exactly_zero(r)]
    claim.add(PROOF, EXACT, not undecided, f"{what}: the residual is 0 exactly (sympy: the parameters "
              "as exact rationals, expanded, sin, cos, … written through exp, over one denominator)"
              if not undecided else f"{what} is not re-derived: sympy does not reduce the residual"
              + (f" (component {undecided[0]})" if len(lhs) > 1 else "") + " to 0 with the parameters "
              "as exact rationals, so the identity is not proved for the rebuilt design")


def identity_spot_check(s, q, claim, what, lhs, rhs):
    """Both sides of an identity enclosed in mpmath.iv on random small boxes of 𝒳 (in the
    search box and far out along rays): the enclosures must overlap on every box."""
    from ..proof.engine import interval_forms
    from ..proof.forms import IntervalForm

    ev = iv()
    cq = q.compiled()
    form = IntervalForm(list(lhs) + list(rhs), q.coordinates, q.parameters, ev)
    where = interval_forms(q, ev).where
    rng = np.random.default_rng(s.seed)
    lo, hi = (np.asarray(b, float) for b in q.search_box)
    periodic = np.array([c in set(q.periodic) for c in q.coordinates])
    centre, half = (lo + hi) / 2, (hi - lo) / 2
    evaluated, far_boxes, undecided, disagree, tries = 0, 0, 0, [], 0
    wanted = SPOT_BOXES + SPOT_FAR
    while evaluated + undecided < wanted and tries < 20 * wanted:
        tries += 1
        z = centre + half * rng.uniform(-1, 1, len(lo))
        far = far_boxes < SPOT_FAR and tries % (wanted // SPOT_FAR) == 0
        if far:  # far out along a ray (the angles stay in their period)
            u = rng.normal(size=len(lo))
            z = np.where(periodic, z, centre + np.abs(half).max() * 10.0 ** rng.uniform(1, 6) * u
                         / np.linalg.norm(u))
        if q.manifold:  # onto {e = 0}: a box around the projected point meets 𝒳
            z = cq.project(z[None])[0]
        with np.errstate(all="ignore"):
            if not (np.all(np.isfinite(z)) and cq.in_domain(z[None])[0]):
                continue
        r = SPOT_RADIUS * (1 + np.abs(z))
        box = ev.box(z - r, z + r)
        if where(box) == "out":  # a box that meets 𝒳 holds a point where the identity holds
            continue
        values = [bounds(v) for v in form(box)]
        if not all(np.isfinite(v).all() for v in values):
            undecided += 1
            continue
        evaluated += 1
        far_boxes += far
        m = len(lhs)
        for i in range(m):
            (a, b), (c, d) = values[i], values[m + i]
            if b < c or d < a:
                disagree.append((z, i, (a, b), (c, d)))
    claim.details.setdefault("spot_checks", {})[what] = {"boxes": evaluated, "not_finite": undecided,
                                                         "disagree": len(disagree)}
    if disagree:
        z, i, left, right = disagree[0]
        claim.add(SPOT, IV, False, f"{what} fails: on {len(disagree)} of {evaluated} random boxes the "
                  f"two sides' enclosures are disjoint, e.g. at {named(q, z)}"
                  + (f" (component {i})" if len(lhs) > 1 else "")
                  + f": {show(*left)} vs {show(*right)}")
    elif evaluated == 0:
        claim.add(SPOT, IV, False, f"{what}: no random box of 𝒳 gave finite enclosures of both sides")
    else:
        claim.add(SPOT, IV, True, f"{what}: both sides' enclosures overlap on {evaluated} random boxes "
                  f"of radius {SPOT_RADIUS:g}(1 + |z|) ({far_boxes} of them "
                  + ("started far out along rays, then projected onto 𝒳)" if q.manifold else
                     "far out along rays, up to 10⁶× the search box)")
                  + (f"; {undecided} box(es) not finite, skipped" if undecided else ""))


# ---------------------------------------------------------------------------------------------
# The interval engine's records: a stored paving's leaves, the compactified exterior

def leaf_evaluators(record):
    """The arithmetics in which the leaves of a stored paving (a PavingRecord) are verified
    again, in order, never the verification's: after crival, arb (box by box, about 17× faster
    than mpmath.iv, but its midpoint–radius balls are wider on wide boxes) and then mpmath.iv on
    the leaves arb does not prove; after arb, or for a record that names no evaluator, mpmath.iv alone."""
    from ..proof.forms import ARB

    crival = record.evaluator is not None and record.evaluator.startswith("crival")
    return (ARB, iv()) if crival else (iv(),)


def paved(s, q, record, key, claim, what, forms_in, *, strict, covered=None, margin=None, in_region=None):
    """The stored paving of the search box for ``what``: every leaf of its tree verified (proof)
    in one of :func:`leaf_evaluators` of ``record``, or, with no tree stored, the paving run
    again in mpmath.iv. ``forms_in(evaluator)`` gives (form, where, factored) in an arithmetic:
    ``factored(a, b)`` verifies a leaf ``F`` (a second enclosure proved it; None without)."""
    from ..certificate import PavingRecord
    from ..proof.paving import leaf_failure, leaves_of_tree

    record = PavingRecord.from_json(table(record, key), key)
    evaluators = leaf_evaluators(record)
    arithmetics = [(ev, *forms_in(ev)) for ev in evaluators]
    if record.preorder is None:
        pave_again(s, q, claim, what, *arithmetics[-1][:3], strict=strict, covered=covered, margin=margin,
                   in_region=in_region)
        return
    lo, hi = (np.asarray(b, float) for b in q.search_box)
    if record.root is None or record.root != (lo.tolist(), hi.tolist()):
        claim.add(CONSISTENCY, BOOK, False, f"{key}.tree.root is not the rebuilt design's search box "
                  f"{show_box(lo, hi)}")
        return
    counts, volume, split = dict.fromkeys("POCF", 0), 0.0, [0, 0]
    labels = [ev.name.split()[0] for ev in evaluators]
    used = dict.fromkeys(labels, 0)
    scale = np.where(hi > lo, hi - lo, 1.0)

    def check_in(ev, form, where, factored):
        return lambda c, a, b: leaf_failure(c, a, b, form, where, strict=strict, evaluator=ev,
                                            covered=covered, factored=factored)
    checks = [check_in(*arithmetic) for arithmetic in arithmetics]
    try:
        for index, (code, a, b) in enumerate(leaves_of_tree(record.preorder, lo, hi)):
            for label, check in zip(labels, checks):
                failure = check(code, a, b)
                if not failure:
                    break
            if failure and code in "PF":
                pieces = _proved_in_pieces(checks[-1], a, b, scale)
                if pieces:
                    failure, split = "", [split[0] + 1, split[1] + pieces]
            if failure:
                claim.add(PROOF, labels[-1], False, f"{what}: leaf {index} {show_box(a, b)} of {key}.tree "
                          f"({code}): {failure}" + (f"; nor on its {LEAF_PIECES} pieces" if code in "PF" else ""))
                return
            used[label] += 1
            counts[code] += 1
            volume += float(np.prod(b - a)) if code in "PF" else 0.0
    except ValueError as err:
        claim.add(PROOF, BOOK, False, f"{key}.tree.preorder: {err}")
        return
    leaves = sum(counts.values())
    where_verified = (labels[0] if len(labels) == 1 else
                      f"{labels[0]} ({used[labels[0]]}) or, where its enclosure is too wide, in "
                      f"{labels[1]} ({used[labels[1]]})")
    claim.add(PROOF, ", ".join(label for label in labels if used[label]), True,
              f"{what}: all {leaves} leaves of the stored paving verified in {where_verified}: "
              f"{counts['P']} proved on the whole box"
              + (f", {counts['F']} by the second enclosure" if counts["F"] else "")
              + f", {counts['O']} outside the region"
              + (f", {counts['C']} inside a verified local box" if covered is not None else "")
              + (f"; {split[0]} of them, whose enclosure over the whole leaf is wider in {labels[-1]} "
                 f"than in the verification's arithmetic, on {split[1]} pieces" if split[0] else "")
              + "; the leaves are the halvings of the search box, so they cover it")
    boxes, stored_volume = record.boxes, record.proved_volume
    same = (boxes.get("proved") == counts["P"] + counts["F"] and boxes.get("outside") == counts["O"]
            and isinstance(stored_volume, (int, float))
            and abs(stored_volume - volume) <= 1e-9 * (1 + abs(volume)))
    claim.add(CONSISTENCY, BOOK, same, f"the stored counts and proved volume ({stored_volume}) "
              f"agree with the tree's" if same else f"{key}: the stored counts {boxes} and proved "
              f"volume {stored_volume} disagree with the tree's ({counts}, volume {volume:.12g})")


LEAF_PIECES = 64
"""Pieces a proved leaf may be cut into where the recheck's enclosure over the whole leaf does not
prove it (the verification's arithmetic, crival, is tight to the last bit; arb and mpmath.iv
may be wider): each piece proved proves the leaf, which they cover."""


def _proved_in_pieces(check, a, b, scale) -> int:
    """The number of pieces (halvings of the leaf [a, b] along its widest side, at most
    :data:`LEAF_PIECES`) on each of which ``check(code, lo, hi)`` passes for ``P`` or ``F``,
    or 0 if some piece passes neither within that many."""
    from ..proof.paving import widest

    waiting, done = [(a, b)], 0
    while waiting:
        lo, hi = waiting.pop()
        if not check("P", lo, hi) or not check("F", lo, hi):
            done += 1
            continue
        if done + len(waiting) + 2 > LEAF_PIECES:
            return 0
        k = widest(lo, hi, scale)
        cut = 0.5 * (lo[k] + hi[k])
        upper_lo, lower_hi = lo.copy(), hi.copy()
        upper_lo[k], lower_hi[k] = cut, cut
        waiting += [(lo, lower_hi), (upper_lo, hi)]
    return done


def pave_again(s, q, claim, what, evaluator, form, where, *, strict, covered, margin, in_region):
    """No stored tree: pave the search box again in ``evaluator`` (``form``'s and ``where``'s)."""
    from ..proof.paving import PavingBudget, pave

    cq = q.compiled()
    lo, hi = q.search_box
    paving = pave(form, lo, hi, where=where, margin=margin, strict=strict, covered=covered,
                  in_region=cq.in_domain if in_region is None else in_region, evaluator=evaluator,
                  budget=PavingBudget(max_boxes=s.budget.proof_boxes, seconds=PAVE_SECONDS))
    boxes = paving.summary()["boxes"]
    label = evaluator.name.split()[0]
    claim.add(RERUN_OTHER, label, paving.status == "proved", f"{what}: the certificate stores no paving "
              f"tree; paved again in {label}: {paving.status} ({boxes['proved']} boxes proved, "
              f"{boxes['undecided']} undecided, {boxes['refuted']} refuted"
              + (f"; {paving.stopped}" if paving.stopped else "") + ")")


def _libraries(evaluator):
    """(library of an exterior run's regions, library of those needing infinite endpoints) from
    its summary's ``evaluator`` text, e.g. "arb (python-flint) (crival, unbounded division, on 2
    regions needing infinite endpoints)" → ("arb", "crival"); one library for both without a twin."""
    main = evaluator.split()[0]
    twin = re.search(r"\((\S+?),? [^()]*regions needing infinite endpoints\)", evaluator)
    return main, twin.group(1) if twin else main


def exterior_kind(summary, rerun=None):
    """How an exterior re-run counts, from the stored ``summary`` of the verification's and the
    ``rerun`` (an ExteriorResult; None: mpmath.iv's): a second evaluator when every region ran
    in another library than in the verification (those needing infinite endpoints too), a
    re-run otherwise."""
    ran = str(summary.get("evaluator", IV)) if isinstance(summary, dict) else IV
    again = IV if rerun is None else rerun.summary()["evaluator"]
    (main, twin), (main_again, twin_again) = _libraries(ran), _libraries(again)
    if main != main_again and twin != twin_again:
        return RERUN_OTHER, again
    return RERUN, f"{again}, as in the verification" + ("" if main == main_again else
                                                        " on the regions needing infinite endpoints")


def exterior(s, q, claim, stored, key, *, growth):
    """The compactified exterior of V re-run on the rebuilt design (:func:`exterior_evaluator`)
    and compared with the stored summary; ``growth`` asks for C1's tᵏV ≥ α > 0 with k ≥ 1."""
    from ..proof.exterior import exterior_positive

    stored = table(stored, key)
    budget = s.exterior_budget(stored)
    run = ("recheck exterior of V", budget)   # C1's and C2's claims re-check one run
    if run not in q.cache:
        q.cache[run] = exterior_positive(q, q.V, q.compiled().V, budget, k_min=0, evaluator=exterior_evaluator())
    outside = q.cache[run]
    if growth and outside.status == "proved" and min(outside.k.values(), default=0) < 1:   # as C1 asks again
        outside = exterior_positive(q, q.V, q.compiled().V, budget, k_min=1, evaluator=exterior_evaluator())
    powers = list(outside.k.values())
    holds = outside.status == "proved" and (not growth or (powers and min(powers) >= 1
                                                           and outside.lower_bound > 0))
    summary = outside.summary()
    # a region's power is the least of the forms that decided its boxes, which depends on the
    # evaluator: the re-run must show the claim (growth: k ≥ 1), not the same powers
    differs = [f for f in ("status", "regions", "regions_proved") if stored.get(f) != summary[f]]
    text = (f"the compactified exterior, re-run: tᵏV {'≥ %.4g' % outside.lower_bound if growth else '> 0'}"
            f" on {outside.proved_regions} of {outside.regions} regions outside the search box"
            + (f" with k ≥ {min(powers)}" if growth and powers else "")
            + ("" if stored.get("scaling_powers") == summary["scaling_powers"] else
               " (regions' powers other than the stored ones: other boxes decided by other forms)"))
    claim.add(*exterior_kind(stored, outside), holds and not differs,
              text + ("" if not differs else f"; {key} differs in {', '.join(differs)}"))


# ---------------------------------------------------------------------------------------------
# The design's own argument (analytic, or Prop. 1/2's lifted), re-run

@dataclasses.dataclass(frozen=True)
class _Status:
    status: object


def rerun(s, q, name, condition, result, claim):
    """C1, C2, C3, T by the design's analytic argument or a construction's lifted one, run again
    on the rebuilt design (same evaluator): it must hold, read as stored, and give the stored
    numbers; a construction's C1 and C2 rest on its base's, re-checked above."""
    from ..certificate import Verdict
    from ..checks.context import Context
    from ..checks.lifted import argument_for

    argument = argument_for(q, condition)
    if argument is None:
        claim.add(RERUN, BOOK, False, f"not re-checked: the certificate proved it by "
                  f"{quote(result.method)}, and the rebuilt design attaches no analytic "
                  f"argument for {condition} that could be run again")
        return
    base_results = None
    if q.base is not None:
        stored = s.results(q.base.name) or {}
        base_results = {c: _Status(stored[c].status if c in stored and s.base_claim_ok(q, c)  # as stored, re-checked
                                   else Verdict.INCONCLUSIVE) for c in ("C1", "C2", "C3", "T")}
        if condition in ("C1", "C2"):
            s.depends(claim, q.base.name, condition, f"the base ({q.base.name}) quadruple's {condition}")
    proof = argument(q, Context(certificate=s.definite(name), base_results=base_results))
    if proof is None:
        claim.add(RERUN, SAME, False, "the analytic argument does not apply to the rebuilt design")
        return
    if not proof.holds:
        claim.add(RERUN, SAME, False, f"the analytic argument, re-run, does not hold: {proof.text}")
        return
    message = result.message
    same = not message or message == proof.text
    claim.add(RERUN, SAME, same, "the design's analytic argument, re-run, holds and reads as stored"
              if same else f"the argument, re-run, now reads {quote(proof.text)}; the certificate "
              f"says {quote(message)}")
    compared, bad = [], []
    for k, value in proof.values.items():
        stored_key = f"analytic_{k}"  # what the check stored of the argument's numbers
        theirs = result.details.get(stored_key)
        if isinstance(theirs, (int, float)) and not isinstance(theirs, bool):
            compared.append(stored_key)
            if not agrees(theirs, value):
                bad.append(f"{stored_key} = {theirs!r}, re-run gives {value_text(value)}")
        elif theirs is not None:
            bad.append(f"{stored_key} = {theirs!r} is not a number")
    bound = proof.values.get("normal_velocity_min")
    margin = result.margin
    if bound is not None and isinstance(margin, (int, float)) and hasattr(bound, "lower"):
        compared.append("margin")
        if not float(margin) >= float(bound.lower()) - REL * (1 + abs(float(margin))):
            bad.append(f"the searched minimum normal speed {margin:.12g} is below the argument's "
                       f"lower bound {value_text(bound)}")
    if compared:
        claim.add(RERUN, SAME, not bad, f"stored {', '.join(compared)}{agree(compared)} with the "
                  "re-run" if not bad else "; ".join(bad))
