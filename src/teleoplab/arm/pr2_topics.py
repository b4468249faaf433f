"""The PR2's topic names, joint names and rates: the defaults of the ROS 1 backends and of the twin.

Names are relative (resolved in the node's namespace, so ``__ns``/remapping work as for any
ROS node); every backend takes each as an option. Sources: the PR2's controller
configuration (``r_arm_controller``: a ``JointTrajectoryActionController`` on the seven right-arm
joints; ``r_gripper_controller``: ``Pr2GripperCommand`` in, ``JointControllerState`` out), its
ethercat drivers (``pressure/<actuator>`` at each new fingertip frame, ~24.4 Hz;
``accelerometer/<actuator>`` once per 1 kHz cycle with the ~3 kHz samples of that cycle, up to
four) and the JT Cartesian controller (``command_pose``, ``command_posture``).
"""

from __future__ import annotations

ARM_COMMAND = "r_arm_controller/command"  # trajectory_msgs/JointTrajectory
JOINT_STATES = "joint_states"  # sensor_msgs/JointState
GRIPPER_COMMAND = "r_gripper_controller/command"  # pr2_controllers_msgs/Pr2GripperCommand
GRIPPER_STATE = "r_gripper_controller/state"  # pr2_controllers_msgs/JointControllerState
PRESSURE = "pressure/r_gripper_motor"  # pr2_msgs/PressureState
ACCELEROMETER = "accelerometer/r_gripper_motor"  # pr2_msgs/AccelerometerState
HAND_POSE = "vrpn_client_node/hand/pose"  # geometry_msgs/PoseStamped (vrpn_client_ros)
#: the JT Cartesian controller of chapter 5 (robot_mechanism_controllers' JTCartesianController,
#: loaded as ``r_cart`` by pr2_controller_configuration's ``pr2_jt_controllers.launch``): a pose
#: target, a null-space posture for the seven joints, and its state, as
#: ``jt_cartesian_controller.cpp`` names them (PR2/pr2_controllers 8e8dfa0c): ``state`` with
#: the tool frame's pose as its ``x``, and the setpoint alone on ``state/x_desi``
CART_COMMAND_POSE = "r_cart/command_pose"  # geometry_msgs/PoseStamped
CART_COMMAND_POSTURE = "r_cart/command_posture"  # std_msgs/Float64MultiArray (7 joints)
CART_STATE = "r_cart/state"  # robot_mechanism_controllers/JTCartesianControllerState
CART_STATE_X_DESI = "r_cart/state/x_desi"  # geometry_msgs/PoseStamped: the setpoint
#: teleoplab's own parameter: the box [m] the Cartesian arm may be commanded in (the twin sets
#: it to its servos' range; on a PR2 set it to the reach the lab allows)
CART_WORKSPACE_PARAM = "r_cart/workspace_m"
#: teleoplab's own parameter: where the controller's root link is in the lab's table frame [m]
#: (x, y, z; the root's axes are the table's: the PR2 faces +x); the twin sets it, on a PR2 set
#: it from the lab's calibration of the robot against the motion capture
CART_ROOT_IN_TABLE_PARAM = "r_cart/root_in_table_m"

#: The pick-and-place scene as a lab observes it (§5.3; docs/ros.md): the object's pose from a
#: motion-capture rigid body on it, in the table frame (as a mocap bridge publishes it)
OBJECT_POSE = "object_pose"  # geometry_msgs/PoseStamped
#: the load-cell platform's DAQ (§5.3: a load cell and two ADXL321 under the blue target): its
#: samples in blocks, rows of (stamp s since the epoch, force N, A x, A z, B y, B z m/s^2)
PLATFORM = "platform"  # std_msgs/Float64MultiArray
PLATFORM_COLUMNS = ("stamp_s", "force_n", "a_x_m_s2", "a_z_m_s2", "b_y_m_s2", "b_z_m_s2")
#: the experimenter's hands: stand the object upright at this pose (table frame); on a PR2 a
#: person does it when asked, in the twin the scene does it at its next tick
RESET_OBJECT = "teleoplab/reset_object"  # geometry_msgs/PoseStamped
TABLE_FRAME = "table"

#: The right arm's joints in ``r_arm_controller``'s order (pr2_controller_configuration).
R_ARM_JOINTS = (
    "r_shoulder_pan_joint",
    "r_shoulder_lift_joint",
    "r_upper_arm_roll_joint",
    "r_elbow_flex_joint",
    "r_forearm_roll_joint",
    "r_wrist_flex_joint",
    "r_wrist_roll_joint",
)
GRIPPER_JOINT = "r_gripper_joint"

#: pr2_controller_manager publishes ``joint_states`` at its parameter
#: ``joint_state_publish_rate``, default 100 Hz (``controller_manager.cpp``, PR2/pr2_mechanism
#: 3b10e3ec); real PR2 bags show it (jsk_pr2eus ``pr1012_sensors.bag``: 10.0 ms apart)
JOINT_STATES_HZ = 100.0
ACCEL_HZ = 1000.0  # one AccelerometerState per cycle
ACCEL_SAMPLES_PER_MESSAGE = 3  # ~3 kHz read, normally 3 (at most 4) per 1 ms message
PRESSURE_HZ = 24.4  # a new fingertip frame (4.2.1)
#: the gripper, arm and JT Cartesian controllers publish their state every 10th 1 kHz cycle
#: (``loop_count_ % 10`` in ``pr2_gripper_controller.cpp``, ``joint_trajectory_action_
#: controller.cpp``, ``jt_cartesian_controller.cpp``, PR2/pr2_controllers 8e8dfa0c)
GRIPPER_STATE_HZ = 100.0

__all__ = [
    "ACCELEROMETER",
    "ACCEL_HZ",
    "ACCEL_SAMPLES_PER_MESSAGE",
    "ARM_COMMAND",
    "CART_COMMAND_POSE",
    "CART_COMMAND_POSTURE",
    "CART_ROOT_IN_TABLE_PARAM",
    "CART_STATE",
    "CART_STATE_X_DESI",
    "CART_WORKSPACE_PARAM",
    "GRIPPER_COMMAND",
    "GRIPPER_JOINT",
    "GRIPPER_STATE",
    "GRIPPER_STATE_HZ",
    "HAND_POSE",
    "JOINT_STATES",
    "JOINT_STATES_HZ",
    "OBJECT_POSE",
    "PLATFORM",
    "PLATFORM_COLUMNS",
    "PRESSURE",
    "PRESSURE_HZ",
    "RESET_OBJECT",
    "R_ARM_JOINTS",
    "TABLE_FRAME",
]
