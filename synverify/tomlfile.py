"""Reading the files a user gives synverify (design files, certificates) without surprises.

A path is checked before it is opened (a str or path-like, no NUL byte, not empty), opened
without blocking and refused unless it is a regular file of at most :data:`MAX_FILE_BYTES`
(a FIFO with no writer would hang a plain ``open``); every failure is one
:class:`~synverify.errors.ParameterError` line naming ``file`` (or what the file is).
"""

from __future__ import annotations

import os
import stat
import tomllib
from pathlib import Path

from .errors import ParameterError

__all__ = ["MAX_FILE_BYTES", "read_text", "read_toml", "parse_toml"]

MAX_FILE_BYTES = 1 << 20
"""Largest file read (1 MiB): a design file is a few hundred bytes, a certificate some kB."""


def _too_large(what, path):
    return ParameterError(what, f"is larger than {MAX_FILE_BYTES >> 20} MiB (the most synverify "
                          "reads)", str(path))


def _read_regular_file(path, what) -> bytes:
    """The bytes of a regular file, opened non-blocking and refused unless regular."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
    except OSError as exc:
        raise ParameterError(what, f"cannot read the file: {exc.strerror}", str(path)) from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise ParameterError(what, "must be a regular file (not a directory, FIFO or device)",
                                 str(path))
        if info.st_size > MAX_FILE_BYTES:
            raise _too_large(what, path)
    except BaseException:
        os.close(fd)
        raise
    with os.fdopen(fd, "rb") as handle:
        try:
            raw = handle.read(MAX_FILE_BYTES + 1)
        except OSError as exc:
            raise ParameterError(what, f"cannot read the file: {exc.strerror}", str(path)) from None
    if len(raw) > MAX_FILE_BYTES:
        raise _too_large(what, path)
    return raw


def read_text(path, what="file") -> str:
    """The UTF-8 text of the regular file at ``path`` (see the module docstring)."""
    if isinstance(path, bytes) or not isinstance(path, (str, os.PathLike)):
        raise ParameterError(what, "must be a path (str or os.PathLike)", path)
    text = os.fspath(path)
    if not isinstance(text, str):
        raise ParameterError(what, "must be a path (str or os.PathLike)", path)
    if "\x00" in text:
        raise ParameterError(what, "must not contain a NUL byte", text)
    if text == "":
        raise ParameterError(what, "must not be empty", text)
    raw = _read_regular_file(Path(text), what)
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
