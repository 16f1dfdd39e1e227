"""Branch and bound over boxes for "g ≥ 0 on a region" (SIVIA-style paving).

Each box of the region ends in one of four sets:

- *proved*: the interval enclosure of g on the box is ≥ 0 (> 0 if strict) — the natural one, or
  where it does not decide the caller's second enclosure (``tighter``: the factored form of
  :mod:`~synverify.proof.factored`, or the mean value form of :mod:`~synverify.proof.centred`),
  and the leaf says which (``P`` or ``F``);
- *refuted*: a point of the box, in 𝒳, violates: g < 0 in floating point and, at that exact
  point, the interval enclosure is < 0 (a witness checked twice);
- *undecided*: the budget (boxes, depth) ran out before either — or the wall-clock safety
  stop did, which the paving's ``stopped`` then says (:data:`SAFETY_STOP`);
- *outside*: the box certainly misses the region (𝒳, a boundary component, …).

The caller gives the region as ``where(box) -> "in" | "out" | "partial"``; a partial box is
never refuted by a point outside the region. Boxes are numpy (lo, hi) pairs; the evaluator's
intervals are built from them exactly.

A box is halved along its widest coordinate (relative to the search box), except a box partly
outside the region on which g's enclosure is not finite (a log or a square root whose argument
leaves its domain outside 𝒳): that box is halved along the widest of the coordinates the
region depends on (``domain_axes``), the halvings that separate it from the outside; halving
the others (an angle, when 𝒳 constrains the position only) keeps the undefined part in every
half.
"""

from __future__ import annotations

import dataclasses
import heapq
import math
import time

import numpy as np

from ..progress import advance  # the boxes done, shown on a terminal only
from .forms import ARB

__all__ = ["Paving", "pave", "PavingBudget", "BOX_BUDGET", "SAFETY_STOP", "Queue", "BATCH", "LEAF", "THIN",
           "leaves_of_tree", "widest", "volume_fraction"]

BATCH = 64
"""Boxes taken from the queue at once (one vectorized midpoint evaluation per batch: the float
check costs about as much per call for 16 points as for 64)."""

WIDE_BATCH = 1024
"""Boxes taken at once by a batch evaluator (its per-call cost is shared by many boxes)."""

LEAF = {"P": "proved", "F": "proved by the second enclosure (factored, or mean value)", "O": "outside the region",
        "C": "covered by another argument", "R": "refuted", "U": "undecided"}
"""The one-letter verdict of each leaf in :meth:`Paving.tree`; ``S`` marks a box halved along its
widest coordinate (relative to the root box), a digit ``k`` a box halved along coordinate k."""

THIN = 2.0 ** -20
"""A domain coordinate is halved only while it is wider than THIN (relative to the root box);
then the widest coordinate is, so a box whose enclosure stays undefined still shrinks."""


BOX_BUDGET = "box budget reached"
SAFETY_STOP = "wall-clock safety stop"
"""The two reasons a run of the engine stops before it decided every box: its work budget,
which makes the verdict a function of the design and the budget, and the wall-clock safety
stop, which does not and says so (the verdict it leaves is inconclusive)."""


@dataclasses.dataclass(frozen=True)
class PavingBudget:
    """How hard a paving may try: boxes evaluated, halvings per coordinate — the work that
    decides. ``seconds`` is no budget but a wall-clock safety stop (None: none)."""

    max_boxes: int = 20_000
    max_depth: int = 40
    seconds: float | None = None

    def stop(self, boxes, start) -> str:
        """Why a run begun at ``start`` (``time.perf_counter``) stops after ``boxes`` boxes: the
        box budget, the safety stop, or '' while it may go on."""
        if boxes >= self.max_boxes:
            return BOX_BUDGET
        if self.seconds is not None and time.perf_counter() - start > self.seconds:
            return (f"{SAFETY_STOP} after {self.seconds:g} s, {boxes} of {self.max_boxes} boxes "
                    "evaluated (the load, not the budget, ended the run)")
        return ""


@dataclasses.dataclass
class Paving:
    """The outcome of :func:`pave`: boxes by verdict, volumes, a witness, the effort."""

    proved: list = dataclasses.field(default_factory=list)
    refuted: list = dataclasses.field(default_factory=list)
    undecided: list = dataclasses.field(default_factory=list)
    outside: int = 0
    witness: np.ndarray | None = None
    witness_value: float = np.nan
    boxes: int = 0
    seconds: float = 0.0
    stopped: str = ""
    root: tuple = ()          # the search box (lo, hi)
    leaves: dict = dataclasses.field(default_factory=dict)  # path ("0"/"1" per halving) → LEAF code
    axes: dict = dataclasses.field(default_factory=dict)    # path → coordinate, for a halving off the widest

    @staticmethod
    def _volume(boxes):
        return float(sum(np.prod(hi - lo) for lo, hi in boxes))

    @property
    def status(self) -> str:
        """``proved`` (every box of the region), ``refuted`` or ``undecided``."""
        if self.refuted:
            return "refuted"
        return "undecided" if self.undecided else "proved"

    def volumes(self) -> dict:
        return {"proved": self._volume(self.proved), "refuted": self._volume(self.refuted),
                "undecided": self._volume(self.undecided)}

    def summary(self) -> dict:
        """The numbers a check reports (JSON-ready)."""
        return {"status": self.status, "boxes_evaluated": self.boxes,
                "boxes": {"proved": len(self.proved), "refuted": len(self.refuted),
                          "undecided": len(self.undecided), "outside": self.outside},
                "volume": self.volumes(), "undecided_fraction": volume_fraction(self.undecided, self.root),
                "seconds": round(self.seconds, 3),
                **({"stopped": self.stopped} if self.stopped else {})}

    def tree(self) -> str:
        """The paving as a pre-order string: ``S`` for a box halved along its widest coordinate,
        the digit k for one halved along coordinate k (its lower half follows, then its upper
        half), else the leaf's :data:`LEAF` code. With the search box it gives back every box
        and its verdict (:func:`leaves_of_tree`)."""
        out, stack = [], [""]
        while stack:
            path = stack.pop()
            code = self.leaves.get(path)
            if code is None:
                out.append(str(self.axes[path]) if path in self.axes else "S")
                stack += [path + "1", path + "0"]
            else:
                out.append(code)
        return "".join(out)


def volume_fraction(boxes, root) -> float:
    """The boxes' share of the box ``root`` = (lo, hi) by volume, over its coordinates of positive
    width (a coordinate the box holds fixed, as a single value of θ, does not make every share
    0); 0 without a root."""
    if not root:
        return 0.0
    lo, hi = root
    wide = hi > lo
    return float(sum(np.prod(((b - a) / (hi - lo))[wide]) for a, b in boxes))


def _scale(lo, hi):
    return np.where(hi > lo, hi - lo, 1.0)


def leaves_of_tree(tree, lo, hi):
    """(code, lo, hi) of every leaf of a :meth:`Paving.tree` string over the box [lo, hi]: the
    leaves partition the box by construction. Raises ValueError for a string that is not a
    complete tree of ``S`` and :data:`LEAF` codes."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    scale, stack = _scale(lo, hi), [(lo, hi)]
    for k, code in enumerate(tree):
        if not stack:
            raise ValueError(f"the tree ends at node {k} of {len(tree)}")
        a, b = stack.pop()
        if code == "S" or (code.isdigit() and int(code) < len(lo)):
            low, high = _split(a, b, scale, None if code == "S" else int(code))
            stack += [high, low]
        elif code in LEAF:
            yield code, a, b
        else:
            raise ValueError(f"node {k} is {code!r}, neither S, a coordinate below {len(lo)} nor one "
                             f"of {''.join(LEAF)}")
    if stack:
        raise ValueError(f"the tree is incomplete: {len(stack)} box(es) have no node")


def leaf_failure(code, a, b, form, where, *, strict, evaluator, covered=None, factored=None) -> str:
    """Why the leaf ``code`` over [a, b] of a proved paving does not hold with ``evaluator``
    ('' when it does): ``P`` the form's lower bound > 0 (≥ 0 unless strict), ``O`` the box
    certainly outside the region, ``C`` inside a box ``covered`` verifies, ``F`` the second
    enclosure ``factored(a, b)`` verifies (it returns its own failure text)."""
    box = evaluator.box(a, b)
    if code == "P":
        lower = evaluator.lower(form(box)[0])
        holds = lower > 0 or (not strict and lower >= 0)
        return "" if holds else f"the enclosure's lower bound is {lower:.6g}"
    if code == "O":
        return "" if where(box) == "out" else "the box is not certainly outside the region"
    if code == "C" and covered is not None:
        return "" if covered(a, b) else "the box is not inside a verified local box"
    if code == "F" and factored is not None:
        return factored(a, b)
    return f"a proved paving cannot have a leaf {LEAF.get(code, code)}"


def widest(lo, hi, scale, among=None):
    """The box's widest coordinate relative to ``scale`` (the first of equals); with a mask
    ``among``, the widest of those wider than :data:`THIN` if any is. Plain Python on the few
    coordinates of a box (numpy's per-call cost is larger than the work)."""
    width = [(b - a) / s for a, b, s in zip(lo, hi, scale)]
    if among is not None and any(m and w > THIN for m, w in zip(among, width)):
        width = [w if m else -1.0 for m, w in zip(among, width)]
    return width.index(max(width))


def _with(v, k, x):
    """v with coordinate k set to x (a new tuple, or a copy of an array)."""
    if isinstance(v, tuple):
        return v[:k] + (x,) + v[k + 1:]
    v = v.copy()
    v[k] = x
    return v


def _split(lo, hi, scale, k=None):
    """Halve the box along coordinate k (default: its widest relative to ``scale``)."""
    k = widest(lo, hi, scale) if k is None else k
    mid = 0.5 * (lo[k] + hi[k])
    return (lo, _with(hi, k, mid)), (_with(lo, k, mid), hi)


def _as_arrays(boxes):
    """[(lo, hi)] of tuples as [(lo, hi)] of numpy arrays (rows of one array each)."""
    if not boxes:
        return []
    lows, highs = (np.array(side, float) for side in zip(*boxes))
    return list(zip(lows, highs))


class Queue:
    """The boxes waiting to be split, taken in two orders by turns: the lowest key (the lower
    bound of g's enclosure: best first, so a narrow violation is reached in about 4 × its depth
    boxes, not after the whole box is refined to its width) and the shallowest box (breadth
    first: the budget reaches every part of the box before it goes deep anywhere, so one hard
    spot cannot take it all). The oldest of equals first in each; a box is taken once."""

    def __init__(self):
        self.lowest, self.shallowest, self.taken, self.count, self.turn = [], [], set(), 0, 0

    def __len__(self):
        return self.count - len(self.taken)

    def push(self, key, depth, entry):
        """Add ``entry``, a box ``depth`` halvings deep, under ``key``."""
        self.count += 1
        heapq.heappush(self.lowest, (key, self.count, entry))
        heapq.heappush(self.shallowest, (depth, self.count, entry))

    def _take(self):
        heap = self.shallowest if self.turn % 2 else self.lowest
        self.turn += 1
        while True:
            _, n, entry = heapq.heappop(heap)
            if n not in self.taken:
                self.taken.add(n)
                return entry

    def batch(self, size=1):
        """Up to ``size`` entries, from each order by turns."""
        return [self._take() for _ in range(min(size, len(self)))]

    def left(self):
        """The entries not taken, in a deterministic order."""
        return [entry for _, n, entry in sorted(self.lowest, key=lambda item: item[1]) if n not in self.taken]


def pave(form, lo, hi, *, where, margin, in_region, strict=False, budget=PavingBudget(),
         covered=None, evaluator=ARB, candidate=None, domain_axes=None, tighter=None):
    """Pave the box [lo, hi] for ``form(box)[0] ≥ 0`` (> 0 if ``strict``).

    Parameters
    ----------
    form : IntervalForm
        Its first expression is g.
    where : callable
        ``where(intervals) -> "in" | "out" | "partial"`` for the region.
    margin, in_region : callable
        Vectorized float g(Z) and region membership of points, for refutation at midpoints.
    covered : callable, optional
        ``covered(lo, hi) -> bool``: the box lies in a part of the region that another
        argument covers (it counts as neither proved nor undecided here).
    candidate : callable, optional
        ``candidate(points) -> points``: where a box's midpoint is tried as a witness (e.g.
        projected onto ∂𝒳 when the region is a boundary); the identity by default.
    domain_axes : boolean array, optional
        The coordinates the region depends on: a partial box with an enclosure that is not
        finite is halved along the widest of them (see the module's docstring).
    tighter : callable, optional
        A second enclosure of g (``tighter(box)[0]``, same evaluator), tried where the natural
        one does not decide; a box it proves is a leaf ``F``, and the larger of the two lower
        bounds orders the best-first turn.
    """
    start = time.perf_counter()
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    if domain_axes is not None and len(lo) > 10:
        raise ValueError("domain_axes: the tree's digits name at most 10 coordinates")
    scale = tuple(_scale(lo, hi).tolist())
    among = None if domain_axes is None else tuple(bool(m) for m in domain_axes)
    deepest = budget.max_depth * len(lo)
    interval = evaluator.interval
    out = Paving(root=(lo, hi))
    proved, refuted, undecided = [], [], []  # boxes as tuples of floats, arrays at the end
    # two orders take turns over the boxes to split (see :class:`Queue`). A box keeps its
    # intervals: a half shares all but the halved one with its parent, and a box inside a box
    # certainly in the region is in it too (``where`` runs once per branch)
    root = (tuple(lo.tolist()), tuple(hi.tolist()))
    queue = Queue()
    queue.push(-math.inf, 0, (*root, None if evaluator.batch else evaluator.box(*root), 0, False, ""))
    while queue:
        out.stopped = budget.stop(out.boxes, start)
        if out.stopped:
            left = queue.left()
            undecided.extend((a, b) for a, b, *_ in left)
            out.leaves.update((path, "U") for *_, path in left)
            break
        # a batch: their midpoints are tried in one numpy call (and, in a batch evaluator, their
        # enclosures computed in one call per form)
        taken = []
        for entry in queue.batch(WIDE_BATCH if evaluator.batch else BATCH):
            if covered is not None and covered(np.array(entry[0]), np.array(entry[1])):
                out.leaves[entry[5]] = "C"
            else:
                taken.append(entry)
        out.boxes += len(taken)
        advance(len(taken))
        pending = []
        judge = _judge_batch if evaluator.batch else _judge_each
        for (a, b, box, depth, inside, path), (region, lower, code) in zip(
                taken, judge(taken, form, where, tighter, strict, evaluator)):
            if region == "out":
                out.outside += 1
                out.leaves[path] = "O"
                continue
            if lower > 0 or (not strict and lower >= 0):
                proved.append((a, b))
                out.leaves[path] = code
                continue
            pending.append((a, b, box, depth, lower, path, region))
        if not pending:
            continue
        mids = (np.array([p[0] for p in pending]) + np.array([p[1] for p in pending])) / 2
        with np.errstate(all="ignore"):
            if candidate is not None:
                mids = candidate(mids)
            values, inside = margin(mids), in_region(mids)
        for (a, b, box, depth, lower, path, region), mid, value, ok in zip(pending, mids, values, inside):
            if ok and np.isfinite(value) and (value < 0 or (strict and value <= 0)):
                upper = evaluator.upper(form(evaluator.box(mid, mid))[0])
                if upper < 0 or (strict and upper <= 0):
                    refuted.append((a, b))
                    out.leaves[path] = "R"
                    if out.witness is None or value < out.witness_value:
                        out.witness, out.witness_value = mid, float(value)
                    continue
            if depth >= deepest:
                undecided.append((a, b))
                out.leaves[path] = "U"
                continue
            key = lower if math.isfinite(lower) else -math.inf
            k = widest(a, b, scale)
            if among is not None and region == "partial" and not math.isfinite(lower):
                k_domain = widest(a, b, scale, among)
                if k_domain != k:
                    out.axes[path], k = k_domain, k_domain
            for side, (c, e) in zip("01", _split(a, b, scale, k)):
                half = None
                if box is not None:
                    half = box.copy()
                    half[k] = interval(c[k], e[k])  # the other intervals are the parent's
                queue.push(key, depth + 1, (c, e, half, depth + 1, region == "in", path + side))
    out.proved, out.refuted, out.undecided = _as_arrays(proved), _as_arrays(refuted), _as_arrays(undecided)
    out.seconds = time.perf_counter() - start
    return out


def _judge_each(entries, form, where, tighter, strict, evaluator):
    """(region, lower bound, leaf code) of each box of ``entries``, one box at a time: the region
    (``in`` without asking where the parent was certainly in), the natural enclosure's lower
    bound, and the second enclosure's where the first does not decide and the second is larger."""
    for a, b, box, depth, inside, path in entries:
        region = "in" if inside else where(box)
        if region == "out":
            yield region, math.nan, ""
            continue
        lower, code = evaluator.lower(form(box)[0]), "P"
        if tighter is not None and not (lower > 0 or (not strict and lower >= 0)):
            second = evaluator.lower(tighter(box)[0])
            if second > lower or not math.isfinite(lower):
                lower, code = second, "F"
        yield region, lower, code


def _judge_batch(entries, form, where, tighter, strict, evaluator):
    """:func:`_judge_each` of all the boxes at once (a batch evaluator): the same answers, box
    for box, from one call of each form."""
    from .batch import bounds, take

    if not entries:
        return []
    n = len(entries)
    X = evaluator.box(np.array([e[0] for e in entries]), np.array([e[1] for e in entries]))
    region = np.array(np.broadcast_to(np.asarray(where(X)), (n,)), dtype=object)
    region[np.array([e[4] for e in entries], bool)] = "in"   # the parent was certainly in
    lower = bounds(form(X)[:1], n)[0][:, 0]
    code = np.full(n, "P", dtype=object)
    if tighter is not None:
        with np.errstate(invalid="ignore"):
            rows = np.flatnonzero((region != "out") & ~((lower > 0) | ((not strict) & (lower >= 0))))
        if len(rows):
            second = bounds(tighter(take(X, rows, n))[:1], len(rows))[0][:, 0]
            better = (second > lower[rows]) | ~np.isfinite(lower[rows])
            lower[rows[better]], code[rows[better]] = second[better], "F"
    return [(r, float(v), c) for r, v, c in zip(region, lower, code)]
