"""ROS 1 robots: the ``ros1`` robot backend (``move_base`` navigation, services for the other
skills), its ``--ros-config`` file and a simulated robot behind real ROS interfaces.

rospy is imported only when a ROS robot is set up (``onsite.ros.runtime``), so nothing else in
onsite needs ROS installed; nothing above ``execution`` knows ROS exists.
"""
