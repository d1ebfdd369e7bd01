"""Shared builders for tests: small scenarios written to real YAML files."""

from __future__ import annotations

import subprocess
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pytest
import yaml

from onsite.errors import UsageError
from onsite.scenario import Scenario, load_scenario

if TYPE_CHECKING:
    from onsite.knowledge import RobotKnowledge


def tiny_scenario_dict() -> dict[str, Any]:
    """Two zones of three rooms; one robot each; a few objects."""
    return {
        "name": "tiny",
        "zones": [
            {"id": "A", "gather": "a_hall", "rooms": [
                {"id": "a_hall", "rect": [0, 0, 2, 2], "words": ["a_hall", "hall"]},
                {"id": "a_kitchen", "rect": [2, 0, 4, 2], "words": ["a_kitchen", "sink"]},
                {"id": "a_den", "rect": [4, 0, 6, 2], "words": ["a_den", "sofa"]},
            ], "doors": [["a_hall", "a_kitchen"], ["a_kitchen", "a_den"]]},
            {"id": "B", "gather": "b_hall", "rooms": [
                {"id": "b_hall", "rect": [0, 0, 2, 2], "words": ["b_hall"]},
                {"id": "b_bath", "rect": [2, 0, 4, 2], "words": ["b_bath", "bath"]},
                {"id": "b_bed", "rect": [4, 0, 6, 2], "words": ["b_bed", "bed"]},
            ], "doors": [["b_hall", "b_bath"], ["b_bath", "b_bed"]]},
        ],
        "robots": [
            {"id": "r1", "zone": "A", "start": "a_hall"},
            {"id": "r2", "zone": "B", "start": "b_hall"},
        ],
        "objects": [
            {"id": "apple", "room": "a_den", "aliases": ["apples"]},
            {"id": "sponge", "room": "b_bath", "aliases": ["bath sponge"]},
            {"id": "cup", "room": "b_bed", "aliases": ["mug"]},
        ],
        "simulator": {"speed": 1.0, "failure": {}},
    }


def write_scenario(tmp_path: Path, data: dict[str, Any], name: str = "s.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


def tiny_scenario(tmp_path: Path, **simulator: Any) -> Scenario:
    data = tiny_scenario_dict()
    data["simulator"].update(simulator)
    return load_scenario(write_scenario(tmp_path, data))


def knowledge_for(robot: str, places: list[str],
                  objects: dict[str, tuple[float, dict[str, float]]]) -> RobotKnowledge:
    """A hand-written RobotKnowledge: objects map to (marginal, presence by place)."""
    from onsite.knowledge import ObjectPresence, Place, RobotKnowledge

    return RobotKnowledge(
        robot=robot,
        places=[Place(id=f"p{i}", name=p, words={p: 1.0}) for i, p in enumerate(places)],
        objects={o: ObjectPresence(marginal=m, presence=pr) for o, (m, pr) in objects.items()},
    )


def tiny_knowledge() -> dict[str, RobotKnowledge]:
    """Knowledge that is right about apple and sponge, and wrong about where the cup is."""
    return {
        "r1": knowledge_for("r1", ["a_hall", "a_kitchen", "a_den"],
                            {"apple": (0.2, {"a_kitchen": 0.3, "a_den": 0.6, "a_hall": 0.1})}),
        "r2": knowledge_for("r2", ["b_hall", "b_bath", "b_bed"], {
            "sponge": (0.3, {"b_bath": 0.9, "b_bed": 0.05, "b_hall": 0.05}),
            "cup": (0.1, {"b_bath": 0.7, "b_bed": 0.2, "b_hall": 0.1}),
            "apple": (0.01, {"b_bed": 1.0}),
        }),
    }


def onsite(*args: str) -> subprocess.CompletedProcess[str]:
    """Run the command line in a real process, as a user would."""
    import sys

    return subprocess.run([sys.executable, "-m", "onsite", *args], capture_output=True,
                          text=True, timeout=300)


def loads_or_one_line(load: Callable[[Path], object], path: Path) -> object | None:
    """What ``load`` returns, or None after checking its UsageError is one non-empty line."""
    try:
        return load(path)
    except UsageError as err:
        assert str(err).strip() and len(str(err).splitlines()) == 1, repr(str(err))
        return None


def cli_one_line_error(capsys: pytest.CaptureFixture[str], *args: str) -> str:
    """Run the CLI in process; it must exit 2 with exactly one ``error:`` line on stderr."""
    from onsite.cli import run_cli

    code = run_cli(list(args))
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert code == 2 and len(err) == 1 and err[0].startswith("error: "), (args, code, err)
    return err[0]


def run_main(monkeypatch: pytest.MonkeyPatch, *args: str) -> int:
    """Run the ``onsite`` entry point in process with ``args``; its exit code."""
    import sys

    from onsite.cli import main

    monkeypatch.setattr(sys, "argv", ["onsite", *args])
    try:
        main()
    except SystemExit as exit_:
        return int(exit_.code or 0)
    return 0


def house_map(folder: Path, rooms: list[tuple[float, float, float, float]]) -> Path:
    """A map_server map (0.1 m cells) that is free inside ``rooms`` (x0, y0, x1, y1) and walled
    elsewhere."""
    free, wall = 254, 0  # map_saver's grey levels
    x0, y0 = min(r[0] for r in rooms) - 1, min(r[1] for r in rooms) - 1
    x1, y1 = max(r[2] for r in rooms) + 1, max(r[3] for r in rooms) + 1
    cols, rows = round((x1 - x0) / 0.1), round((y1 - y0) / 0.1)
    img = np.full((rows, cols), wall, dtype=np.uint8)
    for a, b, c, d in rooms:  # row 0 is the top (largest y)
        img[rows - round((d - y0) / 0.1):rows - round((b - y0) / 0.1),
            round((a - x0) / 0.1):round((c - x0) / 0.1)] = free
    (folder / "house.pgm").write_bytes(b"P5\n%d %d\n255\n" % (cols, rows) + img.tobytes())
    path = folder / "house.yaml"
    path.write_text(f"image: house.pgm\nresolution: 0.1\norigin: [{x0}, {y0}, 0.0]\nnegate: 0\n"
                    "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    return path


def write_in_order(writer: Any, topics: dict[str, str], types: dict[str, str], store: Any,
                   kept: list[tuple[str, int, bytes]]) -> dict[str, int]:
    """Write ``kept`` (topic, receive time, serialized message) to a ``rosbags`` writer in time
    order, one connection per topic (``topics``: key -> topic, ``types``: key -> type); the
    number written by topic."""
    connections = {t: writer.add_connection(t, types[k], typestore=store) for k, t in topics.items()}
    counts: dict[str, int] = {}
    for topic, stamp, raw in sorted(kept, key=lambda m: m[1]):
        writer.write(connections[topic], stamp, raw)
        counts[topic] = counts.get(topic, 0) + 1
    return counts
