"""Certificates: everything a verification established, as an object and as versioned JSON.

The JSON form (``schema`` = :data:`SCHEMA`) records the design's name and plain parameters
and whether its analytic arguments took part (``analytic_arguments``; false for
``verify --engine-only``), so a certificate rebuilds its design (:func:`design_of`) as it was
verified, and every verdict with its evidence;
``parameters_sha256`` (:func:`parameters_sha256`) lets ``synverify recheck`` tell parameters
edited after the verification.
:func:`load_certificate` reads one back and refuses a file that is not a certificate of this
schema with one :class:`~synverify.errors.ParameterError` line.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import time

from . import __version__
from .checks.result import CheckResult, Verdict, jsonable
from .errors import ParameterError

__all__ = ["SCHEMA", "Certificate", "load_certificate", "verdicts_exit_code", "design_of", "parameters_sha256"]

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

    @property
    def exit_code(self) -> int:
        from .verify import exit_code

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
            "budget": self.budget,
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
    (:func:`~synverify.verify.statuses_exit_code` of its conditions and confirmations)."""
    from .verify import CONDITIONS, statuses_exit_code

    try:
        statuses = [checks["conditions"][c]["status"] for checks in data["quadruples"].values()
                    for c in CONDITIONS if c in checks["conditions"]]
        statuses += [c["status"] for c in (data.get("confirmations") or {}).values()]
        return statuses_exit_code([Verdict(status) for status in statuses])
    except (AttributeError, KeyError, TypeError, ValueError):
        raise ParameterError("certificate.quadruples", "missing or malformed verdicts: the file is not "
                             "a complete certificate") from None


def design_of(data: dict):
    """Rebuild the design a certificate's data records (same name, same parameters)."""
    from .registry import design_from_data

    if not isinstance(data.get("design"), dict):
        raise ParameterError("certificate.design", "must be the [design] table of the verified design",
                             data.get("design"))
    analytic = data.get("analytic_arguments", True)
    if not isinstance(analytic, bool):
        raise ParameterError("certificate.analytic_arguments", "must be true or false", analytic)
    return design_from_data({**data["parameters"], "design": data["design"]}, proofs=analytic)
