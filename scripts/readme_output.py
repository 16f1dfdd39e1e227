"""Regenerate the README's sample output from the real command.

The README marks the block it shows as the output of a command::

    <!-- output:begin synverify verify --preset paper --budget quick -->
    ```text
    …
    ```
    <!-- output:end -->

This script runs that command (with the current interpreter, ``python -m synverify.cli``),
drops the lines that carry timings — they change from run to run — and writes the rest between
the markers. ``--check`` only compares, and exits 1 if the README is stale.

Usage, from the repository root::

    python scripts/readme_output.py            # rewrite the block in README.md
    python scripts/readme_output.py --check    # exit 1 if it differs from the real output
"""

from __future__ import annotations

import argparse
import re
import shlex
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"

BEGIN = re.compile(r"^<!-- output:begin (?P<command>.+?) -->\n", re.M)
END = "<!-- output:end -->"
TIMING = re.compile(r"\b\d+(?:\.\d+)? s\b")
"""A duration such as ``6.6 s``: lines holding one are left out of the block."""

EXIT_CODES = (0, 1, 3)
"""What the command may return and still be shown: all passed, some falsified, some inconclusive."""


def marked_block(text: str):
    """(command, start, end, current block text) of the marked block in ``text``."""
    match = BEGIN.search(text)
    if match is None:
        raise SystemExit("README.md has no '<!-- output:begin COMMAND -->' marker")
    end = text.find(END, match.end())
    if end < 0:
        raise SystemExit(f"README.md has no {END!r} after the begin marker")
    return match["command"], match.end(), end, text[match.end():end]


def run(command: str) -> str:
    """The stdout of ``command`` (which must start with ``synverify``), run in this interpreter."""
    words = shlex.split(command)
    if not words or words[0] != "synverify":
        raise SystemExit(f"the marked command must start with 'synverify', got {command!r}")
    done = subprocess.run([sys.executable, "-m", "synverify.cli", *words[1:]], cwd=ROOT,
                          capture_output=True, text=True, encoding="utf-8")
    if done.returncode not in EXIT_CODES:
        raise SystemExit(f"{command!r} exited with {done.returncode}:\n{done.stderr}")
    return done.stdout


def shown(output: str) -> str:
    """The output as the README shows it: without timing lines and trailing blanks."""
    lines = [line.rstrip() for line in output.splitlines() if not TIMING.search(line)]
    while lines and not lines[-1]:
        lines.pop()
    return "\n".join(lines)


def block_text(block: str) -> str:
    """The content of the fenced block between the markers, normalized like :func:`shown`."""
    lines = block.strip("\n").splitlines()
    if len(lines) < 2 or not lines[0].startswith("```") or lines[-1] != "```":
        raise SystemExit("the marked block must be one fenced code block")
    return shown("\n".join(lines[1:-1]))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare only; exit 1 if stale")
    args = parser.parse_args(argv)
    text = README.read_text(encoding="utf-8")
    command, start, end, block = marked_block(text)
    fresh = shown(run(command))
    if args.check:
        if block_text(block) != fresh:
            print(f"README.md's output block is stale; run: python {Path(__file__).name}", file=sys.stderr)
            return 1
        return 0
    README.write_text(text[:start] + "```text\n" + fresh + "\n```\n" + text[end:], encoding="utf-8")
    print(f"README.md: output of {command!r} written ({fresh.count(chr(10)) + 1} lines)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
