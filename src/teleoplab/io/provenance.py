"""Which code made a result: a fingerprint of the running teleoplab's source.

The version number changes only at a release; results that are reused later (a power run's
stored studies) must not be mixed across edits of the simulation or an analysis in between.
"""

from __future__ import annotations

import functools
import hashlib
from pathlib import Path


@functools.cache
def source_fingerprint() -> str:
    """12 hex digits of SHA-256 over the path and bytes of every ``.py`` file of the teleoplab
    package this process imported (uncommitted edits included): two results share it only if
    the same code made them."""
    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()[:12]


__all__ = ["source_fingerprint"]
