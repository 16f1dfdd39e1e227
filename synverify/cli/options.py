"""Option values and the options several commands share: ASCII only (float("１２") and
int("1_000") are Python's, not a command line's); each refusal is argparse's one-line error."""

from __future__ import annotations

import argparse
import math
import re

from ..errors import shown
from ..registry import PRESETS  # stdlib only, cheap

CONTROLLERS = {"hybrid": ("hybrid",), "smooth": ("smooth",), "backstepping": ("backstepping",),
               "both": ("hybrid", "smooth"), "all": ("hybrid", "smooth", "backstepping")}
"""What ``--controller`` of verify and report names: the quadruples verified."""

MAX_VALUE = 1e12         # |X|, |Y| of --x0 and --T: the parameter files' magnitude rule
MAX_JUMPS = 10 ** 9
MAX_SEED = 2 ** 32 - 1

ENGINE_ONLY_HELP = ("prove with the generic engine alone: leave out the design's own analytic arguments "
                    "(the presets' hand-written proofs of §IV); a user's design has none")

NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?", re.ASCII)
_INTEGER = re.compile(r"[+-]?[0-9]+", re.ASCII)


def ascii_number(text):
    """The float of an ASCII decimal literal, or None (no 'inf', 'nan', '_', full-width digits)."""
    if not isinstance(text, str) or not NUMBER.fullmatch(text):
        return None
    value = float(text)
    return value if math.isfinite(value) else None


def flow_time(text):
    value = ascii_number(text)
    if value is None or not 0 < value <= MAX_VALUE:
        raise argparse.ArgumentTypeError(f"must be a number of seconds in (0, 1e12], ASCII digits "
                                         f"(got {shown(text)})")
    return value


def integer(name, lo, hi, what):
    def parse(text):
        if isinstance(text, str) and _INTEGER.fullmatch(text):
            value = int(text)
            if lo <= value <= hi:
                return value
        raise argparse.ArgumentTypeError(f"must be {what}, ASCII digits (got {shown(text)})")
    parse.__name__ = name
    return parse


SEED = integer("seed", 0, MAX_SEED, "an integer in [0, 2^32 − 1]")
"""The type of every ``--seed``."""


def close_match(text, choices):
    import difflib

    close = difflib.get_close_matches(str(text), list(choices), n=1, cutoff=0.6)
    return close[0] if close and close[0] != text else None


def choice(choices, what="one of"):
    def parse(text):
        if text in choices:
            return text
        close = close_match(text, choices)
        hint = f"; did you mean {close}?" if close else ""
        raise argparse.ArgumentTypeError(f"must be {what} {', '.join(choices)}{hint} (got {shown(text)})")
    parse.__name__ = "choice"
    return parse


def path_text(text):
    if not isinstance(text, str) or text == "":
        raise argparse.ArgumentTypeError(f"must be a non-empty path (got {shown(text)})")
    if "\x00" in text:
        raise argparse.ArgumentTypeError(f"must not contain a NUL byte (got {shown(text)})")
    return text


def add_scheduler(command, default="this process"):
    """``--scheduler`` and ``--workers``: where the interval engine's pavings run (synverify.cluster)."""
    command.add_argument("--scheduler", metavar="ADDRESS", default=None,
                         help="where the interval engine's Krawczyk pavings run: a Dask scheduler's "
                              "address (tcp://HOST:PORT), 'local' for a local cluster of --workers "
                              f"processes, or 'inprocess' (default: {default}); the verdicts and "
                              "certificate are the same wherever they run")
    command.add_argument("--workers", type=integer("workers", 1, 64, "an integer in [1, 64]"), default=None,
                         help="workers of the local cluster (default: min(4, CPUs))")


def add_source(command):
    """The design a command reads: a parameter file or ``--preset`` (exactly one)."""
    source = command.add_mutually_exclusive_group(required=True)
    source.add_argument("file", nargs="?", type=path_text,
                        help="design file (TOML, docs/format.md; its [design] table names the "
                             "design, none means the paper's navigation instance)")
    source.add_argument("--preset", type=choice(PRESETS, "one of the presets"), metavar="NAME",
                        help="built-in design file: " + ", ".join(PRESETS))
