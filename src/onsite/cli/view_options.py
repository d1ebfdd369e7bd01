"""The options that make a run's views: --record, --html, --record-object, --map
(``ExportChoice``) and --foxglove, --foxglove-port, --foxglove-wait (``LiveChoice``)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from onsite.cli.groups import MAX_SECONDS, OptionGroup, number_option
from onsite.errors import UsageError

if TYPE_CHECKING:
    from onsite.knowledge import KnowledgeSet
    from onsite.occupancy import OccupancyMap
    from onsite.site import Site

RecordOption = Annotated[
    Path | None,
    typer.Option("--record", help="Write an MCAP recording of the run (open it in Foxglove).",
                 dir_okay=False, show_default=False),
]
HtmlOption = Annotated[
    Path | None,
    typer.Option("--html", help="Write a one-file HTML replay page of the run.", dir_okay=False,
                 show_default=False),
]
ObjectOption = Annotated[
    str | None,
    typer.Option("--record-object", help="Object whose presence the knowledge heat layers show;"
                 " default the first subtask's.", show_default=False),
]
MapOption = Annotated[
    Path | None,
    typer.Option("--map", metavar="FILE", dir_okay=False, show_default=False,
                 help="The robots' map (map_server's YAML with its PGM or PNG): the replay page, "
                      "the recording and the live view draw it under the rooms."),
]
FoxgloveFlag = Annotated[
    bool, typer.Option("--foxglove", help="Serve the run to Foxglove over its WebSocket protocol on "
                       "127.0.0.1: a fleet run live as each step ends, any other run played in real time.")
]
FoxglovePortOpt = Annotated[
    int | None, typer.Option("--foxglove-port", min=0, max=65535, metavar="PORT", show_default=False,
                             help="With --foxglove: the port (default 8765, Foxglove's; 0 picks a free one).")
]
FoxgloveWaitOpt = Annotated[
    float | None, number_option("--foxglove-wait", low=0, high=MAX_SECONDS, metavar="SECONDS",
                                show_default=False,
                               help="With --foxglove: wait up to this long for a client to subscribe before "
                               "a run plays (default 600) or a fleet's robots start (default 0).")
]
DEFAULT_FOXGLOVE_PORT = 8765


@dataclass(frozen=True)
class ExportChoice(OptionGroup):
    """The files to make of a run: an MCAP recording, an HTML replay page, and the object shown."""

    record: RecordOption = None
    html: HtmlOption = None
    record_object: ObjectOption = None
    map: MapOption = None

    @property
    def wanted(self) -> bool:
        """Whether any file is asked for."""
        return self.record is not None or self.html is not None

    def check(self, site: Site, knowledge: KnowledgeSet | None = None) -> None:
        """Fail early: an output that is a symbolic link, a recording without the viz extra, a
        --record-object that names no object the site or the knowledge has, or a --map that is
        not a map."""
        from onsite.files import refuse_link

        for path, param in ((self.record, "record"), (self.html, "html")):
            if path is not None and path.is_symlink():
                refuse_link(path, param)
        if self.record is not None:
            from onsite.extras import require

            require("foxglove", "viz", "a Foxglove recording")
        obj = self.record_object
        known = set(site.labels) | {o for k in (knowledge or {}).values() for o in k.objects}
        if obj is not None and known and obj not in known:
            raise UsageError(f"unknown object {obj!r}; use one of {', '.join(sorted(known))}",
                             param="record_object")
        self.grid()

    def grid(self) -> OccupancyMap | None:
        """The map --map names, read once (None without it)."""
        return None if self.map is None else _read_map(self.map)


@lru_cache(maxsize=1)
def _read_map(path: Path) -> OccupancyMap:
    from onsite.occupancy import load_map

    return load_map(path)


@dataclass(frozen=True)
class LiveOptions:
    """Where to serve the live view, and how long to wait for a client (None: the default)."""

    port: int = DEFAULT_FOXGLOVE_PORT
    wait: float | None = None


@dataclass(frozen=True)
class LiveChoice(OptionGroup):
    """The live view asked for: --foxglove, with its port and wait."""

    foxglove: FoxgloveFlag = False
    foxglove_port: FoxglovePortOpt = None
    foxglove_wait: FoxgloveWaitOpt = None

    def options(self) -> LiveOptions | None:
        """The live view's options (None without --foxglove); its options need it."""
        if not self.foxglove:
            if self.foxglove_port is not None or self.foxglove_wait is not None:
                raise UsageError("--foxglove-port and --foxglove-wait go with --foxglove; add it")
            return None
        from onsite.extras import require

        require("foxglove", "viz", "a live Foxglove view")
        port = DEFAULT_FOXGLOVE_PORT if self.foxglove_port is None else self.foxglove_port
        return LiveOptions(port, self.foxglove_wait)
