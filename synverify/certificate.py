"""Certificates: everything a verification established, as an object and as versioned JSON.

The JSON form (``schema`` = :data:`SCHEMA`) records the design's name and plain parameters
and whether its analytic arguments took part (``analytic_arguments``; false for
``verify --engine-only``), so a certificate rebuilds its design (:func:`design_of`) as it was
verified, and every verdict with its evidence;
``parameters_sha256`` (:func:`parameters_sha256`) lets ``synverify recheck`` tell parameters
edited after the verification. For a design of the user's own builder file the [design] table
records the module as the design file writes it (relative to that file), ``builder_sha256`` (the
builder's source) and ``design_file`` (:func:`with_design_file`), so the certificate still
rebuilds its design after the folder moved, and never from a changed builder.
Every verdict names the argument that decided it (``argument_kind``, one of :data:`KINDS`).
:func:`load_certificate` reads one back (schema /2, or /1 written before ``argument_kind``) and
refuses a file that is not a certificate with one :class:`~synverify.errors.ParameterError`
line; :meth:`Certificate.from_json` rebuilds the typed object from it, and
:class:`CriticalPoint`, :class:`PavingRecord` and :class:`ExteriorRecord` read the details that
report/ and recheck use.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import time
from pathlib import Path

from . import __version__
from .checks.result import ARGUMENT_KINDS, CONDITIONS, CheckResult, Verdict, exit_code, jsonable, statuses_exit_code
from .errors import ParameterError

__all__ = ["SCHEMA", "SCHEMAS", "KINDS", "Certificate", "CriticalPoint", "PavingRecord", "ExteriorRecord",
           "legacy_argument_kind", "result_from_json", "load_certificate", "verdicts_exit_code", "design_of",
           "with_design_file", "parameters_sha256"]

SCHEMA = "synverify-certificate/2"
SCHEMAS = ("synverify-certificate/1", SCHEMA)
"""The schemas :func:`load_certificate` reads: /1 has no ``argument_kind``."""
KINDS = tuple(ARGUMENT_KINDS)
"""The arguments a verdict can rest on (docs/format.md, "argument_kind"; the kernel's vocabulary)."""


def parameters_sha256(parameters) -> str:
    """sha256 (hex) of the canonical JSON of ``parameters``: plain JSON types (as the
    certificate writes them), sorted keys, no spaces, UTF-8. The same for the parameters of a
    design and for those a certificate file records, as long as nobody edited them."""
    canonical = json.dumps(json.loads(json.dumps(jsonable(parameters))), sort_keys=True,
                           separators=(",", ":"), ensure_ascii=False)
    return hashlib.sha256(canonical.encode("utf-8")).hexdigest()


_LEGACY_METHODS = (("SOS Gram certificate", "sos"), ("dissipation certificate", "dissipation"),
                   ("interval engine", "paving"), ("compactified exterior", "exterior"),
                   ("Prop. 1/2's argument", "lifted"), ("interval arithmetic (arb) at the proved critical set",
                                                        "critical-set"),
                   ("Krawczyk enclosure of", "krawczyk"), ("analytic argument", "analytic"),
                   ("exact threshold", "symbolic"), ("symbolic identity", "symbolic"),
                   ("interval paving", "paving"), ("certified start level", "paving"))


def legacy_argument_kind(condition: str, entry: dict) -> str:
    """The argument that decided a verdict written without ``argument_kind`` (schema /1), read
    from the wording of its method — the argument's name comes first, before "; cross-check: …":
    the one place synverify reads that wording. Ψ proved by the engine names Krawczyk after the
    search; T on 𝒳 = ℝⁿ has the method "—"."""
    method = str(entry.get("method") or "")
    if condition == "S":
        return "sufficient"
    for prefix, kind in _LEGACY_METHODS:
        if method.startswith(prefix):
            return kind
    if condition == "Ψ" and entry.get("status") == "proved" and "Krawczyk interval branch and bound" in method:
        return "krawczyk"
    if condition == "T" and method == "—":
        return "symbolic"
    return "search"


def _error(key, rule, value=None):
    return ParameterError(f"certificate.{key}", rule, value)


def _table(value, key) -> dict:
    if not isinstance(value, dict):
        raise _error(key, "must be a table (JSON object)", value)
    return value


_RESULT_KEYS = ("status", "margin", "witness", "method", "message", "effort", "seconds")


def _result(condition: str, entry, key: str, legacy: bool) -> CheckResult:
    """The CheckResult a certificate's ``entry`` records: its verdict, evidence and details (every
    other key), with its ``argument_kind`` (of :data:`KINDS`; inferred for a /1 file)."""
    entry = _table(entry, key)
    try:
        status = Verdict(entry.get("status"))
    except ValueError:
        raise _error(f"{key}.status", f"must be one of {', '.join(v.value for v in Verdict)}",
                     entry.get("status")) from None
    kind = legacy_argument_kind(condition, entry) if legacy else entry.get("argument_kind")
    if kind not in KINDS:
        raise _error(f"{key}.argument_kind", f"must be one of {', '.join(KINDS)}", kind)
    fields = {f.name for f in dataclasses.fields(CheckResult)} - {"condition", "details", "argument_kind"}
    known = {k: entry[k] for k in entry if k in fields}
    details = {k: v for k, v in entry.items() if k not in fields and k != "argument_kind"}
    try:
        return CheckResult(condition, status, known.get("margin"), known.get("witness"),
                           str(known.get("method", "")), str(known.get("message", "")), known.get("effort") or {},
                           known.get("seconds") or 0.0, details, kind,
                           **{k: v for k, v in known.items() if k not in _RESULT_KEYS})
    except ValueError as error:  # e.g. proved by a search: no certificate synverify writes
        raise _error(key, str(error)) from None


def result_from_json(condition: str, entry: dict, key: str = "result") -> CheckResult:
    """One CheckResult from its certificate entry (``argument_kind`` inferred when the entry has
    none, as in a /1 file)."""
    return _result(condition, entry, key, "argument_kind" not in _table(entry, key))


def _confirmation(name: str, entry, key: str):
    """A :class:`~synverify.simulation.confirm.Confirmation` from its JSON (a bound that JSON wrote
    as null, an infinite one, read back as ±inf: the aggregates then come out as written)."""
    import math

    from .simulation.confirm import ArcReport, Confirmation

    entry = _table(entry, key)
    fields = [f.name for f in dataclasses.fields(ArcReport)]
    unbounded = {"min_jump_drop_margin": math.inf, "min_constraint": math.inf,
                 "max_flow_increase": -math.inf, "max_mu_after_jump": -math.inf}
    arcs, notes = [], {}
    for k, arc in enumerate(entry.get("arcs") or []):
        arc = _table(arc, f"{key}.arcs[{k}]")
        values = {f: arc.get(f) for f in fields if f in arc}
        values.update({f: bound for f, bound in unbounded.items() if values.get(f) is None})
        values.update(failures=tuple(arc.get("failures") or ()), trouble=tuple(arc.get("trouble") or ()))
        try:
            arcs.append(ArcReport(**values))
        except TypeError:
            raise _error(f"{key}.arcs[{k}]", "must record every field of a simulated arc") from None
        if "notes" in arc:
            notes[values["label"]] = arc["notes"]
    try:
        status = Verdict(entry.get("status"))
    except ValueError:
        raise _error(f"{key}.status", "must be passed, falsified or inconclusive", entry.get("status")) from None
    return Confirmation(name, status, str(entry.get("message", "")), tuple(arcs), notes)


@dataclasses.dataclass(frozen=True)
class CriticalPoint:
    """One point of a critical set's ``critical_points``: where F = 0 was found, whether it is
    desired (its box proved to hold a point of 𝒜), V and μ_{V,Θ} there, ‖F‖, whether a Krawczyk
    box encloses it, and the two flags of a point next to 𝒜 that no box decided."""

    point: dict
    desired: bool
    V: float | None = None
    mu: float | None = None
    residual_F: float | None = None
    enclosed: bool = False
    near_desired_unproved: bool = False
    desired_undecided: bool = False

    @classmethod
    def from_json(cls, entry, key="critical_point") -> "CriticalPoint":
        entry = _table(entry, key)
        unknown = set(entry) - {f.name for f in dataclasses.fields(cls)}
        if unknown:
            raise _error(key, f"unknown key(s) {', '.join(sorted(unknown))}", entry)
        return cls(**{**entry, "point": _table(entry.get("point"), f"{key}.point")})

    def to_json(self) -> dict:
        flags = ("near_desired_unproved", "desired_undecided")
        return {k: v for k, v in dataclasses.asdict(self).items() if k not in flags or v}


@dataclasses.dataclass(frozen=True)
class PavingRecord:
    """An interval-engine paving of the search box (``details.interval_engine.box`` and T's
    components' ``box``): its status and counts, the proved volume, and, when stored, the
    search box and the pre-order string of its halvings (:func:`~synverify.proof.paving.leaves_of_tree`),
    and the interval library that decided its boxes."""

    status: str | None
    boxes: dict
    proved_volume: float | None
    root: tuple | None = None       # (lower, upper) of the search box
    preorder: str | None = None
    evaluator: str | None = None    # e.g. "crival 0.2.1 (ival)"

    @classmethod
    def from_json(cls, record, key="interval_engine.box") -> "PavingRecord":
        record = _table(record, key)
        tree = _table(record.get("tree") or {}, f"{key}.tree")
        root = tree.get("root") or {}
        return cls(record.get("status"), record.get("boxes") or {}, (record.get("volume") or {}).get("proved"),
                   (root.get("lower"), root.get("upper")) if root else None,
                   tree.get("preorder") if isinstance(tree.get("preorder"), str) else None,
                   record.get("evaluator") if isinstance(record.get("evaluator"), str) else None)


@dataclasses.dataclass(frozen=True)
class ExteriorRecord:
    """A compactified exterior's summary (``interval_engine_outside_box``, C2's ``outside_box``):
    status, regions, the scaling powers k by region, seconds and the evaluator it ran in."""

    status: str | None
    regions: int | None
    regions_proved: int | None
    scaling_powers: dict
    seconds: float
    evaluator: str

    @classmethod
    def from_json(cls, record, key="interval_engine_outside_box") -> "ExteriorRecord":
        record = _table(record, key)
        seconds = record.get("seconds", 0.0)
        if isinstance(seconds, bool) or not isinstance(seconds, (int, float)):
            raise _error(f"{key}.seconds", "must be a number", seconds)
        return cls(record.get("status"), record.get("regions"), record.get("regions_proved"),
                   record.get("scaling_powers") or {}, float(seconds), str(record.get("evaluator", "mpmath.iv")))


@dataclasses.dataclass
class Certificate:
    """One design's verification: verdicts per quadruple, the instance's sufficient conditions,
    the summary, the confirming simulations and the timings."""

    design: dict             # the [design] table: {"name": …} or {"module": …}
    parameters: dict
    seed: int
    budget: str
    results: dict            # quadruple name → {condition: CheckResult}
    sufficient: CheckResult | None
    summary: list
    paper_notes: list
    timings: dict
    confirmations: dict = dataclasses.field(default_factory=dict)  # name → Confirmation
    analytic: bool = False   # the design's own analytic arguments were attached (not engine-only)
    horizon: float | None = None  # the confirmations' flow time when verify --horizon replaced the budget's
    recorded_sha256: str | None = None  # the parameters' sha256 a file recorded: kept, so an edit shows

    @property
    def exit_code(self) -> int:
        return exit_code(self.results, self.confirmations)

    def critical_points(self, name: str) -> tuple:
        """The :class:`CriticalPoint` entries of quadruple ``name``'s critical set."""
        points = self.results[name]["Ψ"].details.get("critical_points") or []
        if not isinstance(points, list):
            raise _error(f"quadruples.{name}.critical_set.critical_points", "must be a list", points)
        return tuple(CriticalPoint.from_json(p, f"quadruples.{name}.critical_set.critical_points[{k}]")
                     for k, p in enumerate(points))

    def to_json(self) -> dict:
        quadruples = {}
        for name, results in self.results.items():
            quadruples[name] = {"conditions": {c: r.to_json() for c, r in results.items() if c != "Ψ"},
                                "critical_set": results["Ψ"].to_json()}
        return jsonable({
            "schema": SCHEMA, "synverify_version": __version__,
            "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            "design": self.design, "analytic_arguments": self.analytic, "seed": self.seed,
            "budget": self.budget, **({} if self.horizon is None else {"horizon": self.horizon}),
            "parameters": self.parameters,
            "parameters_sha256": self.recorded_sha256 or parameters_sha256(self.parameters), "quadruples": quadruples,
            "sufficient_conditions": None if self.sufficient is None else self.sufficient.to_json(),
            "confirmations": {name: c.to_json() for name, c in self.confirmations.items()},
            "summary": self.summary, "paper_notes": self.paper_notes, "timings": self.timings,
            "exit_code": self.exit_code})

    @classmethod
    def from_json(cls, data: dict) -> "Certificate":
        """The certificate a file's data records (as :func:`load_certificate` returns it, schema
        /1 or /2): every CheckResult with its Verdict and its ``argument_kind`` (a /1 file's
        inferred from its methods), the confirmations with their arcs. Its :meth:`to_json` gives
        the data back, but for ``created`` (and, from a /1 file, the schema and the kinds)."""
        legacy = data.get("schema") != SCHEMA
        results = {}
        for name, entry in _table(data.get("quadruples"), "quadruples").items():
            entry = _table(entry, f"quadruples.{name}")
            key = f"quadruples.{name}"
            conditions = _table(entry.get("conditions"), f"{key}.conditions")
            results[name] = {c: _result(c, r, f"{key}.conditions.{c}", legacy) for c, r in conditions.items()}
            results[name]["Ψ"] = _result("Ψ", entry.get("critical_set"), f"{key}.critical_set", legacy)
        sufficient = data.get("sufficient_conditions")
        confirmations = _table(data.get("confirmations") or {}, "confirmations")
        analytic = data.get("analytic_arguments", True)
        if not isinstance(analytic, bool):
            raise _error("analytic_arguments", "must be true or false", analytic)
        return cls(design=_table(data.get("design"), "design"), parameters=_table(data.get("parameters"), "parameters"),
                   seed=data.get("seed"), budget=data.get("budget"), results=results,
                   sufficient=None if sufficient is None else _result("S", sufficient, "sufficient_conditions",
                                                                      legacy),
                   summary=list(data.get("summary") or []), paper_notes=list(data.get("paper_notes") or []),
                   timings=dict(data.get("timings") or {}),
                   confirmations={n: _confirmation(n, c, f"confirmations.{n}") for n, c in confirmations.items()},
                   analytic=analytic, horizon=data.get("horizon"), recorded_sha256=data.get("parameters_sha256"))


def load_certificate(path) -> dict:
    """The JSON data of a certificate file, checked to be one of :data:`SCHEMAS` (a /1 file reads
    as the same :class:`Certificate`, its ``argument_kind`` inferred)."""
    from .tomlfile import MAX_CERTIFICATE_BYTES, read_text

    try:
        data = json.loads(read_text(path, what="certificate", limit=MAX_CERTIFICATE_BYTES))
    except json.JSONDecodeError as exc:
        raise ParameterError("certificate", f"is not JSON: {exc}", str(path)) from None
    if not isinstance(data, dict) or data.get("schema") not in SCHEMAS:
        found = data.get("schema") if isinstance(data, dict) else None
        raise ParameterError("certificate", f"is not a synverify certificate of schema {' or '.join(SCHEMAS)}",
                             found)
    for key in ("design", "parameters", "quadruples"):
        if key not in data:
            raise ParameterError(f"certificate.{key}", "missing: the file is not a complete certificate")
    return data


def verdicts_exit_code(data: dict) -> int:
    """The exit code a certificate's data gives by its verdicts, as `Certificate.exit_code` does
    (:func:`~synverify.checks.result.statuses_exit_code` of its conditions and confirmations)."""

    try:
        statuses = [checks["conditions"][c]["status"] for checks in data["quadruples"].values()
                    for c in CONDITIONS if c in checks["conditions"]]
        statuses += [c["status"] for c in (data.get("confirmations") or {}).values()]
        return statuses_exit_code([Verdict(status) for status in statuses])
    except (AttributeError, KeyError, TypeError, ValueError):
        raise ParameterError("certificate.quadruples", "missing or malformed verdicts: the file is not "
                             "a complete certificate") from None


LOCATION_KEYS = ("design_file", "builder_file")
"""Keys of a certificate's [design] table that say where its files were, not which design it is."""


def with_design_file(data: dict, design, path) -> dict:
    """``data`` whose [design] table also records where the files of a design of the user's own
    builder file were: ``design_file``, the design file's path relative to the certificate written
    at ``path`` (the table's ``module`` is relative to that file), and ``builder_file``, the
    builder's absolute path at verification. :func:`design_of` finds the builder from the first
    (the folder holding all three moved), else from the second (the certificate alone was copied
    elsewhere); ``builder_sha256`` makes sure it is the same code. Any other certificate is
    returned unchanged."""
    file, table = getattr(design, "design_file", None), data.get("design")
    if file is None or not isinstance(table, dict) or "module" not in table:
        return data
    try:
        where = os.path.relpath(file, Path(path).resolve().parent)
    except ValueError:  # another drive: only the absolute path leads there
        where = str(file)
    builder = design.spec.get("module", "").rpartition(":")[0]
    located = {"design_file": Path(where).as_posix()}
    if builder.endswith(".py"):
        located["builder_file"] = builder
    return {**data, "design": {**table, **located}}


def design_of(data: dict, path=None):
    """Rebuild the design a certificate's data records (same name, same parameters). A user's
    builder file is found relative to the design file, which ``design_file`` places relative to
    the certificate at ``path`` (without it: the certificate's folder; without ``path``: the
    working directory), else at ``builder_file``, where it was when verified; a builder whose
    source changed since (``builder_sha256``) is refused in one line naming it. Older
    certificates record the builder's absolute path, which is used."""
    from .registry import design_from_data

    if not isinstance(data.get("design"), dict):
        raise ParameterError("certificate.design", "must be the [design] table of the verified design",
                             data.get("design"))
    analytic = data.get("analytic_arguments", True)
    if not isinstance(analytic, bool):
        raise ParameterError("certificate.analytic_arguments", "must be true or false", analytic)
    table = dict(data["design"])
    design_file, builder_file = (table.pop(key, None) for key in LOCATION_KEYS)
    for key, value in zip(LOCATION_KEYS, (design_file, builder_file)):
        if value is not None and not isinstance(value, str):
            raise ParameterError(f"certificate.design.{key}", "must be a path (a string)", value)
    base = None
    if path:
        base = Path(path).resolve().parent
        if design_file is not None:
            base = (base / design_file).parent
    module = table.get("module")
    if isinstance(module, str) and module.partition(":")[0].endswith(".py"):
        builder = (base or Path.cwd()) / module.partition(":")[0]
        if not builder.is_file() and builder_file is not None and Path(builder_file).is_file():
            table["module"] = f"{builder_file}:{module.partition(':')[2]}"
        elif not builder.is_file():
            where = f"beside the design file {design_file}" if design_file else "relative to the certificate"
            raise ParameterError("certificate.design.module", f"the builder file is neither where the "
                                 f"certificate places it ({where}) nor where it was verified: keep the design "
                                 "file, its builder and the certificate together, or verify again", str(builder))
    return design_from_data({**data["parameters"], "design": table}, base, proofs=analytic)
