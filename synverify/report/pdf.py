"""``report.pdf``: the verdicts as text pages, then every figure on a page of its own, written
with matplotlib's PdfPages from the same Figure objects the SVG and PNG files come from (no
browser needed; vector output; no date or producer in the metadata, so the bytes repeat)."""

from __future__ import annotations

import textwrap

from .plots import plain_figure
from .table import RESULT

__all__ = ["write_pdf", "verdict_lines"]

_PAGE = (8.27, 11.69)  # A4 portrait, inches
_LINES_PER_PAGE = 78
_WIDTH = 110  # characters per line at 7.5 pt monospace


def verdict_lines(data, title) -> list:
    """The first pages' text: the result, one line per condition of every quadruple (verdict,
    margin, method), then the summary."""
    code = data.get("exit_code")
    lines = [title, "", f"Result: {RESULT.get(code, 'unknown')} (exit code {code}); budget {data['budget']}, "
             f"seed {data['seed']}.", ""]
    for name, q in data["quadruples"].items():
        lines += [f"{name} quadruple", f"  {'cond':<5}{'verdict':<14}{'margin':>12}  method"]
        for condition, r in q["conditions"].items():
            margin = "—" if r.get("margin") is None else f"{r['margin']:.4g}"
            method = textwrap.shorten(r.get("method", ""), _WIDTH - 34, placeholder="…")
            lines.append(f"  {condition:<5}{r['status']:<14}{margin:>12}  {method}")
        psi = q["critical_set"]
        lines += [f"  {'Ψ':<5}{psi['status']:<14}{'':>12}  {len(psi.get('critical_points', []))} critical point(s)", ""]
    lines.append("What the verdicts mean")
    for line in data.get("summary", []):
        indent = len(line) - len(line.lstrip())
        lines += textwrap.wrap(line, _WIDTH, initial_indent=" " * indent,
                               subsequent_indent=" " * (indent + 2)) or [""]
    return lines


def _text_page(lines):
    figure, _ = plain_figure(_PAGE)
    figure.text(0.06, 0.96, "\n".join(lines), family=["DejaVu Sans Mono", "STIXGeneral"], fontsize=7.5, va="top", ha="left")
    return figure


def write_pdf(path, data, title, rendered) -> None:
    """The verdict pages, then one page per rendered figure."""
    from matplotlib.backends.backend_pdf import PdfPages

    lines = verdict_lines(data, title)
    with PdfPages(path, metadata={"CreationDate": None, "Creator": None, "Producer": None}) as pdf:
        for start in range(0, len(lines), _LINES_PER_PAGE):
            pdf.savefig(_text_page(lines[start:start + _LINES_PER_PAGE]))
        for item in rendered:
            pdf.savefig(item.figure)
