"""Reading the files a user gives synverify (design files, certificates) without surprises.

A path is checked before it is opened (a str or path-like, no NUL byte, not empty), opened
without blocking and refused unless it is a regular file of at most :data:`MAX_FILE_BYTES`
(a FIFO with no writer would hang a plain ``open``) — :data:`MAX_CERTIFICATE_BYTES` for a
certificate, data synverify itself wrote; every failure is one
:class:`~synverify.errors.ParameterError` line naming ``file`` (or what the file is).
"""

from __future__ import annotations

import os
import stat
import tomllib
from pathlib import Path

from .errors import ParameterError

__all__ = ["MAX_FILE_BYTES", "MAX_CERTIFICATE_BYTES", "read_text", "read_toml", "parse_toml"]

MAX_FILE_BYTES = 1 << 20
"""Largest design file read (1 MiB): a design file is a few hundred bytes."""
MAX_CERTIFICATE_BYTES = 64 << 20
"""Largest certificate read (64 MiB): one stores its pavings' trees, a few MB for a design on
an annulus; the limit is still a guard against reading an arbitrary file whole."""


def _too_large(what, path, limit):
    return ParameterError(what, f"is larger than {limit >> 20} MiB (the most synverify reads)",
                          str(path))


def _read_regular_file(path, what, limit) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes, opened non-blocking and refused
    unless regular."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
    except OSError as exc:
        raise ParameterError(what, f"cannot read the file: {exc.strerror}", str(path)) from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise ParameterError(what, "must be a regular file (not a directory, FIFO or device)",
                                 str(path))
        if info.st_size > limit:
            raise _too_large(what, path, limit)
    except BaseException:
        os.close(fd)
        raise
    with os.fdopen(fd, "rb") as handle:
        try:
            raw = handle.read(limit + 1)
        except OSError as exc:
            raise ParameterError(what, f"cannot read the file: {exc.strerror}", str(path)) from None
    if len(raw) > limit:
        raise _too_large(what, path, limit)
    return raw


def read_text(path, what="file", limit=MAX_FILE_BYTES) -> str:
    """The UTF-8 text of the regular file at ``path`` of at most ``limit`` bytes (see the module
    docstring)."""
    if isinstance(path, bytes) or not isinstance(path, (str, os.PathLike)):
        raise ParameterError(what, "must be a path (str or os.PathLike)", path)
    text = os.fspath(path)
    if not isinstance(text, str):
        raise ParameterError(what, "must be a path (str or os.PathLike)", path)
    if "\x00" in text:
        raise ParameterError(what, "must not contain a NUL byte", text)
    if text == "":
        raise ParameterError(what, "must not be empty", text)
    raw = _read_regular_file(Path(text), what, limit)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ParameterError(what, "is not UTF-8 text; a design file is TOML", text) from None


def parse_toml(text: str) -> dict:
    """``tomllib.loads`` with every failure a one-line :class:`ParameterError` (``file``)."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError("file", f"is not valid TOML: {exc}") from None
    except RecursionError:
        raise ParameterError("file", "is not valid TOML for synverify: arrays or tables nested "
                             "too deeply") from None
    except ValueError as exc:  # e.g. an integer literal beyond Python's 4300-digit limit
        raise ParameterError("file", f"is not valid TOML for synverify: {exc}") from None


def read_toml(path) -> dict:
    """The parsed TOML of a design file."""
    return parse_toml(read_text(path))
