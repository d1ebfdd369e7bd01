"""Drive the ``ros2`` backend from a process of its own: ``drive.py ROBOT CONFIG CALLS_JSON``.

CALLS_JSON is a list of ``{"skill", "argument"}``, with ``"cancel_after": S`` to cancel that
call S seconds in, or ``{"wait_pose": S}``: wait up to S seconds for the backend to know its
pose; ``under way: ...`` goes to stderr once a navigation's first feedback came.
Prints one JSON line: ``{"setup_error": LINE}``, or ``{"outcomes": [...]}`` with each call's
``ok``, ``reason``, ``halted``, ``seconds``, its ``progress`` as the backend said it every 50 ms
(``[done, remaining, distance]``, each changed sample once, and what it says after the call),
and the backend's last pose.
"""

from __future__ import annotations

import asyncio
import json
import sys
import time
from pathlib import Path
from typing import Any

from onsite.core.skills import Outcome, Skill, SkillCall
from onsite.errors import UsageError
from onsite.ros2.backend import Ros2Backend


async def one(backend: Ros2Backend, spec: dict[str, Any]) -> dict[str, Any]:
    if "wait_pose" in spec:
        return await known_pose(backend, spec["wait_pose"])
    call = SkillCall(skill=Skill(spec["skill"]), argument=spec["argument"])
    began = time.monotonic()
    task = asyncio.ensure_future(backend.execute(call))
    said = asyncio.ensure_future(sampled(backend, task))
    if "cancel_after" in spec:
        await asyncio.sleep(spec["cancel_after"])
        await backend.cancel()
    outcome = await task
    after = backend.progress()
    return {"ok": outcome.ok, "reason": outcome.reason, "halted": outcome.halted,
            "seconds": time.monotonic() - began, "progress": await said,
            "progress_after": [after.done, after.remaining, after.distance]}


async def known_pose(backend: Ros2Backend, within: float) -> dict[str, Any]:
    """The backend's pose once it knows one (``{"pose": None}`` if not within ``within`` s)."""
    until = time.monotonic() + within
    while backend.body.pose is None and time.monotonic() < until:
        await asyncio.sleep(0.02)
    pose = backend.body.pose
    return {"pose": None if pose is None else [pose.x, pose.y, pose.yaw, pose.frame]}


async def sampled(backend: Ros2Backend, task: asyncio.Future[Outcome]) -> list[list[float | None]]:
    """The backend's progress every 50 ms while ``task`` runs, each change once; says ``under
    way`` on stderr at the first one Nav2's feedback gave."""
    samples: list[list[float | None]] = []
    while not task.done():
        now = backend.progress()
        sample = [now.done, now.remaining, now.distance]
        if sample != [None, None, None] and (not samples or samples[-1] != sample):
            if not samples:
                print(f"under way: {now}", file=sys.stderr, flush=True)
            samples.append(sample)
        await asyncio.sleep(0.05)
    return samples


async def main(robot: str, config: Path, calls: list[dict[str, Any]]) -> dict[str, Any]:
    began = time.monotonic()
    try:
        backend = Ros2Backend(robot, config)
        await backend.setup()
    except UsageError as err:
        return {"setup_error": str(err), "seconds": time.monotonic() - began}
    setup = time.monotonic() - began
    outcomes = [await one(backend, spec) for spec in calls]
    pose = backend.body.pose
    await backend.close()
    return {"outcomes": outcomes, "pose": None if pose is None else [pose.x, pose.y],
            "setup_seconds": setup}


if __name__ == "__main__":
    print(json.dumps(asyncio.run(main(sys.argv[1], Path(sys.argv[2]), json.loads(sys.argv[3])))))
