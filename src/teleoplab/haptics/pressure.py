"""Fingertip pressure-array processing: pad sum, tare, stale and absurd readings (4.2.1, 4.3.2).

Each PR2 fingertip array has 22 cells; the 15 cells of the 3×5 pad are summed into one reading
("in the same way as in [84]", Romano et al. 2011). Readings drift, so the first 0.25 s of data
is averaged and subtracted ("tare"). Updates arrive at 24.4 Hz; if none arrives for more than
``stale_after_s`` (100 ms, ≈ 2.4 missed updates) the reading is marked stale and the renderer
falls back to safe feedback. A reading with a non-finite or absurd cell (beyond
``max_cell_force_n``) is rejected and counted, and the last good value is kept.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from teleoplab.errors import ConfigError

PAD_CELLS = tuple(range(7, 22))
"""Cells of the 3x5 pad in the PR2 fingertip ordering (0 back, 1-6 sides, 7-21 pad; assumed)."""

N_CELLS = 22


class PadForceProcessor:
    """One finger's pressure array → tared pad force in N, with stale/reject bookkeeping."""

    def __init__(
        self,
        *,
        tare_s: float = 0.25,
        stale_after_s: float = 0.1,
        max_cell_force_n: float = 200.0,
        cell_scale_n: float = 1.0,
        pad_cells: tuple[int, ...] = PAD_CELLS,
    ) -> None:
        if tare_s < 0 or stale_after_s <= 0 or max_cell_force_n <= 0 or cell_scale_n <= 0:
            raise ConfigError("tare_s >= 0, stale_after_s, max_cell_force_n, cell_scale_n > 0")
        if not pad_cells or min(pad_cells) < 0 or max(pad_cells) >= N_CELLS:
            raise ConfigError(f"pad_cells must index the {N_CELLS} cells")
        self.tare_s, self.stale_after_s = float(tare_s), float(stale_after_s)
        self.max_cell_force_n, self.cell_scale_n = float(max_cell_force_n), float(cell_scale_n)
        cells = np.asarray(pad_cells, dtype=np.intp)
        contiguous = bool(np.all(np.diff(cells) == 1))  # the PR2 pad: a slice, cheaper to take
        self._pad: slice | np.ndarray = slice(cells[0], cells[-1] + 1) if contiguous else cells
        self.reset()

    def reset(self) -> None:
        self.force_n = 0.0
        self.tare_n = 0.0
        self.tared = False
        self.rejected = 0
        self._tare_sum, self._tare_count = 0.0, 0
        self._first_t: float | None = None
        self._last_t: float | None = None
        self._last_stamp = math.nan

    def stale(self, t_s: float) -> bool:
        """No accepted update for more than ``stale_after_s`` (or none yet)."""
        return self._last_t is None or (t_s - self._last_t) > self.stale_after_s

    def update(self, cells: ArrayLike, stamp_s: float, t_s: float) -> float:
        """Feed the latest array (stamped ``stamp_s``) at loop time ``t_s``; return pad force."""
        if stamp_s == self._last_stamp:
            return self.force_n
        self._last_stamp = stamp_s
        raw = self._pad_sum(cells)
        if raw is None:
            self.rejected += 1
            return self.force_n
        self._last_t = t_s
        if not self.tared:
            self._accumulate_tare(raw, stamp_s)
        self.force_n = max(raw - self.tare_n, 0.0) if self.tared else 0.0
        return self.force_n

    def _pad_sum(self, cells: ArrayLike) -> float | None:
        arr = np.asarray(cells, dtype=np.float64)
        if arr.shape != (N_CELLS,):
            return None
        pad = arr[self._pad]
        if self.cell_scale_n != 1.0:  # (x * 1.0 is x: skipped, the numbers are the same)
            pad = pad * self.cell_scale_n
        # one reduction for both checks: NaN fails the comparison and inf exceeds the bound
        if not np.abs(pad).max() <= self.max_cell_force_n:
            return None
        return float(pad.sum())

    def _accumulate_tare(self, raw: float, stamp_s: float) -> None:
        if self._first_t is None:
            self._first_t = stamp_s
        if stamp_s - self._first_t < self.tare_s or self._tare_count == 0:
            self._tare_sum += raw
            self._tare_count += 1
            return
        self.tare_n = self._tare_sum / self._tare_count
        self.tared = True


__all__ = ["N_CELLS", "PAD_CELLS", "PadForceProcessor"]
