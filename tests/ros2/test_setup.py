"""``onsite ros2 setup``: the interfaces built once and found again at once; what is missing
(the extra, cmake, a compiler) said in one line."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from onsite.errors import UsageError
from onsite.ros2 import build, runtime
from onsite.ros2.interfaces import NAV2_MSGS, PACKAGES


def test_setup_finds_the_built_interfaces_up_to_date_and_importable() -> None:
    out = subprocess.run([sys.executable, "-m", "onsite", "ros2", "setup"], capture_output=True,
                         text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    for package in PACKAGES:
        assert f"{package.name}: up to date" in out.stderr or f"{package.name}: built" in out.stderr
    probe = ("from nav2_msgs.action import NavigateToPose as N; "
             "print(sorted(N.Goal.get_fields_and_field_types()), N.Result.TIMEOUT)")
    # in a process of its own: ROS 1's tests share this one, and ROS 2's messages share names
    shown = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=60)
    assert shown.stdout.split() == ["['behavior_tree',", "'pose']", "9003"]  # Kilted's constants


def test_the_shipped_definition_is_nav2s_with_its_licence() -> None:
    folder = NAV2_MSGS.folder()
    assert "Apache" in folder["LICENSE"] and "<license>Apache-2.0</license>" in folder["package.xml"]
    assert folder["action/NavigateToPose.action"].splitlines()[1] == "geometry_msgs/PoseStamped pose"


def test_missing_build_tools_are_named_in_one_line(tmp_path: Path,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(UsageError, match=r"needs cmake and a C compiler .* and a C\+\+ compiler"):
        build.check_toolchain()


def test_without_the_extra_a_ros2_robot_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "rclpy", None)
    with pytest.raises(UsageError, match=r"pip install 'onsite\[ros2\]'"):
        runtime.rclpy()


def test_the_installed_stamp_is_the_texts_and_a_changed_text_is_another() -> None:
    stamp = Path(sys.prefix) / "share" / NAV2_MSGS.name / build.STAMP
    assert stamp.read_text(encoding="utf-8").strip() == build.digest(NAV2_MSGS)
    changed = replace(NAV2_MSGS, files={**NAV2_MSGS.files, "LICENSE": "another text"})
    assert build.digest(changed) != build.digest(NAV2_MSGS)
