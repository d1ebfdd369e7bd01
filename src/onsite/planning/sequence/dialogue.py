"""The paper's sequential action planning: the model proposes one skill call per turn, and each
outcome ("succeeded", or "failed" with its reason) is the next user turn of the dialogue.

The model chooses among the calls whose preconditions hold (its affordances, as in SayCan):
a model that can score picks the most likely of them as its next turn; any other model
generates one, constrained to them by a JSON schema.
a proposal outside them, the robot's skills, places or subtask object is told to the model
once, then the grounded policy takes that step. Steps per subtask are bounded.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

from onsite.context import RobotView
from onsite.core.skills import Outcome, Skill, SkillCall
from onsite.language import ChatModel, ModelError
from onsite.language.types import Message
from onsite.planning.events import Events, GroundedStep, ScoringFailed
from onsite.planning.llm_io import ask_validated, failure_of
from onsite.planning.search import search_order
from onsite.planning.sequence.grounded import Job, Retries, SubtaskQueue, SubtaskResult, SubtaskStatus
from onsite.planning.types import Subtask
from onsite.prompts import Tables, plan_messages

_CALL = re.compile(r"^\s*([a-z_]+)\s*\(\s*([^()]*?)\s*\)\s*$")


@dataclass
class Progress(Job):
    """What is known about the current subtask, whoever proposed the calls."""

    here: str = ""
    detected: bool = False
    searched: list[str] = field(default_factory=list)
    failures: int = 0
    steps: int = 0


def grounded_step(view: RobotView, p: Progress) -> SkillCall | None:
    """The knowledge-grounded next call for the progress so far; None if nothing is left."""
    obj = p.subtask.object
    if p.carrying:
        if p.here == view.gather:
            return SkillCall(skill=Skill.PLACE, argument=view.gather)
        return view.navigation(view.gather)
    if p.detected:
        return SkillCall(skill=Skill.PICK, argument=obj)
    left = [pl for pl in search_order(view, obj, p.here) if pl not in p.searched]
    if not left:
        return None
    if left[0] == p.here:
        return SkillCall(skill=Skill.OBJECT_DETECTION, argument=obj)
    return view.navigation(left[0])


def located(view: RobotView, call: SkillCall) -> SkillCall:
    """A navigation call with its target pose (a proposal names only the place)."""
    if call.skill is Skill.NAVIGATION and call.pose is None:
        return view.navigation(call.argument)
    return call


def valid_calls(view: RobotView, p: Progress) -> list[str]:
    """The calls whose preconditions hold now, in dialogue form (the robot's affordances):
    navigation to any other of its places; detection where it has not already failed;
    pick after a detection; place only at the gather room while carrying."""
    obj = p.subtask.object
    places = dict.fromkeys([*view.places, view.gather])
    calls = [f"{Skill.NAVIGATION.value} ({pl})" for pl in places if pl != p.here]
    if p.carrying and p.here == view.gather:
        calls.append(f"{Skill.PLACE.value} ({view.gather})")
    elif p.detected:
        calls.append(f"{Skill.PICK.value} ({obj})")
    elif not p.carrying and p.here not in p.searched:
        calls.append(f"{Skill.OBJECT_DETECTION.value} ({obj})")
    return [c for c in calls if Skill(c.split(" ")[0]) in view.skills]


def parse_call(text: str, allowed: list[str]) -> tuple[SkillCall | None, str | None]:
    """A proposal checked against the allowed calls; else the problem to tell the model."""
    m = _CALL.match(text)
    if m is None or m.group(1) not in Skill.__members__.values():
        return None, f"{text!r} is not a skill call; use one of: {', '.join(allowed)}"
    if f"{m.group(1)} ({m.group(2)})" not in allowed:
        return None, f"{text!r} is not allowed here; use one of: {', '.join(allowed)}"
    return SkillCall(skill=Skill(m.group(1)), argument=m.group(2)), None


@dataclass
class DialogueSequencer(SubtaskQueue):
    """One robot's step-by-step planner driven by a language model (the ``paper`` planner)."""

    view: RobotView
    model: ChatModel
    events: Events
    tables: Tables = "lean"
    max_steps: int = 16
    retries: Retries = field(default_factory=Retries)
    _queue: list[Subtask] = field(default_factory=list)
    _job: Progress | None = None
    _dialogue: list[Message] = field(default_factory=list)
    _done: list[SubtaskResult] = field(default_factory=list)
    _here: str = ""

    def next_call(self) -> SkillCall | None:
        """Ask the model for the next call; validated; the grounded step if it fails twice."""
        while (p := self._current()) is not None:
            fallback = grounded_step(self.view, p)
            if fallback is None or p.steps >= self.max_steps:
                why = "step budget exhausted" if fallback else "not found in any place"
                self._finish(SubtaskStatus.FAILED, f"{p.subtask.object} {why}")
                continue
            return located(self.view, self._propose(p) or self._fallback(fallback))
        return None

    def observe(self, call: SkillCall, outcome: Outcome) -> None:
        """Record the turn and update progress from the outcome."""
        p = self._job
        if p is None:
            return
        p.steps += 1
        self._dialogue += [{"role": "assistant", "content": str(call)},
                           {"role": "user", "content": outcome.feedback()}]
        self._update(p, call, outcome)
        if call.skill is Skill.PLACE and outcome.ok:
            self._finish(SubtaskStatus.DELIVERED, None)

    def _current(self) -> Progress | None:
        if self._job is None and self._queue:
            st = self._queue.pop(0)
            self._job = Progress(subtask=st, result=self._result(st),
                                 here=self._here or self.view.start)
            self._dialogue = plan_messages(self.view, st, self.tables)
        return self._job

    def _propose(self, p: Progress) -> SkillCall | None:
        allowed = valid_calls(self.view, p)
        if self.model.can_score:
            try:
                return self._score_calls(allowed)
            except ModelError as err:
                self.events.append(ScoringFailed(stage="plan", failure=failure_of(err), problem=str(err)))
        schema = {"type": "object", "properties": {"call": {"enum": allowed}}, "required": ["call"]}

        def validate(data: Any) -> tuple[SkillCall | None, str | None]:
            text = data.get("call") if isinstance(data, dict) else data
            return parse_call(str(text), allowed)

        return ask_validated(self.model, self._dialogue, schema, validate, stage="plan",
                             events=self.events, max_tokens=40)

    def _score_calls(self, allowed: list[str]) -> SkillCall | None:
        """SayCan-style: the allowed call the model finds most likely as its next turn, the
        skill first (so long arguments do not bias it), then the argument."""
        skills = list(dict.fromkeys(c.split(" (")[0] for c in allowed))
        skill = self._most_likely([f"{k} (" for k in skills])[: -len(" (")]
        options = [c for c in allowed if c.startswith(f"{skill} (")]
        return parse_call(self._most_likely(options), allowed)[0]

    def _most_likely(self, options: list[str]) -> str:
        if len(options) == 1:
            return options[0]
        scores = self.model.score(self._dialogue, options)
        return options[max(range(len(options)), key=lambda i: scores[i])]

    def _fallback(self, call: SkillCall) -> SkillCall:
        self.events.append(GroundedStep(robot=self.robot, call=str(call)))
        return call

    def _update(self, p: Progress, call: SkillCall, outcome: Outcome) -> None:
        p.failures = 0 if outcome.ok else p.failures + 1
        if call.skill is Skill.NAVIGATION and outcome.ok:
            p.here, p.detected, self._here = call.argument, False, call.argument
            if not p.carrying:
                p.result.places_tried.append(call.argument)
        elif call.skill is Skill.OBJECT_DETECTION:
            p.detected = outcome.ok
        elif call.skill is Skill.PICK and outcome.ok:
            p.carrying, p.detected = True, False
        elif call.skill is Skill.PLACE and outcome.ok and p.carrying:
            p.carrying = False
        if p.failures > self.retries.limit(call.skill) and not p.carrying:
            target = call.argument if call.skill is Skill.NAVIGATION else p.here
            p.searched.append(target)
            p.failures, p.detected = 0, False
