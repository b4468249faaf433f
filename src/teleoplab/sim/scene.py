"""The pick-and-place scene at run time: one MuJoCo model and data, named views into them,
resetting and placing the object, stepping in MuJoCo's C loop, and stability checks.

Physics runs with ``mujoco.mj_step(model, data, nstep)``; the 1 kHz control loop steps one
tick at a time only because the haptic renderer must see every tick (§4.3, 1 kHz).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from teleoplab.errors import ConfigError
from teleoplab.sim import mjcf
from teleoplab.sim.objects import CupWallSpec, ObjectSpec, object_spec

_TARGETS = {"white": (*mjcf.WHITE_XY_M, 0.0), "blue": (*mjcf.BLUE_XY_M, mjcf.PLATFORM_TOP_M)}


def target_surface_m(target: str) -> np.ndarray:
    """Centre of a target's top surface (table frame, m)."""
    try:
        return np.array(_TARGETS[target], dtype=float)
    except KeyError:
        raise ConfigError(f"unknown target {target!r}; choose 'white' or 'blue'") from None


@dataclass(frozen=True)
class SensorSlices:
    pads: slice  # 44 touch cells, left finger's 22 then right's, PR2 order (N)
    wrist: slice
    adxl_a: slice
    adxl_b: slice
    loadcell: int
    object_base: int
    aperture: int
    aperture_rate: int


class PickPlaceScene:
    """The scene of Fig. 5.1 with one object (``"block"`` or ``"cup"``)."""

    def __init__(
        self,
        object_name: str = "block",
        *,
        timestep_s: float = 0.001,
        cup_wall: CupWallSpec | None = None,
    ) -> None:
        self.object: ObjectSpec = object_spec(object_name)
        self.wall = (cup_wall or CupWallSpec()) if object_name == "cup" else None
        self.model = mujoco.MjModel.from_xml_string(
            mjcf.scene_xml(self.object, self.wall, timestep_s)
        )
        self.data = mujoco.MjData(self.model)
        self.dt_s = float(self.model.opt.timestep)
        self._ids()
        self.reset()

    # -- names ---------------------------------------------------------------------------
    def _ids(self) -> None:
        m = self.model
        aid = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, n)  # noqa: E731
        jid = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)  # noqa: E731
        gid = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, n)  # noqa: E731
        sadr = lambda n: int(m.sensor_adr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, n)])  # noqa: E731
        self.act_hand = [aid(f"hand_{a}") for a in "xyz"]
        self.act_gripper = aid("gripper")
        self.act_finger = aid("finger_impedance")
        self.act_motor = aid("device_motor")
        self.act_walls = [aid("wall_left"), aid("wall_right")] if self.wall else []
        self.qadr_hand = [int(m.jnt_qposadr[jid(f"hand_{a}")]) for a in "xyz"]
        self.vadr_hand = [int(m.jnt_dofadr[jid(f"hand_{a}")]) for a in "xyz"]
        self.qadr_fingers = [int(m.jnt_qposadr[jid(f"finger_{s}")]) for s in ("left", "right")]
        self.qadr_device = int(m.jnt_qposadr[jid("device")])
        self.vadr_device = int(m.jnt_dofadr[jid("device")])
        self.qadr_object = int(m.jnt_qposadr[jid("object")])
        self.vadr_object = int(m.jnt_dofadr[jid("object")])
        self.qadr_walls = (
            [int(m.jnt_qposadr[jid(f"wall_{s}")]) for s in ("left", "right")] if self.wall else []
        )
        self.body_object = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "object")
        first_pad = sadr("left_back")
        self.sensors = SensorSlices(
            pads=slice(first_pad, first_pad + 44),
            wrist=slice(sadr("wrist_imu"), sadr("wrist_imu") + 3),
            adxl_a=slice(sadr("adxl_a"), sadr("adxl_a") + 3),
            adxl_b=slice(sadr("adxl_b"), sadr("adxl_b") + 3),
            loadcell=sadr("loadcell"),
            object_base=sadr("object_base"),
            aperture=sadr("aperture"),
            aperture_rate=sadr("aperture_rate"),
        )
        sd = self.data.sensordata  # views into MjData's buffer stay live for its lifetime
        self.pads_left_n = sd[first_pad : first_pad + 22]
        self.pads_right_n = sd[first_pad + 22 : first_pad + 44]
        hand_geoms = ["palm", "wrist", "finger_left", "finger_right", "link_left", "link_right"]
        self.geoms_hand = np.array([gid(n) for n in hand_geoms])
        self.geoms_support = np.array([gid("table"), gid("platform")])
        self.geoms_object = np.array(
            [
                gid(n)
                for n in ("object", "cup_rim", "cup_front", "cup_back", "wall_left", "wall_right")
                if gid(n) >= 0
            ]
        )
        self.geom_floor = gid("floor")
        lookup = np.zeros((3, m.ngeom), dtype=bool)  # geom id -> kind, cheaper than np.isin
        for row, ids in enumerate((self.geoms_hand, self.geoms_support, self.geoms_object)):
            lookup[row, ids] = True
        self._is_hand, self._is_support, self._is_object = lookup

    # -- setting up ----------------------------------------------------------------------
    def reset(self, object_at: str = "white") -> None:
        """Everything at rest: hand home and open, object upright on ``object_at``."""
        mujoco.mj_resetData(self.model, self.data)
        d = self.data
        d.qpos[self.qadr_hand] = mjcf.HAND_HOME_M
        d.ctrl[self.act_hand] = mjcf.HAND_HOME_M
        half = mjcf.MAX_APERTURE_M / 2
        d.qpos[self.qadr_fingers] = half
        d.ctrl[self.act_gripper] = mjcf.STALL_FORCE_N * 0.3
        d.qpos[self.qadr_device] = mjcf.MAX_APERTURE_M / 0.056
        d.ctrl[self.act_finger] = d.qpos[self.qadr_device]
        self.place_object(object_at)
        self.renew_cup()
        mujoco.mj_forward(self.model, self.data)

    def place_object(self, target: str) -> None:
        """Stand the object upright at rest on a target (the experimenter's reset)."""
        q = self.qadr_object
        self.data.qpos[q : q + 3] = target_surface_m(target) + np.array([0.0, 0.0, 0.0005])
        self.data.qpos[q + 3 : q + 7] = (1.0, 0.0, 0.0, 0.0)
        self.data.qvel[self.vadr_object : self.vadr_object + 6] = 0.0

    def renew_cup(self) -> None:
        """A fresh cup: no dent, full buckling strength (after a crush, §5.3)."""
        if self.wall is None:
            return
        for a, q in zip(self.act_walls, self.qadr_walls, strict=True):
            self.data.ctrl[a] = 0.0
            self.data.qpos[q] = 0.0
            self.model.actuator_forcerange[a] = (-self.wall.buckle_n, self.wall.buckle_n)

    # -- per tick ------------------------------------------------------------------------
    def step(self, nstep: int = 1) -> None:
        mujoco.mj_step(self.model, self.data, nstep)

    def update_cup_plasticity(self) -> None:
        """Yield each buckled wall (the dent follows), softening its buckling force."""
        if self.wall is None:
            return
        w, d, m = self.wall, self.data, self.model
        for a, q in zip(self.act_walls, self.qadr_walls, strict=True):
            dent = float(d.ctrl[a])
            fb = float(m.actuator_forcerange[a, 1])
            yielded = float(d.qpos[q]) - fb / w.k_wall_n_per_m
            if yielded > dent:
                d.ctrl[a] = min(yielded, w.max_deflection_m)
                fb = w.buckle_force_after(float(d.ctrl[a]))
                m.actuator_forcerange[a] = (-fb, fb)

    # -- readings ------------------------------------------------------------------------
    @property
    def time_s(self) -> float:
        return float(self.data.time)

    def hand_pos_m(self) -> np.ndarray:
        return self.data.qpos[self.qadr_hand].copy()

    def aperture_m(self) -> float:
        return float(self.data.sensordata[self.sensors.aperture])

    def object_pos_m(self) -> np.ndarray:
        q = self.qadr_object
        return self.data.qpos[q : q + 3].copy()

    def object_tilt_rad(self) -> float:
        """Angle between the object's axis and the vertical."""
        w, x, y, z = self.data.qpos[self.qadr_object + 3 : self.qadr_object + 7].tolist()
        cos_tilt = 1.0 - 2.0 * (x * x + y * y) / max(w * w + x * x + y * y + z * z, 1e-12)
        return math.acos(min(max(cos_tilt, -1.0), 1.0))

    def object_yaw_rad(self) -> float:
        """The object's heading about the vertical: the angle of its x axis projected on the
        table, from the table frame's x (counterclockwise seen from above positive)."""
        w, x, y, z = self.data.qpos[self.qadr_object + 3 : self.qadr_object + 7].tolist()
        return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))

    def object_velocity(self) -> np.ndarray:
        return self.data.qvel[self.vadr_object : self.vadr_object + 3].copy()

    def wall_deflection_m(self) -> tuple[float, float]:
        if self.wall is None:
            return (0.0, 0.0)
        q = self.data.qpos
        return (float(q[self.qadr_walls[0]]), float(q[self.qadr_walls[1]]))

    def wall_dent_m(self) -> float:
        return max((float(self.data.ctrl[a]) for a in self.act_walls), default=0.0)

    def finger_forces_n(self) -> tuple[float, float]:
        """True normal force on each finger's 15 pad cells (N): what the arrays measure."""
        pads = self.data.sensordata[self.sensors.pads]
        return float(pads[7:22].sum()), float(pads[29:44].sum())

    def hand_contacts(self) -> tuple[bool, bool]:
        """(hand touches table or platform, hand touches object) from this tick's contacts."""
        n = self.data.ncon
        if n == 0:
            return False, False
        g1 = self.data.contact.geom1[:n]
        g2 = self.data.contact.geom2[:n]
        hand = self._is_hand[g1] | self._is_hand[g2]
        support = self._is_support[g1] | self._is_support[g2]
        obj = self._is_object[g1] | self._is_object[g2]
        return bool((hand & support).any()), bool((hand & obj).any())

    def physics_problem(self) -> str | None:
        """Why the physics can no longer be trusted (NaN, blow-up, penetration), or ``None``."""
        d = self.data
        if not (np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()):
            return "non-finite state (NaN/inf)"
        if np.abs(d.qvel).max() > 50.0:
            return f"velocity blow-up ({np.abs(d.qvel).max():.0f} m/s or rad/s)"
        if d.ncon and d.contact.dist[: d.ncon].min() < -0.01:
            return f"penetration of {-1000 * d.contact.dist[: d.ncon].min():.0f} mm"
        return None
