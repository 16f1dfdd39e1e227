"""Command line: ``synverify verify``, ``synverify simulate``, ``synverify report``,
``synverify recheck`` and ``synverify tune``, one module each (its options and its run);
:mod:`.parser` reads the command line, :mod:`.options` and :mod:`.common` hold what the
commands share.

One exit code means one thing (``docs/verdicts.md``): 0 every condition passed or proved, 1 some
condition falsified, 3 none falsified but some inconclusive, 2 a user mistake (exactly one line
on stderr, ``synverify: error: <key or option>: <rule> (got <value>)``, nothing else), 4 an
internal error, which is a bug in synverify (a line saying so, then the traceback).

Every input is checked before any work starts: the parameter file, each option, that every
requested controller's section exists, and that ``--json`` and ``--out`` can be written. This
package imports nothing heavy (numpy, scipy, sympy, matplotlib, flint) before the arguments are
parsed, so ``--help`` and ``--version`` are fast.
"""

from __future__ import annotations

import os
import sys

from ..errors import SynverifyError, UserCodeError, _one_line, shown
from .parser import COMMANDS, parse

__all__ = ["main", "run", "EXIT_PASSED", "EXIT_FALSIFIED", "EXIT_USAGE", "EXIT_INCONCLUSIVE", "EXIT_BUG",
           "INTERNAL_ERROR"]

EXIT_PASSED, EXIT_FALSIFIED, EXIT_USAGE, EXIT_INCONCLUSIVE, EXIT_BUG = 0, 1, 2, 3, 4
EXIT_INTERRUPTED = 130
EXIT_PIPE = 141  # as a shell reports a process that SIGPIPE ended: the output's reader left
INTERNAL_ERROR = "synverify: internal error — this is a bug in synverify, please report it"


def main(argv=None) -> int:
    """Run the command line on ``argv`` (default ``sys.argv[1:]``); returns the exit code.

    User mistakes (:class:`~synverify.errors.SynverifyError`) print one line and return 2; any
    other exception is a bug: a line saying so and the traceback on stderr, exit code 4.
    """
    args = None
    try:
        try:
            args = parse(argv)
        except SystemExit as exc:  # --help, --version
            return exc.code if isinstance(exc.code, int) else 0
        from ..cache import keep_hypothesis_here

        keep_hypothesis_here()
        return COMMANDS[args.command].run(args)
    except SynverifyError as exc:
        return _user_mistake(exc, getattr(args, "debug", False))
    except SystemExit as exc:  # synverify never exits from within: a design's own code did
        return _user_mistake(UserCodeError("design", f"the design's own code called sys.exit({shown(exc.code)}) "
                                           "during the run; a design's code must return, not exit"),
                             getattr(args, "debug", False), exc)
    except KeyboardInterrupt:
        print("synverify: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # the reader of the output left (… | head): nothing more to say
        return _output_closed()
    except Exception:  # noqa: BLE001 - anything else is a bug, reported as one
        import traceback

        print(INTERNAL_ERROR, file=sys.stderr)
        traceback.print_exc()
        return EXIT_BUG


def _user_mistake(exc, debug=False, cause=None) -> int:
    """Print the one line of a user mistake and return `EXIT_USAGE`. A failure of the user's own
    code (:class:`~synverify.errors.UserCodeError`) says that ``--debug`` shows where it came
    from; with ``--debug``, the traceback of what it raised comes first."""
    import traceback

    cause = exc.__cause__ if cause is None else cause
    if debug and cause is not None:
        traceback.print_exception(cause, file=sys.stderr)
    hint = "; run with --debug for the traceback" if isinstance(exc, UserCodeError) and not debug else ""
    print(f"synverify: error: {_one_line(exc)}{hint}", file=sys.stderr)
    return EXIT_USAGE


def _output_closed() -> int:
    """Point stdout at the null device (what is still buffered can go nowhere) and return
    `EXIT_PIPE`."""
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, sys.stdout.fileno())
    os.close(null)
    return EXIT_PIPE


def run() -> None:
    """The ``synverify`` command: :func:`main`, its output flushed, then the usual exit.

    Before it, every object is moved to the collector's permanent generation (``gc.freeze``):
    the interpreter's teardown then does not traverse sympy's and numpy's objects in its final
    collections, 0.04 s of CPU instead of 0.4 s after a quick verification of the paper preset
    (docs/performance.md). Exit handlers (the temporary directories') run, and threads the
    interpreter waits for are waited for, as on any exit.
    """
    import gc

    code = main()
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        code = _output_closed()
    except OSError as exc:  # e.g. stdout redirected to a full disk
        print(f"synverify: error: stdout: cannot write the output ({exc.strerror or exc})", file=sys.stderr)
        code = EXIT_USAGE
    gc.freeze()
    sys.exit(code if isinstance(code, int) and 0 <= code <= 255 else EXIT_BUG)
