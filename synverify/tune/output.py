"""What ``synverify tune --out DIR`` writes: the fronts (figure and table), the heat map, the
sensitivity table, the recommended parameter file, its certificate and a summary.

``DIR/pareto.svg|png``, ``DIR/heatmap.svg|png``, ``DIR/front.csv``, ``DIR/sensitivity.csv``,
``DIR/recommended.toml``, ``DIR/certificate.json`` (the verification of the recommended file),
``DIR/tune.json`` (everything), ``DIR/tune.md`` (the report).
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

__all__ = ["write_outputs", "toml_text", "summary_lines"]

COLUMNS = ("label", "gap", "margin", "c_kappa", "smooth_gap", "control_jump", "settling_time", "path_length",
           "jumps", "confirmation_settling")


def _value(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(float(value)) if isinstance(value, float) else str(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    return "[" + ", ".join(_value(v) for v in value) + "]"


def toml_text(data: dict, header="") -> str:
    """A design file (tables of numbers, strings and arrays) as TOML, ``[design]`` first."""
    lines = [f"# {line}" for line in header.splitlines()]
    for table in sorted(data, key=lambda t: t != "design"):
        lines.append(f"[{table}]")
        lines += [f"{key} = {_value(value)}" for key, value in data[table].items()]
    return "\n".join(lines) + "\n"


def _number(x, digits=6):
    if x is None:
        return ""
    if isinstance(x, float) and not math.isfinite(x):
        return "inf" if x > 0 else ("-inf" if x < 0 else "nan")
    return f"{x:.{digits}g}" if isinstance(x, float) else str(x)


def _theta_text(value):
    return "{" + "; ".join(_number(t) if not isinstance(t, (list, tuple)) else
                           "(" + ", ".join(_number(u) for u in t) + ")" for t in value) + "}"


def _knob_columns(result):
    return [k for k in result.family[0]["values"]]


def _table_rows(result):
    keys = _knob_columns(result)
    for row in result.family:
        cells = [row["label"]]
        cells += [_theta_text(row["values"][k]) if k == "theta_set" else _number(row["values"][k]) for k in keys]
        cells += [_number(row.get(c)) for c in COLUMNS[1:]]
        yield keys, cells, row


def _fronts(result):
    return {"settling_time": set(result.front("settling_time")), "c_kappa": set(result.front("c_kappa"))}


def front_table(result) -> str:
    """The family as a Markdown table, front membership and the recommendation marked."""
    fronts = _fronts(result)
    lines = []
    for i, (keys, cells, row) in enumerate(_table_rows(result)):
        if i == 0:
            head = ["design"] + keys + list(COLUMNS[1:]) + ["front (ts / c_κ)"]
            lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        marks = ("ts" if i in fronts["settling_time"] else "") + (" c_κ" if i in fronts["c_kappa"] else "")
        label = f"**{cells[0]}** (recommended)" if row.get("recommended") else cells[0]
        lines.append("| " + " | ".join([label] + cells[1:] + [marks.strip()]) + " |")
    return "\n".join(lines)


def _plot_fronts(result, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fronts = _fronts(result)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, measure, name in ((axes[0], "settling_time", "settling time [s]"), (axes[1], "c_kappa", r"$c_\kappa$")):
        rows = [(i, r) for i, r in enumerate(result.family) if math.isfinite(r.get(measure, math.nan))]
        ax.scatter([r[measure] for _, r in rows], [r["gap"] for _, r in rows], s=18, color="0.6",
                   label="evaluated")
        front = sorted((r[measure], r["gap"]) for i, r in rows if i in fronts[measure])
        if front:
            ax.plot(*zip(*front), "-o", color="C0", ms=4, label="Pareto front")
        for i, r in rows:
            if r.get("recommended"):
                ax.scatter([r[measure]], [r["gap"]], marker="*", s=160, color="C3", label="recommended", zorder=5)
            if i == 0:
                ax.scatter([r[measure]], [r["gap"]], marker="s", s=40, color="k", label="design", zorder=5)
        ax.set_xlabel(name)
        ax.set_ylabel(r"gap $\delta_{V,\Theta}$")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[0].set_title("gap vs settling time (hybrid, reference starts)")
    axes[1].set_title(r"gap vs Assumption 1's $c_\kappa$")
    fig.tight_layout()
    _save(fig, out / "pareto")
    plt.close(fig)


def _plot_heatmap(result, out):
    import matplotlib.pyplot as plt
    import numpy as np

    axis = np.asarray(result.heatmap["axis"])
    gap = np.asarray(result.heatmap["gap"], float)
    fig, ax = plt.subplots(figsize=(5, 4.2))
    image = ax.pcolormesh(axis, axis, gap.T, shading="nearest", cmap="viridis")
    fig.colorbar(image, ax=ax, label=r"gap $\delta_{V,\Theta}$")
    ax.set_xlabel("θ₁")
    ax.set_ylabel("θ₂")
    gamma = result.heatmap.get("gamma_theta")
    ax.set_title("gap over Θ = {θ₁, θ₂}" + ("" if gamma is None else f" at γ_θ = {gamma:.4g}"))
    fig.tight_layout()
    _save(fig, out / "heatmap")
    plt.close(fig)


def _save(fig, stem):
    import matplotlib

    matplotlib.rcParams["svg.hashsalt"] = "synverify-tune"
    fig.savefig(stem.with_suffix(".svg"), metadata={"Date": None})
    fig.savefig(stem.with_suffix(".png"), dpi=120, metadata={"Software": None})


def _csv(path, header, rows):
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        writer.writerows(rows)


def summary_lines(result) -> list:
    """The run in a few lines (stdout and the top of tune.md)."""
    lines = [f"tune ({result.path}, objective {result.objective}): {result.status}: {result.message}"]
    for size, row in result.sizes.items():
        if "missing" in row:
            lines.append(f"  |Θ| = {size}: NO DESIGN — {row['missing']}")
            continue
        lines.append(f"  best with |Θ| = {size}: gap {row['gap']:.6g}, Θ = {_theta_text(row['values']['theta_set'])}, "
                     f"binding: {', '.join(row['binding']) or 'none'}")
    lines += [f"  note: {n}" for n in result.notes]
    return lines


def write_outputs(result, out: Path, verification_table=None):
    """Write every file of the module docstring into ``out`` (created)."""
    from ..checks.result import jsonable

    out.mkdir(parents=True, exist_ok=True)
    _plot_fronts(result, out)
    keys = _knob_columns(result)
    _csv(out / "front.csv", ["label", *keys, *COLUMNS[1:], "recommended"],
         [[r["label"], *[json.dumps(r["values"][k]) if k == "theta_set" else r["values"][k] for k in keys],
           *[r.get(c) for c in COLUMNS[1:]], bool(r.get("recommended"))] for r in result.family])
    if result.sensitivity:
        _csv(out / "sensitivity.csv", list(result.sensitivity[0]), [list(r.values()) for r in result.sensitivity])
    if result.heatmap is not None:
        _plot_heatmap(result, out)
    md = ["# synverify tune", "", *summary_lines(result), "", "## Trade-off family and Pareto fronts", "",
          "![fronts](pareto.svg)", "", front_table(result), ""]
    if result.sensitivity:
        md += ["## Sensitivity at the recommended design (central differences)", "",
               "| parameter | value | ∂gap | ∂margin | ∂c_κ |", "|---|---|---|---|---|"]
        md += [f"| {r['parameter']} | {_number(r['value'])} | {_number(r['d_gap'])} | {_number(r['d_margin'])} | "
               f"{_number(r['d_c_kappa'])} |" for r in result.sensitivity]
        md.append("")
    if result.heatmap is not None:
        md += ["## Gap over Θ = {θ₁, θ₂}", "", "![heat map](heatmap.svg)", ""]
    if verification_table is not None:
        md += ["## Verification of recommended.toml (synverify verify)", "",
               f"Confirming arcs of {result.horizon:g} s.", "", "```text", verification_table, "```", ""]
    (out / "tune.md").write_text("\n".join(md), encoding="utf-8")
    data = {"status": result.status, "message": result.message, "objective": result.objective,
            "path": result.path, "culprit": result.culprit, "recommended": result.recommended,
            "initial": result.initial, "family": result.family, "sizes": result.sizes,
            "sensitivity": result.sensitivity, "heatmap": result.heatmap, "notes": result.notes,
            "timings": result.timings, "parameters": result.parameters, "horizon": result.horizon,
            "verification": None if result.verification is None else {
                "exit_code": result.verification.exit_code,
                "verdicts": {name: {c: r.status.value for c, r in res.items()}
                             for name, res in result.verification.results.items()}}}
    (out / "tune.json").write_text(json.dumps(jsonable(data), indent=2, ensure_ascii=False), encoding="utf-8")
