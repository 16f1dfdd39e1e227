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
:func:`load_certificate` reads one back and refuses a file that is not a certificate of this
schema with one :class:`~synverify.errors.ParameterError` line.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import time
from pathlib import Path

from . import __version__
from .checks.result import CONDITIONS, CheckResult, Verdict, exit_code, jsonable, statuses_exit_code
from .errors import ParameterError

__all__ = ["SCHEMA", "Certificate", "load_certificate", "verdicts_exit_code", "design_of", "with_design_file",
           "parameters_sha256"]

SCHEMA = "synverify-certificate/1"


def parameters_sha256(parameters) -> str:
    """sha256 (hex) of the canonical JSON of ``parameters``: plain JSON types (as the
    certificate writes them), sorted keys, no spaces, UTF-8. The same for the parameters of a
    design and for those a certificate file records, as long as nobody edited them."""
    canonical = json.dumps(json.loads(json.dumps(jsonable(parameters))), sort_keys=True,
                           separators=(",", ":"), ensure_ascii=False)
    return hashlib.sha256(canonical.encode("utf-8")).hexdigest()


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

    @property
    def exit_code(self) -> int:
        return exit_code(self.results, self.confirmations)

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
            "parameters_sha256": parameters_sha256(self.parameters), "quadruples": quadruples,
            "sufficient_conditions": None if self.sufficient is None else self.sufficient.to_json(),
            "confirmations": {name: c.to_json() for name, c in self.confirmations.items()},
            "summary": self.summary, "paper_notes": self.paper_notes, "timings": self.timings,
            "exit_code": self.exit_code})


def load_certificate(path) -> dict:
    """The JSON data of a certificate file, checked to be one of :data:`SCHEMA`."""
    from .tomlfile import MAX_CERTIFICATE_BYTES, read_text

    try:
        data = json.loads(read_text(path, what="certificate", limit=MAX_CERTIFICATE_BYTES))
    except json.JSONDecodeError as exc:
        raise ParameterError("certificate", f"is not JSON: {exc}", str(path)) from None
    if not isinstance(data, dict) or data.get("schema") != SCHEMA:
        found = data.get("schema") if isinstance(data, dict) else None
        raise ParameterError("certificate", f"is not a synverify certificate of schema {SCHEMA}",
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
