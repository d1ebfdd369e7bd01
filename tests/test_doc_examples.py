"""Every code example of the README and docs/ runs, so none can rot.

Examples are the ```python blocks, the ```bash blocks, the console sessions (```console, or
```text whose lines start with ``$ onsite``), the scenario files (```yaml with zones, robots
and objects, loaded as a scenario) and the site files (```yaml with zones, robots and labels).
The blocks of one page run in order in one folder (a later block may read what an earlier one
wrote), each in its own process. A block marked ``<!-- not-run: reason -->`` on the line
before it is not run (it needs a fleet, a server or a key); ``<!-- slow: reason -->`` runs
only with the slow tests (the embedded model). A console command whose shown output begins
with ``error:`` must fail with exit code 2 and print that line. A command in an indented
(unfenced) code block fails the test: no one runs it.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

from onsite.scenario import load_scenario
from onsite.site_file import load_site

ROOT = Path(__file__).parents[1]
PAGES = ["README.md", *sorted(f"docs/{p.name}" for p in (ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.DOTALL | re.MULTILINE)
MARK = re.compile(r"<!--\s*(not-run|slow)\s*:?\s*(.*?)\s*-->\s*$")
COMMAND = re.compile(r"^(?:\$ |(?:[A-Z_]+=\S*\s+)*(?:onsite|python3?|pip|pytest|sudo|export|roscore)\b)")
TIMEOUT = 240.0
SHELL = 'set -euo pipefail\nonsite() { "$ONSITE_PYTHON" -m onsite "$@"; }\n'


@dataclass(frozen=True)
class Example:
    """One code block: its page and line, kind (python, bash, console), code, mark and reason."""

    page: str
    line: int
    kind: str
    code: str
    mark: str = ""
    reason: str = ""

    def __str__(self) -> str:
        return f"{self.page}:{self.line}"


def _kind(lang: str, code: str) -> str | None:
    """python, bash, console, scenario or site for an example; None for other data or plain output."""
    if lang in ("python", "bash"):
        return lang
    if lang == "yaml":
        try:
            data = yaml.safe_load(code)
        except yaml.YAMLError:
            return None  # a fragment with "..." in it
        if not isinstance(data, dict) or not {"zones", "robots"} <= set(data):
            return None
        return "scenario" if "objects" in data else "site" if "labels" in data else None
    if lang in ("console", "text") and re.search(r"^\$ onsite\b", code, re.MULTILINE):
        return "console"
    return None


def examples(page: str) -> list[Example]:
    """The page's examples in order, each with the mark on the line before its fence."""
    text = (ROOT / page).read_text(encoding="utf-8")
    out = []
    for m in FENCE.finditer(text):
        kind = _kind(m.group(1), m.group(2))
        if kind is None:
            continue
        before = text[: max(m.start() - 1, 0)].rsplit("\n", 1)[-1]  # the line right before
        mark = MARK.search(before)
        out.append(Example(page, text[: m.start()].count("\n") + 1, kind, m.group(2),
                           *(mark.groups() if mark else ("", ""))))
    return out


def indented_commands(page: str) -> list[int]:
    """Lines where an indented (unfenced) code block holding a command starts: no test sees it."""
    text = FENCE.sub(lambda m: "\n" * m.group(0).count("\n"), (ROOT / page).read_text(encoding="utf-8"))
    found: list[int] = []
    start, previous = 0, ""
    for n, line in enumerate(text.split("\n"), 1):
        if line.startswith("    ") and (start or not previous.strip()):  # a block follows a blank line
            start = start or n
            if COMMAND.match(line.strip()) and start not in found:
                found.append(start)
        elif line.strip():
            start = 0
        previous = line
    return found


def _env() -> dict[str, str]:
    src = str(ROOT / "src")
    path = os.pathsep.join(p for p in (src, os.environ.get("PYTHONPATH", "")) if p)
    return {**os.environ, "PYTHONPATH": path, "ONSITE_PYTHON": sys.executable}


def _run(args: list[str], folder: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(args, cwd=folder, env=_env(), capture_output=True, text=True,
                          timeout=TIMEOUT)


def _check(ex: Example, done: subprocess.CompletedProcess[str], code: int = 0) -> None:
    assert done.returncode == code, (f"{ex}: exit {done.returncode}, expected {code}\n"
                                     f"{done.stdout[-2000:]}\n{done.stderr[-3000:]}")


def sessions(code: str) -> list[tuple[str, list[str]]]:
    """A console block's commands (``$ ...``), each with the output lines shown after it."""
    out: list[tuple[str, list[str]]] = []
    for line in code.splitlines():
        if line.startswith("$ "):
            out.append((line[2:], []))
        elif out:
            out[-1][1].append(line)
    return out


def run_example(ex: Example, folder: Path) -> None:
    """Run one example in ``folder``; fail with its page, line and output if it does not work."""
    if ex.kind == "python":
        script = folder / f"example_{ex.line}.py"
        script.write_text(ex.code, encoding="utf-8")
        _check(ex, _run([sys.executable, script.name], folder))
    elif ex.kind == "scenario":
        path = folder / f"scenario_{ex.line}.yaml"
        path.write_text(ex.code, encoding="utf-8")
        load_scenario(path)
    elif ex.kind == "site":
        path = folder / f"site_{ex.line}.yaml"
        path.write_text(ex.code, encoding="utf-8")
        load_site(path)
    elif ex.kind == "bash":
        _check(ex, _run(["bash", "-c", SHELL + ex.code], folder))
    else:
        for command, shown in sessions(ex.code):
            check_as_shown(ex, shown, _run(["bash", "-c", SHELL + command], folder))


def check_as_shown(ex: Example, shown: list[str], done: subprocess.CompletedProcess[str]) -> None:
    """A command ran as its page shows: exit 0, exit 1 for a run shown not to succeed, or exit 2
    with the ``error:`` line shown."""
    error = shown[0] if shown and shown[0].startswith("error: ") else None
    unfinished = any(s.startswith("Result: ") and not s.startswith("Result: success") for s in shown)
    _check(ex, done, 2 if error else 1 if unfinished else 0)
    assert error is None or error in done.stderr, f"{ex}: shown {error!r}, printed {done.stderr!r}"


def _run_page(page: str, tmp_path: Path, slow: bool) -> int:
    """Run the page's examples in order (with ``slow``, the slow ones too); how many ran."""
    ran = 0
    for ex in examples(page):
        if ex.mark == "not-run" or (ex.mark == "slow" and not slow):
            continue
        run_example(ex, tmp_path)
        ran += 1
    return ran


def test_the_pages_have_examples_and_every_mark_says_why() -> None:
    found = [ex for page in PAGES for ex in examples(page)]
    assert len(found) >= 20
    assert {ex.kind for ex in found} == {"python", "bash", "console", "scenario", "site"}
    for ex in found:
        assert not ex.mark or ex.reason, f"{ex}: say why after '{ex.mark}:'"


def test_a_mark_is_the_line_right_before_its_block(tmp_path: Path) -> None:
    page = tmp_path / "page.md"
    page.write_text("<!-- not-run: needs a server -->\n```bash\nserve\n```\n\n"
                    "<!-- slow: the embedded model -->\n\n```python\nx = 1\n```\n"
                    "```text\n$ onsite models\n```\n```json\n{}\n```\n")
    got = examples(str(page))  # an absolute path: ROOT / path is the path
    assert [(e.kind, e.mark, e.reason) for e in got] == [
        ("bash", "not-run", "needs a server"), ("python", "", ""), ("console", "", "")]


def test_a_console_error_is_checked_as_shown() -> None:
    ex = Example("page.md", 1, "console", "$ onsite run x --model gpt4\nerror: unknown model")
    ((command, shown),) = sessions(ex.code)
    assert command == "onsite run x --model gpt4" and shown == ["error: unknown model"]
    printed = subprocess.CompletedProcess([], 2, "", "error: unknown model 'gpt4'\n")
    check_as_shown(ex, shown, printed)
    for wrong in (subprocess.CompletedProcess([], 0, "", printed.stderr),
                  subprocess.CompletedProcess([], 2, "", "error: something else\n")):
        with pytest.raises(AssertionError):
            check_as_shown(ex, shown, wrong)
    check_as_shown(ex, [], subprocess.CompletedProcess([], 0, "", ""))  # no error shown: exit 0
    incomplete = ["Result: incomplete; delivered nothing"]
    check_as_shown(ex, incomplete, subprocess.CompletedProcess([], 1, "", ""))
    with pytest.raises(AssertionError):
        check_as_shown(ex, incomplete, subprocess.CompletedProcess([], 0, "", ""))


def test_an_indented_command_block_is_found(tmp_path: Path) -> None:
    page = tmp_path / "page.md"
    page.write_text("Run it:\n\n    onsite run x\n\nor\n\n    OPENAI_API_KEY=k onsite bench exp1\n"
                    "\n    # a comment\n    python benchmarks/fleet.py\n\nA tree:\n\n    src/  the code\n"
                    "\n```bash\n    onsite fenced\n```\nA paragraph\n    onsite wrapped in it\n")
    assert indented_commands(str(page)) == [3, 7]  # line 9 is in the block of line 7


@pytest.mark.parametrize("page", PAGES)
def test_no_command_is_in_an_indented_block(page: str) -> None:
    lines = indented_commands(page)
    assert not lines, "".join(
        f"\n{page}:{n}: a command in an indented code block is never run; fence it (```bash), "
        "marked <!-- not-run: reason --> or <!-- slow: reason --> if it cannot run here" for n in lines)


SLOW_PAGES = [p for p in PAGES if any(e.mark == "slow" for e in examples(p))]


@pytest.mark.parametrize("page", PAGES)
def test_the_fast_examples_of_each_page_run(page: str, tmp_path: Path,
                                            request: pytest.FixtureRequest) -> None:
    """Without the embedded model; a page with slow examples only when the slow tests are
    deselected (``-m "not slow"``), as ``test_every_example_of_each_page_runs`` runs it whole."""
    if page in SLOW_PAGES and "not slow" not in str(request.config.getoption("markexpr") or ""):
        pytest.skip("run whole, with the embedded model, by test_every_example_of_each_page_runs")
    _run_page(page, tmp_path, slow=False)


@pytest.mark.slow
@pytest.mark.parametrize("page", SLOW_PAGES)
def test_every_example_of_each_page_runs(page: str, tmp_path: Path) -> None:
    assert _run_page(page, tmp_path, slow=True) > 0
