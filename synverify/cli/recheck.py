"""``synverify recheck``: re-validate every proved claim of a certificate by another route
(:mod:`synverify.recheck`); exit 0 when every one re-checks, 1 otherwise."""

from __future__ import annotations

import json
from pathlib import Path

from .common import check_output, scheduled, write_text
from .options import add_scheduler, path_text


def add_parser(commands, common):
    recheck = commands.add_parser(
        "recheck", help="re-validate a certificate's proved claims with a second evaluator",
        description="Re-check every proved claim of a certificate (synverify verify --json) by "
        "another route than the one that proved it, on the design rebuilt from the certificate's "
        "parameters: Krawczyk zero enclosures and μ, c_κ in mpmath.iv (Ψ, C4, A1), Q ⪯ 0 in exact "
        "rationals and V̇ ≡ wᵀQw on random boxes (C3, a spot check), the design's analytic "
        "arguments re-run (same evaluator, not independent); and the parameters' sha256. Exit 0 "
        "when every proved claim re-checks, 1 otherwise (one line per claim).", **common)
    recheck.add_argument("certificate", metavar="CERT.json", type=path_text,
                         help="the certificate (JSON of synverify verify --json)")
    recheck.add_argument("--json", metavar="PATH", type=path_text,
                         help="write every claim and how it was re-checked here (checked writable "
                              "before any work)")
    add_scheduler(recheck)


def run(args) -> int:
    if args.json is not None:  # first, and never after the work; never over the certificate
        check_output("--json", args.json, directory=False, source=args.certificate)
    from ..certificate import load_certificate

    data = load_certificate(args.certificate)
    from ..recheck import recheck_certificate

    with scheduled(args):
        result = recheck_certificate(data, args.certificate)
    print(result.render())
    if args.json is not None:
        path = Path(args.json)
        write_text("--json", path, json.dumps(result.to_json(), indent=2, ensure_ascii=False))
        print(f"re-check written to {path}")
    return result.exit_code
