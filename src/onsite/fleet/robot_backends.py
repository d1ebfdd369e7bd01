"""Robot backends by name: ``simulated`` (against a world process) or a user's ``module:Class``.

Listing the names imports nothing (the command line's help); a user's class is checked to be a
``RobotBackend`` or ``BlockingRobotBackend`` subclass before it is called, and any failure to
import, check or construct it is one UsageError line.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from onsite.core.skills import Skill
from onsite.errors import UsageError, first_problem
from onsite.limits import Seconds
from onsite.registry import Registry, load_target

if TYPE_CHECKING:
    from onsite.execution.backend import AnyBackend, BlockingRobotBackend, RobotBackend

    BackendClass = type[RobotBackend] | type[BlockingRobotBackend]

SIMULATED = "simulated"
SETUP_TIMEOUT = 30.0
"""Seconds a backend's setup (connecting to the robot) may take by default."""
ROBOT_BACKENDS: Registry[type] = Registry("robot backend")
ROBOT_BACKENDS.register(SIMULATED, "onsite.fleet.world_backend:WorldBackend",
                        "the simulated household's robot, run against a world process (the default)",
                        {"world"})


def robot_backend_names() -> list[str]:
    """The registered robot backends (``simulated``); nothing is imported."""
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


def make_robot_backend(spec: str, robot: str) -> AnyBackend:
    """``Class(robot)`` for a user's backend class; its failure is one UsageError line."""
    if "world" in (ROBOT_BACKENDS.entry(spec).tags if spec in ROBOT_BACKENDS else ()):
        raise UsageError(f"robot backend {spec!r} runs against a world process; the robot process"
                         " makes it", param="backend")
    cls = backend_class(spec)
    try:
        backend = cls(robot)  # type: ignore[call-arg]  # a user's backend takes its robot id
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
        given = getattr(backend, "expected", None) or {}
        bounds = TypeAdapter(dict[Skill, Seconds]).validate_python(given)
    except ValidationError as err:
        where, msg = first_problem(err)
        raise UsageError(f"robot backend {spec!r}: expected[{where}]: {msg}", param="backend") from err
    except Exception as err:  # a user's property can fail in any way
        raise UsageError(f"robot backend {spec!r}: its expected durations failed"
                         f" ({type(err).__name__}: {err})", param="backend") from err
    return {s: float(bounds.get(s, default)) for s in Skill}
