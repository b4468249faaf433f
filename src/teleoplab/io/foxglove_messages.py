"""The Foxglove SDK's well-known messages for the 3-D view, built and encoded (protobuf)."""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

from foxglove.messages import (
    Color,
    CubePrimitive,
    CylinderPrimitive,
    FrameTransform,
    FrameTransforms,
    LinePrimitive,
    LinePrimitiveLineType,
    Point3,
    Pose,
    Quaternion,
    SceneEntity,
    SceneUpdate,
    Timestamp,
    Vector3,
)

_IDENTITY = Quaternion(x=0.0, y=0.0, z=0.0, w=1.0)


def stamp(t_s: float) -> Timestamp:
    ns = max(0, round(t_s * 1e9))
    return Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def yaw(angle_rad: float) -> Quaternion:
    """A rotation about z (the arm's joints are vertical axes, 3.2.1)."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(angle_rad / 2), w=math.cos(angle_rad / 2))


def transforms(
    t_s: float, frames: Iterable[tuple[str, str, tuple[float, float, float], float]]
) -> bytes:
    """``foxglove.FrameTransforms`` of ``(parent, child, xyz_m, yaw_rad)`` at ``t_s``."""
    ts = stamp(t_s)
    return FrameTransforms(
        transforms=[
            FrameTransform(
                timestamp=ts,
                parent_frame_id=parent,
                child_frame_id=child,
                translation=Vector3(x=xyz[0], y=xyz[1], z=xyz[2]),
                rotation=yaw(angle) if angle else _IDENTITY,
            )
            for parent, child, xyz, angle in frames
        ]
    ).encode()


def _pose(xyz: list[float]) -> Pose:
    return Pose(position=Vector3(x=xyz[0], y=xyz[1], z=xyz[2]), orientation=_IDENTITY)


def _scene_entity(t_s: float, doc: dict[str, Any]) -> SceneEntity:
    color = Color(r=doc["rgba"][0], g=doc["rgba"][1], b=doc["rgba"][2], a=doc["rgba"][3])
    common = {"timestamp": stamp(t_s), "frame_id": doc["frame"], "id": doc["id"]}
    kind = doc["kind"]
    if kind == "line":
        points = [Point3(x=p[0], y=p[1], z=p[2]) for p in doc["points_m"]]
        line = LinePrimitive(
            type=LinePrimitiveLineType.LineLoop,
            pose=_pose([0.0, 0.0, 0.0]),
            thickness=3.0,
            scale_invariant=True,
            points=points,
            color=color,
        )
        return SceneEntity(**common, frame_locked=True, lines=[line])
    size = Vector3(x=doc["size_m"][0], y=doc["size_m"][1], z=doc["size_m"][2])
    if kind == "cube":
        cube = CubePrimitive(pose=_pose(doc["xyz_m"]), size=size, color=color)
        return SceneEntity(**common, frame_locked=True, cubes=[cube])
    cylinder = CylinderPrimitive(
        pose=_pose(doc["xyz_m"]), size=size, bottom_scale=1.0, top_scale=1.0, color=color
    )
    return SceneEntity(**common, frame_locked=True, cylinders=[cylinder])


def scene_update(t_s: float, entities: Iterable[dict[str, Any]]) -> bytes:
    """``foxglove.SceneUpdate`` of the view's entities (each stays until replaced)."""
    return SceneUpdate(entities=[_scene_entity(t_s, doc) for doc in entities]).encode()


__all__ = ["scene_update", "stamp", "transforms", "yaw"]
