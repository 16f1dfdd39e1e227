"""``synverify verify``: certify or falsify a design's conditions C1–C4, A1 and T, then simulate
to confirm; the table on stdout, the certificate with ``--json``; exit 0, 1 or 3 by its verdicts."""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import OptionError
from ..progress import reporter
from .common import VERDICTS, check_output, load, require_sections, scheduled, write_text
from .options import CONTROLLERS, ENGINE_ONLY_HELP, SEED, add_scheduler, add_source, choice, flow_time, path_text

def add_parser(commands, common):
    from ..cache import NoCache  # light: stdlib only
    from ..search.budget import BUDGETS as efforts  # light: dataclasses only

    verify = commands.add_parser("verify", help="certify or falsify a design's conditions",
                                 description="Certify or falsify C1–C4, A1 and T of a design (a preset, "
                                 "a parameter file or a user's own module), then simulate to confirm.", **common)
    add_source(verify)
    verify.add_argument("--json", metavar="PATH", type=path_text,
                        help="write the JSON certificate here (checked writable before any work)")
    verify.add_argument("--seed", type=SEED, default=0,
                        help="seed of every search (default 0): same seed, same verdicts")
    verify.add_argument("--budget", type=choice(tuple(efforts)), default="standard", metavar="NAME",
                        help="search effort of every check: " + ", ".join(
                            f"{b.name} ({b.samples} samples, {b.starts} optimizer starts, {b.arcs} "
                            "confirming arcs" + (", the default)" if b.name == "standard" else ")")
                            for b in efforts.values()))
    verify.add_argument("--controller", type=choice(tuple(CONTROLLERS)), default=None, metavar="NAME",
                        help="which quadruples to verify: hybrid (Prop. 3), smooth (Prop. 4, needs "
                             "[smooth]), backstepping (Prop. 2, needs [backstepping]), both (hybrid "
                             "and smooth) or all three; default: hybrid, and smooth if the file has "
                             "a [smooth] section")
    verify.add_argument("--no-simulate", action="store_true",
                        help="skip the confirming simulations")
    verify.add_argument("--horizon", type=flow_time, default=None, metavar="SECONDS",
                        help="flow time of each confirming simulation, in (0, 1e12] (default: the "
                             "budget's, " + ", ".join(f"{b.name} {b.horizon:g} s" for b in efforts.values())
                             + "); recorded in the certificate")
    verify.add_argument("--no-cache", action=NoCache)
    verify.add_argument("--engine-only", action="store_true", help=ENGINE_ONLY_HELP)
    verify.add_argument("--claim", type=choice(("theorem", "region")), default="theorem", metavar="WHAT",
                        help="what T is judged on: theorem (every state of ∂𝒳, as Theorems 1–3 state "
                             "it; the default) or region (the sublevel set below the certified start "
                             "level c*, for a construction whose T fails beyond it)")
    add_scheduler(verify)


def run(args) -> int:
    if args.json is not None:  # first: cheaper than building the design, and never after the run
        check_output("--json", args.json, directory=False, source=args.file)
    if args.horizon is not None and args.no_simulate:
        raise OptionError("--horizon", "sets the confirming simulations' flow time, which --no-simulate "
                          "skips: drop one of them", args.horizon)
    design = load(args, proofs=not args.engine_only)
    chosen = args.controller or ("both" if "smooth" in design.controllers else "hybrid")
    controllers = CONTROLLERS[chosen]
    require_sections(design, controllers, args.controller)

    from ..verify import certify

    effort = _budget(args)
    with scheduled(args) as runner:
        progress = reporter()
        try:
            certificate = certify(design, controllers, effort, args.seed, progress,
                                  simulate=not args.no_simulate, claim=args.claim)
        finally:
            progress.close()
        where = runner.description if runner.distributed else None
    certificate.horizon = args.horizon
    from ..report.table import render_table

    print(render_table(certificate))
    verdict = VERDICTS[certificate.exit_code]
    horizon = "" if args.horizon is None else f", horizon {args.horizon:g} s"
    print(f"\nresult: {verdict} (exit {certificate.exit_code}); budget {args.budget}{horizon}, seed {args.seed}, "
          f"{certificate.timings['total']:.1f} s" + ("" if where is None else f"; the pavings ran on a {where}"))
    if args.json is not None:
        from ..certificate import with_design_file

        path = Path(args.json)
        data = with_design_file(certificate.to_json(), design, path)
        write_text("--json", path, json.dumps(data, indent=2, ensure_ascii=False))
        print(f"certificate written to {path}")
    return certificate.exit_code


def _budget(args):
    """The budget ``--budget`` names, with ``--horizon`` (when given) as its confirmation horizon."""
    import dataclasses

    from ..search.budget import budget

    chosen = budget(args.budget)
    return chosen if args.horizon is None else dataclasses.replace(chosen, horizon=args.horizon)
