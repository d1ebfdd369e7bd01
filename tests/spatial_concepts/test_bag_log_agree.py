"""A recording and a log of one teaching learn the same knowledge, for every development log.

Each log is written as JSONL and as a ROS 1 bag, a ROS 2 sqlite3 bag and an MCAP bag (words
joined by spaces on the words topic, as a recorder writes them); ``onsite learn --bag`` and
``onsite learn --observations`` then give the same places with the same names (seed 0). A
part of each log keeps the suite fast.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from bag_writer import write_bag
from helpers import run_main
from onsite.spatial_concepts import Observation, read_observations, synthetic, write_observations
from onsite.spatial_concepts.bags import BagTopics, read_bag
from onsite.spatial_concepts.observations import segmented

SPCO = Path(__file__).parents[1] / "fixtures" / "spco"
SESSIONS = 24
LOGS = ["office_floor", "building", "shared_names_home", "teaching_home", "lab_floor",
        "sigverse_v2"]


def _log(name: str) -> list[Observation]:
    """The first ``SESSIONS`` sessions of a development log."""
    if name == "sigverse_v2":
        return read_observations(SPCO / "sigverse_v2.jsonl")[:SESSIONS]
    obs, _ = getattr(synthetic, name)(0, sessions=SESSIONS)
    return list(obs)


def _learned(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], *args: str
             ) -> dict[str, Any]:
    """The places `onsite learn ARGS --robot r --json` prints: name, words and pose each."""
    assert run_main(monkeypatch, "learn", *args, "--robot", "r", "--json", "--no-cache") == 0
    data = json.loads(capsys.readouterr().out)["r"]
    return {"places": data["places"], "names": data["source"].get("place_names")}


@pytest.mark.parametrize("name", LOGS)
def test_a_bag_and_a_log_of_one_teaching_learn_the_same_places_and_names(
    name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    sessions = _log(name)
    log = tmp_path / "log.jsonl"
    write_observations(sessions, log)
    topics = BagTopics(objects="/detections")
    bags = {s: write_bag(tmp_path / (f"{s}.bag" if s == "ros1" else s), sessions, storage=s)
            for s in ("ros1", "sqlite3", "mcap")}
    heard = {s: [o.words for o in segmented(read_bag(b, topics))] for s, b in bags.items()}
    logged = [o.words for o in segmented(read_observations(log))]
    assert heard == {s: logged for s in bags}
    from_log = _learned(monkeypatch, capsys, "--observations", str(log))
    from_bag = _learned(monkeypatch, capsys, "--bag", str(bags["ros1"]),
                        "--objects-topic", "/detections")
    assert from_bag == from_log
    said = {w for o in sessions for w in [*o.words, *(o.utterance or "").split()]}
    assert {p["name"] for p in from_log["places"]} <= said  # names are words said, whole


def test_words_said_one_a_session_are_never_cut() -> None:
    """A log of one name a session in hiragana, recorded with no space anywhere, keeps each name
    whole (the dictionary would cut きょういんべや into き and ょういんべや)."""
    names = ["きょういんべや", "かいぎしつ", "はかせのへや"]
    said = [Observation(x=float(i), y=0.0, utterance=n) for i, n in enumerate(names)]
    assert [o.words for o in segmented(said)] == [[n] for n in names]
