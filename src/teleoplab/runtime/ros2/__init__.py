"""ROS 2 over DDS with Cyclone DDS's Python binding: no ROS 2 install (docs/ros.md, "ROS 2")."""
