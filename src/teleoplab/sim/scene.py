"""The pick-and-place scene at run time: one MuJoCo model and data, named views into them,
resetting and placing the object, stepping in MuJoCo's C loop, and stability checks.

Physics runs with ``mujoco.mj_step(model, data, nstep)``; the 1 kHz control loop steps one
tick at a time only because the haptic renderer must see every tick (§4.3, 1 kHz).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from teleoplab.errors import ConfigError
from teleoplab.sim import mjcf
from teleoplab.sim.objects import CupWallSpec, ObjectSpec, object_spec

_TARGETS = {"white": (*mjcf.WHITE_XY_M, 0.0), "blue": (*mjcf.BLUE_XY_M, mjcf.PLATFORM_TOP_M)}


def tilt_rad(w: float, x: float, y: float, z: float) -> float:
    """The angle between a body's z axis and the vertical, from its orientation (w, x, y, z)."""
    cos_tilt = 1.0 - 2.0 * (x * x + y * y) / max(w * w + x * x + y * y + z * z, 1e-12)
    return math.acos(min(max(cos_tilt, -1.0), 1.0))


def yaw_rad(w: float, x: float, y: float, z: float) -> float:
    """A body's heading about the vertical: the angle of its x axis projected on the table,
    from the table frame's x (counterclockwise seen from above positive)."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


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


#: The PR2 arm's starting posture before :func:`~teleoplab.sim.jt_controller.solve_home`
#: puts its gripper at the hand's home, level and forward: shoulder pan, lift, upper-arm roll,
#: elbow flex, forearm roll, wrist flex, wrist roll [rad] (elbow bent out to the side and
#: down, as the PR2 holds its arm over a table).
ARM_SEED_RAD = (0.3, 0.4, -1.2, -1.6, 1.2, -0.6, 0.0)


class PickPlaceScene:
    """The scene of Fig. 5.1 with one object (``"block"`` or ``"cup"``), the gripper on its
    Cartesian slides or on the PR2 right arm (``robot``, one of :data:`mjcf.ROBOTS`).

    On the arm, ``control`` (set by its controller) is called before every physics step, with
    the kinematics of the state about to be integrated (``mj_step1``), to write the joint
    torques."""

    def __init__(
        self,
        object_name: str = "block",
        *,
        timestep_s: float = 0.001,
        cup_wall: CupWallSpec | None = None,
        robot: str = "slides",
    ) -> None:
        self.object: ObjectSpec = object_spec(object_name)
        self.wall = (cup_wall or CupWallSpec()) if object_name == "cup" else None
        self.robot = robot
        self.model = mujoco.MjModel.from_xml_string(
            mjcf.scene_xml(self.object, self.wall, timestep_s, robot=robot)
        )
        self.data = mujoco.MjData(self.model)
        self.dt_s = float(self.model.opt.timestep)
        self.control: Callable[[], object] | None = None
        self._ids()
        self.arm_home_rad = self._arm_home() if robot == "pr2-arm" else None
        self.reset()

    def _arm_home(self) -> np.ndarray:
        from teleoplab.sim.jt_controller import solve_home

        return solve_home(self.model, self.data, mjcf.HAND_HOME_M, ARM_SEED_RAD)

    # -- names ---------------------------------------------------------------------------
    def _ids(self) -> None:
        m = self.model
        aid = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, n)  # noqa: E731
        jid = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)  # noqa: E731
        gid = lambda n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, n)  # noqa: E731
        sadr = lambda n: int(m.sensor_adr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, n)])  # noqa: E731
        arm = self.robot == "pr2-arm"
        self.act_hand = [] if arm else [aid(f"hand_{a}") for a in "xyz"]
        self.act_gripper = aid("gripper")
        self.act_finger = aid("finger_impedance")
        self.act_motor = aid("device_motor")
        self.act_walls = [aid("wall_left"), aid("wall_right")] if self.wall else []
        self.qadr_hand = [] if arm else [int(m.jnt_qposadr[jid(f"hand_{a}")]) for a in "xyz"]
        self.vadr_hand = [] if arm else [int(m.jnt_dofadr[jid(f"hand_{a}")]) for a in "xyz"]
        self.site_tool = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "tool")
        self.qadr_arm = self.vadr_arm = slice(0, 0)  # the arm's seven joints, if any
        if arm:
            q0, v0 = (int(a[jid("r_shoulder_pan_joint")]) for a in (m.jnt_qposadr, m.jnt_dofadr))
            self.qadr_arm, self.vadr_arm = slice(q0, q0 + 7), slice(v0, v0 + 7)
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
        kind = np.zeros(m.ngeom, dtype=int)  # geom id -> kind bits: hand 1, support 2, object 4
        kinds = (self.geoms_hand, self.geoms_support, self.geoms_object)
        for bit, ids in zip((1, 2, 4), kinds, strict=True):
            kind[ids] |= bit
        self._kind: list[int] = kind.tolist()

    # -- setting up ----------------------------------------------------------------------
    def reset(self, object_at: str = "white") -> None:
        """Everything at rest: hand home and open, object upright on ``object_at``."""
        mujoco.mj_resetData(self.model, self.data)
        d = self.data
        if self.arm_home_rad is not None:
            d.qpos[self.qadr_arm] = self.arm_home_rad
        else:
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
        control = self.control
        if control is None:
            mujoco.mj_step(self.model, self.data, nstep)
            return
        m, d = self.model, self.data
        for _ in range(nstep):
            mujoco.mj_step1(m, d)
            control()
            mujoco.mj_step2(m, d)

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
        """The gripper's tool frame, between the fingertip pads (table frame, m)."""
        if self.arm_home_rad is not None:
            return self.data.site_xpos[self.site_tool].copy()
        return self.data.qpos[self.qadr_hand].copy()

    def jaw_axis(self) -> np.ndarray:
        """The unit vector across the jaw, toward the left finger (table frame): the tool
        frame's y on the arm (it turns with the wrist), the table's y on the slides."""
        if self.arm_home_rad is not None:
            return self.data.site_xmat[self.site_tool].reshape(3, 3)[:, 1].copy()
        return np.array([0.0, 1.0, 0.0])

    def aperture_m(self) -> float:
        return float(self.data.sensordata[self.sensors.aperture])

    def object_pos_m(self) -> np.ndarray:
        q = self.qadr_object
        return self.data.qpos[q : q + 3].copy()

    def object_tilt_rad(self) -> float:
        """Angle between the object's axis and the vertical."""
        return tilt_rad(*self.data.qpos[self.qadr_object + 3 : self.qadr_object + 7].tolist())

    def object_yaw_rad(self) -> float:
        """The object's heading about the vertical (:func:`yaw_rad`)."""
        return yaw_rad(*self.data.qpos[self.qadr_object + 3 : self.qadr_object + 7].tolist())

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
        # a handful of contacts: a loop over their geom pairs with each geom's kind bits
        # (hand 1, support 2, object 4) costs a tenth of six boolean-indexing array calls
        kind, support, obj = self._kind, False, False
        for g1, g2 in self.data.contact.geom[:n].tolist():
            k1, k2 = kind[g1], kind[g2]
            if k1 & 1 or k2 & 1:
                other = k2 if k1 & 1 else k1
                support = support or bool(other & 2)
                obj = obj or bool(other & 4)
        return support, obj

    def physics_problem(self) -> str | None:
        """Why the physics can no longer be trusted (NaN, blow-up, penetration), or ``None``."""
        d = self.data
        # a sum is finite exactly when every term is (NaN and inf propagate; the state's
        # values are far from float64's overflow): one reduction per array, not two calls
        if not (math.isfinite(float(d.qpos.sum())) and math.isfinite(float(d.qvel.sum()))):
            return "non-finite state (NaN/inf)"
        fastest = float(np.abs(d.qvel).max())
        if fastest > 50.0:
            return f"velocity blow-up ({fastest:.0f} m/s or rad/s)"
        if d.ncon:
            deepest = float(d.contact.dist[: d.ncon].min())
            if deepest < -0.01:
                return f"penetration of {-1000 * deepest:.0f} mm"
        return None
