"""ROS 1: the PR2's message classes (genpy, no catkin), the node teleoplab runs in, the topic
names, and the PR2 twin node (docs/ros.md). The backends are in
:mod:`teleoplab.runtime.backends.ros1`."""
