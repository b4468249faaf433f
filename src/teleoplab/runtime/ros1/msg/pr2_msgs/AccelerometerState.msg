Header header
geometry_msgs/Vector3[] samples
