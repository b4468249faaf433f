"""Run small dense linear algebra on one BLAS thread.

Fitting multiplies (3 × n)(n × 3) matrices: far too little work to share, and on a busy
2-core machine OpenBLAS's thread hand-off made the variable-similarity fit about 1.7x slower
(bench/mapping.py). ``threadpoolctl`` (scikit-learn's tool for this) switches the limit for
the duration of a ``with`` block only, so callers' own BLAS settings are untouched.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager
from functools import cache
from typing import Protocol

from threadpoolctl import ThreadpoolController


@cache
def _controller() -> ThreadpoolController:
    return ThreadpoolController()  # scans the loaded BLAS libraries once


class _Limit(Protocol):
    def restore_original_limits(self) -> None: ...


_lock = threading.Lock()
_depth = 0
_limiter: _Limit | None = None


@contextmanager
def single_blas_thread() -> Iterator[None]:
    """``with single_blas_thread(): ...`` limits BLAS to one thread inside the block.

    Reference-counted across threads: the limit is set by the first block to enter and
    restored by the last to leave. (Nested per-thread limits would let one thread restore
    the multi-threaded BLAS while another still computes, and a product summed by two BLAS
    threads can differ in the last bit, so results would depend on timing.)
    """
    global _depth, _limiter
    with _lock:
        if _depth == 0:
            _limiter = _controller().limit(limits=1, user_api="blas")
        _depth += 1
    try:
        yield
    finally:
        with _lock:
            _depth -= 1
            if _depth == 0 and _limiter is not None:
                _limiter.restore_original_limits()
                _limiter = None


__all__ = ["single_blas_thread"]
