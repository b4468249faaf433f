"""``robot.ros1_cartesian``: chapter 5's arm, the PR2 right arm under its JT Cartesian controller,
over ROS 1.

The device is :class:`~teleoplab.runtime.backends.jt_cartesian.JTCartesianArm` (the topics,
frames and orientation rule); here rospy carries it. The hand is the ``x`` of the controller's
state, ``r_cart/state`` (``robot_mechanism_controllers/JTCartesianControllerState``, what
``jt_cartesian_controller.cpp`` publishes at 100 Hz). The box commands are clamped to is the ROS
parameter ``r_cart/workspace_m`` (``[[x0, x1], [y0, y1], [z0, z1]]`` in the root frame; the twin
sets it to its servos' range). The arm watches the ROS master as ``robot.ros1`` does. Against
``teleoplab ros twin --robot pr2-arm`` the session is ``robot.pr2-arm``'s over ROS; against
``--robot cartesian`` the pick-and-place scene's slides (the ``cartesian`` sim robot's).
"""

from __future__ import annotations

from typing import Any

from teleoplab.arm import pr2_topics as topics
from teleoplab.runtime.backend_spec import BackendSpec, Option
from teleoplab.runtime.backends.jt_cartesian import (
    CARTESIAN_OPTIONS,
    CARTESIAN_TOPIC_OPTIONS,
    JTCartesianArm,
    Quat,
)
from teleoplab.runtime.backends.ros1 import STALE, WAIT, _Latest, _wait_subscribed
from teleoplab.runtime.registry import BackendContext
from teleoplab.runtime.ros1.messages import pr2_messages
from teleoplab.runtime.ros1.node import MasterWatch, RosTime, ensure_node, publisher, subscriber


class RosCartesianArm(JTCartesianArm):
    """The hand through the JT Cartesian controller's topics over rospy."""

    SPEC = BackendSpec(
        "the PR2's right arm over ROS 1 under its JT Cartesian controller (chapter 5): "
        "PoseStamped targets on r_cart/command_pose, the hand from r_cart/state; takes a 3-D "
        "tracker (needs rospy)",
        options=(
            *CARTESIAN_TOPIC_OPTIONS,
            Option(
                "workspace_param",
                str,
                topics.CART_WORKSPACE_PARAM,
                "the ROS parameter holding the box commands are clamped to",
            ),
            *CARTESIAN_OPTIONS,
            Option(
                "root_in_table_param",
                str,
                topics.CART_ROOT_IN_TABLE_PARAM,
                "the ROS parameter holding the controller root's position [x, y, z] in the "
                "table frame (m; frame=table)",
            ),
            STALE,
            WAIT,
        ),
        clock="wall",
        needs=("ros1", "ros1_cartesian"),  # a ROS master and a JT Cartesian controller
    )
    TIME = RosTime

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
        root_in_table_param: str = topics.CART_ROOT_IN_TABLE_PARAM,
        stale_after_s: float = 0.1,
        connect_timeout_s: float = 5.0,
    ) -> None:
        super().__init__(
            context,
            command_topic=command_topic,
            posture_topic=posture_topic,
            state_topic=state_topic,
            posture_rad=posture_rad,
            frame=frame,
            stale_after_s=stale_after_s,
            connect_timeout_s=connect_timeout_s,
        )
        self.workspace_param = workspace_param
        self.root_in_table_param = root_in_table_param
        self.workspace_hint = f"set ROS parameter {workspace_param} (rosparam set) or run the twin"
        self._state = _Latest()
        self._master = MasterWatch()
        self._state_sub: Any = None
        self._handles: list[Any] = []
        self._msg: Any = None  # the PoseStamped sent, in the first state's frame

    def _wait_first_state(self) -> Any:
        ensure_node()
        from geometry_msgs.msg import PoseStamped

        cls = pr2_messages().JTCartesianControllerState
        self._state_sub = subscriber(self.topics[2], cls, self._state)
        first = self._state.wait(self.timeout_s, f"{cls._type} on {self.topics[2]}").x
        self._msg = PoseStamped(header=first.header, pose=first.pose)  # its frame, its attitude
        return first

    def _newest_state(self) -> Any:
        return self._state.msg.x

    def _root_in_table(self) -> Any:
        ensure_node()
        import rospy

        return rospy.get_param(self.root_in_table_param, None)

    def _workspace_box(self) -> Any:
        ensure_node()
        import rospy

        return rospy.get_param(self.workspace_param, None)

    def _open_commands(self) -> None:
        from geometry_msgs.msg import PoseStamped
        from std_msgs.msg import Float64MultiArray

        pose_pub = publisher(self.topics[0], PoseStamped)
        posture_pub = publisher(self.topics[1], Float64MultiArray)
        self._handles = [pose_pub, posture_pub]
        _wait_subscribed(pose_pub, self.timeout_s, "the JT Cartesian controller's pose commands")
        if self.posture_rad:
            _wait_subscribed(posture_pub, self.timeout_s, "the controller's posture")
        self._master.start()

    def _write_pose(self, now_s: float, xyz: tuple[float, float, float], xyzw: Quat) -> None:
        msg = self._msg
        msg.header.stamp = self._time.stamp(now_s)
        p, q = msg.pose.position, msg.pose.orientation
        p.x, p.y, p.z = xyz
        q.x, q.y, q.z, q.w = xyzw
        self._handles[0].publish(msg)

    def _write_posture(self, q_rad: tuple[float, ...]) -> None:
        from std_msgs.msg import Float64MultiArray

        self._handles[1].publish(Float64MultiArray(data=list(q_rad)))

    def _link_fault(self) -> str:
        if self._master.alive:
            return ""
        return f"the ROS master at {self._master.uri} stopped answering"

    def _leave(self) -> None:
        self._master.stop()
        for handle in (*self._handles, self._state_sub):
            if handle is not None:
                handle.unregister()
        self._handles, self._state_sub = [], None


__all__ = ["RosCartesianArm"]
