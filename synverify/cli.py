"""Command line: ``synverify verify`` (and, later, ``simulate``).

Exit codes: 0 every condition passed or proved, 1 some condition falsified, 3 none falsified
but some inconclusive, 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from . import __version__
from .errors import SynverifyError
from .verify import CONDITIONS

__all__ = ["main"]

CONTROLLERS = {"hybrid": ("hybrid",), "smooth": ("smooth",), "backstepping": ("backstepping",),
               "both": ("hybrid", "smooth"), "all": ("hybrid", "smooth", "backstepping")}


class Progress:
    """One status line on a terminal (stderr), shown once a run has taken more than ~2 s."""

    def __init__(self, stream=sys.stderr, after=2.0):
        self.stream, self.after, self.start = stream, after, time.perf_counter()
        self.live = stream.isatty()
        self.shown = False

    def __call__(self, text):
        elapsed = time.perf_counter() - self.start
        if self.live and elapsed >= self.after:
            self.stream.write(f"\r\033[K[{elapsed:5.1f} s] checking {text} …")
            self.stream.flush()
            self.shown = True

    def close(self):
        if self.shown:
            self.stream.write("\r\033[K")
            self.stream.flush()


def _parser():
    parser = argparse.ArgumentParser(prog="synverify", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"synverify {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)
    verify = commands.add_parser("verify", help="certify or falsify a design's conditions")
    source = verify.add_mutually_exclusive_group(required=True)
    source.add_argument("file", nargs="?", help="parameter file (TOML, format of DESIGN.md)")
    source.add_argument("--preset", help="built-in parameter set: paper or fig2")
    verify.add_argument("--json", metavar="PATH", help="write the JSON certificate here")
    verify.add_argument("--seed", type=int, default=0, help="seed of every search (default 0)")
    verify.add_argument("--budget", choices=("quick", "standard", "thorough"), default="standard")
    verify.add_argument("--controller", choices=tuple(CONTROLLERS), default="both",
                        help="which quadruples to verify (default both = hybrid and smooth)")
    return parser


def _load(args):
    from .navigation.params import load_parameters, preset

    return preset(args.preset) if args.preset else load_parameters(args.file)


def _short(value, digits=4):
    return "—" if value is None else f"{value:.{digits}g}"


def _witness(witness):
    if not witness:
        return "—"
    return "(" + ", ".join(f"{k}={v:.4g}" for k, v in witness.items()) + ")"


def _how(result):
    method = result.method
    if result.status.value == "proved":
        return method.split(";")[0]
    return method.split(";")[-1].strip()[:60]


def render_table(certificate) -> str:
    """The ten-second summary: condition, verdict, margin, witness, how."""
    lines = []
    for name, results in certificate.results.items():
        lines.append(f"── {name} quadruple " + "─" * 50)
        lines.append(f"{'cond':<5}{'verdict':<14}{'margin':>12}  witness / how")
        for condition in CONDITIONS + ("Ψ",):
            r = results[condition]
            extra = ""
            if condition == "C4":
                extra = f"gap {_short(r.details.get('gap'), 6)} vs δ {r.details['delta']:g}; "
            if condition == "A1":
                extra = f"c_κ {_short(r.details.get('c_kappa'), 6)}; "
            if condition == "Ψ":
                points = r.details["critical_points"]
                extra = f"{sum(not p['desired'] for p in points)} undesired, {sum(p['desired'] for p in points)} desired; "
            lines.append(f"{condition:<5}{r.status.value:<14}{_short(r.margin):>12}  {extra}"
                         f"{_witness(r.witness) if condition not in ('Ψ',) else ''}")
            lines.append(f"{'':<31}{_how(r)}")
    if certificate.sufficient is not None:
        s = certificate.sufficient
        lines.append("── paper's sufficient conditions (S) " + "─" * 33)
        for row in s.details["rows"]:
            mark = {True: "holds", False: "FAILS", None: "undecided"}[row["holds"]]
            direct = "" if row["direct"] is None or row["direct"]["value"] is None else f"   direct {row['direct']['name']} = {_short(row['direct']['value'], 6)}"
            bound = row["paper_bound"]
            bound = _short(bound, 6) if isinstance(bound, float) else bound
            lines.append(f"  {mark:<10}{row['condition']}  [bound {bound}]{direct}")
    lines.append("── what it means " + "─" * 53)
    lines.extend("  " + s for s in certificate.summary)
    return "\n".join(lines)


def _verify(args) -> int:
    from .navigation.certify import certify_design
    from .navigation.model import build_design
    from .search.budget import budget

    params = _load(args)
    progress = Progress()
    try:
        design = build_design(params)
        certificate = certify_design(design, CONTROLLERS[args.controller], budget(args.budget),
                                     args.seed, progress)
    finally:
        progress.close()
    print(render_table(certificate))
    verdict = {0: "every condition passed or proved", 1: "some condition is FALSIFIED",
               3: "no condition falsified, some inconclusive"}[certificate.exit_code]
    print(f"\nresult: {verdict} (exit {certificate.exit_code}); budget {args.budget}, seed {args.seed}, "
          f"{certificate.timings['total']:.1f} s")
    if args.json:
        path = Path(args.json)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(certificate.to_json(), indent=2, ensure_ascii=False), encoding="utf-8")
        print(f"certificate written to {path}")
    return certificate.exit_code


def main(argv=None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        if args.command == "verify":
            return _verify(args)
    except SynverifyError as exc:
        print(f"synverify: error: {exc}", file=sys.stderr)
        return 2
    except ValueError as exc:  # bad option values that are not parameter errors (e.g. controller)
        print(f"synverify: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
