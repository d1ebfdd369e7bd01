"""Where a run delivers what it finds: each zone's delivery (gather) place.

A scenario or a site file names one per zone. Robots defined by their own knowledge name none:
the run does (``RunSpec.deliver_to``), or the request does ("... to the office"), matched
against the places the robots were taught. A zone that still has none is refused in one line.
"""

from __future__ import annotations

import re

from onsite.errors import UsageError
from onsite.site import Site

_THE = r"(?:the\s+|my\s+|our\s+)?"
ASKED = (rf"\b(?:to|into|onto)\s+{_THE}", rf"\b(?:put|place|leave|drop|set)\b.*\b(?:in|on|at)\s+{_THE}")
"""What comes before a place a request brings things to: "to the office", "put it in the
kitchen" (not "find an apple in the office", which says where to look)."""


def delivery_site(site: Site, instruction: str, deliver_to: str | None = None) -> Site:
    """``site`` with a delivery place for each zone that has none: ``deliver_to`` (a place name
    or word) where the zone holds it, else a place the instruction brings things to. A zone
    with one (a scenario's or a site file's) keeps it; a zone still without one, or a
    ``deliver_to`` no zone needs, is a usage error."""
    if deliver_to is not None and all(z.gather for z in site.zones.values()):
        raise UsageError(f"the site names every area's delivery place already; a place to deliver "
                         f"to ({deliver_to!r}) is for robots that know none", param="deliver_to")
    place = deliver_to if deliver_to is not None else _asked_place(site, instruction)
    if place is None:
        _check_every_zone_delivers(site)
        return site
    rooms = _rooms_named(site, place)
    if not rooms:
        known = ", ".join(sorted(site.rooms)) or "none"
        raise UsageError(f"no robot knows a place {place!r} to deliver to (places: {known})",
                         param="deliver_to")
    zones = {}
    for zone in site.zones.values():
        here = [r for r in zone.rooms if r in rooms]
        zones[zone.id] = zone.model_copy(update={"gather": here[0]}) if here and not zone.gather else zone
    out = site.model_copy(update={"zones": zones})
    _check_every_zone_delivers(out, place)
    return out


def _rooms_named(site: Site, place: str) -> set[str]:
    """The rooms whose id or one of whose words is ``place`` (case and spacing aside)."""
    want = _norm(place)
    return {r.id for r in site.rooms.values() if want in {_norm(w) for w in [r.id, *r.words]}}


def _asked_place(site: Site, instruction: str) -> str | None:
    """A place of a zone with no delivery place that the instruction brings things to."""
    if all(z.gather for z in site.zones.values()):
        return None
    text = _norm(instruction)
    candidates = {w for z in site.zones.values() if not z.gather for r in z.rooms
                  for w in [r, *site.rooms[r].words]}
    for word in sorted(candidates, key=len, reverse=True):  # "living room" before "room"
        if any(re.search(rf"{before}{re.escape(_norm(word))}\b", text) for before in ASKED):
            return word
    return None


def _check_every_zone_delivers(site: Site, place: str | None = None) -> None:
    """Refuse a run in which some zone's robots would have nowhere to deliver."""
    lacking = [z.id for z in site.zones.values() if not z.gather]
    if not lacking:
        return
    robots = sorted(r.id for r in site.robots.values() if r.zone in lacking)
    if place is not None:
        raise UsageError(f"{', '.join(robots)}: no place {place!r} in their area to deliver to; "
                         "name a place every robot knows, or give a site file with each area's "
                         "delivery place", param="deliver_to")
    raise UsageError(f"where should {', '.join(robots)} bring what they find? name a place to "
                     "deliver to (deliver_to), or say it in the request ('... to the office')",
                     param="deliver_to")


def _norm(text: str) -> str:
    """Lower case, underscores and runs of spaces as one space."""
    return re.sub(r"[\s_]+", " ", text.casefold()).strip()
