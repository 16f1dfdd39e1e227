"""Progress of a long command: a reporter object the checks tell what they are doing.

:class:`Reporter` does nothing (the default: a library call, a test, a pipe). :func:`reporter`
gives a :class:`TerminalReporter` when stderr is a terminal: one line on stderr, redrawn in
place, with the quadruple, the condition being decided, how many of the quadruple's conditions
are decided (a bar) and the work counted in the current one, e.g.

    [  31.2 s] hybrid Ψ  [███████░░░░░░░] 3/6 · 12,480 boxes

The checks are announced by :func:`synverify.verify.verify_quadruple` (:meth:`Reporter.begin`,
:meth:`Reporter.end`); anything else may report work done with the module function
:func:`advance` — a no-op unless a reporter is :func:`active` in this process — e.g. an interval
engine once per batch of boxes. A reporter is also a callable ``reporter(text)`` taking a free
status (the confirmations, the report's figures, simulate's runs, tune's stages).

What is shown never reaches a verdict: the clock here only paces the redraws.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import sys
import time

__all__ = ["Reporter", "TerminalReporter", "reporter", "as_reporter", "active", "activated", "advance"]

_REDRAW = 0.1  # seconds between two redraws for work counted (begin, end and texts redraw at once)
_BAR = 14


class Reporter:
    """The no-op reporter; :class:`TerminalReporter` draws what these calls say."""

    def __call__(self, text: str) -> None:
        """A free status line (replaces the condition's until the next :meth:`begin`)."""

    def begin(self, quadruple: str, condition: str, index: int, total: int) -> None:
        """``quadruple``'s ``condition`` starts; ``index`` of the ``total`` it has are done."""

    def end(self, quadruple: str, condition: str, status: str) -> None:
        """``quadruple``'s ``condition`` is decided: ``status`` (a verdict's value)."""

    def advance(self, count: int = 1, unit: str = "boxes") -> None:
        """``count`` more units of work done in the current step."""

    def clear(self) -> None:
        """Take the line off the terminal (before printing a result); the next call redraws it."""

    def close(self) -> None:
        """The command is done: :meth:`clear`."""
        self.clear()


class TerminalReporter(Reporter):
    """One status line on ``stream`` (a terminal), redrawn in place, cut to the terminal's
    width (a wrapped line could not be redrawn); silent in any other process than the one that
    made it (a forked worker shares the terminal)."""

    def __init__(self, stream):
        self.stream, self.pid = stream, os.getpid()
        self.start = time.perf_counter()
        self.head, self.done, self.total = "", 0, 0
        self.work: dict[str, int] = {}
        self.shown, self.drawn_at = False, -1.0

    def __call__(self, text):
        self.head, self.total, self.work = text, 0, {}
        self._draw()

    def begin(self, quadruple, condition, index, total):
        self.head, self.done, self.total, self.work = f"{quadruple} {condition}", index, total, {}
        self._draw()

    def end(self, quadruple, condition, status):
        self.head, self.done = f"{quadruple} {condition} {status}", self.done + 1
        self._draw()

    def advance(self, count=1, unit="boxes"):
        self.work[unit] = self.work.get(unit, 0) + int(count)
        if time.perf_counter() - self.drawn_at >= _REDRAW:
            self._draw()

    def line(self) -> str:
        """The status line as drawn (without the control characters)."""
        text = f"[{time.perf_counter() - self.start:6.1f} s] {self.head}"
        if self.total:
            filled = round(_BAR * self.done / self.total)
            text += f"  [{'█' * filled}{'░' * (_BAR - filled)}] {self.done}/{self.total}"
        for unit, count in self.work.items():
            text += f" · {count:,} {unit}"
        return text

    def _draw(self):
        if os.getpid() != self.pid:
            return
        width = shutil.get_terminal_size().columns - 1
        text = self.line()
        self.stream.write("\r\033[K" + (text if len(text) <= width else text[:max(width - 1, 0)] + "…"))
        self.stream.flush()
        self.shown, self.drawn_at = True, time.perf_counter()

    def clear(self):
        if self.shown and os.getpid() == self.pid:
            self.stream.write("\r\033[K")
            self.stream.flush()
            self.shown = False


def reporter(stream=None) -> Reporter:
    """A :class:`TerminalReporter` on ``stream`` (default stderr) when it is a terminal, else
    the no-op :class:`Reporter`: nothing is written to a pipe or a file."""
    stream = sys.stderr if stream is None else stream
    isatty = getattr(stream, "isatty", None)
    return TerminalReporter(stream) if isatty is not None and isatty() else Reporter()


class _Text(Reporter):
    """A plain ``progress(text)`` callable seen as a reporter: told each step's start."""

    def __init__(self, function):
        self.function = function

    def __call__(self, text):
        self.function(text)

    def begin(self, quadruple, condition, index, total):
        self.function(f"{quadruple} {condition}")


def as_reporter(progress) -> Reporter:
    """``progress`` as a :class:`Reporter`: None → the no-op one, a reporter → itself, any other
    callable ``progress(text)`` → told the text of each step."""
    if progress is None:
        return Reporter()
    return progress if isinstance(progress, Reporter) else _Text(progress)


_ACTIVE = Reporter()


def active() -> Reporter:
    """The reporter :func:`advance` reports to (the no-op one outside :func:`activated`)."""
    return _ACTIVE


@contextlib.contextmanager
def activated(progress: Reporter):
    """Make ``progress`` the :func:`active` reporter for the ``with`` block."""
    global _ACTIVE
    previous, _ACTIVE = _ACTIVE, progress
    try:
        yield progress
    finally:
        _ACTIVE = previous


def advance(count: int = 1, unit: str = "boxes") -> None:
    """The hook for long loops (e.g. an interval paving, once per batch of boxes): ``count``
    more ``unit`` done, shown on the active reporter's line; a no-op by default."""
    _ACTIVE.advance(count, unit)
