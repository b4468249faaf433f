"""Chapter 5's arm under the PR2's JT Cartesian controller, whatever carries its messages.

Chapter 5 drove the PR2's right arm with a Jacobian-transpose Cartesian controller; it takes a
hand pose on ``r_cart/command_pose`` (``geometry_msgs/PoseStamped``), a null-space posture of
the seven joints on ``r_cart/command_posture`` (``std_msgs/Float64MultiArray``) and reports
the hand as the ``x`` (a ``geometry_msgs/PoseStamped``) of its state on ``r_cart/state``
(``robot_mechanism_controllers/JTCartesianControllerState``; :mod:`teleoplab.arm.pr2_topics`).
:class:`JTCartesianArm` is
that device for any transport (``robot.ros1_cartesian``: rospy; ``robot.ros2_cartesian``:
DDS); a subclass says how messages come and go and where the workspace box is stated.

Commands are sent in the frame (``frame_id``, the controller's root link) of the first state's
``x``; a command with an orientation (a pose tracker, ``quat_wxyz``) sends it, absolute in the
root frame's axes; one without keeps the orientation of that first ``x``, so the hand holds
the attitude it had when the session started.

Frame (option ``frame``): ``start`` (the default, §5.2.3's frame as ``robot.pr2-arm``'s):
positions are metres from the hand's first ``x``, so a tracker centred at the hand's
initial position (``--tracker sim`` for a 3-D robot) moves the hand from where it is;
``controller``: the root frame itself (a tracker already in it); ``table``: the lab's table
frame, the root's position in it stated by the transport (ROS 1: the parameter
``r_cart/root_in_table_m``, which the twin sets; a person who works in the table frame, the
pick-and-place study's).
"""

from __future__ import annotations

import math
from abc import abstractmethod
from typing import TYPE_CHECKING, Any

from teleoplab.arm import pr2_topics as topics
from teleoplab.errors import ConfigError, DeviceError
from teleoplab.runtime.backend_spec import Option
from teleoplab.runtime.cartesian import CartesianController, clip_to_box
from teleoplab.runtime.devices import CartesianCommand, CartesianState, RobotArm
from teleoplab.runtime.registry import BackendContext

if TYPE_CHECKING:
    from teleoplab.runtime.clock import Clock
    from teleoplab.runtime.ros1.node import RosTime

Quat = tuple[float, float, float, float]

#: the JT Cartesian arm's topics, posture and frame, over ROS 1 and ROS 2
CARTESIAN_TOPIC_OPTIONS = (
    Option("command_topic", str, topics.CART_COMMAND_POSE, "geometry_msgs/PoseStamped"),
    Option("posture_topic", str, topics.CART_COMMAND_POSTURE, "std_msgs/Float64MultiArray"),
    Option(
        "state_topic",
        str,
        topics.CART_STATE,
        "robot_mechanism_controllers/JTCartesianControllerState (the hand: its x)",
    ),
)
CARTESIAN_OPTIONS = (
    Option(
        "posture_rad",
        str,
        "",
        "a null-space posture sent once at connect: seven comma-separated joint "
        "angles (r_arm_controller's order); empty: none",
    ),
    Option(
        "frame",
        str,
        "start",
        "start: metres from the hand's first state (5.2.3, as robot.pr2-arm); "
        "controller: the controller's root frame itself; table: the lab's table frame (the "
        "root's position in it as the transport states it; ROS 1: root_in_table_param)",
        choices=("start", "controller", "table"),
    ),
)


def parse_posture(text: str) -> tuple[float, ...]:
    """``posture_rad``: seven finite comma-separated angles [rad], or none (empty)."""
    if not text:
        return ()
    try:
        q = tuple(float(v) for v in text.split(","))
    except ValueError:
        q = ()
    if len(q) != len(topics.R_ARM_JOINTS) or not all(math.isfinite(v) for v in q):
        raise ConfigError(
            f"posture_rad must be {len(topics.R_ARM_JOINTS)} comma-separated angles in rad "
            f"({', '.join(topics.R_ARM_JOINTS)}), got {text!r}"
        )
    return q


def unit_quat(quat: Quat | None) -> Quat | None:
    """A unit quaternion (w, x, y, z), or None for no orientation or one that is none (not
    finite, norm far from 1: the held orientation is sent)."""
    if quat is None or not all(math.isfinite(v) for v in quat):
        return None
    n = math.sqrt(math.fsum(v * v for v in quat))
    if not 0.5 < n < 2.0:
        return None
    w, x, y, z = quat
    return (w / n, x / n, y / n, z / n)


class JTCartesianArm(RobotArm[CartesianCommand, CartesianState]):
    """The hand through the JT Cartesian controller's topics (position commands, pose back)."""

    dims = 3
    TIME: type[RosTime]  # header stamps <-> session time, per transport
    workspace_hint = ""  # where the workspace box is stated, for the error when it is not

    def __init__(
        self,
        context: BackendContext,
        *,
        command_topic: str,
        posture_topic: str,
        state_topic: str,
        posture_rad: str,
        frame: str,
        stale_after_s: float,
        connect_timeout_s: float,
    ) -> None:
        super().__init__()
        self.topics = (command_topic, posture_topic, state_topic)
        self.posture_rad = parse_posture(posture_rad)
        if frame not in ("start", "controller", "table"):
            raise ConfigError(f"frame is start, controller or table, got {frame!r}")
        self.frame = frame
        self.origin_m = (0.0, 0.0, 0.0)  # the root frame's point the session's 0 is at
        context.shared["robot_dims"] = 3  # a simulated operator gives 3-D hands (sim.py)
        self.stale_after_s, self.timeout_s = float(stale_after_s), float(connect_timeout_s)
        self._time = self.TIME()
        self._last = CartesianState(0.0, 0.0, 0.0, 0.0, False)
        self._seen: Any = None  # the state message last read
        self._fault = ""
        self._ctrl: CartesianController | None = None
        self._first: Any = None  # the first x: its frame, attitude and (start) origin
        self.frame_id = ""
        self._hold_quat: Quat = (0.0, 0.0, 0.0, 1.0)  # x, y, z, w (the message's order)

    # -- the transport ---------------------------------------------------------------------
    @abstractmethod
    def _wait_first_state(self) -> Any:
        """Subscribe to the state and return its first ``x`` (within ``timeout_s``)."""

    @abstractmethod
    def _newest_state(self) -> Any:
        """The newest state's ``x`` (the same object if no state came since)."""

    @abstractmethod
    def _workspace_box(self) -> Any:
        """The box ``[[x0, x1], [y0, y1], [z0, z1]]`` in the root frame, as stated (or None)."""

    @abstractmethod
    def _open_commands(self) -> None:
        """The pose and posture publishers, once the controller reads them."""

    @abstractmethod
    def _write_pose(self, now_s: float, xyz: tuple[float, float, float], xyzw: Quat) -> None:
        """Publish one PoseStamped in :attr:`frame_id`, stamped ``now_s`` (session time)."""

    @abstractmethod
    def _write_posture(self, q_rad: tuple[float, ...]) -> None:
        """Publish one Float64MultiArray posture of the seven joints."""

    @abstractmethod
    def _leave(self) -> None:
        """Drop the transport's publishers and subscriptions."""

    def _link_fault(self) -> str:
        """Why the link is down though messages are fresh ("" if it is up)."""
        return ""

    def _root_in_table(self) -> Any:
        """The controller root's position ``[x, y, z]`` in the table frame (m; its axes the
        table's), as the transport states it (frame ``table``)."""
        raise ConfigError(f"frame=table is not available over {type(self).__name__}'s transport")

    def _table_origin(self) -> tuple[float, float, float]:
        """The root frame's point at the table frame's origin: minus the root's position."""
        root = self._root_in_table()
        try:
            x, y, z = (float(v) for v in root)
            if not all(math.isfinite(v) for v in (x, y, z)):
                raise ValueError("not finite")
        except (TypeError, ValueError) as exc:
            raise DeviceError(
                f"the controller root's position in the table frame must be [x, y, z] in "
                f"metres ({exc}, got {root!r}); set it from the lab's calibration of the robot "
                "against the motion capture, or run the twin"
            ) from None
        return (-x, -y, -z)

    # -- the device ------------------------------------------------------------------------
    def controller(self) -> CartesianController:
        """The servo box, read the first time (the session asks before it connects the
        devices; in frame ``start`` this waits for the first state)."""
        if self._ctrl is None:
            if self.frame == "start":
                self._first_state()
            elif self.frame == "table":
                self.origin_m = self._table_origin()
            box = self._workspace_box()
            try:
                self._ctrl = CartesianController(self._shifted(box))
            except (ConfigError, TypeError, ValueError) as exc:
                raise DeviceError(
                    f"the workspace must be the box [[x0, x1], [y0, y1], [z0, z1]] in metres "
                    f"the hand may be commanded in ({exc}); {self.workspace_hint}"
                ) from None
        return self._ctrl

    def _first_state(self) -> None:
        """Take the frame, attitude and (frame ``start``) origin of the first state's ``x``."""
        if self._first is not None:
            return
        first = self._first = self._wait_first_state()
        o, p = first.pose.orientation, first.pose.position
        self.frame_id = str(first.header.frame_id)
        self._hold_quat = (float(o.x), float(o.y), float(o.z), float(o.w))
        if self.frame == "start":
            self.origin_m = (float(p.x), float(p.y), float(p.z))
            if not all(math.isfinite(v) for v in self.origin_m):
                raise DeviceError(f"the first {self.topics[2]} is not a position: {self.origin_m}")

    def _open(self) -> None:
        self._first_state()
        self.controller()
        self._open_commands()
        if self.posture_rad:
            self._write_posture(self.posture_rad)

    def on_start(self, clock: Clock) -> None:
        self._time.on_start(clock)

    def read(self, now_s: float) -> CartesianState:
        self._require_connected()
        msg = self._newest_state()
        if msg is not self._seen:
            self._seen = msg
            p = msg.pose.position
            t = max(min(self._time.session_s(msg.header.stamp), now_s), self._last.t_s)
            o = self.origin_m
            xyz = (float(p.x) - o[0], float(p.y) - o[1], float(p.z) - o[2])
            self._last = CartesianState(t, *xyz, all(math.isfinite(v) for v in xyz))
        return self._aged(now_s)

    def _aged(self, now_s: float) -> CartesianState:
        last = self._last
        link = self._link_fault()
        if now_s - last.t_s > self.stale_after_s:
            self._fault = f"no {self.topics[2]} for {self.stale_after_s} s (the robot stopped)"
        elif link:
            self._fault = link
        else:
            self._fault = "" if last.valid else f"malformed {self.topics[2]}"
            return last
        return CartesianState(last.t_s, last.x_m, last.y_m, last.z_m, False)

    @property
    def fault(self) -> str:
        return self._fault

    def command(self, cmd: CartesianCommand, now_s: float) -> CartesianCommand:
        self._require_connected()
        xyz = clip_to_box(self.controller().workspace, cmd.x_m, cmd.y_m, cmd.z_m)
        sent = CartesianCommand(*xyz, unit_quat(cmd.quat_wxyz))
        self._publish(sent, now_s)
        return sent

    def _publish(self, sent: CartesianCommand, now_s: float) -> None:
        o, w = self.origin_m, sent.quat_wxyz
        if w is not None:  # held from now on by a command without one, and at close
            self._hold_quat = (w[1], w[2], w[3], w[0])
        xyz = (sent.x_m + o[0], sent.y_m + o[1], sent.z_m + o[2])
        self._write_pose(now_s, xyz, self._hold_quat)

    def _shifted(self, box: Any) -> Any:
        """The root frame's box in the session's frame (``start``, ``table``: less the
        origin)."""
        if box is None or self.frame == "controller":
            return box
        origin = self.origin_m
        return [[float(lo) - o, float(hi) - o] for (lo, hi), o in zip(box, origin, strict=True)]

    def _close(self) -> None:
        """Hold the hand where it was last measured, then leave the topics."""
        last = self._last
        try:
            if last.valid:
                self._publish(CartesianCommand(last.x_m, last.y_m, last.z_m), last.t_s)
        finally:
            self._leave()


__all__ = [
    "CARTESIAN_OPTIONS",
    "CARTESIAN_TOPIC_OPTIONS",
    "JTCartesianArm",
    "parse_posture",
    "unit_quat",
]
