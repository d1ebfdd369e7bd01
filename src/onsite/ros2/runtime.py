"""ROS 2 from Python: rclpy (the ``ros2`` extra) imported on first use, this process's one node
spun on a thread of its own, and the discovery settings onsite starts it with.

Discovery is ROS 2's own (``ROS_DOMAIN_ID``, ``ROS_AUTOMATIC_DISCOVERY_RANGE``): on one machine
set ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` (Kilted ignores ``ROS_LOCALHOST_ONLY``). Unless
``FASTRTPS_DEFAULT_PROFILES_FILE`` (or ``FASTDDS_DEFAULT_PROFILES_FILE``) names a Fast DDS profile
of the user's, onsite's own is used: quick announcements (discovery within half a second) and a
short lease, so a node that dies leaves the graph within about a second.
"""

from __future__ import annotations

import asyncio
import atexit
import importlib
import os
import threading
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any, TypeVar

from onsite.cache_dirs import cache_dir
from onsite.errors import UsageError
from onsite.extras import require
from onsite.ros2.interfaces import PACKAGES

T = TypeVar("T")
PROFILE_VARIABLES = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")
LEASE = 1.0
"""Seconds after which a participant (a process's nodes) that stopped announcing itself is gone."""
PROFILE = """\
<?xml version="1.0" encoding="UTF-8"?>
<!-- onsite's Fast DDS profile: quick initial announcements (discovery within half a second on
     one machine) and a short lease (a killed process leaves the graph within about a second). -->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <participant profile_name="onsite_participant" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <initialAnnouncements>
              <count>10</count>
              <period><sec>0</sec><nanosec>50000000</nanosec></period>
            </initialAnnouncements>
            <leaseDuration><sec>1</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>200000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
"""
INTERFACES_HINT = "onsite ros2 setup"
SHUTDOWN_WAIT = 2.0
"""Seconds the executor's callbacks and its spin thread are given to end at shutdown."""
_lock = threading.Lock()
_node: list[Any] = []


def rclpy() -> ModuleType:
    """rclpy, or one UsageError line saying which extra installs it."""
    return require("rclpy", "ros2", "a ROS 2 robot")


def profile_file() -> Path:
    """onsite's Fast DDS profile, written once into onsite's cache folder."""
    path = cache_dir("ros2") / "fastdds_profile.xml"
    if not path.exists() or path.read_text(encoding="utf-8") != PROFILE:
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(PROFILE, encoding="utf-8")
        tmp.replace(path)
    return path


def discovery_env() -> dict[str, str]:
    """The variables onsite adds to a ROS 2 process's environment when they are not set: Fast
    DDS as the middleware and onsite's profile (a user's own profile or middleware wins)."""
    if any(os.environ.get(v) for v in PROFILE_VARIABLES):
        return {}
    path = str(profile_file())
    return {"RMW_IMPLEMENTATION": os.environ.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp"),
            "FASTDDS_DEFAULT_PROFILES_FILE": path}


def interface(name: str) -> type[Any]:
    """The ROS 2 type ``pkg/srv/Name``, ``pkg/action/Name`` or ``pkg/msg/Name``, imported; a
    malformed or missing one is one UsageError line."""
    parts = name.split("/")
    if len(parts) != 3 or parts[1] not in ("msg", "srv", "action") or not all(parts):
        raise UsageError(f"ROS 2 type {name!r}: write it as package/srv/Name, package/action/Name "
                         "or package/msg/Name", param="ros_config")
    package, kind, leaf = parts
    rclpy()  # the extra first: without it every type is missing for the same reason
    try:
        found = getattr(importlib.import_module(f"{package}.{kind}"), leaf)
    except (ImportError, AttributeError) as err:
        hint = (f"run {INTERFACES_HINT}" if package in {p.name for p in PACKAGES}
                else f"install its package {package} (or source the ROS 2 that has it)")
        raise UsageError(f"ROS 2 type {name} does not import ({err}): {hint}",
                         param="ros_config") from None
    if not isinstance(found, type):
        raise UsageError(f"ROS 2 type {name} is not a type", param="ros_config")
    return found


def node(name: str) -> Any:
    """This process's one node (made on first call, with rclpy's context, spun by a multithreaded
    executor on a daemon thread, so callbacks never wait on the caller)."""
    with _lock:
        if _node:
            return _node[0]
        for key, value in discovery_env().items():
            os.environ.setdefault(key, value)
        ros = rclpy()
        executors = importlib.import_module("rclpy.executors")
        try:
            if not ros.ok():
                ros.init(args=None, signal_handler_options=ros.signals.SignalHandlerOptions.NO)
            made = ros.create_node(name)
        except Exception as err:  # rcl's errors have no common base a caller could name
            raise UsageError(f"ROS 2 did not start a node ({type(err).__name__}: {err}): check "
                             "RMW_IMPLEMENTATION and ROS_DOMAIN_ID") from err
        executor = executors.MultiThreadedExecutor(num_threads=4)
        executor.add_node(made)
        spinning = threading.Thread(target=_spin, args=(executor,), name="rclpy", daemon=True)
        spinning.start()
        _node.extend((made, executor, spinning))
        atexit.register(shutdown)  # a context left up at exit aborts the process
        return made


def _spin(executor: Any) -> None:
    """Spin until the context shuts down (its end is no error)."""
    try:
        executor.spin()
    except Exception:
        return


def shutdown() -> None:
    """Destroy the node and shut rclpy's context down (the process is ending)."""
    with _lock:
        if not _node:
            return
        made, executor, spinning = _node
        _node.clear()
        ros = rclpy()
        executor.shutdown(timeout_sec=SHUTDOWN_WAIT)
        made.destroy_node()
        if ros.ok():
            ros.shutdown()
        spinning.join(SHUTDOWN_WAIT)  # a spin thread left in rcl at exit aborts the process


def settled(future: Any, loop: asyncio.AbstractEventLoop) -> asyncio.Future[Any]:
    """An asyncio future that completes with the rclpy future ``future``."""
    out: asyncio.Future[Any] = loop.create_future()

    def done(fut: Any) -> None:
        loop.call_soon_threadsafe(_copy, fut, out)
    future.add_done_callback(done)
    return out


def _copy(source: Any, target: asyncio.Future[Any]) -> None:
    if target.done():
        return
    error = source.exception()
    if error is not None:
        target.set_exception(error)
    else:
        target.set_result(source.result())


def in_thread(fn: Callable[..., T], *args: Any) -> asyncio.Future[T]:
    """``fn(*args)`` on a worker thread, as an awaitable."""
    return asyncio.ensure_future(asyncio.to_thread(fn, *args))
