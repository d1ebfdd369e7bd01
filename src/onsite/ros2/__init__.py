"""ROS 2 robots: the ``ros2`` robot backend (Nav2's ``NavigateToPose`` navigation, any ROS 2
service or action for the other skills), the interfaces it builds (``onsite ros2 setup``) and a
simulated robot behind real ROS 2 interfaces.

rclpy (the ``ros2`` extra) is imported only when a ROS 2 robot is set up (``onsite.ros2.runtime``);
the config's shape, places as poses and outcomes are shared with ``onsite.ros``.
"""
