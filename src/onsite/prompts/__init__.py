"""The paper's prompts as template files, rendered from the planners' view of the robots.

``lean`` tables (the default) list only the rows of the objects being allocated; ``full``
tables list every object each robot has seen, as in the paper.
"""

from __future__ import annotations

from typing import Literal

from jinja2 import Environment, PackageLoader, StrictUndefined

from onsite.context import PlanningContext, RobotView
from onsite.core.tasks import Subtask
from onsite.language.types import Message

Tables = Literal["lean", "full"]
_ENV = Environment(loader=PackageLoader("onsite", "prompts"), undefined=StrictUndefined,
                   keep_trailing_newline=True, trim_blocks=False)


def render(name: str, **values: object) -> str:
    """Render one template file (``name`` without ``.j2``)."""
    return _ENV.get_template(f"{name}.j2").render(**values).strip() + "\n"


def _row(view: RobotView, obj: str) -> list[str]:
    presence = view.knowledge.objects[obj].presence
    return [f"{presence.get(p, 0.0):.3f}" for p in view.places]


def probability_rows(view: RobotView, objects: list[str] | None) -> list[tuple[str, list[str]]]:
    """The robot's "List of probabilities that an object exists" (all rows, or these objects')."""
    seen = view.knowledge.objects
    wanted = list(seen) if objects is None else [o for o in objects if o in seen]
    return [(o, _row(view, o)) for o in wanted]


def vocabulary(view: RobotView) -> str:
    """Prompt 1: the place vocabulary of one robot's area."""
    places = [{"name": p.name, "words": list(p.words)[:5]} for p in view.knowledge.places]
    return render("place_vocabulary", robot=view.id, start=view.start, places=places)


def decompose_messages(instruction: str, ctx: PlanningContext) -> list[Message]:
    """The decomposition prompt (skills, known objects, few-shot examples) and the task."""
    system = render("decompose", labels=ctx.labels)
    return [{"role": "system", "content": system},
            {"role": "user", "content": f"Task Description: {instruction}"}]


def _subtask_lines(subtasks: list[Subtask]) -> str:
    return "\n".join(f"{st.id}: {st.description} (object: {st.object})" for st in subtasks)


def allocate_messages(subtasks: list[Subtask], ctx: PlanningContext,
                      tables: Tables = "lean") -> list[Message]:
    """The allocation prompt with every robot's probability list, and the subtasks."""
    objects = None if tables == "full" else [st.object for st in subtasks]
    robots = [{"id": v.id, "places": v.places, "rows": probability_rows(v, objects)}
              for v in ctx.active().values()]
    labels = ctx.labels if tables == "full" else {st.object: ctx.labels.get(st.object, [])
                                                  for st in subtasks}
    system = render("allocate", labels=labels, robots=robots)
    return [{"role": "system", "content": system},
            {"role": "user", "content": f"Subtasks:\n{_subtask_lines(subtasks)}"}]


def commonsense_messages(subtasks: list[Subtask], ctx: PlanningContext) -> list[Message]:
    """The commonsense baseline's prompt: places and vocabularies, no object probabilities."""
    system = render("commonsense", vocabularies=[vocabulary(v) for v in ctx.active().values()])
    return [{"role": "system", "content": system},
            {"role": "user", "content": f"Subtasks:\n{_subtask_lines(subtasks)}"}]


def plan_system(view: RobotView, objects: list[str], tables: Tables = "lean") -> str:
    """Prompts 3 and 4: behaviours, this robot's knowledge and the example dialogue."""
    rows = probability_rows(view, None if tables == "full" else objects)
    return render("plan", robot=view.id, gather=view.gather, vocabulary=vocabulary(view),
                  places=view.places, rows=rows)


def plan_first_turn(subtask: Subtask, gather: str) -> str:
    """The user turn that opens a robot's dialogue for one subtask."""
    return f"{subtask.description} Deliver it to {gather}."


def plan_messages(view: RobotView, subtask: Subtask, tables: Tables = "lean") -> list[Message]:
    """The opening of a robot's step-by-step dialogue for one subtask (what the planner sends)."""
    return [{"role": "system", "content": plan_system(view, [subtask.object], tables)},
            {"role": "user", "content": plan_first_turn(subtask, view.gather)}]
