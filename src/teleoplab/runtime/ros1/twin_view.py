"""The twin's scene live in Foxglove (``teleoplab ros twin --foxglove PORT``; docs/foxglove.md).

The same 3-D view a session's ``run --foxglove`` serves (:class:`~teleoplab.io.foxglove_view.
FoxgloveView` on a :class:`~teleoplab.io.foxglove_sink.LiveSink`, loopback by default): the
twin's measured arm in the session's ``robot_hand`` stream layout (the planar arm's links, or a
Cartesian/7-DOF arm's tool frame in the ``table`` frame), the gripper's fingers and haptic plots
from ``gripper_state``, the object from the pick-and-place ``gripper`` stream's fields, on the
scene of :mod:`teleoplab.runtime.view3d` (the planar workspace, or the table with its targets,
the servo box and the object). Rows are gathered each tick and handed over in blocks of
:data:`BLOCK_TICKS`; the view decimates them to its display rates and the SDK's threads send.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from teleoplab.io.foxglove_sink import DEFAULT_HOST
from teleoplab.io.sessionlog_format import StreamSpec
from teleoplab.runtime.recorder import runtime_streams, state_row

if TYPE_CHECKING:
    from teleoplab.io.foxglove_view import FoxgloveView
    from teleoplab.runtime.devices import GripperState

BLOCK_TICKS = 20  # rows gathered before the view sees them: 50 blocks a second at 1 kHz
#: the pick-and-place study's ``gripper`` stream fields the view reads the object from
OBJECT_STREAM = StreamSpec(
    "gripper", ("object_x_m", "object_y_m", "object_z_m"), "m", "table", 0.0, "the object"
)


class TwinView:
    """A live Foxglove view of one twin (``dims`` 2: the planar arm; 3: the table scene)."""

    def __init__(
        self,
        dims: int,
        *,
        workspace_m: Any = None,
        object_name: str | None = None,
        host: str = DEFAULT_HOST,
        port: int = 0,
        period_s: float = 1e-3,
    ) -> None:
        from teleoplab.io.foxglove_sink import LiveSink
        from teleoplab.io.foxglove_view import FoxgloveView
        from teleoplab.runtime.view3d import planar_view, table_view

        spec = planar_view() if dims == 2 else table_view(workspace_m, object_name)
        self.live = LiveSink(host, port)
        self.view: FoxgloveView = FoxgloveView(spec, self.live)
        self.view.live = self.live  # closed with the view
        self.view.start()
        self.port = self.live.port
        rate = 1.0 / period_s
        streams = {s.name: s for s in runtime_streams(rate, 0.0, dims)}
        self._specs = [streams["robot_hand"], streams["gripper_state"]]
        if dims == 3 and object_name is not None:
            self._specs.append(OBJECT_STREAM)
        self._t: list[float] = []
        self._rows: list[list[tuple[float, ...]]] = [[] for _ in self._specs]

    def tick(self, t_s: float, arm: Any, grip: GripperState, object_m: Any | None = None) -> None:
        """One tick's readings: ``arm`` the arm backend's reading (planar or Cartesian, table
        frame), ``grip`` the gripper's, ``object_m`` the object's position (table frame)."""
        self._t.append(t_s)
        rows = self._rows
        rows[0].append(state_row(arm))
        grip_row = (grip.aperture_m, grip.velocity_m_s, grip.effort_n, float(grip.valid))
        rows[1].append((*grip_row, *np.asarray(grip.accel_m_s2).reshape(-1).tolist()))
        if len(rows) > 2:
            obj = (np.nan,) * 3 if object_m is None else tuple(float(v) for v in object_m)
            rows[2].append(obj)
        if len(self._t) >= BLOCK_TICKS:
            self.flush()

    def flush(self) -> None:
        """Hand the gathered rows to the view."""
        if not self._t:
            return
        t = np.asarray(self._t)
        for spec, rows in zip(self._specs, self._rows, strict=True):
            self.view.block(spec, t, np.asarray(rows, dtype=float))
            rows.clear()
        self._t.clear()

    def close(self) -> None:
        self.flush()
        self.view.close()


__all__ = ["BLOCK_TICKS", "TwinView"]
