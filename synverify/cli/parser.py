"""The command line read: one parser of every command (each module of this package adds its
own), and every argparse error turned into one :class:`~synverify.errors.OptionError` line."""

from __future__ import annotations

import argparse
import re
import sys

from .. import __version__
from ..errors import OptionError
from ..registry import PRESETS  # stdlib only, cheap
from . import recheck, report, simulate, tune, verify
from .options import NUMBER, close_match

COMMANDS = {"verify": verify, "simulate": simulate, "report": report, "recheck": recheck, "tune": tune}
"""Each command's module: ``add_parser(commands, common)`` and ``run(args) -> exit code``."""

EPILOG = """\
exit codes:
  0  every condition passed or proved (simulate: every run done; recheck: every
     proved claim of the certificate re-checks)
  1  some condition falsified (verify; its certificate says which and why), or
     some proved claim does not re-check (recheck; one line per claim)
  2  bad input: one line "synverify: error: <key or option>: <rule> (got <value>)"
  3  no condition falsified, some inconclusive
  4  internal error: a bug in synverify (a line saying so, then the traceback)
parameter files: docs/format.md; verdicts and exit codes: docs/verdicts.md"""

# argparse's messages (Python 3.11–3.13), matched only when there is an error to translate
_REQUIRED = r"the following arguments are required: (.+)"
_ONE_OF = r"one of the arguments (.+) is required"
_ARGUMENT = r"(?s)argument (\S+?): (.*)"
_INVALID_CHOICE = r"(?s)invalid choice: (.+?) \(choose from (.+)\)"
_NOT_ALLOWED = r"not allowed with argument (.+)"
_AMBIGUOUS = r"ambiguous option: (\S+?) could match (.+)"


def _usage_error(message) -> OptionError:
    """argparse's message as an :class:`OptionError` naming the option (one line)."""
    if m := re.fullmatch(_REQUIRED, message):
        name = m.group(1).split(", ")[0]
        if name in ("COMMAND", "command"):
            return OptionError("command", "missing; give verify, simulate, report, recheck or tune (see "
                               "synverify --help)")
        return OptionError(name, "missing; see --help")
    if m := re.fullmatch(_ONE_OF, message):
        return OptionError("file", "missing; give a parameter file (TOML) or --preset "
                           + "|".join(PRESETS))
    if m := re.fullmatch(_AMBIGUOUS, message):
        return OptionError(m.group(1).split("=")[0], f"ambiguous option; could be {m.group(2)}")
    if m := re.fullmatch(_ARGUMENT, message):
        name, rest = m.group(1), m.group(2)
        if name in ("COMMAND", "command"):
            name = "command"
        if c := re.fullmatch(_INVALID_CHOICE, rest):
            choices = [s.strip("'\"") for s in c.group(2).split(", ")]
            value = c.group(1).strip("'\"")
            close = close_match(value, choices)
            hint = f"; did you mean {close}?" if close else ""
            return OptionError(name, f"must be one of {', '.join(choices)}{hint}", value)
        if n := re.fullmatch(_NOT_ALLOWED, rest):
            other = n.group(1)
            other = "a parameter file" if other == "file" else other
            return OptionError(name, f"not allowed together with {other}; give one of them")
        if rest in ("expected one argument", "expected at least one argument"):
            return OptionError(name, f"expects a value (write {name}=VALUE for a value starting with -)")
        return OptionError(name, rest)
    return OptionError("command line", message)


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one-line :class:`OptionError` s (no usage block)."""

    def error(self, message):
        raise _usage_error(message)


_PARSER = []


def parser():
    """The parser, built once per process (argparse parsers keep no state between parses)."""
    if not _PARSER:
        _PARSER.append(build_parser())
    return _PARSER[0]


def build_parser():
    top = _Parser(prog="synverify", description="Check synergistic hybrid feedback designs "
                  "(Wang & Tayebi, IEEE TAC 2024): verify certifies or falsifies conditions "
                  "C1–C4, A1 and T of a design, simulate runs its closed loops, report writes "
                  "a report, recheck re-validates a certificate's proved claims with a second "
                  "evaluator, tune chooses γ_θ, Θ, δ (and the smoothing) for the largest certified "
                  "gap.", epilog=EPILOG,
                  formatter_class=argparse.RawDescriptionHelpFormatter, allow_abbrev=False)
    top.add_argument("--version", action="version", version=f"synverify {__version__}")
    commands = top.add_subparsers(dest="command", required=True, metavar="COMMAND",
                                  parser_class=_Parser)
    common = dict(epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter,
                  allow_abbrev=False)
    for module in COMMANDS.values():
        module.add_parser(commands, common)
    for command in commands.choices.values():
        command.add_argument("--debug", action="store_true",
                             help="on a mistake in your design's own code (a builder that raises), print "
                                  "the full traceback before the one-line message")
    return top


def _unknown_option(top, argv):
    """An OptionError for the first option that ``argv``'s command does not have, if any.

    Looked for before argparse runs: argparse would take the value after an unknown option for
    the parameter file and report a conflict with --preset instead of naming the typo.
    """
    commands = top._subparsers._group_actions[0].choices  # noqa: SLF001 - argparse has no API
    current, name = top, "synverify"
    tokens = iter(argv)
    for token in tokens:
        if token == "--":
            return None
        if not token.startswith("-") or token == "-" or NUMBER.fullmatch(token.split(",")[0]):
            if current is top:
                if token not in commands:
                    return None  # argparse names the bad command
                current, name = commands[token], f"synverify {token}"
            continue
        option = token.split("=", 1)[0]
        actions = {s: a for a in current._actions for s in a.option_strings}  # noqa: SLF001
        if option not in actions:
            close = close_match(option, actions)
            hint = f"; did you mean {close}?" if close else f"; see {name} --help"
            return OptionError(option, f"unknown option of {name}{hint}")
        if actions[option].nargs is None and "=" not in token:
            next(tokens, None)  # the option's value
    return None


def parse(argv):
    """The parsed ``argv`` (default ``sys.argv[1:]``); a mistake raises one OptionError."""
    argv = sys.argv[1:] if argv is None else list(argv)
    top = parser()
    unknown = _unknown_option(top, argv)
    if unknown is not None:
        raise unknown
    args, extras = top.parse_known_args(argv)
    if extras:
        raise OptionError(args.command, "unexpected extra argument; give one parameter file", extras[0])
    return args
