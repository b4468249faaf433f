"""``robot.ros1_cartesian``: chapter 5's arm, the PR2 right arm under its JT Cartesian controller.

Chapter 5 drove the PR2's right arm with a Jacobian-transpose Cartesian controller; over ROS it
takes a hand pose on ``r_cart/command_pose`` (``geometry_msgs/PoseStamped``), a null-space
posture of the seven joints on ``r_cart/command_posture`` (``std_msgs/Float64MultiArray``)
and reports the hand as the ``x`` of its state, ``r_cart/state``
(``robot_mechanism_controllers/JTCartesianControllerState``, what ``jt_cartesian_controller.cpp``
publishes at 100 Hz; :mod:`teleoplab.arm.pr2_topics`; every name an option). Commands are sent
in the frame (``frame_id``, the controller's root link) of the first state's ``x``; a command
with an orientation (a pose tracker, ``quat_wxyz``) sends it, absolute in the root frame's
axes; one without keeps the orientation of that first ``x``, so the hand holds the attitude it
had when the session started. The box commands
are clamped to is the ROS parameter ``r_cart/workspace_m`` (``[[x0, x1], [y0, y1], [z0,
z1]]`` in the root frame; the twin sets it to its servos' range).

Frame (option ``frame``): ``start`` (the default, §5.2.3's frame as ``robot.pr2-arm``'s):
positions are metres from the hand's first ``x``, so a tracker centred at the hand's
initial position (``--tracker sim`` for a 3-D robot) moves the hand from where it is;
``controller``: the root frame itself (a tracker already in it). Against ``teleoplab ros twin
--robot pr2-arm`` the session is ``robot.pr2-arm``'s over ROS; against ``--robot cartesian``
the pick-and-place scene's slides (the ``cartesian`` sim robot's).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from teleoplab.arm import pr2_topics as topics
from teleoplab.errors import ConfigError, DeviceError
from teleoplab.runtime.backend_spec import BackendSpec, Option
from teleoplab.runtime.backends.ros1 import STALE, WAIT, _Latest, _wait_subscribed
from teleoplab.runtime.cartesian import CartesianController, clip_to_box
from teleoplab.runtime.devices import CartesianCommand, CartesianState, RobotArm
from teleoplab.runtime.registry import BackendContext
from teleoplab.runtime.ros1.messages import pr2_messages
from teleoplab.runtime.ros1.node import MasterWatch, RosTime, ensure_node, publisher, subscriber

if TYPE_CHECKING:
    from teleoplab.runtime.clock import Clock


def _posture(text: str) -> tuple[float, ...]:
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


Quat = tuple[float, float, float, float]


def _unit(quat: Quat | None) -> Quat | None:
    """A unit quaternion (w, x, y, z), or None for no orientation or one that is none (not
    finite, norm far from 1: the held orientation is sent)."""
    if quat is None or not all(math.isfinite(v) for v in quat):
        return None
    n = math.sqrt(math.fsum(v * v for v in quat))
    if not 0.5 < n < 2.0:
        return None
    w, x, y, z = quat
    return (w / n, x / n, y / n, z / n)


class RosCartesianArm(RobotArm[CartesianCommand, CartesianState]):
    """The hand through the JT Cartesian controller's topics (position commands, pose back)."""

    SPEC = BackendSpec(
        "the PR2's right arm over ROS 1 under its JT Cartesian controller (chapter 5): "
        "PoseStamped targets on r_cart/command_pose, the hand from r_cart/state; takes a 3-D "
        "tracker (needs rospy)",
        options=(
            Option("command_topic", str, topics.CART_COMMAND_POSE, "geometry_msgs/PoseStamped"),
            Option("posture_topic", str, topics.CART_COMMAND_POSTURE, "std_msgs/Float64MultiArray"),
            Option(
                "state_topic",
                str,
                topics.CART_STATE,
                "robot_mechanism_controllers/JTCartesianControllerState (the hand: its x)",
            ),
            Option(
                "workspace_param",
                str,
                topics.CART_WORKSPACE_PARAM,
                "the ROS parameter holding the box commands are clamped to",
            ),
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
                "controller: the controller's root frame itself",
                choices=("start", "controller"),
            ),
            STALE,
            WAIT,
        ),
        clock="wall",
        needs=("ros1", "ros1_cartesian"),  # a ROS master and a JT Cartesian controller
    )
    dims = 3

    def __init__(
        self,
        context: BackendContext,
        *,
        command_topic: str = topics.CART_COMMAND_POSE,
        posture_topic: str = topics.CART_COMMAND_POSTURE,
        state_topic: str = topics.CART_STATE,
        workspace_param: str = topics.CART_WORKSPACE_PARAM,
        posture_rad: str = "",
        frame: str = "start",
        stale_after_s: float = 0.1,
        connect_timeout_s: float = 5.0,
    ) -> None:
        super().__init__()
        self.topics = (command_topic, posture_topic, state_topic)
        self.workspace_param = workspace_param
        self.posture_rad = _posture(posture_rad)
        if frame not in ("start", "controller"):
            raise ConfigError(f"frame is start or controller, got {frame!r}")
        self.frame = frame
        self.origin_m = (0.0, 0.0, 0.0)  # the root frame's point the session's 0 is at
        context.shared["robot_dims"] = 3  # a simulated operator gives 3-D hands (sim.py)
        self.stale_after_s, self.timeout_s = float(stale_after_s), float(connect_timeout_s)
        self._state = _Latest()
        self._time = RosTime()
        self._last = CartesianState(0.0, 0.0, 0.0, 0.0, False)
        self._seen: Any = None
        self._fault = ""
        self._master = MasterWatch()
        self._handles: list[Any] = []
        self._ctrl: CartesianController | None = None
        self._msg: Any = None
        self._state_sub: Any = None
        self._hold_quat: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)  # x, y, z, w

    def controller(self) -> CartesianController:
        """The servo box, read from the ROS parameter the first time (the session asks before
        it connects the devices; in frame ``start`` this waits for the first state)."""
        if self._ctrl is None:
            ensure_node()
            import rospy

            if self.frame == "start":
                self._first_state()
            box = rospy.get_param(self.workspace_param, None)
            try:
                self._ctrl = CartesianController(self._shifted(box))
            except (ConfigError, TypeError, ValueError) as exc:
                raise DeviceError(
                    f"ROS parameter {self.workspace_param} must be the box [[x0, x1], [y0, y1],"
                    f" [z0, z1]] in metres the hand may be commanded in ({exc}); set it "
                    "(rosparam set) or run the twin"
                ) from None
        return self._ctrl

    def _first_state(self) -> None:
        """Subscribe to the controller's state (once) and take the frame, attitude and (frame
        ``start``) origin of its first ``x``."""
        if self._state_sub is not None:
            return
        from geometry_msgs.msg import PoseStamped

        cls = pr2_messages().JTCartesianControllerState
        self._state_sub = subscriber(self.topics[2], cls, self._state)
        first = self._state.wait(self.timeout_s, f"{cls._type} on {self.topics[2]}").x
        self._msg = PoseStamped(header=first.header, pose=first.pose)  # its frame, its attitude
        o, p = first.pose.orientation, first.pose.position
        self._hold_quat = (o.x, o.y, o.z, o.w)
        if self.frame == "start":
            self.origin_m = (float(p.x), float(p.y), float(p.z))
            if not all(math.isfinite(v) for v in self.origin_m):
                raise DeviceError(f"the first {self.topics[2]} is not a position: {self.origin_m}")

    def _open(self) -> None:
        ensure_node()
        from geometry_msgs.msg import PoseStamped
        from std_msgs.msg import Float64MultiArray

        self._first_state()
        self.controller()
        pose_pub = publisher(self.topics[0], PoseStamped)
        posture_pub = publisher(self.topics[1], Float64MultiArray)
        self._handles = [pose_pub, posture_pub]
        _wait_subscribed(pose_pub, self.timeout_s, "the JT Cartesian controller's pose commands")
        if self.posture_rad:
            _wait_subscribed(posture_pub, self.timeout_s, "the controller's posture")
            posture_pub.publish(Float64MultiArray(data=list(self.posture_rad)))
        self._master.start()

    def on_start(self, clock: Clock) -> None:
        self._time.on_start(clock)

    def read(self, now_s: float) -> CartesianState:
        self._require_connected()
        msg = self._state.msg
        if msg is not self._seen:
            self._seen, msg = msg, msg.x
            p = msg.pose.position
            t = max(min(self._time.session_s(msg.header.stamp), now_s), self._last.t_s)
            o = self.origin_m
            xyz = (float(p.x) - o[0], float(p.y) - o[1], float(p.z) - o[2])
            self._last = CartesianState(t, *xyz, all(math.isfinite(v) for v in xyz))
        return self._aged(now_s)

    def _aged(self, now_s: float) -> CartesianState:
        last = self._last
        if now_s - last.t_s > self.stale_after_s:
            self._fault = f"no {self.topics[2]} for {self.stale_after_s} s (the robot stopped)"
        elif not self._master.alive:
            self._fault = f"the ROS master at {self._master.uri} stopped answering"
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
        sent = CartesianCommand(*xyz, _unit(cmd.quat_wxyz))
        self._publish(sent, now_s)
        return sent

    def _publish(self, sent: CartesianCommand, now_s: float) -> None:
        msg, o = self._msg, self.origin_m
        msg.header.stamp = self._time.stamp(now_s)
        p, q = msg.pose.position, msg.pose.orientation
        p.x, p.y, p.z = sent.x_m + o[0], sent.y_m + o[1], sent.z_m + o[2]
        w = sent.quat_wxyz
        if w is not None:  # held from now on by a command without one, and at close
            self._hold_quat = (w[1], w[2], w[3], w[0])
        q.x, q.y, q.z, q.w = self._hold_quat
        self._handles[0].publish(msg)

    def _shifted(self, box: Any) -> Any:
        """The root frame's box in the session's frame (``start``: less the origin)."""
        if box is None or self.frame == "controller":
            return box
        origin = self.origin_m
        return [[float(lo) - o, float(hi) - o] for (lo, hi), o in zip(box, origin, strict=True)]

    def _close(self) -> None:
        """Hold the hand where it was last measured, then leave the topics."""
        self._master.stop()
        last = self._last
        try:
            if last.valid and self._msg is not None:
                self._publish(CartesianCommand(last.x_m, last.y_m, last.z_m), last.t_s)
        finally:
            for handle in (*self._handles, self._state_sub):
                if handle is not None:
                    handle.unregister()
            self._handles, self._state_sub = [], None


__all__ = ["RosCartesianArm"]
