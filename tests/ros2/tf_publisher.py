"""A robot's tf as a ROS 2 robot publishes it, with rclpy and standard types only: ``map ->
odom`` once on ``/tf_static`` (latched), ``odom -> base_link`` on ``/tf`` every 50 ms.

``tf_publisher.py MAP_X MAP_Y MAP_YAW ODOM_X ODOM_Y``: map -> odom is (MAP_X, MAP_Y) turned by
MAP_YAW radians; the robot stands at (ODOM_X, ODOM_Y) in odom, facing odom's x axis.
"""

from __future__ import annotations

import contextlib
import math
import sys

import rclpy
from geometry_msgs.msg import TransformStamped
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from tf2_msgs.msg import TFMessage


def transform(node: rclpy.node.Node, parent: str, child: str, x: float, y: float,
              yaw: float) -> TransformStamped:
    made = TransformStamped()
    made.header.stamp = node.get_clock().now().to_msg()
    made.header.frame_id, made.child_frame_id = parent, child
    made.transform.translation.x, made.transform.translation.y = x, y
    made.transform.rotation.z, made.transform.rotation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return made


def main(map_x: float, map_y: float, map_yaw: float, odom_x: float, odom_y: float) -> None:
    rclpy.init()
    node = rclpy.create_node("tf_publisher")
    latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL,
                         reliability=ReliabilityPolicy.RELIABLE)
    static = node.create_publisher(TFMessage, "/tf_static", latched)
    static.publish(TFMessage(transforms=[transform(node, "map", "odom", map_x, map_y, map_yaw)]))
    moving = node.create_publisher(TFMessage, "/tf", 100)
    node.create_timer(0.05, lambda: moving.publish(
        TFMessage(transforms=[transform(node, "odom", "base_link", odom_x, odom_y, 0.0)])))
    with contextlib.suppress(KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        rclpy.spin(node)


if __name__ == "__main__":
    main(*(float(a) for a in sys.argv[1:6]))
