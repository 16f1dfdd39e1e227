"""Hybrid arcs on disk: CSV and JSON, losslessly.

Every float is written with ``repr``, so a value read back equals the one computed bit for bit.
Both samples of a jump are kept (the pre-jump row ``(t_k, j)`` and the post-jump row
``(t_k, j + 1)``), so the hybrid time domain survives the round trip. Non-finite states never
stop a write: JSON has no NaN or infinity, so they become ``null``; CSV keeps ``nan``, ``inf``
and ``-inf``, which `float` reads back.

Examples
--------
>>> import os, tempfile
>>> arc = HybridArc(t=[0.0, 0.1, 0.1], j=[0, 0, 1], x=[[1.0, 0.0], [0.9, float("nan")], [0.9, 0.5]])
>>> path = os.path.join(tempfile.mkdtemp(), "arc.csv")
>>> _ = write_arc_csv(arc, ["h", "v"], path)
>>> open(path).read().splitlines()[1:]
['0.0,0,1.0,0.0', '0.1,0,0.9,nan', '0.1,1,0.9,0.5']
>>> t, j, x, names = read_arc_csv(path)
>>> names, j.tolist(), x[2].tolist()
(['h', 'v'], [0, 0, 1], [0.9, 0.5])
"""

from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path

import numpy as np

from ..checks.result import jsonable
from .arcs import HybridArc, HybridSolution

__all__ = ["arc_to_records", "read_arc_csv", "write_arc_csv", "write_arc_json"]

_RESERVED = ("t", "j")
_JSON_KEYS = ("coordinates", "t", "j", "x", "termination_cause", "message", "jump_times")


def _arc_of(solution) -> HybridArc:
    """The arc of a `HybridSolution`, or the `HybridArc` itself."""
    if isinstance(solution, HybridSolution):
        return solution.arc
    if isinstance(solution, HybridArc):
        return solution
    raise TypeError(
        f"solution must be a HybridSolution or a HybridArc, got {type(solution).__name__}; "
        "pass the result of solve_hybrid or simulate."
    )


def _checked_names(coordinate_names, arc: HybridArc) -> list[str]:
    """One distinct, non-empty name per state coordinate; sympy symbols are accepted as names."""
    if isinstance(coordinate_names, (str, bytes)):
        raise TypeError(
            f"coordinate_names must be a sequence of names, got the string {coordinate_names!r}; "
            "wrap a single name in a list."
        )
    try:
        names = [str(name) for name in coordinate_names]
    except TypeError as error:
        raise TypeError(f"coordinate_names must be a sequence of names, got {coordinate_names!r}.") from error
    n = arc.x.shape[1]
    if len(names) != n:
        raise ValueError(
            f"coordinate_names must name each of the arc's {n} coordinates, got {len(names)}: {names}."
        )
    for name in names:
        if not name or name.strip() != name or any(c in name for c in ",\"\r\n"):
            raise ValueError(
                f"coordinate_names: {name!r} is not a usable column name; use a non-empty name "
                "without commas, quotes, line breaks or surrounding spaces."
            )
        if name in _RESERVED:
            raise ValueError(
                f"coordinate_names: {name!r} is reserved for the hybrid time (t, j); rename the coordinate."
            )
    if len(set(names)) != len(names):
        repeated = sorted({name for name in names if names.count(name) > 1})
        raise ValueError(f"coordinate_names must be distinct, got {repeated} more than once.")
    return names


def _json_float(value: float):
    value = float(value)
    return value if math.isfinite(value) else None


def arc_to_records(solution, coordinate_names) -> list[dict]:
    """The samples of a hybrid arc as rows ``{"t": ..., "j": ..., <name>: ...}``.

    Parameters
    ----------
    solution : HybridSolution or HybridArc
        The arc to convert.
    coordinate_names : sequence of str
        One distinct name per state coordinate (e.g. ``[str(c) for c in q.coordinates]``);
        ``"t"`` and ``"j"`` are reserved.

    Returns
    -------
    list of dict
        One row per sample, in order: ``t`` a float, ``j`` an int, one float per coordinate
        (non-finite values kept as they are).

    Raises
    ------
    ValueError
        If ``coordinate_names`` does not name every coordinate exactly once.
    TypeError
        If ``coordinate_names`` is a string or not a sequence, or ``solution`` is not an arc.

    Examples
    --------
    >>> arc = HybridArc(t=[0.0, 1.0, 1.0], j=[0, 0, 1], x=[[0.0], [1.0], [0.0]])
    >>> arc_to_records(arc, ["s"])[1:]
    [{'t': 1.0, 'j': 0, 's': 1.0}, {'t': 1.0, 'j': 1, 's': 0.0}]
    """
    arc = _arc_of(solution)
    names = _checked_names(coordinate_names, arc)
    return [
        {"t": float(t), "j": int(j), **dict(zip(names, map(float, x)))}
        for t, j, x in zip(arc.t, arc.j, arc.x)
    ]


def write_arc_csv(solution, coordinate_names, path) -> Path:
    """Write a hybrid arc as CSV with header ``t,j,<names...>``, one row per sample.

    Floats are written with ``repr`` (shortest exact form), so `read_arc_csv` returns the same
    numbers; non-finite values appear as ``nan``, ``inf`` or ``-inf``.

    Parameters
    ----------
    solution : HybridSolution or HybridArc
        The arc to write.
    coordinate_names : sequence of str
        One distinct name per state coordinate; see `arc_to_records`.
    path : str or os.PathLike
        Destination file (overwritten); its folder must exist.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    arc = _arc_of(solution)
    names = _checked_names(coordinate_names, arc)
    path = Path(path)
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(["t", "j", *names])
        for t, j, x in zip(arc.t.tolist(), arc.j.tolist(), arc.x.tolist()):
            writer.writerow([repr(t), str(j), *map(repr, x)])
    return path


def read_arc_csv(path):
    """Read a CSV written by `write_arc_csv`.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    t : ndarray, shape (N,)
    j : ndarray of int64, shape (N,)
    x : ndarray, shape (N, n)
    names : list of str
        The coordinate names of the header.

    Raises
    ------
    ValueError
        If the header does not start with ``t,j``, or a row has the wrong number of fields or a
        value that is not a number; the message names the file and the line.
    """
    path = Path(path)
    with path.open(newline="") as handle:
        rows = csv.reader(handle)
        header = next(rows, None)
        if header is None or header[:2] != ["t", "j"]:
            raise ValueError(
                f"path {os.fspath(path)!r}: the header must start with 't,j', got {header!r}; "
                "is this a file written by write_arc_csv?"
            )
        names = header[2:]
        t, j, x = [], [], []
        for line, row in enumerate(rows, start=2):
            if len(row) != len(header):
                raise ValueError(
                    f"path {os.fspath(path)!r}, line {line}: expected {len(header)} fields, got {len(row)}."
                )
            try:
                t.append(float(row[0]))
                j.append(int(row[1]))
                x.append([float(value) for value in row[2:]])
            except ValueError as error:
                raise ValueError(f"path {os.fspath(path)!r}, line {line}: {error}.") from error
    return (np.array(t, dtype=float), np.array(j, dtype=np.int64),
            np.array(x, dtype=float).reshape(len(t), len(names)), names)


def write_arc_json(solution, coordinate_names, path, extra=None) -> Path:
    """Write a hybrid arc, and why it ended, as one JSON object.

    The object holds ``coordinates`` (the names), ``t``, ``j``, ``x`` (one list per sample),
    ``termination_cause`` (the `TerminationCause` name), ``message``, ``jump_times``, and the
    entries of ``extra``. Non-finite numbers become ``null``, so the file is strict JSON.

    Parameters
    ----------
    solution : HybridSolution or HybridArc
        The arc to write; for a bare `HybridArc`, ``termination_cause`` and ``message`` are null.
    coordinate_names : sequence of str
        One distinct name per state coordinate; see `arc_to_records`.
    path : str or os.PathLike
        Destination file (overwritten); its folder must exist.
    extra : dict, optional
        More top-level entries (e.g. a label, the controller, the parameters); numpy arrays and
        numbers are converted, non-finite floats become ``null``. Keys must not clash with the
        entries above.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ValueError
        If ``coordinate_names`` is wrong, or ``extra`` reuses a reserved key.
    TypeError
        If ``extra`` is not a dict, or one of its values cannot be written as JSON (the message
        names its key).
    """
    arc = _arc_of(solution)
    names = _checked_names(coordinate_names, arc)
    extra = {} if extra is None else extra
    if not isinstance(extra, dict):
        raise TypeError(f"extra must be a dict of top-level entries, got {type(extra).__name__}.")
    clash = sorted(str(key) for key in extra if key in _JSON_KEYS)
    if clash:
        raise ValueError(f"extra must not reuse the keys {clash}: they are written from the arc itself.")
    cause = solution.termination_cause.name if isinstance(solution, HybridSolution) else None
    message = solution.message if isinstance(solution, HybridSolution) else None
    document = {
        "coordinates": names,
        "t": [_json_float(t) for t in arc.t.tolist()],
        "j": arc.j.tolist(),
        "x": [[_json_float(value) for value in row] for row in arc.x.tolist()],
        "termination_cause": cause,
        "message": message,
        "jump_times": [_json_float(t) for t in arc.jump_times.tolist()],
    }
    for key, value in extra.items():
        value = jsonable(value)
        try:
            json.dumps(value, allow_nan=False)
        except (TypeError, ValueError) as error:
            raise TypeError(f"extra[{key!r}] cannot be written as JSON: {error}") from error
        document[str(key)] = value
    path = Path(path)
    with path.open("w") as handle:
        json.dump(document, handle, allow_nan=False)
        handle.write("\n")
    return path
