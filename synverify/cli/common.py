"""The checks every command makes before any work (the design, its sections, that the output
can be written, that a certificate is of the design given), and writing a command's output."""

from __future__ import annotations

import contextlib
import json
import os
import stat
from pathlib import Path

from ..errors import OptionError, OutputError, shown

SECTION_OF = {"hybrid": None, "nonhybrid": None, "smooth": "smooth", "backstepping": "backstepping"}
"""The optional section of the parameter file each controller needs (None: always there)."""

VERDICTS = {0: "every condition passed or proved", 1: "some condition is FALSIFIED",
            3: "no condition falsified, some inconclusive"}
"""The result line's words for a certificate's exit code (verify, report)."""


def load(args, proofs=True):
    """The design of the file or preset (built: its parameters are validated here)."""
    from ..registry import load_design, preset_design

    if args.preset is not None:
        return preset_design(args.preset, proofs)
    return load_design(args.file, proofs)


@contextlib.contextmanager
def scheduled(args, default=None):
    """The runner ``--scheduler`` names (``default`` without it: None is this process), a
    scheduler's address reached before any work (nobody answering there is one line, exit 2),
    as the engine's runner within the block (:func:`synverify.cluster.using`); closed after it."""
    from ..cluster import INPROCESS, LOCAL, Runner, using

    scheduler = args.scheduler or default or INPROCESS
    if args.workers is not None and scheduler != LOCAL:
        raise OptionError("--workers", "sets the size of a local cluster: give --scheduler local too",
                          args.workers)
    runner = Runner(scheduler, args.workers)
    if runner.distributed and scheduler != LOCAL:   # a local cluster starts when a task needs it
        try:
            runner.connect()
        except (OSError, ValueError) as exc:
            raise OptionError("--scheduler", f"cannot reach a Dask scheduler there ({exc}); give "
                              "tcp://HOST:PORT, 'local' or 'inprocess'", args.scheduler) from None
    try:
        with using(runner):
            yield runner
    finally:
        runner.close()


def require_sections(design, controllers, chosen):
    """Every requested controller's quadruple exists (else one line naming --controller)."""
    for name in controllers:
        section = SECTION_OF[name]
        if section is not None and name not in design.controllers:
            raise OptionError("--controller", f"the design file has no [{section}] section, which "
                              f"the {name} controller needs; add one or choose another controller",
                              chosen)


def _nearest_existing(path: Path):
    """The nearest ancestor of ``path`` that exists, and its stat."""
    for candidate in (path, *path.parents):
        try:
            return candidate, os.stat(candidate)
        except (FileNotFoundError, NotADirectoryError):
            continue
    raise FileNotFoundError(f"no ancestor of {path} exists")  # pragma: no cover - "." exists


def _probe_directory(option, directory, text):
    import tempfile

    try:
        with tempfile.TemporaryFile(dir=directory):
            pass
    except OSError as exc:
        raise OutputError(option, f"cannot write in {directory}: {exc.strerror or exc}", text) from None


def check_output(option, text, directory, source=None):
    """``text`` can be written as a file (``directory=False``) or a directory of files, without
    writing anything yet: a run must not fail only after all its work. It must not be the
    parameter file ``source`` (which writing would destroy)."""
    path = Path(text)
    if source is not None and not directory:
        try:
            same = os.path.samefile(path, source)
        except (OSError, ValueError):
            same = False
        if same:
            raise OutputError(option, "must not be the parameter file itself (writing would "
                              "overwrite the design)", text)
    try:
        existing, info = _nearest_existing(path)
        if existing == path:
            if directory:
                if not stat.S_ISDIR(info.st_mode):
                    raise OutputError(option, "must be a directory (it is an existing file)", text)
                _probe_directory(option, path, text)
            else:
                if stat.S_ISDIR(info.st_mode):
                    raise OutputError(option, "must be a file path (it is a directory)", text)
                if not (stat.S_ISREG(info.st_mode) or stat.S_ISCHR(info.st_mode)):
                    raise OutputError(option, "must be a regular file (not a FIFO, socket or "
                                      "block device)", text)
                with open(path, "ab"):  # opens for writing without changing the file
                    pass
        else:
            if not stat.S_ISDIR(info.st_mode):
                raise OutputError(option, f"cannot create it: {existing} is not a directory", text)
            _probe_directory(option, existing, text)
    except OutputError:
        raise
    except OSError as exc:
        raise OutputError(option, f"cannot write here: {exc.strerror or exc}", text) from None


def write_text(option, path, text):
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise OutputError(option, f"cannot write here: {exc.strerror or exc}", str(path)) from None


def _canonical(value):
    from ..checks.result import jsonable

    return json.loads(json.dumps(jsonable(value)))


def _first_difference(a, b, key=""):
    """The dotted key where two JSON values first differ, with both values, or None."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            found = _first_difference(a.get(k), b.get(k), f"{key}.{k}" if key else k)
            if found:
                return found
        return None
    return None if a == b else (key, a, b)


def matching_certificate(design, data, path):
    """The certificate records the design given, with the same parameters and, for a user's
    builder, the same source (``builder_sha256``); else one line."""
    recorded = data["design"] if isinstance(data["design"], dict) else {"": data["design"]}
    from ..certificate import LOCATION_KEYS

    table = _canonical({k: v for k, v in recorded.items() if k not in ("builder_sha256", *LOCATION_KEYS)})
    ours = {k: v for k, v in (design.origin or design.spec).items() if k != "builder_sha256"}
    # older certificates record the builder's absolute path, as design.spec has it
    if table not in (_canonical(ours), _canonical(design.spec)):
        raise OptionError("--certificate", f"is a certificate of another design ({shown(recorded)}), "
                          f"not of the design given ({shown(ours)})", path)
    sha = recorded.get("builder_sha256")
    now = (design.origin or {}).get("builder_sha256")
    if sha is not None and sha != now:
        raise OptionError("--certificate", f"was verified with another version of the builder "
                          f"{design.spec.get('module')} (sha256 {str(sha)[:12]}… recorded, {str(now)[:12]}… "
                          "now): verify the design again", path)
    found = _first_difference(_canonical(data["parameters"]), _canonical(design.parameters))
    if found:
        key, theirs, ours = found
        raise OptionError("--certificate", f"records {key} = {shown(theirs)}, the design given has "
                          f"{shown(ours)}: it is not a certificate of these parameters", path)
