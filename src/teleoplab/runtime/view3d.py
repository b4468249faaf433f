"""The 3-D view of a runtime session (:mod:`teleoplab.io.foxglove_view`): which scene.

A planar session shows the PR2 arm's links (3.2.1) with its workspace outline
(:func:`teleoplab.arm.workspace.workspace_boundary`), the tracked and mapped hands; a Cartesian
session the pick-and-place table of Fig. 5.1 (``teleoplab.sim.mjcf``'s dimensions: table,
white target, blue platform) with the servo box as its outline, the hand and its fingers,
and, when the protocol logs the object's pose, the object.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from teleoplab.arm import PR2_RIGHT_ARM, PlanarArm
from teleoplab.arm.workspace import workspace_boundary
from teleoplab.io.foxglove_view import ViewSpec, entity
from teleoplab.sim import mjcf
from teleoplab.sim.objects import object_spec

if TYPE_CHECKING:
    from teleoplab.io.foxglove_view import FoxgloveView
    from teleoplab.io.sessionlog import SessionLogWriter
    from teleoplab.runtime.log_process import ProcessLog

_ROBOT = (0.35, 0.35, 0.4, 1.0)
_HUMAN = (0.95, 0.55, 0.15, 0.9)
_MAPPED = (0.2, 0.75, 0.3, 0.9)
_OUTLINE = (0.2, 0.5, 0.95, 1.0)


def _fingers() -> list[dict[str, Any]]:
    hx, hy, hz = mjcf.FINGER_HALF_M
    return [
        entity(
            f"finger_{side}",
            f"finger_{side}",
            "cube",
            xyz_m=(mjcf.FINGER_CENTRE_X_M, 0, 0),
            size_m=(2 * hx, 2 * hy, 2 * hz),
            rgba=_ROBOT,
        )
        for side in ("left", "right")
    ]


def planar_view(arm: PlanarArm = PR2_RIGHT_ARM) -> ViewSpec:
    """The planar arm in the ``robot_shoulder`` frame, the human hand in ``shoulder``."""
    l1, l2 = arm.upper_arm_m, arm.forearm_m
    outline = [(float(x), float(y), 0.0) for x, y in workspace_boundary(arm, 30)[:-1]]
    return ViewSpec(
        dims=2,
        links_m=(l1, l2),
        entities=(
            entity(
                "upper_arm",
                "upper_arm",
                "cube",
                xyz_m=(l1 / 2, 0, 0),
                size_m=(l1, 0.08, 0.08),
                rgba=_ROBOT,
            ),
            entity(
                "forearm",
                "forearm",
                "cube",
                xyz_m=(l2 / 2, 0, 0),
                size_m=(l2, 0.06, 0.06),
                rgba=_ROBOT,
            ),
            *_fingers(),
            entity("tracked_hand", "tracked_hand", "cube", size_m=(0.04, 0.04, 0.04), rgba=_HUMAN),
            entity("mapped_hand", "mapped_hand", "cube", size_m=(0.03, 0.03, 0.03), rgba=_MAPPED),
            entity("workspace", "robot_shoulder", "line", points_m=outline, rgba=_OUTLINE),
        ),
    )


def _box_outline(box: Sequence[Sequence[float]]) -> list[tuple[float, float, float]]:
    """The servo box's floor rectangle at its lowest height (m)."""
    (x0, x1), (y0, y1), (z0, _) = box
    return [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0)]


def table_view(
    workspace_m: Sequence[Sequence[float]] | None = None, object_name: str | None = None
) -> ViewSpec:
    """The pick-and-place table (Fig. 5.1), in the ``table`` frame."""
    tx, ty = mjcf.TABLE_HALF_M
    r = mjcf.TARGET_RADIUS_M
    shapes = [
        entity(
            "table",
            "table",
            "cube",
            xyz_m=(0, 0, -0.02),
            size_m=(2 * tx, 2 * ty, 0.04),
            rgba=(0.6, 0.45, 0.3, 1.0),
        ),
        entity(
            "white_target",
            "table",
            "cylinder",
            xyz_m=(*mjcf.WHITE_XY_M, 0.0005),
            size_m=(2 * r, 2 * r, 0.001),
            rgba=(0.95, 0.95, 0.95, 1.0),
        ),
        entity(
            "blue_target",
            "table",
            "cylinder",
            xyz_m=(*mjcf.BLUE_XY_M, mjcf.PLATFORM_TOP_M / 2),
            size_m=(2 * r, 2 * r, mjcf.PLATFORM_TOP_M),
            rgba=(0.2, 0.35, 0.9, 1.0),
        ),
        entity(
            "palm",
            "robot_hand",
            "cube",
            xyz_m=(-0.075, 0, 0.004),
            size_m=(0.04, 0.1, 0.04),
            rgba=_ROBOT,
        ),
        *_fingers(),
        entity("tracked_hand", "tracked_hand", "cube", size_m=(0.03, 0.03, 0.03), rgba=_HUMAN),
    ]
    if workspace_m is not None:
        shapes.append(
            entity("workspace", "table", "line", points_m=_box_outline(workspace_m), rgba=_OUTLINE)
        )
    if object_name is not None:
        o = object_spec(object_name)
        kind = "cylinder" if object_name == "cup" else "cube"
        size = (2 * o.half_depth_m, 2 * o.half_width_m, o.height_m)
        shapes.append(
            entity(
                "object",
                "object",
                kind,
                xyz_m=(0, 0, o.height_m / 2),
                size_m=size,
                rgba=(0.85, 0.2, 0.2, 1.0),
            )
        )
    return ViewSpec(dims=3, entities=tuple(shapes))


def session_view(dims: int, arm_doc: dict[str, object] | None) -> ViewSpec:
    """The view of a runtime session from its arm's dimensions and ``arm`` metadata."""
    if dims == 2:
        return planar_view()
    box = arm_doc.get("workspace_m") if arm_doc else None
    return table_view(box)  # type: ignore[arg-type]  # the controller's (lo, hi) per axis


def attach_view(
    log: SessionLogWriter | ProcessLog, spec: ViewSpec, live: tuple[str, int] | None = None
) -> tuple[FoxgloveView | None, int | None]:
    """Write ``spec``'s view into ``log`` (and serve it live on ``(host, port)``): in the
    log's child process for a :class:`ProcessLog`, else beside the writer. Returns the
    in-process view (to close, which stops its server) and the live server's port."""
    from teleoplab.io.foxglove_view import FoxgloveView
    from teleoplab.io.sessionlog import SessionLogWriter

    if isinstance(log, SessionLogWriter):
        view = FoxgloveView.on_writer(log, spec, live)
        return view, view.port
    return None, log.attach_view(spec, live)


__all__ = ["attach_view", "planar_view", "session_view", "table_view"]
