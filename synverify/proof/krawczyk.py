"""Every zero of F in a box, enclosed: branch and bound with the Krawczyk operator.

For a box X with midpoint c and Y ≈ (mid 𝒟F(X))⁻¹ (floating point; any matrix is sound),
K(X) = c − Y F(c) + (I − Y 𝒟F(X))(X − c) in interval arithmetic. K(X) ⊂ int X proves that F
has exactly one zero in X (and it lies in K(X)); K(X) ∩ X = ∅, or an enclosure of some Fᵢ
on X that excludes 0 (natural, or centred Fᵢ(c) + 𝒟Fᵢ(X)(X − c)), proves that X has none.
Other boxes are contracted to X ∩ K(X) and split, the largest first (by its widest side
relative to the search box), so the budget reaches every part of the box before it goes deep anywhere. A box the
budget (boxes, halvings) leaves is *undecided*: a zero may hide there.

A box is split (off centre, :func:`split`) along the coordinate of the largest smear w_j · max_i Σ_k |Y_ik| |𝒟F(X)_kj|
(how much of the preconditioned system's width coordinate j carries), so a stiff coordinate is
halved before a soft one; a box partly outside the region where F's enclosure is not finite,
along the widest coordinate the region depends on (as :func:`~synverify.proof.paving.pave`).
"""

from __future__ import annotations

import dataclasses
import heapq
import itertools
import math
import time

import numpy as np

from ..progress import advance  # the boxes done, shown on a terminal only
from .forms import ARB
from .paving import PavingBudget, _with, volume_fraction, widest

__all__ = ["ZeroSearch", "enclose_zeros", "enclose_critical_zeros", "enclose_zero_near", "krawczyk_step",
           "PSI_WIDENING", "psi_quadruple", "psi_box_words"]

PSI_WIDENING = 2
"""How many times wider than the search box Ψ's Krawczyk branch and bound runs along each θ
coordinate that is not periodic (about the box's centre); the exterior argument starts there."""


def psi_quadruple(q):
    """q with the box of Ψ's interval engine (:data:`PSI_WIDENING`): just beyond the search box in
    θ the rows of F nearly vanish together (F₁ = F₂ = 0 for every θ on a curve of x, θ's own
    row small next to the box), where Krawczyk's preconditioned test excludes whole boxes that
    the compactified exterior, row by row, splits far finer — on the paper's hybrid quadruple
    the in-box search and the exterior take 9,085 + 42,602 boxes, 11.6 s, over the search box
    and 14,289 + 8,534 boxes, 4.9 s, over the widened one. A zero there is enclosed like any
    other. Periodic θ keeps its one period; q itself without θ. Kept in ``q.cache``."""
    if "psi_quadruple" not in q.cache:
        lo, hi = (np.array(b, float) for b in q.search_box)
        wide = _widened(q)
        if wide:
            centre, half = (lo + hi) / 2, (hi - lo) / 2
            lo[wide], hi[wide] = centre[wide] - PSI_WIDENING * half[wide], centre[wide] + PSI_WIDENING * half[wide]
        q.cache["psi_quadruple"] = (q if not wide else
                                    q.with_changes(search_box=(lo, hi), proofs=q.proofs, dissipation=q.dissipation))
    return q.cache["psi_quadruple"]


def _widened(q) -> list:
    """The coordinates Ψ's box widens: θ's, but not a periodic one."""
    return [j for j in range(q.n, q.n + q.r) if not q.periodic_mask[j]]


def psi_box_words(q) -> str:
    """Where Ψ's interval engine runs, in words: the search box, or it widened in θ."""
    wide = _widened(q)
    if not wide:
        return "the search box"
    lo, hi = psi_quadruple(q).search_box
    ranges = ", ".join(f"{q.coordinates[j]} ∈ [{lo[j]:.4g}, {hi[j]:.4g}]" for j in wide)
    return f"the search box widened {PSI_WIDENING}× in θ ({ranges})"


@dataclasses.dataclass
class ZeroSearch:
    """Enclosures (lo, hi) of the unique zero in each, excluded and undecided boxes."""

    enclosures: list = dataclasses.field(default_factory=list)
    undecided: list = dataclasses.field(default_factory=list)
    excluded: int = 0
    outside: int = 0
    boxes: int = 0
    seconds: float = 0.0
    stopped: str = ""
    root: tuple = ()          # the search box (lo, hi)
    arithmetic: str = "arb"   # the interval library that decided the boxes
    parts: list = dataclasses.field(default_factory=list)
    """For a :meth:`product`: each part's coordinates and summary."""
    share: float | None = None
    """The undecided share of the box searched, when that box had more coordinates than
    ``root`` (Lagrange multipliers): its undecided boxes, projected to ``root``, overlap, and
    their summed volume would count some of it twice (the summary's undecided volume is then this
    share of ``root``'s)."""

    @property
    def complete(self) -> bool:
        """True when every box ended enclosed, excluded or outside the region."""
        return not self.undecided

    @classmethod
    def product(cls, searches, indices, labels) -> "ZeroSearch":
        """The search of a system whose parts are independent (:func:`~synverify.model.separable.flow_parts`:
        part k's rows depend only on its coordinates ``indices[k]``): every combination of the parts'
        enclosures encloses a unique zero (the parts' zeros are unique in theirs), and an
        undecided box of one part, taken with the other parts' whole boxes, is undecided. Counts add
        up; the undecided share is that of the union, 1 − Π(1 − share of part k). ``labels``: the
        parts' coordinates, for the summary."""
        size = sum(map(len, indices))

        def joined(pieces):
            lo, hi = np.empty(size), np.empty(size)
            for (a, b), where in zip(pieces, indices):
                lo[list(where)], hi[list(where)] = a, b
            return lo, hi

        roots = [search.root for search in searches]
        undecided = [joined(roots[:k] + [box] + roots[k + 1:])
                     for k, search in enumerate(searches) for box in search.undecided]
        left = 1.0 - math.prod(1.0 - (volume_fraction(s.undecided, s.root) if s.share is None else s.share)
                               for s in searches)
        return cls(enclosures=[joined(pieces) for pieces in itertools.product(*(s.enclosures for s in searches))],
                   undecided=undecided, excluded=sum(s.excluded for s in searches),
                   outside=sum(s.outside for s in searches), boxes=sum(s.boxes for s in searches),
                   seconds=sum(s.seconds for s in searches),
                   stopped="; ".join(dict.fromkeys(s.stopped for s in searches if s.stopped)),
                   root=joined(roots), arithmetic=" and ".join(dict.fromkeys(s.arithmetic for s in searches)),
                   parts=[{"coordinates": label, **search.summary()} for label, search in zip(labels, searches)],
                   share=left if undecided else None)

    def summary(self) -> dict:
        undecided = (float(sum(np.prod(hi - lo) for lo, hi in self.undecided)) if self.share is None else
                     self.share * float(np.prod((self.root[1] - self.root[0])[self.root[1] > self.root[0]])))
        return {"zeros_enclosed": len(self.enclosures), "boxes_evaluated": self.boxes,
                "boxes_excluded": self.excluded, "boxes_outside": self.outside,
                "boxes_undecided": len(self.undecided), "undecided_volume": undecided,
                "undecided_fraction": volume_fraction(self.undecided, self.root) if self.share is None else self.share,
                "seconds": round(self.seconds, 3), "arithmetic": self.arithmetic,
                **({"stopped": self.stopped} if self.stopped else {}), **({"parts": self.parts} if self.parts else {})}


def _as_float_box(box, evaluator=ARB):
    lows = np.array([evaluator.lower(v) for v in box])
    highs = np.array([evaluator.upper(v) for v in box])
    return lows, highs


def _finite(evaluator, values):
    """Every interval of ``values`` finite (the evaluator's bounds are NaN where they are not)."""
    if evaluator is ARB:
        return all(v.is_finite() for v in values)
    return all(np.isfinite(evaluator.lower(v)) and np.isfinite(evaluator.upper(v)) for v in values)


def krawczyk_step(F, J, lo, hi, evaluator=ARB):
    """K(X) as float bounds (lo, hi), or None when it cannot be formed (singular, not finite).

    ``F`` and ``J`` are interval forms of ``evaluator`` (:data:`~synverify.proof.forms.ARB`, the
    default, or :data:`~synverify.proof.forms.MPMATH_IV`); every interval operation of K is
    that evaluator's, so the same step run in the other arithmetic is an independent check. A
    batch evaluator (:data:`~synverify.proof.batch.CRIVAL`) forms it as one box of a batch.
    """
    if evaluator.batch:
        status, K_lo, K_hi, _ = _krawczyk_batch(F, J, np.atleast_2d(lo), np.atleast_2d(hi), evaluator)
        return (K_lo[0], K_hi[0]) if status[0] == _FORMED else None
    return _krawczyk(F, J, lo, hi, evaluator)[0]


EXCLUDED = "excluded"
"""What :func:`_krawczyk` returns for K when a centred form already excludes a zero."""


def _objects(values, shape=None):
    """Intervals as a numpy object array (its @ and + run the evaluator's operations)."""
    out = np.empty(len(values), dtype=object)
    out[:] = list(values)
    return out if shape is None else out.reshape(shape)


def _krawczyk(F, J, lo, hi, evaluator=ARB, centred=False, X=None):
    """(K, smear). K is K(X) as float bounds, None when it cannot be formed, or (``centred``)
    :data:`EXCLUDED` when the centred form Fᵢ(c) + 𝒟Fᵢ(X)(X − c) of some component excludes 0
    (the mean value theorem: no zero in X). Y is the inverse of 𝒟F(X)'s midpoint matrix. The
    smear of coordinate j, (hi − lo)_j · max_i Σ_k |Y_ik| |𝒟F(X)_kj| in floating point, only
    picks a halving (None without Y). ``X``: the box's intervals, if already made."""
    d = len(lo)
    c = (lo + hi) / 2
    X, C = evaluator.box(lo, hi) if X is None else X, evaluator.box(c, c)
    FC, JX = F(C), J(X)
    if not _finite(evaluator, FC) or not _finite(evaluator, JX):
        return None, None
    FC, JX, C = _objects(FC), _objects(JX, (d, d)), _objects(C)
    delta = _objects(X) - C
    if centred and _excludes_zero(FC + JX @ delta, evaluator):
        return EXCLUDED, None
    low, high = (b.reshape(d, d) for b in _as_float_box(JX.ravel(), evaluator))
    Jm = low / 2 + high / 2
    try:
        Y = np.linalg.inv(Jm)
    except np.linalg.LinAlgError:
        return None, None
    if not np.all(np.isfinite(Y)) or np.abs(Jm).sum(axis=0).max() * np.abs(Y).sum(axis=0).max() > 1e14:
        return None, None   # the 1-norm condition number: Y is no preconditioner
    smear = (hi - lo) * (np.abs(Y) @ np.maximum(-low, high)).max(axis=0)
    Ya = _objects([evaluator.interval(y, y) for y in Y.ravel().tolist()], (d, d))
    M = -(Ya @ JX)
    for i in range(d):
        M[i, i] = M[i, i] + evaluator.interval(1.0, 1.0)
    return _as_float_box(C - Ya @ FC + M @ delta, evaluator), smear


def _excludes_zero(values, evaluator=ARB):
    if evaluator is ARB:
        return any(v.is_finite() and not v.contains(0) for v in values)
    return any(evaluator.lower(v) > 0 or evaluator.upper(v) < 0 for v in values)  # NaN: False


def enclose_critical_zeros(q, system, *, where, budget, evaluator, domain_axes, smooth, recipe=None):
    """Every zero of Ψ's critical system ``system`` = (G, 𝒟G, variables) in q's search box
    (:func:`enclose_zeros`): on a manifold the variables add Lagrange multipliers λ, searched in
    [−1, 1] (λ = 0 at every critical point: F is tangent there) with ``where`` judging the
    coordinates only, and the enclosures and undecided boxes are given back in the coordinates,
    keeping the enclosures whose λ may be 0. ``recipe`` builds (G, 𝒟G, where, smooth,
    evaluator) in another process (:class:`ZeroSystem`)."""
    G, jac_G, variables = system
    lo, hi = (np.asarray(b, float) for b in q.search_box)
    extra = len(variables) - len(lo)
    lo, hi = np.concatenate([lo, -np.ones(extra)]), np.concatenate([hi, np.ones(extra)])
    d = q.n + q.r
    if extra:
        where = _Leading(where, d)
        recipe = None if recipe is None else (_leading_parts, (recipe, d))
    zeros = enclose_zeros(G, jac_G, lo, hi, where=where, evaluator=evaluator, budget=budget,
                          domain_axes=domain_axes, smooth=smooth, recipe=recipe)
    if extra:
        zeros.share = volume_fraction(zeros.undecided, zeros.root)   # disjoint boxes, before projecting
        zeros.enclosures = [(a[:d], b[:d]) for a, b in zeros.enclosures
                            if np.all(a[d:] <= 0) and np.all(b[d:] >= 0)]
        zeros.undecided = [(a[:d], b[:d]) for a, b in zeros.undecided]
        zeros.root = (lo[:d], hi[:d])
    return zeros


class _Leading:
    """A region test of the first d variables (the coordinates, not the multipliers λ)."""

    def __init__(self, where, d):
        self.where, self.d = where, d

    def __call__(self, box):
        return self.where(box[: self.d])


def _leading_parts(recipe, d):
    fn, args = recipe
    F, J, where, smooth, evaluator = fn(*args)
    return F, J, _Leading(where, d), smooth, evaluator


@dataclasses.dataclass
class ZeroSystem:
    """What deciding a box of :func:`enclose_zeros` needs: F, 𝒟F, the region ``where``, the
    branch guard ``smooth``, the ``evaluator`` and the ``domain_axes``. ``recipe`` =
    (function, arguments), the function module-level and the arguments picklable, builds the
    first four again in another process: the system pickles as its recipe and compiles once
    per Dask worker (without one it is decided in this process only)."""

    F: object
    J: object
    where: object
    evaluator: object
    smooth: object = None
    domain_axes: object = None
    recipe: tuple | None = None

    def __reduce__(self):
        if self.recipe is None:
            raise TypeError("a ZeroSystem without a recipe is decided in the process that built it")
        return _rebuilt_system, (self.recipe, self.domain_axes)


def _rebuilt_system(recipe, domain_axes):
    """The system built again from its recipe (a Dask worker does this once per system:
    :func:`synverify.cluster._shared` keeps it by its pickled bytes)."""
    fn, args = recipe
    F, J, where, smooth, evaluator = fn(*args)
    return ZeroSystem(F, J, where, evaluator, smooth, domain_axes, recipe)


def _fates(system, task):
    """The fates of one task's boxes (rows of A, B), a work unit of :func:`enclose_zeros`, as
    arrays (a Dask worker sends them back; arrays pickle at memory speed, thousands of small
    tuples do not): each box's kind (:data:`KINDS`), its enclosure or contracted box (lo, hi;
    NaN when excluded or outside) and the coordinate to halve (−1 unless split)."""
    A, B, scale = task
    smooth = (lambda box: True) if system.smooth is None else system.smooth
    arguments = (system.F, system.J, A, B, system.where, system.evaluator, smooth, system.domain_axes, scale)
    if system.evaluator.batch:
        return _decide_batch(*arguments)
    fates = _decide_each(*arguments)
    kinds = np.array([KINDS.index(fate[0]) for fate in fates], np.int8)
    lo, hi, axis = np.full(A.shape, np.nan), np.full(A.shape, np.nan), np.full(len(A), -1)
    for row, fate in enumerate(fates):
        if len(fate) > 1:
            lo[row], hi[row] = fate[1], fate[2]
        if len(fate) > 3:
            axis[row] = fate[3]
    return kinds, lo, hi, axis


def enclose_zeros(F, J, lo, hi, *, where, budget=PavingBudget(), evaluator=ARB, domain_axes=None,
                  smooth=None, recipe=None):
    """All zeros of F (an IntervalForm of d expressions, J its d² Jacobian entries row by
    row) in the box [lo, hi] within the region ``where(intervals) -> in/out/partial``;
    F, J and ``where`` are of one ``evaluator`` (default :data:`~synverify.proof.forms.ARB`;
    a batch evaluator, :data:`~synverify.proof.batch.CRIVAL`, decides :data:`TASK` boxes per
    call); ``domain_axes`` masks the coordinates the region depends on.
    ``smooth(intervals)`` (a :class:`~synverify.proof.forms.BranchGuard` of F) says where F is
    one branch: elsewhere only the natural enclosure may exclude a box, since the Krawczyk
    operator and the centred form rest on the mean value theorem, which a jump between
    branches breaks.

    The boxes go in waves: the :data:`WAVE` × :data:`TASK` largest waiting boxes (the box
    budget's rest, if less), decided in tasks (:func:`_decided`) on the runner of
    :func:`synverify.cluster.current` (this process, or Dask workers when ``recipe`` says how
    to build the system there, :class:`ZeroSystem`; a cluster's tasks decide boxes a few levels
    ahead of the waves, :data:`LOOKAHEAD`), then their halves queued. A box's fate depends on
    the box alone and the waves on the fates alone, so the result is the same wherever the
    tasks run and whatever was decided ahead; a search the budget does not stop visits the same tree in any
    order, and its enclosures are merged in the order of their lower corners."""
    from .. import cluster

    start = time.perf_counter()
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    scale = np.where(hi > lo, hi - lo, 1.0)
    out = ZeroSearch(root=(lo, hi), arithmetic=evaluator.name.split()[0])
    system = ZeroSystem(F, J, where, evaluator, smooth, domain_axes, recipe)
    here, there = cluster.Runner(cluster.INPROCESS), cluster.current()
    there = there if recipe is not None else here
    # the largest box first — by its widest side relative to the search box (a box a contraction
    # made flat is no smaller for it), the oldest of equals — so the budget reaches every part
    # before it goes deep anywhere: the undecided volume falls as it grows
    queue, counter = [(-1.0, 0, lo, hi, 0)], 1
    deepest = budget.max_depth * len(lo)
    known = {}   # a box's bytes → its fate, from the tasks (a cluster's decide boxes ahead, _descend)
    while queue:
        out.stopped = budget.stop(out.boxes, start)
        if out.stopped:
            out.undecided.extend((a, b) for *_, a, b, _ in queue)
            break
        size = min(len(queue), WAVE * TASK, budget.max_boxes - out.boxes)
        taken = [heapq.heappop(queue) for _ in range(size)]
        wanted = [t for t in taken if _key(t[2], t[3]) not in known] if known else taken
        fates = _decided(system, wanted, scale, here, there, deepest, budget.max_boxes - out.boxes, known,
                         stop=lambda: bool(budget.stop(0, start)))   # the safety stop only
        if wanted is not taken:   # the rest decided ahead
            advance(size - len(wanted))
            given = iter(zip(*fates))
            fates = [np.array(column) for column in
                     zip(*(known.pop(_key(t[2], t[3])) if _key(t[2], t[3]) in known else next(given) for t in taken))]
        kinds, lows, highs, axes = fates
        out.boxes += int(np.count_nonzero(kinds >= 0))
        for (*_, a, b, depth), kind, low, high, k in zip(taken, kinds, lows, highs, axes):
            if kind < 0:                      # a task the safety stop left
                out.undecided.append((a, b))
            elif KINDS[kind] == OUTSIDE:
                out.outside += 1
            elif KINDS[kind] == EXCLUDED:
                out.excluded += 1
            elif KINDS[kind] == ENCLOSED:
                out.enclosures.append((low, high))
            else:
                if _unsplit(low, high, depth, deepest, scale):
                    out.undecided.append((low, high))
                    continue
                for c, e in split(low, high, int(k)):
                    heapq.heappush(queue, (-float(np.max((e - c) / scale)), counter, c, e, depth + 1))
                    counter += 1
        if np.any(kinds < 0):   # the safety stop ended the wave
            out.stopped = budget.stop(0, start)
            out.undecided.extend((a, b) for *_, a, b, _ in queue)
            break
    enclosures = sorted(out.enclosures, key=lambda e: (tuple(e[0]), tuple(e[1])))
    out.enclosures = _merge(F, J, _tightened(F, J, enclosures, evaluator), evaluator,
                            (lambda box: True) if smooth is None else smooth)
    out.seconds = time.perf_counter() - start
    return out


def _decided(system, wanted, scale, here, there, deepest, rest, ahead, stop):
    """The fates of the boxes ``wanted`` (queue entries) as arrays (:func:`_fates`; kind −1
    where the safety stop left a task undone), and, on a cluster, those of their descendants
    :data:`LOOKAHEAD` levels down (at most ``rest`` boxes, the budget's rest) put in ``ahead``
    by box (:func:`_key`). A wave is cut in tasks — here of :data:`TASK` boxes; on a cluster
    :data:`SHARES` per worker, so a wave of any size is shared and, the subtrees below the
    boxes differing in size, a free worker takes the next."""
    if there.distributed:
        runner, levels, workers = there, LOOKAHEAD, max(1, there.worker_count)
        chunk = max(1, min(TASK, -(-len(wanted) // (SHARES * workers))))
    else:
        runner, levels, chunk = here, 0, TASK
    tasks = []
    for i in range(0, len(wanted), chunk):
        part = wanted[i:i + chunk]
        cap = max(len(part), -(-rest * len(part) // len(wanted)))
        tasks.append((np.array([t[2] for t in part]), np.array([t[3] for t in part]), scale,
                      np.array([t[4] for t in part]), levels, cap, deepest))
    given = []
    for task, part in zip(tasks, runner.map(_descend, tasks, shared=system, progress=_advance(tasks), stop=stop)):
        n = len(task[0])
        if part is None:
            given.append(_left(n, len(scale)))
            continue
        given.append(tuple(column[:n] for column in part[2:]))
        for a, b, kind, low, high, k in zip(*(column[n:] for column in part)):
            ahead[_key(a, b)] = (kind, low, high, k)
    return [np.concatenate(column) for column in zip(*given)]


def _left(count, d):
    """The fates of a task the safety stop left undone: kind −1 (undecided) for its boxes."""
    return np.full(count, -1, np.int8), np.full((count, d), np.nan), np.full((count, d), np.nan), np.full(count, -1)


def _descend(system, task):
    """A task of :func:`enclose_zeros`: the fates of its boxes (:func:`_fates`) and then of
    their halves, ``levels`` levels down, at most ``cap`` boxes in all — work the search would
    ask for in its next waves (a box's fate is the box's alone, so deciding it early changes no
    result, only which waves need a round trip). Arrays of every box decided: A, B, kind, lo,
    hi, axis."""
    A, B, scale, depth, levels, cap, deepest = task
    found = []
    for level in range(levels + 1):
        fates = _fates(system, (A, B, scale))
        found.append((A, B, *fates))
        cap -= len(A)
        if level == levels or cap <= 0:
            break
        kinds, lo, hi, axis = fates
        halves = [(c, e, t + 1) for row in np.flatnonzero(kinds == KINDS.index(SPLIT_BOX))
                  if not _unsplit(lo[row], hi[row], t := depth[row], deepest, scale)
                  for c, e in split(lo[row], hi[row], int(axis[row]))][:cap]
        if not halves:
            break
        A, B, depth = (np.array(column) for column in zip(*halves))
    return tuple(np.concatenate(column) for column in zip(*found))


def _unsplit(a, b, depth, deepest, scale) -> bool:
    """A box to split that is left undecided instead: too deep, or too small to halve."""
    return depth >= deepest or bool(np.all(b - a <= 1e-12 * scale))


def _key(a, b) -> bytes:
    return a.tobytes() + b.tobytes()


def _advance(tasks):
    """The progress of a wave: each task's boxes counted as it is done."""
    sizes = [len(task[0]) for task in tasks]

    def progress(done, total, what):
        if done:
            advance(sizes[done - 1])
    return progress


TASK = 2048
"""Boxes of one task in this process (a batch evaluator decides them in one call per form):
enough that the per-call cost (tens of µs) is shared."""

WAVE = 64
"""A wave is WAVE × TASK boxes at most, decided before their halves are queued: the work one
wave offers a cluster. The wave, not the task, is what the result depends on."""

SHARES = 4
"""On a cluster a wave is cut in SHARES tasks per worker."""

LOOKAHEAD = 4
"""On a cluster a task decides its boxes and their halves this many levels down (up to 2⁴ × its
boxes, within the budget's rest): the next waves then need no round trip, and a narrow wave —
the first levels of the tree, its last ones — is shared with the others below it."""

OUTSIDE, ENCLOSED, SPLIT_BOX = "outside", "enclosed", "split"
"""The fates of a box (with :data:`EXCLUDED`): outside the region, no zero, one zero enclosed
(then its enclosure), or split (then the box, contracted, and the coordinate to halve)."""

KINDS = (OUTSIDE, EXCLUDED, ENCLOSED, SPLIT_BOX)
"""The fates by number, as :func:`_fates` sends them."""


def _decide_each(F, J, A, B, where, evaluator, smooth, domain_axes, scale):
    """The fates of the boxes (rows of A, B), one at a time (an evaluator of single intervals)."""
    return [_decide(F, J, a, b, where, evaluator, smooth, domain_axes, scale) for a, b in zip(A, B)]


def _decide(F, J, a, b, where, evaluator, smooth, domain_axes, scale):
    box = evaluator.box(a, b)
    region = where(box)
    if region == "out":
        return (OUTSIDE,)
    values = F(box)
    if _excludes_zero(values, evaluator):
        return (EXCLUDED,)
    K, smear = _krawczyk(F, J, a, b, evaluator, centred=True, X=box) if smooth(box) else (None, None)
    if K is EXCLUDED:
        return (EXCLUDED,)
    if K is not None:
        fate = _after_krawczyk(F, J, a, b, *K, evaluator, smooth)
        if fate[0] != SPLIT_BOX:
            return fate
        a, b = fate[1], fate[2]
    partial_undefined = domain_axes is not None and region == "partial" and not _finite(evaluator, values)
    return (SPLIT_BOX, a, b, _halving(a, b, scale, smear, domain_axes if partial_undefined else None))


def _after_krawczyk(F, J, a, b, k_lo, k_hi, evaluator, smooth):
    """A box's fate once K(X) = [k_lo, k_hi] is formed: excluded (K ∩ X = ∅), enclosed (K ⊂ int X,
    or the ε-inflated contraction holds K strictly) or split after contraction to X ∩ K."""
    if np.any(k_hi < a) or np.any(k_lo > b):
        return (EXCLUDED,)
    if np.all(k_lo > a) and np.all(k_hi < b):
        return (ENCLOSED, k_lo, k_hi)
    a, b = np.maximum(a, k_lo), np.minimum(b, k_hi)
    inflated = _inflate(F, J, a, b, evaluator, smooth)
    if inflated is not None:
        return (ENCLOSED, *inflated)
    return (SPLIT_BOX, a, b, None)


def _halving(a, b, scale, smear, domain_axes=None):
    """The coordinate to halve: along ``domain_axes`` (the box is partly outside the region where
    F's enclosure is not finite), else of the largest smear, else the widest."""
    if domain_axes is not None:
        return widest(a, b, scale, domain_axes)
    if smear is None or not np.all(np.isfinite(smear)):
        return widest(a, b, scale)
    return int(np.argmax(smear))


def _decide_batch(F, J, A, B, where, evaluator, smooth, domain_axes, scale):
    """The fates of the boxes (rows of A, B) from one call of each form over all of them (a
    batch evaluator): the tests of :func:`_decide`, in its order, each on every box at once;
    as the arrays of :func:`_fates` (the fate codes are :data:`KINDS`' indices)."""
    from .batch import bounds, finite_rows, take

    n = len(A)
    X = evaluator.box(A, B)
    region = np.broadcast_to(np.asarray(where(X)), (n,))
    f_lo, f_hi = bounds(F(X), n)
    fate = np.where(region == "out", 0, -1)    # KINDS' indices: 0 outside, 1 excluded, 2 enclosed, 3 split
    finite = np.isfinite(f_lo) & np.isfinite(f_hi)
    fate[(fate < 0) & np.any(finite & ((f_lo > 0) | (f_hi < 0)), axis=1)] = 1
    open_rows = np.flatnonzero(fate < 0)
    rows = open_rows[np.broadcast_to(np.asarray(smooth(take(X, open_rows, n)), bool), open_rows.shape)]
    status, K_lo, K_hi, smear = _krawczyk_batch(F, J, A[rows], B[rows], evaluator, centred=True)
    fate[rows[status == _CENTRED_EXCLUDES]] = 1
    formed, K_lo, K_hi, smear = rows[status == _FORMED], K_lo[status == _FORMED], K_hi[status == _FORMED], \
        smear[status == _FORMED]
    a, b = A[formed], B[formed]
    fate[formed[np.any((K_hi < a) | (K_lo > b), axis=1)]] = 1       # K ∩ X = ∅
    A, B = A.copy(), B.copy()
    A[formed], B[formed] = np.maximum(a, K_lo), np.minimum(b, K_hi)   # X ∩ K (only read where split)
    inside = np.all((K_lo > a) & (K_hi < b), axis=1)
    centre, radius = (A[formed] + B[formed]) / 2, (B[formed] - A[formed]) / 2
    small = np.all(radius <= 1e-3 * (1 + np.abs(centre)), axis=1)   # what _inflate may enclose
    halving = np.full(n, -1)
    good = np.all(np.isfinite(smear), axis=1)
    halving[formed[good]] = np.argmax(smear[good], axis=1)
    partial_undefined = ((region == "partial") & ~finite_rows(f_lo, f_hi) if domain_axes is not None
                         else np.zeros(n, bool))
    open_formed = fate[formed] < 0
    lo, hi = np.full(A.shape, np.nan), np.full(A.shape, np.nan)
    strict = np.flatnonzero(open_formed & inside)
    fate[formed[strict]] = 2
    lo[formed[strict]], hi[formed[strict]] = K_lo[strict], K_hi[strict]
    near = formed[np.flatnonzero(open_formed & ~inside & small)]
    held, held_lo, held_hi = _inflate_batch(F, J, A[near], B[near], evaluator, smooth)
    fate[near[held]] = 2
    lo[near[held]], hi[near[held]] = held_lo, held_hi
    split = np.flatnonzero(fate < 0)
    fate[split] = 3
    lo[split], hi[split] = A[split], B[split]
    axis = np.full(n, -1)
    axis[split] = np.where(partial_undefined[split], -1, halving[split])   # the smear's, where K gave one
    for row in split[axis[split] < 0]:
        axis[row] = widest(A[row], B[row], scale, domain_axes if partial_undefined[row] else None)
    return fate.astype(np.int8), lo, hi, axis


_NOT_FORMED, _CENTRED_EXCLUDES, _FORMED = 0, 1, 2


def _krawczyk_batch(F, J, A, B, evaluator, centred=False):
    """(status, K_lo, K_hi, smear) of :func:`_krawczyk` for the boxes (rows of A, B)
    at once: per box, K not formed (F(c) or 𝒟F(X) not finite, 𝒟F's midpoint singular or
    ill-conditioned), the centred form excludes a zero, or K formed (its bounds and the smear).
    Y is each box's float inverse of mid 𝒟F(X); every interval operation is the evaluator's."""
    from .batch import bounds, finite_rows, interval, ordered_sum

    n, d = A.shape
    status = np.full(n, _NOT_FORMED)
    K_lo, K_hi, smear = np.full((n, d), np.nan), np.full((n, d), np.nan), np.full((n, d), np.nan)
    if not n:
        return status, K_lo, K_hi, smear
    C = A / 2 + B / 2
    (fl, fh), (jl, jh) = bounds(F(evaluator.box(C, C)), n), bounds(J(evaluator.box(A, B)), n)
    ok = finite_rows(fl, fh) & finite_rows(jl, jh)
    FC, JX = interval(fl, fh), interval(jl.reshape(n, d, d), jh.reshape(n, d, d))
    delta = evaluator.interval(A, B) - evaluator.interval(C, C)   # X − c
    if centred:   # Fᵢ(c) + 𝒟Fᵢ(X)(X − c) excludes 0: the mean value theorem leaves no zero
        form = FC + ordered_sum(JX * _part(delta, np.s_[:, None, :]), axis=2)
        c_lo, c_hi = form.lo, form.hi
        status[ok & np.any(np.isfinite(c_lo) & np.isfinite(c_hi) & ((c_lo > 0) | (c_hi < 0)), axis=1)] = \
            _CENTRED_EXCLUDES
    rows = np.flatnonzero(ok & (status == _NOT_FORMED))
    Jm = (jl[rows] / 2 + jh[rows] / 2).reshape(-1, d, d)
    Y, invertible = _inverses(Jm)
    rows, Y, Jm = rows[invertible], Y[invertible], Jm[invertible]
    if not len(rows):
        return status, K_lo, K_hi, smear
    status[rows] = _FORMED
    magnitude = np.maximum(-jl[rows], jh[rows]).reshape(-1, d, d)
    smear[rows] = (B[rows] - A[rows]) * (np.abs(Y) @ magnitude).max(axis=1)
    FC, JX, delta = (_part(v, rows) for v in (FC, JX, delta))
    # K(X) = c − Y F(c) + (I − Y 𝒟F(X))(X − c), each sum in the order of its index
    M = interval(np.eye(d), np.eye(d)) - ordered_sum(_part(JX, np.s_[:, None]) * Y[..., None], axis=2)
    K = evaluator.interval(C[rows], C[rows]) - ordered_sum(_part(FC, np.s_[:, None]) * Y, axis=2)
    for j in range(d):
        K = K + _part(M, np.s_[..., j]) * _part(delta, np.s_[:, j:j + 1])
    K_lo[rows], K_hi[rows] = K.lo, K.hi
    status[rows[np.any(np.isnan(K_lo[rows]) | np.isnan(K_hi[rows]), axis=1)]] = _NOT_FORMED   # no K there
    return status, K_lo, K_hi, smear


def _part(values, index):
    """The entries ``index`` (a NumPy index) of a batch evaluator's interval array."""
    from .batch import interval

    return interval(values.lo[index], values.hi[index])


def _inverses(Jm):
    """(Y, mask): the inverses of the stacked matrices Jm where each is a preconditioner — finite
    and its 1-norm condition number at most 10¹⁴ (the test of :func:`_krawczyk`)."""
    n = len(Jm)
    Y = np.full_like(Jm, np.nan)
    try:
        Y[:] = np.linalg.inv(Jm)
    except np.linalg.LinAlgError:   # one singular matrix fails the whole stack: one by one
        for k in range(n):
            try:
                Y[k] = np.linalg.inv(Jm[k])
            except np.linalg.LinAlgError:
                pass
    with np.errstate(invalid="ignore", over="ignore"):
        condition = np.abs(Jm).sum(axis=1).max(axis=1) * np.abs(Y).sum(axis=1).max(axis=1)
    return Y, np.all(np.isfinite(Y), axis=(1, 2)) & (condition <= 1e14)


SPLIT = 0.5 + math.sqrt(2) / 64
"""Where a box is split along a coordinate, as a fraction of its width: off centre (by an
irrational, so a zero at a simple point — 0, an axis, a box's centre — does not sit on a split
face, where both halves would find it and neither's Krawczyk box would hold it strictly)."""


def split(lo, hi, k):
    """The box cut along coordinate k at :data:`SPLIT` of its width: (lower, upper) parts."""
    cut = lo[k] + SPLIT * (hi[k] - lo[k])
    return (lo, _with(hi, k, cut)), (_with(lo, k, cut), hi)


def _inflate(F, J, lo, hi, evaluator=ARB, smooth=lambda box: True):
    """ε-inflation: a contracted box around a zero rarely contains K strictly; its slightly
    inflated copy usually does (the zero is then unique in the inflated box, which may reach
    a little beyond the box being searched): K of the inflated box, or None."""
    centre, radius = (lo + hi) / 2, (hi - lo) / 2
    if np.any(radius > 1e-3 * (1 + np.abs(centre))):
        return None
    pad = 1.1 * radius + 1e-12 * (1 + np.abs(centre))
    lo, hi = centre - pad, centre + pad
    if not smooth(evaluator.box(lo, hi)):
        return None
    K = krawczyk_step(F, J, lo, hi, evaluator)
    if K is not None and np.all(K[0] > lo) and np.all(K[1] < hi):
        return K
    return None


def _tightened(F, J, enclosures, evaluator):
    """The enclosures (each holding one zero) tightened (:func:`_tighten`), a batch at once."""
    if not evaluator.batch or not enclosures:
        return [_tighten(F, J, lo, hi, evaluator=evaluator) for lo, hi in enclosures]
    return list(zip(*_tighten_batch(F, J, np.array([e[0] for e in enclosures]),
                                    np.array([e[1] for e in enclosures]), evaluator)))


def _inflate_batch(F, J, lo, hi, evaluator, smooth):
    """(held, lo, hi): :func:`_inflate` of the boxes (rows; each small) at once — the rows
    ``held`` whose inflated box holds K strictly, and their K."""
    centre, radius = (lo + hi) / 2, (hi - lo) / 2
    pad = 1.1 * radius + 1e-12 * (1 + np.abs(centre))
    lo, hi = centre - pad, centre + pad
    rows = np.flatnonzero(np.broadcast_to(np.asarray(smooth(evaluator.box(lo, hi)), bool), len(lo))) \
        if len(lo) else np.arange(0)
    status, K_lo, K_hi, _ = _krawczyk_batch(F, J, lo[rows], hi[rows], evaluator)
    held = (status == _FORMED) & np.all((K_lo > lo[rows]) & (K_hi < hi[rows]), axis=1)
    return rows[held], K_lo[held], K_hi[held]


def _tighten_batch(F, J, lo, hi, evaluator, rounds=8):
    """:func:`_tighten` of the boxes (rows) at once: each iterates X ← K(X) while K stays inside."""
    lo, hi = lo.copy(), hi.copy()
    going = np.arange(len(lo))
    for _ in range(rounds):
        if not len(going):
            break
        status, K_lo, K_hi, _ = _krawczyk_batch(F, J, lo[going], hi[going], evaluator)
        keep = (status == _FORMED) & np.all((K_lo >= lo[going]) & (K_hi <= hi[going]), axis=1)
        going = going[keep]
        lo[going], hi[going] = K_lo[keep], K_hi[keep]
    return lo, hi


def _tighten(F, J, lo, hi, rounds=8, evaluator=ARB):
    """Iterate X ← K(X) while it stays inside: the enclosure shrinks to rounding width."""
    for _ in range(rounds):
        K = krawczyk_step(F, J, lo, hi, evaluator)
        if K is None or not (np.all(K[0] >= lo) and np.all(K[1] <= hi)):
            break
        lo, hi = K
    return lo, hi


def _merge(F, J, enclosures, evaluator=ARB, smooth=lambda box: True):
    """One enclosure per zero: a zero on a split face is found from both sides; two overlapping
    enclosures are merged when Krawczyk proves a unique zero in their (inflated) hull."""
    merged = []
    for lo, hi in enclosures:
        for index, (m_lo, m_hi) in enumerate(merged):
            if np.all(lo <= m_hi) and np.all(m_lo <= hi):
                h_lo, h_hi = np.minimum(lo, m_lo), np.maximum(hi, m_hi)
                pad = 1e-9 * (1 + np.abs(h_lo) + np.abs(h_hi)) + (h_hi - h_lo)
                smooth_hull = smooth(evaluator.box(h_lo - pad, h_hi + pad))
                K = krawczyk_step(F, J, h_lo - pad, h_hi + pad, evaluator) if smooth_hull else None
                if K is not None and np.all(K[0] > h_lo - pad) and np.all(K[1] < h_hi + pad):
                    merged[index] = K
                    break
        else:
            merged.append((lo, hi))
    return merged


def enclose_zero_near(F, J, z, *, smooth=None, evaluator=ARB):
    """A box around the point ``z`` holding exactly one zero of F, or None: the Krawczyk test
    K(X) ⊂ int X on X = z ± ρ(1 + |z|) for ρ = 10⁻¹⁰, 10⁻⁸ … 10⁻³, the first that passes
    tightened (the zero stays in every K). A searched point where ‖F‖ is small becomes a
    proved critical point only through such a box. ``smooth(intervals)`` as in
    :func:`enclose_zeros`: where it fails, K rests on no mean value theorem and is not tried."""
    z = np.asarray(z, float)
    for rho in (1e-10, 1e-8, 1e-6, 1e-4, 1e-3):
        radius = rho * (1 + np.abs(z))
        lo, hi = z - radius, z + radius
        if smooth is not None and not smooth(evaluator.box(lo, hi)):
            continue
        K = krawczyk_step(F, J, lo, hi, evaluator)
        if K is not None and np.all(K[0] > lo) and np.all(K[1] < hi):
            return _tighten(F, J, *K, evaluator=evaluator)
    return None
