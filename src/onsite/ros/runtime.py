"""ROS 1 from Python: Debian's rospy found (appended to the path, never first), the master checked.

Debian installs rospy, actionlib and the message packages for the system interpreter, in
``/usr/lib/python3/dist-packages``. onsite's own environment stays first on ``sys.path``: that
folder (or the folders in ``ONSITE_ROS_PYTHONPATH``) is appended only when rospy is not already
importable, so none of its packages shadows the environment's (numpy, yaml, ...), except ROS 1's
message packages: where the ``ros2`` extra installed ROS 2's namesakes (``std_msgs``,
``geometry_msgs``, ...), a ROS 1 process imports ROS 1's own.
"""

from __future__ import annotations

import http.client
import importlib
import importlib.abc
import importlib.machinery
import os
import sys
import threading
import xmlrpc.client
from types import ModuleType
from typing import Any

from onsite.errors import UsageError

DEBIAN_ROS = "/usr/lib/python3/dist-packages"
PATH_VARIABLE = "ONSITE_ROS_PYTHONPATH"
INSTALL_HINT = ("install ROS 1 (Debian/Ubuntu: apt-get install ros-core python3-rospy "
                "python3-actionlib python3-move-base-msgs), or set ONSITE_ROS_PYTHONPATH to the "
                "folder that holds rospy")
CALLER = "/onsite_probe"
_node_lock = threading.Lock()
_node_name: list[str] = []


def ros_folders() -> list[str]:
    """Where rospy is looked for when it is not importable: ``ONSITE_ROS_PYTHONPATH`` or Debian's."""
    given = os.environ.get(PATH_VARIABLE)
    return [p for p in given.split(os.pathsep) if p] if given else [DEBIAN_ROS]


def ros_module(name: str) -> ModuleType:
    """Import a ROS module (``rospy``, ``actionlib``, ``move_base_msgs.msg``, ...), appending
    the ROS folders to the path the first time; a missing ROS says how to install it."""
    try:
        return importlib.import_module(name)
    except ImportError:
        folders = ros_folders()
        for folder in folders:
            if folder not in sys.path:
                sys.path.append(folder)
        if not any(isinstance(f, _Ros1Messages) for f in sys.meta_path):
            sys.meta_path.insert(0, _Ros1Messages(folders))
    try:
        return importlib.import_module(name)
    except ImportError as err:
        raise UsageError(f"cannot import {name} ({err}): {INSTALL_HINT}") from err


class _Ros1Messages(importlib.abc.MetaPathFinder):
    """ROS 1's message packages (a folder with ``msg`` or ``srv`` in it) from its own folders,
    ahead of ROS 2's packages of the same names in the environment."""

    def __init__(self, folders: list[str]):
        self.folders = folders
        self.names = {entry.name for folder in folders if os.path.isdir(folder)
                      for entry in os.scandir(folder)
                      if entry.is_dir() and any(os.path.isdir(os.path.join(entry.path, leaf))
                                                for leaf in ("msg", "srv"))}

    def find_spec(self, fullname: str, path: Any, target: Any = None) -> Any:
        if fullname not in self.names:  # a top-level message package only: the rest follows it
            return None
        return importlib.machinery.PathFinder.find_spec(fullname, self.folders)


def master_uri() -> str:
    """The ROS master this process talks to (``ROS_MASTER_URI``, as every ROS tool)."""
    return os.environ.get("ROS_MASTER_URI", "http://localhost:11311")


def _ask(uri: str, method: str, *args: str, timeout: float = 1.0) -> list[Any] | None:
    """One ROS XML-RPC call (master or node API) that gives up after ``timeout`` seconds; None
    when nobody answers or the answer is an error."""
    proxy = xmlrpc.client.ServerProxy(uri, transport=_TimeoutTransport(timeout))
    try:
        code, _, value = getattr(proxy, method)(CALLER, *args)
    except (TimeoutError, OSError, xmlrpc.client.Error, ValueError):
        return None
    return [value] if code == 1 else None


def master_alive(timeout: float = 1.0) -> bool:
    """Whether the master answers within ``timeout`` seconds (a dead one never hangs us)."""
    return _ask(master_uri(), "getPid", timeout=timeout) is not None


def publisher_uri(topic: str, timeout: float = 1.0) -> str | None:
    """The API address of a live node publishing ``topic`` (an action server's ``status``), to
    check later that it is still alive; a killed node's stale registration is passed over."""
    state = _ask(master_uri(), "getSystemState", timeout=timeout)
    if state is None:
        return None
    publishers = dict(state[0][0])
    for node in publishers.get(topic, []):
        found = _ask(master_uri(), "lookupNode", node, timeout=timeout)
        if found is not None and node_alive(str(found[0]), timeout):
            return str(found[0])
    return None


def node_alive(uri: str, timeout: float = 1.0) -> bool:
    """Whether the node at ``uri`` answers (a killed node refuses at once, a hung one times out)."""
    return _ask(uri, "getPid", timeout=timeout) is not None


def init_node(name: str) -> ModuleType:
    """rospy, with this process's one node started (anonymous, no signal handlers of its own:
    the caller's process owns its signals); a master that does not answer is a UsageError."""
    rospy = ros_module("rospy")
    with _node_lock:
        if _node_name:
            return rospy
        if not master_alive(2.0):
            raise UsageError(f"no ROS master answers at {master_uri()}: start roscore (or set "
                             "ROS_MASTER_URI to the robot's master)")
        rospy.init_node(name, anonymous=True, disable_signals=True, log_level=rospy.WARN)
        _node_name.append(name)
    return rospy


class _TimeoutTransport(xmlrpc.client.Transport):
    """An XML-RPC transport whose connection gives up after ``timeout`` seconds."""

    def __init__(self, timeout: float):
        super().__init__()
        self.timeout = timeout

    def make_connection(self, host: tuple[str, dict[str, str]] | str) -> http.client.HTTPConnection:
        conn = super().make_connection(host)
        conn.timeout = self.timeout
        return conn
