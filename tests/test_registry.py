"""The one registry shape: lazy targets, did-you-mean, one error wording."""

from __future__ import annotations

import sys

import pytest

from onsite.errors import UsageError
from onsite.registry import Registry, load_target


def make() -> Registry[object]:
    reg: Registry[object] = Registry("widget")
    reg.register("alpha", "json:dumps", "dump JSON", {"pure"})
    reg.register("beta", "onsite_no_such_module_x:thing")
    return reg


def test_names_do_not_import_targets() -> None:
    reg = make()
    assert reg.names() == ["alpha", "beta"]
    assert "onsite_no_such_module_x" not in sys.modules
    assert "pure" in reg.entry("alpha").tags


def test_load_imports_the_target() -> None:
    import json

    assert make().load("alpha") is json.dumps


def test_unknown_name_suggests_the_closest() -> None:
    wording = r"unknown widget 'alpah' \(did you mean 'alpha'\?\): use one of alpha, beta"
    with pytest.raises(UsageError, match=wording):
        make().entry("alpah")


def test_a_target_that_fails_to_import_is_one_usage_line() -> None:
    with pytest.raises(UsageError, match="widget 'beta': cannot import onsite_no_such_module_x:thing"):
        make().load("beta")


@pytest.mark.parametrize("target", ["json", "json:", ":dumps", "a:b:c"])
def test_bad_targets_are_refused(target: str) -> None:
    with pytest.raises(UsageError, match="module:attr"):
        Registry[object]("widget").register("x", target)


def test_load_target_follows_dotted_attributes() -> None:
    import os.path

    assert load_target("os:path.join", "thing") is os.path.join


def test_usage_error_carries_its_parameter() -> None:
    from onsite.cli.app import usage_message

    err = UsageError("must be > 0", param="time_scale")
    assert err.param == "time_scale"
    assert usage_message(err) == "--time-scale: must be > 0"
    assert usage_message(UsageError("plain")) == "plain"
