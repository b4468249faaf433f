"""The ROS 2 messages teleoplab speaks, as Cyclone DDS IDL types (no ROS 2 install needed).

A ROS 2 node publishes ``pkg/msg/Type`` as the DDS type ``pkg::msg::dds_::Type_`` (the
``rosidl_typesupport`` naming, which rmw_cyclonedds_cpp uses), its fields in the ``.msg``
file's order, CDR little-endian with the 4-byte encapsulation header. These classes declare
the same structs field for field (``builtin_interfaces``, ``std_msgs``, ``geometry_msgs``,
``sensor_msgs``, ``trajectory_msgs``, as ROS 2 Humble defines them); their serialised bytes
are tested against the ``rosbags`` package's ROS 2 CDR serialiser (tests/runtime/
test_ros2_dds.py), which builds its types from ROS 2's own definitions. Only the types of
:mod:`teleoplab.runtime.backends.ros2` are here.

The PR2's own types have no ROS 2 release. ``pr2_msgs`` was ported by the community
(github.com/sarthou/pr2_common, branch ros2, commit df0310f: ``PressureState.msg`` and
``AccelerometerState.msg`` are the ROS 1 fields with ``std_msgs/Header``); no ROS 2 port of
``pr2_controllers_msgs`` or ``robot_mechanism_controllers`` was found, so ``Pr2GripperCommand``,
``JointControllerState`` and the JT Cartesian controller's ``JTCartesianControllerState`` are
the ROS 1 definitions (``teleoplab/runtime/ros1/msg``) read as ROS 2 ``.msg`` files, as
rosidl would build them (ROS 2's Header has no ``seq``). rosbags' types for the test are built
from those same ``.msg`` files.
"""

# no ``from __future__ import annotations``: Cyclone DDS reads the field types at class creation
from dataclasses import dataclass, field

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import float64, int16, int32, sequence, uint32


@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32 = 0
    nanosec: uint32 = 0


@dataclass
class Duration(IdlStruct, typename="builtin_interfaces::msg::dds_::Duration_"):
    sec: int32 = 0
    nanosec: uint32 = 0


@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time = field(default_factory=Time)
    frame_id: str = ""


@dataclass
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@dataclass
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@dataclass
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0
    w: float64 = 1.0  # ROS 2's default: the identity


@dataclass
class Pose(IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Point = field(default_factory=Point)
    orientation: Quaternion = field(default_factory=Quaternion)


@dataclass
class PoseStamped(IdlStruct, typename="geometry_msgs::msg::dds_::PoseStamped_"):
    header: Header = field(default_factory=Header)
    pose: Pose = field(default_factory=Pose)


@dataclass
class Transform(IdlStruct, typename="geometry_msgs::msg::dds_::Transform_"):
    translation: Vector3 = field(default_factory=Vector3)
    rotation: Quaternion = field(default_factory=Quaternion)


@dataclass
class TransformStamped(IdlStruct, typename="geometry_msgs::msg::dds_::TransformStamped_"):
    header: Header = field(default_factory=Header)
    child_frame_id: str = ""
    transform: Transform = field(default_factory=Transform)


@dataclass
class JointState(IdlStruct, typename="sensor_msgs::msg::dds_::JointState_"):
    header: Header = field(default_factory=Header)
    name: sequence[str] = field(default_factory=list)
    position: sequence[float64] = field(default_factory=list)
    velocity: sequence[float64] = field(default_factory=list)
    effort: sequence[float64] = field(default_factory=list)


@dataclass
class JointTrajectoryPoint(IdlStruct, typename="trajectory_msgs::msg::dds_::JointTrajectoryPoint_"):
    positions: sequence[float64] = field(default_factory=list)
    velocities: sequence[float64] = field(default_factory=list)
    accelerations: sequence[float64] = field(default_factory=list)
    effort: sequence[float64] = field(default_factory=list)
    time_from_start: Duration = field(default_factory=Duration)


@dataclass
class JointTrajectory(IdlStruct, typename="trajectory_msgs::msg::dds_::JointTrajectory_"):
    header: Header = field(default_factory=Header)
    joint_names: sequence[str] = field(default_factory=list)
    points: sequence[JointTrajectoryPoint] = field(default_factory=list)


@dataclass
class MultiArrayDimension(IdlStruct, typename="std_msgs::msg::dds_::MultiArrayDimension_"):
    label: str = ""
    size: uint32 = 0
    stride: uint32 = 0


@dataclass
class MultiArrayLayout(IdlStruct, typename="std_msgs::msg::dds_::MultiArrayLayout_"):
    dim: sequence[MultiArrayDimension] = field(default_factory=list)
    data_offset: uint32 = 0


@dataclass
class Float64MultiArray(IdlStruct, typename="std_msgs::msg::dds_::Float64MultiArray_"):
    layout: MultiArrayLayout = field(default_factory=MultiArrayLayout)
    data: sequence[float64] = field(default_factory=list)


@dataclass
class PressureState(IdlStruct, typename="pr2_msgs::msg::dds_::PressureState_"):
    header: Header = field(default_factory=Header)
    l_finger_tip: sequence[int16] = field(default_factory=list)
    r_finger_tip: sequence[int16] = field(default_factory=list)


@dataclass
class AccelerometerState(IdlStruct, typename="pr2_msgs::msg::dds_::AccelerometerState_"):
    header: Header = field(default_factory=Header)
    samples: sequence[Vector3] = field(default_factory=list)


@dataclass
class Pr2GripperCommand(IdlStruct, typename="pr2_controllers_msgs::msg::dds_::Pr2GripperCommand_"):
    position: float64 = 0.0
    max_effort: float64 = 0.0


@dataclass
class JointControllerState(
    IdlStruct, typename="pr2_controllers_msgs::msg::dds_::JointControllerState_"
):
    header: Header = field(default_factory=Header)
    set_point: float64 = 0.0
    process_value: float64 = 0.0
    process_value_dot: float64 = 0.0
    error: float64 = 0.0
    time_step: float64 = 0.0
    command: float64 = 0.0
    p: float64 = 0.0
    i: float64 = 0.0
    d: float64 = 0.0
    i_clamp: float64 = 0.0


@dataclass
class Twist(IdlStruct, typename="geometry_msgs::msg::dds_::Twist_"):
    linear: Vector3 = field(default_factory=Vector3)
    angular: Vector3 = field(default_factory=Vector3)


@dataclass
class Wrench(IdlStruct, typename="geometry_msgs::msg::dds_::Wrench_"):
    force: Vector3 = field(default_factory=Vector3)
    torque: Vector3 = field(default_factory=Vector3)


@dataclass
class JTCartesianControllerState(
    IdlStruct, typename="robot_mechanism_controllers::msg::dds_::JTCartesianControllerState_"
):
    header: Header = field(default_factory=Header)
    x: PoseStamped = field(default_factory=PoseStamped)
    x_desi: PoseStamped = field(default_factory=PoseStamped)
    x_desi_filtered: PoseStamped = field(default_factory=PoseStamped)
    x_err: Twist = field(default_factory=Twist)
    xd: Twist = field(default_factory=Twist)
    xd_desi: Twist = field(default_factory=Twist)
    F: Wrench = field(default_factory=Wrench)
    tau_pose: sequence[float64] = field(default_factory=list)
    tau_posture: sequence[float64] = field(default_factory=list)
    tau: sequence[float64] = field(default_factory=list)
    J: Float64MultiArray = field(default_factory=Float64MultiArray)
    N: Float64MultiArray = field(default_factory=Float64MultiArray)


#: ROS 2 type name -> class (what :mod:`teleoplab.runtime.ros2.dds` publishes them as)
ROS2_TYPES: dict[str, type[IdlStruct]] = {
    "builtin_interfaces/msg/Time": Time,
    "builtin_interfaces/msg/Duration": Duration,
    "std_msgs/msg/Header": Header,
    "geometry_msgs/msg/Point": Point,
    "geometry_msgs/msg/Vector3": Vector3,
    "geometry_msgs/msg/Quaternion": Quaternion,
    "geometry_msgs/msg/Pose": Pose,
    "geometry_msgs/msg/PoseStamped": PoseStamped,
    "geometry_msgs/msg/Transform": Transform,
    "geometry_msgs/msg/TransformStamped": TransformStamped,
    "sensor_msgs/msg/JointState": JointState,
    "trajectory_msgs/msg/JointTrajectoryPoint": JointTrajectoryPoint,
    "trajectory_msgs/msg/JointTrajectory": JointTrajectory,
    "std_msgs/msg/MultiArrayDimension": MultiArrayDimension,
    "std_msgs/msg/MultiArrayLayout": MultiArrayLayout,
    "std_msgs/msg/Float64MultiArray": Float64MultiArray,
    "pr2_msgs/msg/PressureState": PressureState,
    "pr2_msgs/msg/AccelerometerState": AccelerometerState,
    "pr2_controllers_msgs/msg/Pr2GripperCommand": Pr2GripperCommand,
    "pr2_controllers_msgs/msg/JointControllerState": JointControllerState,
    "geometry_msgs/msg/Twist": Twist,
    "geometry_msgs/msg/Wrench": Wrench,
    "robot_mechanism_controllers/msg/JTCartesianControllerState": JTCartesianControllerState,
}

__all__ = [
    "ROS2_TYPES",
    "AccelerometerState",
    "Duration",
    "Float64MultiArray",
    "Header",
    "JTCartesianControllerState",
    "JointControllerState",
    "JointState",
    "JointTrajectory",
    "JointTrajectoryPoint",
    "MultiArrayDimension",
    "MultiArrayLayout",
    "Point",
    "Pose",
    "PoseStamped",
    "Pr2GripperCommand",
    "PressureState",
    "Quaternion",
    "Time",
    "Transform",
    "TransformStamped",
    "Twist",
    "Vector3",
    "Wrench",
]
