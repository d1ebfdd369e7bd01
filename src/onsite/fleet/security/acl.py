"""The router's access-control rules for a secure fleet: each certificate name, its own keys.

Zenoh enforces them at the router, on the common name of each client's certificate
(mutual TLS); anything no rule allows is dropped (``default_permission: deny``):

- robot ``ID`` (``robot-ID``) may declare queryables and liveliness tokens, subscribe, publish
  and reply under ``onsite/<fleet>/robot/ID/**`` only, and act on the simulated world; it is
  told of the coordinator's subscription to every robot's ``events`` (a wildcard, so not under
  its own keys): without it, Zenoh drops its heartbeats at the source, nobody wanting them;
- the coordinator may query every robot, cancel their calls, and ask the world's state or
  reset it; it hears everything under ``onsite/<fleet>/**``;
- the world may serve ``onsite/<fleet>/world/**`` only; routers of the fleet pass everything.
"""

from __future__ import annotations

from onsite.core.documents import JsonObject
from onsite.fleet.security.keys import robot_name
from onsite.fleet.wire.protocol import fleet_key, robot_key, world_key

ALL = ["put", "delete", "declare_subscriber", "query", "reply", "declare_queryable",
       "liveliness_token", "declare_liveliness_subscriber", "liveliness_query"]
"""Every message kind Zenoh's ACL knows."""
SERVE = ["declare_queryable", "reply", "liveliness_token", "declare_subscriber",
         "declare_liveliness_subscriber", "liveliness_query", "put", "delete"]
"""What a process serving its own keys sends (all but querying)."""
WATCH = ["declare_subscriber", "declare_liveliness_subscriber", "liveliness_query"]


def _rule(rule_id: str, flow: str, messages: list[str], keys: list[str]) -> JsonObject:
    return {"id": rule_id, "permission": "allow", "flows": [flow], "messages": messages,
            "key_exprs": keys}


def robot_rules(fleet: str, robot: str) -> list[JsonObject]:
    """Robot ``robot``: its own keys, the world's acts; queries of any robot may reach it
    (Zenoh routes them to its own queryables only, which are under its keys)."""
    own, done = robot_key(fleet, robot, "**"), world_key(fleet, "done")
    acts, me = [world_key(fleet, "act"), world_key(fleet, "join")], robot_name(robot)
    return [_rule(f"{me}-serves", "ingress", SERVE, [own]),
            _rule(f"{me}-acts", "ingress", ["query"], acts),
            _rule(f"{me}-completes", "ingress", ["put"], [done]),
            _rule(f"{me}-hears", "egress", ALL, [own]),
            _rule(f"{me}-is-asked", "egress", ["query"], [fleet_key(fleet, "robot/**")]),
            _rule(f"{me}-is-heard", "egress", ["declare_subscriber"],
                  [robot_key(fleet, "*", "events")]),
            _rule(f"{me}-world-answers", "egress", ["reply", "declare_queryable",
                                                       "declare_subscriber"], [*acts, done])]


def coordinator_rules(fleet: str) -> list[JsonObject]:
    """The coordinator (the fleet's owner): calls and cancels robots, asks or resets the world."""
    calls = [robot_key(fleet, "*", "*"), world_key(fleet, "state"), world_key(fleet, "reset")]
    cancels = [robot_key(fleet, "*", "cancel"), robot_key(fleet, "*", "fence")]
    return [_rule("coordinator-calls", "ingress", ["query"], calls),
            _rule("coordinator-cancels", "ingress", ["put"], cancels),
            _rule("coordinator-watches", "ingress", WATCH, [fleet_key(fleet)]),
            _rule("coordinator-hears", "egress", ALL, [fleet_key(fleet)])]


def world_rules(fleet: str) -> list[JsonObject]:
    """The simulated world: serves its own keys only."""
    world = world_key(fleet, "**")
    return [_rule("world-serves", "ingress", SERVE, [world]),
            _rule("world-hears", "egress", ALL, [world])]


def router_rules(fleet: str) -> list[JsonObject]:
    """Another router of the fleet (a mesh): it filtered its own clients already."""
    every = [fleet_key(fleet)]
    return [_rule("router-in", "ingress", ALL, every), _rule("router-out", "egress", ALL, every)]


def access_control(fleet: str, robots: list[str]) -> JsonObject:
    """Zenoh's ``access_control`` section: one subject per certificate name, deny by default."""
    grants: dict[str, list[JsonObject]] = {
        "coordinator": coordinator_rules(fleet), "world": world_rules(fleet),
        "router": router_rules(fleet)}
    grants.update({robot_name(r): robot_rules(fleet, r) for r in robots})
    return {
        "enabled": True,
        "default_permission": "deny",
        "rules": [rule for rules in grants.values() for rule in rules],
        "subjects": [{"id": name, "cert_common_names": [name]} for name in grants],
        "policies": [{"id": f"{name}-policy", "subjects": [name], "rules": [r["id"] for r in rules]}
                     for name, rules in grants.items()],
    }
