"""Where designs come from: built-in names, entry points, design files and presets.

A design file is TOML whose optional ``[design]`` table names the design:

- ``name = "navigation" | "circle" | "two-obstacles"`` — a built-in, or a name another package
  registers in the entry-point group ``synverify.designs`` (a :class:`~synverify.design.Design`
  subclass or a builder function);
- ``module = "my_package.my_design:build"`` or ``module = "my_design.py:build"`` (a path
  relative to the file) — a builder ``build(parameters) -> Quadruple | {name: Quadruple} |
  Design`` of the user's own.

Every other table of the file is the design's parameters. A file without ``[design]`` is the
paper's navigation instance, so its parameter files keep working unchanged.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from importlib import resources
from pathlib import Path

from .errors import ParameterError

__all__ = ["BUILTIN", "PRESETS", "design_class", "design_from_data", "load_design", "preset_design"]

BUILTIN = {
    "navigation": "synverify.navigation.design:NavigationDesign",
    "circle": "synverify.circle:CircleDesign",
    "two-obstacles": "synverify.two_obstacles:TwoObstaclesDesign",
}
ENTRY_POINTS = "synverify.designs"


def _presets():
    folder = resources.files("synverify").joinpath("presets")
    return tuple(sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml")))


PRESETS = _presets()


def _import(target: str, key: str, base: Path | None = None):
    """``module:attr`` or ``file.py:attr`` → the object; ParameterError naming ``key``."""
    module_name, _, attr = target.partition(":")
    if not module_name or not attr:
        raise ParameterError(key, "must read 'package.module:function' or 'file.py:function'", target)
    try:
        if module_name.endswith(".py"):
            path = (base or Path.cwd()) / module_name
            if not path.is_file():
                raise ParameterError(key, "the design file's Python module does not exist", str(path))
            spec = importlib.util.spec_from_file_location(f"synverify_user_design_{path.stem}", path)
            module = importlib.util.module_from_spec(spec)
            sys.modules[spec.name] = module  # so that designs built from it pickle by reference
            spec.loader.exec_module(module)
        else:
            module = importlib.import_module(module_name)
    except ParameterError:
        raise
    except Exception as exc:  # the user's module failed to import: their mistake, one line
        raise ParameterError(key, f"importing {module_name} failed: {type(exc).__name__}: {exc}") from None
    try:
        return getattr(module, attr)
    except AttributeError:
        raise ParameterError(key, f"{module_name} has no attribute {attr!r}") from None


def design_class(name: str):
    """The Design class (or builder) registered under ``name`` (entry points are looked up only
    for a name that is not built in: importing importlib.metadata costs a third of ``--help``)."""
    if name in BUILTIN:
        return _import(BUILTIN[name], "design.name")
    from importlib import metadata

    for entry in metadata.entry_points(group=ENTRY_POINTS):
        if entry.name == name:
            return entry.load()
    known = sorted(set(BUILTIN) | {e.name for e in metadata.entry_points(group=ENTRY_POINTS)})
    raise ParameterError("design.name", f"unknown design; choose one of {', '.join(known)} or give "
                         "module = 'package.module:build'", name)


def design_from_data(data: dict, base: Path | None = None, proofs: bool = True):
    """The design a parsed design file describes (see the module docstring). ``proofs=False``
    builds a design class that attaches analytic arguments without them (what a simulation
    needs: building the arguments costs seconds)."""
    from .design import Design, QuadrupleDesign

    if not isinstance(data, dict):
        raise ParameterError("file", "must be a TOML table of sections", data)
    data = dict(data)
    table = data.pop("design", None)
    if table is None:
        table = {"name": "navigation"}
    if not isinstance(table, dict):
        raise ParameterError("design", "must be a table: [design] name = … or module = …", table)
    unknown = set(table) - {"name", "module"}
    if unknown:
        raise ParameterError(f"design.{sorted(unknown)[0]}", "unknown key; expected name or module")
    if ("name" in table) == ("module" in table):
        raise ParameterError("design", "give exactly one of name = '…' (a registered design) or "
                             "module = 'package.module:build'")
    if "name" in table:
        if not isinstance(table["name"], str):
            raise ParameterError("design.name", "must be a string", table["name"])
        target, key, spec = design_class(table["name"]), "design.name", {"name": table["name"]}
    else:
        if not isinstance(table["module"], str):
            raise ParameterError("design.module", "must be a string", table["module"])
        source = table["module"]
        if source.partition(":")[0].endswith(".py") and base is not None:
            source = str((base / source.partition(":")[0]).resolve()) + ":" + source.partition(":")[2]
        target, key, spec = _import(source, "design.module"), "design.module", {"module": source}
    if isinstance(target, type) and issubclass(target, Design):
        design = target(data) if proofs or not target.has_proofs else target(data, proofs=False)
    elif callable(target):
        design = QuadrupleDesign(data, target, spec.get("module", spec.get("name")))
    else:
        raise ParameterError(key, "must name a Design subclass or a builder function")
    design.spec = spec
    return design


def load_design(path, proofs: bool = True):
    """The design of a design file (TOML); one ParameterError line for anything wrong."""
    from .tomlfile import read_toml

    return design_from_data(read_toml(path), Path(path).resolve().parent, proofs)


def preset_design(name: str, proofs: bool = True):
    """A built-in design file of ``synverify/presets`` (``paper``, ``fig2``, ``circle`` …)."""
    from .tomlfile import parse_toml

    if not isinstance(name, str) or name not in PRESETS:
        raise ParameterError("preset", f"unknown preset; choose one of {', '.join(PRESETS)}", name)
    text = resources.files("synverify").joinpath("presets", f"{name}.toml").read_text(encoding="utf-8")
    return design_from_data(parse_toml(text), proofs=proofs)
