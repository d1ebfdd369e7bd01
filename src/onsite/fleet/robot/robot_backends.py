"""Robot backends by name: ``simulated`` (against a world process), ``ros1`` (a ROS 1 robot
through its ``move_base`` action and services), ``ros2`` (a ROS 2 robot through Nav2's
``NavigateToPose`` and its services or actions) or a user's ``module:Class``.

Listing the names imports nothing (the command line's help); a user's class is checked to be a
``RobotBackend`` or ``BlockingRobotBackend`` subclass before it is called, and any failure to
import, check or construct it is one UsageError line.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, cast

from onsite.core.skills import Skill
from onsite.errors import UsageError, first_problem
from onsite.limits import Seconds
from onsite.registry import Registry, load_target

if TYPE_CHECKING:
    from collections.abc import Callable

    from onsite.execution.backend import AnyBackend, BlockingRobotBackend, RobotBackend

    BackendClass = type[RobotBackend] | type[BlockingRobotBackend]

SIMULATED = "simulated"
SETUP_TIMEOUT = 30.0
"""Seconds a backend's setup (connecting to the robot) may take by default."""
ROBOT_BACKENDS: Registry[type] = Registry("robot backend")
ROBOT_BACKENDS.register(SIMULATED, "onsite.fleet.robot.world_backend:WorldBackend",
                        "the simulated household's robot, run against a world process (the default)",
                        {"world"})
ROBOT_BACKENDS.register("ros1", "onsite.ros.backend:Ros1Backend",
                        "a ROS 1 robot: move_base navigation, services for the other skills"
                        " (needs its ROS config file)", {"config"})
ROBOT_BACKENDS.register("ros2", "onsite.ros2.backend:Ros2Backend",
                        "a ROS 2 robot: Nav2's NavigateToPose, any service or action for the other"
                        " skills (needs its ROS config file and the ros2 extra)", {"config"})


def robot_backend_names() -> list[str]:
    """The registered robot backends (``simulated``, ``ros1``, ``ros2``); nothing is imported."""
    return ROBOT_BACKENDS.names()


def robot_backend_forms() -> list[str]:
    """Every way to name a robot backend: the registered names, then ``module:Class``."""
    return [*ROBOT_BACKENDS.names(), "module:Class"]


def backend_class(spec: str) -> BackendClass:
    """The class ``spec`` names (a registered name or ``module:Class``), checked to be a robot
    backend class before anything calls it."""
    from onsite.execution.backend import BlockingRobotBackend, RobotBackend

    if spec not in ROBOT_BACKENDS and ":" not in spec:
        raise UsageError(f"{ROBOT_BACKENDS.unknown(spec)}, or module:Class, e.g. my_robot:MyBackend",
                         param="backend")
    try:
        found = (ROBOT_BACKENDS.load(spec) if spec in ROBOT_BACKENDS
                 else load_target(spec, f"robot backend {spec!r}"))
    except UsageError as err:
        raise UsageError(f"{err}; check PYTHONPATH", param="backend") from err.__cause__
    if not (isinstance(found, type) and issubclass(found, RobotBackend | BlockingRobotBackend)):
        raise UsageError(f"robot backend {spec!r}: {found!r} is not a RobotBackend or"
                         " BlockingRobotBackend subclass", param="backend")
    return found


def make_robot_backend(spec: str, robot: str, config: Path | None = None) -> AnyBackend:
    """``Class(robot)`` for a user's backend class (``Class(robot, config)`` given a config
    file); its failure is one UsageError line."""
    tags = ROBOT_BACKENDS.entry(spec).tags if spec in ROBOT_BACKENDS else frozenset()
    if "world" in tags:
        raise UsageError(f"robot backend {spec!r} runs against a world process; the robot process"
                         " makes it", param="backend")
    if "config" in tags and config is None:
        raise UsageError(f"robot backend {spec!r} needs its ROS config file (a simulated ROS "
                         "robot, onsite ros sim-robot, writes one)", param="ros_config")
    cls = backend_class(spec)
    try:
        make = cast("Callable[..., AnyBackend]", cls)  # a user's class: Class(robot[, config])
        backend = make(robot) if config is None else make(robot, config)
    except UsageError:
        raise
    except Exception as err:  # a user's constructor can fail in any way; the user needs one line
        raise UsageError(f"robot backend {spec!r}: {cls.__name__}({robot!r}) failed"
                         f" ({type(err).__name__}: {err})", param="backend") from err
    backend.robot = robot
    return backend


def backend_expected(backend: AnyBackend, spec: str, default: float) -> dict[Skill, float]:
    """The wall seconds each skill is expected to take on a user's backend (its ``expected``,
    ``default`` for a skill it does not name), each finite and at most a day; else one line."""
    from pydantic import TypeAdapter, ValidationError

    try:
        given = backend.expected or {}
        bounds = TypeAdapter(dict[Skill, Seconds]).validate_python(given)
    except ValidationError as err:
        where, msg = first_problem(err)
        raise UsageError(f"robot backend {spec!r}: expected[{where}]: {msg}", param="backend") from err
    except Exception as err:  # a user's property can fail in any way
        raise UsageError(f"robot backend {spec!r}: its expected durations failed"
                         f" ({type(err).__name__}: {err})", param="backend") from err
    return {s: float(bounds.get(s, default)) for s in Skill}
