"""A persistent cache of deterministic results: compiled functions and symbolic facts.

Values are bytes stored under a key (:func:`key`): one file per entry in :func:`directory`,
``$SYNVERIFY_CACHE_DIR``, else ``$XDG_CACHE_HOME/synverify``, else ``~/.cache/synverify``.
A key is a sha256 over everything the value depends on: the caller's parts, the synverify
version, the Python version and the source text of the modules that produce the value (so an
edited module never meets an entry of its former self).

Every entry carries a checksum of its key and payload; an entry that does not match (a torn
write, a disk error, a file copied under another name) is never trusted: :func:`get` returns
None and the caller computes the value and stores it again. Writes go to a temporary file in
the same directory, then ``os.replace``, so concurrent runs only ever see whole entries.

``SYNVERIFY_NO_CACHE=1`` (or ``synverify verify --no-cache``) turns the cache off: nothing is
read or written. The cache is an optimisation only: any error reading or writing it is
treated as a miss. Only stdlib modules are imported here (the CLI imports it before parsing).
"""

from __future__ import annotations

import argparse
import hashlib
import os
import sys
import tempfile
from pathlib import Path

from . import __version__

__all__ = ["key", "get", "put", "enabled", "directory", "package_sources", "keep_hypothesis_here", "NoCache",
           "DIR_ENV", "NO_CACHE_ENV"]

DIR_ENV = "SYNVERIFY_CACHE_DIR"
NO_CACHE_ENV = "SYNVERIFY_NO_CACHE"
HYPOTHESIS_ENV = "HYPOTHESIS_STORAGE_DIRECTORY"
_MAGIC = b"synverify-cache-1 "
_source_digests: dict = {}


def enabled() -> bool:
    """False when ``SYNVERIFY_NO_CACHE`` is set to anything but ``""`` or ``"0"``."""
    return os.environ.get(NO_CACHE_ENV, "") in ("", "0")


def directory() -> Path:
    """Where entries live (created on the first write)."""
    if os.environ.get(DIR_ENV):
        return Path(os.environ[DIR_ENV])
    xdg = os.environ.get("XDG_CACHE_HOME", "")
    base = Path(xdg) if os.path.isabs(xdg) else Path.home() / ".cache"
    return base / "synverify"


def _source_digest(path) -> str:
    """sha256 of a module's source text, read once per process."""
    path = os.path.abspath(path)
    if path not in _source_digests:
        _source_digests[path] = hashlib.sha256(Path(path).read_bytes()).hexdigest()
    return _source_digests[path]


def package_sources() -> tuple:
    """The path of every Python module of the synverify package, sorted: the ``sources`` of a value
    that any of them may shape (a frozen design, :func:`synverify.registry.simulation_design`)."""
    return tuple(sorted(str(path) for path in Path(__file__).parent.rglob("*.py")))


def key(*parts: str, sources=()) -> str:
    """The key of a value that depends on ``parts`` and on the code of the ``sources`` files
    (the modules computing it; this module's own text is always included)."""
    text = [_MAGIC.decode(), __version__, sys.version, *map(_source_digest, (__file__, *sources)),
            *parts]
    return hashlib.sha256("\0".join(text).encode()).hexdigest()


def _checksum(name: str, payload: bytes) -> bytes:
    return hashlib.sha256(name.encode() + b"\0" + payload).hexdigest().encode()


def _private(folder: Path) -> bool:
    """The directory is this user's and nobody else can write to it (entries are code that a hit
    executes, as ``__pycache__`` is): else the cache is neither read nor written."""
    try:
        info = folder.stat()
    except OSError:
        return False
    owner = getattr(os, "getuid", None)
    return (owner is None or info.st_uid == owner()) and not info.st_mode & 0o022


def get(name: str) -> bytes | None:
    """The payload stored under ``name``, or None: absent, disabled, unreadable, not intact, or
    in a directory others can write to."""
    if not enabled():
        return None
    folder = directory()
    try:
        if not _private(folder):
            return None
        data = (folder / name).read_bytes()
    except OSError:
        return None
    header, _, payload = data.partition(b"\n")
    if header != _MAGIC + _checksum(name, payload):
        return None
    return payload


def put(name: str, payload: bytes) -> None:
    """Store ``payload`` under ``name`` atomically (a no-op when disabled or not writable)."""
    if not enabled():
        return
    folder = directory()
    try:
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        if not _private(folder):
            return
        handle, temporary = tempfile.mkstemp(dir=folder, prefix=".tmp-")
    except OSError:
        return
    try:
        with os.fdopen(handle, "wb") as out:
            out.write(_MAGIC + _checksum(name, payload) + b"\n" + payload)
        os.replace(temporary, folder / name)
    except OSError:
        Path(temporary).unlink(missing_ok=True)


def keep_hypothesis_here() -> None:
    """Point hypothesis's storage (it caches the constants it draws from in ``.hypothesis/``,
    by default in the current directory) at ``hypothesis/`` under :func:`directory`, or at a
    temporary directory removed at exit when the cache is off, so that a command run anywhere
    leaves nothing behind there. A user's own ``HYPOTHESIS_STORAGE_DIRECTORY`` is kept. For the
    command line only: a test session's hypothesis settings are the user's."""
    if os.environ.get(HYPOTHESIS_ENV):
        return
    folder = directory()
    try:
        if not enabled():
            raise OSError
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        place = str(folder / "hypothesis") if _private(folder) else None
    except OSError:
        place = None
    if place is None:
        import atexit
        import shutil

        place = tempfile.mkdtemp(prefix="synverify-hypothesis-")
        atexit.register(shutil.rmtree, place, ignore_errors=True)
    os.environ[HYPOTHESIS_ENV] = place


class NoCache(argparse.Action):
    """``--no-cache``: this run (and any process it starts) neither reads nor writes the cache."""

    def __init__(self, option_strings, dest, **kwargs):
        kwargs.setdefault("help", "neither read nor write the cache of compiled functions "
                                  f"(as {NO_CACHE_ENV}=1 does)")
        super().__init__(option_strings, dest, nargs=0, default=False, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        os.environ[NO_CACHE_ENV] = "1"
        setattr(namespace, self.dest, True)
