"""A ros1 backend in a process of its own: set up, send one long goal, print "sent", then the
outcome as JSON (the test kills the master in between)."""

from __future__ import annotations

import asyncio
import sys
from pathlib import Path

from onsite.core.skills import Skill, SkillCall
from onsite.ros.backend import Ros1Backend


async def main(config: Path) -> None:
    backend = Ros1Backend("robot2", config)
    await backend.setup()
    task = asyncio.ensure_future(backend.execute(SkillCall(skill=Skill.NAVIGATION, argument="parent_room")))
    await asyncio.sleep(0.3)
    print("sent", flush=True)
    print((await task).model_dump_json(), flush=True)


if __name__ == "__main__":
    asyncio.run(main(Path(sys.argv[1])))
