"""Finding a fleet started on this machine: its state file says where its router is, whether
it is secure (its keys), how its processes are linked and which robots it started."""

from __future__ import annotations

from pathlib import Path

from onsite.fleet.manage.launcher import coordinator_config
from onsite.fleet.manage.state_file import read_state
from onsite.fleet.wire.session import DEFAULT_ENDPOINT, Endpoints, split_endpoints


def local_endpoints(fleet: str, connect: list[str] | None = None, config: Path | None = None,
                    linked: bool = True) -> tuple[Endpoints, list[str] | None]:
    """Where fleet ``fleet`` is and which robots it started: the endpoints or config given (its
    members then unknown), else what its state file on this machine says, else the default;
    ``linked`` False reaches a directly linked fleet through its router (a one-off query)."""
    if connect or config is not None:
        given = split_endpoints(connect)
        return Endpoints(connect=given or (() if config else (DEFAULT_ENDPOINT,)),
                         config_file=config), None
    state = read_state(fleet)
    if state is None:
        return Endpoints(connect=(DEFAULT_ENDPOINT,)), None
    if state.keys:
        return Endpoints(config_file=coordinator_config(Path(state.keys))), state.robots
    links = state.links if linked else "hub"
    return Endpoints(connect=state.endpoints or (DEFAULT_ENDPOINT,), links=links), state.robots


def local_links(fleet: str) -> str:
    """How the processes of a fleet started here are linked (``hub`` when it is not found)."""
    state = read_state(fleet)
    return state.links if state is not None else "hub"
