"""Checks before writing an output, and disk errors as one clear message.

Every command that writes a file or a folder asks here first, so an existing output is never
replaced silently (``--overwrite`` says so), and a name that is a folder, a folder that is
missing or read-only, or a full disk is one :class:`~teleoplab.errors.OutputError` naming the
path and what to do, never a traceback.
"""

from __future__ import annotations

import errno
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from teleoplab.errors import OutputError

_HINTS = {
    errno.ENOSPC: "the disk is full: free space or write elsewhere",
    errno.EDQUOT: "the disk quota is exceeded: free space or write elsewhere",
    errno.EROFS: "the file system is read-only: write elsewhere",
    errno.EACCES: "permission denied: write to a folder you may write to",
    errno.EPERM: "permission denied: write to a folder you may write to",
    errno.ENOENT: "a folder on the way does not exist: create it first",
    errno.ENOTDIR: "a part of the path is a file, not a folder",
    errno.EISDIR: "it is a folder: name a file",
}


def _writable_folder(folder: Path, option: str) -> None:
    if not folder.exists():
        raise OutputError(f"{option} {folder}: the folder does not exist; create it first")
    if not folder.is_dir():
        raise OutputError(f"{option} {folder}: not a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"{option} {folder}: the folder is not writable")


def check_output_file(path: str | Path, *, overwrite: bool, option: str = "--out") -> Path:
    """``path`` as a file that may be written: refuse a folder, an existing file unless
    ``overwrite``, and a missing or read-only folder."""
    path = Path(path)
    if path.is_dir():
        raise OutputError(f"{option} {path} is a folder; name the file to write")
    if path.exists() and not overwrite:
        raise OutputError(f"{option} {path} exists; pass --overwrite to replace it")
    _writable_folder(path.parent if str(path.parent) else Path("."), option)
    return path


def check_output_dir(path: str | Path, *, overwrite: bool, option: str = "--out") -> Path:
    """``path`` as a folder to fill: refuse a file, a folder with files in it unless
    ``overwrite``, and a place where it cannot be created."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise OutputError(f"{option} {path} is a file; name a folder")
    if path.is_dir() and any(path.iterdir()) and not overwrite:
        raise OutputError(
            f"{option} {path} already holds files; pass --overwrite to write over them"
        )
    existing = path
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    _writable_folder(existing, option)
    return path


def disk_error(exc: OSError, path: str | Path | None = None) -> OutputError:
    """``exc`` as an :class:`OutputError` naming the path and what to do."""
    where = exc.filename if exc.filename is not None else path
    hint = _HINTS.get(exc.errno or -1, exc.strerror or str(exc))
    return OutputError(f"cannot write {where}: {hint}")


@contextmanager
def writing(path: str | Path | None = None) -> Iterator[None]:
    """Turn an ``OSError`` raised while writing into an :class:`OutputError`."""
    try:
        yield
    except OutputError:
        raise
    except OSError as exc:
        raise disk_error(exc, path) from None


__all__ = ["check_output_dir", "check_output_file", "disk_error", "writing"]
