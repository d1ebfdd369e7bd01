"""Every numeric field of every file onsite reads has a range, and the file's own reader holds it.

The fields come from each file kind's JSON schema (its pydantic models), so a field added later
is tested without a change here: it must carry a bound (``minimum``/``maximum``), and its reader
must refuse, in one line naming the field, a value just outside the range, NaN, infinities,
booleans and numbers written as strings, and take the values inside it.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import BaseModel, TypeAdapter, ValidationError

from helpers import tiny_knowledge, tiny_scenario_dict
from onsite.errors import UsageError
from onsite.fleet.manage.state_file import FleetState, load_state
from onsite.fleet.run.journal import JournalRecord, read_journal
from onsite.knowledge import RobotKnowledge, load_knowledge_file
from onsite.knowledge_sets import paper_tables
from onsite.occupancy import MapFile, load_map
from onsite.pipeline import RunResult, run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.ros.config import RosConfig, load_ros_config
from onsite.scenario import ScenarioFile, load_scenario
from onsite.spatial_concepts.observations import Observation, read_observations
from onsite.viz.runfile import read_run

Path_ = tuple[str | int, ...]
"""A place in a document: keys and list indexes; ``*`` in a pattern stands for any of them."""
BOUNDS = ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum")


@dataclass(frozen=True)
class Slot:
    """A numeric field as its schema gives it: where, whether whole, and its bounds."""

    pattern: Path_
    integer: bool
    bounds: dict[str, float]

    @property
    def name(self) -> str:
        return ".".join(map(str, self.pattern))


def slots(schema: dict[str, Any]) -> list[Slot]:
    """Every numeric field of ``schema`` (refs resolved, unions walked), once per place."""
    found: dict[Path_, Slot] = {}
    _walk(schema, schema.get("$defs", {}), (), found, ())
    return list(found.values())


def _walk(s: dict[str, Any], defs: dict[str, Any], at: Path_, found: dict[Path_, Slot],
          seen: tuple[str, ...]) -> None:
    if "$ref" in s:
        name = s["$ref"].rsplit("/", 1)[-1]
        if name not in seen:
            _walk(defs[name], defs, at, found, (*seen, name))
        return
    for branch in [*s.get("anyOf", []), *s.get("oneOf", []), *s.get("allOf", [])]:
        _walk(branch, defs, at, found, seen)
    if s.get("type") in ("number", "integer"):
        found.setdefault(at, Slot(at, s["type"] == "integer", {k: s[k] for k in BOUNDS if k in s}))
    for key, sub in s.get("properties", {}).items():
        _walk(sub, defs, (*at, key), found, seen)
    if isinstance(s.get("items"), dict):
        _walk(s["items"], defs, (*at, "*"), found, seen)
    for i, sub in enumerate(s.get("prefixItems", [])):
        _walk(sub, defs, (*at, i), found, seen)
    if isinstance(s.get("additionalProperties"), dict):
        _walk(s["additionalProperties"], defs, (*at, "*"), found, seen)


def _children(value: Any) -> Iterator[tuple[str | int, Any]]:
    if isinstance(value, dict):
        yield from value.items()
    elif isinstance(value, list):
        yield from enumerate(value)


def locate(doc: Any, pattern: Path_, at: Path_ = (), missing: bool = True) -> Path_ | None:
    """The first concrete place in ``doc`` matching ``pattern``; with ``missing``, a missing last
    key of an existing object counts (an optional field left out of the sample)."""
    if not pattern:
        return at
    head, rest = pattern[0], pattern[1:]
    if missing and not rest and isinstance(doc, dict) and isinstance(head, str) and head not in doc:
        return (*at, head)
    if head == "*":
        for key, child in _children(doc):
            hit = locate(child, rest, (*at, key), missing)
            if hit is not None:
                return hit
        return None
    if isinstance(doc, dict) and head in doc:
        return locate(doc[head], rest, (*at, head), missing)
    if isinstance(doc, list) and isinstance(head, int) and head < len(doc):
        return locate(doc[head], rest, (*at, head), missing)
    return None


def _put(doc: Any, at: Path_, value: Any) -> Any:
    """A deep copy of ``doc`` with ``value`` at ``at``."""
    copy = json.loads(json.dumps(doc))
    target = copy
    for key in at[:-1]:
        target = target[key]
    target[at[-1]] = value
    return copy


@dataclass(frozen=True)
class Kind:
    """A file kind: its schema, valid samples (each a file's documents: one, or one per line;
    several samples where fields exclude each other), how it is written and the reader users'
    files go through."""

    name: str
    schema: dict[str, Any]
    validate: Callable[[Any], object]
    samples: list[list[Any]]
    text: Callable[[list[Any]], str]
    read: Callable[[Path], object]
    suffix: str


def _yaml(docs: list[Any]) -> str:
    return str(yaml.dump(docs[0], Dumper=getattr(yaml, "CSafeDumper", yaml.SafeDumper)))


def _json(docs: list[Any]) -> str:
    return json.dumps(docs[0])


def _jsonl(docs: list[Any]) -> str:
    return "".join(json.dumps(d) + "\n" for d in docs)


def _scenario() -> dict[str, Any]:
    data = tiny_scenario_dict()
    zone = data["zones"][0]
    zone["rooms"][0]["pose"] = {"x": 1.0, "y": 1.0, "yaw": 0.5}
    zone["rooms"].append({"id": "a_nook", "polygon": [[6, 0], [8, 0], [7, 2]]})
    zone["doors"].append(["a_den", "a_nook"])
    data["robots"][0].update(speed=0.8, capacity=2, failure={"pick": 0.1})
    data["simulator"] = {"speed": 1.0, "durations": {"pick": 8.0}, "failure": {"pick": 0.1}}
    data["learning"] = {"visits_per_room": 5, "words_per_session": [1, 3], "noise_word_rate": 0.2,
                        "miss_rate": 0.2, "false_positive_rate": 0.02}
    return data


def _knowledge() -> dict[str, Any]:
    data = tiny_knowledge()["r2"].model_dump(mode="json")
    data["places"][0].update(mean=[1.0, 1.0], covariance=[[1.0, 0.0], [0.0, 1.0]],
                             pose={"x": 1.0, "y": 1.0, "yaw": 0.0},
                             poses=[{"x": 1.0, "y": 1.0, "yaw": 0.0}])
    return data


def _ros_config(pick: str, place: str) -> list[Any]:
    return [{"navigation": {"timeout": 120.0},
             "detection": {"name": "/detect", "timeout": 30.0},
             "pick": {pick: {"name": "/pick", "timeout": 30.0}},
             "place": {place: {"name": "/place", "timeout": 30.0}},
             "places": {"kitchen": {"x": 2.0, "y": 3.5, "yaw": 0.0}},
             "connect_timeout": 10.0, "liveness_period": 0.5, "capacity": 1,
             "expected": {"navigation": 20.0}}]


def _run() -> dict[str, Any]:
    run = run_simulated("find the banana", load_scenario("paper_house"), paper_tables(),
                        make_planner("grounded"), knowledge_name="paper_tables")
    data: dict[str, Any] = run.model_dump(mode="json")
    data["reallocations"] = [{"subtask": "s1", "object": "banana", "from": "robot1", "to": "robot2",
                              "time": 3.0}]
    data["events"] = [  # the makespan's "proposed" (a number) first: an override's is a robot
        {"stage": "verify", "event": "override: makespan", "proposed": 80.0, "optimal": 60.0},
        {"stage": "verify", "event": "override", "subtask": "s1", "object": "banana",
         "proposed": "robot1", "chosen": "robot2", "scores": {"robot2": 0.5}},
        {"stage": "decompose", "event": "ranked", "top": [["banana", 2.5]]},
    ]
    return data


def _journal(run: dict[str, Any]) -> list[Any]:
    assignment = next(iter(run["allocation"].values()))
    return [
        {"kind": "run", "instruction": "find the banana", "planner": "grounded", "fleet": "f",
         "seed": 0, "version": 1, "time": 1_700_000_000.0},
        {"kind": "plan", "instruction": "find the banana", "planner": "grounded",
         "decomposition": {"subtasks": run["subtasks"], "status": "ok"},
         "allocation": {"s1": assignment}},
        {"kind": "call", "robot": "robot2", "id": "c1", "incarnation": "i1",
         "call": {"skill": "navigation", "argument": "kitchen", "pose": {"x": 1.0, "y": 2.0, "yaw": 0.0}}},
        {"kind": "outcome", "robot": "robot2", "id": "c1",
         "outcome": {"status": "succeeded", "duration": 3.0}},
        {"kind": "end", "success": True},
    ]


def _state() -> dict[str, Any]:
    return {"fleet": "f", "endpoint": "tcp/127.0.0.1:7447", "scenario": "paper_house",
            "processes": [{"role": "robot1", "pid": 1234, "argv": ["onsite"], "log": "r.log",
                           "started": 100}]}


def _site_kind() -> list[Kind]:
    """The site file, where this onsite reads one: a scenario's sample less its objects."""
    import importlib

    try:
        module: Any = importlib.import_module("onsite.site_file")
    except ImportError:
        return []
    data = {k: v for k, v in _scenario().items() if k not in ("objects", "simulator", "learning")}
    data["labels"] = {"apple": ["apples"]}
    return [Kind("site", _schema(module.SiteFile), module.SiteFile.model_validate, [[data]], _yaml,
                 module.load_site, ".yaml")]


def _read_state(path: Path) -> object:
    """The state file at ``path`` read as ``fleet down`` reads it (its cache is ``path``'s)."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("ONSITE_CACHE_DIR", str(path.parent.parent))
        return load_state(path.stem)


def _schema(model: Any) -> dict[str, Any]:
    adapter = model if isinstance(model, TypeAdapter) else TypeAdapter(model)
    return dict(adapter.json_schema())


def _kinds(run: dict[str, Any]) -> list[Kind]:
    journal: TypeAdapter[Any] = TypeAdapter(JournalRecord)
    return [
        Kind("scenario", _schema(ScenarioFile), ScenarioFile.model_validate, [[_scenario()]], _yaml,
             lambda p: load_scenario(p), ".yaml"),
        Kind("knowledge", _schema(RobotKnowledge), RobotKnowledge.model_validate, [[_knowledge()]],
             _json, load_knowledge_file, ".json"),
        Kind("observations", _schema(Observation), Observation.model_validate,
             [[{"x": 1.0, "y": 2.0, "words": ["kitchen"], "objects": ["cup"], "features": [1.0, 0.0]},
               {"x": 3.0, "y": 4.0, "words": ["den"], "features": [0.0, 2.0]}]],
             _jsonl, read_observations, ".jsonl"),
        Kind("run", _schema(RunResult), RunResult.model_validate, [[run]], _json, read_run, ".json"),
        Kind("journal", _schema(journal), journal.validate_python, [_journal(run)], _jsonl,
             read_journal, ".jsonl"),
        Kind("ros_config", _schema(RosConfig), RosConfig.model_validate,
             [_ros_config("action", "service"), _ros_config("service", "action")], _yaml,
             load_ros_config, ".yaml"),
        Kind("fleet_state", _schema(FleetState), FleetState.model_validate, [[_state()]], _json,
             _read_state, ".json"),
        *_site_kind(),
        Kind("map", _schema(MapFile), MapFile.model_validate,
             [[{"image": "map.pgm", "resolution": 0.05, "origin": [0.0, 0.0, 0.0], "negate": 0,
                "occupied_thresh": 0.65, "free_thresh": 0.196, "mode": "trinary"}]], _yaml, load_map,
             ".yaml"),
    ]


RUN = _run()
KINDS = {k.name: k for k in _kinds(RUN)}

def _cases() -> list[Any]:
    cases = []
    for kind in KINDS.values():
        for slot in slots(kind.schema):
            cases.append(pytest.param(kind.name, slot, id=f"{kind.name}:{slot.name}"))
    return cases


def test_every_kind_has_numeric_fields() -> None:
    counts = {k.name: len(slots(k.schema)) for k in KINDS.values()}
    assert all(counts.values()) and sum(counts.values()) >= 60, counts


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """A cache folder of this module's own (the fleet state file is read from it)."""
    root = tmp_path_factory.mktemp("schema")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("ONSITE_CACHE_DIR", str(root / "cache"))
        (root / "cache" / "fleet").mkdir(parents=True)
        (root / "map.pgm").write_text("P2\n2 2\n255\n0 255\n255 0\n")  # the map sample's image
        yield root


def _file(kind: Kind, folder: Path) -> Path:
    return folder / "cache" / "fleet" / "f.json" if kind.name == "fleet_state" else folder / f"f{kind.suffix}"


def _refusal(kind: Kind, folder: Path, docs: list[Any]) -> str | None:
    """The reader's one-line error for ``docs``, or None when it takes them."""
    path = _file(kind, folder)
    path.write_text(kind.text(docs), encoding="utf-8")
    try:
        kind.read(path)
    except UsageError as err:
        text = str(err)
        assert text.strip() and len(text.splitlines()) == 1, repr(text)
        return text
    return None


def _place(kind: Kind, slot: Slot) -> tuple[list[Any], int, Path_]:
    """Which sample and which of its documents hold the field, and where (existing places
    first, then an optional field the sample leaves out)."""
    for allow_missing in (False, True):
        for docs in kind.samples:
            for i, doc in enumerate(docs):
                at = locate(doc, slot.pattern, missing=allow_missing)
                if at is not None and (allow_missing or _holds(_get(doc, at[:-1]), at[-1])):
                    return docs, i, at
    raise AssertionError(f"{kind.name}: the sample has no place for {slot.name}; add one to it")


def _get(doc: Any, at: Path_) -> Any:
    for key in at:
        doc = doc[key]
    return doc


def _holds(container: Any, key: str | int) -> bool:
    return (isinstance(container, dict) and key in container) or (
        isinstance(container, list) and isinstance(key, int) and key < len(container))


def _outside(slot: Slot) -> list[float]:
    """Values just past each bound, and further."""
    b, out = slot.bounds, []
    step = (lambda v, d: v + d) if slot.integer else (lambda v, d: math.nextafter(v, d * math.inf))
    if "minimum" in b:
        out += [step(b["minimum"], -1), b["minimum"] - 1]
    if "exclusiveMinimum" in b:
        out += [b["exclusiveMinimum"], b["exclusiveMinimum"] - 1]
    if "maximum" in b:
        out += [step(b["maximum"], 1), b["maximum"] * 2 + 1]
    if "exclusiveMaximum" in b:
        out += [b["exclusiveMaximum"], b["exclusiveMaximum"] * 2 + 1]
    return [int(v) if slot.integer else float(v) for v in out]


def _range(slot: Slot) -> tuple[float, float]:
    b = slot.bounds
    low = b.get("minimum", b.get("exclusiveMinimum", -1e300))
    high = b.get("maximum", b.get("exclusiveMaximum", 1e300))
    return low, high


def _inside(slot: Slot) -> st.SearchStrategy[float]:
    low, high = _range(slot)
    if slot.integer:
        return st.integers(math.ceil(low), math.floor(high))
    return st.floats(low, high, exclude_min="minimum" not in slot.bounds,
                     exclude_max="maximum" not in slot.bounds, allow_nan=False)


def _beyond(slot: Slot, low: float, high: float) -> st.SearchStrategy[float]:
    """Any value past either bound."""
    if slot.integer:
        lo, hi = int(low), int(high)
        return st.integers(hi + 1, hi + abs(hi) * 3 + 2) | st.integers(lo - abs(lo) * 3 - 2, lo - 1)
    return (st.floats(high, high + abs(high) * 3 + 2, exclude_min=True)
            | st.floats(low - abs(low) * 3 - 2, low, exclude_max=True))


def _named(message: str, at: Path_) -> bool:
    name = str(next(k for k in reversed(at) if isinstance(k, str)))
    return re.search(rf"(?<![\w]){re.escape(name)}(?![\w])", message) is not None


def _wrong_types(slot: Slot, valid: float) -> list[Any]:
    wrong: list[Any] = [True, False, str(valid), math.nan, math.inf, -math.inf, [valid]]
    if slot.integer:
        wrong.append(float(valid) + 0.5)
    return wrong


def _taken(kind: Kind, docs: list[Any], at: Path_, index: int) -> None:
    """The model takes the value at ``at``: no error of type or range there (a rule between
    fields, like a rectangle's corners in order, may still refuse the whole)."""
    try:
        kind.validate(docs[index])
    except ValidationError as err:
        here = [e for e in err.errors() if tuple(e["loc"])[-len(at):] == at and e["type"] != "value_error"]
        assert not here, (kind.name, at, here)


@pytest.mark.parametrize(("kind_name", "slot"), _cases())
def test_a_number_outside_its_range_is_refused_and_one_inside_taken(folder: Path, kind_name: str,
                                                                    slot: Slot) -> None:
    kind = KINDS[kind_name]
    assert any(k in slot.bounds for k in ("minimum", "exclusiveMinimum")), f"{slot.name} has no lower bound"
    assert any(k in slot.bounds for k in ("maximum", "exclusiveMaximum")), f"{slot.name} has no upper bound"
    sample, index, at = _place(kind, slot)
    low, high = _range(slot)

    def refused(value: Any) -> None:
        docs = list(sample)
        docs[index] = _put(sample[index], at, value)
        message = _refusal(kind, folder, docs)
        assert message is not None, f"{kind.name}: {slot.name} = {value!r} was taken"
        unparsed = kind.suffix != ".yaml" and isinstance(value, float) and not math.isfinite(value)
        assert _named(message, at) or (unparsed and "JSON" in message), (value, message)

    for wrong in [*_outside(slot), *_wrong_types(slot, low if "minimum" in slot.bounds else high)]:
        refused(wrong)

    @settings(max_examples=6, deadline=None, database=None)
    @given(inside=_inside(slot), outside=_beyond(slot, low, high))
    def drawn(inside: float, outside: float) -> None:
        docs = list(sample)
        docs[index] = _put(sample[index], at, inside)
        _taken(kind, docs, at, index)
        refused(outside)

    drawn()


@pytest.mark.parametrize("kind_name", list(KINDS))
def test_the_sample_of_each_kind_is_read(folder: Path, kind_name: str) -> None:
    kind = KINDS[kind_name]
    for docs in kind.samples:
        assert _refusal(kind, folder, docs) is None
        for doc in docs:
            value = kind.validate(doc)
            assert isinstance(value, BaseModel) and value.model_fields_set


def test_visits_times_a_zones_rooms_stay_within_what_a_robot_learns(folder: Path) -> None:
    from onsite.limits import MAX_LEARNED_SESSIONS
    from onsite.spatial_concepts.observations import MAX_SESSIONS

    assert MAX_LEARNED_SESSIONS == MAX_SESSIONS  # a scenario's sessions are a log's
    kind = KINDS["scenario"]
    rooms = len(_scenario()["zones"][0]["rooms"])  # the largest zone
    for visits, taken in [(MAX_LEARNED_SESSIONS // rooms, True), (MAX_LEARNED_SESSIONS // rooms + 1, False)]:
        data = _put(_scenario(), ("learning", "visits_per_room"), visits)
        message = _refusal(kind, folder, [data])
        assert (message is None) == taken, message
        assert taken or f"give at most {MAX_LEARNED_SESSIONS // rooms:,}" in str(message)
