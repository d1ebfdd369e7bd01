"""Drive the ``ros2`` backend from a process of its own: ``drive.py ROBOT CONFIG CALLS_JSON``.

CALLS_JSON is a list of ``{"skill", "argument"}``, with ``"cancel_after": S`` to cancel that
call S seconds in; ``under way: ...`` goes to stderr once a navigation's first feedback came.
Prints one JSON line: ``{"setup_error": LINE}``, or ``{"outcomes": [...]}`` with each call's
``ok``, ``reason``, ``halted``, ``seconds``, and the backend's last pose.
"""

from __future__ import annotations

import asyncio
import json
import sys
import time
from pathlib import Path
from typing import Any

from onsite.core.skills import Skill, SkillCall
from onsite.errors import UsageError
from onsite.ros2.backend import Ros2Backend


async def one(backend: Ros2Backend, spec: dict[str, Any]) -> dict[str, Any]:
    call = SkillCall(skill=Skill(spec["skill"]), argument=spec["argument"])
    began = time.monotonic()
    task = asyncio.ensure_future(backend.execute(call))
    if "cancel_after" in spec:
        await asyncio.sleep(spec["cancel_after"])
        await backend.cancel()
    while not task.done() and not backend.progress:  # say once when Nav2's feedback first came
        await asyncio.sleep(0.01)
    if backend.progress:
        print(f"under way: {backend.progress}", file=sys.stderr, flush=True)
    outcome = await task
    return {"ok": outcome.ok, "reason": outcome.reason, "halted": outcome.halted,
            "seconds": time.monotonic() - began}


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
