"""The coordinator's checks on replies, the secure fleet's keys and ACL, the owner's token."""

from __future__ import annotations

import json
import logging
import stat
from pathlib import Path

import pytest

from onsite.core.skills import Outcome, OutcomeKind
from onsite.errors import UsageError
from onsite.fleet.security.acl import access_control
from onsite.fleet.security.keys import common_name
from onsite.fleet.security.owner import (
    NOT_OWNER,
    check_owner,
    ensure_owner_token,
    new_owner_token,
    owner_path,
)
from onsite.fleet.security.secure import make_fleet_keys, tls_endpoints
from onsite.fleet.wire.protocol import ExecuteReply, RobotStatus
from onsite.fleet.wire.responders import checked_answers, judge, parse_reply


def reply(call_id: str, outcome: Outcome) -> str:
    return ExecuteReply(id=call_id, outcome=outcome, started=0, ended=1).model_dump_json()


def test_one_reply_is_the_answer_and_two_responders_are_an_alarm(caplog: pytest.LogCaptureFixture) -> None:
    ok, forged = reply("c1", Outcome.success(1.0)), reply("c1", Outcome.success(0.1))
    assert judge("robot1", "c1", []) is None
    assert judge("robot1", "c1", [ok]) == ok
    with caplog.at_level(logging.WARNING):
        alarm = ExecuteReply.model_validate_json(judge("robot1", "c1", [forged, ok]) or "")
    assert not alarm.outcome.ok and alarm.outcome.halted
    assert "ALARM: 2 responders" in (alarm.outcome.reason or "")
    assert len(caplog.records) == 1 and "one robot id, one responder" in caplog.records[0].getMessage()


def test_a_fenced_incarnations_refusal_is_not_a_second_responder() -> None:
    refusal = reply("c1", Outcome.failure("refused: call for incarnation b, this is a", halted=True,
                                          kind=OutcomeKind.FENCED))
    ok = reply("c1", Outcome.success(1.0))
    assert judge("robot1", "c1", [refusal, ok]) == ok
    assert judge("robot1", "c1", [refusal]) == refusal


@pytest.mark.parametrize("answer", ["{not json", "[1, 2]", '{"id": "c1"}', "", "null"])
def test_a_malformed_reply_is_a_failed_call_in_one_line(answer: str,
                                                        caplog: pytest.LogCaptureFixture) -> None:
    with caplog.at_level(logging.WARNING):
        got = parse_reply("robot1", "c1", answer)
    assert got.id == "c1" and not got.outcome.ok and got.outcome.halted
    assert "malformed reply from robot1" in (got.outcome.reason or "")
    assert len(caplog.records) == 1 and "\n" not in caplog.records[0].getMessage()


def test_a_reply_for_another_call_is_refused() -> None:
    got = parse_reply("robot1", "c1", reply("c2", Outcome.success(1.0)))
    assert not got.outcome.ok and "another call" in (got.outcome.reason or "")


def test_answers_of_every_robot_leave_out_the_malformed_doubled_and_wildcard_ones() -> None:
    good = RobotStatus(robot="robot1").model_dump_json()
    replies = [("onsite/f/robot/robot1/status", good), ("onsite/f/robot/robot2/status", "{"),
               ("onsite/f/robot/robot3/status", good), ("onsite/f/robot/robot3/status", good),
               ("onsite/f/robot/*/status", good)]
    assert list(checked_answers(replies, RobotStatus.model_validate_json)) == ["robot1"]


def test_fleet_keys_are_private_name_their_holders_and_the_acl_grants_each_its_own(tmp_path: Path) -> None:
    written = make_fleet_keys(tmp_path / "k", "f", ["robot1", "robot2"], ["tcp/127.0.0.1:7447"])
    assert sorted(written) == ["coordinator", "robot-robot1", "robot-robot2", "router", "world"]
    for path in (tmp_path / "k").iterdir():
        private = path.suffix in (".key", ".json5")
        assert (stat.S_IMODE(path.stat().st_mode) & 0o077 == 0) or not private, path
    assert common_name((tmp_path / "k" / "robot-robot1.crt").read_bytes()) == "robot-robot1"
    router = json.loads(written["router"].read_text())
    assert router["listen"]["endpoints"] == ["tls/127.0.0.1:7447"]
    assert router["transport"]["link"]["tls"]["enable_mtls"] is True
    robot1 = json.loads(written["robot-robot1"].read_text())
    assert robot1["mode"] == "client" and robot1["connect"]["endpoints"] == ["tls/127.0.0.1:7447"]
    ca_before = (tmp_path / "k" / "ca.crt").read_bytes()
    make_fleet_keys(tmp_path / "k", "f", ["robot1", "robot2", "robot3"], ["tls/127.0.0.1:7447"])
    assert (tmp_path / "k" / "ca.crt").read_bytes() == ca_before  # kept: old certificates stay valid


def test_the_acl_denies_by_default_and_keeps_each_robot_to_its_keys() -> None:
    acl = access_control("f", ["robot1"])
    assert acl["enabled"] and acl["default_permission"] == "deny"
    rules = {r["id"]: r for r in acl["rules"]}
    serves = rules["robot-robot1-serves"]
    assert serves["flows"] == ["ingress"] and serves["key_exprs"] == ["onsite/f/robot/robot1/**"]
    assert "declare_queryable" in serves["messages"] and "liveliness_token" in serves["messages"]
    assert "query" not in serves["messages"]  # a robot never calls or resets anyone
    reset = [r for r in acl["rules"] if "onsite/f/world/reset" in r["key_exprs"]]
    assert [r["id"] for r in reset] == ["coordinator-calls"]
    cancels = [r for r in acl["rules"] if any(k.endswith("/cancel") for k in r["key_exprs"])]
    assert [r["id"] for r in cancels] == ["coordinator-cancels"]


def test_a_secure_router_listens_on_tls_only() -> None:
    assert tls_endpoints(["tcp/127.0.0.1:1", "tls/10.0.0.2:2"]) == ["tls/127.0.0.1:1", "tls/10.0.0.2:2"]
    with pytest.raises(UsageError, match="TLS"):
        tls_endpoints(["udp/127.0.0.1:1"])


def test_the_owners_token_is_private_and_required(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("ONSITE_FLEET_OWNER", raising=False)
    token = ensure_owner_token("own")
    assert ensure_owner_token("own") == token and stat.S_IMODE(owner_path("own").stat().st_mode) == 0o600
    check_owner(token, token)
    for wrong in ("", "x", token[:-1]):
        with pytest.raises(PermissionError, match="owner"):
            check_owner(token, wrong)
    assert new_owner_token("own") != token  # a new fleet up: the old token no longer counts
    assert "owner" in NOT_OWNER
