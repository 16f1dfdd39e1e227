"""The progress line: nothing when stderr is not a terminal (tests and pipes stay clean), on a
terminal one line naming the quadruple, the condition being decided and the work counted."""

import io
import os
import pty
import select
import subprocess
import sys

import pytest

from synverify import progress
from synverify.registry import preset_design
from synverify.search.budget import budget
from synverify.verify import verify_quadruple


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def _read_all(fd, process):
    out = b""
    while True:
        ready, _, _ = select.select([fd], [], [], 1.0)
        if ready:
            try:
                chunk = os.read(fd, 65536)
            except OSError:  # the child closed its side
                break
            if not chunk:
                break
            out += chunk
        elif process.poll() is not None:
            break
    return out.decode("utf-8", "replace")


def test_no_reporter_output_off_a_terminal():
    stream = io.StringIO()
    reporter = progress.reporter(stream)
    assert type(reporter) is progress.Reporter
    reporter.begin("hybrid", "Ψ", 3, 6)
    reporter.advance(100)
    reporter("report: figure maps")
    reporter.close()
    assert stream.getvalue() == ""


def test_terminal_line_names_quadruple_condition_and_work():
    stream = _Terminal()
    reporter = progress.reporter(stream)
    assert isinstance(reporter, progress.TerminalReporter)
    reporter.begin("hybrid", "Ψ", 3, 6)
    with progress.activated(reporter):
        progress.advance(40)  # the engines' hook reaches the active reporter
    progress.advance(1000)   # and only it: outside the block the no-op one
    assert "hybrid Ψ" in reporter.line() and "3/6" in reporter.line() and "40 boxes" in reporter.line()
    reporter.end("hybrid", "Ψ", "proved")
    assert "4/6" in reporter.line()
    reporter.close()
    written = stream.getvalue()
    assert written.startswith("\r\033[K[") and written.endswith("\r\033[K")
    assert "\n" not in written  # one line, redrawn in place


def test_verify_quadruple_announces_each_check():
    """Every condition of the circle design's hybrid quadruple starts and ends on the line, in
    the order they run, with the count of those done."""
    q = preset_design("circle").hybrid
    events = []

    class Recorder(progress.Reporter):
        def begin(self, quadruple, condition, index, total):
            events.append(("begin", quadruple, condition, index, total))

        def end(self, quadruple, condition, status):
            events.append(("end", quadruple, condition, status))

    results = verify_quadruple(q, budget("quick"), 0, progress=Recorder())
    begun = [e for e in events if e[0] == "begin"]
    assert [e[2] for e in begun] == ["T", "C3", "C1", "C2", "Ψ", "C4"]
    assert [e[3] for e in begun] == list(range(6)) and {e[4] for e in begun} == {6}
    assert [(e[2], e[3]) for e in events if e[0] == "end"] == [(c, results[c].status.value) for c in
                                                              ("T", "C3", "C1", "C2", "Ψ", "C4")]


def _verify_command():
    return [sys.executable, "-m", "synverify.cli", "verify", "--preset", "circle", "--budget", "quick",
            "--no-simulate"]


@pytest.mark.skipif(not hasattr(pty, "openpty"), reason="needs a pseudo-terminal")
def test_verify_shows_its_progress_on_a_pseudo_terminal_and_nothing_in_a_pipe(tmp_path):
    master, slave = pty.openpty()
    try:
        shown = subprocess.Popen(_verify_command(), cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=slave)
        os.close(slave)
        terminal = _read_all(master, shown)
        shown.wait(timeout=600)
    finally:
        os.close(master)
    for condition in ("T", "C3", "C1", "C2", "Ψ", "C4"):
        assert f"hybrid {condition}" in terminal
    assert "/6" in terminal and terminal.rstrip(" ").endswith("\r\033[K")  # the line is cleared at the end
    piped = subprocess.run(_verify_command(), cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert piped.returncode == shown.returncode
    assert piped.stderr == ""
