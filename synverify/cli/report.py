"""``synverify report``: verify a design (or read its certificate) and write a report:
index.html, report.md, report.pdf, certificate.json and figures/. The exit code is the
certificate's."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from ..errors import OptionError, OutputError, ParameterError, shown
from ..progress import reporter
from .common import VERDICTS, check_output, load, matching_certificate, require_sections, scheduled
from .options import CONTROLLERS, ENGINE_ONLY_HELP, SEED, add_scheduler, add_source, choice, path_text


def add_parser(commands, common):
    from ..search.budget import BUDGETS as efforts  # light: dataclasses only

    report = commands.add_parser("report", help="write a report of a certificate (HTML, Markdown, figures)",
                                 description="Verify a design (or read its certificate) and write "
                                 "a report: index.html (self-contained), report.md, certificate.json "
                                 "and figures/ (SVG and PNG). The exit code is the certificate's.",
                                 **common)
    add_source(report)
    report.add_argument("--certificate", metavar="CERT.json", type=path_text,
                        help="report this certificate of the design instead of verifying it "
                             "(refused unless it records the same design and parameters)")
    report.add_argument("--out", metavar="DIR", type=path_text, required=True,
                        help="the report's directory, e.g. reports/NAME (checked writable first)")
    report.add_argument("--format", type=_formats, default=("html", "md"), metavar="LIST",
                        help="any of html, md, pdf, comma-separated (default html,md): index.html, "
                             "report.md, report.pdf")
    report.add_argument("--log-time", action="store_true",
                        help="logarithmic time axis in the hybrid-time figure (default: automatic, "
                             "when every run settles in the first 5 %% of the horizon)")
    report.add_argument("--seed", type=SEED, default=None,
                        help="seed of every search (default 0; with --certificate the certificate's)")
    report.add_argument("--budget", type=choice(tuple(efforts)), default=None, metavar="NAME",
                        help="search effort: " + ", ".join(efforts) + " (default standard; with "
                             "--certificate the certificate's)")
    report.add_argument("--controller", type=choice(tuple(CONTROLLERS)), default=None, metavar="NAME",
                        help="which quadruples to verify, as for verify (default: hybrid, and smooth "
                             "if the file has a [smooth] section)")
    report.add_argument("--engine-only", action="store_true",
                        help=ENGINE_ONLY_HELP + " (without --certificate)")
    add_scheduler(report)


def _formats(text):
    parts = text.split(",") if isinstance(text, str) else []
    if not parts or any(p not in ("html", "md", "pdf") for p in parts) or len(set(parts)) != len(parts):
        raise argparse.ArgumentTypeError(f"must be a comma-separated list of html, md and pdf, each "
                                         f"once, e.g. html,md,pdf (got {shown(text)})")
    return tuple(parts)


def _report_command(args, data, default_controllers, design):
    """The command that writes this report again (verifying again, with the certificate's seed
    and budget)."""
    import shlex

    words = ["synverify", "report"]
    words += ["--preset", args.preset] if args.preset is not None else [args.file]
    words += ["--budget", str(data["budget"]), "--seed", str(data["seed"])]
    verified = tuple(data["quadruples"])
    if verified != default_controllers:
        chosen = next((name for name, value in CONTROLLERS.items() if value == verified), None)
        if chosen is not None:
            words += ["--controller", chosen]
    if tuple(args.format) != ("html", "md"):
        words += ["--format", ",".join(args.format)]
    if args.log_time:
        words.append("--log-time")
    if data.get("analytic_arguments") is False and design.has_proofs:
        words.append("--engine-only")
    words += ["--out", args.out]
    return " ".join(shlex.quote(w) for w in words)


def run(args) -> int:
    check_output("--out", args.out, directory=True)  # first, and never after the run
    if args.certificate is not None and args.engine_only:
        raise OptionError("--engine-only", "applies when report verifies; the certificate records how "
                          "it was verified: drop --engine-only", "--engine-only")
    if args.certificate is not None and args.scheduler is not None:
        raise OptionError("--scheduler", "applies when report verifies; a certificate given is read, "
                          "not verified: drop --scheduler", args.scheduler)
    design = load(args, proofs=not args.engine_only)
    default = ("hybrid", "smooth") if "smooth" in design.controllers else ("hybrid",)
    if args.certificate is not None:
        from ..certificate import load_certificate

        data = load_certificate(args.certificate)
        matching_certificate(design, data, args.certificate)
        for option, given, recorded in (("--budget", args.budget, data.get("budget")),
                                        ("--seed", args.seed, data.get("seed"))):
            if given is not None and given != recorded:
                raise OptionError(option, f"the certificate was verified with {option[2:]} "
                                  f"{shown(recorded)}; drop {option} or give that", given)
        if args.controller is not None and CONTROLLERS[args.controller] != tuple(data["quadruples"]):
            raise OptionError("--controller", "the certificate verified "
                              f"{', '.join(data['quadruples'])}; drop --controller", args.controller)
        from ..search.budget import budget

        budget(data.get("budget"))  # a certificate of an unknown budget: one line, before any work
        from ..certificate import verdicts_exit_code

        if data.get("exit_code") != verdicts_exit_code(data):  # report what the verdicts say
            raise ParameterError("certificate.exit_code", f"its verdicts give exit {verdicts_exit_code(data)}: "
                                 "the file was edited or damaged (synverify recheck checks one)",
                                 data.get("exit_code"))
        verify_seconds = float((data.get("timings") or {}).get("total") or 0.0)
        verb = "read"
    else:
        controllers = CONTROLLERS[args.controller] if args.controller else default
        require_sections(design, controllers, args.controller)
        from ..search.budget import budget
        from ..verify import certify

        seed = 0 if args.seed is None else args.seed
        with scheduled(args):
            progress = reporter()
            try:
                certificate = certify(design, controllers, budget(args.budget or "standard"), seed, progress)
            finally:
                progress.close()
        data = certificate.to_json()
        verify_seconds = certificate.timings["total"]
        verb = "verified"
    from ..certificate import with_design_file
    from ..report.page import write_report

    out = Path(args.out)
    data = with_design_file(data, design, out / "certificate.json")
    start = time.perf_counter()
    progress = reporter()
    try:
        timings = write_report(design, data, out, args.format, _report_command(args, data, default, design), progress,
                               log_time=True if args.log_time else None)
    except OSError as exc:  # checked writable first; the disk can still fill up
        raise OutputError("--out", f"cannot write here: {exc.strerror or exc}", str(out)) from None
    finally:
        progress.close()
    seconds = time.perf_counter() - start
    code = data["exit_code"]
    verdict = VERDICTS.get(code, "unknown")
    files = [f for f, fmt in (("index.html", "html"), ("report.md", "md"), ("report.pdf", "pdf"))
             if fmt in args.format]
    print(f"result: {verdict} (exit {code}); budget {data['budget']}, seed {data['seed']}")
    print(f"report written to {out}/: {', '.join(files + ['certificate.json'])}, figures/ "
          f"({len(list((out / 'figures').glob('*.svg')))} figures, SVG and PNG)")
    share = f" (+{100 * seconds / verify_seconds:.0f} %)" if verify_seconds > 0 else ""
    print(f"time: verification {verify_seconds:.1f} s ({verb}), report {seconds:.1f} s{share}: "
          f"simulation {timings['simulation']:.1f} s, figures {timings['figures']:.1f} s, "
          f"pages {timings['pages']:.1f} s")
    return code
