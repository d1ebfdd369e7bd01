"""``fleet up``'s knowledge for each robot process: its own part, never the others'.

``--knowledge`` is given once or more:

- a set (``learned``, ``learned:N``, ``paper_tables``): every robot process derives its own
  part (learns from its own visits, or takes its own table);
- a knowledge file or folder holding several robots: split here, each robot's part written to
  ``FOLDER/ROBOT.json`` in the fleet's folder and that file alone given to its robot;
- ``ROBOT=FILE`` (repeatable): that robot's own file, which must hold its knowledge alone (a
  file holding another robot's knowledge is refused).

Robots that no ``ROBOT=FILE`` names take the one plain value (default: the default set).
Everything is checked before any process starts; each problem is one UsageError line.
"""

from __future__ import annotations

from pathlib import Path

from onsite.errors import UsageError
from onsite.knowledge import KnowledgeSet, file_stem, load_knowledge_path, save_knowledge

SETS = ("learned", "paper_tables")
"""The knowledge sets a robot process derives its own part of (``learned:N`` too)."""


def is_set(spec: str) -> bool:
    """Whether ``spec`` names a set (each robot derives its part) rather than a file or folder."""
    return spec.partition(":")[0] in SETS and not Path(spec).exists()


def split_specs(specs: list[str], robots: list[str], default: str) -> tuple[str, dict[str, Path]]:
    """The plain value (``default`` when none) and each ``ROBOT=FILE``; unknown robots, a
    robot named twice or two plain values are refused."""
    plain = [s for s in specs if not _own(s)]
    if len(plain) > 1:
        raise UsageError(f"{', '.join(plain)}: give one knowledge set, file or folder, and "
                         "ROBOT=FILE for robots with their own file", param="knowledge")
    own: dict[str, Path] = {}
    for spec in specs:
        if _own(spec):
            robot, _, file = spec.partition("=")
            if robot not in robots:
                raise UsageError(f"{spec}: {robot} is not a robot of this fleet (it has "
                                 f"{', '.join(robots)})", param="knowledge")
            if robot in own:
                raise UsageError(f"{spec}: {robot} is given its own file twice", param="knowledge")
            own[robot] = Path(file)
    return (plain[0] if plain else default), own


def _own(spec: str) -> bool:
    """``ROBOT=FILE`` (a set or path without ``=`` is the plain value)."""
    head, sep, _ = spec.partition("=")
    return bool(sep) and bool(head) and "/" not in head and not Path(spec).exists()


def own_file(robot: str, path: Path) -> Path:
    """``path`` checked to hold ``robot``'s knowledge and no other robot's."""
    if not path.exists():
        raise UsageError(f"{robot}={path}: no such knowledge file", param="knowledge")
    held = load_knowledge_path(path)
    others = sorted(set(held) - {robot})
    if others:
        raise UsageError(f"{robot}={path}: holds the knowledge of {', '.join(others)}; a robot's "
                         f"own file holds its part alone", param="knowledge")
    return path


def split_knowledge(path: Path, robots: list[str], folder: Path) -> dict[str, Path]:
    """Each robot's part of the knowledge file or folder ``path``, written to its own file in
    ``folder``; a robot without an entry is refused."""
    held: KnowledgeSet = load_knowledge_path(path)
    missing = [r for r in robots if r not in held]
    if missing:
        raise UsageError(f"knowledge {path} has no entry for {', '.join(missing)} (it holds: "
                         f"{', '.join(held) or 'none'}); give it as ROBOT=FILE", param="knowledge")
    save_knowledge({r: held[r] for r in robots}, folder)
    return {r: folder / f"{file_stem(r)}.json" for r in robots}


def knowledge_parts(specs: list[str], robots: list[str], folder: Path,
                    default: str) -> dict[str, str]:
    """Each robot's ``--knowledge`` value for its own process: a set, or a file of its own."""
    plain, own = split_specs(specs, robots, default)
    rest = [r for r in robots if r not in own]
    out = {r: str(own_file(r, p)) for r, p in own.items()}
    if rest and is_set(plain):
        out.update({r: plain for r in rest})
    elif rest:
        if not Path(plain).exists():
            raise UsageError(f"unknown knowledge {plain!r}: use learned, learned:VISITS, "
                             "paper_tables, a knowledge JSON file or folder, or ROBOT=FILE",
                             param="knowledge")
        out.update({r: str(p) for r, p in split_knowledge(Path(plain), rest, folder).items()})
    return {r: out[r] for r in robots}
