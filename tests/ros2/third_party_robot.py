"""A third party's ROS 2 robot, written with rclpy and standard types only (Nav2's
``NavigateToPose``, ``std_srvs/srv/Trigger``, ``geometry_msgs``, ``vision_msgs``): nothing of
onsite's.

``third_party_robot.py NAMESPACE``. Navigation takes 0.3 s with feedback (a goal beyond x = 100
takes 30 s; a goal at x < 0 is aborted with TF_ERROR; behavior_tree "reject" is rejected).
``detect`` and ``grab`` answer whether something lies where it stands (an apple in the room at
(9, 2)); ``release`` never answers (a service that hangs). Its detector publishes
``detected_objects`` (``vision_msgs/msg/Detection3DArray``) every 50 ms: the apple at (9.2, 2.1,
0.8) in ``map`` (class ``apple``, score 0.8) while it stands by it. ``grasp_at``, an arm's action
whose goal is a pose (a ``NavigateToPose``), grasps only at the apple's pose.
"""

from __future__ import annotations

import sys
import threading
import time

import rclpy
from geometry_msgs.msg import PoseWithCovarianceStamped
from nav2_msgs.action import NavigateToPose
from rclpy.action.server import ActionServer, CancelResponse, GoalResponse, ServerGoalHandle
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import MultiThreadedExecutor
from std_srvs.srv import Trigger
from vision_msgs.msg import Detection3D, Detection3DArray, ObjectHypothesisWithPose

APPLE = (9.2, 2.1, 0.8)


def main(namespace: str) -> None:
    rclpy.init()
    node = rclpy.create_node("third_party_robot", namespace=namespace)
    group = ReentrantCallbackGroup()
    where = {"x": 0.0, "y": 0.0, "holding": False}
    pose_pub = node.create_publisher(PoseWithCovarianceStamped, "amcl_pose", 1)

    def publish() -> None:
        msg = PoseWithCovarianceStamped()
        msg.header.frame_id = "map"
        msg.pose.pose.position.x, msg.pose.pose.position.y = where["x"], where["y"]
        msg.pose.pose.orientation.w = 1.0
        pose_pub.publish(msg)

    def accept(goal: NavigateToPose.Goal) -> GoalResponse:
        return GoalResponse.REJECT if goal.behavior_tree == "reject" else GoalResponse.ACCEPT

    def navigate(handle: ServerGoalHandle[NavigateToPose.Goal, NavigateToPose.Result,
                                          NavigateToPose.Feedback]) -> NavigateToPose.Result:
        goal = handle.request
        result = NavigateToPose.Result()
        target = goal.pose.pose.position
        if target.x < 0:
            result.error_code, result.error_msg = NavigateToPose.Result.TF_ERROR, "goal off the map"
            handle.abort()
            return result
        took = 30.0 if target.x > 100 else 0.3
        began = time.monotonic()
        while (done := (time.monotonic() - began) / took) < 1.0:
            if handle.is_cancel_requested:
                handle.canceled()
                return result
            feedback = NavigateToPose.Feedback()
            feedback.current_pose.header.frame_id = "map"
            feedback.current_pose.pose.position.x = target.x * done
            feedback.current_pose.pose.position.y = target.y * done
            feedback.distance_remaining = float(1 - done)
            handle.publish_feedback(feedback)
            time.sleep(0.02)
        where["x"], where["y"] = target.x, target.y
        publish()
        handle.succeed()
        return result

    def here() -> bool:
        return abs(where["x"] - 9.0) < 1.0 and abs(where["y"] - 2.0) < 1.0

    def detect(_request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        response.success = here()
        response.message = "" if response.success else "nothing here"
        return response

    def grab(_request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        response.success = here() and not where["holding"]
        where["holding"] = where["holding"] or response.success
        response.message = "" if response.success else "nothing to grab"
        return response

    seen_pub = node.create_publisher(Detection3DArray, "detected_objects", 10)

    def detector() -> None:
        msg = Detection3DArray()
        msg.header.frame_id = "map"
        if here():
            found, hypothesis = Detection3D(), ObjectHypothesisWithPose()
            hypothesis.hypothesis.class_id, hypothesis.hypothesis.score = "apple", 0.8
            at = hypothesis.pose.pose.position
            at.x, at.y, at.z = APPLE
            found.results = [hypothesis]
            msg.detections = [found]
        seen_pub.publish(msg)

    def grasp_at(handle: ServerGoalHandle[NavigateToPose.Goal, NavigateToPose.Result,
                                          NavigateToPose.Feedback]) -> NavigateToPose.Result:
        at, result = handle.request.pose, NavigateToPose.Result()
        off = max(abs(a - b) for a, b in zip((at.pose.position.x, at.pose.position.y,
                                               at.pose.position.z), APPLE, strict=True))
        if at.header.frame_id != "map" or off > 0.01 or not here():
            result.error_msg = f"nothing to grasp at ({at.pose.position.x:g}, {at.pose.position.y:g})"
            handle.abort()
            return result
        where["holding"] = True
        handle.succeed()
        return result

    def release(_request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        threading.Event().wait()  # never answers
        return response

    ActionServer(node, NavigateToPose, "navigate_to_pose", navigate, goal_callback=accept,
                 cancel_callback=lambda _r: CancelResponse.ACCEPT, callback_group=group)
    node.create_service(Trigger, "detect", detect, callback_group=group)
    node.create_service(Trigger, "grab", grab, callback_group=group)
    node.create_service(Trigger, "release", release, callback_group=group)
    ActionServer(node, NavigateToPose, "grasp_at", grasp_at, callback_group=group)
    node.create_timer(0.5, publish, callback_group=group)
    node.create_timer(0.05, detector, callback_group=group)
    executor = MultiThreadedExecutor(num_threads=4)
    executor.add_node(node)
    print("up", flush=True)
    executor.spin()


if __name__ == "__main__":
    main(sys.argv[1])
