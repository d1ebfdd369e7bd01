"""Benchmark: every documented maximum of docs/limits.md, measured at the limit.

Each case builds an input at one documented maximum and runs the real command (``python -m
onsite ...`` in its own process, as a user would, with its own empty cache) or the function
the command reads it with, and prints the wall time and what came out:

- a scenario with 100 zones, 100 robots and 5,000 objects (``MAX_ZONES``, ``MAX_ROBOTS``,
  ``MAX_OBJECTS``), loaded, then planned and run with the scripted model (``onsite run
  --model scripted``: learning every robot's knowledge first);
- a zone of 500 rooms (``MAX_ROOMS_PER_ZONE``) with 5,000 doors (``MAX_DOORS_PER_ZONE``), its first
  room a polygon of 1,000 points (``MAX_POLYGON_POINTS``) with 200 words (``MAX_WORDS``), run likewise;
- an instruction of 2,000 characters (``MAX_INSTRUCTION_CHARS``), run on the paper's house;
- a teaching log of 30,000 sessions (``observations.MAX_SESSIONS``) learned (``onsite learn``),
  and one of 100 sessions of 1,000 objects and 4,096 features each (``MAX_BAG``, ``MAX_FEATURES``);
- learning at 10,000 visits a room (``MAX_VISITS_PER_ROOM``) on the paper's house;
- a knowledge file of about 16 MB (500 places), checked (``onsite knowledge check``);
- a saved run of 20,000 steps viewed (``onsite view --html``);
- a run journal of about 200 MB read back (``read_journal``, what ``run --resume`` reads);
- a task set at its 2 MB limit read (``read_tasks``), and a ROS config of about 1 MB read;
- a fleet of 16 robots (``DIRECT_MAX_ROBOTS``) linked directly, and the same fleet secure (mutual
  TLS through its router), each robot given an object to bring at once so that all 16 run
  skills of seconds together: ``fleet up``, ``onsite run --fleet``, and every heartbeat (a
  running call's progress event, every ``PROGRESS_EVERY`` s) heard on the fleet, with the
  longest gap between two of one call (a robot is stalled after ``MISSED`` such periods).

A case that does not end within ``--timeout`` seconds is reported as such. The last line is
one JSON object of every figure, with the seed, sizes and machine.

    python benchmarks/limits_at_max.py [--only NAME ...] [--timeout S] [--seed N] [--quick] [--out FILE]
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from onsite import limits
from onsite.fleet.run.journal import (
    MAX_JOURNAL_BYTES,
    CallAnswered,
    CallSent,
    Journal,
    PlanMade,
    RunStarted,
    read_journal,
)
from onsite.knowledge import MAX_FILE_BYTES, MAX_PLACES, ObjectPresence, Place, RobotKnowledge
from onsite.ros.config import MAX_CONFIG_BYTES, load_ros_config
from onsite.spatial_concepts import synthetic, write_observations
from onsite.spatial_concepts.observations import MAX_BAG, MAX_FEATURES, MAX_SESSIONS, Observation

DEMO = "Could you please find an apple and a banana?"


@dataclass
class Case:
    """One maximum: what it is, and how to build and run its input in ``folder``."""

    name: str
    limit: str
    run: Callable[[Path, argparse.Namespace], dict[str, Any]]


def onsite(args: list[str], folder: Path, timeout: float) -> dict[str, Any]:
    """Run the command line in its own process with an empty cache; wall seconds and outcome."""
    env = {**os.environ, "ONSITE_CACHE_DIR": str(folder / "cache")}
    start = time.perf_counter()
    try:
        out = subprocess.run([sys.executable, "-m", "onsite", *args], capture_output=True, text=True,
                             env=env, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"seconds": round(time.perf_counter() - start, 1), "finished": False}
    lines = [ln for ln in out.stdout.splitlines() if ln.startswith(("Result:", "wrote", "robot"))]
    said = (lines[-1] if lines else out.stderr.strip()[-300:]).replace(str(folder), "FOLDER")
    return {"seconds": round(time.perf_counter() - start, 1), "finished": True, "exit": out.returncode,
            "said": said}


def timed(call: Callable[[], object]) -> dict[str, Any]:
    """Wall seconds of ``call`` in this process."""
    start = time.perf_counter()
    call()
    return {"seconds": round(time.perf_counter() - start, 2), "finished": True}


def scenario(zones: int, rooms: int, objects: int, doors: int = 0, visits: int = 30) -> dict[str, Any]:
    """A generated scenario: ``zones`` zones of ``rooms`` 4 m rooms in a row, one robot each, and
    ``objects`` objects spread over the rooms; ``doors`` more doors than the row's own."""
    def room(z: int, r: int) -> dict[str, Any]:
        return {"id": f"z{z}_room{r}", "rect": [4 * r, 4 * z, 4 * r + 4, 4 * z + 4]}

    zone_list = []
    for z in range(zones):
        row = [[f"z{z}_room{r}", f"z{z}_room{r + 1}"] for r in range(rooms - 1)]
        extra = [[f"z{z}_room{r}", f"z{z}_room{(r + 2 + k) % rooms}"] for k in range(doors // rooms + 1)
                 for r in range(rooms)][:max(0, doors - len(row))]
        zone_list.append({"id": f"z{z}", "gather": f"z{z}_room0", "rooms": [room(z, r) for r in range(rooms)],
                          "doors": row + extra})
    return {"name": "at_max", "zones": zone_list,
            "robots": [{"id": f"robot{z}", "zone": f"z{z}", "start": f"z{z}_room0"} for z in range(zones)],
            "objects": [{"id": f"item{k}", "room": f"z{k % zones}_room{(k // zones) % rooms}"}
                        for k in range(objects)],
            "learning": {"visits_per_room": visits}}


def _write_scenario(folder: Path, data: dict[str, Any]) -> Path:
    path = folder / "scenario.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def run_scenario(folder: Path, args: argparse.Namespace, data: dict[str, Any], ask: str) -> dict[str, Any]:
    """Load the scenario, then plan and run ``ask`` on it with the scripted model."""
    from onsite.scenario import load_scenario

    path = _write_scenario(folder, data)
    loaded = timed(lambda: load_scenario(path))
    ran = onsite(["run", ask, "--scenario", str(path), "--model", "scripted", "--seed", str(args.seed)],
                 folder, args.timeout)
    return {"bytes": path.stat().st_size, "load": loaded, "run": ran}


def case_counts(folder: Path, args: argparse.Namespace) -> dict[str, Any]:
    zones, objects = (10, 500) if args.quick else (limits.MAX_ZONES, limits.MAX_OBJECTS)
    data = scenario(zones, 5, objects)
    return run_scenario(folder, args, data, "Please find item1, item7 and item42.")


def case_rooms(folder: Path, args: argparse.Namespace) -> dict[str, Any]:
    """A zone at its most rooms and doors; its first room a polygon of the most points and the
    most place words."""
    rooms = 50 if args.quick else limits.MAX_ROOMS_PER_ZONE
    doors = 500 if args.quick else limits.MAX_DOORS_PER_ZONE
    data = scenario(1, rooms, 2 * rooms, doors=doors, visits=10)
    first = data["zones"][0]["rooms"][0]
    points = limits.MAX_POLYGON_POINTS
    del first["rect"]
    turn = [2 * math.pi * k / points for k in range(points)]
    first["polygon"] = [[2 + 2 * math.cos(a), 2 + 2 * math.sin(a)] for a in turn]
    first["words"] = [f"nook{k}" for k in range(limits.MAX_WORDS)]
    return run_scenario(folder, args, data, "Please find item0 and item1.")


def case_instruction(folder: Path, args: argparse.Namespace) -> dict[str, Any]:
    filler = " I would be very grateful, as I need them soon."
    text = DEMO
    while len(text) + len(filler) <= limits.MAX_INSTRUCTION_CHARS:
        text += filler
    text = text.ljust(limits.MAX_INSTRUCTION_CHARS, ".")
    ran = onsite(["run", text, "--model", "scripted", "--seed", str(args.seed)], folder, args.timeout)
    over = onsite(["run", text + "!", "--model", "scripted"], folder, args.timeout)
    return {"characters": len(text), "run": ran, "one_more_character": over}


def case_log(folder: Path, args: argparse.Namespace) -> dict[str, Any]:
    sessions = 3_000 if args.quick else MAX_SESSIONS
    log, _ = synthetic.teaching_home(args.seed, sessions=sessions)
    path = folder / "log.jsonl"
    write_observations(log, path)
    ran = onsite(["learn", "--observations", str(path), "--robot", "robot", "--out", str(folder / "k"),
                  "--seed", str(args.seed), "--json"], folder, args.timeout)
    return {"sessions": sessions, "bytes": path.stat().st_size, "learn": _short(ran)}


def case_big_sessions(folder: Path, args: argparse.Namespace) -> dict[str, Any]:
    sessions = 10 if args.quick else 100
    objects = [f"thing{k}" for k in range(MAX_BAG)]
    log = [Observation(x=float(i % 10), y=float(i // 10), words=[f"place{i % 5}"],
                       objects=objects[(i % 2) * 10:],
                       features=[float((i + k) % 7) for k in range(MAX_FEATURES)])
           for i in range(sessions)]
    path = folder / "big_sessions.jsonl"
    write_observations(log, path)
    ran = onsite(["learn", "--observations", str(path), "--robot", "robot", "--out", str(folder / "k"),
                  "--seed", str(args.seed), "--json"], folder, args.timeout)
    return {"sessions": sessions, "objects_per_session": MAX_BAG, "features": MAX_FEATURES,
            "bytes": path.stat().st_size, "learn": _short(ran)}


def case_visits(folder: Path, args: argparse.Namespace) -> dict[str, Any]:
    visits = 1_000 if args.quick else limits.MAX_VISITS_PER_ROOM
    ran = onsite(["learn", "--visits", str(visits), "--out", str(folder / "k"), "--seed", str(args.seed),
                  "--json"], folder, args.timeout)
    return {"visits_per_room": visits, "learn": _short(ran)}


def case_knowledge(folder: Path, args: argparse.Namespace) -> dict[str, Any]:
    places = 50 if args.quick else MAX_PLACES
    names = [f"place{p}" for p in range(places)]
    row = {n: 1.0 / places for n in names}
    knowledge = RobotKnowledge(robot="robot1", places=[Place(id=f"p{i}", name=n, words={n: 1.0})
                                                       for i, n in enumerate(names)], objects={})
    path = folder / "robot1.json"
    size_of_row = len(json.dumps({"marginal": 0.5, "presence": row})) + 20
    count = (MAX_FILE_BYTES // 10 if args.quick else MAX_FILE_BYTES - 200_000) // size_of_row
    knowledge = knowledge.model_copy(update={"objects": {
        f"thing{k}": ObjectPresence(marginal=0.5, presence=row) for k in range(count)}})
    path.write_text(knowledge.to_json(indent=None))
    ran = onsite(["knowledge", "check", str(path)], folder, args.timeout)
    return {"places": places, "objects": count, "bytes": path.stat().st_size, "check": ran}


def case_view(folder: Path, args: argparse.Namespace) -> dict[str, Any]:
    """A saved run of ``MAX_STEPS`` steps, and of as many as its values (keys counted, at 15 a
    step) fit under ``limits.MAX_NODES``."""
    from onsite.viz.runfile import MAX_STEPS

    run = json.loads(subprocess.run([sys.executable, "-m", "onsite", "run", DEMO, "--model", "scripted",
                                     "--json"], capture_output=True, text=True, check=True,
                                    env={**os.environ, "ONSITE_CACHE_DIR": str(folder / "cache")}).stdout)
    pattern = run["robots"]["robot1"]["steps"]
    out = {}
    for steps in (MAX_STEPS // 10, limits.MAX_NODES // 16 // 10) if args.quick else (
            MAX_STEPS, limits.MAX_NODES // 16):
        long = []
        for n in range(steps):
            step = dict(pattern[n % len(pattern)])
            step.update(step=n + 1, start=float(n * 10), end=float(n * 10 + 5))
            long.append(step)
        run["robots"] = {"robot1": {"steps": long}, "robot2": {"steps": []}}
        run["makespan"] = float(steps * 10)
        path = folder / "run.json"
        path.write_text(json.dumps(run))
        out[f"{steps}_steps"] = {"bytes": path.stat().st_size, "view": onsite(
            ["view", str(path), "--html", str(folder / "run.html")], folder, args.timeout)}
    return out


def case_journal(folder: Path, args: argparse.Namespace) -> dict[str, Any]:
    from onsite.core.skills import Outcome, Skill, SkillCall
    from onsite.planning import Decomposition
    from onsite.planning.types import Assignment, make_subtasks

    most = MAX_JOURNAL_BYTES // 20 if args.quick else MAX_JOURNAL_BYTES - 1_000_000
    path = folder / "run.jsonl"
    journal = Journal(path)
    journal.write(RunStarted(instruction=DEMO, planner="hybrid", fleet="f", seed=args.seed))
    journal.write(PlanMade(instruction=DEMO, planner="hybrid",
                           decomposition=Decomposition(subtasks=make_subtasks(["apple"]), status="ok"),
                           allocation={"s1": Assignment(robot="robot1", reason="knows it")}))
    sent = CallSent(robot="robot1", id="c", incarnation="i1",
                    call=SkillCall(skill=Skill.PICK, argument="apple"))
    answer = CallAnswered(robot="robot1", id="c", outcome=Outcome.success())
    line = len(sent.model_dump_json()) + len(answer.model_dump_json()) + 20
    calls = most // line
    for n in range(calls):
        journal.write(sent.model_copy(update={"id": f"c{n}"}), flush=False)
        journal.write(answer.model_copy(update={"id": f"c{n}"}), flush=False)
    journal.close()
    read = timed(lambda: read_journal(path))
    return {"calls": calls, "bytes": path.stat().st_size, "read": read}


def case_tasks(folder: Path, args: argparse.Namespace) -> dict[str, Any]:
    from onsite.bench.taskio import read_tasks
    from onsite.bench.tasks import Task

    def task(n: int) -> str:
        return Task(id=f"t{n:05d}", type="explicit", instruction=DEMO,
                    objects=["apple", "banana"]).model_dump_json() + "\n"

    count = min(limits.MAX_TASKS, (limits.MAX_TASKS_BYTES - 1_000) // len(task(0)))
    path = folder / "tasks.jsonl"
    path.write_text("".join(task(n) for n in range(count)))
    return {"tasks": count, "bytes": path.stat().st_size, "read": timed(lambda: read_tasks(path))}


def case_ros_config(folder: Path, args: argparse.Namespace) -> dict[str, Any]:
    places = {}
    for n in range(MAX_CONFIG_BYTES // 60):
        places[f"place{n}"] = {"x": float(n % 100), "y": float(n // 100), "yaw": 0.0}
    data = {"detection": {"name": "/detect"}, "pick": {"name": "/pick"}, "place": {"name": "/place"},
            "places": places}
    path = folder / "robot.yaml"
    text = yaml.safe_dump(data)
    while len(text.encode()) > MAX_CONFIG_BYTES:
        places.popitem()
        text = yaml.safe_dump(data)
    path.write_text(text)
    return {"places": len(places), "bytes": path.stat().st_size, "read": timed(lambda: load_ros_config(path))}


FLEET_TIME_SCALE = 0.5
"""Wall seconds per simulated second of the fleet cases: a pick (8 s simulated) takes 4 s."""


def fleet_scenario(robots: int) -> dict[str, Any]:
    """``robots`` zones of 3 rooms, a robot each, an object in each zone's last room."""
    data = scenario(robots, 3, robots)
    for k, obj in enumerate(data["objects"]):
        obj["room"] = f"z{k}_room2"
    return data


class Heartbeats:
    """Every step event of a fleet's robots, heard on a session of its own: when each came."""

    def __init__(self, endpoint: str, fleet: str, keys: Path | None) -> None:
        from onsite.fleet.wire.protocol import robot_key
        from onsite.fleet.wire.session import Endpoints, open_session

        where = Endpoints(config_file=keys) if keys else Endpoints(connect=(endpoint,))
        self.heard: dict[str, list[float]] = {}
        self.session: Any = open_session(where)
        self.sub: Any = self.session.declare_subscriber(robot_key(fleet, "*", "events"), self._on)

    def _on(self, sample: Any) -> None:
        event = json.loads(bytes(sample.payload.to_bytes()))
        if event.get("phase") in ("started", "progress", "finished"):
            self.heard.setdefault(f"{event['robot']}/{event['id']}", []).append(time.monotonic())

    def gaps(self) -> dict[str, Any]:
        """The longest gap between two events of one call, and how many calls and events."""
        gaps = sorted(b - a for times in self.heard.values() for a, b in itertools.pairwise(times))
        return {"calls": len(self.heard), "events": sum(map(len, self.heard.values())),
                "longest_gap_s": round(gaps[-1], 3) if gaps else None,
                "p99_gap_s": round(gaps[int(0.99 * (len(gaps) - 1))], 3) if gaps else None}

    def close(self) -> None:
        self.sub.undeclare()
        self.session.close()


def _free_endpoint() -> str:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return f"tcp/127.0.0.1:{s.getsockname()[1]}"


def _fleet(folder: Path, args: argparse.Namespace, secure: bool) -> dict[str, Any]:
    """16 robots up (linked directly, or secure), one run that keeps them all busy at once."""
    from onsite.fleet.run.remote import MISSED
    from onsite.fleet.wire.session import DIRECT_MAX_ROBOTS
    from onsite.fleet.wire.step_events import PROGRESS_EVERY

    robots = 4 if args.quick else DIRECT_MAX_ROBOTS
    path = _write_scenario(folder, fleet_scenario(robots))
    endpoint, name = _free_endpoint(), "secure16" if secure else "direct16"
    links = ["--secure"] if secure else ["--links", "direct"]
    up = onsite(["fleet", "up", "--scenario", str(path), "--fleet-name", name, "--endpoint", endpoint,
                 "--time-scale", str(FLEET_TIME_SCALE), "--knowledge", "learned:5", "--seed",
                 str(args.seed), *links], folder, args.timeout)
    row: dict[str, Any] = {"robots": robots, "links": "secure (hub)" if secure else "direct",
                           "time_scale": FLEET_TIME_SCALE, "up": up}
    beats = None
    try:
        if not up.get("finished") or up.get("exit"):
            return row
        keys = folder / "cache" / "fleet" / name / "keys" / "coordinator.json5" if secure else None
        beats = Heartbeats(endpoint, name, keys)
        ask = "Please find " + ", ".join(f"item{k}" for k in range(robots)) + "."
        connect = [] if secure else ["--connect", endpoint]  # a secure run finds its own config
        row["run"] = _fleet_run(["run", ask, "--planner", "grounded", "--fleet", "--fleet-name", name,
                                 *connect, "--wait-robots", str(robots), "--wait-timeout", "60",
                                 "--json"], folder, args.timeout)
        row["heartbeats"] = {**beats.gaps(), "every_s": PROGRESS_EVERY,
                             "stalled_after_s": MISSED * PROGRESS_EVERY}
    finally:
        if beats is not None:
            beats.close()
        row["down"] = onsite(["fleet", "down", "--fleet-name", name], folder, 120)["exit"]
    return row


def _fleet_run(argv: list[str], folder: Path, timeout: float) -> dict[str, Any]:
    """``onsite run --fleet``: wall seconds, exit, delivered, and calls failed as stalled."""
    env = {**os.environ, "ONSITE_CACHE_DIR": str(folder / "cache")}
    start = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", "onsite", *argv], capture_output=True, text=True,
                         env=env, timeout=timeout)
    row: dict[str, Any] = {"seconds": round(time.perf_counter() - start, 1), "exit": out.returncode}
    try:
        run = json.loads(out.stdout)
    except json.JSONDecodeError:
        return row | {"said": out.stderr.strip()[-300:].replace(str(folder), "FOLDER")}
    steps = [s for t in run["robots"].values() for s in t["steps"]]
    return row | {"delivered": len(run["delivered"]), "undelivered": len(run["undelivered"]),
                  "steps": len(steps), "stalled": sum("stalled" in (s.get("reason") or "") for s in steps),
                  "simulated_makespan_s": run["makespan"]}


def case_fleet_direct(folder: Path, args: argparse.Namespace) -> dict[str, Any]:
    return _fleet(folder, args, secure=False)


def case_fleet_secure(folder: Path, args: argparse.Namespace) -> dict[str, Any]:
    return _fleet(folder, args, secure=True)


def _short(result: dict[str, Any]) -> dict[str, Any]:
    """A learn result without its JSON body (the knowledge), only whether it ended well."""
    return {k: v for k, v in result.items() if k != "said"} | (
        {"said": result["said"]} if result.get("exit") else {})


CASES = [
    Case("counts", "100 zones, 100 robots, 5,000 objects: load, then run", case_counts),
    Case("rooms", "a zone of 500 rooms, 5,000 doors, a room of 1,000 points and 200 words: load, run",
         case_rooms),
    Case("instruction", "a 2,000-character instruction: run", case_instruction),
    Case("log", "a teaching log of 30,000 sessions: learn", case_log),
    Case("sessions", "sessions of 1,000 objects and 4,096 features: learn", case_big_sessions),
    Case("visits", "10,000 visits a room on the paper's house: learn", case_visits),
    Case("knowledge", "a knowledge file of 16 MB (500 places): check", case_knowledge),
    Case("view", "a saved run of 20,000 steps: view as HTML", case_view),
    Case("journal", "a run journal of 200 MB: read back", case_journal),
    Case("tasks", "a task set of 2 MB: read", case_tasks),
    Case("ros_config", "a ROS config of 1 MB: read", case_ros_config),
    Case("fleet_direct", "16 robots linked directly, all running skills at once: up, run, heartbeats",
         case_fleet_direct),
    Case("fleet_secure", "16 robots of a secure fleet, all running skills at once: up, run, heartbeats",
         case_fleet_secure),
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="+", choices=[c.name for c in CASES], help="run these cases")
    parser.add_argument("--timeout", type=float, default=900.0, help="seconds a case's command may take")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--quick", action="store_true", help="a tenth of each size (a smoke check)")
    parser.add_argument("--out", type=Path, help="also write the figures as JSON to this file")
    args = parser.parse_args()
    rows = {}
    for case in CASES:
        if args.only and case.name not in args.only:
            continue
        with tempfile.TemporaryDirectory() as folder:
            start = time.perf_counter()
            row = case.run(Path(folder), args)
            row["case_seconds"] = round(time.perf_counter() - start, 1)
            row["load_average"] = round(os.getloadavg()[0], 2)  # the machine may be shared
        rows[case.name] = row
        print(f"{case.name}: {case.limit}: {json.dumps(row)}", flush=True)
    figures = json.dumps({"benchmark": "limits_at_max", "seed": args.seed, "quick": args.quick,
                          "timeout": args.timeout, "cpus": os.cpu_count(),
                          "python": platform.python_version(), "cases": rows})
    print(figures)
    if args.out is not None:
        args.out.write_text(figures + "\n")


if __name__ == "__main__":
    main()
