"""Free teleoperation under any mapping: the person moves, the robot follows.

No task, no targets: the runtime's chain (mapping, safety supervisor, elbow-out IK, the
MuJoCo PR2 arm) under the mapping the person chose (``options.mapping``: the Table 3.1
population preset, a saved mapping, or the one just calibrated), until the driver stops it
or ``options.duration_s`` runs out. The benchmark of the console's round trip runs on it.
"""

from __future__ import annotations

from typing import Any, ClassVar

from teleoplab.console.activities.base import Activity


class FreeActivity(Activity):
    name: ClassVar[str] = "free"

    def state(self) -> dict[str, Any]:
        return {"mapping": self._mapping_label()}

    def _mapping_label(self) -> str:
        spec = self.options.get("mapping", "population")
        return spec if isinstance(spec, str) else str(spec.get("model", "custom"))


__all__ = ["FreeActivity"]
